use super::*;
use nalgebra::{DVector, RowDVector};

#[test]
fn clegg_and_fore_satisfy_lemma1() {
    let r = lemma1(&ResetElement::clegg()).unwrap();
    assert!(r.holds && r.max_spectral_radius == 0.0);
    // FORE: ρ = |γ| e^{−ω_r δ} ≤ |γ|, the supremum at the smallest δ.
    let r = lemma1(&ResetElement::fore(10.0, 0.5).unwrap()).unwrap();
    assert!(r.holds);
    let expect = 0.5 * (-10.0 * r.delta_range_s.0).exp();
    assert!((r.max_spectral_radius - expect).abs() < 1e-12);
}

#[test]
fn lemma1_refined_peak_matches_a_dense_grid() {
    // SOSRE (complex poles, partial reset of one state): ρ(δ) has an interior maximum. The
    // refined search must find it at least as high as, and within 1e-6 of, 20 000 points.
    let el = ResetElement::sosre(2.0 * std::f64::consts::PI * 5.0, 0.3, 0.2).unwrap();
    let r = lemma1(&el).unwrap();
    let (lo, hi) = r.delta_range_s;
    let dense = (0..20_000)
        .map(|k| {
            let d = lo * (hi / lo).powf(k as f64 / 19_999.0);
            spectral_radius(&(&el.a_rho * (&el.sys.a * d).exp())).unwrap()
        })
        .fold(0.0, f64::max);
    assert!(r.max_spectral_radius > 0.3 && r.max_spectral_radius < 1.0);
    assert!(
        r.max_spectral_radius >= dense - 1e-12 && r.max_spectral_radius - dense < 1e-6,
        "refined {} vs dense {dense}",
        r.max_spectral_radius
    );
}

#[test]
fn gci_with_gamma_one_fails_and_unstable_reset_fails() {
    // γ = 1 on a pure integrator: ρ = 1 for every δ.
    assert!(!lemma1(&ResetElement::gci(1.0).unwrap()).unwrap().holds);
    // An anti-stable base system with partial reset: ρ grows without bound.
    let e = ResetElement::general(
        DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 1.0, -1.0]),
        DVector::from_column_slice(&[1.0, 0.0]),
        RowDVector::from_row_slice(&[0.0, 1.0]),
        0.0,
        DMatrix::from_diagonal(&DVector::from_column_slice(&[1.0, 0.0])),
    )
    .unwrap();
    let r = lemma1(&e).unwrap();
    assert!(!r.holds && r.max_spectral_radius > 1.0);
}

#[test]
fn h_beta_clegg_with_first_order_plant_is_the_analytic_interval() {
    // Clegg integrator in loop with 1/(s+1): H_β = (β + s + 1)/(s² + s + 1),
    // Re H_β(jω) ∝ (β+1) − βω², lim ω² Re H_β = −β: feasible exactly for β ∈ (−1, 0).
    use crate::closed_loop::close_loop;
    use crate::lti::StateSpace;
    let el = ResetElement::clegg();
    let plant = StateSpace::from_num_den(&[1.0], &[1.0, 1.0]).unwrap();
    let cl = close_loop(Some(&el.sys), &StateSpace::gain(1.0), &plant).unwrap();
    let r = h_beta(&cl, 0).unwrap();
    let (lo, hi) = r.beta_interval.expect("feasible");
    assert!(r.holds);
    assert!((lo + 1.0).abs() < 1e-12, "lo = {lo}");
    assert!(hi.abs() < 1e-12, "hi = {hi}");
}

#[test]
fn h_beta_verdicts_for_the_cglp_designs() {
    // docs/conventions.md: the four CgLp loops fail by a small margin near ω_f.
    for name in ["set1-sosre", "set1-fosre", "set2-sosre", "set2-fosre"] {
        let b = crate::presets::preset(name).unwrap().build().unwrap();
        let r = b.h_beta().unwrap();
        assert!(!r.holds, "{name}: {r:?}");
        assert_eq!(r.verdict, Verdict::Fails, "{name}");
        let f = r.certificate_freq.unwrap() / (2.0 * std::f64::consts::PI);
        assert!(f > 100.0 && f < 20_000.0, "{name}: certificate at {f} Hz");
    }
}

#[test]
fn two_resetting_states_are_not_checked_rather_than_failed() {
    // A SORE resets both states (A_ρ = γI): H_β is an LMI there.
    let b = crate::presets::preset("sore").unwrap().build().unwrap();
    let r = b.h_beta().unwrap();
    assert_eq!(r.verdict, Verdict::NotChecked, "{r:?}");
    assert!(!r.holds && r.certificate_freq.is_none() && r.note.contains("LMI"));
    // The PID loop is linear: its verdict is base-linear stability, which holds.
    let pid = crate::presets::preset("set1-pid").unwrap().build().unwrap();
    assert_eq!(pid.h_beta().unwrap().verdict, Verdict::Holds);
}

