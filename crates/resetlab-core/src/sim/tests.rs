use std::f64::consts::PI;

use super::*;
use crate::element::ResetElement;
use crate::presets::preset;

const HZ: f64 = crate::units::RAD_PER_HZ;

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
    // docs/conventions.md: under the literal law the paper's loops chatter.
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

/// Reset instants and metrics of the engine before the fast crossing locator (bisection to
/// Δ·2⁻⁴⁵ on every crossing, dyadic integrals), recorded with that code.
const BEFORE: &str = include_str!("../../tests/data/reset_instants.json");

/// A run from the design's hybrid system, optionally with z(0) scaled by (1 + ε).
fn run_case(name: &str, f: f64, t_end: f64, law: ResetLaw, harm: usize, ulp: bool) -> SimResult {
    let b = preset(name).unwrap().build().unwrap();
    let reference = Reference::sine(1.0, HZ * f).unwrap();
    let cl = b.closed_loop().unwrap();
    let mut h = Hybrid::closed_loop(&cl, b.element.as_ref(), &reference).unwrap();
    if ulp {
        for v in h.z0.iter_mut() {
            *v *= 1.0 + f64::EPSILON;
        }
    }
    let mut opts = SimOptions::new(reference, t_end, law);
    opts.harmonics = harm;
    let hint = 1.0 / (200.0 * b.w_c / (2.0 * PI));
    SimJob::from_hybrid(&h, &opts, hint)
        .unwrap()
        .finish()
        .unwrap()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn reset_instants_and_metrics_match_the_bisection_engine() {
    // The reset instants are defined only to the rounding of e: e = r − y is 10⁻⁵ of states of
    // size 1, so e is known to ~ε, and a crossing with |ė| ~ 10⁻⁴ /s is located to ~10⁻¹² s
    // whatever the method (checked with a 40-digit evaluation of the exact flow: at the first
    // crossing of set1-fosre at 2 Hz the bisection engine was 8.4e-12 s off, this one 5.9e-13 s);
    // the chattering loop then amplifies such differences. So the old and the new instants must
    // agree to 1e-12 s or to ten times what a one-ulp change of z(0) moves them by in this engine,
    // whichever is larger; where no crossing is located (sampled law) they are identical. The
    // reset counts and the stopping reasons are the same.
    let data: serde_json::Value = serde_json::from_str(BEFORE).unwrap();
    for case in data["cases"].as_array().unwrap() {
        let name = case["preset"].as_str().unwrap();
        let f = case["f_hz"].as_f64().unwrap();
        let t_end = case["t_end"].as_f64().unwrap();
        let law: ResetLaw = serde_json::from_value(case["law"].clone()).unwrap();
        let harm = case["harmonics"].as_u64().unwrap() as usize;
        let r = run_case(name, f, t_end, law, harm, false);
        let label = format!("{name} {f} Hz {} {t_end} s", law.label());
        let before: Vec<f64> = serde_json::from_value(case["resets_s"].clone()).unwrap();
        assert_eq!(r.resets_s.len(), before.len(), "{label}");
        assert_eq!(
            r.stopped,
            serde_json::from_value::<Option<String>>(case["stopped"].clone()).unwrap()
        );
        let moved = (law != ResetLaw::TwoReset).then(|| run_case(name, f, t_end, law, harm, true));
        let sens = moved
            .as_ref()
            .map_or(0.0, |m| max_diff(&r.resets_s, &m.resets_s));
        let d = max_diff(&r.resets_s, &before);
        if matches!(law, ResetLaw::Sampled { .. }) {
            assert_eq!(d, 0.0, "{label}");
        }
        assert!(
            d <= 1e-12f64.max(10.0 * sens),
            "{label}: instants differ by {d:e} s, a one-ulp change of z(0) moves them by {sens:e} s"
        );
        let ss = &case["steady_state"];
        let Some(got) = &r.steady_state else {
            assert!(ss.is_null(), "{label}");
            continue;
        };
        let moved_ss = moved.and_then(|m| m.steady_state);
        let rel = |k: &str, v: f64, v_moved: Option<f64>| {
            let b = ss[k].as_f64().unwrap();
            let d = (v - b).abs() / b.abs();
            let sens = v_moved.map_or(0.0, |m| (m - v).abs() / v.abs());
            assert!(
                d < 1e-9f64.max(10.0 * sens),
                "{label} {k}: {v} vs {b} ({d:e}; one ulp of z(0): {sens:e})"
            );
        };
        rel("rms", got.rms, moved_ss.as_ref().map(|m| m.rms));
        rel(
            "iae_per_period",
            got.iae_per_period,
            moved_ss.as_ref().map(|m| m.iae_per_period),
        );
        rel("max_abs", got.max_abs, moved_ss.as_ref().map(|m| m.max_abs));
        assert_eq!(
            got.resets_per_period,
            ss["resets_per_period"].as_f64().unwrap()
        );
        assert_eq!(got.periodic, ss["periodic"].as_bool().unwrap(), "{label}");
        let harm = ss["harmonics"].as_array().unwrap();
        assert_eq!(got.harmonics.len(), harm.len());
        let e1 = got.harmonics.first().map_or(1.0, |c| c.norm());
        let sens = moved_ss.as_ref().map_or(0.0, |m| {
            m.harmonics
                .iter()
                .zip(&got.harmonics)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
        });
        for (c, h) in got.harmonics.iter().zip(harm) {
            let h = Complex64::new(h[0].as_f64().unwrap(), h[1].as_f64().unwrap());
            let d = (c - h).norm();
            assert!(
                d < (1e-9 * e1).max(10.0 * sens),
                "{label}: harmonic {c} vs {h} ({d:e}; one ulp of z(0): {sens:e})"
            );
        }
    }
}

#[test]
fn a_job_in_slices_equals_the_one_shot_run_and_grows_monotonically() {
    // Exact law (chattering), dwell, sampled, two-reset and a step: slices of 1, 7 and 1000 units
    // and a time budget on a fake clock give the same result bit for bit as simulate_closed_loop.
    let b = preset("set1-fosre").unwrap().build().unwrap();
    let sine = Reference::sine(1.0, HZ * 2.0).unwrap();
    let mut all = vec![
        SimOptions::new(sine.clone(), 0.6, ResetLaw::Exact),
        SimOptions::new(sine.clone(), 0.6, ResetLaw::Dwell { tau_s: 2e-3 }),
        SimOptions::new(sine.clone(), 0.6, ResetLaw::Sampled { f_s_hz: 5e3 }),
        SimOptions::new(sine, 1.0, ResetLaw::TwoReset),
        SimOptions::new(Reference::step(1.0).unwrap(), 0.05, ResetLaw::Exact),
    ];
    all[0].harmonics = 3;
    for opts in &all {
        let once = simulate_closed_loop(&b, opts).unwrap();
        assert!(!once.resets_s.is_empty() || opts.reference.period().is_none());
        for slice in [1u64, 7, 1000] {
            let mut job = SimJob::closed_loop(&b, opts).unwrap();
            let (mut len, mut resets, mut calls) = (0usize, 0usize, 0usize);
            let mut last = job.progress();
            while !job.is_done() {
                let p = job.advance(Budget::Steps(slice)).unwrap();
                assert!(p.steps <= slice && p.fraction >= last.fraction && p.t_s >= last.t_s);
                let part = job.partial();
                // Only growth: earlier samples and resets never change.
                assert!(part.t.len() >= len && part.resets_s.len() >= resets);
                assert_eq!(part.e[..len], once.e[..len]);
                assert_eq!(part.resets_s[..resets], once.resets_s[..resets]);
                assert_eq!(
                    part.steady_state.is_some(),
                    p.done && once.steady_state.is_some()
                );
                (len, resets, last) = (part.t.len(), part.resets_s.len(), p);
                calls += 1;
            }
            assert!(last.done && last.fraction == 1.0);
            if slice == 1 {
                assert!(calls > 100, "{calls} calls");
            }
            assert_eq!(
                job.finish().unwrap(),
                once,
                "{} in slices of {slice}",
                opts.law.label()
            );
        }
        // A time budget: the fake clock advances 1/1024 s per read, the slice is 10/1024 s.
        let mut job = SimJob::closed_loop(&b, opts).unwrap();
        let mut now = 0.0;
        let mut clock = || {
            now += 1.0 / 1024.0;
            now
        };
        let mut slices = 0;
        while !job.is_done() {
            let p = job
                .advance(Budget::Time {
                    clock: &mut clock,
                    seconds: 10.0 / 1024.0,
                })
                .unwrap();
            assert!(p.done || p.steps == 10 * 64, "{p:?}");
            slices += 1;
        }
        assert!(slices > 1);
        assert_eq!(job.finish().unwrap(), once);
    }
}

#[test]
#[allow(clippy::disallowed_methods)] // a native worker thread, as the app runs jobs natively
fn a_job_moves_to_a_thread_and_cancels_by_drop() {
    fn send<T: Send + 'static>(_: &T) {}
    let b = preset("set1-fosre").unwrap().build().unwrap();
    let opts = SimOptions::new(
        Reference::sine(1.0, HZ * 0.5).unwrap(),
        4.0,
        ResetLaw::Exact,
    );
    let mut job = SimJob::closed_loop(&b, &opts).unwrap();
    send(&job);
    let p = job.advance(Budget::Steps(500)).unwrap();
    assert!(!p.done && p.steps == 500 && p.t_s > 0.0 && p.t_s < 4.0);
    let partial = job.partial().clone();
    assert!(partial.steady_state.is_none() && partial.stopped.is_none());
    let done = std::thread::spawn(move || job.finish().unwrap())
        .join()
        .unwrap();
    assert_eq!(done.t[..partial.t.len()], partial.t[..]);
    assert_eq!(done, simulate_closed_loop(&b, &opts).unwrap());
    // A job dropped half way leaves nothing behind; a new one starts from scratch.
    let mut job = SimJob::closed_loop(&b, &opts).unwrap();
    job.advance(Budget::Steps(100)).unwrap();
    drop(job);
    // An error found while running (no two-reset orbit at all for a step reference is refused
    // up front; here the element-less PID loop) ends the job with the error.
    let pid = preset("set1-pid").unwrap().build().unwrap();
    let two = SimOptions::new(Reference::sine(1.0, HZ).unwrap(), 1.0, ResetLaw::TwoReset);
    assert!(SimJob::closed_loop(&pid, &two).is_err());
}

#[test]
fn crossings_take_the_fast_path() {
    // Every crossing of the chattering loop is located on the series and polished, none needs
    // the bisection; the metrics' series passes its check on every partial piece.
    let b = preset("set1-fosre").unwrap().build().unwrap();
    let opts = SimOptions::new(
        Reference::sine(1.0, HZ * 2.0).unwrap(),
        1.0,
        ResetLaw::Exact,
    );
    let mut job = SimJob::closed_loop(&b, &opts).unwrap();
    job.advance(Budget::Unlimited).unwrap();
    let (stats, fallbacks) = job.flow_stats().unwrap();
    assert_eq!(stats.located as usize, job.partial().resets_s.len());
    assert_eq!(stats.bisected, 0, "{stats:?}");
    assert_eq!(fallbacks, 0);
    // The step count is the engine's: t_end/Δ plus one restart per crossing.
    let dt = 1.0 / (200.0 * b.w_c / (2.0 * PI));
    let expect = (1.0 / dt) as u64 + stats.located;
    assert!(
        stats.steps.abs_diff(expect) <= stats.located,
        "{stats:?} vs {expect}"
    );
}

#[test]
fn radix_advance_and_series_equal_the_exponential() {
    // z(τ) by the radix-16 products equals e^{Mτ} z from a separate exponential; e's Chebyshev
    // series on a step equals q e^{Mτ} z at arbitrary τ (set1-fosre: poles to 9·10⁴ rad/s, Δ = 33 µs).
    let b = preset("set1-fosre").unwrap().build().unwrap();
    let reference = Reference::sine(1.0, HZ * 2.0).unwrap();
    let cl = b.closed_loop().unwrap();
    let h = Hybrid::closed_loop(&cl, b.element.as_ref(), &reference).unwrap();
    let step = 1.0 / (200.0 * b.w_c / (2.0 * PI));
    let mut kit = super::engine::Kit::new(&h, step);
    let n = kit.n;
    let mut z = kit.flow.buffer();
    z[..n].copy_from_slice(h.z0.as_slice());
    let scale: f64 = kit.q.iter().zip(&z).map(|(a, b)| (a * b).abs()).sum();
    let p = kit.poly(&z);
    let (mut out, mut tmp) = (kit.flow.buffer(), kit.flow.buffer());
    for &frac in &[0.0, 1e-9, 0.123456789, 0.5, 0.987654321, 1.0] {
        let tau = frac * step;
        let reached = kit.flow.advance(&z, tau, &mut out, &mut tmp);
        assert!((reached - tau).abs() <= step * 2f64.powi(-48));
        let exact = crate::lti::expm_balanced(&h.m, reached) * &h.z0;
        let size = exact.amax();
        for i in 0..n {
            assert!((out[i] - exact[i]).abs() <= 1e-13 * size, "τ = {tau}: {i}");
        }
        let e = h.e(&exact);
        assert!(
            (p.eval(reached) - e).abs() <= 1e-14 * scale,
            "τ = {tau}: {} vs {e}",
            p.eval(reached)
        );
    }
}

#[test]
fn the_bisection_fallback_finds_the_same_instants() {
    // Every crossing by the bisection on the exact flow (as the engine did before the series):
    // the same resets as the series-and-Newton locator, to the rounding of e (≤ 1e-10 s here),
    // and the same metrics.
    for name in ["set2-sosre", "set1-sosre", "fore"] {
        let b = preset(name).unwrap().build().unwrap();
        let opts = SimOptions::new(
            Reference::sine(1.0, HZ * 2.0).unwrap(),
            0.8,
            ResetLaw::Exact,
        );
        let fast = simulate_closed_loop(&b, &opts).unwrap();
        let mut job = SimJob::closed_loop(&b, &opts).unwrap();
        job.force_bisection();
        job.advance(Budget::Unlimited).unwrap();
        let (stats, _) = job.flow_stats().unwrap();
        assert!(
            stats.bisected == stats.located && stats.located > 0,
            "{stats:?}"
        );
        let slow = job.finish().unwrap();
        assert_eq!(slow.resets_s.len(), fast.resets_s.len(), "{name}");
        let d = max_diff(&slow.resets_s, &fast.resets_s);
        assert!(d < 1e-10, "{name}: {d:e}");
        let (a, c) = (slow.steady_state.unwrap(), fast.steady_state.unwrap());
        assert!((a.rms / c.rms - 1.0).abs() < 1e-9, "{name}");
    }
}

#[test]
fn a_step_too_long_for_the_series_falls_back_to_the_exact_paths() {
    // With Δ = T/400 = 1.25 ms the loop's fastest modes (|λ|Δ ≈ 100) defeat e's Chebyshev series:
    // partial pieces are integrated by the dyadic decomposition (the crossings still settle by
    // Newton on the exact flow). The run must equal the default one (Δ = 33 µs) on the same exact
    // flow: the same resets to 1e-9 s and the same metrics to 1e-8.
    let b = preset("set2-sosre").unwrap().build().unwrap();
    let mut opts = SimOptions::new(
        Reference::sine(1.0, HZ * 2.0).unwrap(),
        1.0,
        ResetLaw::Exact,
    );
    opts.harmonics = 3;
    let fine = simulate_closed_loop(&b, &opts).unwrap();
    opts.max_step = Some(1.0);
    let mut job = SimJob::closed_loop(&b, &opts).unwrap();
    job.advance(Budget::Unlimited).unwrap();
    let (stats, fallbacks) = job.flow_stats().unwrap();
    assert!(fallbacks > 0, "{stats:?} {fallbacks}");
    let coarse = job.finish().unwrap();
    assert_eq!(coarse.resets_s.len(), fine.resets_s.len());
    assert!(max_diff(&coarse.resets_s, &fine.resets_s) < 1e-9);
    let (c, f) = (coarse.steady_state.unwrap(), fine.steady_state.unwrap());
    for (a, b) in [
        (c.rms, f.rms),
        (c.iae_per_period, f.iae_per_period),
        (c.max_abs, f.max_abs),
    ] {
        assert!((a / b - 1.0).abs() < 1e-8, "{a} vs {b}");
    }
    for (a, b) in c.harmonics.iter().zip(&f.harmonics) {
        assert!((a - b).norm() < 1e-8 * f.harmonics[0].norm(), "{a} vs {b}");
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
    assert!(r.resets_s.is_empty(), "{} resets", r.resets_s.len());
    assert!(r.e.iter().chain(&r.u).chain(&r.y).all(|&v| v == 0.0));
    let ss = r.steady_state.expect("a resting loop is periodic");
    assert_eq!((ss.rms, ss.max_abs, ss.iae_per_period), (0.0, 0.0, 0.0));
}

#[test]
fn located_crossings_count_against_the_step_budget() {
    // A CRONE element of order 64 in the loop (≈ 70 states) under the dwell law: crossings inside
    // the dwell time reset nothing but are located all the same, each at the cost of a bisection.
    // Counted in the budget, the run stops with a message instead of spending many seconds.
    let mut d = preset("set1-fosre").unwrap();
    if let Some(crate::design::ElementSpec::Fosre { crone_n, .. }) = &mut d.element {
        *crone_n = Some(64);
    }
    let b = d.build().unwrap();
    let mut opts = SimOptions::new(
        Reference::step(6.349540388096111).unwrap(),
        1.164558256336057,
        ResetLaw::Dwell {
            tau_s: 0.010387847108210337,
        },
    );
    opts.samples = 50;
    opts.max_resets = 2000;
    let r = simulate_closed_loop(&b, &opts).unwrap();
    let why = r.stopped.as_deref().unwrap_or("");
    assert!(why.starts_with("work budget"), "{why}");
    assert!(r.steady_state.is_none());
    assert!(r.t.iter().chain(&r.e).all(|v| v.is_finite()));
}
