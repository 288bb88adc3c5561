//! A simulation that runs in slices: the UI advances it within a per-frame budget (browser) or
//! on a worker (native), draws the partial result, and drops it to cancel. `simulate_closed_loop`
//! and `simulate_open_loop` are the same job run to completion, so both paths give identical
//! results. The core has no clock: a time budget reads the caller's.

use num_complex::Complex64;

use super::engine::{FlowRun, Hybrid};
use super::two_reset::TwoResetRun;
use super::{ResetLaw, SimOptions, SimResult, StopReason};
use crate::design::BuiltDesign;
use crate::element::ResetElement;
use crate::error::Result;
use crate::lti::StateSpace;

/// Units of work between two reads of a time budget's clock (a unit is one flow step, ~0.1 µs to
/// a few µs, or one residual, candidate orbit, metrics piece or sample of the two-reset law).
const CLOCK_EVERY: u64 = 64;

/// How much work one `advance` may do.
pub enum Budget<'a> {
    /// At most this many units of work (flow steps; for `two-reset`: residuals of the scan,
    /// candidate orbits, metrics pieces and output samples).
    Steps(u64),
    /// Until `clock()` (seconds from any origin, e.g. `performance.now() / 1000`) has advanced by
    /// `seconds`, checked every few dozen units.
    Time {
        clock: &'a mut dyn FnMut() -> f64,
        seconds: f64,
    },
    /// To the end of the run.
    Unlimited,
}

/// Where a job stands after an `advance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The run is complete: `partial()` is the final result.
    pub done: bool,
    /// Simulated time the partial samples cover (s).
    pub t_s: f64,
    /// Rough share of the work done, 0 … 1.
    pub fraction: f64,
    /// Units of work taken by this call.
    pub steps: u64,
}

#[derive(Debug, Clone)]
enum Engine {
    Flow(Box<FlowRun>),
    TwoReset(Box<TwoResetRun>),
}

/// A resumable simulation: create it, `advance` it in slices, read `partial()`, `finish()` it;
/// dropping it cancels the run. Samples, reset instants and the other series of `partial()` only
/// grow; the steady state, `stopped` and the two-reset report appear when the run is done.
#[derive(Debug, Clone)]
pub struct SimJob {
    engine: Engine,
    result: SimResult,
    t_end: f64,
    law: ResetLaw,
    done: bool,
}

impl SimJob {
    /// The closed loop of a design (Fig. closed-loop), from the base-linear steady state of a sine
    /// reference (so a linear loop is periodic from t = 0) or from rest for a step.
    pub fn closed_loop(design: &BuiltDesign, opts: &SimOptions) -> Result<Self> {
        opts.validate()?;
        let cl = design.closed_loop()?;
        let hybrid = Hybrid::closed_loop(&cl, design.element.as_ref(), &opts.reference)?;
        let step_hint = 1.0 / (200.0 * crate::units::rad_s_to_hz(design.w_c));
        Self::from_hybrid(&hybrid, opts, step_hint)
    }

    /// The element alone driven by r (then e = r and u is its output).
    pub fn open_loop(element: &ResetElement, opts: &SimOptions) -> Result<Self> {
        opts.validate()?;
        let hybrid = Hybrid::open_loop(element, &opts.reference)?;
        Self::from_hybrid(&hybrid, opts, f64::INFINITY)
    }

    /// The element alone driven by v = r, resetting on the zero crossings of q = C_s v
    /// ([`super::simulate_open_loop_shaped`]).
    pub fn open_loop_shaped(
        element: &ResetElement,
        cs: &StateSpace,
        opts: &SimOptions,
    ) -> Result<Self> {
        opts.validate()?;
        let hybrid = Hybrid::open_loop_shaped(element, cs, &opts.reference)?;
        Self::from_hybrid(&hybrid, opts, f64::INFINITY)
    }

    pub(crate) fn from_hybrid(hybrid: &Hybrid, opts: &SimOptions, step_hint: f64) -> Result<Self> {
        let pole = unstable_pole(hybrid)?;
        let mut step = opts.max_step.unwrap_or(step_hint);
        if let Some(t) = opts.reference.period() {
            step = step.min(t / 400.0);
        }
        step = step.min(opts.t_end / 50.0);
        let engine = match opts.law {
            ResetLaw::TwoReset => {
                // The orbit's metrics walk a whole period in pieces of this step, so t_end must
                // not shorten it, and at most 2²⁰ pieces per half period bound the work (a tiny
                // t_end or a huge crossover used to make this loop endless; found by the fuzz).
                let t = opts.reference.period().unwrap_or(1.0);
                let orbit_step = opts
                    .max_step
                    .unwrap_or(step_hint)
                    .min(t / 400.0)
                    .max(t / 2.0 / 1_048_576.0);
                Engine::TwoReset(Box::new(TwoResetRun::new(hybrid, opts, orbit_step)?))
            }
            _ => Engine::Flow(Box::new(FlowRun::new(hybrid, opts, step)?)),
        };
        let mut result = SimResult::empty(opts);
        result.unstable_pole = pole;
        Ok(Self {
            engine,
            result,
            t_end: opts.t_end,
            law: opts.law,
            done: false,
        })
    }

