//! σ_t and σ_d against an independent evaluation: the toolbox's sampled algorithm, written here
//! on N uniform samples of the predicted trigger (library sines, finite differences), which must
//! converge to the root-found values as N grows; and the closed forms where the trigger is known.

use std::f64::consts::PI;

use num_complex::Complex64;

use super::tests::{built, built_with, direct, log_grid_hz};
use super::*;
use crate::design::Override;
use crate::presets;

/// The toolbox's σ_t, σ_d and zeros per half period on `n` samples of one period (its
/// `computePseudoSens_SF_withMetrics`, re-derived: q₁'s maximum and minimum bound the window; a
/// zero is a sign change between samples; stationary points are sign changes of the central
/// difference). Returns (σ_t, σ_d or None, zeros in the window).
fn sampled(orders: &[usize], c: &[Complex64], n: usize) -> (f64, Option<f64>, usize) {
    let h = 2.0 * PI / n as f64;
    let q: Vec<f64> = (0..n).map(|i| direct(orders, c, i as f64 * h)).collect();
    let q1: Vec<f64> = (0..n)
        .map(|i| direct(&[1], &c[..1], i as f64 * h))
        .collect();
    let arg = |v: &[f64], max: bool| {
        (0..n)
            .max_by(|&i, &j| {
                let (a, b) = if max { (v[i], v[j]) } else { (-v[i], -v[j]) };
                a.total_cmp(&b)
            })
            .unwrap()
    };
    let (i1, i2) = (arg(&q1, true), arg(&q1, false));
    let (lo, hi) = (i1.min(i2), i1.max(i2));
    let sign_changes = |v: &[f64], lo: usize, hi: usize| -> Vec<usize> {
        (lo + 1..hi)
            .filter(|&i| (v[i] > 0.0) != (v[i - 1] > 0.0))
            .collect()
    };
    let nominal = sign_changes(&q1, lo, hi)[0];
    let zeros = sign_changes(&q, lo, hi);
    let all: Vec<usize> = zeros.iter().copied().chain([nominal]).collect();
    let (zmin, zmax) = (*all.iter().min().unwrap(), *all.iter().max().unwrap());
    let sigma_t = (zmax - zmin) as f64 / (n as f64 / 2.0) * 100.0;
    let q_inf = q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let at = |i: usize| q[(i + n) % n];
    let d = |i: usize| 0.5 * (at(i + 1) - at(i - 1 + n));
    let dd = |i: usize| at(i + 1) - 2.0 * at(i) + at(i - 1 + n);
    let stationary = |lo: usize, hi: usize| -> Vec<usize> {
        (lo.max(1)..=hi)
            .filter(|&i| (d(i) > 0.0) != (d(i - 1) > 0.0))
            .collect()
    };
    let sigma_d = if zeros.len() > 1 {
        let d1 = |i: usize| q1[(i + 1) % n] - q1[(i + n - 1) % n];
        stationary(zmin, zmax)
            .into_iter()
            .filter(|&i| q[i] * dd(i) < 0.0 && d1(i) * dd(i) > 0.0)
            .map(|i| q[i].abs())
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))
            .map(|v| 100.0 * (1.0 + v / q_inf))
    } else {
        let (j1, j2) = (arg(&q, true), arg(&q, false));
        let near = stationary(j1.min(j2), j1.max(j2))
            .into_iter()
            .filter(|&i| q[i] * dd(i) > 0.0)
            .map(|i| q[i].abs())
            .fold(f64::INFINITY, f64::min);
        Some(if near.is_finite() {
            100.0 * (1.0 - near / q_inf)
        } else {
            0.0
        })
    };
    (sigma_t, sigma_d, zeros.len())
}

/// Triggers of the toolbox's worked example (mild and aggressive PI + CgLp, the latter with a
/// C_s) and of the paper's loops over 1 … 2000 Hz, 31 harmonics.
fn triggers() -> Vec<(String, f64, Vec<usize>, Vec<Complex64>)> {
    let mut out = Vec::new();
    for name in [
        "toolbox-cglp",
        "toolbox-aggressive",
        "toolbox-aggressive-cs",
        "set1-fosre",
    ] {
        let b = built(name);
        let lure = LureForm::from_design(&b).unwrap();
        let w = log_grid_hz(1.0, 2000.0, 8);
        let r = hosisf(&lure, &w, 31).unwrap();
        for (k, &wk) in w.iter().enumerate() {
            out.push((
                name.to_string(),
                wk,
                r.orders(),
                trigger_harmonics(&lure, &r, k),
            ));
        }
    }
    out
}

