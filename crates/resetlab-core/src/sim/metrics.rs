//! Steady-state and step-response metrics (docs/conventions.md "Metrics").

use serde::{Deserialize, Serialize};

use num_complex::Complex64;

/// Metrics over the last whole periods of a run with a periodic reference, computed exactly from
/// the piecewise-exact solution (integrals over every flow piece, see `integrals`), so they do not
/// depend on the number of output samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// RMS of e over whole periods.
    pub rms: f64,
    /// ∫|e| dt over one period (averaged over the periods used).
    pub iae_per_period: f64,
    /// max |e(t)| over the window (extrema located where de/dt = 0).
    pub max_abs: f64,
    pub resets_per_period: f64,
    /// The state repeats from one period boundary to the next to 10⁻⁶ of its size.
    pub periodic: bool,
    pub periods_used: usize,
    /// Start of the analysed window (s).
    pub window_start_s: f64,
    /// The reference period T (s).
    pub period_s: f64,
    /// Harmonics E_n of e over the window, n = 1, 2, … (as many as `SimOptions::harmonics`):
    /// e ≈ Σ |E_n| sin(nωt + ∠E_n), the HOSIDF convention.
    #[serde(skip)]
    pub harmonics: Vec<Complex64>,
}

/// Step-response figures of merit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepMetrics {
    pub overshoot_percent: f64,
    /// 10 % → 90 % of the reference (s); `None` if never reached.
    pub rise_time_s: Option<f64>,
    /// Last exit from the ±2 % band (s); `None` if it never settles within the run.
    pub settling_time_s: Option<f64>,
    pub peak_control_input: f64,
}

/// Step metrics from uniform samples t, r (constant), y and the control input u.
pub fn step_metrics(t: &[f64], r: &[f64], y: &[f64], u: &[f64]) -> StepMetrics {
    let target = r.last().copied().unwrap_or(0.0);
    let scale = if target != 0.0 { target } else { 1.0 };
    let yn: Vec<f64> = y.iter().map(|y| y / scale).collect();
    let peak = yn.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let cross = |level: f64| -> Option<f64> {
        yn.windows(2).enumerate().find_map(|(i, w)| {
            (w[0] < level && w[1] >= level).then(|| {
                let f = (level - w[0]) / (w[1] - w[0]);
                t[i] + f * (t[i + 1] - t[i])
            })
        })
    };
    let rise = match (cross(0.1), cross(0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let last_out = yn.iter().rposition(|y| (y - 1.0).abs() > 0.02);
    let settling = match last_out {
        None => Some(0.0),
        Some(i) if i + 1 < yn.len() => Some(t[i + 1]),
        Some(_) => None,
    };
    StepMetrics {
        overshoot_percent: ((peak - 1.0) * 100.0).max(0.0),
        rise_time_s: rise,
        settling_time_s: settling,
        peak_control_input: u.iter().fold(0.0f64, |a, u| a.max(u.abs())),
    }
}
