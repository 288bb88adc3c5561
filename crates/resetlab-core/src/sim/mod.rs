//! Exact hybrid time simulation (docs/conventions.md "Closed loop", "Metrics").
//!
//! Between resets the element (or the closed loop) together with the reference generator is a
//! linear autonomous system ż = M z, propagated by matrix exponentials, never by a time-stepping
//! integrator. Zero crossings of the trigger (the reset element's input e, or q = C_s v with a
//! shaping filter in the trigger path: docs/conventions.md "HOSIDF with a shaping filter") are
//! bracketed on steps of Δ (with a grazing check so two crossings inside one step are not
//! missed), located on the trigger's Chebyshev series on the step and polished by Newton on the
//! exact flow (bisection on the exact flow when that does not settle). The reset laws of docs/conventions.md decide what a crossing does. A run is a
//! [`SimJob`] that can be advanced in slices; [`simulate_closed_loop`] runs one to completion.

mod engine;
mod flow;
mod integrals;
mod job;
mod metrics;
mod offered;
pub mod orbit;
mod reference;
mod stop;
mod two_reset;

pub use engine::{
    simulate_hybrid, Hybrid, HybridRun, GROWTH_LIMIT, MAX_STEPS, STEP_BUDGET_ORDER, ZENO_RESETS,
};
pub use integrals::MAX_HARMONICS;
pub use job::{Budget, Progress, SimJob};
pub use metrics::{step_metrics, SteadyState, StepMetrics};
pub use orbit::{
    open_loop_orbit, open_loop_orbit_shaped, orbit_harmonics, orbit_samples, OrbitSamples,
    PeriodicOrbit,
};
pub use reference::Reference;
pub use stop::StopReason;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::design::BuiltDesign;
use crate::element::ResetElement;
use crate::error::{frequency, positive, Error, Param, Result, Work};
use crate::lti::StateSpace;

/// Most output samples a run may produce (uniform samples are for plots; metrics do not use them).
pub const MAX_SAMPLES: usize = 1_000_000;
/// Most reference periods one run may cover.
pub const MAX_PERIODS: f64 = 1e5;
/// Most resets one run may take before it stops as chattering.
pub const MAX_RESETS: usize = 10_000_000;
/// Longest run (s): 10⁵ periods of the slowest reference frequency (10⁻⁶ Hz) would be 10¹¹ s. A
/// step response has no period to bound it, and beyond this the flow's exponentials of AΔ overflow
/// for every loop whose time constants lie in the frequency domain.
pub const MAX_T_END_S: f64 = 1e11;

/// What a zero crossing of the trigger (e, or C_s v with a shaping filter) does
/// (docs/conventions.md): every crossing resets (`Exact`); crossings within τ of the last reset
/// are ignored (`Dwell`); a digital controller resets when sign q\[k\] ≠ sign q\[k−1\] at rate f_s
/// (`Sampled`, in Hz); or the periodic orbit with exactly two resets per period is computed by
/// shooting (`TwoReset`, sine references only).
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
                frequency("sampling rate f_s", crate::units::hz_to_rad_s(f_s_hz))?;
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
    /// t_end finite, > 0 and at most [`MAX_T_END_S`], at most [`MAX_PERIODS`] periods, [`MAX_SAMPLES`] samples and
    /// [`MAX_RESETS`] resets; the reset law's parameter in range; a sampling period shorter than
    /// the run. (The step budget [`MAX_STEPS`] is checked when the step is known.)
    pub fn validate(&self) -> Result<()> {
        positive(Param::TEnd, self.t_end)?;
        if self.t_end > MAX_T_END_S {
            return Err(Error::Parameter {
                name: Param::TEnd,
                requirement: "must be at most 1e11 s (a step response settles within a few slowest time constants)",
                value: self.t_end,
            });
        }
        for &(a, w, p) in &self.reference.sines {
            reference::amplitude("amplitude", a)?;
            frequency("reference frequency", w)?;
            crate::error::finite("phase", p)?;
        }
        reference::amplitude("step amplitude", self.reference.constant)?;
        if !(2..=MAX_SAMPLES).contains(&self.samples) {
            return Err(Error::Parameter {
                name: Param::Samples,
                requirement: "must lie in 2 … 1000000",
                value: self.samples as f64,
            });
        }
        if let Some(t) = self.reference.period() {
            let periods = self.t_end / t;
            if periods > MAX_PERIODS {
                return Err(Error::Budget {
                    what: Work::Run,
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
                what: Work::Output,
                value: n_out,
                unit: "samples",
                limit: 2.0 * MAX_SAMPLES as f64,
                hint: "shorten t_end",
            });
        }
        if self.max_resets == 0 || self.max_resets > MAX_RESETS {
            return Err(Error::Parameter {
                name: Param::ResetCap,
                requirement: "must lie in 1 … 10000000",
                value: self.max_resets as f64,
            });
        }
        if self.harmonics > MAX_HARMONICS {
            return Err(Error::Parameter {
                name: Param::Harmonics,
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
                    name: "sampling rate f_s (Hz)".into(),
                    requirement: "must give at least one sample in the run (f_s ≥ 1/t_end)",
                    value: f_s_hz,
                });
            }
        }
        Ok(())
    }
}

