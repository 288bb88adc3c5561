//! `resetlab design`: k_p, α, the DF and base-linear phase margins and the crossover.

use clap::Args;
use serde::Serialize;

use super::Doc;
use crate::args::DesignArgs;
use crate::fail::Fail;
use crate::variations::{run_varied, Varied};
use resetlab_core::design::Design;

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

/// The worst variation of the plant: the smallest DF phase margin.
#[derive(Serialize)]
pub struct WorstMargin {
    pub name: String,
    pub phase_margin_deg: f64,
    pub base_linear_phase_margin_deg: f64,
}

pub fn run(a: DesignCmdArgs) -> Result<Varied<DesignOutput, WorstMargin>, Fail> {
    run_varied(&a.design, run_one, |vs| {
        let by = |f: fn(&DesignOutput) -> f64| {
            vs.iter()
                .map(|v| f(&v.output))
                .fold(f64::INFINITY, f64::min)
        };
        let worst = vs.iter().min_by(|x, y| {
            x.output
                .phase_margin_deg
                .total_cmp(&y.output.phase_margin_deg)
        })?;
        Some(WorstMargin {
            name: worst.name.clone(),
            phase_margin_deg: by(|o| o.phase_margin_deg),
            base_linear_phase_margin_deg: by(|o| o.base_linear_phase_margin_deg),
        })
    })
}

fn run_one(design: Design) -> Result<DesignOutput, Fail> {
    let built = design.build()?;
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
        (
            "variations.*",
            "with several `--plant-frf` variations: `[{\"name\": …, …the keys above…}]`, one per variation",
        ),
        ("worst.*", "the smallest margins over the variations and the variation of the smallest DF margin (`name`)"),
    ],
};
