//! The exact steady state of the closed loop at each frequency of a grid, to set beside the
//! prediction (docs/conventions.md, "Closed-loop frequency analysis": "the tool must show both").
//!
//! At every ω the loop of Fig. closed-loop is simulated under a reset law for r = sin(ωt) by the
//! exact hybrid simulation, from the base-linear steady state, and the steady state is read off
//! its second half by exact integrals over the flow pieces: RMS, max|e|, resets per period and the
//! harmonics E_n of e (e ≈ Σ|E_n| sin(nωt + ∠E_n), the convention of the HOSISFs, so E_n sits
//! beside S_n). Only the simulation's public API is used.
//!
//! Run length. The simulation starts at the base-linear steady state, so what has to die out is
//! the transient the first resets excite. Its decay is estimated by the base-linear loop's slowest
//! pole σ = min −Re p: the first half of the run (the part not analysed) lasts at least
//! ln(10⁸)/σ, so a transient decaying like the base-linear loop is below 10⁻⁸ of its start where
//! the window begins (the simulation's own `periodic` flag, state repeating to 10⁻⁶ from period
//! to period, then holds), and at least [`MIN_WINDOW_PERIODS`] periods. The number of
//! periods is bounded so the run stays within [`STEP_BUDGET`] flow steps (at high frequencies the
//! window then starts earlier than the estimate; `periodic` says whether it settled).
//!
//! Chattering. Under the literal (`exact`) law the paper's loops reset hundreds of times per
//! period at most frequencies. A run is stopped beyond
//! [`SimulatedOptions::max_resets_per_period`] resets per simulated period on average; a stopped
//! run has no steady state and says why (the simulation's message).

use num_complex::Complex64;

use crate::design::BuiltDesign;
use crate::error::{frequencies, Error, Param, Result, Work};
use crate::sim::{
    simulate_closed_loop, Reference, ResetLaw, SimOptions, SimResult, SteadyState, StopReason,
    MAX_HARMONICS, MAX_RESETS,
};

/// The base-linear transient must have decayed by this factor where the window starts.
pub const SETTLE_FACTOR: f64 = 1e8;
/// Fewest periods in the analysed window (the run is twice as long).
pub const MIN_WINDOW_PERIODS: usize = 4;
/// Most flow steps one frequency's run may take, estimated with the step the simulation
/// chooses by default (T/400, or 1/(200 f_c) when that is shorter). Keeps one frequency below a
/// second or so.
pub const STEP_BUDGET: f64 = 2e6;
/// Most frequencies one simulated sweep may take (each is a run of up to a second or so).
pub const MAX_SIMULATED_FREQUENCIES: usize = 1000;
/// Default chattering cap: resets per simulated period, on average.
pub const DEFAULT_MAX_RESETS_PER_PERIOD: usize = 50;

/// How to simulate each frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedOptions {
    /// The reset law (a PID design has no element: it is simulated as `exact`).
    pub law: ResetLaw,
    /// Harmonics of e to report: n = 1 … `harmonics` (at most [`MAX_HARMONICS`]; even ones
    /// included: they vanish only when the steady state is half-wave antisymmetric).
    pub harmonics: usize,
    /// The run stops as chattering beyond this many resets per simulated period (on average).
    pub max_resets_per_period: usize,
}

impl SimulatedOptions {
    pub fn new(law: ResetLaw, harmonics: usize) -> Self {
        Self {
            law,
            harmonics,
            max_resets_per_period: DEFAULT_MAX_RESETS_PER_PERIOD,
        }
    }

    fn validate(&self) -> Result<()> {
        self.law.validated()?;
        if self.harmonics > MAX_HARMONICS {
            return Err(Error::Parameter {
                name: Param::SimulatedHarmonics,
                requirement: "must be at most 99",
                value: self.harmonics as f64,
            });
        }
        if self.max_resets_per_period == 0 {
            return Err(Error::Parameter {
                name: Param::ResetCapPerPeriod,
                requirement: "must be at least 1",
                value: 0.0,
            });
        }
        Ok(())
    }
}

/// The simulated steady state at one frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedPoint {
    /// ω (rad/s).
    pub w: f64,
    /// Length of the run (s); the steady state is read over its second half.
    pub t_end_s: f64,
    /// The exact steady state (`harmonics` holds E_1 … E_N); `None` when the run stopped.
    pub steady: Option<SteadyState>,
    /// Why there is no steady state: the run stopped (chattering, Zeno, unstable loop), or the
    /// simulation refused this frequency (the two-reset law found no orbit …).
    pub stopped: Option<StopReason>,
}

