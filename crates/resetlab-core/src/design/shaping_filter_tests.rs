//! The C_s designer against independent evaluations: its constraints from the coefficients by
//! this file's own arithmetic (Durand–Kerner roots, finite-difference phase), its phase against
//! a dense grid search over the same free coefficients, the toolbox's example, order 1's closed
//! form and bad input.

use super::shaping_filter::candidate;
use super::*;
use crate::catalogue::FactorSpec;
use crate::error::Error;
use num_complex::Complex64;

pub(super) const TAU: f64 = std::f64::consts::TAU;
pub(super) const W_R: f64 = TAU * 10.0;

pub(super) fn spec(order: usize, nu: f64, k_inf: f64, cap_deg: Option<f64>) -> CsDesignSpec {
    CsDesignSpec {
        order,
        w_r: W_R,
        w_pk: W_R * nu,
        k_inf,
        phase_cap: cap_deg.map(f64::to_radians),
    }
}

pub(super) fn poly(c: &[f64], x: Complex64) -> Complex64 {
    c.iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |v, &ck| v * x + ck)
}

pub(super) fn cs(a: &[f64], b: &[f64], nu: f64) -> Complex64 {
    let x = Complex64::new(0.0, nu);
    poly(a, x) / poly(b, x)
}

/// Durand–Kerner roots (ascending coefficients), independent of the companion matrix.
pub(super) fn dk_roots(c: &[f64]) -> Vec<Complex64> {
    let n = c.len() - 1;
    let lead = c[n];
    let mut z: Vec<Complex64> = (0..n)
        .map(|i| Complex64::from_polar(1.0, 0.4 + TAU * i as f64 / n as f64) * 0.9)
        .collect();
    for _ in 0..500 {
        for i in 0..n {
            let mut den = Complex64::new(lead, 0.0);
            for j in 0..n {
                if j != i {
                    den *= z[i] - z[j];
                }
            }
            let step = poly(c, z[i]) / den;
            z[i] -= step;
        }
    }
    z
}

/// The largest violation of every constraint, evaluated here: Eq_m as the toolbox writes them,
/// k_∞, dφ/d ln ν = 0 and d²φ/d(ln ν)² < 0 by extrapolated central differences, φ ≤ φ(ν_pk) on 2001 points of
/// the band, the cap, and stability with damping ≥ 0.02 from Durand–Kerner roots.
pub(super) fn independent_violation(a: &[f64], b: &[f64], s: &CsDesignSpec, phi: f64) -> f64 {
    let p = s.order;
    let nu = s.w_pk / s.w_r;
    let sgn = |l: usize| if l.is_multiple_of(2) { 1.0 } else { -1.0 };
    let mut worst: f64 = 0.0;
    for m in 1..=p {
        let mut e = 0.0;
        for (k, ak) in a.iter().enumerate() {
            for (l, bl) in b.iter().enumerate() {
                if k + l == 2 * m - 2 || k + l == 2 * m - 1 {
                    e += ak * bl * sgn(l);
                }
            }
        }
        worst = worst.max(e.abs());
    }
    worst = worst.max((a[p] / b[p] / s.k_inf - 1.0).abs());
    let at = |f: f64| cs(a, b, nu * f);
    // Central differences in ln ν, Richardson-extrapolated (h = 1e-3, 5e-4): error O(h⁴).
    let diff = |h: f64| {
        let up = (at(h.exp()) / at(1.0)).arg();
        let down = (at(1.0) / at((-h).exp())).arg();
        ((up + down) / (2.0 * h), (up - down) / (h * h))
    };
    let ((s1, c1), (s2, c2)) = (diff(1e-3), diff(5e-4));
    let (slope, curvature) = ((4.0 * s2 - s1) / 3.0, (4.0 * c2 - c1) / 3.0);
    worst = worst.max(slope.abs());
    assert!(curvature < 0.0, "not a maximum: {curvature}");
    for i in 0..=2000 {
        let t = -0.6 + 1.2 * i as f64 / 2000.0;
        worst = worst.max((at(10f64.powf(t)) / at(1.0)).arg());
    }
    if let Some(cap) = s.phase_cap {
        worst = worst.max(phi - cap);
    }
    for r in dk_roots(a).into_iter().chain(dk_roots(b)) {
        assert!(r.re < 0.0, "unstable root {r}");
        worst = worst.max(CS_MIN_DAMPING - 1e-12 - (-r.re / r.norm()));
    }
    worst
}

