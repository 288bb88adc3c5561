//! θ_N (docs/conventions.md, "Stability and reliability from data"): invariant under moving D_r
//! between R and C_par, finite or not applicable with a reason on every preset, the same N as the
//! toolbox's products and as the Lur'e form's transfer functions, the branch-free test against the
//! toolbox's, and a measured plant against its model.

use num_complex::Complex64;

use super::theta::*;
use crate::catalogue::FactorSpec;
use crate::design::{Block, Design, ElementSpec};
use crate::frf::{parse_csv, to_csv, CsvFormat};
use crate::hosisf::LureForm;
use crate::presets::{names, preset};
use crate::units::hz_to_rad_s;

/// The preset with the element's feedthrough D_r moved from C_par (a gain) into R's D.
fn d_r_in_r(name: &str) -> Design {
    let mut d = preset(name).unwrap();
    let lp = d.loop_.as_mut().unwrap();
    let d_r = match lp.c_par.as_ref().map(|b| b.factors.as_slice()) {
        Some([FactorSpec::Gain { k }]) => *k,
        other => panic!("{name}: C_par is {other:?}"),
    };
    lp.c_par = None;
    match d.element.as_mut() {
        Some(ElementSpec::General { d, .. }) => {
            assert_eq!(*d, 0.0);
            *d = d_r;
        }
        other => panic!("{name}: {other:?}"),
    }
    d
}

#[test]
fn theta_n_is_unchanged_when_d_r_moves_between_r_and_c_par() {
    for name in [
        "toolbox-cglp",
        "toolbox-aggressive",
        "toolbox-aggressive-cs",
    ] {
        let a = preset(name).unwrap().build().unwrap();
        let b = d_r_in_r(name).build().unwrap();
        assert!(b.element.as_ref().unwrap().sys.d > 0.1, "{name}");
        let (ra, rb) = (a.theta_n().unwrap(), b.theta_n().unwrap());
        assert_eq!(ra.freq, rb.freq);
        assert_eq!(ra.verdict, rb.verdict);
        for (x, y) in ra.theta_deg.iter().zip(&rb.theta_deg) {
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(1.0),
                "{name}: {x} vs {y}"
            );
        }
        let (sa, sb) = (ra.summary.unwrap(), rb.summary.unwrap());
        assert!((sa.arc_deg - sb.arc_deg).abs() < 1e-12, "{name}");
        assert!((sa.spread_deg - sb.spread_deg).abs() < 1e-12, "{name}");
    }
}

#[test]
fn every_preset_gives_finite_numbers_or_not_applicable_with_a_reason() {
    for name in names() {
        let b = preset(name).unwrap().build().unwrap();
        let r = b.theta_n().unwrap();
        assert!(!r.reason.is_empty(), "{name}");
        let one_state = b.element.as_ref().is_some_and(|e| e.order() == 1);
        if !one_state {
            assert_eq!(r.verdict, ThetaVerdict::NotApplicable, "{name}");
            assert!(r.summary.is_none() && r.theta_deg.is_empty(), "{name}");
            continue;
        }
        assert_ne!(r.verdict, ThetaVerdict::NotApplicable, "{name}");
        assert!(r.freq.len() > 200 * 15, "{name}: {}", r.freq.len());
        for &t in &r.theta_deg {
            assert!(t.is_finite() && (-90.0..270.0).contains(&t), "{name}: {t}");
        }
        let s = r.summary.as_ref().unwrap();
        for x in [s.min_deg, s.max_deg, s.spread_deg, s.arc_deg, s.worst_freq] {
            assert!(x.is_finite(), "{name}: {s:?}");
        }
        assert_eq!(
            r.verdict == ThetaVerdict::Holds,
            s.arc_deg < 180.0,
            "{name}"
        );
        // The toolbox's spread on its fixed branch is never smaller than the smallest arc.
        assert!(s.arc_deg <= s.spread_deg + 1e-12, "{name}: {s:?}");
        assert!(
            !s.toolbox_test || r.verdict == ThetaVerdict::Holds,
            "{name}"
        );
        // A loop of models: the ends of 10⁻⁶ … 10⁹ Hz have settled, so they stand for the limits.
        assert_eq!(r.limits, [true, true], "{name}: {}", r.reason);
    }
}