/// The simulated steady states over a frequency grid.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedResponse {
    /// ω (rad/s).
    pub freq: Vec<f64>,
    /// The law simulated (`exact` for a design without a reset element).
    pub law: ResetLaw,
    /// The harmonics reported per point (n = 1 … `harmonics`).
    pub harmonics: usize,
    pub points: Vec<SimulatedPoint>,
}

/// What a sweep of simulations needs once per design: the loop, the options and the decay rate of
/// its base-linear transient. `sim_options(ω)` gives one frequency's run, so a caller that has to
/// spread the work (the browser) can run it as a [`crate::sim::SimJob`] and package the result
/// with `point`.
#[derive(Debug, Clone)]
pub struct SimulatedSweep<'a> {
    design: &'a BuiltDesign,
    opts: SimulatedOptions,
    /// min −Re p over the base-linear loop's poles (1/s); `None` if a pole has Re p ≥ 0.
    decay: Option<f64>,
}

impl<'a> SimulatedSweep<'a> {
    /// A design without a reset element (a PID) is a linear loop: every law is the same, and it
    /// is simulated (and reported) as `exact`.
    pub fn new(design: &'a BuiltDesign, mut opts: SimulatedOptions) -> Result<Self> {
        opts.validate()?;
        if design.element.is_none() {
            opts.law = ResetLaw::Exact;
        }
        let cl = design.closed_loop()?;
        let poles = crate::lti::eigenvalues(&cl.a)?;
        let slowest = poles.iter().map(|p| -p.re).fold(f64::INFINITY, f64::min);
        // No poles (a static loop) settles at once; an unstable loop is reported by the run.
        let decay = (slowest > 0.0).then_some(slowest);
        Ok(Self {
            design,
            opts,
            decay,
        })
    }

    /// The base-linear loop's slowest decay rate σ (1/s), if it is stable.
    pub fn decay_rate(&self) -> Option<f64> {
        self.decay
    }

    /// Periods in the analysed window at ω (the run has twice as many).
    pub fn window_periods(&self, w: f64) -> usize {
        let period = std::f64::consts::TAU / w;
        if self.opts.law == ResetLaw::TwoReset {
            // The orbit is found by shooting, and its window is one period.
            return 1;
        }
        let settle = self.decay.map_or(0.0, |s| SETTLE_FACTOR.ln() / s / period);
        // The simulation's default step: T/400, or 1/(200 f_c) when shorter.
        let f_c = crate::units::rad_s_to_hz(self.design.w_c);
        let step = (period / 400.0).min(1.0 / (200.0 * f_c));
        let affordable = (STEP_BUDGET * step / (2.0 * period)).floor();
        let k = settle.ceil().max(MIN_WINDOW_PERIODS as f64).min(affordable);
        if k.is_finite() && k >= 1.0 {
            k as usize
        } else {
            1
        }
    }

    /// The simulation options of one frequency ω (rad/s).
    pub fn sim_options(&self, w: f64) -> Result<SimOptions> {
        let period = std::f64::consts::TAU / w;
        let k = self.window_periods(w);
        let reference = Reference::sine(1.0, w)?;
        let mut o = SimOptions::new(reference, (2 * k) as f64 * period, self.opts.law);
        // Metrics are exact integrals; the samples are for plots only.
        o.samples = 2;
        o.harmonics = self.opts.harmonics;
        o.max_resets = (2 * k)
            .saturating_mul(self.opts.max_resets_per_period)
            .clamp(1, MAX_RESETS);
        o.validate()?;
        Ok(o)
    }

    /// Package the finished run of `sim_options(ω)` = `opts`.
    pub fn point(&self, w: f64, opts: &SimOptions, run: Result<SimResult>) -> SimulatedPoint {
        let (steady, stopped) = match run {
            Ok(r) => match (r.steady_state, r.stopped) {
                (Some(s), None) => (Some(s), None),
                (_, Some(why)) if r.signals.resets_s.len() >= opts.max_resets => (
                    None,
                    Some(StopReason::ResetRate {
                        reason: Box::new(why),
                        per_period: self.opts.max_resets_per_period,
                        periods: 2 * self.window_periods(w),
                    }),
                ),
                (_, Some(why)) => (None, Some(why)),
                (None, None) => (None, Some(StopReason::NoSteadyState)),
            },
            Err(e) => (None, Some(StopReason::NotSimulated(e))),
        };
        SimulatedPoint {
            w,
            t_end_s: opts.t_end,
            steady,
            stopped,
        }
    }

