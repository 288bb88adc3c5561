//! The Ψ bound on the toolbox's aggressive loop: its notch pair F (C_pre), F⁻¹ (C_pos) leaves L₁
//! unchanged to rounding, scales the predicted harmonics by |F(jω)| |F⁻¹(jnω)| exactly, and where
//! W ≤ Ψ the shaped loop's σ₂ is below the target.

use num_complex::Complex64;

use super::*;
use crate::catalogue::FactorSpec;
use crate::design::{Block, Design};
use crate::presets::preset;
use crate::units::{hz_to_rad_s, log_space, rad_s_to_hz};

const SIGMA2_MAX: f64 = 0.15;
/// The toolbox's example keeps the harmonics up to 31.
const N: usize = 31;

/// toolbox-aggressive (with the pair), the same loop without it, and F.
fn with_and_without() -> (Design, Design, Block) {
    let shaped = preset("toolbox-aggressive").unwrap();
    let mut plain = shaped.clone();
    let lp = plain.loop_.as_mut().unwrap();
    let f = lp.c_pre.take().unwrap();
    let pos = &mut lp.c_pos.as_mut().unwrap().factors;
    let f_inv = pos.pop().unwrap();
    // F⁻¹ is F with ζ_z and ζ_p swapped.
    match (&f.factors[..], &f_inv) {
        (
            [FactorSpec::Notch {
                w_n_hz,
                zeta_z,
                zeta_p,
            }],
            FactorSpec::Notch {
                w_n_hz: w,
                zeta_z: zz,
                zeta_p: zp,
            },
        ) => assert!(w_n_hz == w && zeta_z == zp && zeta_p == zz),
        other => panic!("not the notch pair: {other:?}"),
    }
    (shaped, plain, f)
}

#[test]
fn a_complementary_pair_leaves_l1_unchanged() {
    let (shaped, plain, _) = with_and_without();
    let (a, b) = (shaped.build().unwrap(), plain.build().unwrap());
    let (ga, gb) = (a.general().unwrap(), b.general().unwrap());
    let el = a.element.as_ref();
    for w in log_space(hz_to_rad_s(0.1), hz_to_rad_s(1e4), 500) {
        for base_linear in [false, true] {
            let (la, lb) = (
                ga.l1(el, w, base_linear).unwrap(),
                gb.l1(el, w, base_linear).unwrap(),
            );
            assert!(
                (la - lb).norm() <= 1e-14 * lb.norm(),
                "{} Hz: {la} vs {lb}",
                rad_s_to_hz(w)
            );
        }
    }
}

#[test]
fn the_pair_scales_the_harmonics_by_f_and_f_inverse() {
    let (shaped, plain, f) = with_and_without();
    let freqs = log_space(hz_to_rad_s(1.0), hz_to_rad_s(500.0), 60);
    let a = shaped
        .build()
        .unwrap()
        .closed_loop_hosisf(&freqs, N)
        .unwrap();
    let b = plain
        .build()
        .unwrap()
        .closed_loop_hosisf(&freqs, N)
        .unwrap();
    let chain = crate::design::chain_of(&f, "F").unwrap();
    let fr = |w: f64| chain.eval(Complex64::new(0.0, w));
    for (ha, hb) in a.hosisf.iter().zip(&b.hosisf) {
        for (k, &w) in freqs.iter().enumerate() {
            let n = ha.n as f64;
            let scale = if ha.n == 1 {
                1.0
            } else {
                fr(w).norm() / fr(n * w).norm()
            };
            let (x, y) = (ha.values[k].norm(), hb.values[k].norm() * scale);
            assert!(
                (x - y).abs() <= 1e-9 * y.max(1e-300),
                "n = {} at {} Hz: {x} vs {y}",
                ha.n,
                rad_s_to_hz(w)
            );
        }
    }
}

