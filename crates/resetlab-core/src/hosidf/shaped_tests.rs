//! The shaped HOSIDF (resets at ωt = φ + kπ) against the paper's at φ = 0, the Clegg integrator's
//! closed form, and itself: the modal sweep against the direct formulas, the rank-one solve
//! against the full one, π-periodicity in φ. The simulated truth is in `sim/shaped_tests.rs`.

use super::*;
use crate::lti::StateSpace;

/// The preset elements the brief names, CRONE ones (poles over 5 decades) included.
const ELEMENTS: [&str; 8] = [
    "clegg",
    "gci",
    "fore",
    "sore",
    "sosre",
    "fosre",
    "fig-fosre",
    "set1-fosre",
];
const NS: [usize; 6] = [1, 2, 3, 5, 7, 9];

fn element(name: &str) -> ResetElement {
    crate::presets::preset(name)
        .and_then(|d| d.build_element_only())
        .unwrap()
}

fn grid() -> Vec<f64> {
    (0..31).map(|k| 0.05 * 10f64.powf(k as f64 / 6.0)).collect()
}

/// |a − b| relative to |b|, and to |G₁| where b is far below it (a harmonic near a zero).
fn rel(a: Complex64, b: Complex64, g1: Complex64) -> f64 {
    (a - b).norm() / b.norm().max(1e-6 * g1.norm()).max(1e-300)
}

#[test]
fn phase_zero_is_the_unshaped_hosidf() {
    let mut worst: f64 = 0.0;
    for name in ELEMENTS {
        let el = element(name);
        let w = grid();
        let sweep = hosidf(&el, &w, &NS).unwrap();
        let shaped = hosidf_shaped(&el, &w, |_| 0.0, &NS).unwrap();
        for (k, &wk) in w.iter().enumerate() {
            let plain = harmonics_at(&el, wk, &NS).unwrap();
            let direct = harmonics_at_shaped(&el, wk, 0.0, &NS).unwrap();
            for (i, &n) in NS.iter().enumerate() {
                let (a, b) = (shaped.harmonics[i].values[k], sweep.harmonics[i].values[k]);
                for (x, y, path) in [(direct[i], plain[i], "direct"), (a, b, "modal")] {
                    let err = rel(x, y, plain[0]);
                    worst = worst.max(err);
                    assert!(
                        err <= 1e-13,
                        "{name} {path} n={n} ω={wk}: {x} vs {y} ({err:e})"
                    );
                }
            }
        }
    }
    eprintln!("φ = 0 vs the unshaped HOSIDF: worst relative difference {worst:e}");
}

#[test]
fn clegg_with_a_reset_phase_is_analytic() {
    // x = (cos φ − cos ωt)/ω between resets: u = −cos(ωt)/ω plus cos φ/ω times a square wave
    // switching at ωt = φ + kπ, (4/π) Σ sin(n(ωt − φ))/n, so
    // H₁ = −j/ω + 4 cos φ e^{−jφ}/(πω) and H_n = 4 cos φ e^{−jnφ}/(nπω).
    let el = ResetElement::clegg();
    for &w in &[0.3, 2.0, 50.0] {
        for k in 0..8 {
            let phi = -1.4 + 0.4 * k as f64;
            let h = harmonics_at_shaped(&el, w, phi, &[1, 3, 5, 7]).unwrap();
            for (slot, n) in [1usize, 3, 5, 7].iter().enumerate() {
                let sq = Complex64::from_polar(
                    4.0 * phi.cos() / (*n as f64 * PI * w),
                    -(*n as f64) * phi,
                );
                let want = if *n == 1 {
                    sq - Complex64::new(0.0, 1.0 / w)
                } else {
                    sq
                };
                assert!(
                    (h[slot] - want).norm() <= 1e-13 * (1.0 / w),
                    "ω={w} φ={phi} n={n}: {} vs {want}",
                    h[slot]
                );
            }
        }
    }
}

#[test]
fn modal_shaped_sweep_matches_direct_formulas() {
    // Through a C_s evaluator (a lead), and with the rank-one solve against the full LU.
    let cs = StateSpace::lead_lag(2.0, 300.0).unwrap();
    let phase = |w: f64| shaping_phase(cs.freq_response(w)).unwrap();
    let w = grid();
    let mut worst: f64 = 0.0;
    for name in ELEMENTS {
        let el = element(name);
        let sweep = hosidf_shaped(&el, &w, phase, &NS).unwrap();
        let modal = Modal::new(&el);
        let full = modal.clone().map(|mut m| {
            m.rank_one = None;
            m
        });
        let mut buf = [Complex64::new(0.0, 0.0); NS.len()];
        for (k, &wk) in w.iter().enumerate() {
            let direct = harmonics_at_shaped(&el, wk, phase(wk), &NS).unwrap();
            if let Some(f) = &full {
                f.harmonics_shaped(wk, phase(wk), &NS, &mut buf).unwrap();
            } else {
                buf.copy_from_slice(&direct);
            }
            for (i, d) in direct.iter().enumerate() {
                for x in [sweep.harmonics[i].values[k], buf[i]] {
                    let err = (x - d).norm() / direct[0].norm();
                    worst = worst.max(err);
                    assert!(err <= 1e-10, "{name} n={} ω={wk}: {x} vs {d}", NS[i]);
                }
            }
        }
    }
    eprintln!("shaped modal sweep vs direct: worst {worst:e}");
}

#[test]
fn the_shaped_hosidf_is_pi_periodic_in_the_phase_and_odd() {
    let el = element("set1-fosre");
    for &w in &[3.0, 30.0, 300.0] {
        for &phi in &[-2.0, -0.3, 0.4, 1.5] {
            let a = harmonics_at_shaped(&el, w, phi, &NS).unwrap();
            let b = harmonics_at_shaped(&el, w, phi + PI, &NS).unwrap();
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x - y).norm() <= 1e-12 * a[0].norm(),
                    "ω={w} φ={phi}: {x} vs {y}"
                );
            }
            assert_eq!(a[1], Complex64::new(0.0, 0.0));
        }
    }
}

#[test]
fn a_bad_phase_is_an_error() {
    let el = ResetElement::clegg();
    assert!(harmonics_at_shaped(&el, 1.0, f64::NAN, &[1]).is_err());
    assert!(harmonics_at_shaped(&el, -1.0, 0.0, &[1]).is_err());
    assert!(harmonics_at_shaped(&el, 1.0, 0.0, &[]).is_err());
    assert!(hosidf_shaped(
        &el,
        &[1.0, 2.0],
        |w| if w > 1.5 { f64::INFINITY } else { 0.0 },
        &[1]
    )
    .is_err());
    assert!(shaping_phase(Complex64::new(0.0, 0.0)).is_err());
    assert!((shaping_phase(Complex64::new(0.0, 2.0)).unwrap() + PI / 2.0).abs() < 1e-15);
}