/// How the two-reset orbit was chosen (docs/conventions.md "Closed loop"): every root of q(t₁) = 0
/// found over a half period (q the trigger, e without a shaping filter), the one used and by which
/// rule, and whether its q crosses zero between resets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TwoResetReport {
    /// Number of roots found.
    pub roots: usize,
    /// Every root t₁ (s) in [0, T/2).
    pub roots_s: Vec<f64>,
    pub chosen_t1_s: f64,
    /// The trigger (e without a shaping filter) has no zero crossing strictly between the
    /// orbit's resets.
    pub valid: bool,
    pub rule: String,
}

/// The signals of a run: uniform samples of r, e, u (plant input in closed loop, element output
/// in open loop), y, the resetting state and the reset element's output, and every reset instant.
/// One struct for the engine's run, the result and the CLI's output, which flatten it (the field
/// names are those the JSON prints).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Signals {
    pub t: Vec<f64>,
    pub r: Vec<f64>,
    pub e: Vec<f64>,
    pub u: Vec<f64>,
    pub y: Vec<f64>,
    /// The element's resetting state x₂ (empty without one).
    pub x_reset: Vec<f64>,
    /// The reset element's output u_R = C_R x_R + D_R e, the signal with the jumps (open loop: the
    /// same as u); empty without a reset element. Absent in results saved before it existed.
    #[serde(default)]
    pub u_r: Vec<f64>,
    pub resets_s: Vec<f64>,
}

/// Result of a simulation: its [`Signals`], u_R at each reset, the steady-state metrics and why
/// the run stopped, if it did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimResult {
    #[serde(flatten)]
    pub signals: Signals,
    /// u_R just before and just after each reset of `resets_s` (its jump exactly at the instant,
    /// which the uniform samples straddle); empty without a reset element.
    #[serde(default)]
    pub u_r_at_resets: Vec<[f64; 2]>,
    /// Exact steady-state metrics; `None` for a stopped run, a step, or a run shorter than one
    /// period.
    pub steady_state: Option<SteadyState>,
    /// Why the run stopped early (chattering or Zeno guard, unstable loop), if it did.
    pub stopped: Option<StopReason>,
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
    /// No samples yet (a job's partial result before its first step).
    pub(crate) fn empty(opts: &SimOptions) -> Self {
        Self {
            signals: Signals::default(),
            u_r_at_resets: Vec::new(),
            steady_state: None,
            stopped: None,
            two_reset: None,
            two_reset_valid: None,
            law: opts.law.label(),
            unstable_pole: None,
        }
    }

    /// Overshoot, rise and settling time, peak control input (for a step reference).
    pub fn step_metrics(&self) -> StepMetrics {
        let s = &self.signals;
        step_metrics(&s.t, &s.r, &s.y, &s.u)
    }
}

/// Closed-loop simulation of a design (Fig. closed-loop), from the base-linear steady state of a
/// sine reference (so a linear loop is periodic from t = 0) or from rest for a step: a
/// [`SimJob`] run to completion.
pub fn simulate_closed_loop(design: &BuiltDesign, opts: &SimOptions) -> Result<SimResult> {
    SimJob::closed_loop(design, opts)?.finish()
}

/// Open-loop simulation: the element alone driven by r (then e = r and u is its output).
pub fn simulate_open_loop(element: &ResetElement, opts: &SimOptions) -> Result<SimResult> {
    SimJob::open_loop(element, opts)?.finish()
}

/// Open-loop simulation with a shaping filter C_s in the trigger path (docs/conventions.md, "HOSIDF
/// with a shaping filter"): the element integrates v = r (recorded as e; u is its output) and
/// resets when q = C_s v crosses zero. C_s's states start on their sinusoidal steady state and
/// are never reset, so under a sine the resets fall at ωt = φ + kπ, φ = −∠C_s(jω), from the start.
/// `SimResult`'s metrics are of e = r, as in [`simulate_open_loop`].
pub fn simulate_open_loop_shaped(
    element: &ResetElement,
    cs: &StateSpace,
    opts: &SimOptions,
) -> Result<SimResult> {
    SimJob::open_loop_shaped(element, cs, opts)?.finish()
}

#[cfg(test)]
mod element_output_tests;
#[cfg(test)]
mod shaped_tests;
#[cfg(test)]
mod tests;