#[test]
fn feasible_designs_hold_every_constraint_to_1e6() {
    for (p, nu, k, cap) in [
        (2, 3.24, 0.8, None),
        (2, 9.5, 0.3, Some(15.0)),
        (3, 3.24, 0.3, Some(15.0)),
        (3, 2.6, 0.3, None),
        (4, 9.5, 0.3, Some(60.0)),
    ] {
        let s = spec(p, nu, k, cap);
        let t = std::time::Instant::now();
        let d = design_cs(&s).unwrap();
        let took = t.elapsed();
        assert!(d.feasible(), "{p} {nu} {k}: {:?}", d.verdict);
        let f = d.filter.as_ref().unwrap();
        let phi = d.phase_at_peak.unwrap();
        let v = independent_violation(&f.a, &f.b, &s, phi);
        let own = d.residuals.as_ref().unwrap().max_violation();
        println!(
            "p={p} ν={nu} k={k} cap={cap:?}: φ = {:.6}°, violation {v:e} (own {own:e}), {took:?}",
            phi.to_degrees()
        );
        assert!(v <= 1e-6 && own <= 1e-6);
        // The phase reported is the unwrapped phase: equal to the principal value here.
        assert!((cs(&f.a, &f.b, nu).arg() - phi).abs() < 1e-12);
        let peak = d.peak_w.unwrap() / W_R;
        assert!((peak / nu - 1.0).abs() < 1e-6, "peak at {peak}");
    }
}

/// p = 2 solved by hand: u = c₂ν² gives h = (1 − u)²/((3 − u)ν⁴) (the peak), k_∞ gives
/// b₂ = √(h/k), a₂ = √(hk), the x³ coefficient a₁ = (a₂ − c₂)/(b₂ − a₂), Eq_1 b₁ = a₁ + 1, and
/// the x² coefficient leaves F(u) = a₂ + b₂ − a₁b₁ − c₂ = 0.
fn p2_closed_form(nu: f64, k: f64, u: f64) -> Option<([f64; 3], [f64; 3], f64)> {
    let c = u / (nu * nu);
    let h = (1.0 - u).powi(2) / ((3.0 - u) * nu.powi(4));
    if h.is_nan() || h <= 0.0 {
        return None;
    }
    let (a2, b2) = ((h * k).sqrt(), (h / k).sqrt());
    let a1 = (a2 - c) / (b2 - a2);
    let b1 = a1 + 1.0;
    Some(([1.0, a1, a2], [1.0, b1, b2], a2 + b2 - a1 * b1 - c))
}