#[test]
fn lemma1_of_an_unstable_element_fails_without_nan() {
    // ẋ = x + e resets by 0.5: ρ(A_ρ e^{δ}) = 0.5 e^{δ} > 1 for δ > ln 2, unbounded.
    let el = ResetElement::general(
        DMatrix::from_element(1, 1, 1.0),
        nalgebra::DVector::from_element(1, 1.0),
        nalgebra::RowDVector::from_element(1, 1.0),
        0.0,
        DMatrix::from_element(1, 1, 0.5),
    )
    .unwrap();
    let r = lemma1(&el).unwrap();
    assert!(!r.holds && r.max_spectral_radius > 1.0);
}

#[test]
fn sosre_limit_is_one_but_lemma_holds() {
    let r = lemma1(&ResetElement::sosre(12.0, 1.0, 0.2).unwrap()).unwrap();
    assert_eq!(r.limit_delta_to_zero, 1.0);
    assert!(r.holds, "{r:?}");
}

/// H_β is invariant under a change of time unit: with A_cl → kA_cl, H_β(s) → H_β(s/k)/k, so the
/// verdict and the β interval stay and a certificate frequency moves by k. Scaled by k = 10⁵, a
/// CgLp loop's failure near ω_f lies at 10⁷–2·10⁹ Hz, beyond the fixed 10⁷ Hz of the sweep: the
/// band follows the poles, so it is still found, at k times the frequency.
#[test]
fn h_beta_follows_the_loop_to_high_frequencies() {
    let k = 1e5;
    for name in ["set1-sosre", "set1-fosre"] {
        let b = crate::presets::preset(name).unwrap().build().unwrap();
        let cl = b.closed_loop().unwrap();
        let r = b.element.as_ref().unwrap().reset_state.unwrap();
        let base = h_beta(&cl, r).unwrap();
        let mut fast = cl.clone();
        fast.a *= k;
        let scaled = h_beta(&fast, r).unwrap();
        assert_eq!(base.verdict, Verdict::Fails, "{name}");
        assert_eq!(scaled.verdict, Verdict::Fails, "{name}: {scaled:?}");
        let (f0, f1) = (
            base.certificate_freq.unwrap(),
            scaled.certificate_freq.unwrap(),
        );
        // The grids differ (the band is wider): within a few of their 1.2 % steps.
        assert!((f1 / (k * f0) - 1.0).abs() < 0.05, "{name}: {f0} → {f1}");
        assert!(rad_s_to_hz(f1) > 1e7, "{name}: {f1}");
    }
    // A loop that holds keeps its interval: the Clegg integrator with 1/(s + 1), at 10⁹ rad/s.
    use crate::closed_loop::close_loop;
    use crate::lti::StateSpace;
    let plant = StateSpace::from_num_den(&[1.0], &[1.0, 1.0]).unwrap();
    let mut cl = close_loop(
        Some(&ResetElement::clegg().sys),
        &StateSpace::gain(1.0),
        &plant,
    )
    .unwrap();
    cl.a *= 1e9;
    let r = h_beta(&cl, 0).unwrap();
    let (lo, hi) = r.beta_interval.expect("feasible");
    assert!((lo + 1.0).abs() < 1e-9 && hi.abs() < 1e-9, "({lo}, {hi})");
}

/// Slow loops too: ẋ = x/2 + e, u = x with 1/(s + 1) gives H_β = (s + 1 + β)/(s² + s/2 + 1/2),
/// Re H_β(jω) ∝ (1 + β)/2 − ω²(β + 1/2) and lim ω² Re H_β ∝ −(β + 1/2): feasible exactly for
/// β ∈ (−1, −1/2), in any time unit (A_cl → kA_cl, k = 10⁻³ … 10³). Where G_p(jω) has fallen
/// like 1/ω² far above the poles its real part is small but exact, and must bound β.
#[test]
fn h_beta_of_a_slow_loop_is_its_analytic_interval_in_any_time_unit() {
    use crate::closed_loop::close_loop;
    use crate::lti::StateSpace;
    let el = ResetElement::general(
        DMatrix::from_element(1, 1, 0.5),
        DVector::from_element(1, 1.0),
        RowDVector::from_element(1, 1.0),
        0.0,
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    let plant = StateSpace::from_num_den(&[1.0], &[1.0, 1.0]).unwrap();
    let cl = close_loop(Some(&el.sys), &StateSpace::gain(1.0), &plant).unwrap();
    for k in [1e-3, 1.0, 1e3] {
        let mut scaled = cl.clone();
        scaled.a *= k;
        let r = h_beta(&scaled, 0).unwrap();
        assert_eq!(r.verdict, Verdict::Holds, "k = {k}: {r:?}");
        let (lo, hi) = r.beta_interval.unwrap();
        assert!(
            (lo + 1.0).abs() < 1e-9 && (hi + 0.5).abs() < 1e-9,
            "k = {k}: ({lo}, {hi})"
        );
    }
}
