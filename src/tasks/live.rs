//! The live simulation of the dashboard and what the closed-loop view shares with it: the
//! prediction of the one build, the simulated points, and the frame-time log for the browser test.

use std::sync::Arc;

use resetlab_core::design::BuiltDesign;
use resetlab_core::hosisf::HosisfResponse;
use resetlab_core::presets::preset;
use resetlab_core::sim::{
    open_loop_orbit, orbit_samples, Budget, OrbitSamples, Reference, ResetLaw, SimJob, SimOptions,
    StopReason,
};
use resetlab_core::units::{db, hz_to_rad_s};

use crate::analysis::closed_loop::{
    self, Prediction, ProbeResult, ProbeWork, SimPoint, SimPointsWork,
};
use crate::analysis::reliability::Reliability;
use crate::jobs::{Exec, Lane, Step, Work};
use crate::state::{AppState, SimSettings};
use crate::store::{BuildId, Needs};

/// Flow steps per piece of the live run (a piece is a fraction of a millisecond in the browser:
/// the budget below is kept to about that).
const STEPS_PER_PIECE: u64 = 100;
/// The browser's budget per frame for the live run: the rest of the frame is drawing.
const LIVE_BUDGET_S: f64 = 0.002;
/// The browser's frame (16 ms at 60 Hz) less what the drawing after the live run takes and a
/// margin (layout, tessellation, paint: 5–7 ms of a dashboard frame in headless Chromium): the
/// live run gets what the analyses before it left of this, at most [`LIVE_BUDGET_S`]; one piece
/// when nothing is left, none when the analyses overran (never two frames in a row).
const FRAME_WORK_S: f64 = 0.008;
/// Samples of the live run (the plot thins them to its pixels).
const LIVE_SAMPLES: usize = 2000;
/// Idle frames after the start in which the browser runs what a slider drag runs (a build, the
/// analyses, a live run's set-up and first piece; results dropped): V8 first compiles WebAssembly
/// with its baseline compiler and optimises a function only once it has run enough, so the first
/// second of the first drag ran at half speed (frames of 17–30 ms where the same drag later
/// takes 8–12). Each warm-up frame costs a few milliseconds while nothing else happens.
const WARM_UP_FRAMES: u8 = 8;
/// Frames per logged line of frame times.
const FRAMES_PER_LOG: usize = 60;

/// What the frame tells the live run.
#[derive(Clone, Copy)]
pub struct LiveFrame {
    /// How work runs (the browser's time slices or a worker).
    pub exec: Exec,
    /// A pointer is down: a slider is moving.
    pub dragging: bool,
    /// When the frame began (s, `platform::now_s`): the browser's live run gets what is left.
    pub start_s: f64,
}

/// What the live run has so far.
#[derive(Default)]
pub struct LiveData {
    /// The element alone in steady state (its state and the base-linear twin's).
    pub orbit: Option<Arc<OrbitSamples>>,
    pub t: Vec<f64>,
    pub e: Vec<f64>,
    pub resets_s: Vec<f64>,
    /// The run's length (s): the plot's time axis, however far it got.
    pub t_end: f64,
    pub done: bool,
    pub stopped: Option<StopReason>,
}

/// The closed loop's e(t) under the chosen law, in pieces; the element's orbit first.
pub struct LiveWork {
    built: Arc<BuiltDesign>,
    sim: SimSettings,
    /// Set once the orbit was tried (`None` inside: no element, or no orbit).
    orbit: std::cell::OnceCell<Option<Arc<OrbitSamples>>>,
    job: Option<SimJob>,
    t_end: f64,
}

impl LiveWork {
    pub fn new(built: Arc<BuiltDesign>, sim: SimSettings) -> Self {
        Self {
            built,
            sim,
            orbit: std::cell::OnceCell::new(),
            job: None,
            t_end: 0.0,
        }
    }

    fn snapshot(&self, done: bool, stopped: Option<StopReason>) -> Arc<LiveData> {
        let mut d = LiveData {
            orbit: self.orbit.get().cloned().flatten(),
            t_end: self.t_end,
            done,
            stopped,
            ..LiveData::default()
        };
        if let Some(job) = &self.job {
            let r = job.partial();
            d.t.clone_from(&r.signals.t);
            d.e.clone_from(&r.signals.e);
            d.resets_s.clone_from(&r.signals.resets_s);
            if d.stopped.is_none() {
                d.stopped.clone_from(&r.stopped);
            }
        }
        Arc::new(d)
    }

