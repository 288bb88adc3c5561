//! Exact hybrid time simulation (MATH.md "Closed loop", "Metrics").
//!
//! Between resets the element (or the closed loop) together with the reference generator is a
//! linear autonomous system ż = M z, propagated by matrix exponentials, never by a time-stepping
//! integrator. Zero crossings of the reset element's input are located on the exact flow by
//! bisection with precomputed exponentials e^{MΔ/2^k} (to Δ·2⁻⁴⁵ s), with a grazing check so two
//! crossings inside one step are not missed. The reset laws of MATH.md decide what a crossing does.

mod engine;
mod metrics;
pub mod orbit;
mod reference;
mod two_reset;

pub use engine::{simulate_hybrid, Hybrid, HybridRun};
pub use metrics::{steady_state, step_metrics, SteadyState, StepMetrics};
pub use orbit::{open_loop_orbit, orbit_harmonics, orbit_samples, OrbitSamples, PeriodicOrbit};
pub use reference::Reference;

use serde::{Deserialize, Serialize};

use crate::design::BuiltDesign;
use crate::element::ResetElement;
use crate::error::{positive, Error, Result};

/// What a zero crossing of e does (MATH.md): every crossing resets (`Exact`); crossings within τ
/// of the last reset are ignored (`Dwell`); a digital controller resets when sign e[k] ≠ sign e[k−1]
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
                    "dwell" => Ok(ResetLaw::Dwell {
                        tau_s: positive("dwell time τ (s)", v)?,
                    }),
                    "sampled" => Ok(ResetLaw::Sampled {
                        f_s_hz: positive("sampling rate f_s (Hz)", v)?,
                    }),
                    _ => Err(bad()),
                }
            }
        }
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
        }
    }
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
    pub steady_state: Option<SteadyState>,
    /// Why the run stopped early (Zeno guard), if it did.
    pub stopped: Option<String>,
    /// For `two-reset`: whether e has no extra zero crossing between the two resets.
    pub two_reset_valid: Option<bool>,
    pub law: String,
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
    let cl = design.closed_loop()?;
    let hybrid = Hybrid::closed_loop(&cl, design.element.as_ref(), &opts.reference)?;
    let step_hint = 1.0 / (200.0 * design.w_c / (2.0 * std::f64::consts::PI));
    run(&hybrid, opts, step_hint)
}

/// Open-loop simulation: the element alone driven by r (then e = r and u is its output).
pub fn simulate_open_loop(element: &ResetElement, opts: &SimOptions) -> Result<SimResult> {
    let hybrid = Hybrid::open_loop(element, &opts.reference)?;
    run(&hybrid, opts, f64::INFINITY)
}

fn run(hybrid: &Hybrid, opts: &SimOptions, step_hint: f64) -> Result<SimResult> {
    positive("t_end (s)", opts.t_end)?;
    if opts.samples < 2 {
        return Err(Error::Empty("output sample count"));
    }
    let period = opts.reference.period();
    let run = match opts.law {
        ResetLaw::TwoReset => two_reset::run(hybrid, opts)?,
        _ => {
            let mut step = opts.max_step.unwrap_or(step_hint);
            if let Some(t) = period {
                step = step.min(t / 400.0);
            }
            step = step.min(opts.t_end / 50.0);
            simulate_hybrid(hybrid, opts, step)?
        }
    };
    let steady = period.map(|t| steady_state(&run, t));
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
        two_reset_valid: run.two_reset_valid,
        law: opts.law.label(),
    })
}

#[cfg(test)]
mod tests;
