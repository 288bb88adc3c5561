//! Refused input and runs that stop: bad and extreme options name their limit, and chattering,
//! an unstable loop and the work budget stop a run with a message and no steady state.

use super::*;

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
    let why = r
        .stopped
        .as_ref()
        .map(ToString::to_string)
        .unwrap_or_default();
    assert!(why.starts_with("chattering: 500 resets"), "{why}");
    assert!(
        matches!(
            r.stopped,
            Some(StopReason::Chattering {
                resets: 500,
                limit: 500,
                ..
            })
        ),
        "{:?}",
        r.stopped
    );
    assert_eq!(r.signals.resets_s.len(), 500);
    assert!(r.steady_state.is_none());
}

#[test]
fn an_unstable_loop_is_reported_not_plotted_blank() {
    // k_p = 100 on the PID loop: closed-loop poles in the right half plane.
    let mut d = preset("set1-pid").unwrap();
    d.apply(crate::design::Override::Kp(100.0)).unwrap();
    let b = d.build().unwrap();
    let opts = SimOptions::new(Reference::step(1.0).unwrap(), 0.05, ResetLaw::Exact);
    let r = simulate_closed_loop(&b, &opts).unwrap();
    let why = r
        .stopped
        .as_ref()
        .map(ToString::to_string)
        .unwrap_or_default();
    assert!(why.starts_with("unstable"), "{why}");
    assert!(why.contains("pole at s = "), "{why}");
    let stop = r.stopped.as_ref().unwrap();
    assert!(stop.is_unstable(), "{stop:?}");
    assert!(
        matches!(
            stop,
            StopReason::Unstable { pole: Some(_), .. } | StopReason::UnstableBaseLinear { .. }
        ),
        "{stop:?}"
    );
    assert!(r.unstable_pole.unwrap().re > 0.0);
    assert!(
        r.signals.t.len() > 1,
        "the growth up to the stop is kept for the plot"
    );
    assert!(r
        .signals
        .e
        .iter()
        .chain(&r.signals.u)
        .chain(&r.signals.y)
        .all(|x| x.is_finite()));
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

#[test]
fn located_crossings_count_against_the_step_budget() {
    // A CRONE element of order 64 in the loop (138 states: the step budget scales down with the
    // order) under the dwell law with a dwell far longer than the run: after the first reset every
    // crossing of e is ignored, but located all the same, each at the cost of a bisection. A
    // 100 Hz sine makes e cross zero twice a period; the run's steps alone are 90 % of the budget,
    // its crossings (48 step-equivalents each) take it over, so it stops with a message instead of
    // spending seconds beyond the budget (a run like it once located 40 000 such crossings).
    use crate::sim::engine::{MAX_STEPS, STEP_BUDGET_ORDER};
    let mut d = preset("set1-fosre").unwrap();
    if let Some(crate::design::ElementSpec::Fosre { crone_n, .. }) = &mut d.element {
        *crone_n = Some(64);
    }
    let b = d.build().unwrap();
    let reference = Reference::sine(1.0, HZ * 100.0).unwrap();
    let cl = b.closed_loop().unwrap();
    let order = Hybrid::closed_loop(&cl, b.element.as_ref(), &reference)
        .unwrap()
        .m
        .nrows() as f64;
    let limit = MAX_STEPS * (STEP_BUDGET_ORDER / order.max(STEP_BUDGET_ORDER)).powi(2);
    let step = 2.5e-5; // the 100 Hz period / 400
    let mut opts = SimOptions::new(
        reference,
        0.9 * limit * step,
        ResetLaw::Dwell { tau_s: 1e3 },
    );
    opts.max_step = Some(step);
    opts.samples = 50;
    let r = simulate_closed_loop(&b, &opts).unwrap();
    let why = r
        .stopped
        .as_ref()
        .map(ToString::to_string)
        .unwrap_or_default();
    assert!(why.starts_with("work budget"), "{why}");
    assert!(
        matches!(r.stopped, Some(StopReason::WorkBudget { .. })),
        "{:?}",
        r.stopped
    );
    assert_eq!(
        r.signals.resets_s.len(),
        1,
        "the dwell allows the first reset only"
    );
    assert!(r.steady_state.is_none());
    assert!(r
        .signals
        .t
        .iter()
        .chain(&r.signals.e)
        .all(|v| v.is_finite()));
}
