use super::*;
use crate::crone::Crone;
use nalgebra::{DVector, RowDVector};

fn grid() -> Vec<f64> {
    (0..25).map(|k| 0.05 * 10f64.powf(k as f64 / 6.0)).collect()
}

#[test]
fn clegg_describing_function_is_analytic() {
    // G₁ = (1/ω)(4/π − j): |G₁|ω = 1.6190, ∠G₁ = −38.146°; G_n = 4/(nπω).
    let e = ResetElement::clegg();
    for w in grid() {
        let g = harmonics_at(&e, w, &[1, 2, 3, 5, 7, 9]).unwrap();
        let g1 = Complex64::new(4.0 / PI, -1.0) / w;
        assert!((g[0] - g1).norm() <= 1e-9 * g1.norm());
        assert!((g[0].norm() * w - 1.6190).abs() < 5e-5);
        assert!((g[0].arg().to_degrees() + 38.146).abs() < 5e-4);
        assert_eq!(g[1], Complex64::new(0.0, 0.0));
        for (k, n) in [3usize, 5, 7, 9].iter().enumerate() {
            let expect = 4.0 / (*n as f64 * PI * w);
            assert!((g[k + 2] - expect).norm() <= 1e-9 * expect, "n={n} w={w}");
        }
    }
}

#[test]
fn identity_reset_reduces_to_base_linear() {
    let crone = Crone::new(-0.4, 2.0 * PI * 2.5, None, None).unwrap();
    let mut elems = vec![
        ResetElement::fore(30.0, 1.0).unwrap(),
        ResetElement::sore(30.0, 0.5, 1.0).unwrap(),
        ResetElement::sosre(12.0, 1.0, 1.0).unwrap(),
        ResetElement::fosre(2.0 * PI * 2.0, 1.0, 1.0, crone).unwrap(),
    ];
    elems.push(
        ResetElement::general(
            DMatrix::from_row_slice(2, 2, &[-3.0, 1.0, -2.0, -0.5]),
            DVector::from_column_slice(&[1.0, 2.0]),
            RowDVector::from_row_slice(&[0.5, -1.0]),
            0.3,
            DMatrix::identity(2, 2),
        )
        .unwrap(),
    );
    for e in &elems {
        for w in grid() {
            let g = harmonics_at(e, w, &[1, 3, 5, 7]).unwrap();
            let lin = e.sys.freq_response(w);
            assert!(
                (g[0] - lin).norm() <= 1e-12 * lin.norm(),
                "{:?} w={w}",
                e.kind
            );
            for gn in &g[1..] {
                assert!(gn.norm() <= 1e-12 * lin.norm());
            }
        }
    }
}

#[test]
fn cancellation_free_theta_matches_literal_formula() {
    let elems = [
        ResetElement::fore(3.0, 0.2).unwrap(),
        ResetElement::sore(5.0, 0.7, -0.3).unwrap(),
        ResetElement::sosre(4.0, 1.0, 0.2).unwrap(),
        ResetElement::fosre(
            2.0 * PI * 3.18,
            1.0,
            0.2,
            Crone::new(-0.1, 2.0 * PI * 0.8, Some(2.0 * PI * 80.0), Some(3)).unwrap(),
        )
        .unwrap(),
    ];
    for e in &elems {
        for &w in &[0.7, 3.0, 10.0, 40.0] {
            let lit = theta_d_literal(e, w).unwrap() * &e.sys.b;
            let ours = theta_d_b(e, w).unwrap();
            let err = (&lit - &ours).norm() / ours.norm().max(1e-300);
            assert!(err < 1e-8, "{:?} w={w}: rel err {err}", e.kind);
        }
    }
}

#[test]
fn fore_first_harmonic_matches_known_gfore_df() {
    // Far above ω_r a zero-reset FORE is an integrator ω_r/s: its DF tends to ω_r × Clegg's.
    let wr = 1.0;
    let e = ResetElement::fore(wr, 0.0).unwrap();
    let w = 1e4;
    let g = harmonics_at(&e, w, &[1]).unwrap()[0];
    let clegg = Complex64::new(4.0 / PI, -1.0) / w * wr;
    assert!((g - clegg).norm() < 1e-3 * clegg.norm());
}

