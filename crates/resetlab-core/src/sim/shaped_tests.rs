//! The open-loop element with a shaping filter C_s in the trigger path (docs/conventions.md,
//! "HOSIDF with a shaping filter") against the closed form `hosidf::harmonics_at_shaped`: the
//! independent truth is the exact hybrid simulation, which knows nothing of φ — it resets where
//! q = C_s v crosses zero, and its steady-state harmonics are the exact Fourier integrals of the
//! smooth segments between those resets (the engine's metrics, pointed at u instead of e). The
//! exact period map from the resets at φ + kπ (`open_loop_orbit_shaped`) is a second check.

use std::f64::consts::PI;

use num_complex::Complex64;

use super::*;
use crate::hosidf::{harmonics_at_shaped, shaping_phase};
use crate::lti::StateSpace;

const HZ: f64 = crate::units::RAD_PER_HZ;
const NS: [usize; 5] = [1, 3, 5, 7, 9];

/// A FORE, a SOSRE (two states, only x₂ resets; β = 1 is defective, the direct formulas) and the
/// set-1 FOSRE (CRONE states from 2.5 Hz to 25 kHz, the modal path of the sweeps).
fn elements() -> Vec<(&'static str, ResetElement)> {
    let fosre = crate::presets::preset("set1-fosre")
        .and_then(|d| d.build_element_only())
        .unwrap();
    vec![
        ("fore", ResetElement::fore(HZ * 10.0, 0.2).unwrap()),
        ("sosre", ResetElement::sosre(HZ * 2.0, 1.0, 0.2).unwrap()),
        ("set1-fosre", fosre),
    ]
}

/// A lead, a lag and a second-order notch (its phase swings through ±60° around 4 Hz).
fn filters() -> Vec<(&'static str, StateSpace)> {
    let wn = HZ * 4.0;
    let notch = StateSpace::from_num_den(
        &[1.0, 2.0 * 0.1 * wn, wn * wn],
        &[1.0, 2.0 * 0.7 * wn, wn * wn],
    )
    .unwrap();
    vec![
        ("lead", StateSpace::lead_lag(HZ * 1.0, HZ * 20.0).unwrap()),
        ("lag", StateSpace::lead_lag(HZ * 8.0, HZ * 0.8).unwrap()),
        ("notch", notch),
    ]
}

/// The simulated open loop with C_s, its metrics taken of u (the element's output) instead of
/// e = r: `periods` periods of sin ωt, the last half of them analysed.
fn simulate_u(el: &ResetElement, cs: &StateSpace, w: f64, periods: f64) -> SimResult {
    let reference = Reference::sine(1.0, w).unwrap();
    let mut h = Hybrid::open_loop_shaped(el, cs, &reference).unwrap();
    h.q_e = h.u_row.clone();
    let mut opts = SimOptions::new(reference, periods * 2.0 * PI / w, ResetLaw::Exact);
    opts.harmonics = 9;
    SimJob::from_hybrid(&h, &opts, f64::INFINITY)
        .unwrap()
        .finish()
        .unwrap()
}