    fn start(&mut self) -> resetlab_core::Result<SimJob> {
        let sim = &self.sim;
        let w = hz_to_rad_s(sim.freq_hz);
        let periods = sim.periods.clamp(1.0, 50.0);
        let law = match self.built.element {
            Some(_) => sim.law,
            None => ResetLaw::Exact,
        };
        let mut opts = SimOptions::new(
            Reference::sine(sim.amplitude, w)?,
            periods / sim.freq_hz,
            law,
        );
        opts.samples = LIVE_SAMPLES;
        opts.max_resets = 50_000;
        self.t_end = opts.t_end;
        SimJob::closed_loop(&self.built, &opts)
    }
}

impl Work for LiveWork {
    type Progress = Arc<LiveData>;
    type Output = Arc<LiveData>;
    fn step(&mut self) -> Step<Arc<LiveData>, Arc<LiveData>> {
        // The orbit is cheap (one shooting solve): the first piece of the run follows at once.
        self.orbit.get_or_init(|| {
            let w = hz_to_rad_s(self.sim.freq_hz);
            self.built.element.as_ref().and_then(|el| {
                let o = open_loop_orbit(el, w).ok()?;
                orbit_samples(el, &o, 400).ok().map(Arc::new)
            })
        });
        if self.job.is_none() {
            match self.start() {
                Ok(job) => self.job = Some(job),
                Err(e) => return Step::Done(self.snapshot(true, Some(StopReason::Failed(e)))),
            }
        }
        let advanced = match self.job.as_mut() {
            Some(job) => job
                .advance(Budget::Steps(STEPS_PER_PIECE))
                .map(|_| job.is_done()),
            None => Ok(true),
        };
        match advanced {
            Ok(false) => Step::Running(self.snapshot(false, None)),
            Ok(true) => Step::Done(self.snapshot(true, None)),
            Err(e) => Step::Done(self.snapshot(true, Some(StopReason::Failed(e)))),
        }
    }
}

/// The live run, the closed-loop prediction and the simulated points, kept across frames with
/// the build they belong to (the store's rule: a value is current while its key is).
pub struct Live {
    prediction: Option<(BuildId, Result<Prediction, String>)>,
    /// The prediction itself, which the reliability is computed from when a view asks.
    response: Option<(BuildId, Arc<HosisfResponse>)>,
    reliability: Option<(BuildId, Result<Reliability, String>)>,
    pid_db: std::cell::OnceCell<Option<Vec<f64>>>,
    pub points: Lane<SimPointsWork>,
    points_for: Option<(BuildId, ResetLaw)>,
    points_done: Option<Result<Vec<SimPoint>, String>>,
    /// How many simulated-points jobs were started.
    pub points_starts: usize,
    /// The reset-instant probe at the frequency the user clicked (Hz, as bits).
    pub probe: Lane<ProbeWork>,
    probe_for: Option<(BuildId, ResetLaw, u64)>,
    probe_done: Option<ProbeResult>,
    pub live: Lane<LiveWork>,
    live_for: Option<(BuildId, SimSettings)>,
    live_last: Option<Arc<LiveData>>,
    /// How many live runs were started (each newer one cancels the older).
    pub live_starts: usize,
    /// How many closed-loop predictions were computed.
    pub predictions: usize,
    /// The last frame ran no piece of the live run (its analyses took the frame's work).
    live_held: bool,
    /// Warm-up frames done (browser only).
    warmed: u8,
    frame_ms: Vec<(f32, f64)>,
}

impl Default for Live {
    fn default() -> Self {
        Self {
            prediction: None,
            response: None,
            reliability: None,
            pid_db: std::cell::OnceCell::new(),
            points: Lane::new("closed-loop-points"),
            points_for: None,
            points_done: None,
            points_starts: 0,
            probe: Lane::new("reset-probe"),
            probe_for: None,
            probe_done: None,
            live: Lane::new("live"),
            live_for: None,
            live_last: None,
            live_starts: 0,
            predictions: 0,
            live_held: false,
            warmed: 0,
            frame_ms: Vec::with_capacity(FRAMES_PER_LOG),
        }
    }
}

