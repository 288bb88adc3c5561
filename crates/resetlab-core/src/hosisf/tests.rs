//! Every expected value comes from outside this module: a closed form, the linear closed loop as
//! one state space (`closed_loop`), the HOSIDF's direct (non-modal) formulas with LU-evaluated
//! transfer functions, dense sampling, or the numbers docs/conventions.md records.

use std::f64::consts::PI;

use super::*;
use crate::design::{BuiltDesign, Override};
use crate::element::ResetElement;
use crate::hosidf::harmonics_at;
use crate::lti::StateSpace;
use crate::presets::preset;
use crate::units::hz_to_rad_s;

pub(super) fn built(name: &str) -> BuiltDesign {
    preset(name).unwrap().build().unwrap()
}

pub(super) fn built_with(name: &str, o: Override) -> BuiltDesign {
    let mut d = preset(name).unwrap();
    d.apply(o).unwrap();
    d.build().unwrap()
}

pub(super) fn log_grid_hz(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| hz_to_rad_s(lo * (hi / lo).powf(k as f64 / (n - 1) as f64)))
        .collect()
}

/// Σ|c| sin(nθ + ∠c) with the library sine, one term at a time (not the code under test).
pub(super) fn direct(orders: &[usize], coeffs: &[Complex64], th: f64) -> f64 {
    orders
        .iter()
        .zip(coeffs)
        .map(|(&n, c)| c.norm() * (n as f64 * th + c.arg()).sin())
        .sum()
}

/// max|v| by 10⁵ uniform samples, then 10³ samples over the two cells around each of the three
/// largest samples (the zoom removes the sampling error h²|v″|/8, which exceeds 1e-9 relative
/// where the harmonics are strong). Returns (plain dense maximum, zoomed maximum).
pub(super) fn dense_max(orders: &[usize], coeffs: &[Complex64]) -> (f64, f64) {
    let m = 100_000;
    let h = 2.0 * PI / m as f64;
    let vals: Vec<f64> = (0..m)
        .map(|i| direct(orders, coeffs, i as f64 * h).abs())
        .collect();
    let plain = vals.iter().copied().fold(0.0, f64::max);
    let mut idx: Vec<usize> = (0..m).collect();
    idx.sort_by(|&a, &b| vals[b].total_cmp(&vals[a]));
    let mut zoom = plain;
    for &i in idx.iter().take(3) {
        for k in 0..=1000 {
            let th = (i as f64 - 1.0 + 2.0 * k as f64 / 1000.0) * h;
            zoom = zoom.max(direct(orders, coeffs, th).abs());
        }
    }
    (plain, zoom)
}

/// Sign changes of v on 10⁵ uniform samples.
pub(super) fn dense_crossings(orders: &[usize], coeffs: &[Complex64]) -> usize {
    let m = 100_000;
    let pos: Vec<bool> = (0..m)
        .map(|i| direct(orders, coeffs, 2.0 * PI * i as f64 / m as f64) > 0.0)
        .collect();
    (0..m).filter(|&i| pos[i] != pos[(i + 1) % m]).count()
}

pub(super) fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn identity_reset_gives_the_linear_sensitivity_and_no_harmonics() {
    // A_ρ = I: the loop is linear, S₁ = 1/(1 + R_bl L_lin) and every S_n (n ≥ 3) vanishes.
    for name in ["set1-fosre", "set2-sosre", "fore", "sore", "gci"] {
        let b = built_with(name, Override::Gamma(1.0));
        let el = b.element.clone().unwrap();
        let tail = b.tail_state_space().unwrap();
        let w = log_grid_hz(0.1, 1000.0, 21);
        let r = b.closed_loop_hosisf(&w, 15).unwrap();
        for (k, &wk) in w.iter().enumerate() {
            let l = el.sys.freq_response(wk) * tail.freq_response(wk);
            let s = 1.0 / (1.0 + l);
            let s1 = r.hosisf[0].values[k];
            assert!(
                (s1 - s).norm() <= 1e-9 * s.norm(),
                "{name} ω={wk}: {s1} vs {s}"
            );
            assert!(rel(r.base_linear_sensitivity_abs[k], s.norm()) < 1e-9);
            for h in &r.hosisf[1..] {
                assert!(h.values[k].norm() <= 1e-12 * s.norm(), "{name} n={}", h.n);
            }
            assert!(
                rel(r.pseudo_sensitivity[k], s.norm()) < 1e-9,
                "{name} ω={wk}"
            );
            assert!(r.sigma2_percent[k] < 1e-9);
            assert_eq!(r.predicted_crossings_per_period[k], 2);
        }
    }
}

