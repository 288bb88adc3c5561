//! The one store of everything the views show.
//!
//! **The rule.** Every derived value is kept with the key it was made from: the design's build
//! ([`BuildId`], new whenever the design's value changes), the simulation settings, the view's own
//! settings. Each frame the panel on screen says what it needs ([`Needs`], from
//! `Panel::needs`), and [`Store::serve`] serves exactly that: a value whose key equals its inputs'
//! key now is kept, any other is recomputed (in the frame: the build, the sweeps, the checks) or
//! its job restarted (the time responses here, the live run and the closed-loop points in
//! [`Live`]). Nothing marks anything stale by hand; what no view on screen needs is not computed
//! and no job is started for it. An edit therefore costs one build, one sweep and, on the
//! dashboard, one restart of the live run (counted in [`Counts`], asserted by `tests/store.rs`).
//!
//! While a pointer is down (a slider moving) the heavy values — the checks, the time responses,
//! the simulated closed-loop points — wait until it is released; the sweeps, the prediction and
//! the live run follow the drag.

use std::sync::Arc;

use resetlab_core::design::{BuiltDesign, Design, HosidfOf};
use resetlab_core::frf::FrfData;

use crate::analysis::{self, Checks, FreqAnalysis, PlantCurves, TimeAnalysis};
use crate::jobs::{Exec, Lane};
use crate::state::{AppState, SimSettings};
use crate::tasks::{Live, LiveFrame, SimWork};

/// Which computations a view reads. A panel declares it (`Panel::needs`); the store serves it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Needs {
    /// ψ and the HOSIDF sweeps of the current design ([`FreqAnalysis`]).
    pub freq: bool,
    /// The same sweeps of the pinned designs.
    pub pinned: bool,
    /// Margins, Lemma 1 and H_β (Results).
    pub checks: bool,
    /// The time responses (a job).
    pub time: bool,
    /// The closed-loop prediction (HOSISFs, pseudo-sensitivity).
    pub prediction: bool,
    /// σ₂, σ_t, σ_d and Ψ beside the prediction (the closed-loop view, not the dashboard).
    pub reliability: bool,
    /// The simulated points beside the prediction (a job).
    pub sim_points: bool,
    /// The dashboard's live run (a job).
    pub live: bool,
    /// The Map view's map (a job).
    pub map: bool,
}

impl Needs {
    /// What a frequency view needs: the sweeps of the current and the pinned designs.
    pub const SWEEPS: Needs = Needs {
        freq: true,
        pinned: true,
        checks: false,
        time: false,
        prediction: false,
        reliability: false,
        sim_points: false,
        live: false,
        map: false,
    };

    /// What may run while a slider is being dragged: the heavy work waits for its release.
    fn while_dragging(self) -> Needs {
        Needs {
            checks: false,
            time: false,
            sim_points: false,
            ..self
        }
    }
}

/// The identity of one build of the design: every value derived from a build carries it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuildId(u64);

impl BuildId {
    /// No build (the design does not build): never the id of a build.
    pub const NONE: BuildId = BuildId(0);
}

/// A value and the key it was made from.
struct Keyed<K, V> {
    key: K,
    value: V,
}

/// Whether two keys are the same inputs. `==`, or, for a key that is not `==` to itself (a design
/// holding a NaN, which a file may carry), the same printed value, so that it is not rebuilt every
/// frame. An ordinary edit costs one `==` and one self-comparison, never the printing.
#[allow(clippy::eq_op)] // `a != a` is the test for a NaN inside the key
fn same<K: PartialEq + std::fmt::Debug>(a: &K, b: &K) -> bool {
    a == b || (a != a && format!("{a:?}") == format!("{b:?}"))
}

impl<K: PartialEq + std::fmt::Debug, V> Keyed<K, V> {
    fn value_for<'a>(slot: &'a Option<Self>, key: &K) -> Option<&'a V> {
        slot.as_ref()
            .filter(|k| same(&k.key, key))
            .map(|k| &k.value)
    }
}

/// The view settings a sweep depends on: the parts of the loop the Bode and normalised views
/// show.
type ViewKey = (HosidfOf, HosidfOf);

/// A build: its identity and the built design, or why it does not build.
type Build = (BuildId, Result<Arc<BuiltDesign>, String>);

/// The plant's curves follow the build and the measured variations beside it.
type PlantKey = (BuildId, Vec<FrfData>);

/// The pinned designs (name, design) and the view settings their sweeps follow.
type PinKey = (Vec<(String, Design)>, ViewKey);

/// How often each piece of work was done (the store's own accounting, read by the tests).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Designs built (the current one, pinned ones, and those checked on loading).
    pub builds: usize,
    /// Frequency analyses (ψ and HOSIDF sweeps) of the current design.
    pub analyses: usize,
    /// Check sets (margins, Lemma 1, H_β).
    pub checks: usize,
    /// Time-response jobs started.
    pub time_starts: usize,
}

