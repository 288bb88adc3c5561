//! `resetlab table`: the paper's RMS/IAE table (set 1: tab:rms_iae_2, set 2: tab:rms_iae_08)
//! reproduced by exact simulation under a reset law.

use clap::{Args, ValueEnum};
use serde::Serialize;

use resetlab_core::paper::{reproduce_table, TableRow};
use resetlab_core::sim::ResetLaw;

use super::Doc;
use crate::args::parse_reset_law;
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct TableArgs {
    /// Which table.
    #[arg(long, value_enum)]
    pub set: TableSet,
    /// Reset law: exact | dwell:SECONDS | sampled:HZ | two-reset.
    #[arg(long = "reset-law", value_name = "LAW", value_parser = parse_reset_law, default_value = "two-reset")]
    pub reset_law: ResetLaw,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum TableSet {
    /// Set 1 (tab:rms_iae_2).
    #[value(name = "1")]
    One,
    /// Set 2 (tab:rms_iae_08).
    #[value(name = "2")]
    Two,
}

/// A reproduced row with its deviation from the printed value.
#[derive(Serialize)]
pub struct RowOut {
    #[serde(flatten)]
    pub row: TableRow,
    /// rms / paper_rms − 1.
    pub rms_deviation: f64,
    /// iae / paper_iae − 1.
    pub iae_deviation: f64,
}

#[derive(Serialize)]
pub struct TableOutput {
    pub set: u8,
    pub reset_law: String,
    pub rows: Vec<RowOut>,
    pub note: &'static str,
}

const NOTE: &str = "IAE over the windows 2, 2, 1.5, 0.5 s (0.5, 0.8, 2, 4 Hz) fitted to the paper's PID row; the paper's PID RMS is about 1.15x below the exact linear value (docs/conventions.md)";

pub fn run(a: TableArgs) -> Result<TableOutput, Fail> {
    let set = match a.set {
        TableSet::One => 1,
        TableSet::Two => 2,
    };
    let rows = reproduce_table(set, a.reset_law)?
        .into_iter()
        .map(|row| RowOut {
            rms_deviation: row.rms / row.paper_rms - 1.0,
            iae_deviation: row.iae / row.paper_iae - 1.0,
            row,
        })
        .collect();
    Ok(TableOutput {
        set,
        reset_law: a.reset_law.label(),
        rows,
        note: NOTE,
    })
}

pub const DOC: Doc = Doc {
    example: "table --set 1",
    keys: &[
        ("set", "1 or 2"),
        (
            "reset_law",
            "the law asked for (a PID row is always linear)",
        ),
        ("rows", "one per controller and frequency"),
        ("rows[].controller", "PID, SOSRE CgLp or FOSRE CgLp"),
        ("rows[].preset", "the preset simulated"),
        ("rows[].freq_hz", "reference frequency (Hz)"),
        ("rows[].rms", "steady-state RMS of e"),
        ("rows[].iae", "∫|e| over the IAE window"),
        ("rows[].iae_window_s", "the window (s)"),
        ("rows[].resets_per_period", "resets per period"),
        ("rows[].paper_rms", "the paper's printed RMS"),
        ("rows[].paper_iae", "the paper's printed IAE"),
        ("rows[].reset_law", "the law used for this row"),
        (
            "rows[].valid",
            "two-reset: the orbit has no extra crossing; else null",
        ),
        ("rows[].periodic", "the steady state is periodic"),
        (
            "rows[].two_reset",
            "two-reset rows only: how the orbit was chosen, as `simulate` reports it",
        ),
        (
            "rows[].two_reset.*",
            "roots, roots_s, chosen_t1_s, valid, rule (see `simulate`)",
        ),
        ("rows[].rms_deviation", "rms / paper_rms − 1"),
        ("rows[].iae_deviation", "iae / paper_iae − 1"),
        ("note", "how the IAE windows were chosen"),
    ],
};