#[test]
fn no_reset_gives_a_sinusoidal_trigger_and_zero_sigmas() {
    // A_ρ = I: only the first harmonic, q = q₁: its one zero is the nominal one.
    for name in ["set1-fosre", "fore", "sore"] {
        let b = built_with(name, Override::Gamma(1.0));
        let lure = LureForm::from_design(&b).unwrap();
        let w = log_grid_hz(0.5, 500.0, 7);
        let r = hosisf(&lure, &w, 15).unwrap();
        for (k, rel) in reliability(&lure, &r).into_iter().enumerate() {
            assert!(rel.sigma_t_percent.unwrap().abs() < 1e-12, "{name} {k}");
            assert_eq!(rel.sigma_d_percent, Ok(0.0), "{name} {k}");
            assert_eq!(rel.crossings_per_half_period, 1);
            assert_eq!(r.predicted_crossings_per_period[k], 2);
            assert!(r.sigma2_percent[k].abs() < 1e-12);
        }
    }
}

#[test]
fn a_pure_third_harmonic_moves_the_zero_by_its_closed_form() {
    // q = cos φ + a cos 3φ has its zero at π/2 exactly; a third harmonic in quadrature moves
    // it to the root of cos φ + a sin 3φ, found here by bisection.
    let orders = [1, 3];
    let c = [Complex64::new(0.0, 1.0), Complex64::new(0.0, 0.1)];
    let r = trigger_reliability(&orders, &c);
    assert!(r.sigma_t_percent.unwrap() < 1e-13);
    assert_eq!(r.crossings_per_half_period, 1);
    // cos φ + 0.1 sin 3φ: zero where cos φ = −0.1 sin 3φ, by bisection here.
    let c = [Complex64::new(0.0, 1.0), Complex64::new(0.1, 0.0)];
    let f = |x: f64| x.cos() + 0.1 * (3.0 * x).sin();
    let (mut lo, mut hi) = (1.0, 2.5);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if f(m) > 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    let r = trigger_reliability(&orders, &c);
    let expect = 100.0 * (lo - 0.5 * PI).abs() / PI;
    assert!((r.sigma_t_percent.unwrap() - expect).abs() < 1e-12);
}

#[test]
fn sampled_evaluation_converges_to_the_root_found_values() {
    let (mut multi, mut near_miss) = (0, 0);
    for (name, w, orders, c) in triggers() {
        let exact = trigger_reliability(&orders, &c);
        let (st, sd) = (exact.sigma_t_percent.unwrap(), exact.sigma_d_percent);
        for n in [2_000, 20_000, 200_000] {
            let (t, d, zeros) = sampled(&orders, &c, n);
            // A zero or the nominal zero is off by less than one sample (2π/n): σ_t by at most
            // two samples of 200/n % each.
            let bound = 2.0 * 200.0 / n as f64 + 1e-9;
            assert!(
                (t - st).abs() <= bound,
                "{name} {w}: σ_t {t} vs {st}, n {n}"
            );
            if n == 200_000 {
                assert_eq!(zeros, exact.crossings_per_half_period, "{name} {w}");
                match (d, sd) {
                    (Some(d), Ok(e)) => {
                        // An extremum's value on samples is off by ≤ B₂h²/8 relative to q_∞.
                        assert!((d - e).abs() < 1e-3, "{name} {w}: σ_d {d} vs {e}");
                        if e > 0.0 && e < 100.0 {
                            near_miss += 1;
                        }
                    }
                    (None, Err(SigmaAbsent::NoOpposingExtremum)) => {}
                    other => panic!("{name} {w}: {other:?}"),
                }
                if exact.crossings_per_half_period > 1 {
                    multi += 1;
                }
            }
        }
    }
    // The grid holds both regimes, or the test would not test them.
    assert!(
        multi > 0 && near_miss > 0,
        "multi {multi}, near-miss {near_miss}"
    );
}

