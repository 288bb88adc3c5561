use std::f64::consts::PI;

use super::*;
use crate::element::ResetElement;
use crate::presets::preset;

const HZ: f64 = 2.0 * PI;

fn closed(name: &str, f_hz: f64, t_end: f64, law: ResetLaw) -> SimResult {
    let b = preset(name).unwrap().build().unwrap();
    let opts = SimOptions::new(Reference::sine(1.0, HZ * f_hz).unwrap(), t_end, law);
    simulate_closed_loop(&b, &opts).unwrap()
}

#[test]
fn linear_pid_rms_is_sensitivity_over_root_two() {
    let b = preset("set1-pid").unwrap().build().unwrap();
    let s = b.closed_loop().unwrap().reference_to_error();
    for &f in &[0.5, 2.0, 4.0] {
        let r = closed("set1-pid", f, 4.0 / f, ResetLaw::Exact);
        let ss = r.steady_state.unwrap();
        let expect = s.freq_response(HZ * f).norm() / 2f64.sqrt();
        assert!(
            (ss.rms / expect - 1.0).abs() < 1e-9,
            "{f} Hz: {} vs {expect}",
            ss.rms
        );
        assert!(ss.periodic && r.resets_s.is_empty());
    }
}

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
            let (mut lo, mut hi) = (a, b);
            for _ in 0..100 {
                let m = 0.5 * (lo + hi);
                if f(m) * f(lo) > 0.0 {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            truth.push(0.5 * (lo + hi));
        }
    }
    assert_eq!(
        r.resets_s.len(),
        truth.len(),
        "{:?} vs {truth:?}",
        r.resets_s
    );
    for (a, b) in r.resets_s.iter().zip(&truth) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
}

/// Independent integrator for the test: classical RK4 on ż = M z with a fixed small step, crossings
/// refined by bisection on re-integrated sub-steps.
fn rk4_resets(h: &Hybrid, t_end: f64, dt: f64) -> Vec<f64> {
    let n = h.m.nrows();
    let m: Vec<f64> = (0..n * n).map(|k| h.m[(k / n, k % n)]).collect();
    let q: Vec<f64> = h.q_e.iter().copied().collect();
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
            let (mut lo, mut hi) = (0.0, dt);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if e(&rk(&z, mid)) * e(&z) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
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
        let ours = simulate_closed_loop(&b, &opts).unwrap().resets_s;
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
    assert!(r.resets_s.len() > 4);
    assert!(r.resets_s.windows(2).all(|w| w[1] - w[0] >= tau));
    let fs = 10_000.0;
    let r = closed("set1-fosre", 4.0, 1.0, ResetLaw::Sampled { f_s_hz: fs });
    assert!(r.resets_s.len() > 4);
    for t in &r.resets_s {
        let k = t * fs;
        assert!(
            (k - k.round()).abs() < 1e-6,
            "reset at {t} is not a sample instant"
        );
    }
}

#[test]
fn chattering_design_terminates_and_reports() {
    // MATH.md: under the literal law the paper's loops chatter.
    let r = closed("set1-fosre", 0.5, 4.0, ResetLaw::Exact);
    let ss = r.steady_state.unwrap();
    assert!(ss.resets_per_period > 10.0, "{ss:?}");
    assert!(!ss.periodic, "a chattering run is no periodic steady state");
    // With a reset cap the same run stops, says why, and claims no steady state.
    let b = preset("set1-fosre").unwrap().build().unwrap();
    let mut opts = SimOptions::new(
        Reference::sine(1.0, HZ * 0.5).unwrap(),
        4.0,
        ResetLaw::Exact,
    );
    opts.max_resets = 500;
    let r = simulate_closed_loop(&b, &opts).unwrap();
    let why = r.stopped.as_deref().unwrap_or("");
    assert!(why.starts_with("chattering: 500 resets"), "{why}");
    assert_eq!(r.resets_s.len(), 500);
    assert!(r.steady_state.is_none());
}

