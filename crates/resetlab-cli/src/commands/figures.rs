//! `resetlab figures`: regenerate every paper figure that has data, SVG plus CSV, into a folder,
//! and two maps of the set-1 FOSRE loop (DF phase margin, pseudo-sensitivity at 10 Hz).

use clap::Args;
use serde::Serialize;

use resetlab_core::sim::ResetLaw;

use super::Doc;
use crate::args::parse_reset_law;
use crate::fail::Fail;
use crate::paper_figures::all_figures;

#[derive(Args, Debug, Clone)]
pub struct FiguresArgs {
    /// Folder to write into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: String,
    /// Reset law of the closed-loop time responses: exact | dwell:SECONDS | sampled:HZ | two-reset.
    #[arg(long = "reset-law", value_name = "LAW", value_parser = parse_reset_law, default_value = "two-reset")]
    pub reset_law: ResetLaw,
}

#[derive(Serialize)]
pub struct FiguresOutput {
    pub out: String,
    pub figures: Vec<String>,
}

pub fn run(a: FiguresArgs) -> Result<FiguresOutput, Fail> {
    let dir = std::path::Path::new(&a.out);
    let at_out = |e: &dyn std::fmt::Display| Fail::flag(&format!("--out {}", a.out), e);
    std::fs::create_dir_all(dir).map_err(|e| at_out(&e))?;
    let figs = all_figures(a.reset_law).map_err(Fail::Input)?;
    let mut files = Vec::new();
    for f in &figs {
        f.write(dir).map_err(|e| at_out(&e))?;
        files.push(format!("{}.svg", f.file));
    }
    for f in crate::closed_loop_figure::closed_loop_figures(a.reset_law).map_err(Fail::Input)? {
        f.write(dir).map_err(|e| at_out(&e))?;
        files.push(format!("{}.svg", f.file));
    }
    for f in crate::map_figure::map_figures().map_err(Fail::Input)? {
        f.write(dir).map_err(|e| at_out(&e))?;
        files.push(format!("{}.svg", f.file));
    }
    Ok(FiguresOutput {
        out: a.out,
        figures: files,
    })
}

pub const DOC: Doc = Doc {
    example: "figures --out figures",
    keys: &[
        ("out", "the folder written"),
        (
            "figures",
            "the SVG files written (each with a CSV of the same name beside it)",
        ),
    ],
};