/// Grid search for p = 2 over u: 200 000 points on [−40, 2.9], 22 001 on 3 − 10^{−[1, 12]} (h
/// grows without bound as u → 3), every sign change of F bisected
/// (60 steps), each root kept if it meets every constraint (independently checked); the best
/// phase and its coefficients.
fn p2_grid(nu: f64, k: f64, cap: Option<f64>) -> Option<(f64, [f64; 3], [f64; 3])> {
    let mut us: Vec<f64> = (0..200_000)
        .map(|i| -40.0 + 42.9 * i as f64 / 200_000.0)
        .collect();
    us.extend((0..=22_000).map(|i| 3.0 - 10f64.powf(-1.0 - 11.0 * i as f64 / 22_000.0)));
    let f = |u: f64| p2_closed_form(nu, k, u).map(|v| v.2);
    let mut best: Option<(f64, [f64; 3], [f64; 3])> = None;
    for pair in us.windows(2) {
        let (mut lo, mut hi) = (pair[0], pair[1]);
        let (Some(mut flo), Some(fhi)) = (f(lo), f(hi)) else {
            continue;
        };
        if (flo < 0.0) == (fhi < 0.0) || !flo.is_finite() || !fhi.is_finite() {
            continue;
        }
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            let Some(fm) = f(m) else { break };
            if (fm < 0.0) == (flo < 0.0) {
                (lo, flo) = (m, fm);
            } else {
                hi = m;
            }
        }
        let Some((a, b, res)) = p2_closed_form(nu, k, 0.5 * (lo + hi)) else {
            continue;
        };
        let stable = a.iter().chain(&b).all(|v| *v > 0.0)
            && a[1] / (2.0 * a[2].sqrt()) >= CS_MIN_DAMPING
            && b[1] / (2.0 * b[2].sqrt()) >= CS_MIN_DAMPING;
        if res.abs() > 1e-9 || !stable {
            continue;
        }
        let phi = (Complex64::new(1.0 - a[2] * nu * nu, a[1] * nu)).arg()
            - (Complex64::new(1.0 - b[2] * nu * nu, b[1] * nu)).arg();
        let d: f64 = 1e-4;
        let curv = (cs(&a, &b, nu * d.exp()) / cs(&a, &b, nu)).arg()
            - (cs(&a, &b, nu) / cs(&a, &b, nu * (-d).exp())).arg();
        let band = (0..=400)
            .map(|i| {
                (cs(&a, &b, nu * 10f64.powf(-0.6 + 1.2 * i as f64 / 400.0)) / cs(&a, &b, nu)).arg()
            })
            .fold(f64::NEG_INFINITY, f64::max);
        let capped = cap.is_none_or(|c| phi <= c);
        if curv < 0.0 && band <= 1e-12 && capped && best.is_none_or(|b| phi > b.0) {
            best = Some((phi, a, b));
        }
    }
    best
}

#[test]
fn order_two_phase_is_at_least_the_grid_search_and_is_its_closed_form() {
    let mut feasible = 0;
    let cases = [
        (3.24, 0.8, None),
        (9.5, 0.3, None),
        (2.0, 0.9, Some(20.0)),
        (30.0, 0.05, None),
        (5.0, 0.7, Some(20.0)),
        (3.24, 0.3, Some(15.0)),
    ];
    for (nu, k, cap) in cases {
        let d = design_cs(&spec(2, nu, k, cap)).unwrap();
        let grid = p2_grid(nu, k, cap.map(f64::to_radians));
        let Some((gphi, ga, gb)) = grid else {
            println!(
                "p=2 ν={nu} k={k} cap={cap:?}: no solution on the grid; design {:?}",
                d.verdict
            );
            assert!(!d.feasible());
            continue;
        };
        feasible += 1;
        assert!(d.feasible(), "{nu} {k}: {:?}", d.verdict);
        let phi = d.phase_at_peak.unwrap();
        println!(
            "p=2 ν={nu} k={k} cap={cap:?}: design {:.9}°, grid {:.9}°",
            phi.to_degrees(),
            gphi.to_degrees()
        );
        assert!(phi >= gphi - 1e-9);
        let f = d.filter.unwrap();
        for (x, y) in f.a.iter().zip(&ga).chain(f.b.iter().zip(&gb)) {
            assert!(
                (x - y).abs() <= 1e-7 * y.abs().max(1.0),
                "{:?} {:?} vs {ga:?} {gb:?}",
                f.a,
                f.b
            );
        }
    }
    assert!(feasible >= 3);
}

