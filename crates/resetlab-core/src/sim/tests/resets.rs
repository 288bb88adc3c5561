//! Reset instants against independent truths (the roots of an explicit r, an RK4 integrator, the
//! SOSRE's ω_lb), what the `dwell` and `sampled` laws do, and a loop at rest that never resets.

use super::*;
use crate::element::ResetElement;
use crate::solve::{bisect, bisect_by, Split};

#[test]
fn open_loop_reset_instants_are_the_zero_crossings_of_r() {
    // r = sin ωt + 0.5 sin(3ωt + 0.4): crossings are roots of an explicit function (the truth).
    let w = HZ * 1.3;
    let reference = Reference::sum(vec![(1.0, w, 0.0), (0.5, 3.0 * w, 0.4)], 0.0).unwrap();
    let el = ResetElement::fore(HZ * 5.0, 0.2).unwrap();
    let opts = SimOptions::new(reference, 3.0, ResetLaw::Exact);
    let r = simulate_open_loop(&el, &opts).unwrap();
    let f = |t: f64| (w * t).sin() + 0.5 * (3.0 * w * t + 0.4).sin();
    let mut truth = Vec::new();
    let n = 300_000;
    for i in 0..n {
        let (a, b) = (3.0 * i as f64 / n as f64, 3.0 * (i + 1) as f64 / n as f64);
        if f(a) * f(b) < 0.0 {
            truth.push(bisect(|t| Ok(f(t)), a, b, Split::Linear, 0.0, 100).unwrap());
        }
    }
    assert_eq!(
        r.signals.resets_s.len(),
        truth.len(),
        "{:?} vs {truth:?}",
        r.signals.resets_s
    );
    for (a, b) in r.signals.resets_s.iter().zip(&truth) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
}

