//! Tests of the exact hybrid simulation, by topic: `resets` (reset instants against independent
//! truths, the reset laws), `metrics` (the steady-state and step metrics against analytic
//! values), `guards` (refused input, and runs that stop and say why), `locator` (the fast
//! crossing locator and the series against the bisection engine and the exact exponential) and
//! `jobs` (a run in slices and on another thread).

use super::*;
use crate::presets::preset;

mod guards;
mod jobs;
mod locator;
mod metrics;
mod resets;

const HZ: f64 = crate::units::RAD_PER_HZ;

fn closed(name: &str, f_hz: f64, t_end: f64, law: ResetLaw) -> SimResult {
    let b = preset(name).unwrap().build().unwrap();
    let opts = SimOptions::new(Reference::sine(1.0, HZ * f_hz).unwrap(), t_end, law);
    simulate_closed_loop(&b, &opts).unwrap()
}
