//! The time-domain analyses: the settings' domain, the closed-loop and step runs exactly as they
//! are simulated, and [`TimeRun`], which does them in pieces for a job.

use std::sync::Arc;

use resetlab_core::design::BuiltDesign;
use resetlab_core::sim::{
    open_loop_orbit, orbit_samples, Budget, OrbitSamples, Reference, ResetLaw, SimJob, SimOptions,
    SimResult, StepMetrics,
};
use resetlab_core::units::hz_to_rad_s;

use crate::state::SimSettings;

/// Time-domain results.
pub struct TimeAnalysis {
    pub orbit: Option<OrbitSamples>,
    pub closed: SimResult,
    pub step: SimResult,
    pub step_metrics: StepMetrics,
    /// The step response's window and why that long.
    pub step_window: StepWindow,
}

/// The app's simulation settings domain: the side panel's slider ranges. A link or a saved state
/// outside it is refused, so a slider never shows a value other than the one simulated.
pub const SIM_FREQ_HZ: std::ops::RangeInclusive<f64> = 0.05..=200.0;
pub const SIM_AMPLITUDE: std::ops::RangeInclusive<f64> = 0.01..=10.0;
pub const SIM_PERIODS: std::ops::RangeInclusive<f64> = 1.0..=50.0;

/// The closed-loop run of the time views, exactly as it is simulated.
pub fn closed_options(sim: &SimSettings, has_element: bool) -> resetlab_core::Result<SimOptions> {
    // A PID has no reset: its run is the linear loop whatever the law.
    let law = if has_element {
        sim.law
    } else {
        ResetLaw::Exact
    };
    let reference = Reference::sine(sim.amplitude, hz_to_rad_s(sim.freq_hz))?;
    let mut opts = SimOptions::new(reference, sim.periods / sim.freq_hz, law.validated()?);
    opts.samples = 3000;
    opts.max_resets = 50_000;
    opts.validate()?;
    Ok(opts)
}

/// Whether settings may be used as they are: within the sliders' ranges and valid for the core.
pub fn check_settings(sim: &SimSettings) -> Result<(), String> {
    for (name, v, range) in [
        ("reference frequency (Hz)", sim.freq_hz, SIM_FREQ_HZ),
        ("amplitude", sim.amplitude, SIM_AMPLITUDE),
        ("periods simulated", sim.periods, SIM_PERIODS),
    ] {
        if !range.contains(&v) {
            return Err(format!(
                "{name} must lie in {} … {}, got {v:e}",
                range.start(),
                range.end()
            ));
        }
    }
    closed_options(sim, true)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// How long the step response runs, under which law, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct StepWindow {
    pub t_end_s: f64,
    pub law: ResetLaw,
    /// How the window was chosen (and a law substituted), for the view's caption.
    pub why: String,
}

/// The step window bounds (s): a window follows the design but stays drawable and cheap.
pub const STEP_WINDOW_S: (f64, f64) = (2e-3, 2.0);

/// Five 2 % settling times (4/|σ| of the slowest base-linear closed-loop pole), bounded by
/// [`STEP_WINDOW_S`]; under the chosen law, except two-reset, which needs a sine.
pub fn step_window(built: &BuiltDesign, law: ResetLaw) -> StepWindow {
    let (lo, hi) = STEP_WINDOW_S;
    let slowest = built
        .base_linear_closed_loop()
        .and_then(|c| c.poles())
        .ok()
        .and_then(|p| p.iter().map(|p| p.re).reduce(f64::max));
    let (t_end_s, mut why) = match slowest {
        Some(s) if s < 0.0 && s.is_finite() => {
            let ts = 4.0 / -s;
            let t = (5.0 * ts).clamp(lo, hi);
            let bound = if t == hi || t == lo { ", bounded" } else { "" };
            (
                t,
                format!("5 settling times of the base-linear loop (4/|σ| = {ts:.3e} s{bound})"),
            )
        }
        _ => (
            0.05,
            "0.05 s: the base-linear loop has no stable slowest pole to size the window".into(),
        ),
    };
    let law = match (built.element.as_ref(), law) {
        (None, _) => ResetLaw::Exact,
        (Some(_), ResetLaw::TwoReset) => {
            why.push_str("; the exact law: two-reset needs a sine reference");
            ResetLaw::Exact
        }
        (Some(_), l) => l,
    };
    StepWindow { t_end_s, law, why }
}