#[test]
fn shaped_hosidf_equals_the_simulated_steady_state() {
    let mut worst: f64 = 0.0;
    let mut report = String::new();
    for (name, el) in elements() {
        for (fname, cs) in filters() {
            let mut worst_pair: f64 = 0.0;
            for &f in &[0.7, 3.5, 9.0] {
                let w = HZ * f;
                let phi = shaping_phase(cs.freq_response(w)).unwrap();
                let cf = harmonics_at_shaped(&el, w, phi, &NS).unwrap();
                // 120 periods: the SOSRE at 9 Hz forgets its start slowly (3e-8 after 60 periods,
                // with C_s = 1 as well), the others within 30.
                let r = simulate_u(&el, &cs, w, 120.0);
                let ss = r.steady_state.as_ref().expect("a steady state");
                assert!(ss.periodic, "{name}/{fname} at {f} Hz: not periodic");
                assert_eq!(ss.resets_per_period, 2.0, "{name}/{fname} at {f} Hz");
                // Every reset at ωt = φ + kπ, from t = 0 (C_s starts on its steady state).
                for &t in &r.signals.resets_s {
                    let k = ((w * t - phi) / PI).round();
                    let off = (w * t - phi - k * PI).abs();
                    assert!(
                        off < 1e-9,
                        "{name}/{fname} at {f} Hz: reset at ωt = {}",
                        w * t
                    );
                }
                for (n, (sim, c)) in NS.iter().zip(ss.harmonics.iter().step_by(2).zip(&cf)) {
                    let err = (sim - c).norm() / cf[0].norm();
                    worst_pair = worst_pair.max(err);
                    assert!(
                        err < 1e-9,
                        "{name}/{fname} at {f} Hz, n = {n}: simulated {sim} vs closed form {c} ({err:e})"
                    );
                }
                // The even harmonics of the simulation vanish too.
                for sim in ss.harmonics.iter().skip(1).step_by(2) {
                    assert!(sim.norm() < 1e-9 * cf[0].norm(), "{name}/{fname}: {sim}");
                }
            }
            report += &format!("{name}/{fname}: {worst_pair:.1e}; ");
            worst = worst.max(worst_pair);
        }
    }
    eprintln!("shaped HOSIDF vs simulation, worst |ΔH_n|/|H_1| per element/filter: {report}");
    eprintln!("worst over all: {worst:e}");
}

#[test]
fn shaped_hosidf_equals_the_exact_orbit_with_resets_at_phi() {
    // The period map from resets at φ + kπ, for phases all round the circle (the closed form is
    // π-periodic in φ; the orbit takes φ mod π).
    let mut worst: f64 = 0.0;
    for (name, el) in elements() {
        for &f in &[0.3, 2.0, 7.0, 40.0] {
            let w = HZ * f;
            for k in 0..12 {
                let phi = -PI + k as f64 * PI / 6.0 + 0.1;
                let orbit = open_loop_orbit_shaped(&el, w, phi).unwrap();
                let sim = orbit_harmonics(&el, &orbit, &NS).unwrap();
                let cf = harmonics_at_shaped(&el, w, phi, &NS).unwrap();
                for (a, b) in sim.iter().zip(&cf) {
                    let err = (a - b).norm() / cf[0].norm();
                    worst = worst.max(err);
                    assert!(err < 1e-9, "{name} {f} Hz φ = {phi}: {a} vs {b} ({err:e})");
                }
            }
        }
    }
    eprintln!("shaped HOSIDF vs exact orbit: worst {worst:e}");
}

