//! Exact hybrid time simulation (MATH.md "Closed loop", "Metrics").
//!
//! Between resets the element (or the closed loop) together with the reference generator is a
//! linear autonomous system ż = M z, propagated by matrix exponentials, never by a time-stepping
//! integrator. Zero crossings of the reset element's input are located on the exact flow by
//! bisection with precomputed exponentials e^{MΔ/2^k} (to Δ·2⁻⁴⁵ s), with a grazing check so two
//! crossings inside one step are not missed. The reset laws of MATH.md decide what a crossing does.

mod engine;
mod integrals;
mod metrics;
pub mod orbit;
mod reference;
mod two_reset;

pub use engine::{simulate_hybrid, Hybrid, HybridRun, GROWTH_LIMIT, MAX_STEPS};
pub use integrals::MAX_HARMONICS;
pub use metrics::{step_metrics, SteadyState, StepMetrics};
pub use orbit::{open_loop_orbit, orbit_harmonics, orbit_samples, OrbitSamples, PeriodicOrbit};
pub use reference::Reference;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::design::BuiltDesign;
use crate::element::ResetElement;
use crate::error::{frequency, positive, Error, Result};

/// Most output samples a run may produce (uniform samples are for plots; metrics do not use them).
pub const MAX_SAMPLES: usize = 1_000_000;
/// Most reference periods one run may cover.
pub const MAX_PERIODS: f64 = 1e5;
/// Most resets one run may take before it stops as chattering.
pub const MAX_RESETS: usize = 10_000_000;

/// What a zero crossing of e does (MATH.md): every crossing resets (`Exact`); crossings within τ
/// of the last reset are ignored (`Dwell`); a digital controller resets when sign e\[k\] ≠ sign e\[k−1\]
/// at rate f_s (`Sampled`, in Hz); or the periodic orbit with exactly two resets per period is
/// computed by shooting (`TwoReset`, sine references only).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum ResetLaw {
    #[default]
    Exact,
    Dwell {
        tau_s: f64,
    },
    Sampled {
        f_s_hz: f64,
    },
    TwoReset,
}

impl ResetLaw {
    /// Parse the CLI form: `exact`, `dwell:SECONDS`, `sampled:HZ`, `two-reset`.
    pub fn parse(s: &str) -> Result<Self> {
        let bad = || {
            Error::Infeasible(format!(
                "unknown reset law '{s}' (use exact, dwell:SECONDS, sampled:HZ or two-reset)"
            ))
        };
        match s {
            "exact" => Ok(ResetLaw::Exact),
            "two-reset" => Ok(ResetLaw::TwoReset),
            _ => {
                let (name, val) = s.split_once(':').ok_or_else(bad)?;
                let v: f64 = val.parse().map_err(|_| bad())?;
                match name {
                    "dwell" => ResetLaw::Dwell { tau_s: v }.validated(),
                    "sampled" => ResetLaw::Sampled { f_s_hz: v }.validated(),
                    _ => Err(bad()),
                }
            }
        }
    }

    /// The law with its parameter checked: τ > 0 finite; f_s within the frequency range.
    pub fn validated(self) -> Result<Self> {
        match self {
            ResetLaw::Dwell { tau_s } => {
                positive("dwell time τ (s)", tau_s)?;
            }
            ResetLaw::Sampled { f_s_hz } => {
                frequency("sampling rate f_s", f_s_hz * std::f64::consts::TAU)?;
            }
            ResetLaw::Exact | ResetLaw::TwoReset => {}
        }
        Ok(self)
    }

    /// The CLI form.
    pub fn label(&self) -> String {
        match self {
            ResetLaw::Exact => "exact".into(),
            ResetLaw::Dwell { tau_s } => format!("dwell:{tau_s}"),
            ResetLaw::Sampled { f_s_hz } => format!("sampled:{f_s_hz}"),
            ResetLaw::TwoReset => "two-reset".into(),
        }
    }
}

/// Options of a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    pub reference: Reference,
    pub t_end: f64,
    pub law: ResetLaw,
    /// Number of uniform output samples (plots need bounded series).
    pub samples: usize,
    /// Integration step Δ between crossing checks (s); `None`: chosen from the loop and reference.
    pub max_step: Option<f64>,
    /// The run stops with a message beyond this many resets (Zeno / chattering guard).
    pub max_resets: usize,
    /// Harmonics of e to report with the steady state (n = 1 … harmonics; 0: none).
    pub harmonics: usize,
}

