use super::*;
use crate::closed_loop::close_loop;
use crate::element::ResetElement;
use crate::lti::eigenvalues;
use crate::lti::StateSpace;
use crate::stability::{band, h_beta, h_beta_reset, sweep, HBetaReport, Verdict};

/// The band the H_β checks sweep for `cl`.
fn loop_band(cl: &ClosedLoop) -> (f64, f64) {
    band(&eigenvalues(&cl.a).unwrap())
}

/// H_β of `cl` with the reset matrix `a_rho` and no single resetting state named (the search).
fn h_beta_states(cl: &ClosedLoop, a_rho: &DMatrix<f64>) -> HBetaReport {
    h_beta_reset(cl, a_rho, None, loop_band(cl)).unwrap()
}

/// Loops of one resetting state, where the exact interval of `h_beta` is the truth: the search
/// (with P_ρ = 1) finds a certificate exactly when the interval is not empty, and its β lies in it.
#[test]
fn one_resetting_state_agrees_with_the_exact_interval() {
    let first = StateSpace::from_num_den(&[1.0], &[1.0, 1.0]).unwrap();
    let second = StateSpace::from_num_den(&[4.0], &[1.0, 0.8, 4.0]).unwrap();
    let mut loops: Vec<(String, ClosedLoop, usize, f64)> = Vec::new();
    for (k, (el, plant, gain)) in [
        (ResetElement::clegg(), &first, 1.0),
        (ResetElement::gci(0.5).unwrap(), &first, 3.0),
        (ResetElement::fore(2.0, 0.0).unwrap(), &first, 5.0),
        (ResetElement::fore(2.0, 0.3).unwrap(), &second, 0.5),
        (ResetElement::sosre(3.0, 0.7, 0.2).unwrap(), &first, 2.0),
        (ResetElement::sosre(3.0, 0.7, 0.0).unwrap(), &second, 1.5),
    ]
    .into_iter()
    .enumerate()
    {
        let cl = close_loop(Some(&el.sys), &StateSpace::gain(gain), plant).unwrap();
        let r = el.reset_state.unwrap();
        loops.push((format!("loop {k}"), cl, r, el.a_rho[(r, r)]));
    }
    for name in ["set1-sosre", "set1-fosre", "set2-fosre"] {
        let b = crate::presets::preset(name).unwrap().build().unwrap();
        let el = b.element.as_ref().unwrap();
        let r = el.reset_state.unwrap();
        loops.push((name.into(), b.closed_loop().unwrap(), r, el.a_rho[(r, r)]));
    }
    let (mut holds, mut fails) = (0, 0);
    for (name, cl, r, gamma) in &loops {
        let exact = h_beta(cl, *r).unwrap();
        let found = search(
            cl,
            &[*r],
            &DMatrix::from_element(1, 1, *gamma),
            &sweep(loop_band(cl), 1),
        )
        .unwrap();
        match (exact.verdict, found) {
            (Verdict::Holds, Search::Found(c)) => {
                let (lo, hi) = exact.beta_interval.unwrap();
                assert!(
                    lo < c.beta[0] && c.beta[0] < hi,
                    "{name}: β = {} outside ({lo}, {hi})",
                    c.beta[0]
                );
                assert_eq!(c.p_rho, vec![vec![1.0]]);
                holds += 1;
            }
            (Verdict::Fails, Search::NotFound { margin, .. }) => {
                assert!(margin <= 0.0, "{name}");
                fails += 1;
            }
            (v, Search::Found(c)) => panic!("{name}: exact {v:?}, search found {c:?}"),
            (
                v,
                Search::NotFound {
                    margin, binding, ..
                },
            ) => {
                panic!(
                    "{name}: exact {v:?} {exact:?}, search found nothing ({margin}, {binding:?})"
                )
            }
        }
    }
    // Both outcomes are exercised, or the comparison proves little.
    assert!(holds >= 2 && fails >= 3, "holds {holds}, fails {fails}");
}

/// A SORE (both states reset) in a loop that satisfies the condition: the certificate holds on a
/// sweep ten times as dense (computed by LU solves of the full loop, not the search's Hessenberg
/// samples), P_ρ is positive definite with trace 1, and the reset condition holds.
#[test]
fn a_sore_loop_gets_a_certificate_that_holds_on_a_denser_sweep() {
    let el = ResetElement::sore(4.0, 0.7, 0.3).unwrap();
    let plant = StateSpace::from_num_den(&[1.0], &[1.0, 1.0]).unwrap();
    let cl = close_loop(Some(&el.sys), &StateSpace::gain(1.0), &plant).unwrap();
    let a_r = DMatrix::from_diagonal_element(2, 2, 0.3);
    let Search::Found(cert) = search(&cl, &[0, 1], &a_r, &sweep(loop_band(&cl), 1)).unwrap() else {
        panic!("no certificate for a benign SORE loop");
    };
    let p = DMatrix::from_fn(2, 2, |i, j| cert.p_rho[i][j]);
    assert!((p.trace() - 1.0).abs() < 1e-12);
    assert!(p.symmetric_eigenvalues().min() > 0.0, "P_ρ = {p}");
    let (margin, reset_ok, p_min) =
        check(&cl, &[0, 1], &a_r, &sweep(loop_band(&cl), 10), &cert).unwrap();
    assert!(margin > 0.0 && reset_ok >= 0.0, "{margin} {reset_ok}");
    assert!((p_min - p.symmetric_eigenvalues().min()).abs() < 1e-15);
}

