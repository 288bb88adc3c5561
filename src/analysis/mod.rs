//! What the views show, computed from one built design: the ψ/HOSIDF sweeps (in the frame,
//! about a millisecond), the margins and stability checks, and the time simulations (in pieces,
//! for a job). `crate::store` decides when each runs and keeps the results.
//!
//! `freq` holds the frequency-domain analyses (ψ, HOSIDF, labels, checks), `time` the
//! simulations (the settings' domain, the step window, the run in pieces), `closed_loop` the
//! prediction's curves and the simulated points, `reliability` σ₂, σ_t, σ_d and Ψ beside it.

pub mod closed_loop;
mod freq;
mod plant;
pub mod reliability;
mod time;

pub use freq::{analyse, checks, part_name, Checks, FreqAnalysis, Labels, Source, HARMONICS};
pub use plant::{measured_plant, plant_curves, PlantCurves, PlantSeries};
pub use time::{
    check_settings, closed_options, simulate, step_window, StepWindow, TimeAnalysis, TimeRun,
    SIM_AMPLITUDE, SIM_FREQ_HZ, SIM_PERIODS, STEP_WINDOW_S,
};

use std::sync::Arc;

use resetlab_core::design::{BuiltDesign, Design};

/// A core message in the app's fonts (they lack the modifier letter ᴿ of G₁ᴿ) and words (a
/// measured plant is fitted in the Loop view, not by the CLI's `resetlab fit`).
pub fn displayable(msg: &str) -> String {
    msg.replace('ᴿ', "^R").replace(
        "fit one (resetlab fit)",
        "fit a model (the Loop view: select G, \"Fit a model\")",
    )
}

/// The analyses of a design whose build is given, results dropped: the browser's warm-up of the
/// code a slider drag runs (see `tasks::live`).
pub fn warm_up(design: &Design, built: &Arc<BuiltDesign>, shared: &crate::state::SharedState) {
    let _ = design.build();
    let _ = analyse_design(design, Ok(built.clone()), shared);
}

/// The curves of `design` from its build, or from its element alone when the build failed.
pub fn analyse_design(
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