/// The store: the current build, the values derived from it with their keys, the jobs that
/// compute the slow ones.
pub struct Store {
    build: Option<Keyed<Design, Build>>,
    next_id: u64,
    freq: Option<Keyed<(BuildId, ViewKey), Result<FreqAnalysis, String>>>,
    pinned: Option<Keyed<PinKey, Vec<Option<FreqAnalysis>>>>,
    checks: Option<Keyed<BuildId, Checks>>,
    /// The plant beside its measured variations (the Bode view; with the sweeps).
    plant: Option<Keyed<PlantKey, Option<PlantCurves>>>,
    /// The time responses' job, and the inputs it runs (or ran) for.
    pub sim: Lane<SimWork>,
    sim_for: Option<(BuildId, SimSettings)>,
    time: Option<Keyed<(BuildId, SimSettings), Result<TimeAnalysis, String>>>,
    /// The time responses' inputs at the last serve (the current build and settings).
    time_now: Option<(BuildId, SimSettings)>,
    /// The dashboard's live run and the closed-loop view's prediction and points.
    pub live: Live,
    /// The Map view's map.
    pub map: crate::tasks::map::MapTask,
    counts: Counts,
}

impl Default for Store {
    fn default() -> Self {
        Self {
            build: None,
            next_id: 0,
            freq: None,
            pinned: None,
            checks: None,
            plant: None,
            sim: Lane::new("simulation"),
            sim_for: None,
            time: None,
            time_now: None,
            live: Live::default(),
            map: Default::default(),
            counts: Counts::default(),
        }
    }
}

impl Store {
    /// Build a design (counted: an edit must cost one build, whatever the views show).
    pub fn build(&mut self, design: &Design) -> Result<BuiltDesign, String> {
        self.counts.builds += 1;
        design
            .build()
            .map_err(|e| analysis::displayable(&e.to_string()))
    }

    /// How much work was done so far.
    pub fn counts(&self) -> Counts {
        self.counts
    }

    /// How many designs were built so far.
    pub fn builds(&self) -> usize {
        self.counts.builds
    }

    /// `design` was just built and checked by whoever loaded it: that build is the current one.
    pub fn adopt(&mut self, design: &Design, built: BuiltDesign) {
        let id = self.new_id();
        self.build = Some(Keyed {
            key: design.clone(),
            value: (id, Ok(Arc::new(built))),
        });
    }

    fn new_id(&mut self) -> BuildId {
        self.next_id += 1;
        BuildId(self.next_id)
    }

    /// The build of `design` (built now if the last build was of another value).
    fn current(&mut self, design: &Design) -> Build {
        if let Some((id, built)) = Keyed::value_for(&self.build, design) {
            return (*id, built.clone());
        }
        let built = self.build(design).map(Arc::new);
        let id = self.new_id();
        self.build = Some(Keyed {
            key: design.clone(),
            value: (id, built.clone()),
        });
        (id, built)
    }

    /// The current design, built once per edit.
    pub fn built(&mut self, design: &Design) -> Result<Arc<BuiltDesign>, String> {
        self.current(design).1
    }

    /// Bring what `needs` names up to date for `state`: compute in the frame what is cheap,
    /// start the jobs whose inputs changed, collect what they delivered.
    pub fn serve(
        &mut self,
        state: &AppState,
        needs: Needs,
        frame: &LiveFrame,
        ctx: &egui::Context,
    ) {
        let needs = if frame.dragging {
            needs.while_dragging()
        } else {
            needs
        };
        let (id, built) = self.sweeps(state, needs);
        let shared = &state.shared;
        self.serve_time(needs.time, id, &built, &shared.sim, frame.exec, ctx);
        let current = built.map(|b| (id, b));
        (self.live).serve(&current, needs, state, frame, ctx);
        (self.map).serve(state, needs.map, frame, ctx);
    }

    /// Serve what is computed in the frame (the sweeps, the pinned designs' sweeps, the checks)
    /// without starting any job (an export, a test reading the curves).
    pub fn serve_sweeps(&mut self, state: &AppState, needs: Needs) {
        let _ = self.sweeps(state, needs);
    }

    /// [`Store::serve_sweeps`], and the current build.
    fn sweeps(&mut self, state: &AppState, needs: Needs) -> Build {
        let shared = &state.shared;
        let (id, built) = self.current(&shared.design);
        let view: ViewKey = (shared.of, shared.norm_of);
        if needs.freq && Keyed::value_for(&self.freq, &(id, view)).is_none() {
            self.counts.analyses += 1;
            let value = analysis::analyse_design(&shared.design, built.clone(), shared);
            self.freq = Some(Keyed {
                key: (id, view),
                value,
            });
        }
        if needs.pinned {
            let key = (state.pinned.clone(), view);
            if Keyed::value_for(&self.pinned, &key).is_none() {
                let value = (state.pinned.iter())
                    .map(|(_, d)| {
                        let b = self.build(d).map(Arc::new);
                        analysis::analyse_design(d, b, shared).ok()
                    })
                    .collect();
                self.pinned = Some(Keyed { key, value });
            }
        }
        // Compared in place: the variations are cloned into the key only when they change.
        let variations = &state.plant_variations;
        let held = (self.plant.as_ref()).is_some_and(|k| k.key.0 == id && k.key.1 == *variations);
        if needs.freq && !held {
            let b = built.as_ref().ok().map(|b| b.as_ref());
            let value = analysis::plant_curves(&shared.design, b, variations);
            let key = (id, variations.clone());
            self.plant = Some(Keyed { key, value });
        }
        if needs.checks && Keyed::value_for(&self.checks, &id).is_none() {
            if let Ok(b) = &built {
                self.counts.checks += 1;
                let value = analysis::checks(b);
                self.checks = Some(Keyed { key: id, value });
            }
        }
        (id, built)
    }

