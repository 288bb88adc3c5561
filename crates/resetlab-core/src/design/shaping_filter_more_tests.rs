//! The C_s designer's random problems and its order-four search (continued from
//! `shaping_filter_tests`, whose independent evaluations these use).

use super::shaping_filter::candidate;
use super::shaping_filter_tests::{independent_violation, spec, TAU};
use super::*;
use crate::error::Error;

/// Random problems (p = 1, 2; ω_pk/ω_r over 10^{±4}, k_∞ over 10^{±3}, a cap or none) and the
/// ends of the frequency range: never a panic, every number finite, a feasible verdict within
/// tolerance by the independent check, an infeasible one with a message.
#[test]
fn random_problems_give_finite_answers() {
    let mut seed = 0x5eed_u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cases: Vec<CsDesignSpec> = (0..150)
        .map(|_| {
            let w_r = TAU * 10f64.powf(6.0 * rnd() - 3.0);
            CsDesignSpec {
                order: 1 + (rnd() * 2.0) as usize,
                w_r,
                w_pk: w_r * 10f64.powf(8.0 * rnd() - 4.0),
                k_inf: 10f64.powf(6.0 * rnd() - 3.0),
                phase_cap: (rnd() < 0.5).then(|| (200.0 * rnd() - 20.0).to_radians()),
            }
        })
        .collect();
    let (lo, hi) = (
        TAU * crate::error::FREQ_MIN_HZ,
        TAU * crate::error::FREQ_MAX_HZ,
    );
    for (w_r, w_pk) in [(lo, hi), (hi, lo), (lo, lo * 3.0), (hi / 3.0, hi)] {
        cases.push(CsDesignSpec {
            order: 2,
            w_r,
            w_pk,
            k_inf: 0.5,
            phase_cap: None,
        });
    }
    let mut feasible = 0;
    for s in &cases {
        let d = match design_cs(s) {
            Ok(d) => d,
            Err(Error::Frequency { .. }) => continue, // ω_pk drawn outside the accepted range
            Err(e) => panic!("{s:?}: {e}"),
        };
        let finite = |v: f64| assert!(v.is_finite(), "{s:?}: {v}");
        if let Some(f) = &d.filter {
            f.a.iter().chain(&f.b).copied().for_each(finite);
        }
        d.phase_at_peak.into_iter().chain(d.peak_w).for_each(finite);
        if let Some(r) = &d.residuals {
            r.eq.iter()
                .copied()
                .chain([r.k_inf, r.slope, r.curvature, r.band_excess])
                .for_each(finite);
            [r.min_damping, r.root_decades]
                .into_iter()
                .chain(r.cap_excess)
                .for_each(finite);
        }
        match &d.verdict {
            CsVerdict::Feasible => {
                feasible += 1;
                let f = d.filter.as_ref().unwrap();
                let v = independent_violation(&f.a, &f.b, s, d.phase_at_peak.unwrap());
                assert!(v <= 1e-6, "{s:?}: {v:e}");
            }
            CsVerdict::Infeasible { residual, message } => {
                assert!(!message.is_empty() && !residual.is_nan());
                assert!(d.block().is_err());
            }
        }
    }
    println!("{feasible} of {} feasible", cases.len());
    assert!(feasible >= 5);
}

/// The toolbox's documented call, `design_Cs_maxPhase(0.3, 2π·10, 4, 2π·26, 40)`: a solution on
/// the cap; and without the cap p = 4 against a grid over (asinh u₁, log₁₀ δ) of 61 × 61 points
/// (the designer's is 31 × 31), each with 601 points of the top coefficient.
#[test]
fn order_four_the_toolbox_call_and_a_grid_search() {
    let s = spec(4, 2.6, 0.3, Some(40.0));
    let d = design_cs(&s).unwrap();
    assert!(d.feasible(), "{:?}", d.verdict);
    let f = d.filter.as_ref().unwrap();
    let phi = d.phase_at_peak.unwrap();
    let v = independent_violation(&f.a, &f.b, &s, phi);
    println!(
        "p=4 toolbox call: φ = {:.6}°, violation {v:e}, a {:?}, b {:?}",
        phi.to_degrees(),
        f.a,
        f.b
    );
    assert!(v <= 1e-6 && phi.to_degrees() > 39.9);

    let (nu, k) = (3.24, 0.3);
    let s = spec(4, nu, k, None);
    let d = design_cs(&s).unwrap();
    let phi = d.phase_at_peak.unwrap();
    let ln_k = |u: &[f64]| candidate::split(4, nu, u).map(|sp| sp.ln_k - k.ln());
    let mut best = f64::NEG_INFINITY;
    for i in 0..61 * 61 {
        let u1 = (-6.0 + 12.0 * (i % 61) as f64 / 60.0).sinh();
        let delta = 10f64.powf(-8.0 + 12.0 * (i / 61) as f64 / 60.0);
        let u2 = (delta - 6.0 + 4.0 * u1) / 2.0;
        let (r0, d0) = (1.0 - u1 + u2, 7.0 - 5.0 * u1 + 3.0 * u2);
        // w = −u₃: R = r0 + w, D = d0 + w; the window −d0 < w < −r0.
        let w = |j: usize| -d0 + (d0 - r0) * j as f64 / 602.0;
        let mut prev: Option<(f64, f64)> = None;
        for j in 1..=601 {
            let g = ln_k(&[u1, u2, -w(j)]);
            if let (Some((wp, gp)), Some(gc)) = (prev, g) {
                if (gp < 0.0) != (gc < 0.0) {
                    let (mut lo, mut glo, mut hi) = (wp, gp, w(j));
                    for _ in 0..60 {
                        let m = 0.5 * (lo + hi);
                        let Some(gm) = ln_k(&[u1, u2, -m]) else { break };
                        if (gm < 0.0) == (glo < 0.0) {
                            (lo, glo) = (m, gm);
                        } else {
                            hi = m;
                        }
                    }
                    if let Some(sp) = candidate::split(4, nu, &[u1, u2, -0.5 * (lo + hi)]) {
                        let (z, q) = sp.zeros_poles(nu);
                        let (a, b) = (candidate::from_roots(&z), candidate::from_roots(&q));
                        let ph = candidate::phase(&z, &q, nu);
                        if ph > best && (sp.ln_k - k.ln()).abs() < 1e-9 {
                            let ok =
                                std::panic::catch_unwind(|| independent_violation(&a, &b, &s, ph));
                            if ok.is_ok_and(|v| v <= 1e-6) {
                                best = ph;
                            }
                        }
                    }
                }
            }
            prev = g.map(|g| (w(j), g));
        }
    }
    println!(
        "p=4: design {:.6}°, grid {:.6}°",
        phi.to_degrees(),
        best.to_degrees()
    );
    assert!(d.feasible() && best.is_finite() && phi >= best - 1e-9);
}