/// The toolbox's example: p = 2, k_∞ = 0.3, ω_pk = 3.24 ω_r, φ_max = 15°. No C_s exists (the
/// grid finds none either); the lowest ω_pk with a solution is ≈ 9.35 ω_r, near where the
/// toolbox's own least-infeasible point put its peak (x ≳ 9.4).
#[test]
fn the_toolbox_example_is_infeasible_and_says_so() {
    let s = spec(2, 3.24, 0.3, Some(15.0));
    let d = design_cs(&s).unwrap();
    let CsVerdict::Infeasible { residual, message } = &d.verdict else {
        panic!("feasible: {:?}", d.filter)
    };
    println!("{message} (residual {residual})");
    assert!(residual.is_finite() && *residual > 0.1);
    assert!(message.contains("0.588"), "{message}");
    assert!(d.block().is_err());
    assert!(p2_grid(3.24, 0.3, Some(15f64.to_radians())).is_none());
    // The lowest feasible ω_pk/ω_r by bisection on the verdict.
    let (mut lo, mut hi) = (3.24, 20.0);
    assert!(design_cs(&spec(2, hi, 0.3, Some(15.0))).unwrap().feasible());
    for _ in 0..30 {
        let m = 0.5 * (lo + hi);
        if design_cs(&spec(2, m, 0.3, Some(15.0))).unwrap().feasible() {
            hi = m;
        } else {
            lo = m;
        }
    }
    println!("lowest ω_pk/ω_r with a solution: {hi:.4}");
    assert!(hi > 9.0 && hi < 9.6, "{hi}");
}

