//! The Map view's job: the core's [`MapJob`] as a [`Work`], coarse lattice first, and what the
//! view reads of it. Natively the job runs on the lane's worker thread and computes each piece
//! on every core (`advance_parallel`); in the browser it runs in slices of a frame
//! (`Budget::Time`, one cell may overrun). Each piece delivers a snapshot of the map so far;
//! a cell is computed once and never changes, so a snapshot only holds values of the final map.
//!
//! In the browser, where web workers can start (`crate::map_workers`), the map does not run in
//! the page's slices: the task holds the job itself and each frame hands the workers batches of
//! cells in refinement order and stores their replies (`Pooled`); the snapshots and the view are
//! the same. `?map-workers=0` in the page's address keeps the sliced path (the browser test
//! compares the two).

use std::sync::Arc;

use resetlab_core::design::Design;
use resetlab_core::map::{set_param, Cell, Map, MapJob, MapPlan, MapProgress, MapSpec};
use resetlab_core::sim::Budget;

use crate::jobs::{Exec, Lane, Step, Work};
use crate::map_workers::Pool;
use crate::state::{AppState, SharedState};
use crate::tasks::LiveFrame;
use resetlab_core::map::MapRequest;

/// The browser's budget per frame for the map (the rest of the frame draws it).
const MAP_BUDGET_S: f64 = 0.008;

/// A map as far as it got, with what it is a map of.
#[derive(Debug, Clone)]
pub struct MapSnapshot {
    /// Which request (a newer request has a larger id).
    pub id: u64,
    pub spec: Arc<MapSpec>,
    pub map: Map,
    pub progress: MapProgress,
}

impl MapSnapshot {
    /// The job's map so far, as map `id` of `spec`.
    fn of(job: &MapJob, id: u64, spec: &Arc<MapSpec>) -> Arc<Self> {
        Arc::new(MapSnapshot {
            id,
            spec: spec.clone(),
            map: job.partial().clone(),
            progress: job.progress(),
        })
    }

    /// What the view shows at cell (i, j) now (the cell, or its block's computed corner).
    pub fn shown(&self, i: usize, j: usize) -> Option<&Cell> {
        self.map.shown(i, j).map(|(_, c)| c)
    }

    /// The progress line: "coarse stride s, n of N cells" while it refines.
    pub fn progress_text(&self) -> String {
        let p = &self.progress;
        let stride = match p.stride {
            Some(1) => "complete".to_string(),
            Some(s) => format!("coarse stride {s}"),
            None => "first lattice".to_string(),
        };
        format!("{stride}, {} of {} cells", p.cells_done, p.cells_total)
    }

    /// The hover readout of cell (i, j): x, y and the value with its unit, or why it has none.
    pub fn readout(&self, i: usize, j: usize) -> Option<String> {
        let (x, y) = (self.map.xs.get(i)?, self.map.ys.get(j)?);
        let spec = &self.spec;
        let unit = spec.metric.kind.unit();
        let head = format!("{} = {x:.5}, {} = {y:.5}", spec.x.param, spec.y.param);
        let text = match self.map.shown(i, j) {
            None => "not computed yet".to_string(),
            Some(((ci, cj), cell)) => {
                let what = match cell {
                    Ok(v) => format!("{} = {v:.4} {unit}", spec.metric.kind.name()),
                    Err(why) => format!("no value: {why}"),
                };
                if (ci, cj) == (i, j) {
                    what
                } else {
                    format!("{what} (its block's computed corner, cell {ci}, {cj})")
                }
            }
        };
        Some(format!("{head}: {text}"))
    }
}

/// How a map job spends a piece.
#[derive(Debug, Clone, Copy)]
pub enum Pace {
    /// This many cells, serially (deterministic: tests).
    Cells(u64),
    /// Until this many seconds have passed (read after every cell: the browser's frame).
    Seconds(f64),
    /// This many cells on every core (native).
    #[cfg(not(target_arch = "wasm32"))]
    Parallel(usize),
}

/// The map of one plan, in pieces.
pub struct MapWork {
    job: MapJob,
    pace: Pace,
    id: u64,
    spec: Arc<MapSpec>,
}

impl MapWork {
    pub fn new(plan: MapPlan, pace: Pace, id: u64) -> Self {
        let spec = Arc::new(plan.spec().clone());
        Self {
            job: MapJob::new(plan),
            pace,
            id,
            spec,
        }
    }

    /// The pace for an executor: the frame's slices in the browser, every core natively (a
    /// piece a few cells per core, one per core for a slow metric, so that a newer request
    /// cancels it soon).
    pub fn pace_for(exec: Exec, slow: bool) -> Pace {
        match exec {
            Exec::Sliced { budget_s } => Pace::Seconds(budget_s.min(MAP_BUDGET_S)),
            #[cfg(not(target_arch = "wasm32"))]
            Exec::Worker | Exec::Inline => {
                let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
                Pace::Parallel(if slow { cores } else { 16 * cores })
            }
            // No threads: a slow metric's cell overruns any budget, one at a time.
            #[cfg(target_arch = "wasm32")]
            Exec::Worker | Exec::Inline if slow => Pace::Cells(1),
            #[cfg(target_arch = "wasm32")]
            Exec::Worker | Exec::Inline => Pace::Seconds(MAP_BUDGET_S),
        }
    }

