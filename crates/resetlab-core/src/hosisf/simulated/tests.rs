//! Every expected value comes from outside this module: the loop's own state space evaluated
//! at jω (a linear loop, and the base-linear loop at ω_lb where the resets do nothing), the
//! prediction of `hosisf` with the order of its error established here, and the `two-reset`
//! orbit found by shooting rather than by flowing.

use super::*;
use crate::design::{Design, Override};
use crate::presets::preset;
use crate::units::hz_to_rad_s;

fn built(name: &str, gamma: Option<f64>) -> BuiltDesign {
    let mut d: Design = preset(name).unwrap();
    if let Some(g) = gamma {
        d.apply(Override::Gamma(g)).unwrap();
    }
    d.build().unwrap()
}

/// r → e of the loop's state space (the base-linear loop for a reset design) at jω.
fn linear_sensitivity(b: &BuiltDesign, w: f64) -> Complex64 {
    b.closed_loop()
        .unwrap()
        .reference_to_error()
        .freq_response(w)
}

fn steady(p: &SimulatedPoint) -> &SteadyState {
    p.steady
        .as_ref()
        .unwrap_or_else(|| panic!("no steady state at {} rad/s: {:?}", p.w, p.stopped))
}

#[test]
fn pid_loop_steady_state_is_the_linear_sensitivity() {
    let f = [0.3, 3.0, 30.0, 150.0, 700.0];
    let w: Vec<f64> = f.iter().map(|&x| hz_to_rad_s(x)).collect();
    for (name, law) in [
        ("set1-pid", ResetLaw::Exact),
        ("set2-pid", ResetLaw::TwoReset),
    ] {
        let b = built(name, None);
        let r = b
            .closed_loop_simulated(&w, &SimulatedOptions::new(law, 15))
            .unwrap();
        assert_eq!(r.law, ResetLaw::Exact);
        for (p, &w) in r.points.iter().zip(&w) {
            let s = linear_sensitivity(&b, w);
            let st = steady(p);
            let rel = |x: f64, y: f64| (x - y).abs() / y;
            assert!(rel(st.rms, s.norm() / 2f64.sqrt()) < 1e-9, "{name} {w}");
            assert!(rel(st.max_abs, s.norm()) < 1e-9, "{name} {w}");
            assert!((p.harmonic(1).unwrap() - s).norm() < 1e-9 * s.norm());
            for n in 2..=15 {
                assert!(
                    p.harmonic(n).unwrap().norm() < 1e-9 * s.norm(),
                    "{name} n={n}"
                );
            }
            assert_eq!(st.resets_per_period, 0.0);
            // Periodic at every frequency, also at 150 and 700 Hz where the run is long (a
            // boundary that fell between two pieces, rounded apart, was once left unrecorded).
            assert!(st.periodic, "{name} {w}");
            assert!(p.stopped.is_none(), "{name} {w}");
        }
    }
}

/// At ω_lb = ω_rα of a SOSRE the resetting state is zero at the reset instants, so the
/// resets do nothing and the loop is its base-linear self: r → e is 1/(1 + L_bl) exactly,
/// with exactly two resets per period, and the prediction says the same.
#[test]
fn sosre_at_w_lb_settles_to_two_resets_and_the_base_linear_sensitivity() {
    for (name, f_lb) in [("set1-sosre", 2.0), ("set2-sosre", 0.8)] {
        let b = built(name, None);
        let w = hz_to_rad_s(f_lb);
        let sweep = SimulatedSweep::new(&b, SimulatedOptions::new(ResetLaw::Exact, 15)).unwrap();
        let p = sweep.at(w);
        let st = steady(&p);
        assert_eq!(st.resets_per_period, 2.0, "{name}");
        assert!(st.periodic, "{name}");
        // The window starts after the base-linear transient has decayed by 10⁸.
        let sigma = sweep.decay_rate().unwrap();
        assert!(st.window_start_s >= SETTLE_FACTOR.ln() / sigma, "{name}");
        let s_bl = linear_sensitivity(&b, w);
        let e1 = p.harmonic(1).unwrap();
        assert!(
            (e1 - s_bl).norm() < 1e-9 * s_bl.norm(),
            "{name}: {e1} vs {s_bl}"
        );
        assert!((st.max_abs - s_bl.norm()).abs() < 1e-9 * s_bl.norm());
        for n in 2..=15 {
            assert!(
                p.harmonic(n).unwrap().norm() < 1e-9 * s_bl.norm(),
                "{name} n={n}"
            );
        }
        let pred = b.closed_loop_hosisf(&[w], 15).unwrap();
        assert!((pred.hosisf[0].values[0] - e1).norm() < 1e-9 * s_bl.norm());
        assert_eq!(pred.predicted_crossings_per_period[0], 2);
    }
}