#[test]
fn pid_loop_pseudo_sensitivity_is_the_linear_sensitivity() {
    let b = built("set1-pid");
    let s_cl = b.closed_loop().unwrap().reference_to_error();
    let w = log_grid_hz(0.01, 1e4, 61);
    let r = b.closed_loop_hosisf(&w, 15).unwrap();
    for (k, &wk) in w.iter().enumerate() {
        let s = s_cl.freq_response(wk).norm();
        assert!(rel(r.pseudo_sensitivity[k], s) < 1e-9, "ω={wk}");
        assert!(rel(r.df_sensitivity_abs[k], s) < 1e-9);
        assert!(rel(r.base_linear_sensitivity_abs[k], s) < 1e-9);
        assert!(r.hosisf[1..].iter().all(|h| h.values[k] == Complex64::ZERO));
        assert_eq!(r.predicted_crossings_per_period[k], 2);
        assert!(rel(r.predicted_rms[k], s / 2f64.sqrt()) < 1e-9);
    }
}

#[test]
fn sosre_at_its_w_lb_has_no_harmonics() {
    // SOSRE: ω_lb = ω_rα (docs/conventions.md). There the resetting state x₂ is in phase with e, so it is
    // zero at the reset instants: the reset does nothing, H₁ = R_bl and H_n = 0.
    for (name, w_lb_hz) in [("set1-sosre", 2.0), ("set2-sosre", 0.8), ("fig-sosre", 6.5)] {
        let b = built(name);
        let s_bl = b.closed_loop().unwrap().reference_to_error();
        let w = hz_to_rad_s(w_lb_hz);
        let r = b.closed_loop_hosisf(&[w, 0.5 * w, 2.0 * w], 15).unwrap();
        let s1 = r.df_sensitivity_abs[0];
        assert!(rel(s1, s_bl.freq_response(w).norm()) < 1e-9, "{name}");
        for h in &r.hosisf[1..] {
            assert!(h.values[0].norm() <= 1e-9 * s1, "{name} n={}", h.n);
        }
        assert!(rel(r.pseudo_sensitivity[0], s1) < 1e-9, "{name}");
        assert_eq!(r.predicted_crossings_per_period[0], 2);
        // Away from ω_lb the third harmonic is there (the test can fail).
        for k in [1, 2] {
            let ratio = r.hosisf[1].values[k].norm() / r.df_sensitivity_abs[k];
            assert!(ratio > 1e-4, "{name} k={k}: |S₃|/|S₁| = {ratio:e}");
        }
    }
}

#[test]
fn paper_loop_at_half_a_hertz_matches_math_md() {
    // docs/conventions.md: set1-fosre at 0.5 Hz, max|e| ≈ 1.33e-5 per unit amplitude, RMS ≈ 9.4e-6 (the
    // paper's table prints 9.36e-6).
    let b = built("set1-fosre");
    let r = b.closed_loop_hosisf(&[hz_to_rad_s(0.5)], 15).unwrap();
    assert!(
        rel(r.pseudo_sensitivity[0], 1.33e-5) < 0.005,
        "{:e}",
        r.pseudo_sensitivity[0]
    );
    assert!(
        rel(r.predicted_rms[0], 9.4e-6) < 0.005,
        "{:e}",
        r.predicted_rms[0]
    );
    assert!(rel(r.predicted_rms[0], 9.36e-6) < 0.01);
    assert_eq!(r.predicted_crossings_per_period[0], 2);
}