/// N from the toolbox's products, C_R with its feedthrough: (Re(M̄₁M₂), Re(M̄₁M₃)).
fn n_by_products(b: &crate::design::BuiltDesign, w: f64) -> (f64, f64) {
    let g = b.general().unwrap();
    let el = b.element.as_ref().unwrap();
    let s = Complex64::new(0.0, w);
    let (c_r, d_r) = (el.sys.freq_response(w), el.sys.d);
    let c_par = g.par.as_ref().map_or(Complex64::ZERO, |p| p.eval(s));
    let l = g.pre.eval(s) * g.pos.eval(s) * g.plant.eval(s);
    let m1 = 1.0 + l * (c_r + c_par);
    let m2 = l * g.trigger.eval(s) * (c_r - d_r);
    let m3 = (1.0 + l * (c_par + d_r)) * (c_r - d_r);
    ((m1.conj() * m2).re, (m1.conj() * m3).re)
}

/// N from the Lur'e form, up to the positive factor 1/|G_wz|²: M₁ = (1 − G_uy R_bl)/G_wz,
/// M₂ = −G_uy C_s R₀/G_wz, M₃ = (1 − G_uy D_r) R₀/G_wz.
fn n_by_lure(b: &crate::design::BuiltDesign, w: f64) -> (f64, f64) {
    let lure = LureForm::from_design(b).unwrap();
    let s = Complex64::new(0.0, w);
    let d_r = b.element.as_ref().unwrap().sys.d;
    let r_bl = lure.base_linear_element(s);
    let g_uy = lure.g_uy(s);
    let cs = lure.trigger().eval(s);
    let m1 = 1.0 - g_uy * r_bl;
    let (m2, m3) = (-g_uy * cs * (r_bl - d_r), (1.0 - g_uy * d_r) * (r_bl - d_r));
    ((m1.conj() * m2).re, (m1.conj() * m3).re)
}

#[test]
fn n_is_the_toolboxs_products_and_the_lure_forms() {
    let freqs_hz = [0.1, 1.0, 10.0, 27.5, 50.0, 100.0, 300.0, 1000.0, 2000.0];
    let designs = [
        preset("toolbox-aggressive-cs").unwrap(),
        d_r_in_r("toolbox-aggressive-cs"),
        preset("shaped-ci-stage").unwrap(),
    ];
    for d in designs {
        let b = d.build().unwrap();
        let el = b.element.as_ref().unwrap();
        let chains = b.loop_chains().unwrap();
        let nv = NyquistVector::new(el, &chains).unwrap();
        for f in freqs_hz {
            let w = hz_to_rad_s(f);
            let (x, y) = nv.at(w);
            let t = on_branch(y.atan2(x));
            for (how, (px, py)) in [
                ("products", n_by_products(&b, w)),
                ("Lur'e", n_by_lure(&b, w)),
            ] {
                let tp = on_branch(py.atan2(px));
                assert!(
                    (t - tp).abs() < 1e-8,
                    "{} at {f} Hz, {how}: {t} vs {tp}",
                    d.name
                );
            }
            assert_eq!(nv.theta_deg(w), Some(t));
        }
    }
}

#[test]
fn the_branch_free_test_accepts_an_arc_across_minus_90_degrees() {
    // −100° is 260° on the toolbox's branch: the spread there is 340°, the arc 20°.
    let deg = [on_branch((-100f64).to_radians()), -80.0];
    assert_eq!(deg[0], 260.0);
    let (arc, start) = smallest_arc(&deg);
    assert!((arc - 20.0).abs() < 1e-12 && (start - 260.0).abs() < 1e-12);
    // Half the circle and more is no open half-plane; one angle is an arc of 0.
    assert!((smallest_arc(&[0.0, 90.0, 180.0]).0 - 180.0).abs() < 1e-12);
    assert!((smallest_arc(&[0.0, 120.0, 240.0]).0 - 240.0).abs() < 1e-12);
    assert_eq!(smallest_arc(&[42.0]).0, 0.0);
    // The toolbox's test implies the branch-free one, on pseudo-random sets (a fixed LCG).
    let mut x: u64 = 12345;
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..2000 {
        let (c, w) = (360.0 * next() - 90.0, 200.0 * next());
        let deg: Vec<f64> = (0..5)
            .map(|_| on_branch((c + w * (next() - 0.5)).to_radians()))
            .collect();
        let (lo, hi) = deg
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &d| (a.min(d), b.max(d)));
        let (arc, _) = smallest_arc(&deg);
        assert!(arc <= hi - lo + 1e-9, "{deg:?}");
    }
}

