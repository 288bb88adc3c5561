//! `resetlab simulate`: exact hybrid time simulation of the closed loop, or of the element alone
//! driven by r (`--open-loop`). Every option is checked by the core (`SimOptions::validate`); its
//! message is given the flag that carried the value.

use clap::{Args, ValueEnum};
use serde::Serialize;

use resetlab_core::sim::{
    simulate_closed_loop, simulate_open_loop, Reference, ResetLaw, Signals, SimOptions,
    SteadyState, StepMetrics, StopReason, TwoResetReport,
};
use resetlab_core::units::hz_to_rad_s;
use resetlab_core::{Error, Param, Work};

use super::Doc;
use crate::args::{parse_reset_law, DesignArgs};
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub design: DesignArgs,
    /// The reference r.
    #[arg(long, value_enum)]
    pub input: Input,
    /// Reference frequency (Hz), for --input sine.
    #[arg(long = "freq-hz", value_name = "HZ", allow_hyphen_values = true)]
    pub freq_hz: Option<f64>,
    /// Amplitude of the sine, or height of the step.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub amplitude: f64,
    /// Simulated time (s); default 10 periods of a sine, 0.2 s for a step.
    #[arg(long = "t-end", value_name = "SECONDS", allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Simulate the element alone driven by r (e = r, u = element output).
    #[arg(long = "open-loop")]
    pub open_loop: bool,
    /// Reset law: exact | dwell:SECONDS | sampled:HZ | two-reset.
    #[arg(long = "reset-law", value_name = "LAW", value_parser = parse_reset_law, default_value = "exact")]
    pub reset_law: ResetLaw,
    /// Number of uniform output samples.
    #[arg(long, default_value_t = 4000)]
    pub samples: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, ValueEnum)]
pub enum Input {
    /// r = A sin(2π f t).
    Sine,
    /// r = A for t ≥ 0.
    Step,
}

#[derive(Serialize)]
pub struct SimulateOutput {
    #[serde(flatten)]
    pub signals: Signals,
    pub reset_law: String,
    pub stopped: Option<StopReason>,
    pub steady_state: Option<SteadyState>,
    pub two_reset_valid: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub two_reset: Option<TwoResetReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<StepMetrics>,
}

/// The flag of a simulation option the core refused, where one flag carried it.
fn attribute(e: Error) -> Fail {
    let flag = match &e {
        Error::Parameter {
            name: Param::TEnd, ..
        } => Some("--t-end"),
        Error::Parameter {
            name: Param::Samples,
            ..
        } => Some("--samples"),
        Error::Budget {
            what: Work::Run | Work::Output,
            ..
        } => Some("--t-end"),
        _ => None,
    };
    match flag {
        Some(f) => Fail::flag(f, e),
        None => e.into(),
    }
}

/// The reference and the default run length. The amplitude is checked alone first (at a
/// frequency the core always accepts), so a refused sine names the right flag.
fn reference(a: &SimulateArgs) -> Result<(Reference, f64), Fail> {
    let amplitude = |r: Result<Reference, Error>| r.map_err(|e| Fail::flag("--amplitude", e));
    match a.input {
        Input::Step => Ok((amplitude(Reference::step(a.amplitude))?, 0.2)),
        Input::Sine => {
            amplitude(Reference::sine(a.amplitude, hz_to_rad_s(1.0)))?;
            let f = a
                .freq_hz
                .ok_or_else(|| Fail::input("--input sine needs --freq-hz F"))?;
            let r = Reference::sine(a.amplitude, hz_to_rad_s(f))
                .map_err(|e| Fail::flag("--freq-hz", e))?;
            Ok((r, 10.0 / f))
        }
    }
}

pub fn run(a: SimulateArgs) -> Result<SimulateOutput, Fail> {
    let (reference, default_t) = reference(&a)?;
    let mut opts = SimOptions::new(reference, a.t_end.unwrap_or(default_t), a.reset_law);
    opts.samples = a.samples;
    opts.validate().map_err(attribute)?;
    let built = a.design.load()?.build()?;
    let res = if a.open_loop {
        let el = built
            .element
            .as_ref()
            .ok_or_else(|| Fail::input("--open-loop needs a design with a reset element"))?;
        simulate_open_loop(el, &opts)?
    } else {
        simulate_closed_loop(&built, &opts)?
    };
    if let Some(msg) = &res.stopped {
        eprintln!("resetlab: {msg}");
    }
    let step = (a.input == Input::Step).then(|| res.step_metrics());
    Ok(SimulateOutput {
        signals: res.signals,
        reset_law: res.law,
        stopped: res.stopped,
        steady_state: res.steady_state,
        two_reset_valid: res.two_reset_valid,
        two_reset: res.two_reset,
        step,
    })
}

pub const DOC: Doc = Doc {
    example:
        "simulate --preset set1-fosre --input sine --freq-hz 2 --reset-law two-reset --samples 400",
    keys: &[
        ("t", "sample times (s), uniform"),
        ("r", "reference"),
        ("e", "error r − y (open loop: the element's input, = r)"),
        ("u", "plant input (open loop: the element's output)"),
        ("y", "plant output"),
        (
            "x_reset",
            "the element's resetting state (empty without one)",
        ),
        (
            "u_r",
            "the reset element's output C_R x_R + D_R e, with its jumps (open loop: = u; empty without an element)",
        ),
        ("resets_s", "every reset instant (s)"),
        ("reset_law", "the law used, in the CLI form"),
        (
            "stopped",
            "null, or why the run stopped early (chattering, Zeno, unstable loop, a budget)",
        ),
        (
            "steady_state",
            "exact steady-state metrics of e over whole periods; null for a step or a stopped run",
        ),
        ("steady_state.rms", "RMS of e"),
        ("steady_state.iae_per_period", "∫|e| dt over one period"),
        ("steady_state.max_abs", "max |e|"),
        ("steady_state.resets_per_period", "resets per period"),
        (
            "steady_state.periodic",
            "the state repeats from period to period (to 1e-6 of its size)",
        ),
        ("steady_state.*", "(window and period details)"),
        (
            "two_reset_valid",
            "for two-reset: e has no extra crossing between the resets; else null",
        ),
        ("two_reset", "for two-reset only: how the orbit was chosen"),
        (
            "two_reset.roots",
            "number of roots of e(t₁) = 0 found over a half period",
        ),
        ("two_reset.roots_s", "every root t₁ (s)"),
        ("two_reset.chosen_t1_s", "the root used (s)"),
        (
            "two_reset.valid",
            "e has no zero crossing strictly between the resets",
        ),
        ("two_reset.rule", "the rule that chose it"),
        ("step", "for --input step only: step-response figures"),
        ("step.overshoot_percent", "overshoot (%)"),
        ("step.rise_time_s", "10 % → 90 % (s), null if never reached"),
        (
            "step.settling_time_s",
            "last exit from ±2 % (s), null if it never settles",
        ),
        ("step.peak_control_input", "max |u|"),
    ],
};