impl SimOptions {
    pub fn new(reference: Reference, t_end: f64, law: ResetLaw) -> Self {
        Self {
            reference,
            t_end,
            law,
            samples: 4000,
            max_step: None,
            max_resets: 200_000,
            harmonics: 0,
        }
    }

    /// Check every option against the work budgets, so that no run can take more than seconds:
    /// t_end finite and > 0, at most [`MAX_PERIODS`] periods, [`MAX_SAMPLES`] samples and
    /// [`MAX_RESETS`] resets; the reset law's parameter in range; a sampling period shorter than
    /// the run. (The step budget [`MAX_STEPS`] is checked when the step is known.)
    pub fn validate(&self) -> Result<()> {
        positive("t_end (s)", self.t_end)?;
        for &(a, w, p) in &self.reference.sines {
            reference::amplitude("amplitude", a)?;
            frequency("reference frequency", w)?;
            crate::error::finite("phase", p)?;
        }
        reference::amplitude("step amplitude", self.reference.constant)?;
        if !(2..=MAX_SAMPLES).contains(&self.samples) {
            return Err(Error::Parameter {
                name: "output sample count",
                requirement: "must lie in 2 … 1000000",
                value: self.samples as f64,
            });
        }
        if let Some(t) = self.reference.period() {
            let periods = self.t_end / t;
            if periods > MAX_PERIODS {
                return Err(Error::Budget {
                    what: "the run",
                    value: periods,
                    unit: "reference periods",
                    limit: MAX_PERIODS,
                    hint: "shorten t_end (the steady state needs a few periods, not millions)",
                });
            }
        }
        let n_out = self.t_end / engine::output_dt(self);
        if n_out > 2.0 * MAX_SAMPLES as f64 {
            return Err(Error::Budget {
                what: "the output",
                value: n_out,
                unit: "samples",
                limit: 2.0 * MAX_SAMPLES as f64,
                hint: "shorten t_end",
            });
        }
        if self.max_resets == 0 || self.max_resets > MAX_RESETS {
            return Err(Error::Parameter {
                name: "reset cap",
                requirement: "must lie in 1 … 10000000",
                value: self.max_resets as f64,
            });
        }
        if self.harmonics > MAX_HARMONICS {
            return Err(Error::Parameter {
                name: "number of harmonics of e",
                requirement: "must be at most 99",
                value: self.harmonics as f64,
            });
        }
        if let Some(step) = self.max_step {
            positive("integration step (s)", step)?;
        }
        if let ResetLaw::Sampled { f_s_hz } = self.law.validated()? {
            if 1.0 / f_s_hz > self.t_end {
                return Err(Error::Parameter {
                    name: "sampling rate f_s (Hz)",
                    requirement: "must give at least one sample in the run (f_s ≥ 1/t_end)",
                    value: f_s_hz,
                });
            }
        }
        Ok(())
    }
}

/// How the two-reset orbit was chosen (MATH.md "Closed loop"): every root of e(t₁) = 0 found over
/// a half period, the one used and by which rule, and whether its e crosses zero between resets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TwoResetReport {
    /// Number of roots found.
    pub roots: usize,
    /// Every root t₁ (s) in [0, T/2).
    pub roots_s: Vec<f64>,
    pub chosen_t1_s: f64,
    /// e has no zero crossing strictly between the orbit's resets.
    pub valid: bool,
    pub rule: String,
}

/// Result of a simulation: uniform samples of r, e, u (plant input in closed loop, element output
/// in open loop), y, the resetting state, every reset instant, and the steady-state metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimResult {
    pub t: Vec<f64>,
    pub r: Vec<f64>,
    pub e: Vec<f64>,
    pub u: Vec<f64>,
    pub y: Vec<f64>,
    /// The element's resetting state x₂ (empty without one).
    pub x_reset: Vec<f64>,
    pub resets_s: Vec<f64>,
    /// Exact steady-state metrics; `None` for a stopped run, a step, or a run shorter than one
    /// period.
    pub steady_state: Option<SteadyState>,
    /// Why the run stopped early (chattering or Zeno guard, unstable loop), if it did.
    pub stopped: Option<String>,
    /// For `two-reset`: the roots, the choice and its validity.
    pub two_reset: Option<TwoResetReport>,
    /// For `two-reset`: whether e has no extra zero crossing between the two resets (the same as
    /// `two_reset.valid`).
    pub two_reset_valid: Option<bool>,
    pub law: String,
    /// The rightmost pole of the base-linear loop (rad/s) when it is in the closed right half
    /// plane: the loop without resets is unstable.
    pub unstable_pole: Option<Complex64>,
}

