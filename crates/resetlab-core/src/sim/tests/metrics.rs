//! The steady-state metrics (RMS, max|e|, IAE, harmonics of e) against the loop's own sensitivity
//! and the analytic open loop, their independence of the output samples, and the step metrics of
//! a first-order response.

use super::*;
use crate::element::ResetElement;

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
        assert!(ss.periodic && r.signals.resets_s.is_empty());
    }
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
    let dt = fine.signals.t[1] - fine.signals.t[0];
    let m = ((1.0 / f) / dt).round() as usize;
    let tail = &fine.signals.e[fine.signals.e.len() - 1 - m..fine.signals.e.len() - 1];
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
    let cdt = coarse.signals.t[1] - coarse.signals.t[0];
    let cm = ((1.0 / f) / cdt).round() as usize;
    let ctail = &coarse.signals.e[coarse.signals.e.len() - 1 - cm..coarse.signals.e.len() - 1];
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