    /// Simulate one frequency ω (rad/s).
    pub fn at(&self, w: f64) -> SimulatedPoint {
        match self.sim_options(w) {
            Ok(o) => {
                let run = simulate_closed_loop(self.design, &o);
                self.point(w, &o, run)
            }
            Err(e) => SimulatedPoint {
                w,
                t_end_s: 0.0,
                steady: None,
                stopped: Some(StopReason::NotSimulated(e)),
            },
        }
    }

    /// Simulate every frequency of `freqs` (rad/s): in parallel on native targets (one worker per
    /// core, each taking the next frequency), in turn on wasm32 (no threads in the browser).
    pub fn run(&self, freqs: &[f64]) -> Result<SimulatedResponse> {
        frequencies("frequency list", freqs)?;
        if freqs.len() > MAX_SIMULATED_FREQUENCIES {
            return Err(Error::Budget {
                what: Work::SimulatedSweep,
                value: freqs.len() as f64,
                unit: "simulated frequencies",
                limit: MAX_SIMULATED_FREQUENCIES as f64,
                hint: "simulate fewer frequencies (each is a whole time simulation)",
            });
        }
        let points = self.run_points(freqs);
        Ok(SimulatedResponse {
            freq: freqs.to_vec(),
            law: self.opts.law,
            harmonics: self.opts.harmonics,
            points,
        })
    }

    #[cfg(target_arch = "wasm32")]
    fn run_points(&self, freqs: &[f64]) -> Vec<SimulatedPoint> {
        freqs.iter().map(|&w| self.at(w)).collect()
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn run_points(&self, freqs: &[f64]) -> Vec<SimulatedPoint> {
        use std::sync::atomic::{AtomicUsize, Ordering};
        let workers = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(freqs.len());
        if workers <= 1 {
            return freqs.iter().map(|&w| self.at(w)).collect();
        }
        // Frequencies differ in cost by orders of magnitude (a chattering run against a quiet
        // one): workers take the next index rather than fixed shares.
        let next = AtomicUsize::new(0);
        let work = || {
            let mut done = Vec::new();
            loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(&w) = freqs.get(i) else {
                    return done;
                };
                done.push((i, self.at(w)));
            }
        };
        // A batch job on native targets only; wasm32 takes the sequential path above.
        #[allow(clippy::disallowed_methods)]
        let parts: Vec<Vec<(usize, SimulatedPoint)>> = std::thread::scope(|s| {
            let handles: Vec<_> = (1..workers).map(|_| s.spawn(work)).collect();
            let mut parts = vec![work()];
            for h in handles {
                // A worker that panicked loses its points; they are simulated again below.
                if let Ok(p) = h.join() {
                    parts.push(p);
                }
            }
            parts
        });
        let mut slots: Vec<Option<SimulatedPoint>> = vec![None; freqs.len()];
        for (i, p) in parts.into_iter().flatten() {
            slots[i] = Some(p);
        }
        slots
            .into_iter()
            .zip(freqs)
            .map(|(p, &w)| p.unwrap_or_else(|| self.at(w)))
            .collect()
    }
}

impl SimulatedPoint {
    /// E_n (n ≥ 1) of the steady state, if simulated and reported.
    pub fn harmonic(&self, n: usize) -> Option<Complex64> {
        let s = self.steady.as_ref()?;
        n.checked_sub(1).and_then(|i| s.harmonics.get(i)).copied()
    }
}

impl BuiltDesign {
    /// The exact steady state of the design's loop (Fig. closed-loop) for r = sin(ωt) at every ω
    /// of `freqs` (rad/s), beside [`BuiltDesign::closed_loop_hosisf`].
    pub fn closed_loop_simulated(
        &self,
        freqs: &[f64],
        opts: &SimulatedOptions,
    ) -> Result<SimulatedResponse> {
        SimulatedSweep::new(self, opts.clone())?.run(freqs)
    }
}

#[cfg(test)]
mod tests;