#[test]
fn hosisfs_follow_the_formulas_on_an_independent_path() {
    // docs/conventions.md's formulas for the paper's loop (G_wz = G_wy = 1, G_uz = G_uy = −L_lin), with the
    // HOSIDF by its direct formulas and L_lin, R_bl by LU solves of the full realisations.
    for name in ["set1-fosre", "set2-sosre", "clegg", "fore", "fig-fosre"] {
        let b = built(name);
        let el = b.element.clone().unwrap();
        let tail = b.tail_state_space().unwrap();
        let ns: Vec<usize> = (1..=15).step_by(2).collect();
        let w = log_grid_hz(0.3, 300.0, 7);
        let r = b.closed_loop_hosisf(&w, 15).unwrap();
        for (k, &wk) in w.iter().enumerate() {
            let h = harmonics_at(&el, wk, &ns).unwrap();
            let s1 = 1.0 / (1.0 + tail.freq_response(wk) * h[0]);
            let unit = s1 / s1.norm();
            for (j, &n) in ns.iter().enumerate() {
                let expect = if n == 1 {
                    s1
                } else {
                    let wn = n as f64 * wk;
                    let l = tail.freq_response(wn);
                    let x =
                        h[j] * s1 * unit.powu(n as u32 - 1) / (1.0 + l * el.sys.freq_response(wn));
                    -l * x
                };
                let got = r.hosisf[j].values[k];
                assert!(
                    (got - expect).norm() <= 1e-9 * s1.norm(),
                    "{name} ω={wk} n={n}: {got} vs {expect}"
                );
                // The reset input is e itself here.
                assert_eq!(r.reset_input[j].values[k], got);
            }
        }
    }
}

#[test]
fn shaping_filter_and_parallel_path_enter_as_in_the_block_diagram() {
    // e → C_pre → {R, C_par} → (+) → C_post → y. With A_ρ = I the loop is linear:
    // e = r/(1 + C_post C_pre (R_bl + C_par)).
    let sore = ResetElement::sore(2.0 * PI * 10.0, 0.7, 1.0).unwrap();
    let cs = StateSpace::lead_lag(30.0, 300.0).unwrap();
    let par = StateSpace::low_pass1(50.0).unwrap();
    let post = StateSpace::chain(&[
        StateSpace::pi(20.0, 40.0).unwrap(),
        StateSpace::from_num_den(&[3.038e4], &[1.0, 0.7413, 243.3]).unwrap(),
    ]);
    let lure = LureForm::new(
        Some(sore.clone()),
        LoopChains {
            pre: Chain::new(vec![cs.clone()]).unwrap(),
            trigger: Chain::unit(),
            parallel: Some(Chain::new(vec![par.clone()]).unwrap()),
            post: Chain::new(vec![post.clone()]).unwrap(),
        },
    )
    .unwrap();
    let w = log_grid_hz(0.5, 500.0, 13);
    let r = hosisf(&lure, &w, 9).unwrap();
    for (k, &wk) in w.iter().enumerate() {
        let s = Complex64::new(0.0, wk);
        let e = 1.0 / (1.0 + post.eval(s) * cs.eval(s) * (sore.sys.eval(s) + par.eval(s)));
        assert!(
            (r.hosisf[0].values[k] - e).norm() <= 1e-9 * e.norm(),
            "ω={wk}"
        );
        assert!((r.reset_input[0].values[k] - cs.eval(s) * e).norm() <= 1e-9 * e.norm());
        assert!(rel(r.base_linear_sensitivity_abs[k], e.norm()) < 1e-9);
    }
    // With resets the harmonics of the reset input are those of e through C_pre at nω.
    let clegg = LureForm::new(
        Some(ResetElement::clegg()),
        LoopChains {
            pre: Chain::new(vec![cs.clone()]).unwrap(),
            trigger: Chain::unit(),
            parallel: Some(Chain::new(vec![par]).unwrap()),
            post: Chain::new(vec![post]).unwrap(),
        },
    )
    .unwrap();
    let r = hosisf(&clegg, &w, 9).unwrap();
    for (k, &wk) in w.iter().enumerate() {
        for (hz, hy) in r.hosisf[1..].iter().zip(&r.reset_input[1..]) {
            let s = Complex64::new(0.0, hz.n as f64 * wk);
            let expect = cs.eval(s) * hz.values[k];
            assert!((hy.values[k] - expect).norm() <= 1e-12 * expect.norm().max(1e-300));
            assert!(hz.values[k].norm() > 0.0);
        }
    }
}