    /// Do up to `budget` of the remaining work. An error (the two-reset law finds no orbit …)
    /// ends the job.
    pub fn advance(&mut self, budget: Budget<'_>) -> Result<Progress> {
        let (limit, mut clock, seconds) = match budget {
            Budget::Steps(n) => (n, None, 0.0),
            Budget::Time { clock, seconds } => (u64::MAX, Some(clock), seconds),
            Budget::Unlimited => (u64::MAX, None, 0.0),
        };
        let start = clock.as_mut().map(|c| c());
        let mut steps = 0u64;
        while !self.done && steps < limit {
            let more = match &mut self.engine {
                Engine::Flow(run) => run.step(&mut self.result),
                Engine::TwoReset(run) => match run.step(&mut self.result) {
                    Ok(more) => more,
                    Err(e) => {
                        self.done = true;
                        return Err(e);
                    }
                },
            };
            steps += 1;
            if !more {
                self.complete();
            }
            if let (Some(c), Some(t0)) = (clock.as_mut(), start) {
                if steps.is_multiple_of(CLOCK_EVERY) && c() - t0 >= seconds {
                    break;
                }
            }
        }
        Ok(Progress {
            steps,
            ..self.progress()
        })
    }

    /// Where the job stands (`steps` is 0).
    pub fn progress(&self) -> Progress {
        let (t, fraction) = match &self.engine {
            Engine::Flow(run) => (run.time(), run.time() / self.t_end),
            Engine::TwoReset(run) => (run.time(), run.fraction()),
        };
        Progress {
            done: self.done,
            t_s: if self.done { self.t_end } else { t },
            fraction: if self.done {
                1.0
            } else {
                fraction.clamp(0.0, 1.0)
            },
            steps: 0,
        }
    }

    /// The result so far (the final one once done).
    pub fn partial(&self) -> &SimResult {
        &self.result
    }

    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Run what is left and return the result.
    pub fn finish(mut self) -> Result<SimResult> {
        self.advance(Budget::Unlimited)?;
        Ok(self.result)
    }

    /// The end of the run: why it stopped (an unstable base-linear loop is always said), the
    /// steady state unless it stopped, the two-reset report.
    fn complete(&mut self) {
        self.done = true;
        let res = &mut self.result;
        let (stopped, steady, report) = match &self.engine {
            Engine::Flow(run) => (run.stopped.clone(), run.steady(&res.signals.resets_s), None),
            Engine::TwoReset(run) => (None, run.steady.clone(), run.report.clone()),
        };
        res.stopped = stopped;
        if let Some(pole) = res.unstable_pole {
            res.stopped = Some(match (res.stopped.take(), self.law) {
                (Some(StopReason::Unstable { t_s, .. }), _) => StopReason::Unstable {
                    t_s,
                    pole: Some(pole),
                },
                (Some(reason), _) => StopReason::WithUnstablePole {
                    reason: Box::new(reason),
                    pole,
                },
                (None, ResetLaw::TwoReset) => StopReason::UnstableOrbit { pole },
                // The resets kept the state bounded over the run although the base-linear loop is
                // unstable: report it, do not call the run a steady state.
                (None, _) => StopReason::UnstableBaseLinear { pole },
            });
        }
        res.steady_state = if res.stopped.is_some() { None } else { steady };
        res.two_reset_valid = report.as_ref().map(|r| r.valid);
        res.two_reset = report;
    }

    #[cfg(test)]
    pub(crate) fn force_bisection(&mut self) {
        if let Engine::Flow(run) = &mut self.engine {
            run.force_bisect = true;
        }
    }

    #[cfg(test)]
    pub(crate) fn flow_stats(&self) -> Option<(super::engine::Stats, usize)> {
        match &self.engine {
            Engine::Flow(run) => Some((run.stats, run.fallbacks())),
            Engine::TwoReset(_) => None,
        }
    }
}

/// The rightmost eigenvalue of the loop block of M (the base-linear loop, A_ρ = I) when its real
/// part is ≥ 0 (relative to its size; a pure integrator of the reference generator is excluded).
fn unstable_pole(hybrid: &Hybrid) -> Result<Option<Complex64>> {
    let a = hybrid.m.view((0, 0), (hybrid.n_x, hybrid.n_x)).into_owned();
    let poles = crate::lti::eigenvalues(&a)?;
    Ok(poles
        .into_iter()
        .filter(|p| p.re > 1e-9 * p.norm().max(1e-12))
        .max_by(|a, b| a.re.total_cmp(&b.re)))
}
