//! The piecewise-exact integrator.
//!
//! One step of Δ is one product of the state with a stack of precomputed rows (`Kit`): the state
//! after the step, the trigger q and q̇ at its end, and (inside the metrics window) the rows of the
//! exact integrals of e. The trigger is what must cross zero to reset (e itself, or C_s v with a
//! shaping filter in the trigger path). A sign change of q at the step end, or a grazing touch
//! found by the cubic Hermite test and dyadic subdivision, brackets a crossing; it is located on
//! q's Chebyshev series on the step, the state is advanced there once (radix-16 exponentials) and
//! the instant is polished by a Newton step on the exact q and q̇ (with the matching first-order
//! move of the state). Where that does not settle, the bracket is bisected on the exact flow to
//! Δ·2⁻⁴⁵ as before.
//!
//! Its parts: `hybrid` builds the system ż = M z of a loop and its reference, `kit` holds the
//! precomputed rows of one step and adds a piece to the metrics, `graze` is the grazing test,
//! `locate` finds a crossing inside a bracket, and `run` is the step loop of [`FlowRun`] with its
//! budgets (the constants below).

mod graze;
mod hybrid;
mod kit;
mod locate;
mod run;

pub use hybrid::Hybrid;
pub(crate) use kit::{integrate, Kit};

use super::flow::Stack;
use super::integrals::Integrals;
use super::{ResetLaw, Signals, SimOptions, SimResult, SteadyState, StopReason, TwoResetReport};
use crate::error::Result;

/// Most flow steps one run may take (each is one matrix-vector product and a crossing test),
/// for a loop of up to [`STEP_BUDGET_ORDER`] states; a larger loop gets proportionally fewer
/// (a product costs n²). With the reset and sample caps this bounds every run to seconds.
pub const MAX_STEPS: f64 = 1e7;
/// What locating one crossing costs in steps (a bisection applies the 45 dyadic exponentials).
pub const LOCATE_COST: f64 = 48.0;
/// The loop order the step budget is stated for (the paper's FOSRE loops have 18 states).
pub const STEP_BUDGET_ORDER: f64 = 20.0;
/// A state that grows beyond this multiple of its initial size means an unstable loop.
pub const GROWTH_LIMIT: f64 = 1e9;
/// Consecutive resets less than 1 ns apart that stop a run as Zeno behaviour.
pub const ZENO_RESETS: usize = 1000;

/// Raw run: uniform samples and reset instants.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HybridRun {
    pub signals: Signals,
    pub stopped: Option<StopReason>,
    pub two_reset: Option<TwoResetReport>,
    /// Exact steady-state metrics (periodic reference, at least one whole period, not stopped).
    pub steady: Option<SteadyState>,
    pub dt_out: f64,
}

pub(crate) fn sgn(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Counters of the paths taken (for tests: the fast paths must be the common ones).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Stats {
    pub steps: u64,
    pub grazing: u64,
    pub located: u64,
    pub bisected: u64,
}

/// The `exact`, `dwell` and `sampled` laws as a resumable loop: one `step` at a time.
#[derive(Debug, Clone)]
pub(crate) struct FlowRun {
    kit: Kit,
    acc: Option<Integrals>,
    a_rho: Stack,
    k_el: usize,
    law: ResetLaw,
    t_end: f64,
    step: f64,
    max_resets: usize,
    /// e may change sign inside a piece: its crossings are not events (sampled law, no reset
    /// element), or e is not the trigger.
    unsigned: bool,
    linear: bool,
    z: Vec<f64>,
    zc: Vec<f64>,
    rho: Vec<f64>,
    graze_bufs: Vec<Vec<f64>>,
    /// The trigger q and q̇ at the start of the step.
    q_a: f64,
    dq_a: f64,
    /// e and ė there (the metrics' ends; the same as q, q̇ when e is the trigger).
    e_a: (f64, f64),
    /// The sign of q on the current piece.
    s_prev: i8,
    anchor: f64,
    k: u64,
    next_j: usize,
    n_out: usize,
    dt_out: f64,
    last_reset: f64,
    close_resets: usize,
    crossings: usize,
    /// Work done in step-equivalents (a located crossing costs [`LOCATE_COST`]) and its limit,
    /// the step budget: crossings ignored by the dwell law are located too, and a chattering
    /// loop of many states could otherwise spend minutes within the step count.
    work: f64,
    work_limit: f64,
    growth_limit: f64,
    pub stopped: Option<StopReason>,
    pub done: bool,
    pub stats: Stats,
    /// Tests: locate every crossing by the bisection.
    #[cfg(test)]
    pub force_bisect: bool,
}

/// Simulate under `exact`, `dwell` or `sampled` from t = 0 to t_end with crossing checks every
/// `step` seconds (the sampling period itself for `sampled`).
pub fn simulate_hybrid(h: &Hybrid, opts: &SimOptions, step: f64) -> Result<HybridRun> {
    let mut run = FlowRun::new(h, opts, step)?;
    let mut res = SimResult::empty(opts);
    while run.step(&mut res) {}
    Ok(HybridRun {
        steady: run.steady(&res.signals.resets_s),
        signals: res.signals,
        stopped: run.stopped,
        two_reset: None,
        dt_out: run.dt_out,
    })
}

/// Output spacing: uniform, dividing the reference period when there is one.
pub(crate) fn output_dt(opts: &SimOptions) -> f64 {
    let n = (opts.samples.max(2) - 1) as f64;
    match opts.reference.period() {
        Some(t) => {
            let per_period = ((t / opts.t_end) * n).ceil().max(8.0);
            t / per_period
        }
        None => opts.t_end / n,
    }
}