    fn snapshot(&self) -> Arc<MapSnapshot> {
        MapSnapshot::of(&self.job, self.id, &self.spec)
    }
}

impl Work for MapWork {
    type Progress = Arc<MapSnapshot>;
    type Output = Arc<MapSnapshot>;
    fn step(&mut self) -> Step<Arc<MapSnapshot>, Arc<MapSnapshot>> {
        match self.pace {
            Pace::Cells(n) => {
                self.job.advance(Budget::Steps(n));
            }
            Pace::Seconds(seconds) => {
                let mut clock = crate::platform::now_s;
                self.job.advance(Budget::Time {
                    clock: &mut clock,
                    seconds,
                });
            }
            #[cfg(not(target_arch = "wasm32"))]
            Pace::Parallel(batch) => {
                self.job.advance_parallel(batch);
            }
        }
        let snap = self.snapshot();
        if self.job.is_done() {
            Step::Done(snap)
        } else {
            Step::Running(snap)
        }
    }
}

/// The design a map is of: the current one with both axis parameters at the axes' lo, so that
/// moving one of the axes' own sliders moves the marker, not the map.
fn map_design(design: &Design, spec: &MapSpec) -> Design {
    let mut d = design.clone();
    let _ = set_param(&mut d, &spec.x.param, spec.x.lo);
    let _ = set_param(&mut d, &spec.y.param, spec.y.lo);
    d
}

/// The plan of the shared state's map settings on its design.
pub fn plan(shared: &SharedState) -> Result<MapPlan, String> {
    let spec = shared.map.spec(&shared.design, shared.sim.law)?;
    MapPlan::new(&shared.design, spec).map_err(|e| e.to_string())
}

/// The design of cell (i, j) of the shared state's map: the current design with the two axis
/// parameters at that cell's values (what a click on the cell loads).
pub fn cell_design(shared: &SharedState, i: usize, j: usize) -> Result<Design, String> {
    plan(shared)?.design_at(i, j).map_err(|e| e.to_string())
}

/// Whether two keys are the same inputs (a key holding a NaN by its printed value).
#[allow(clippy::eq_op)]
fn same<K: PartialEq + std::fmt::Debug>(a: &K, b: &K) -> bool {
    a == b || (a != a && format!("{a:?}") == format!("{b:?}"))
}

type MapKey = Result<(Design, MapSpec), String>;

/// A map the browser's workers compute: the job held here, the request they rebuild it from.
struct Pooled {
    job: MapJob,
    id: u64,
    design: Design,
    request: MapRequest,
    spec: Arc<MapSpec>,
    snap: Arc<MapSnapshot>,
}

impl Pooled {
    fn snapshot(&self) -> Arc<MapSnapshot> {
        MapSnapshot::of(&self.job, self.id, &self.spec)
    }
}

/// How the browser's pool stands: not tried yet, none (no workers, natively, or turned off).
enum PoolState {
    Untried,
    Ready(Pool),
    Unavailable,
}

/// The map of the current settings and design: its lane, what it was started for, what it
/// delivered.
pub struct MapTask {
    pub lane: Lane<MapWork>,
    key: Option<MapKey>,
    done: Option<Arc<MapSnapshot>>,
    error: Option<String>,
    /// How many maps were started (each newer one cancels the older).
    pub starts: u64,
    pool: PoolState,
    pooled: Option<Pooled>,
    /// Where the last map was computed: "workers ×N", "slices" or "cores" (the browser test
    /// logs it), and when it started (s).
    pub path: String,
    started_s: f64,
    /// Whether the first whole lattice of the current map was logged.
    coarse_logged: bool,
}

impl Default for MapTask {
    fn default() -> Self {
        Self {
            lane: Lane::new("map"),
            key: None,
            done: None,
            error: None,
            starts: 0,
            pool: PoolState::Untried,
            pooled: None,
            path: String::new(),
            started_s: 0.0,
            coarse_logged: false,
        }
    }
}

/// A map's cells as one number (FNV-1a over the values' bits and the reasons), so two paths
/// can be compared by a log line.
pub fn fingerprint(map: &Map) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |b: u8| {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    for c in &map.cells {
        match c {
            Some(Ok(v)) => v.to_bits().to_le_bytes().into_iter().for_each(&mut eat),
            Some(Err(r)) => r.bytes().for_each(&mut eat),
            None => eat(0xff),
        }
    }
    h
}