/// Where the loop resets exactly twice per period and the harmonics are weak, the
/// prediction's error is of second order in them: the HOSISFs take the reset instants at the
/// zero crossings of the first harmonic of the reset input; its harmonics (ratio ρ to it)
/// shift the real crossings by O(ρ) of a period, which changes the reset jumps, themselves
/// O(ρ), by O(ρ²). Measured on set-1 SOSRE loops with weakened resets (γ near 1) above and
/// near crossover: |E_n − S_n| ≈ C ρ²|S₁| with C between 6 and 9; asserted: C < 10 at every
/// point and the same C (to 10 %) at every γ of one frequency, i.e. the error is ρ², not ρ.
#[test]
fn prediction_error_is_second_order_in_the_harmonics() {
    for f in [100.0, 300.0] {
        let w = hz_to_rad_s(f);
        let mut constants = Vec::new();
        for gamma in [0.9, 0.95, 0.98] {
            let b = built("set1-sosre", Some(gamma));
            let pred = b.closed_loop_hosisf(&[w], 15).unwrap();
            assert_eq!(pred.predicted_crossings_per_period[0], 2);
            let sim = SimulatedSweep::new(&b, SimulatedOptions::new(ResetLaw::Exact, 15))
                .unwrap()
                .at(w);
            let st = steady(&sim);
            assert_eq!(st.resets_per_period, 2.0, "{f} Hz γ {gamma}");
            assert!(st.periodic);
            let s1 = pred.hosisf[0].values[0].norm();
            let rho = pred.hosisf[1..]
                .iter()
                .map(|h| h.values[0].norm())
                .fold(0.0, f64::max)
                / s1;
            let err = pred
                .hosisf
                .iter()
                .map(|h| (sim.harmonic(h.n).unwrap() - h.values[0]).norm())
                .fold(0.0, f64::max)
                / s1;
            let c = err / (rho * rho);
            assert!(c < 10.0, "{f} Hz γ {gamma}: error {err:e}, ρ {rho:e}");
            // The even harmonics vanish in both (half-wave antisymmetric steady state).
            for n in (2..=14).step_by(2) {
                assert!(sim.harmonic(n).unwrap().norm() < 1e-9 * s1);
            }
            constants.push(c);
        }
        let (lo, hi) = constants
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &c| (a.min(c), b.max(c)));
        assert!(hi / lo < 1.1, "{f} Hz: C = {constants:?}");
        assert!(lo > 1.0, "{f} Hz: C = {constants:?}");
    }
}

/// Where the exact law settles to two resets per period, the `two-reset` law (the orbit by
/// shooting, no flowing into it) finds the same steady state.
#[test]
fn two_reset_orbit_is_the_exact_laws_steady_state_where_it_resets_twice() {
    let b = built("set1-sosre", None);
    let w: Vec<f64> = [2.0, 100.0, 300.0]
        .iter()
        .map(|&f| hz_to_rad_s(f))
        .collect();
    let exact = b
        .closed_loop_simulated(&w, &SimulatedOptions::new(ResetLaw::Exact, 9))
        .unwrap();
    let shot = b
        .closed_loop_simulated(&w, &SimulatedOptions::new(ResetLaw::TwoReset, 9))
        .unwrap();
    for (a, s) in exact.points.iter().zip(&shot.points) {
        let (sa, ss) = (steady(a), steady(s));
        assert_eq!(sa.resets_per_period, 2.0);
        assert_eq!(ss.resets_per_period, 2.0);
        let scale = sa.harmonics[0].norm();
        for n in 1..=9 {
            let d = (a.harmonic(n).unwrap() - s.harmonic(n).unwrap()).norm();
            assert!(d < 1e-8 * scale, "{} rad/s n={n}: {d:e}", a.w);
        }
        assert!((sa.rms - ss.rms).abs() < 1e-8 * sa.rms);
        assert!((sa.max_abs - ss.max_abs).abs() < 1e-8 * sa.max_abs);
    }
}

/// The paper's FOSRE loop chatters at 2 Hz under the literal law: the run stops at the cap
/// with no numbers, and with a higher cap it runs to a steady state with far more resets
/// per period than the cap allowed (the stop is the loop's behaviour, not the cap's).
#[test]
fn chattering_stops_at_the_cap_and_gives_no_numbers() {
    let b = built("set1-fosre", None);
    let w = hz_to_rad_s(2.0);
    let p = SimulatedSweep::new(&b, SimulatedOptions::new(ResetLaw::Exact, 5))
        .unwrap()
        .at(w);
    assert!(p.steady.is_none() && p.harmonic(1).is_none());
    let why = p.stopped.as_ref().unwrap().to_string();
    assert!(
        why.contains("chattering") && why.contains("50 resets per period"),
        "{why}"
    );
    let mut opts = SimulatedOptions::new(ResetLaw::Exact, 5);
    opts.max_resets_per_period = 1000;
    let p = SimulatedSweep::new(&b, opts).unwrap().at(w);
    let st = steady(&p);
    assert!(st.resets_per_period > 100.0, "{}", st.resets_per_period);
}

