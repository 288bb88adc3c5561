//! Steady-state and step-response metrics (MATH.md "Metrics").

use serde::{Deserialize, Serialize};

use super::HybridRun;

/// Metrics over the last whole periods of a run with a periodic reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// RMS of e over whole periods.
    pub rms: f64,
    /// ∫|e| dt over one period (averaged over the periods used).
    pub iae_per_period: f64,
    pub resets_per_period: f64,
    /// e repeats from one period to the next to 10⁻⁶ of its peak.
    pub periodic: bool,
    pub periods_used: usize,
    /// Start of the analysed window (s).
    pub window_start_s: f64,
}

/// Analyse the second half of the run (at least the last period), on the sample grid, which divides
/// the period: the mean over whole periods of uniform samples is the trapezoid rule of a periodic
/// function, spectrally accurate for smooth e.
pub fn steady_state(run: &HybridRun, period: f64) -> SteadyState {
    let m = (period / run.dt_out).round().max(1.0) as usize;
    let len = run.e.len();
    let whole = if len > 0 { (len - 1) / m } else { 0 };
    let periods = (whole / 2).max(1);
    let j_end = whole * m;
    let j0 = j_end.saturating_sub(periods * m);
    let window = &run.e[j0..j_end.min(len)];
    let count = window.len().max(1) as f64;
    let rms = (window.iter().map(|e| e * e).sum::<f64>() / count).sqrt();
    let iae = window.iter().map(|e| e.abs()).sum::<f64>() / count * period;
    let (t0, t1) = (j0 as f64 * run.dt_out, j_end as f64 * run.dt_out);
    let resets = run.resets.iter().filter(|&&t| t >= t0 && t < t1).count();
    let peak = window.iter().fold(0.0f64, |a, e| a.max(e.abs()));
    let periodic = j0 >= m
        && (j0..j_end.min(len)).all(|j| (run.e[j] - run.e[j - m]).abs() <= 1e-6 * peak + 1e-300);
    SteadyState {
        rms,
        iae_per_period: iae,
        resets_per_period: resets as f64 / periods as f64,
        periodic,
        periods_used: periods,
        window_start_s: t0,
    }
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
