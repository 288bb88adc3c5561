//! The reset element's output u_R in the simulation's samples: equal to C_R x_R + D_R e built
//! from the recorded resetting state and e, jumping by C_R (A_ρ − I) x_R(t⁻) at each reset, and
//! the closed form of the Clegg integrator driven by a sine.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, RowDVector};

use super::*;
use crate::element::ResetElement;
use crate::presets::preset;

const HZ: f64 = crate::units::RAD_PER_HZ;

/// The FORE preset's loop (one resetting state, 10 Hz, γ = 0.2), optionally with its element
/// replaced, run closed at 2 Hz.
fn fore_loop(
    element: Option<ResetElement>,
    law: ResetLaw,
    samples: usize,
) -> (ResetElement, SimResult) {
    let mut b = preset("fore").unwrap().build().unwrap();
    if let Some(el) = element {
        b.element = Some(el);
    }
    let mut opts = SimOptions::new(Reference::sine(1.0, HZ * 2.0).unwrap(), 1.5, law);
    opts.samples = samples;
    let res = simulate_closed_loop(&b, &opts).unwrap();
    (b.element.unwrap(), res)
}

/// A FORE with a feedthrough (0.5/(s/ω + 1) + 0.5, x⁺ = 0.3 x), so D_R e is part of u_R.
fn fore_with_feedthrough() -> ResetElement {
    let w = HZ * 10.0;
    ResetElement::general(
        DMatrix::from_element(1, 1, -w),
        DVector::from_element(1, w),
        RowDVector::from_element(1, 0.5),
        0.5,
        DMatrix::from_element(1, 1, 0.3),
    )
    .unwrap()
}

/// u_R from the recorded x and e of a one-state element.
fn from_state(el: &ResetElement, x: f64, e: f64) -> f64 {
    el.sys.c[0] * x + el.sys.d * e
}

#[test]
fn closed_loop_u_r_is_c_x_plus_d_e_of_the_recorded_state_and_error() {
    for (element, law) in [
        (None, ResetLaw::Exact),
        (None, ResetLaw::Dwell { tau_s: 0.01 }),
        (Some(fore_with_feedthrough()), ResetLaw::Exact),
        (None, ResetLaw::TwoReset),
    ] {
        let (el, r) = fore_loop(element, law, 3000);
        assert_eq!(el.order(), 1);
        assert!(r.stopped.is_none(), "{law:?}: {:?}", r.stopped);
        assert!(!r.signals.resets_s.is_empty(), "{law:?}: no resets");
        assert_eq!(r.signals.u_r.len(), r.signals.t.len());
        assert_eq!(r.signals.x_reset.len(), r.signals.t.len());
        assert_eq!(r.u_r_at_resets.len(), r.signals.resets_s.len());
        let scale = r.signals.u_r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 0.0, "{law:?}: u_R ≡ 0");
        // e = r − y is a difference of O(|r|) terms: rounded to ~ε|r|, and D e with it.
        let r_max = r.signals.r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let tol = 1e-12 * (scale + el.sys.d.abs() * r_max);
        for i in 0..r.signals.t.len() {
            let want = from_state(&el, r.signals.x_reset[i], r.signals.e[i]);
            assert!(
                (r.signals.u_r[i] - want).abs() <= tol,
                "{law:?}, t = {}: u_R {} vs C x + D e {want}",
                r.signals.t[i],
                r.signals.u_r[i]
            );
        }
    }
}

/// f at t by the cubic through four samples (t_i, f_i) (Lagrange form).
fn cubic_at(ts: &[f64], fs: &[f64], t: f64) -> f64 {
    let mut v = 0.0;
    for i in 0..4 {
        let mut l = 1.0;
        for j in 0..4 {
            if j != i {
                l *= (t - ts[j]) / (ts[i] - ts[j]);
            }
        }
        v += l * fs[i];
    }
    v
}