/// Units of simulation work (flow steps, ~0.1 µs to a few µs each) in one piece.
const STEPS_PER_PIECE: u64 = 2000;

/// The time responses in pieces: the element's orbit, then the closed loop under the chosen
/// law and the step response in slices of [`STEPS_PER_PIECE`], so that the browser draws
/// frames in between and a worker can be cancelled within a piece.
pub struct TimeRun {
    built: Arc<BuiltDesign>,
    sim: SimSettings,
    /// Set once the orbit was computed (`None` inside: the design has no element).
    orbit: std::cell::OnceCell<Option<OrbitSamples>>,
    closed_job: Option<SimJob>,
    closed: Option<SimResult>,
    step_job: Option<SimJob>,
    step_window: Option<StepWindow>,
}

impl TimeRun {
    pub fn new(built: Arc<BuiltDesign>, sim: SimSettings) -> Self {
        Self {
            built,
            sim,
            orbit: std::cell::OnceCell::new(),
            closed_job: None,
            closed: None,
            step_job: None,
            step_window: None,
        }
    }

    /// Do the next piece; the analysis once all are done.
    pub fn step(&mut self) -> Option<Result<TimeAnalysis, String>> {
        match self.piece() {
            Ok(done) => done.map(Ok),
            Err(e) => Some(Err(super::displayable(&e.to_string()))),
        }
    }

    /// What the next piece is doing.
    pub fn stage(&self) -> &'static str {
        match (self.orbit.get(), &self.closed) {
            (None, _) => "the element's steady state",
            (Some(_), None) => "the closed loop",
            _ => "the step response",
        }
    }

    fn piece(&mut self) -> resetlab_core::Result<Option<TimeAnalysis>> {
        let built = self.built.clone();
        let w = hz_to_rad_s(self.sim.freq_hz);
        if self.orbit.get().is_none() {
            let orbit = match &built.element {
                Some(el) => Some(orbit_samples(el, &open_loop_orbit(el, w)?, 600)?),
                None => None,
            };
            let _ = self.orbit.set(orbit);
            return Ok(None);
        }
        if self.closed.is_none() {
            let sim = &self.sim;
            self.closed = advance(&mut self.closed_job, || {
                SimJob::closed_loop(&built, &closed_options(sim, built.element.is_some())?)
            })?;
            return Ok(None);
        }
        let window = self
            .step_window
            .get_or_insert_with(|| step_window(&built, self.sim.law))
            .clone();
        let step = advance(&mut self.step_job, || {
            let mut opts = SimOptions::new(Reference::step(1.0)?, window.t_end_s, window.law);
            opts.samples = 2000;
            opts.max_resets = 50_000;
            SimJob::closed_loop(&built, &opts)
        })?;
        // Taken only once the step response is done too (until then the run goes on).
        let Some(step) = step else {
            return Ok(None);
        };
        let Some(closed) = self.closed.take() else {
            return Ok(None);
        };
        Ok(Some(TimeAnalysis {
            orbit: self.orbit.take().flatten(),
            closed,
            step_metrics: step.step_metrics(),
            step,
            step_window: window,
        }))
    }
}

/// Advance a simulation (started by `start` on the first call) by one piece; its result once
/// it is done.
fn advance(
    job: &mut Option<SimJob>,
    start: impl FnOnce() -> resetlab_core::Result<SimJob>,
) -> resetlab_core::Result<Option<SimResult>> {
    let run = match job {
        Some(run) => run,
        None => job.insert(start()?),
    };
    run.advance(Budget::Steps(STEPS_PER_PIECE))?;
    if run.is_done() {
        job.take().map(SimJob::finish).transpose()
    } else {
        Ok(None)
    }
}

/// The time responses at once (benches; the app runs a [`TimeRun`] as a job).
pub fn simulate(built: Arc<BuiltDesign>, sim: &SimSettings) -> Result<TimeAnalysis, String> {
    let mut run = TimeRun::new(built, sim.clone());
    loop {
        if let Some(done) = run.step() {
            return done;
        }
    }
}