#[test]
fn a_sweep_is_its_points_in_order() {
    let b = built("set1-fosre", None);
    let w: Vec<f64> = [0.7, 10.0, 3.0, 100.0, 30.0]
        .iter()
        .map(|&f| hz_to_rad_s(f))
        .collect();
    let opts = SimulatedOptions::new(ResetLaw::Exact, 5);
    let all = b.closed_loop_simulated(&w, &opts).unwrap();
    let sweep = SimulatedSweep::new(&b, opts).unwrap();
    assert_eq!(all.freq, w);
    for (p, &w) in all.points.iter().zip(&w) {
        assert_eq!(*p, sweep.at(w));
    }
    assert!(all.points[0].stopped.is_some() && all.points[1].stopped.is_none());
}

#[test]
fn bad_options_are_refused() {
    let b = built("set1-sosre", None);
    let w = [hz_to_rad_s(2.0)];
    let with = |law, n, cap| {
        let mut o = SimulatedOptions::new(law, n);
        o.max_resets_per_period = cap;
        b.closed_loop_simulated(&w, &o)
    };
    assert!(with(ResetLaw::Exact, MAX_HARMONICS + 1, 50).is_err());
    assert!(with(ResetLaw::Exact, 5, 0).is_err());
    assert!(with(ResetLaw::Dwell { tau_s: -1.0 }, 5, 50).is_err());
    let o = SimulatedOptions::new(ResetLaw::Exact, 5);
    assert!(b.closed_loop_simulated(&[], &o).is_err());
    assert!(b.closed_loop_simulated(&[f64::NAN], &o).is_err());
    assert!(b.closed_loop_simulated(&[hz_to_rad_s(2e9)], &o).is_err());
    let many = vec![w[0]; MAX_SIMULATED_FREQUENCIES + 1];
    assert!(matches!(
        b.closed_loop_simulated(&many, &o),
        Err(Error::Budget { .. })
    ));
}

/// The general loop with a trigger filter C_s (a lead in the reset path, C_par beside the
/// element): where the exact law settles to two resets per period, the prediction with the
/// shaped HOSIDF and the counted trigger q = C_s y_R is off by the second-order term of the
/// paper's loops above, with the trigger's harmonic ratio ρ_q (C_s lifts the harmonics that move
/// the crossings) in place of one ρ: |E_n − S_n| = C ρ ρ_q |S₁|. Measured: C = 5.5 and 17.8 for
/// C_s = 1 (the PCI loop, 100 and 300 Hz), 11.4 and 14.6 with the lead C_s; asserted C < 25, and
/// one C (to 2 %) over γ ∈ {0.5, 0.9, 0.95} at 300 Hz while ρ changes 13-fold: second order.
#[test]
fn shaped_trigger_prediction_error_is_second_order() {
    let mut at_300 = Vec::new();
    for (name, gamma, f) in [
        ("pci-stage", 0.9, 100.0),
        ("pci-stage", 0.9, 300.0),
        ("shaped-ci-stage", 0.9, 100.0),
        ("shaped-ci-stage", 0.9, 300.0),
        ("shaped-ci-stage", 0.95, 300.0),
        ("shaped-ci-stage", 0.5, 300.0),
    ] {
        let mut d: Design = preset(name).unwrap();
        if let Some(crate::design::ElementSpec::General { a_rho, .. }) = d.element.as_mut() {
            a_rho[0][0] = gamma;
        }
        let b = d.build().unwrap();
        let w = hz_to_rad_s(f);
        let pred = b.closed_loop_hosisf(&[w], 15).unwrap();
        assert_eq!(pred.predicted_crossings_per_period[0], 2, "{name} {f}");
        let sim = SimulatedSweep::new(&b, SimulatedOptions::new(ResetLaw::Exact, 15))
            .unwrap()
            .at(w);
        let st = steady(&sim);
        assert_eq!(st.resets_per_period, 2.0, "{name} γ {gamma} {f} Hz");
        let s1 = pred.hosisf[0].values[0].norm();
        let rho = pred.hosisf[1..]
            .iter()
            .map(|h| h.values[0].norm())
            .fold(0.0, f64::max)
            / s1;
        let lure = crate::hosisf::LureForm::from_design(&b).unwrap();
        let q = |k: usize| {
            let n = pred.reset_input[k].n as f64;
            (lure.trigger().eval(Complex64::new(0.0, n * w)) * pred.reset_input[k].values[0]).norm()
        };
        let rho_q = (1..pred.reset_input.len()).map(q).fold(0.0, f64::max) / q(0);
        let err = pred
            .hosisf
            .iter()
            .map(|h| (sim.harmonic(h.n).unwrap() - h.values[0]).norm())
            .fold(0.0, f64::max)
            / s1;
        let c = err / (rho * rho_q);
        assert!(c < 25.0, "{name} γ {gamma} {f} Hz: C = {c}");
        if name == "shaped-ci-stage" && f == 300.0 {
            at_300.push(c);
        }
    }
    let (lo, hi) = at_300
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &c| (a.min(c), b.max(c)));
    assert!(hi / lo < 1.02, "C = {at_300:?}");
}