#[test]
fn a_vanishing_n_is_not_proven() {
    // An element with C = 0 has R₀ = 0: N = 0 lies in no open half-plane.
    let mut d = preset("toolbox-cglp").unwrap();
    if let Some(ElementSpec::General { c, .. }) = d.element.as_mut() {
        c[0] = 0.0;
    }
    let r = d.build().unwrap().theta_n().unwrap();
    assert_eq!(r.verdict, ThetaVerdict::NotProven);
    assert!(r.reason.contains("zero or not finite"), "{}", r.reason);
}

#[test]
fn what_it_does_not_apply_to_says_why() {
    let sosre = preset("set1-sosre").unwrap().build().unwrap();
    let r = sosre.theta_n().unwrap();
    assert_eq!(r.verdict, ThetaVerdict::NotApplicable);
    assert!(
        r.reason.contains("first-order") && r.reason.contains("2 states"),
        "{}",
        r.reason
    );
    let pid = preset("toolbox-pid").unwrap().build().unwrap();
    let r = pid.theta_n().unwrap();
    assert_eq!(r.verdict, ThetaVerdict::NotApplicable);
    assert!(r.reason.contains("no reset element"), "{}", r.reason);
    let w = [hz_to_rad_s(1.0), hz_to_rad_s(10.0)];
    assert_eq!(pid.theta_n_deg(&w).unwrap(), [None, None]);
    // A holding verdict over an unstable base-linear loop proves nothing.
    let b = preset("toolbox-cglp").unwrap().build().unwrap();
    let r = b.theta_n().unwrap();
    if r.verdict == ThetaVerdict::Holds {
        let r = r.with_base_linear(Some(false));
        assert_eq!(r.verdict, ThetaVerdict::NotProven);
    }
}

