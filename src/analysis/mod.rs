//! What the views show, computed from **one** built design per edit.
//!
//! An edit drops the cached [`BuiltDesign`]; the next frame builds it once (the α and k_p rules
//! with it) and every analysis reads that one: the ψ/HOSIDF sweeps (in the frame, about a
//! millisecond), the margins and stability checks (Results tab only, never while dragging), and
//! the time simulations (handed to a job, which shares the same build).

//!
//! `freq` holds the frequency-domain analyses (ψ, HOSIDF, labels, checks), `time` the
//! simulations (the settings' domain, the step window, the run in pieces), `closed_loop` the
//! prediction's curves and the simulated points; this module keeps the cache.

pub mod closed_loop;
mod freq;
mod time;

pub use freq::{analyse, checks, part_name, Checks, FreqAnalysis, Labels, Source, HARMONICS};
pub use time::{
    check_settings, closed_options, simulate, step_window, StepWindow, TimeAnalysis, TimeRun,
    SIM_AMPLITUDE, SIM_FREQ_HZ, SIM_PERIODS, STEP_WINDOW_S,
};

use std::sync::Arc;

use resetlab_core::design::{BuiltDesign, Design};

use crate::action::Stale;
use crate::state::AppState;

/// A core message in the app's fonts (they lack the modifier letter ᴿ of G₁ᴿ).
pub fn displayable(msg: &str) -> String {
    msg.replace('ᴿ', "^R")
}

/// The analyses of a design whose build is given, results dropped: the browser's warm-up of the
/// code a slider drag runs (see `tasks::live`).
pub fn warm_up(design: &Design, built: &Arc<BuiltDesign>, shared: &crate::state::SharedState) {
    let _ = design.build();
    let _ = analyse_design(design, Ok(built.clone()), shared);
}

/// The curves of `design` from its build, or from its element alone when the build failed.
fn analyse_design(
    design: &Design,
    built: Result<Arc<BuiltDesign>, String>,
    shared: &crate::state::SharedState,
) -> Result<FreqAnalysis, String> {
    let (of, norm_of) = (shared.of, shared.norm_of);
    match built {
        Ok(b) => analyse(Source::Built(&b), of, norm_of),
        Err(e) => match design.build_element_only() {
            Ok(el) => analyse(Source::ElementOnly(&el, &e), of, norm_of),
            Err(_) => Err(e),
        },
    }
}

/// The cached analyses of the current design and the pinned ones.
#[derive(Default)]
pub struct Analysis {
    built: Option<Result<Arc<BuiltDesign>, String>>,
    freq: Option<Result<FreqAnalysis, String>>,
    checks: Option<Checks>,
    pinned: Option<Vec<Option<FreqAnalysis>>>,
    time: Option<Result<TimeAnalysis, String>>,
    time_stale: bool,
    builds: usize,
}

impl Analysis {
    /// Build a design (counted: an edit must cost one build, whatever the views show).
    pub fn build(&mut self, design: &Design) -> Result<BuiltDesign, String> {
        self.builds += 1;
        design.build().map_err(|e| displayable(&e.to_string()))
    }

    /// How many designs were built so far.
    pub fn builds(&self) -> usize {
        self.builds
    }

    /// The design was edited (or replaced): everything derived from it is stale.
    pub fn design_changed(&mut self) {
        self.built = None;
        self.freq = None;
        self.checks = None;
        self.time_stale = true;
    }

    /// A design (or a whole state) just built and checked by whoever loaded it: use that build.
    pub fn adopt(&mut self, built: BuiltDesign) {
        self.design_changed();
        self.view_changed();
        self.built = Some(Ok(Arc::new(built)));
    }

    /// Which part of the loop the HOSIDF is of changed: the sweeps are stale, the build is not.
    pub fn view_changed(&mut self) {
        self.freq = None;
        self.pinned = None;
    }

    /// The pinned designs changed.
    pub fn pins_changed(&mut self) {
        self.pinned = None;
    }

    /// The simulation settings changed.
    pub fn sim_changed(&mut self) {
        self.time_stale = true;
    }

    /// Drop what an edit of the state made stale.
    pub fn stale(&mut self, what: Stale) {
        match what {
            Stale::Nothing => {}
            Stale::Design => self.design_changed(),
            Stale::Sim => self.sim_changed(),
            Stale::View => self.view_changed(),
            Stale::Pins => self.pins_changed(),
        }
    }

    /// The current design, built once per edit.
    pub fn built(&mut self, design: &Design) -> Result<Arc<BuiltDesign>, String> {
        if self.built.is_none() {
            self.built = Some(self.build(design).map(Arc::new));
        }
        self.built
            .clone()
            .unwrap_or_else(|| Err("not built".into()))
    }

    /// Bring the frequency analyses up to date (and the checks, when asked for).
    pub fn update(&mut self, state: &AppState, checks: bool) {
        let shared = &state.shared;
        if self.freq.is_none() {
            let built = self.built(&shared.design);
            self.freq = Some(analyse_design(&shared.design, built, shared));
        }
        if checks && self.checks.is_none() {
            if let Ok(b) = self.built(&shared.design) {
                self.checks = Some(self::checks(&b));
            }
        }
        if self.pinned.is_none() {
            let pins = (state.pinned.iter())
                .map(|(_, d)| {
                    let built = self.build(d).map(Arc::new);
                    analyse_design(d, built, shared).ok()
                })
                .collect();
            self.pinned = Some(pins);
        }
    }

    /// The frequency analysis of the current design, or why there is none yet.
    pub fn freq_result(&self) -> &Result<FreqAnalysis, String> {
        static NOT_COMPUTED: Result<FreqAnalysis, String> = Err(String::new());
        self.freq.as_ref().unwrap_or(&NOT_COMPUTED)
    }

    /// The frequency analysis of the current design, once computed.
    pub fn freq(&self) -> Option<&Result<FreqAnalysis, String>> {
        self.freq.as_ref()
    }

    /// The checks, once computed.
    pub fn checks(&self) -> Option<&Checks> {
        self.checks.as_ref()
    }

    /// The pinned designs' analyses (`None` for one that does not build), in pin order.
    pub fn pinned(&self) -> &[Option<FreqAnalysis>] {
        self.pinned.as_deref().unwrap_or_default()
    }

    /// The time responses last computed.
    pub fn time(&self) -> Option<&Result<TimeAnalysis, String>> {
        self.time.as_ref()
    }

    /// Whether the time responses belong to an older design or older settings.
    pub fn time_stale(&self) -> bool {
        self.time_stale
    }

    /// Whether a simulation should start (given whether one is running already).
    pub fn needs_time(&self, running: bool) -> bool {
        self.time_stale || (self.time.is_none() && !running)
    }

    /// The closed-loop prediction (HOSISFs, pseudo-sensitivity, crossings) of the current design's
    /// one build over `w` (rad/s), harmonics up to `max_harmonic`.
    pub fn closed_loop(
        &mut self,
        design: &Design,
        w: &[f64],
        max_harmonic: usize,
    ) -> Result<resetlab_core::hosisf::HosisfResponse, String> {
        (self.built(design)?)
            .closed_loop_hosisf(w, max_harmonic)
            .map_err(|e| e.to_string())
    }

    /// A simulation of the current state was started: it is no longer stale.
    pub fn time_started(&mut self) {
        self.time_stale = false;
    }

    /// A simulation finished.
    pub fn set_time(&mut self, time: Result<TimeAnalysis, String>) {
        self.time = Some(time);
    }
}