#[test]
fn prepared_blocks_evaluate_their_transfer_functions() {
    // Schur-form evaluation against LU solves of the original realisations, including the FOSRE
    // lead, whose low-pass poles repeat (no eigenvector basis).
    let b = built("set1-fosre");
    let mut blocks = vec![
        b.lead_state_space().unwrap(),
        b.controller_state_space().unwrap(),
        b.plant.clone(),
        b.element.clone().unwrap().sys,
        b.tail_state_space().unwrap(),
        StateSpace::low_pass2(100.0).unwrap(),
        StateSpace::gain(-2.5),
    ];
    blocks.push(StateSpace::chain(&[
        StateSpace::low_pass2(100.0).unwrap(),
        StateSpace::low_pass2(100.0).unwrap(),
    ]));
    for (i, sys) in blocks.iter().enumerate() {
        let r = Resolvent::new(sys).unwrap();
        // Two cascaded critically damped low-passes form a 4×4 Jordan block: its Schur form
        // loses digits far from the pole, so that block is evaluated by LU instead (so is the
        // FOSRE lead, through its feedthrough); the plant and the element keep the Schur form.
        if i == blocks.len() - 1 {
            assert!(r.is_direct());
        }
        if i == 2 || i == 3 {
            assert!(!r.is_direct(), "block {i}");
        }
        let s: Vec<Complex64> = (0..24)
            .map(|k| Complex64::new(0.0, 0.1 * 10f64.powf(k as f64 / 4.0)))
            .collect();
        let mut many = vec![Complex64::new(1.0, 0.0); s.len()];
        r.mul_many(&s, &mut many);
        for (k, &sk) in s.iter().enumerate() {
            let expect = sys.eval(sk);
            assert!(
                (r.eval(sk) - expect).norm() <= 1e-10 * expect.norm(),
                "{sk} order {} got {} expect {}",
                sys.order(),
                r.eval(sk),
                expect
            );
            assert!(
                (many[k] - expect).norm() <= 1e-10 * expect.norm(),
                "{sk} order {} many {} eval {} expect {}",
                sys.order(),
                many[k],
                r.eval(sk),
                expect
            );
        }
    }
}

#[test]
fn harmonic_orders_and_limits() {
    let b = built("set1-fosre");
    let w = [hz_to_rad_s(5.0)];
    let r = b.closed_loop_hosisf(&w, 14).unwrap();
    assert_eq!(r.orders(), vec![1, 3, 5, 7, 9, 11, 13]);
    assert!(r.harmonic(13).is_some() && r.harmonic(15).is_none());
    let one = b.closed_loop_hosisf(&w, 1).unwrap();
    assert_eq!(one.hosisf.len(), 1);
    assert!(rel(one.pseudo_sensitivity[0], one.df_sensitivity_abs[0]) < 1e-14);
    assert_eq!(one.sigma2_percent[0], 0.0);
    let lure = LureForm::from_design(&b).unwrap();
    let p = hosisf_at(&lure, w[0], 15).unwrap();
    let full = b.closed_loop_hosisf(&w, 15).unwrap();
    assert_eq!(p.pseudo_sensitivity, full.pseudo_sensitivity[0]);
    assert_eq!(p.error.coefficients[2], full.hosisf[2].values[0]);
    // σ₂ from its definition.
    let total: f64 = full.hosisf.iter().map(|h| h.values[0].norm_sqr()).sum();
    let s1 = full.df_sensitivity_abs[0];
    assert!((full.sigma2_percent[0] - (total.sqrt() - s1) / s1 * 100.0).abs() < 1e-12);
}

#[test]
fn bad_input_is_an_error_with_a_message_never_nan() {
    let b = built("set1-fosre");
    let w = [hz_to_rad_s(1.0)];
    for n in [0, 1000] {
        let e = b.closed_loop_hosisf(&w, n).unwrap_err().to_string();
        assert!(e.contains("max-harmonic") && e.contains("999"), "{e}");
    }
    assert!(matches!(
        b.closed_loop_hosisf(&[], 15),
        Err(Error::Empty(_))
    ));
    for bad in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
        assert!(b.closed_loop_hosisf(&[bad], 15).is_err());
    }
    // An unstable base-linear element: e^{(π/ω)A} overflows at low frequencies.
    let unstable = ResetElement::general(
        nalgebra::DMatrix::from_element(1, 1, 50.0),
        nalgebra::DVector::from_element(1, 1.0),
        nalgebra::RowDVector::from_element(1, 1.0),
        0.0,
        nalgebra::DMatrix::from_element(1, 1, 0.5),
    )
    .unwrap();
    let lure = LureForm::new(Some(unstable), LoopChains::series(Chain::unit())).unwrap();
    let e = hosisf(&lure, &[0.1], 5).unwrap_err();
    assert!(!e.to_string().is_empty());
    // A sweep serialises without NaN and reads back.
    let r = b
        .closed_loop_hosisf(&log_grid_hz(0.1, 1000.0, 50), 15)
        .unwrap();
    let json = serde_json::to_string(&r).unwrap();
    assert!(!json.contains("null") && !json.contains("NaN"));
    let back: HosisfResponse = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
}