#[test]
fn modal_sweep_matches_direct_formulas() {
    use crate::presets::preset;
    let w = grid();
    let ns = [1, 3, 5, 7, 9];
    let mut used_modal = 0;
    for name in crate::presets::paper_names() {
        let Some(el) = preset(name).unwrap().build().unwrap().element else {
            continue;
        };
        if Modal::new(&el).is_some() {
            used_modal += 1;
        }
        let sweep = hosidf(&el, &w, &ns).unwrap();
        for (k, &wk) in w.iter().enumerate() {
            let direct = harmonics_at(&el, wk, &ns).unwrap();
            for (h, d) in sweep.harmonics.iter().zip(&direct) {
                let scale = direct[0].norm();
                assert!(
                    (h.values[k] - d).norm() <= 1e-10 * scale,
                    "{name} n={} w={wk}: {} vs {d}",
                    h.n,
                    h.values[k]
                );
            }
        }
    }
    // Every preset but the SORE/SOSRE ones (β = 1: a repeated pole, not diagonalisable) takes
    // the fast path, the Clegg integrator (A = 0) included, or the benchmark measures nothing.
    assert!(used_modal >= 7, "modal path used for {used_modal} presets");
}

#[test]
fn modal_sweep_of_a_crone_64_element_matches_direct_formulas() {
    let mut d = crate::presets::preset("fig-fosre").unwrap();
    if let Some(crate::design::ElementSpec::Fosre { crone_n, .. }) = d.element.as_mut() {
        *crone_n = Some(64);
    }
    let el = d.build().unwrap().element.unwrap();
    assert!(
        Modal::new(&el).is_some(),
        "the 65-state element is diagonalisable"
    );
    let w: Vec<f64> = (0..25).map(|k| 0.05 * 10f64.powf(k as f64 / 6.0)).collect();
    let ns = [1, 3, 5];
    let sweep = hosidf(&el, &w, &ns).unwrap();
    for (k, &wk) in w.iter().enumerate() {
        let direct = harmonics_at(&el, wk, &ns).unwrap();
        for (h, d) in sweep.harmonics.iter().zip(&direct) {
            let err = (h.values[k] - d).norm() / direct[0].norm();
            assert!(err <= 1e-10, "n={} w={wk}: {err:e}", h.n);
        }
    }
}

#[test]
fn normalised_harmonics_of_clegg_are_one_over_n_times_constant() {
    // |G_n|/|G₁| = (4/(nπ)) / |4/π − j| for the Clegg integrator, at every frequency.
    let r = hosidf(&ResetElement::clegg(), &grid(), &[1, 3, 5]).unwrap();
    let norm = r.normalised().unwrap();
    let g1 = Complex64::new(4.0 / PI, -1.0).norm();
    for (n, vals) in norm {
        let expect = if n == 1 {
            1.0
        } else {
            4.0 / (n as f64 * PI) / g1
        };
        assert!(vals.iter().all(|v| (v - expect).abs() < 1e-12), "n={n}");
    }
}

#[test]
fn bad_input_is_an_error() {
    let e = ResetElement::clegg();
    assert!(hosidf(&e, &[], &[1]).is_err());
    assert!(hosidf(&e, &[1.0, -2.0], &[1]).is_err());
    assert!(hosidf(&e, &[f64::NAN], &[1]).is_err());
    assert!(hosidf(&e, &[1.0], &[0]).is_err());
    assert!(hosidf(&e, &[1.0], &[]).is_err());
    // 1e-80 Hz is refused with the limit in Hz (it used to leak a NaN).
    let msg = hosidf(&e, &[2.0 * PI * 1e-80], &[1])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("between 1e-6 Hz and 1e9 Hz"), "{msg}");
}