#[test]
fn order_three_phase_is_at_least_a_dense_grid_search() {
    // Grid: u₁ on 1201 points of asinh u₁ ∈ [−6, 6] (the designer's is 601 points) and, for each,
    // u₂ on 1601 points of the window where the phase at ω_pk is positive, the sign changes of
    // ln k − ln k_∞ bisected; the designer's P, split and checks are reused only for
    // evaluation at the grid's roots, then checked independently.
    let (nu, k) = (3.24, 0.3);
    let s = spec(3, nu, k, None);
    let d = design_cs(&s).unwrap();
    let phi = d.phase_at_peak.unwrap();
    let ln_k = |u: &[f64]| candidate::split(3, nu, u).map(|sp| sp.ln_k - k.ln());
    let mut best = f64::NEG_INFINITY;
    for i in 0..=1200 {
        let u1 = (-6.0 + 12.0 * i as f64 / 1200.0).sinh();
        let (r0, d0) = (1.0 - u1, 5.0 - 3.0 * u1); // R and (2p − 1)R − νR′ without u₂
        if d0 <= r0 {
            continue;
        }
        let w = |j: usize| -d0 + (d0 - r0) * j as f64 / 1601.0; // w = u₂: R = r0 + w
        let mut prev: Option<(f64, f64)> = None;
        for j in 1..=1600 {
            let g = ln_k(&[u1, w(j)]);
            if let (Some((wp, gp)), Some(gc)) = (prev, g) {
                if (gp < 0.0) != (gc < 0.0) {
                    let (mut lo, mut glo, mut hi) = (wp, gp, w(j));
                    for _ in 0..60 {
                        let m = 0.5 * (lo + hi);
                        let Some(gm) = ln_k(&[u1, m]) else { break };
                        if (gm < 0.0) == (glo < 0.0) {
                            (lo, glo) = (m, gm);
                        } else {
                            hi = m;
                        }
                    }
                    if let Some(sp) = candidate::split(3, nu, &[u1, 0.5 * (lo + hi)]) {
                        let (z, q) = sp.zeros_poles(nu);
                        let (a, b) = (candidate::from_roots(&z), candidate::from_roots(&q));
                        let ph = cs(&a, &b, nu).arg();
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
        "p=3: design {:.6}°, grid {:.6}°",
        phi.to_degrees(),
        best.to_degrees()
    );
    assert!(best.is_finite() && phi >= best - 1e-9);
}

#[test]
fn order_one_is_closed_form_and_never_a_peak() {
    let k = 0.3;
    let d = design_cs(&spec(1, 2.0, k, None)).unwrap();
    assert!(!d.feasible());
    let f = d.filter.as_ref().unwrap();
    assert_eq!(f.a, vec![1.0, k / (1.0 - k)]);
    assert_eq!(f.b, vec![1.0, 1.0 / (1.0 - k)]);
    let r = d.residuals.as_ref().unwrap();
    assert!(r.eq[0].abs() < 1e-15 && r.k_inf.abs() < 1e-15);
    // The only stationary phase, at ν = (1 − k)/√k, is a minimum.
    let nu = (1.0 - k) / k.sqrt();
    let dd: f64 = 1e-4;
    let at = |x: f64| cs(&f.a, &f.b, x);
    let up = (at(nu * dd.exp()) / at(nu)).arg();
    let down = (at(nu) / at(nu * (-dd).exp())).arg();
    assert!(((up + down) / (2.0 * dd)).abs() < 1e-7 && up - down > 0.0);
    assert!(d.peak_w.is_none());
    for k in [1.0, 2.0] {
        let d = design_cs(&spec(1, 2.0, k, None)).unwrap();
        assert!(!d.feasible() && d.filter.is_none());
    }
}

#[test]
fn the_block_is_the_filter_in_s() {
    let d = design_cs(&spec(2, 3.24, 0.8, None)).unwrap();
    let f = d.filter.as_ref().unwrap();
    let block = d.block().unwrap();
    let [factor] = block.factors.as_slice() else {
        panic!("one factor")
    };
    assert!(matches!(factor, FactorSpec::Tf { .. }));
    for w in [0.1, 1.0, 30.0, W_R, 3.24 * W_R, 1e4] {
        let want = cs(&f.a, &f.b, w / W_R);
        let got = factor.response(w);
        assert!(
            (got - want).norm() <= 1e-12 * want.norm(),
            "{w}: {got} vs {want}"
        );
        assert!((f.response(w) - want).norm() <= 1e-14 * want.norm());
    }
}

#[test]
fn bad_input_is_an_error() {
    let ok = spec(2, 3.24, 0.8, None);
    let bad = [
        CsDesignSpec {
            order: 0,
            ..ok.clone()
        },
        CsDesignSpec {
            order: 5,
            ..ok.clone()
        },
        CsDesignSpec {
            w_r: f64::NAN,
            ..ok.clone()
        },
        CsDesignSpec {
            w_r: 0.0,
            ..ok.clone()
        },
        CsDesignSpec {
            w_pk: -1.0,
            ..ok.clone()
        },
        CsDesignSpec {
            w_pk: f64::INFINITY,
            ..ok.clone()
        },
        CsDesignSpec {
            k_inf: 0.0,
            ..ok.clone()
        },
        CsDesignSpec {
            k_inf: -0.3,
            ..ok.clone()
        },
        CsDesignSpec {
            k_inf: f64::NAN,
            ..ok.clone()
        },
        CsDesignSpec {
            phase_cap: Some(f64::NAN),
            ..ok.clone()
        },
    ];
    for s in bad {
        let e = design_cs(&s).unwrap_err();
        assert!(!e.to_string().is_empty());
    }
    assert!(matches!(
        cs_residuals(&[1.0], &[1.0, 2.0, 3.0], &ok),
        Err(Error::Dimension(_))
    ));
    assert!(cs_residuals(&[1.0, f64::NAN, 1.0], &[1.0, 2.0, 3.0], &ok).is_err());
    assert!(cs_residuals(&[2.0, 1.0, 1.0], &[1.0, 2.0, 3.0], &ok).is_err());
    // Coefficients of an unstable or improper C_s are evaluated, not refused: they just fail.
    let r = cs_residuals(&[1.0, -1.0, 1.0], &[1.0, 2.0, 0.0], &ok);
    assert!(r.is_err() || r.is_ok_and(|r| r.max_violation() > 1e-6));
}