#[test]
fn an_undamped_loop_resonance_at_a_harmonic_gives_the_finite_limit() {
    // C_post = 1/(s² + 9): at ω → 1 harmonic 3 meets the resonance, |L(3jω)| → ∞ and
    // S₃ = −L H₃ |S₁| e^{j3∠S₁}/(1 + L R_bl) → −H₃ |S₁| e^{j3∠S₁}/R_bl(3jω); at ω → 3 the
    // fundamental meets it and S₁ = 1/(1 + L H₁) → 0.
    let osc = StateSpace::from_num_den(&[1.0], &[1.0, 0.0, 9.0]).unwrap();
    let clegg = ResetElement::clegg();
    let lure = LureForm::new(
        Some(clegg.clone()),
        LoopChains::series(Chain::new(vec![osc]).unwrap()),
    )
    .unwrap();
    let w = 1.0 + 1e-9;
    let r = hosisf(&lure, &[w, 3.0 * w], 5).unwrap();
    let h = harmonics_at(&clegg, w, &[1, 3]).unwrap();
    let s1 = r.hosisf[0].values[0];
    let limit = -h[1] * s1.norm() * (s1 / s1.norm()).powu(3) / clegg.sys.freq_response(3.0 * w);
    assert!((r.hosisf[1].values[0] - limit).norm() <= 1e-6 * limit.norm());
    assert!(
        r.df_sensitivity_abs[1] < 1e-6,
        "{}",
        r.df_sensitivity_abs[1]
    );
    assert!(r.pseudo_sensitivity.iter().all(|x| x.is_finite()));
}

#[test]
fn design_blocks_evaluate_as_their_realisations() {
    // `from_design` evaluates the lead and the PID by formula: they must be the transfer
    // functions of the realisations the time simulation uses. The plant and the element keep
    // the fast Schur path (accurate to 1e-12 at their check frequencies).
    for name in crate::presets::paper_names() {
        let b = built(name);
        let lure = LureForm::from_design(&b).unwrap();
        let tail = b.tail_state_space().unwrap();
        let chain = lure.post().state_space().unwrap();
        for k in 0..40 {
            let s = Complex64::new(0.0, hz_to_rad_s(0.01 * 10f64.powf(k as f64 / 6.0)));
            let expect = tail.eval(s);
            assert!(
                (lure.post().eval(s) - expect).norm() <= 1e-9 * expect.norm(),
                "{name} {s}"
            );
            assert!(
                (chain.eval(s) - expect).norm() <= 1e-9 * expect.norm(),
                "{name} {s}"
            );
        }
        assert!(!Resolvent::new(&b.plant).unwrap().is_direct(), "{name}");
        if let Some(el) = &b.element {
            assert!(!Resolvent::new(&el.sys).unwrap().is_direct(), "{name}");
        }
    }
}

#[test]
fn a_long_sweep_in_parts_is_the_sweep_in_one_pass() {
    // Above the threshold the sweep is shared between threads natively: the same numbers.
    let b = built("toolbox-aggressive-cs");
    let lure = LureForm::from_design(&b).unwrap();
    let w: Vec<f64> = (1..=5000).map(|k| hz_to_rad_s(0.4 * k as f64)).collect();
    let whole = hosisf(&lure, &w, 9).unwrap();
    let mut parts = super::sweep_serial(&lure, &w[..2500], 9).unwrap();
    parts.append(super::sweep_serial(&lure, &w[2500..], 9).unwrap());
    parts.truncated_from.clear();
    assert_eq!(whole, parts);
}