    /// Collect the time job's result; restart it when the time responses are needed and their
    /// inputs changed.
    fn serve_time(
        &mut self,
        needed: bool,
        id: BuildId,
        built: &Result<Arc<BuiltDesign>, String>,
        sim: &SimSettings,
        exec: Exec,
        ctx: &egui::Context,
    ) {
        if let (Some(value), Some(key)) = (self.sim.poll(ctx), self.sim_for.clone()) {
            self.time = Some(Keyed { key, value });
        }
        let key = (id, sim.clone());
        self.time_now = Some(key.clone());
        if !needed || self.sim_for.as_ref().is_some_and(|k| same(k, &key)) {
            return;
        }
        self.sim_for = Some(key.clone());
        match built {
            Ok(b) => {
                self.counts.time_starts += 1;
                (self.sim).start(SimWork::new(b.clone(), sim.clone()), exec, ctx);
            }
            Err(e) => {
                self.sim.cancel();
                self.time = Some(Keyed {
                    key,
                    value: Err(e.clone()),
                });
            }
        }
    }

    /// The frequency analysis of the current design, or why there is none yet.
    pub fn freq_result(&self) -> &Result<FreqAnalysis, String> {
        static NOT_COMPUTED: Result<FreqAnalysis, String> = Err(String::new());
        self.freq().unwrap_or(&NOT_COMPUTED)
    }

    /// The frequency analysis last computed (of the current design once served).
    pub fn freq(&self) -> Option<&Result<FreqAnalysis, String>> {
        self.freq.as_ref().map(|k| &k.value)
    }

    /// The checks of the current build, once computed.
    pub fn checks(&self) -> Option<&Checks> {
        let id = self.build_id()?;
        Keyed::value_for(&self.checks, &id)
    }

    /// The plant beside its measured variations, when there are some (of the current build).
    pub fn plant_curves(&self) -> Option<&PlantCurves> {
        let k = self.plant.as_ref()?;
        (Some(k.key.0) == self.build_id()).then_some(k.value.as_ref())?
    }

    /// The pinned designs' analyses (`None` for one that does not build), in pin order.
    pub fn pinned(&self) -> &[Option<FreqAnalysis>] {
        self.pinned.as_ref().map_or(&[], |k| k.value.as_slice())
    }

    /// The time responses last computed (possibly of older inputs: see [`Store::time_stale`]).
    pub fn time(&self) -> Option<&Result<TimeAnalysis, String>> {
        self.time.as_ref().map(|k| &k.value)
    }

    /// Whether the time responses shown belong to other inputs than the current ones.
    pub fn time_stale(&self) -> bool {
        match (&self.time, &self.time_now) {
            (Some(t), Some(now)) => !same(&t.key, now),
            (None, _) => true,
            (Some(_), None) => false,
        }
    }

    fn build_id(&self) -> Option<BuildId> {
        self.build.as_ref().map(|k| k.value.0)
    }

    /// The current build, when the design builds (once served, of the current design).
    pub fn current_build(&self) -> Option<&BuiltDesign> {
        let (_, built) = &self.build.as_ref()?.value;
        built.as_ref().ok().map(|b| b.as_ref())
    }

    /// The crossover frequency (Hz) of the current build, when it builds.
    pub fn w_c_hz(&self) -> Option<f64> {
        let (_, built) = &self.build.as_ref()?.value;
        built
            .as_ref()
            .ok()
            .map(|b| resetlab_core::units::rad_s_to_hz(b.w_c))
    }
}

#[cfg(test)]
mod tests {
    use super::same;

    #[test]
    fn keys_holding_a_nan_are_the_same_inputs_and_an_edit_is_not() {
        let mut d = resetlab_core::presets::preset("set1-fosre").expect("preset");
        assert!(same(&d, &d.clone()));
        let mut edited = d.clone();
        edited.controller.w_c_hz *= 1.01;
        assert!(!same(&d, &edited));
        // A NaN is not `==` to itself: the printed value decides, so a NaN design is built once.
        d.controller.w_c_hz = f64::NAN;
        assert!(d != d.clone());
        assert!(same(&d, &d.clone()));
        assert!(!same(&d, &edited));
    }
}