#[test]
fn linear_loop_metrics_are_the_sensitivity_exactly() {
    // e = |S| sin(ωt + ∠S) at steady state: RMS |S|/√2, max |S|, ∫|e| over a period 4|S|/ω,
    // E₁ = S(jω), E₃ = 0; whatever the number of output samples.
    let b = preset("set2-pid").unwrap().build().unwrap();
    let s_tf = b.closed_loop().unwrap().reference_to_error();
    for &(f, samples) in &[(0.8, 50usize), (4.0, 4000)] {
        let w = HZ * f;
        let mut opts = SimOptions::new(Reference::sine(1.0, w).unwrap(), 6.0 / f, ResetLaw::Exact);
        opts.samples = samples;
        opts.harmonics = 3;
        let ss = simulate_closed_loop(&b, &opts)
            .unwrap()
            .steady_state
            .unwrap();
        let s = s_tf.freq_response(w);
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(rel(ss.rms, s.norm() / 2f64.sqrt()) < 1e-9, "{ss:?}");
        assert!(rel(ss.max_abs, s.norm()) < 1e-9, "{ss:?}");
        assert!(
            rel(ss.iae_per_period, 4.0 * s.norm() / w) < 1e-9,
            "{ss:?} {}",
            rel(ss.iae_per_period, 4.0 * s.norm() / w)
        );
        assert!(
            (ss.harmonics[0] - s).norm() < 1e-9 * s.norm(),
            "{:?} vs {s}",
            ss.harmonics
        );
        assert!(ss.harmonics[2].norm() < 1e-9 * s.norm());
        assert!(ss.periodic);
    }
}

#[test]
fn steady_state_metrics_do_not_depend_on_the_samples() {
    // set2-sosre at 0.5 Hz, two-reset orbit: RMS from 400 samples equals RMS from the orbit
    // sampled densely (an independent trapezoid over 400 000 points of one period).
    let b = preset("set2-sosre").unwrap().build().unwrap();
    let f = 0.5;
    let mut opts = SimOptions::new(
        Reference::sine(1.0, HZ * f).unwrap(),
        4.0,
        ResetLaw::TwoReset,
    );
    opts.samples = 400;
    let coarse = simulate_closed_loop(&b, &opts).unwrap();
    opts.samples = 800_001;
    let fine = simulate_closed_loop(&b, &opts).unwrap();
    let (c, fi) = (coarse.steady_state.unwrap(), fine.steady_state.unwrap());
    assert_eq!(c.rms, fi.rms);
    assert_eq!(c.max_abs, fi.max_abs);
    // The dense samples of the last period (the sample grid divides the period).
    let dt = fine.t[1] - fine.t[0];
    let m = ((1.0 / f) / dt).round() as usize;
    let tail = &fine.e[fine.e.len() - 1 - m..fine.e.len() - 1];
    let dense_rms = (tail.iter().map(|e| e * e).sum::<f64>() / m as f64).sqrt();
    let dense_max = tail.iter().fold(0.0f64, |a, e| a.max(e.abs()));
    let dense_iae = tail.iter().map(|e| e.abs()).sum::<f64>() * dt;
    assert!(
        (c.rms / dense_rms - 1.0).abs() < 1e-6,
        "{} vs {dense_rms}",
        c.rms
    );
    assert!(
        (c.max_abs / dense_max - 1.0).abs() < 1e-6,
        "{} vs {dense_max}",
        c.max_abs
    );
    assert!(
        (c.iae_per_period / dense_iae - 1.0).abs() < 1e-6,
        "{} vs {dense_iae}",
        c.iae_per_period
    );
    // The coarse plot under-resolves the ringing: its own sample RMS is off by several %.
    let cdt = coarse.t[1] - coarse.t[0];
    let cm = ((1.0 / f) / cdt).round() as usize;
    let ctail = &coarse.e[coarse.e.len() - 1 - cm..coarse.e.len() - 1];
    let sample_rms = (ctail.iter().map(|e| e * e).sum::<f64>() / cm as f64).sqrt();
    assert!((sample_rms / dense_rms - 1.0).abs() > 1e-3);
    let report = coarse.two_reset.unwrap();
    assert_eq!(report.roots, report.roots_s.len());
    assert!(report.roots_s.contains(&report.chosen_t1_s));
}

#[test]
fn open_loop_metrics_of_the_input_are_analytic() {
    // In open loop e = r = sin(ωt): RMS 1/√2, max 1, ∫|e| = 4/ω per period, E₁ = 1.
    let el = ResetElement::clegg();
    let w = HZ * 3.0;
    let mut opts = SimOptions::new(Reference::sine(1.0, w).unwrap(), 2.0, ResetLaw::Exact);
    opts.harmonics = 5;
    let r = simulate_open_loop(&el, &opts).unwrap();
    let ss = r.steady_state.unwrap();
    assert!((ss.rms - 0.5f64.sqrt()).abs() < 1e-12);
    assert!((ss.max_abs - 1.0).abs() < 1e-12);
    assert!((ss.iae_per_period - 4.0 / w).abs() < 1e-12);
    assert!((ss.harmonics[0] - Complex64::new(1.0, 0.0)).norm() < 1e-12);
    assert!(ss.harmonics[1..].iter().all(|h| h.norm() < 1e-12));
    assert_eq!(ss.resets_per_period, 2.0);
}