impl SimResult {
    /// Overshoot, rise and settling time, peak control input (for a step reference).
    pub fn step_metrics(&self) -> StepMetrics {
        step_metrics(&self.t, &self.r, &self.y, &self.u)
    }
}

/// Closed-loop simulation of a design (Fig. closed-loop), from the base-linear steady state of a
/// sine reference (so a linear loop is periodic from t = 0) or from rest for a step.
pub fn simulate_closed_loop(design: &BuiltDesign, opts: &SimOptions) -> Result<SimResult> {
    opts.validate()?;
    let cl = design.closed_loop()?;
    let hybrid = Hybrid::closed_loop(&cl, design.element.as_ref(), &opts.reference)?;
    let step_hint = 1.0 / (200.0 * design.w_c / (2.0 * std::f64::consts::PI));
    run(&hybrid, opts, step_hint)
}

/// Open-loop simulation: the element alone driven by r (then e = r and u is its output).
pub fn simulate_open_loop(element: &ResetElement, opts: &SimOptions) -> Result<SimResult> {
    opts.validate()?;
    let hybrid = Hybrid::open_loop(element, &opts.reference)?;
    run(&hybrid, opts, f64::INFINITY)
}

/// The rightmost eigenvalue of the loop block of M (the base-linear loop, A_ρ = I) when its real
/// part is ≥ 0 (relative to its size; a pure integrator of the reference generator is excluded).
fn unstable_pole(hybrid: &Hybrid) -> Result<Option<Complex64>> {
    let a = hybrid.m.view((0, 0), (hybrid.n_x, hybrid.n_x)).into_owned();
    let poles = crate::lti::eigenvalues(&a)?;
    Ok(poles
        .into_iter()
        .filter(|p| p.re > 1e-9 * p.norm().max(1e-12))
        .max_by(|a, b| a.re.total_cmp(&b.re)))
}

fn run(hybrid: &Hybrid, opts: &SimOptions, step_hint: f64) -> Result<SimResult> {
    let period = opts.reference.period();
    let pole = unstable_pole(hybrid)?;
    let mut step = opts.max_step.unwrap_or(step_hint);
    if let Some(t) = period {
        step = step.min(t / 400.0);
    }
    step = step.min(opts.t_end / 50.0);
    let mut run = match opts.law {
        ResetLaw::TwoReset => two_reset::run(hybrid, opts, step)?,
        _ => simulate_hybrid(hybrid, opts, step)?,
    };
    if let Some(p) = pole {
        let where_ = format!(
            "the base-linear loop (no resets) has a pole at s = {:.4e} {} {:.4e}j rad/s",
            p.re,
            if p.im < 0.0 { '-' } else { '+' },
            p.im.abs()
        );
        run.stopped = Some(match (run.stopped.take(), opts.law) {
            (Some(msg), _) if msg.starts_with("unstable") => format!("{msg}; {where_}"),
            (Some(msg), _) => format!("{msg}; note: {where_}"),
            (None, ResetLaw::TwoReset) => format!(
                "unstable: {where_}, so the two-reset orbit found by shooting need not attract anything"
            ),
            // The resets kept the state bounded over the run although the base-linear loop is
            // unstable: report it, do not call the run a steady state.
            (None, _) => format!(
                "unstable base-linear loop: {where_}; the state stayed bounded over this run, but no steady state is claimed"
            ),
        });
    }
    let steady = if run.stopped.is_some() {
        None
    } else {
        run.steady.take()
    };
    let two_reset_valid = run.two_reset.as_ref().map(|r| r.valid);
    Ok(SimResult {
        t: run.t,
        r: run.r,
        e: run.e,
        u: run.u,
        y: run.y,
        x_reset: run.x_reset,
        resets_s: run.resets,
        steady_state: steady,
        stopped: run.stopped,
        two_reset: run.two_reset,
        two_reset_valid,
        law: opts.law.label(),
        unstable_pole: pole,
    })
}

#[cfg(test)]
mod tests;