impl Live {
    /// Serve what `needs` names of the current build (or its error): compute the prediction,
    /// start or restart the jobs whose inputs changed, collect their results.
    pub fn serve(
        &mut self,
        current: &Result<(BuildId, Arc<BuiltDesign>), String>,
        needs: Needs,
        state: &AppState,
        frame: &LiveFrame,
        ctx: &egui::Context,
    ) {
        let LiveFrame {
            exec,
            start_s: frame_start_s,
            ..
        } = *frame;
        if needs.prediction {
            self.serve_prediction(current);
            self.pid_db.get_or_init(pid_sensitivity_db);
        }
        if needs.reliability {
            self.serve_reliability(current);
        }
        if let Ok((id, b)) = current {
            let law = state.shared.sim.law;
            let key = (*id, law);
            if needs.sim_points && self.points_for != Some(key) {
                self.points_for = Some(key);
                self.points_done = None;
                self.points_starts += 1;
                self.points
                    .start(SimPointsWork::new(b.clone(), law), exec, ctx);
            }
            if let Some(f) = state.probe_hz.filter(|_| needs.sim_points) {
                let key = (*id, law, f.to_bits());
                if self.probe_for != Some(key) {
                    self.probe_for = Some(key);
                    self.probe_done = None;
                    self.probe
                        .start(ProbeWork::new(b.clone(), law, f), exec, ctx);
                }
            }
            let fresh = (self.live_for.as_ref())
                .is_some_and(|(lb, ls)| lb == id && *ls == state.shared.sim);
            if needs.live && !fresh {
                self.live_for = Some((*id, state.shared.sim.clone()));
                self.live_starts += 1;
                let exec = match exec {
                    Exec::Sliced { budget_s } => Exec::Sliced {
                        budget_s: budget_s.min(LIVE_BUDGET_S),
                    },
                    other => other,
                };
                self.live.start(
                    LiveWork::new(b.clone(), state.shared.sim.clone()),
                    exec,
                    ctx,
                );
            }
        }
        if let Some(done) = self.points.poll(ctx) {
            self.points_done = Some(done);
        }
        if let Some(done) = self.probe.poll(ctx) {
            self.probe_done = Some(done);
        }
        if let Exec::Sliced { budget_s } = exec {
            let left = FRAME_WORK_S - (crate::platform::now_s() - frame_start_s);
            // A frame whose analyses already took all of it runs no piece (a restart's first
            // piece sets the run up, milliseconds in the browser), but never two in a row.
            if left <= 0.0 && !self.live_held {
                self.live.hold(ctx);
                self.live_held = true;
            } else {
                self.live_held = false;
                (self.live).set_slice_budget(left.clamp(0.0, budget_s.min(LIVE_BUDGET_S)));
            }
        }
        let idle = !frame.dragging && !self.live.running();
        if let (Exec::Sliced { .. }, true, true, Ok((_, b))) = (exec, idle, needs.live, current) {
            if self.warmed < WARM_UP_FRAMES {
                self.warmed += 1;
                crate::analysis::warm_up(&state.shared.design, b, &state.shared);
                let _ = LiveWork::new(b.clone(), state.shared.sim.clone()).step();
                ctx.request_repaint();
            }
        }
        if let Some(done) = self.live.poll(ctx) {
            self.live_last = Some(done);
        } else if let Some(p) = self.live.progress() {
            self.live_last = Some(p.clone());
        }
    }

    /// The prediction of the current build, computed once per build.
    fn serve_prediction(&mut self, current: &Result<(BuildId, Arc<BuiltDesign>), String>) {
        let id = current.as_ref().ok().map(|(id, _)| *id);
        if self
            .prediction
            .as_ref()
            .is_some_and(|(pid, _)| Some(*pid) == id)
        {
            return;
        }
        match current {
            Ok((id, b)) => {
                self.predictions += 1;
                let w = closed_loop::grid_for(b);
                let p = (b.closed_loop_hosisf(&w, closed_loop::MAX_HARMONIC))
                    .map_err(|e| crate::analysis::displayable(&e.to_string()));
                self.prediction = Some((
                    *id,
                    p.as_ref()
                        .map(|r| closed_loop::curves(r, b.w_c))
                        .map_err(Clone::clone),
                ));
                self.response = p.ok().map(|r| (*id, Arc::new(r)));
                self.reliability = None;
            }
            // A design that does not build: its error until one does (never recomputed, as
            // nothing was built).
            Err(e) => {
                if !matches!(&self.prediction, Some((_, Err(old))) if old == e) {
                    self.prediction = Some((BuildId::NONE, Err(e.clone())));
                }
            }
        }
    }

