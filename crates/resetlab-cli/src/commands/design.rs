//! `resetlab design`: k_p, α, the DF and base-linear phase margins and the crossover.

use clap::Args;
use serde::Serialize;

use super::Doc;
use crate::args::DesignArgs;
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct DesignCmdArgs {
    #[command(flatten)]
    pub design: DesignArgs,
}

#[derive(Serialize)]
pub struct DesignOutput {
    pub kp: f64,
    /// `null` without a CgLp lead.
    pub alpha: Option<f64>,
    pub phase_margin_deg: f64,
    pub base_linear_phase_margin_deg: f64,
    pub crossover_hz: f64,
    pub kp_from_rule: bool,
}

pub fn run(a: DesignCmdArgs) -> Result<DesignOutput, Fail> {
    let built = a.design.load()?.build()?;
    let m = built.margins()?;
    Ok(DesignOutput {
        kp: m.kp,
        alpha: m.alpha,
        phase_margin_deg: m.phase_margin_deg,
        base_linear_phase_margin_deg: m.base_linear_phase_margin_deg,
        crossover_hz: m.crossover_hz,
        kp_from_rule: built.kp_from_rule,
    })
}

pub const DOC: Doc = Doc {
    example: "design --preset set1-sosre",
    keys: &[
        ("kp", "k_p (given, or from the crossover rule)"),
        (
            "alpha",
            "α (given, or from the α rule); null without a CgLp lead",
        ),
        (
            "phase_margin_deg",
            "first-harmonic (DF) phase margin (degrees)",
        ),
        (
            "base_linear_phase_margin_deg",
            "phase margin of the base-linear loop (degrees)",
        ),
        ("crossover_hz", "first-harmonic gain crossover (Hz)"),
        ("kp_from_rule", "whether k_p came from the rule"),
    ],
};