/// The paper's kind of loop with a SORE in place of the CgLp's element: no certificate, and the
/// report says "not checked" with the search's best margin, never "fails".
#[test]
fn the_sore_preset_is_not_checked_and_says_what_the_search_found() {
    let b = crate::presets::preset("sore").unwrap().build().unwrap();
    let r = b.h_beta().unwrap();
    assert_eq!(r.verdict, Verdict::NotChecked, "{r:?}");
    assert!(r.note.contains("2 resetting states") && r.note.contains("best worst margin"));
    assert!(r.certificate.is_none());
}

/// The report for that loop: holds, with the certificate; with A_ρ = I nothing resets and the
/// verdict is the base-linear loop's.
#[test]
fn the_report_carries_the_certificate() {
    let el = ResetElement::sore(4.0, 0.7, 0.3).unwrap();
    let plant = StateSpace::from_num_den(&[1.0], &[1.0, 1.0]).unwrap();
    let cl = close_loop(Some(&el.sys), &StateSpace::gain(1.0), &plant).unwrap();
    let r = h_beta_states(&cl, &el.a_rho);
    assert_eq!(r.verdict, Verdict::Holds, "{r:?}");
    let c = r.certificate.expect("certificate");
    assert_eq!((c.beta.len(), c.p_rho.len()), (2, 2));
    assert!(c.margin > 0.0);
    // The margin reported is the one checked (the denser sweep), not the search's.
    let a_r = DMatrix::from_diagonal_element(2, 2, 0.3);
    let (checked, _, _) = check(&cl, &[0, 1], &a_r, &sweep(loop_band(&cl), 4), &c).unwrap();
    assert_eq!(c.margin, checked);
    let r = h_beta_states(&cl, &DMatrix::identity(2, 2));
    assert_eq!(r.verdict, Verdict::Holds);
    assert!(r.certificate.is_none() && r.note.contains("no state resets"));
}

/// A reset that amplifies a state (ρ(A_ρr) > 1): no P_ρ ≻ 0 meets the reset condition, so H_β
/// fails whatever β, and the note says why; within rounding of 1 it is not decided.
#[test]
fn a_reset_matrix_beyond_the_unit_circle_fails_the_condition() {
    let el = ResetElement::sore(4.0, 0.7, 0.3).unwrap();
    let plant = StateSpace::from_num_den(&[1.0], &[1.0, 1.0]).unwrap();
    let cl = close_loop(Some(&el.sys), &StateSpace::gain(1.0), &plant).unwrap();
    // Two resetting states, one reset to −1.5 x; one resetting state, reset to 1.2 x.
    let two = DMatrix::from_row_slice(2, 2, &[-1.5, 0.0, 0.0, 0.5]);
    let one = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.2]);
    for a_rho in [two, one] {
        let r = h_beta_states(&cl, &a_rho);
        assert_eq!(r.verdict, Verdict::Fails, "{a_rho}: {r:?}");
        assert!(r.note.contains("spectral radius") && r.note.contains("cannot hold"));
        assert!(r.certificate.is_none());
    }
    // A coupled A_ρr with eigenvalues 0.6 ± 0.9j (|λ| = 1.08), every entry below 1 in size.
    let coupled = DMatrix::from_row_slice(2, 2, &[0.6, 0.9, -0.9, 0.6]);
    let r = h_beta_states(&cl, &coupled);
    assert_eq!(r.verdict, Verdict::Fails, "{r:?}");
    // 1 + 1e-13: rounding, not decided either way.
    let edge = DMatrix::from_row_slice(2, 2, &[-(1.0 + 1e-13), 0.0, 0.0, 0.5]);
    let r = h_beta_states(&cl, &edge);
    assert_eq!(r.verdict, Verdict::NotChecked, "{r:?}");
    assert!(r.note.contains("rounding"));
}

/// The reset condition is judged relative to its own terms: with a coupling of 10⁷ (ρ = 0, so
/// it passes the spectral-radius test) and P_ρ = diag(10⁻¹³, 1), P_ρ − A_ρᵀP_ρA_ρ = diag(10⁻¹³, −9)
/// violates the condition by nine times P_ρ's size, which a tolerance of 10⁻¹²(1 + ‖A_ρ‖²) = 100
/// took for rounding.
#[test]
fn the_reset_condition_is_relative_to_its_terms() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1e7, 0.0, 0.0]);
    let p = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[1e-13, 1.0]));
    let (m, _) = reset_margin(&p, &a);
    assert!((m + 9.0 / 11.0).abs() < 1e-9, "{m}");
    assert!(m < -RESET_TOLERANCE);
    // A condition that holds with room stays positive: A_ρ = 0.3 I.
    let (m, _) = reset_margin(&p, &DMatrix::from_diagonal_element(2, 2, 0.3));
    assert!(m > 0.0);
}