#[test]
fn where_the_weight_is_below_psi_the_shaped_sigma2_is_below_the_target() {
    let (shaped, plain, f) = with_and_without();
    let freqs = log_space(hz_to_rad_s(0.1), hz_to_rad_s(2000.0), 1000);
    let a = shaped
        .build()
        .unwrap()
        .closed_loop_hosisf(&freqs, N)
        .unwrap();
    let b = plain
        .build()
        .unwrap()
        .closed_loop_hosisf(&freqs, N)
        .unwrap();
    let bound = shaping_bound(&b, &f, SIGMA2_MAX).unwrap();
    let target = 100.0 * SIGMA2_MAX;
    for (k, &ok) in bound.guaranteed.iter().enumerate() {
        if ok {
            assert!(
                a.sigma2_percent[k] <= target * (1.0 + 1e-9),
                "{} Hz: σ₂ {} % with W {} ≤ Ψ {}",
                rad_s_to_hz(freqs[k]),
                a.sigma2_percent[k],
                bound.weight[k],
                bound.psi[k]
            );
        }
    }
    // For this pair W ≤ Ψ holds on the whole grid, 0.1 … 2000 Hz (docs/conventions.md quotes
    // it): closest near 26 Hz, where Ψ/W = 1.12. Without the pair σ₂ peaks at 24 %, with it 12 %.
    assert!(bound.guaranteed.iter().all(|&x| x));
    let (k, r) = (0..freqs.len())
        .map(|k| (k, bound.psi[k] / bound.weight[k]))
        .fold((0, f64::MAX), |m, x| if x.1 < m.1 { x } else { m });
    assert!((r - 1.124).abs() < 1e-3, "{r}");
    assert!((rad_s_to_hz(freqs[k]) - 26.0).abs() < 0.5);
    let peak = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    assert!(peak(&b.sigma2_percent) > 24.0 && peak(&a.sigma2_percent) < 12.1);
    // Ψ is finite where the loop has harmonics; a linear loop's Ψ is ∞.
    assert!(bound.psi.iter().all(|p| p.is_finite() && *p > 0.0));
    let pid = preset("toolbox-pid").unwrap().build().unwrap();
    let p = pid.closed_loop_hosisf(&freqs[..3], N).unwrap();
    assert!(psi_bound(&p, SIGMA2_MAX)
        .unwrap()
        .iter()
        .all(|x| x.is_infinite()));
    assert!(psi_bound(&p, 0.0).is_err() && psi_bound(&p, f64::NAN).is_err());
}

#[test]
fn the_weight_is_the_filters_formula() {
    // W = |F(jω)| max_{odd 3 ≤ n ≤ N} 1/|F(jnω)| for the notch F(s) = (x² + 2ζ_z x + 1)/(x² + 2ζ_p x + 1),
    // x = s/ω_n, written out; N = 1 has no harmonic to weigh.
    let (_, _, f) = with_and_without();
    let chain = crate::design::chain_of(&f, "F").unwrap();
    let (w_n, z_z, z_p) = (hz_to_rad_s(27.5), 1.0 / 6.0, 1.0 / 4.0);
    let notch = |w: f64| {
        let x = Complex64::new(0.0, w / w_n);
        ((x * x + 2.0 * z_z * x + 1.0) / (x * x + 2.0 * z_p * x + 1.0)).norm()
    };
    let freqs = [hz_to_rad_s(3.0), hz_to_rad_s(9.2), hz_to_rad_s(27.5)];
    let w = shaping_weight(&chain, &freqs, 7).unwrap();
    for (k, &wk) in freqs.iter().enumerate() {
        let want = notch(wk)
            * [3.0, 5.0, 7.0]
                .map(|n| 1.0 / notch(n * wk))
                .iter()
                .copied()
                .fold(0.0, f64::max);
        assert!((w[k] / want - 1.0).abs() < 1e-12, "{} vs {want}", w[k]);
    }
    assert_eq!(shaping_weight(&chain, &freqs, 1).unwrap(), [0.0; 3]);
}
