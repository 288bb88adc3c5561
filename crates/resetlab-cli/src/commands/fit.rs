//! `resetlab fit`: a rational model of measured FRF data (vector fitting; docs/conventions.md,
//! "A model from data"), as plant factors a design can carry, with its error over frequency.
//! What a fit cannot promise: anything outside the data's band; a delay is approximated by
//! poles and zeros (non-minimum-phase zeros appear); unstable poles are flipped to stable ones.

use clap::Args;
use serde::Serialize;

use resetlab_core::catalogue::FactorSpec;
use resetlab_core::design::Block;
use resetlab_core::fit::{fit_frf, FitOptions};

use super::Doc;
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct FitArgs {
    /// The FRF file (the `--plant-frf` format); its first FRF column group is fitted.
    #[arg(long, value_name = "FILE")]
    pub frf: String,
    /// The number of poles N (1 … 40).
    #[arg(long, value_name = "N")]
    pub order: usize,
    /// A strictly proper model (no direct term).
    #[arg(long)]
    pub strictly_proper: bool,
}

#[derive(Serialize)]
pub struct FitOutput {
    /// The plant block: one state-space factor (modal real form), for a design's `loop.plant`.
    pub design_plant: Block,
    pub max_error_db: f64,
    pub max_error_deg: f64,
    pub freq_hz: Vec<f64>,
    pub error_db: Vec<f64>,
    pub error_deg: Vec<f64>,
    pub poles_hz: Vec<[f64; 2]>,
    pub iterations: usize,
}

pub fn run(a: FitArgs) -> Result<FitOutput, Fail> {
    let flag = format!("--frf {}", a.frf);
    let data = crate::variations::plant_frfs(std::slice::from_ref(&a.frf))?;
    let first = data
        .into_iter()
        .next()
        .ok_or_else(|| Fail::flag(&flag, "no FRF in the file"))?;
    let mut opts = FitOptions::new(a.order);
    opts.proper = !a.strictly_proper;
    let fit = fit_frf(&first, &opts).map_err(|e| Fail::flag("--order", e))?;
    let ss = fit.state_space()?;
    let rows = (0..ss.a.nrows())
        .map(|i| ss.a.row(i).iter().copied().collect())
        .collect();
    let hz =
        |z: resetlab_core::Complex64| [z.re / std::f64::consts::TAU, z.im / std::f64::consts::TAU];
    Ok(FitOutput {
        design_plant: Block::of(FactorSpec::Ss {
            a: rows,
            b: ss.b.iter().copied().collect(),
            c: ss.c.iter().copied().collect(),
            d: ss.d,
        }),
        max_error_db: fit.max_error_db,
        max_error_deg: fit.max_error_deg,
        poles_hz: fit.poles.iter().map(|&p| hz(p)).collect(),
        freq_hz: fit.freq_hz,
        error_db: fit.error_db,
        error_deg: fit.error_deg,
        iterations: fit.iterations,
    })
}

pub const DOC: Doc = Doc {
    example: "fit --frf crates/resetlab-core/tests/data/frf/stage_pos_a.csv --order 8",
    keys: &[
        ("design_plant", "the fitted plant as a block"),
        (
            "design_plant.*",
            "the fitted plant as a block (`{\"factors\": [{\"kind\": \"ss\", …}]}`) for a design's `loop.plant`",
        ),
        ("max_error_db", "the largest |20 log₁₀(|G_fit|/|G_data|)| over the data (dB)"),
        ("max_error_deg", "the largest |∠(G_fit/G_data)| over the data (degrees)"),
        ("freq_hz", "the data's frequencies (Hz)"),
        ("error_db", "the magnitude error at each (dB)"),
        ("error_deg", "the phase error at each (degrees)"),
        ("poles_hz", "the model's poles, [re, im] in Hz"),
        ("iterations", "the pole relocations done"),
    ],
};