#[test]
fn u_r_jumps_by_c_times_a_rho_minus_one_times_the_state_before_each_reset() {
    // Dense samples; at every reset with four samples on each side before the neighbouring
    // resets, the values just before and just after it extrapolated by cubics through them.
    for element in [None, Some(fore_with_feedthrough())] {
        let (el, r) = fore_loop(element, ResetLaw::Dwell { tau_s: 0.01 }, 200_000);
        let gamma = el.a_rho[(0, 0)];
        let u_max = r.signals.u_r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut checked = 0;
        for (k, &tr) in r.signals.resets_s.iter().enumerate() {
            let prev = if k > 0 {
                r.signals.resets_s[k - 1]
            } else {
                0.0
            };
            let next = r
                .signals
                .resets_s
                .get(k + 1)
                .copied()
                .unwrap_or(f64::INFINITY);
            // The first sample after the reset (a sample at t ≥ t_r is emitted after it).
            let j = r.signals.t.partition_point(|&t| t < tr);
            if j < 4
                || j + 4 > r.signals.t.len()
                || r.signals.t[j - 4] <= prev
                || r.signals.t[j + 3] >= next
            {
                continue;
            }
            let before = |f: &[f64]| cubic_at(&r.signals.t[j - 4..j], &f[j - 4..j], tr);
            let after = |f: &[f64]| cubic_at(&r.signals.t[j..j + 4], &f[j..j + 4], tr);
            let x_minus = before(&r.signals.x_reset);
            let jump = after(&r.signals.u_r) - before(&r.signals.u_r);
            let want = el.sys.c[0] * (gamma - 1.0) * x_minus;
            // The values the run records on both sides of the instant.
            let [a, b] = r.u_r_at_resets[k];
            assert!(
                (a - before(&r.signals.u_r)).abs() <= 1e-4 * want.abs()
                    && (b - after(&r.signals.u_r)).abs() <= 1e-4 * want.abs(),
                "reset {k}: recorded u_R {a:e} → {b:e}, samples give {:e} → {:e}",
                before(&r.signals.u_r),
                after(&r.signals.u_r)
            );
            assert!(
                (b - a - want).abs() <= 1e-4 * want.abs(),
                "reset {k}: recorded jump {:e}, C (γ − 1) x⁻ = {want:e}",
                b - a
            );
            assert!(
                want.abs() > 0.05 * u_max,
                "reset {k}: no jump to see ({want:e})"
            );
            assert!(
                (jump - want).abs() <= 1e-4 * want.abs(),
                "reset {k} at {tr}: u_R jumps by {jump:e}, C (γ − 1) x⁻ = {want:e}"
            );
            checked += 1;
        }
        assert!(checked >= 4, "only {checked} resets checked");
    }
}

#[test]
fn open_loop_clegg_output_is_the_reset_integral_of_the_sine() {
    // r = sin ωt into 1/s from its base-linear steady state x(0) = −1/ω, reset to 0 at t_k = kπ/ω:
    // u_R = −cos(ωt)/ω before the first reset, ((−1)^k − cos ωt)/ω on (t_k, t_{k+1}): it jumps by
    // (γ − 1) x⁻ = −x⁻ (1/ω, then ∓2/ω) at each reset.
    let w = HZ * 1.7;
    let el = ResetElement::clegg();
    let mut opts = SimOptions::new(
        Reference::sine(1.0, w).unwrap(),
        5.5 * PI / w,
        ResetLaw::Exact,
    );
    opts.samples = 5000;
    let r = simulate_open_loop(&el, &opts).unwrap();
    assert_eq!(
        r.signals.u_r, r.signals.u,
        "open loop: u is the element's output"
    );
    assert_eq!(r.signals.resets_s.len(), 5);
    assert_eq!(r.u_r_at_resets.len(), 5);
    for (k, tr) in r.signals.resets_s.iter().enumerate() {
        let want = (k + 1) as f64 * PI / w;
        assert!((tr - want).abs() < 1e-12, "reset {k} at {tr}, want {want}");
    }
    let truth = |t: f64| {
        let k = (w * t / PI).floor();
        let c = (w * t).cos();
        if k < 1.0 {
            -c / w
        } else {
            ((-1f64).powi(k as i32) - c) / w
        }
    };
    let mut n = 0;
    for (&t, &u) in r.signals.t.iter().zip(&r.signals.u_r) {
        // Next to a reset, which side a sample lies on is rounding.
        if r.signals.resets_s.iter().any(|&tr| (t - tr).abs() < 1e-9) {
            continue;
        }
        assert!((u - truth(t)).abs() < 1e-12, "t = {t}: {u} vs {}", truth(t));
        n += 1;
    }
    assert!(n > 4900);
    // Across reset k: from x⁻ (1/ω, then ±2/ω) to γ x⁻ = 0.
    for (k, &[a, b]) in (1..).zip(&r.u_r_at_resets) {
        let x_minus = if k == 1 {
            1.0 / w
        } else {
            2.0 * (-1f64).powi(k - 1) / w
        };
        assert!(
            (a - x_minus).abs() < 1e-12,
            "reset {k}: u_R(t⁻) {a} vs {x_minus}"
        );
        assert!(b.abs() < 1e-12, "reset {k}: u_R(t⁺) {b}");
    }
}

#[test]
fn a_loop_without_reset_element_has_no_u_r() {
    let b = preset("set1-pid").unwrap().build().unwrap();
    let opts = SimOptions::new(
        Reference::sine(1.0, HZ * 2.0).unwrap(),
        1.0,
        ResetLaw::Exact,
    );
    let r = simulate_closed_loop(&b, &opts).unwrap();
    assert!(!r.signals.t.is_empty() && r.signals.u_r.is_empty() && r.signals.x_reset.is_empty());
    assert!(r.u_r_at_resets.is_empty());
}