#[test]
fn a_measured_plant_gives_the_models_theta_on_its_data() {
    // The stage of pci-stage on the toolbox's linear grid 0.1 … 2000 Hz, through the CSV text.
    let f: Vec<f64> = (1..=20_000).map(|k| 0.1 * k as f64).collect();
    let model = preset("pci-stage").unwrap().build().unwrap();
    let g = model.general().unwrap();
    let values: Vec<Complex64> = f
        .iter()
        .map(|&f| g.plant.eval(Complex64::new(0.0, hz_to_rad_s(f))))
        .collect();
    let data = parse_csv(&to_csv(&f, &values, CsvFormat::DbDeg), "stage")
        .unwrap()
        .remove(0);
    let measured = preset("pci-stage")
        .unwrap()
        .with_plant(Block::of(FactorSpec::Frf(data)))
        .unwrap()
        .build()
        .unwrap();
    let r = measured.theta_n().unwrap();
    assert_eq!(r.limits, [false, false]);
    assert!(r.reason.contains("data's band"), "{}", r.reason);
    let (lo, hi) = (r.freq[0], r.freq[r.freq.len() - 1]);
    assert!(
        (lo / hz_to_rad_s(0.1) - 1.0).abs() < 1e-12
            && (hi / hz_to_rad_s(2000.0) - 1.0).abs() < 1e-12
    );
    // The model on the data's grid: the same arc and verdict.
    let (grid, limits) = theta_grid(&measured.loop_chains().unwrap());
    assert!(!limits);
    let m = theta_n_on(model.element.as_ref(), &model.loop_chains().unwrap(), &grid).unwrap();
    assert_eq!(m.verdict, r.verdict);
    let (sm, sr) = (m.summary.unwrap(), r.summary.unwrap());
    assert!((sm.arc_deg - sr.arc_deg).abs() < 1e-6, "{sm:?} vs {sr:?}");
    let at: Vec<f64> = [0.1, 1.0, 2.5, 15.0, 150.0, 1999.9]
        .map(hz_to_rad_s)
        .to_vec();
    let (tm, tf) = (
        model.theta_n_deg(&at).unwrap(),
        measured.theta_n_deg(&at).unwrap(),
    );
    for (a, b) in tm.iter().zip(&tf) {
        let (a, b) = (a.unwrap(), b.unwrap());
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
}

#[test]
fn where_theta_n_holds_on_a_model_h_beta_holds_too() {
    // θ_N certifies H_β's frequency condition for a first-order element: on every preset whose
    // base-linear loop is stable, "holds" is never met by an H_β that fails (the converse need not
    // hold). Measured here: the three toolbox CgLp loops hold both; fore, pci-stage and
    // shaped-ci-stage are not proven and fail H_β; clegg and gci have an unstable base-linear loop.
    let mut held = 0;
    for name in names() {
        let b = preset(name).unwrap().build().unwrap();
        let stable = b.base_linear_closed_loop().unwrap().is_hurwitz().unwrap();
        let r = b.theta_n().unwrap().with_base_linear(Some(stable));
        if r.verdict == ThetaVerdict::Holds {
            assert!(b.h_beta().unwrap().holds, "{name}: {}", r.reason);
            held += 1;
        }
    }
    assert_eq!(held, 3);
}

#[test]
fn the_presets_measure_as_documented() {
    // docs/conventions.md, "Stability and reliability from data": (preset, verdict after the
    // base-linear check, arc, spread) in degrees.
    use ThetaVerdict::{Holds, NotProven};
    let table = [
        ("toolbox-cglp", Holds, 131.84, 131.84),
        ("toolbox-aggressive", Holds, 170.82, 170.82),
        ("toolbox-aggressive-cs", Holds, 172.64, 172.64),
        ("pci-stage", NotProven, 315.96, 355.43),
        ("shaped-ci-stage", NotProven, 350.26, 357.48),
        ("fore", NotProven, 180.83, 180.83),
        ("clegg", NotProven, 179.95, 357.95),
        ("gci", NotProven, 179.94, 357.05),
    ];
    let toolbox: Vec<f64> = (1..=20_000).map(|k| hz_to_rad_s(0.1 * k as f64)).collect();
    for (name, verdict, arc, spread) in table {
        let b = preset(name).unwrap().build().unwrap();
        let stable = b.base_linear_closed_loop().unwrap().is_hurwitz().unwrap();
        let r = b.theta_n().unwrap().with_base_linear(Some(stable));
        assert_eq!(r.verdict, verdict, "{name}: {}", r.reason);
        let s = r.summary.as_ref().unwrap();
        assert!((s.arc_deg - arc).abs() < 0.006, "{name}: arc {}", s.arc_deg);
        assert!(
            (s.spread_deg - spread).abs() < 0.006,
            "{name}: spread {}",
            s.spread_deg
        );
        // The grid's own samples, without the refined ends.
        let (grid, _) = theta_grid(&b.loop_chains().unwrap());
        let raw: Vec<f64> = r
            .freq
            .iter()
            .zip(&r.theta_deg)
            .filter(|(w, _)| grid.binary_search_by(|g| g.total_cmp(w)).is_ok())
            .map(|(_, &t)| t)
            .collect();
        assert_eq!(raw.len(), grid.len());
        // Every step between neighbours is short (bisection), the ends' refinement aside.
        for w in r.theta_deg.windows(2) {
            let d = (w[1] - w[0] + 180.0).rem_euclid(360.0) - 180.0;
            assert!(d.abs() <= THETA_MAX_STEP_DEG + 1.0, "{name}: {w:?}");
        }
        let moved = s.arc_deg - smallest_arc(&raw).0;
        if name == "shaped-ci-stage" {
            // Near 880 Hz N passes close to the origin: the grid alone sees 247° of the 350°.
            assert!((smallest_arc(&raw).0 - 247.23).abs() < 0.01, "{moved}");
        }
        if name.starts_with("toolbox") {
            assert!((0.0..0.002).contains(&moved), "{name}: {moved}");
            // The toolbox's grid, 0.1 … 2000 Hz in steps of 0.1 Hz: the same spread.
            let t = theta_n_on(b.element.as_ref(), &b.loop_chains().unwrap(), &toolbox).unwrap();
            let st = t.summary.unwrap();
            assert!(
                (st.spread_deg - s.spread_deg).abs() < 0.002,
                "{name}: {st:?}"
            );
            assert!(st.toolbox_test && s.toolbox_test);
        }
    }
}