#[test]
fn an_unstable_loop_is_reported_not_plotted_blank() {
    // k_p = 100 on the PID loop: closed-loop poles in the right half plane.
    let mut d = preset("set1-pid").unwrap();
    d.apply(crate::design::Override::Kp(100.0)).unwrap();
    let b = d.build().unwrap();
    let opts = SimOptions::new(Reference::step(1.0).unwrap(), 0.05, ResetLaw::Exact);
    let r = simulate_closed_loop(&b, &opts).unwrap();
    let why = r.stopped.as_deref().unwrap_or("");
    assert!(why.starts_with("unstable"), "{why}");
    assert!(why.contains("pole at s = "), "{why}");
    assert!(r.unstable_pole.unwrap().re > 0.0);
    assert!(
        r.t.len() > 1,
        "the growth up to the stop is kept for the plot"
    );
    assert!(r.e.iter().chain(&r.u).chain(&r.y).all(|x| x.is_finite()));
    assert!(r.steady_state.is_none());
}

#[test]
fn extreme_options_are_refused_with_the_limit() {
    let b = preset("set1-sosre").unwrap().build().unwrap();
    let sine = |f: f64| Reference::sine(1.0, HZ * f);
    let err = sine(1e-80).unwrap_err().to_string();
    assert!(err.contains("between 1e-6 Hz and 1e9 Hz"), "{err}");
    let opts = SimOptions::new(sine(100.0).unwrap(), 1e9, ResetLaw::TwoReset);
    let err = simulate_closed_loop(&b, &opts).unwrap_err().to_string();
    assert!(err.contains("reference periods"), "{err}");
    let opts = SimOptions::new(sine(1.0).unwrap(), 2.0, ResetLaw::Sampled { f_s_hz: 1e-80 });
    let err = simulate_closed_loop(&b, &opts).unwrap_err().to_string();
    assert!(err.contains("sampling rate"), "{err}");
    assert!(ResetLaw::parse("sampled:1e-80").is_err());
    // A run that fits the period budget but not the step budget.
    let opts = SimOptions::new(sine(0.01).unwrap(), 5e4, ResetLaw::Exact);
    let err = simulate_closed_loop(&b, &opts).unwrap_err().to_string();
    assert!(err.contains("steps"), "{err}");
}

#[test]
fn step_metrics_of_a_first_order_response() {
    // y = 1 − e^{−t}: rise 10→90 % = ln 9, 2 % settling = ln 50, no overshoot.
    let n = 200_001;
    let t: Vec<f64> = (0..n).map(|i| 10.0 * i as f64 / (n - 1) as f64).collect();
    let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t).exp()).collect();
    let u: Vec<f64> = t.iter().map(|t| (-t).exp()).collect();
    let m = step_metrics(&t, &vec![1.0; n], &y, &u);
    assert!((m.rise_time_s.unwrap() - 9f64.ln()).abs() < 1e-6);
    assert!((m.settling_time_s.unwrap() - 50f64.ln()).abs() < 1e-4);
    assert_eq!(m.overshoot_percent, 0.0);
    assert!((m.peak_control_input - 1.0).abs() < 1e-12);
}

#[test]
fn bad_simulation_input_is_an_error() {
    let b = preset("set1-fosre").unwrap().build().unwrap();
    assert!(Reference::sine(1.0, -1.0).is_err());
    assert!(Reference::sine(f64::NAN, 1.0).is_err());
    let mut opts = SimOptions::new(Reference::sine(1.0, 1.0).unwrap(), -1.0, ResetLaw::Exact);
    assert!(simulate_closed_loop(&b, &opts).is_err());
    opts.t_end = 1e9;
    assert!(simulate_closed_loop(&b, &opts).is_err());
    let step = SimOptions::new(Reference::step(1.0).unwrap(), 0.1, ResetLaw::TwoReset);
    assert!(simulate_closed_loop(&b, &step).is_err());
    assert!(ResetLaw::parse("dwell:-1").is_err());
    assert!(ResetLaw::parse("sampled:abc").is_err());
    assert!(ResetLaw::parse("bogus").is_err());
    assert_eq!(
        ResetLaw::parse("dwell:0.001").unwrap(),
        ResetLaw::Dwell { tau_s: 0.001 }
    );
}
