//! Units at the edges of the core: Hz ↔ rad/s, decibels, and logarithmic frequency grids.
//!
//! Inside the core every frequency is in rad/s; users (design JSON, CLI flags, app sliders) give
//! Hz. This module is the one place where the factor 2π per Hz, the 20 log₁₀ of a gain and the
//! geometric grids of the sweeps are written, so a plot, a table and a test all use the same ones.

use crate::error::{frequencies, Result};

/// rad/s per Hz: ω = 2π f.
pub const RAD_PER_HZ: f64 = std::f64::consts::TAU;

/// ω (rad/s) of a frequency in Hz.
pub fn hz_to_rad_s(f_hz: f64) -> f64 {
    RAD_PER_HZ * f_hz
}

/// f (Hz) of an angular frequency in rad/s.
pub fn rad_s_to_hz(w: f64) -> f64 {
    w / RAD_PER_HZ
}

/// A list of frequencies in Hz as rad/s, unchecked (for lists the caller built).
pub fn hz_list_to_rad_s(f_hz: &[f64]) -> Vec<f64> {
    f_hz.iter().map(|&f| hz_to_rad_s(f)).collect()
}

/// A list of angular frequencies (rad/s) in Hz.
pub fn rad_s_list_to_hz(w: &[f64]) -> Vec<f64> {
    w.iter().map(|&x| rad_s_to_hz(x)).collect()
}

/// A user's list of frequencies in Hz as rad/s, checked by the core's rules for a frequency list
/// (non-empty, every entry finite and inside the accepted range); `name` goes into the message.
pub fn checked_hz_list(name: &'static str, f_hz: &[f64]) -> Result<Vec<f64>> {
    let w = hz_list_to_rad_s(f_hz);
    frequencies(name, &w)?;
    Ok(w)
}

/// Smallest gain [`db`] resolves: 10⁻³⁰⁰ (−6000 dB), so an exact zero stays finite on a plot.
pub const DB_FLOOR_GAIN: f64 = 1e-300;

/// A gain in decibels, 20 log₁₀|g|, floored at [`DB_FLOOR_GAIN`]; NaN stays NaN (a floor would
/// turn a failed computation into a finite, plausible −6000 dB).
pub fn db(gain: f64) -> f64 {
    if gain.is_nan() {
        return f64::NAN;
    }
    20.0 * gain.abs().max(DB_FLOOR_GAIN).log10()
}

/// The gain of a level in decibels, 10^(dB/20).
pub fn db_to_gain(level_db: f64) -> f64 {
    10f64.powf(level_db / 20.0)
}

/// The k-th of `n` logarithmically spaced points from `lo` to `hi` (both > 0; k = 0 gives `lo`,
/// k = n − 1 gives `hi`; n = 1 gives `lo`). For grids that are walked rather than stored.
pub fn log_point(lo: f64, hi: f64, k: usize, n: usize) -> f64 {
    if n < 2 {
        return lo;
    }
    if k + 1 == n {
        return hi;
    }
    lo * (hi / lo).powf(k as f64 / (n - 1) as f64)
}

/// `n` logarithmically spaced points from `lo` to `hi` inclusive (numpy's `geomspace`).
pub fn log_space(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| log_point(lo, hi, k, n)).collect()
}

/// Logarithmically spaced points from `lo` to `hi` inclusive with at least `per_decade` points per
/// decade (the count rounded up, never fewer than two).
pub fn log_space_per_decade(lo: f64, hi: f64, per_decade: usize) -> Vec<f64> {
    log_space(lo, hi, points_for_decades(lo, hi, per_decade))
}

/// How many points [`log_space_per_decade`] uses.
pub fn points_for_decades(lo: f64, hi: f64, per_decade: usize) -> usize {
    let decades = (hi / lo).log10().abs();
    // The tolerance keeps an exact number of decades (log₁₀ 10⁷ = 7.000000000000001) at its count.
    let steps = (decades * per_decade as f64 - 1e-9).ceil();
    if steps.is_finite() {
        (steps as usize).max(1) + 1
    } else {
        2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hz_and_rad_s_are_inverse_and_two_pi_apart() {
        // One hertz is one revolution per second: 2π rad/s.
        assert!((hz_to_rad_s(1.0) - 2.0 * std::f64::consts::PI).abs() < 1e-15);
        for f in [1e-6, 0.8, 150.0, 1e9] {
            assert!((rad_s_to_hz(hz_to_rad_s(f)) / f - 1.0).abs() < 1e-15);
        }
        assert_eq!(rad_s_list_to_hz(&hz_list_to_rad_s(&[2.0, 4.0])), [2.0, 4.0]);
    }

    #[test]
    fn checked_lists_follow_the_core_rules() {
        assert!(checked_hz_list("frequency list", &[]).is_err());
        assert!(checked_hz_list("frequency list", &[1.0, -1.0]).is_err());
        assert!(checked_hz_list("frequency list", &[f64::NAN]).is_err());
        let w = checked_hz_list("frequency list", &[0.5, 2.0]).unwrap();
        assert!((w[1] - 4.0 * std::f64::consts::PI).abs() < 1e-15);
    }

    #[test]
    fn decibels() {
        assert!((db(10.0) - 20.0).abs() < 1e-12);
        assert!((db(0.5) + 6.020599913279624).abs() < 1e-12);
        assert!((db(-100.0) - 40.0).abs() < 1e-12);
        assert_eq!(db(0.0), -6000.0);
        assert!(db(f64::NAN).is_nan());
        assert!((db_to_gain(db(3.7)) / 3.7 - 1.0).abs() < 1e-14);
    }

    #[test]
    fn log_grids_are_geometric_and_hit_both_ends() {
        let g = log_space(0.1, 1000.0, 5);
        for (k, x) in g.iter().enumerate() {
            let expect = 10f64.powi(k as i32 - 1);
            assert!((x / expect - 1.0).abs() < 1e-14, "{k}: {x}");
        }
        assert_eq!(*g.last().unwrap(), 1000.0);
        assert_eq!(log_space(2.0, 3.0, 1), [2.0]);
        assert!(log_space(2.0, 3.0, 0).is_empty());
        // 7 decades at 50 per decade: 350 steps, 351 points.
        assert_eq!(points_for_decades(1e-2, 1e5, 50), 351);
        let p = log_space_per_decade(1.0, 100.0, 3);
        assert_eq!(p.len(), 7);
        assert!((p[3] / 10.0 - 1.0).abs() < 1e-14);
        assert_eq!(log_point(1.0, 100.0, 6, 7), 100.0);
    }
}