/// Independent integrator for the test: classical RK4 on ż = M z with a fixed small step, crossings
/// refined by bisection on re-integrated sub-steps.
fn rk4_resets(h: &Hybrid, t_end: f64, dt: f64) -> Vec<f64> {
    let n = h.m.nrows();
    let m: Vec<f64> = (0..n * n).map(|k| h.m[(k / n, k % n)]).collect();
    let q: Vec<f64> = h.trigger.iter().copied().collect();
    let f = |z: &[f64], out: &mut [f64]| {
        for i in 0..n {
            out[i] = (0..n).map(|j| m[i * n + j] * z[j]).sum();
        }
    };
    let rk = |z: &[f64], dt: f64| -> Vec<f64> {
        let (mut k1, mut k2, mut k3, mut k4) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        f(z, &mut k1);
        let t: Vec<f64> = (0..n).map(|i| z[i] + 0.5 * dt * k1[i]).collect();
        f(&t, &mut k2);
        let t: Vec<f64> = (0..n).map(|i| z[i] + 0.5 * dt * k2[i]).collect();
        f(&t, &mut k3);
        let t: Vec<f64> = (0..n).map(|i| z[i] + dt * k3[i]).collect();
        f(&t, &mut k4);
        (0..n)
            .map(|i| z[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
            .collect()
    };
    let e = |z: &[f64]| -> f64 { (0..n).map(|i| q[i] * z[i]).sum() };
    let mut z: Vec<f64> = h.z0.iter().copied().collect();
    let mut t = 0.0;
    let mut resets = Vec::new();
    let k = h.a_rho.nrows();
    while t < t_end {
        let z1 = rk(&z, dt);
        if e(&z) * e(&z1) < 0.0 {
            let side = |mid: f64| Ok(e(&rk(&z, mid)) * e(&z) > 0.0);
            let hi = bisect_by(side, 0.0, dt, Split::Linear, 0.0, 60)
                .unwrap()
                .hi();
            let tc = t + hi;
            let mut zc = rk(&z, hi);
            let xr: Vec<f64> = (0..k)
                .map(|i| (0..k).map(|j| h.a_rho[(i, j)] * zc[j]).sum())
                .collect();
            zc[..k].copy_from_slice(&xr);
            resets.push(tc);
            z = zc;
            t = tc;
        } else {
            z = z1;
            t += dt;
        }
    }
    resets
}

#[test]
fn closed_loop_reset_instants_match_an_independent_rk4() {
    // Chattering and non-chattering loops alike, every reset of the first 0.3 s.
    for (name, f) in [("set2-sosre", 2.0), ("set1-fosre", 2.0), ("fore", 2.0)] {
        let b = preset(name).unwrap().build().unwrap();
        let reference = Reference::sine(1.0, HZ * f).unwrap();
        let cl = b.closed_loop().unwrap();
        let h = Hybrid::closed_loop(&cl, b.element.as_ref(), &reference).unwrap();
        let t_end = 0.3;
        let opts = SimOptions::new(reference, t_end, ResetLaw::Exact);
        let ours = simulate_closed_loop(&b, &opts).unwrap().signals.resets_s;
        let truth = rk4_resets(&h, t_end, 1e-6);
        assert!(ours.len() > 5, "{name}");
        assert_eq!(ours.len(), truth.len(), "{name}");
        for (a, b) in ours.iter().zip(&truth) {
            assert!((a - b).abs() < 1e-9, "{name}: {a} vs {b}: {:e}", a - b);
        }
    }
}

#[test]
fn sosre_set1_at_its_w_lb_resets_twice_per_period() {
    let r = closed("set1-sosre", 2.0, 3.0, ResetLaw::Exact);
    let ss = r.steady_state.unwrap();
    assert_eq!(ss.resets_per_period, 2.0, "{ss:?}");
    // … and the two-reset orbit there is the base-linear one: RMS = |S_bl|/√2.
    let b = preset("set1-sosre").unwrap().build().unwrap();
    let s = b.closed_loop().unwrap().reference_to_error();
    let expect = s.freq_response(HZ * 2.0).norm() / 2f64.sqrt();
    let two = closed("set1-sosre", 2.0, 1.0, ResetLaw::TwoReset);
    assert_eq!(two.two_reset_valid, Some(true));
    assert!((two.steady_state.unwrap().rms / expect - 1.0).abs() < 1e-6);
    assert!((ss.rms / expect - 1.0).abs() < 1e-6);
}

#[test]
fn dwell_and_sampled_laws_do_what_they_say() {
    let tau = 2e-3;
    let r = closed("set1-fosre", 4.0, 1.0, ResetLaw::Dwell { tau_s: tau });
    assert!(r.signals.resets_s.len() > 4);
    assert!(r.signals.resets_s.windows(2).all(|w| w[1] - w[0] >= tau));
    let fs = 10_000.0;
    let r = closed("set1-fosre", 4.0, 1.0, ResetLaw::Sampled { f_s_hz: fs });
    assert!(r.signals.resets_s.len() > 4);
    for t in &r.signals.resets_s {
        let k = t * fs;
        assert!(
            (k - k.round()).abs() < 1e-6,
            "reset at {t} is not a sample instant"
        );
    }
}

#[test]
fn a_zero_reference_into_a_zero_gain_stays_at_rest() {
    // k_p = 0 and r ≡ 0: every state stays 0, so e ≡ 0 has no crossing and nothing resets (the
    // crossing search must not take e = 0 for a sign change on every step).
    let mut d = preset("fig-fosre").unwrap();
    d.controller.kp = Some(0.0);
    let b = d.build().unwrap();
    let mut opts = SimOptions::new(
        Reference::sine(0.0, HZ * 2.0).unwrap(),
        2.0,
        ResetLaw::Exact,
    );
    opts.harmonics = 2;
    let r = simulate_closed_loop(&b, &opts).unwrap();
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    assert!(
        r.signals.resets_s.is_empty(),
        "{} resets",
        r.signals.resets_s.len()
    );
    assert!(r
        .signals
        .e
        .iter()
        .chain(&r.signals.u)
        .chain(&r.signals.y)
        .all(|&v| v == 0.0));
    let ss = r.steady_state.expect("a resting loop is periodic");
    assert_eq!((ss.rms, ss.max_abs, ss.iae_per_period), (0.0, 0.0, 0.0));
}
