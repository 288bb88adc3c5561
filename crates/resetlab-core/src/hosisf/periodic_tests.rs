//! Tests of the exact periodic-signal searches (maximum of |v|, zero crossings) against dense
//! sampling and analytic signals; the shared helpers are in `tests`.

use std::f64::consts::PI;

use super::tests::{built, dense_crossings, dense_max, direct, log_grid_hz, rel};
use super::*;

#[test]
fn periodic_signals_have_their_analytic_maximum_and_crossings() {
    // v = sin θ + a sin 3θ = sin θ (1 + 3a − 4a sin²θ): besides sin θ = 0 it vanishes where
    // sin²θ = (1 + 3a)/(4a), which has solutions for a > 1 or a < −1/3 (four more crossings).
    // Shifted in time by φ, which changes neither the maximum nor the crossings.
    let phi = 0.7;
    let sig = |a: f64| {
        PeriodicSignal::new(
            3.0,
            vec![1, 3],
            vec![
                Complex64::from_polar(1.0, phi),
                Complex64::from_polar(a, 3.0 * phi),
            ],
        )
        .unwrap()
    };
    for (a, crossings) in [
        (0.9, 2),
        (-0.3, 2),
        (0.5, 2),
        (0.05, 2),
        (1.1, 6),
        (-0.4, 6),
        (2.0, 6),
    ] {
        assert_eq!(sig(a).zero_crossings(), crossings, "a = {a}");
    }
    // max |(1 + 3a)s − 4a s³| over s ∈ [−1, 1]: interior at s² = (1 + 3a)/(12a) when a ≥ 1/9,
    // else |1 − a| at s = 1.
    for a in [0.05f64, 0.5, 2.0] {
        let expect = if a >= 1.0 / 9.0 {
            let s = ((1.0 + 3.0 * a) / (12.0 * a)).sqrt();
            (1.0 + 3.0 * a) * s - 4.0 * a * s * s * s
        } else {
            1.0 - a
        };
        assert!(rel(sig(a).max_abs(), expect) < 1e-14, "a = {a}");
    }
    assert!(rel(sig(0.5).rms(), (1.25f64 / 2.0).sqrt()) < 1e-15);
    let s = sig(0.5);
    assert!((s.value(0.3) - direct(&s.orders, &s.coefficients, 0.9)).abs() < 1e-15);
    assert_eq!(s.sample(8).len(), 8);
    assert!((s.period() - 2.0 * PI / 3.0).abs() < 1e-15);
}

#[test]
fn predicted_crossings_equal_a_dense_count() {
    // The paper's loops have frequencies where the prediction is not self-consistent (more than
    // two crossings of the reset input): the count must be exact there too.
    let mut over_two = 0;
    for name in ["set1-fosre", "set2-sosre", "clegg"] {
        let w = log_grid_hz(5.0, 80.0, 12);
        let r = built(name).closed_loop_hosisf(&w, 15).unwrap();
        for k in 0..w.len() {
            let y = r.predicted_reset_input(k).unwrap();
            let dense = dense_crossings(&y.orders, &y.coefficients);
            assert_eq!(r.predicted_crossings_per_period[k], dense, "{name} k={k}");
            over_two += usize::from(dense > 2);
        }
    }
    assert!(over_two >= 5, "{over_two}");
}

#[test]
fn pseudo_sensitivity_by_root_finding_equals_the_dense_maximum() {
    let mut cases = 0;
    for name in [
        "set1-fosre",
        "set2-fosre",
        "set1-sosre",
        "fig-fosre",
        "clegg",
        "gci",
        "fore",
        "sore",
    ] {
        let w = log_grid_hz(0.1, 1000.0, 9);
        let r = built(name).closed_loop_hosisf(&w, 15).unwrap();
        for k in 0..w.len() {
            let e = r.predicted_error(k).unwrap();
            let (plain, zoom) = dense_max(&e.orders, &e.coefficients);
            let rf = r.pseudo_sensitivity[k];
            // Never below a sampled value (up to rounding), and equal to the refined maximum.
            assert!(rf >= plain * (1.0 - 1e-14), "{name} k={k}: {rf} < {plain}");
            assert!(rel(rf, zoom) < 1e-9, "{name} k={k}: {rf} vs {zoom}");
            if rel(rf, plain) < 1e-9 {
                cases += 1;
            }
        }
    }
    // Where the first harmonic dominates the plain 10⁵-point maximum is within 1e-9 already.
    assert!(cases > 40, "{cases}");
    // Shapes that defeat a coarse grid: a square wave's Gibbs overshoot, two nearly equal peaks,
    // and pseudo-random phases.
    let orders: Vec<usize> = (1..=15).step_by(2).collect();
    let square: Vec<Complex64> = orders
        .iter()
        .map(|&n| Complex64::new(1.0 / n as f64, 0.0))
        .collect();
    let twin = vec![
        Complex64::new(1.0, 0.0),
        Complex64::new(0.0, 0.0),
        Complex64::new(0.0, 0.0),
        Complex64::new(0.0, 0.0),
        Complex64::new(0.0, 0.0),
        Complex64::new(0.0, 0.0),
        Complex64::new(0.0, 0.0),
        Complex64::from_polar(1e-3, 0.3),
    ];
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let random: Vec<Complex64> = orders
        .iter()
        .map(|_| Complex64::from_polar(rnd(), 2.0 * PI * rnd()))
        .collect();
    for coeffs in [square, twin, random] {
        let sig = PeriodicSignal::new(1.0, orders.clone(), coeffs.clone()).unwrap();
        let (plain, zoom) = dense_max(&orders, &coeffs);
        let rf = sig.max_abs();
        assert!(rf >= plain * (1.0 - 1e-14), "{rf} < {plain}");
        assert!(rel(rf, zoom) < 1e-9, "{rf} vs {zoom}");
    }
}