impl MapTask {
    /// Collect what the job delivered; when the map is on screen and its inputs changed,
    /// start it again (not while a slider moves: the map follows on release).
    pub fn serve(
        &mut self,
        state: &AppState,
        needed: bool,
        frame: &LiveFrame,
        ctx: &egui::Context,
    ) {
        if let Some(out) = self.lane.poll(ctx) {
            self.log_done(&out);
            self.done = Some(out);
        }
        self.pump(ctx);
        self.log_coarse();
        if !needed || frame.dragging {
            return;
        }
        let shared = &state.shared;
        let key: MapKey = (shared.map.spec(&shared.design, shared.sim.law))
            .map(|spec| (map_design(&shared.design, &spec), spec));
        if self.key.as_ref().is_some_and(|k| same(k, &key)) {
            return;
        }
        self.key = Some(key.clone());
        self.done = None;
        self.error = None;
        self.pooled = None;
        self.coarse_logged = false;
        self.started_s = crate::platform::now_s();
        let plan = key.and_then(|(d, spec)| MapPlan::new(&d, spec).map_err(|e| e.to_string()));
        match plan {
            Ok(plan) => {
                self.starts += 1;
                let slow = plan.spec().metric.kind.slow();
                let exec = match frame.exec {
                    Exec::Sliced { budget_s } => Exec::Sliced {
                        budget_s: budget_s.min(MAP_BUDGET_S),
                    },
                    other => other,
                };
                if matches!(exec, Exec::Sliced { .. }) && self.start_pooled(&plan) {
                    self.lane.cancel();
                    ctx.request_repaint();
                    return;
                }
                self.path = match exec {
                    Exec::Sliced { .. } => "slices".into(),
                    _ => "cores".into(),
                };
                let work = MapWork::new(plan, MapWork::pace_for(exec, slow), self.starts);
                self.lane.start(work, exec, ctx);
                if let Some(out) = self.lane.poll(ctx) {
                    self.done = Some(out);
                }
            }
            Err(e) => {
                self.lane.cancel();
                self.error = Some(e);
            }
        }
    }

    /// Hand the map to the browser's workers, if there are any (tried once per page).
    fn start_pooled(&mut self, plan: &MapPlan) -> bool {
        if matches!(self.pool, PoolState::Untried) {
            let off = crate::platform::query_has("map-workers=0");
            self.pool = match (!off).then(Pool::new).flatten() {
                Some(p) => PoolState::Ready(p),
                None => PoolState::Unavailable,
            };
        }
        let PoolState::Ready(pool) = &self.pool else {
            return false;
        };
        self.path = format!("workers ×{}", pool.size());
        let spec = Arc::new(plan.spec().clone());
        let job = MapJob::new(plan.clone());
        let p = Pooled {
            snap: MapSnapshot::of(&job, self.starts, &spec),
            job,
            id: self.starts,
            design: plan.design().clone(),
            request: MapRequest::of(plan.spec()),
            spec,
        };
        self.pooled = Some(p);
        true
    }

    /// Give the workers their next batches and store what they sent back (each frame).
    fn pump(&mut self, ctx: &egui::Context) {
        let (Some(p), PoolState::Ready(pool)) = (self.pooled.as_mut(), &mut self.pool) else {
            return;
        };
        if pool.pump(&mut p.job, p.id, &p.design, &p.request) {
            p.snap = p.snapshot();
        }
        if p.job.is_done() {
            let snap = p.snapshot();
            self.pooled = None;
            self.log_done(&snap);
            self.done = Some(snap);
        } else {
            // Replies arrive between frames: look again soon.
            ctx.request_repaint_after(std::time::Duration::from_millis(8));
        }
    }

    /// Log when the whole map is first on screen (its coarsest lattice complete).
    fn log_coarse(&mut self) {
        if self.coarse_logged {
            return;
        }
        if let Some(s) = self.latest().filter(|s| s.progress.stride.is_some()) {
            let (stride, cells) = (s.progress.stride.unwrap_or(0), s.progress.cells_done);
            self.coarse_logged = true;
            log::info!(
                "resetlab-map coarse: path={} stride={stride} cells={cells} ms={:.0}",
                self.path,
                (crate::platform::now_s() - self.started_s) * 1e3
            );
        }
    }

    /// Log a finished map: its path, cells, fingerprint and time (the browser test reads it).
    fn log_done(&self, out: &MapSnapshot) {
        if out.progress.done {
            log::info!(
                "resetlab-map done: path={} cells={} fingerprint={:016x} ms={:.0}",
                self.path,
                out.map.cells.len(),
                fingerprint(&out.map),
                (crate::platform::now_s() - self.started_s) * 1e3
            );
        }
    }

    /// The map so far of the current inputs (the final one once done).
    pub fn latest(&self) -> Option<&Arc<MapSnapshot>> {
        if let Some(p) = &self.pooled {
            return Some(&p.snap);
        }
        match &self.done {
            Some(d) => Some(d),
            None => self.lane.progress(),
        }
    }

    /// Why there is no map (bad axes, a parameter the design lacks …).
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    pub fn running(&self) -> bool {
        self.lane.running() || self.pooled.is_some()
    }
}
