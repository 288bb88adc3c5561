//! The fast crossing locator and the series-based integrals against slower independent paths: the
//! recorded instants and metrics of the bisection engine, the forced bisection fallback, the exact
//! dyadic paths of a step too long for the series, and a separate matrix exponential.

use std::f64::consts::PI;

use super::*;

/// Reset instants and metrics of the engine before the fast crossing locator (bisection to
/// Δ·2⁻⁴⁵ on every crossing, dyadic integrals), recorded with that code.
const BEFORE: &str = include_str!("../../../tests/data/reset_instants.json");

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
        assert_eq!(r.signals.resets_s.len(), before.len(), "{label}");
        assert_eq!(
            r.stopped.as_ref().map(ToString::to_string),
            serde_json::from_value::<Option<String>>(case["stopped"].clone()).unwrap()
        );
        let moved = (law != ResetLaw::TwoReset).then(|| run_case(name, f, t_end, law, harm, true));
        let sens = moved
            .as_ref()
            .map_or(0.0, |m| max_diff(&r.signals.resets_s, &m.signals.resets_s));
        let d = max_diff(&r.signals.resets_s, &before);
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
    assert_eq!(stats.located as usize, job.partial().signals.resets_s.len());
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
        // 4e-14: the reference itself is only that good; e^{Mτ}z and e^{Mτ/2}e^{Mτ/2}z (both
        // Padé, both exact in exact arithmetic) differ by up to 1.8e-14 of `scale` here.
        assert!(
            (p.eval(reached) - e).abs() <= 4e-14 * scale,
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
        assert_eq!(
            slow.signals.resets_s.len(),
            fast.signals.resets_s.len(),
            "{name}"
        );
        let d = max_diff(&slow.signals.resets_s, &fast.signals.resets_s);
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
    assert_eq!(coarse.signals.resets_s.len(), fine.signals.resets_s.len());
    assert!(max_diff(&coarse.signals.resets_s, &fine.signals.resets_s) < 1e-9);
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