    /// σ₂, σ_t, σ_d and Ψ of the current build's prediction, once per build and only where a
    /// view shows them (not on every slider move of the dashboard).
    fn serve_reliability(&mut self, current: &Result<(BuildId, Arc<BuiltDesign>), String>) {
        let (Ok((id, b)), Some((rid, r))) = (current, &self.response) else {
            return;
        };
        if rid != id || self.reliability.as_ref().is_some_and(|(i, _)| i == id) {
            return;
        }
        self.reliability = Some((*id, crate::analysis::reliability::of(b, r)));
    }

    /// σ₂, σ_t, σ_d and Ψ of the current build's prediction, once computed.
    pub fn reliability(&self) -> Option<&Result<Reliability, String>> {
        self.reliability.as_ref().map(|(_, r)| r)
    }

    /// The closed-loop prediction of the current build, once computed.
    pub fn prediction(&self) -> Option<&Result<Prediction, String>> {
        self.prediction.as_ref().map(|(_, p)| p)
    }

    /// |1/(1 + L)| of the paper's PID loop (set 1) on the prediction's grid, in dB.
    pub fn pid_db(&self) -> Option<&Vec<f64>> {
        self.pid_db.get().and_then(Option::as_ref)
    }

    /// The simulated points so far (all of them once done).
    pub fn sim_points(&self) -> &[SimPoint] {
        match (self.points.progress(), &self.points_done) {
            (Some(p), _) if self.points.running() => p,
            (_, Some(Ok(p))) => p,
            _ => &[],
        }
    }

    /// The reset-instant probe's result, once done (for the current build and law).
    pub fn probe(&self) -> Option<&ProbeResult> {
        self.probe_done.as_ref()
    }

    pub fn probe_running(&self) -> bool {
        self.probe.running()
    }

    pub fn sim_points_running(&self) -> bool {
        self.points.running()
    }

    pub fn sim_points_error(&self) -> Option<&str> {
        match &self.points_done {
            Some(Err(e)) => Some(e),
            _ => None,
        }
    }

    /// The live run's latest data (partial while it runs).
    pub fn live_data(&self) -> Option<&LiveData> {
        self.live_last.as_deref()
    }

    /// Whether the run of the current parameters delivered data yet (or finished).
    pub fn live_delivered(&self) -> bool {
        self.live.progress().is_some() || !self.live.running()
    }

    /// Whether the live run of the current parameters is still going.
    pub fn live_running(&self) -> bool {
        self.live.running()
    }

    /// The CPU time of the last frame (eframe's measure: logic, tessellation and paint) and the
    /// app's own part of it (layout and computation since `show_start_s`, before tessellation),
    /// with the live restarts so far, for the browser test: every frame into the page's
    /// `window.__resetlabFrames` when the test asks for it (`platform::record_frame`, a few
    /// microseconds), and every [`FRAMES_PER_LOG`] frames one console line
    /// `resetlab: frame-ms a b c … | live-starts N | show-ms …` for a person watching (a console
    /// line costs a millisecond or two with the test listening). In the browser only.
    pub fn log_frame(&mut self, cpu_s: Option<f32>, show_start_s: f64) {
        let show_s = crate::platform::now_s() - show_start_s;
        let Some(s) = cpu_s.filter(|_| cfg!(target_arch = "wasm32")) else {
            return;
        };
        crate::platform::record_frame(&[f64::from(s) * 1e3, show_s * 1e3, self.live_starts as f64]);
        self.frame_ms.push((s * 1e3, show_s * 1e3));
        if self.frame_ms.len() >= FRAMES_PER_LOG {
            let ms = |f: fn(&(f32, f64)) -> f64| -> String {
                let v: Vec<String> = self
                    .frame_ms
                    .iter()
                    .map(|x| format!("{:.2}", f(x)))
                    .collect();
                v.join(" ")
            };
            log::info!(
                "resetlab: frame-ms {} | live-starts {} | show-ms {}",
                ms(|x| f64::from(x.0)),
                self.live_starts,
                ms(|x| x.1)
            );
            self.frame_ms.clear();
        }
    }
}

/// The PID loop's sensitivity (dB) on the prediction grid, `None` if it does not build.
fn pid_sensitivity_db() -> Option<Vec<f64>> {
    let built = preset("set1-pid").ok()?.build().ok()?;
    let r = built
        .closed_loop_hosisf(&closed_loop::grid_rad_s(), 1)
        .ok()?;
    Some(r.df_sensitivity_abs.iter().map(|&v| db(v)).collect())
}