#[test]
fn a_shaping_filter_moves_the_resets_and_a_unit_one_does_not() {
    // C_s = 1 is the unshaped element (the same run, bit for bit); C_s = −2 resets at the same
    // instants; a lead makes the resets come earlier by φ/ω, with φ = −∠C_s(jω) < 0.
    let el = ResetElement::fore(HZ * 10.0, 0.2).unwrap();
    let w = HZ * 2.0;
    let opts = SimOptions::new(Reference::sine(1.0, w).unwrap(), 3.0, ResetLaw::Exact);
    let plain = simulate_open_loop(&el, &opts).unwrap();
    let unit = simulate_open_loop_shaped(&el, &StateSpace::gain(1.0), &opts).unwrap();
    assert_eq!(plain, unit);
    let neg = simulate_open_loop_shaped(&el, &StateSpace::gain(-2.0), &opts).unwrap();
    assert_eq!(neg.signals.resets_s.len(), plain.signals.resets_s.len());
    for (a, b) in neg.signals.resets_s.iter().zip(&plain.signals.resets_s) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    let lead = StateSpace::lead_lag(HZ * 1.0, HZ * 20.0).unwrap();
    let phi = shaping_phase(lead.freq_response(w)).unwrap();
    assert!(phi < -0.5, "a lead advances the trigger: φ = {phi}");
    let r = simulate_open_loop_shaped(&el, &lead, &opts).unwrap();
    // The first reset is the crossing at ωt = φ + π (φ < 0: t > 0), then every half period.
    let first = (phi + PI) / w;
    for (k, t) in r.signals.resets_s.iter().enumerate() {
        let want = first + k as f64 * PI / w;
        assert!((t - want).abs() < 1e-12, "reset {k}: {t} vs {want}");
    }
    // e is the reference, not the trigger.
    for (t, e) in r.signals.t.iter().zip(&r.signals.e) {
        assert!((e - (w * t).sin()).abs() < 1e-12);
    }
    // The two-reset law finds the same orbit: its resets at φ + kπ too.
    let mut two = opts.clone();
    two.law = ResetLaw::TwoReset;
    let orbit = simulate_open_loop_shaped(&el, &lead, &two).unwrap();
    let report = orbit.two_reset.expect("a report");
    assert!(report.valid, "{report:?}");
    let t1 = report.chosen_t1_s;
    let k = ((w * t1 - phi) / PI).round();
    assert!((w * t1 - phi - k * PI).abs() < 1e-9, "t₁ = {t1}");
}

#[test]
fn the_sampled_and_dwell_laws_watch_the_trigger() {
    // Sampled at 10 kHz, each reset is the first sample after the trigger's crossing; a dwell
    // shorter than the half period changes nothing.
    let el = ResetElement::fore(HZ * 10.0, 0.2).unwrap();
    let lag = StateSpace::lead_lag(HZ * 8.0, HZ * 0.8).unwrap();
    let w = HZ * 2.0;
    let phi = shaping_phase(lag.freq_response(w)).unwrap();
    assert!(phi > 0.5, "a lag delays the trigger: φ = {phi}");
    let mut opts = SimOptions::new(Reference::sine(1.0, w).unwrap(), 2.0, ResetLaw::Exact);
    let exact = simulate_open_loop_shaped(&el, &lag, &opts).unwrap();
    opts.law = ResetLaw::Dwell { tau_s: 0.05 };
    let dwell = simulate_open_loop_shaped(&el, &lag, &opts).unwrap();
    assert_eq!(dwell.signals.resets_s, exact.signals.resets_s);
    let f_s = 1e4;
    opts.law = ResetLaw::Sampled { f_s_hz: f_s };
    let sampled = simulate_open_loop_shaped(&el, &lag, &opts).unwrap();
    assert_eq!(sampled.signals.resets_s.len(), exact.signals.resets_s.len());
    for (s, e) in sampled.signals.resets_s.iter().zip(&exact.signals.resets_s) {
        let d = s - e;
        assert!(
            d >= -1e-9 && d <= 1.0 / f_s + 1e-9,
            "sampled {s} vs exact {e}"
        );
    }
}

#[test]
fn a_bad_shaping_filter_is_an_error() {
    let el = ResetElement::fore(HZ * 10.0, 0.2).unwrap();
    let opts = SimOptions::new(
        Reference::sine(1.0, HZ * 2.0).unwrap(),
        1.0,
        ResetLaw::Exact,
    );
    let mut cs = StateSpace::lead_lag(HZ * 1.0, HZ * 20.0).unwrap();
    cs.b = nalgebra::DVector::zeros(2);
    assert!(simulate_open_loop_shaped(&el, &cs, &opts).is_err());
    cs.b = nalgebra::DVector::from_element(1, f64::NAN);
    assert!(simulate_open_loop_shaped(&el, &cs, &opts).is_err());
    assert!(shaping_phase(Complex64::new(0.0, 0.0)).is_err());
    assert!(shaping_phase(Complex64::new(f64::INFINITY, 0.0)).is_err());
}