#[test]
fn every_preset_is_finite_over_the_whole_frequency_range() {
    // The range edges stress e^{(π/ω)A} (10¹¹ s of flow at 1e-6 Hz): finite harmonics, and
    // at the low end the element tends to its base-linear DC behaviour (G₁ → C(−A)⁻¹B + D).
    let hz: Vec<f64> = [1e-6, 1e-3, 1.0, 1e3, 1e6, 1e9]
        .iter()
        .map(|f| 2.0 * PI * f)
        .collect();
    for (name, _) in crate::presets::PRESETS {
        let d = crate::presets::preset(name).unwrap();
        let Some(spec) = &d.element else { continue };
        let el = spec.build().unwrap();
        let r = hosidf(&el, &hz, &[1, 3, 5]).unwrap();
        for h in &r.harmonics {
            assert!(
                h.values
                    .iter()
                    .all(|g| g.re.is_finite() && g.im.is_finite()),
                "{name} n={}: {:?}",
                h.n,
                h.values
            );
        }
    }
}

#[test]
fn rank_one_reset_matches_the_full_solve() {
    // One resetting state: Δ_r⁻¹ by Sherman–Morrison must equal the LU of the full Δ_r (the same
    // modal coordinates, the rank-one structure ignored), and single-state elements must use it.
    use crate::presets::preset;
    let ns = [1, 3, 5, 7];
    let mut rank_one = 0;
    for name in crate::presets::paper_names() {
        let Some(el) = preset(name).unwrap().build().unwrap().element else {
            continue;
        };
        let Some(fast) = Modal::new(&el) else {
            continue;
        };
        if fast.rank_one.is_none() {
            continue;
        }
        rank_one += 1;
        let mut full = fast.clone();
        full.rank_one = None;
        let (mut a, mut b) = ([Complex64::new(0.0, 0.0); 4], [Complex64::new(0.0, 0.0); 4]);
        for w in grid() {
            fast.harmonics(w, &ns, &mut a).unwrap();
            full.harmonics(w, &ns, &mut b).unwrap();
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x - y).norm() <= 1e-12 * b[0].norm(),
                    "{name} ω={w}: {x} vs {y}"
                );
            }
        }
    }
    assert!(rank_one >= 5, "rank-one path used for {rank_one} presets");
}

#[test]
fn the_modal_form_is_decomposed_once_per_element_and_again_when_it_changes() {
    use std::sync::Arc;
    let mut el = crate::presets::preset("fig-fosre")
        .unwrap()
        .build()
        .unwrap()
        .element
        .unwrap();
    let first = Modal::of(&el).expect("diagonalisable");
    // ψ, the HOSIDF and a clone of the element all use the same decomposition.
    let _ = crate::psi::psi_response(&el, &[1.0, 10.0], crate::psi::PsiMethod::Crone).unwrap();
    let _ = hosidf(&el, &[1.0, 10.0], &[1, 3]).unwrap();
    assert!(Arc::ptr_eq(&first, &Modal::of(&el).unwrap()));
    assert!(Arc::ptr_eq(&first, &Modal::of(&el.clone()).unwrap()));
    // A changed matrix is decomposed anew, and the sweep follows it: doubling A and B is the
    // element at twice the frequency, G_n(2ω) of the original.
    el.sys.a *= 2.0;
    el.sys.b *= 2.0;
    let second = Modal::of(&el).unwrap();
    assert!(!Arc::ptr_eq(&first, &second));
    let scaled = hosidf(&el, &[2.0], &[1, 3]).unwrap();
    el.sys.a /= 2.0;
    el.sys.b /= 2.0;
    let original = hosidf(&el, &[1.0], &[1, 3]).unwrap();
    for (s, o) in scaled.harmonics.iter().zip(&original.harmonics) {
        assert!((s.values[0] - o.values[0]).norm() < 1e-12 * o.values[0].norm());
    }
    // So is a changed resetting state (the reset residues depend on it): none, then none to show.
    let r = el.reset_state;
    assert!(Modal::of(&el).unwrap().reset_state_transfer(10.0).is_some());
    el.reset_state = None;
    assert_eq!(Modal::of(&el).unwrap().reset_state_transfer(10.0), None);
    el.reset_state = r;
    assert!(Modal::of(&el).unwrap().reset_state_transfer(10.0).is_some());
}