#[test]
fn crossings_agree_with_the_prediction_and_every_number_is_finite_or_absent() {
    for name in presets::names() {
        let b = presets::preset(name).unwrap().build().unwrap();
        let Ok(lure) = LureForm::from_design(&b) else {
            continue;
        };
        let w = log_grid_hz(0.5, 1000.0, 9);
        let Ok(r) = hosisf(&lure, &w, 15) else {
            continue;
        };
        for (k, rel) in reliability(&lure, &r).into_iter().enumerate() {
            assert_eq!(
                2 * rel.crossings_per_half_period,
                r.predicted_crossings_per_period[k],
                "{name} at {} rad/s",
                w[k]
            );
            for v in [rel.sigma_t_percent, rel.sigma_d_percent]
                .into_iter()
                .flatten()
            {
                assert!(v.is_finite() && v >= 0.0, "{name}: {v}");
            }
            assert!(rel.sigma_t_percent.is_ok(), "{name}: {rel:?}");
        }
    }
}

#[test]
fn sigma_d_tells_one_clean_crossing_from_extra_ones() {
    // q = cos φ + a cos 3φ: near π/2, q ≈ (3a − 1)(φ − π/2). For a < 1/3 one zero and no extremum
    // inside (q′ = 0 needs sin²φ = (1 + 9a)/(12a) ≤ 1); for a = 1/2 the zeros are π/2 and
    // π/2 ± π/6, with a hump against q₁'s slope between them: σ_d > 100, σ_t = 100/3.
    let orders = [1, 3];
    for (a, extra) in [(0.1, false), (0.3, false), (0.5, true), (0.8, true)] {
        let c = [Complex64::new(0.0, 1.0), Complex64::new(0.0, a)];
        let r = trigger_reliability(&orders, &c);
        let d = r.sigma_d_percent.unwrap();
        assert_eq!(r.crossings_per_half_period > 1, extra, "a = {a}");
        assert_eq!(d > 100.0, extra, "a = {a}: σ_d {d}");
        if !extra {
            assert_eq!(d, 0.0);
        }
        if a == 0.5 {
            assert!((r.sigma_t_percent.unwrap() - 100.0 / 3.0).abs() < 1e-12);
        }
    }
    // A vanishing first harmonic has no nominal instant.
    let r = trigger_reliability(&orders, &[Complex64::ZERO, Complex64::new(1.0, 0.0)]);
    assert_eq!(r.sigma_t_percent, Err(SigmaAbsent::NoFirstHarmonic));
}

#[test]
fn a_measured_plant_gives_the_models_sigmas_within_its_interpolation() {
    // The toolbox's aggressive loop with its plant e^{−sτ}/s² as 5,000 log-spaced FRF points
    // (0.01 Hz … 100 kHz: the spline's error is ~1e-8 there): σ_t and σ_d as the model's, every
    // number finite or absent with a reason.
    use crate::catalogue::FactorSpec;
    use crate::design::Block;
    use crate::frf::FrfData;
    let design = presets::preset("toolbox-aggressive-cs").unwrap();
    let n = 5000;
    let f_hz: Vec<f64> = (0..n)
        .map(|k| 0.01 * 1e7f64.powf(k as f64 / (n - 1) as f64))
        .collect();
    let values = f_hz
        .iter()
        .map(|&f| {
            let s = Complex64::new(0.0, 2.0 * PI * f);
            (-s * 0.5e-3).exp() / (s * s)
        })
        .collect();
    let data = FrfData::new("mass+delay", f_hz, values).unwrap();
    let measured = design
        .with_plant(Block::of(FactorSpec::Frf(data)))
        .unwrap()
        .build()
        .unwrap();
    let model = design.build().unwrap();
    let w = log_grid_hz(2.0, 900.0, 25);
    let rel = |b: &crate::design::BuiltDesign| {
        let lure = LureForm::from_design(b).unwrap();
        reliability(&lure, &hosisf(&lure, &w, 31).unwrap())
    };
    let (a, b) = (rel(&model), rel(&measured));
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(
            x.crossings_per_half_period, y.crossings_per_half_period,
            "{k}"
        );
        for (p, q) in [
            (x.sigma_t_percent, y.sigma_t_percent),
            (x.sigma_d_percent, y.sigma_d_percent),
        ] {
            match (p, q) {
                (Ok(p), Ok(q)) => assert!((p - q).abs() < 1e-4, "{k}: {p} vs {q}"),
                (Err(p), Err(q)) => assert_eq!(p, q),
                other => panic!("{k}: {other:?}"),
            }
        }
    }
}
