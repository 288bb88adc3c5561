//! The paper's printed results (Tables tab:rms_iae_2 and tab:rms_iae_08) and their reproduction
//! by exact simulation (docs/conventions.md "Metrics").

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::presets::preset;
use crate::sim::{simulate_closed_loop, Reference, ResetLaw, SimOptions, TwoResetReport};

/// The reference frequencies of the tables (Hz).
pub const TABLE_FREQS_HZ: [f64; 4] = [0.5, 0.8, 2.0, 4.0];

/// IAE windows fitted to the paper's PID row (docs/conventions.md): 2, 2, 1.5 and 0.5 s.
pub const IAE_WINDOW_S: [f64; 4] = [2.0, 2.0, 1.5, 0.5];

/// (controller, [(rms, iae); 4]) as printed, set 1 (tab:rms_iae_2).
pub const PAPER_SET1: [(&str, [(f64, f64); 4]); 3] = [
    (
        "FOSRE CgLp",
        [
            (9.36e-6, 1.68e-5),
            (1.47e-5, 2.68e-5),
            (1.36e-5, 1.84e-5),
            (1.31e-4, 5.99e-5),
        ],
    ),
    (
        "SOSRE CgLp",
        [
            (1.62e-5, 2.22e-5),
            (3.64e-5, 4.30e-5),
            (1.53e-5, 2.07e-5),
            (4.76e-4, 1.44e-4),
        ],
    ),
    (
        "PID",
        [
            (2.51e-5, 4.52e-5),
            (3.96e-5, 7.21e-5),
            (3.66e-5, 4.94e-5),
            (3.21e-4, 1.44e-4),
        ],
    ),
];

/// Set 2 (tab:rms_iae_08).
pub const PAPER_SET2: [(&str, [(f64, f64); 4]); 3] = [
    (
        "FOSRE CgLp",
        [
            (9.37e-6, 1.68e-5),
            (1.47e-5, 2.68e-5),
            (1.60e-5, 2.11e-5),
            (3.95e-4, 1.15e-4),
        ],
    ),
    (
        "SOSRE CgLp",
        [
            (1.47e-4, 1.63e-4),
            (1.64e-5, 2.99e-5),
            (9.34e-5, 6.13e-5),
            (8.72e-4, 2.28e-4),
        ],
    ),
    (
        "PID",
        [
            (2.51e-5, 4.52e-5),
            (3.96e-5, 7.21e-5),
            (3.65e-5, 4.94e-5),
            (3.21e-4, 1.44e-4),
        ],
    ),
];

/// One row of a reproduced table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableRow {
    pub controller: String,
    pub preset: String,
    pub freq_hz: f64,
    pub rms: f64,
    /// ∫|e| over the window of [`IAE_WINDOW_S`] at steady state (iae_per_period × window / period).
    pub iae: f64,
    pub iae_window_s: f64,
    pub resets_per_period: f64,
    pub paper_rms: f64,
    pub paper_iae: f64,
    /// The law actually used (a PID has no reset: it is always simulated as the linear loop).
    pub reset_law: String,
    /// For `two-reset`: e has no extra crossing between the resets.
    pub valid: Option<bool>,
    pub periodic: bool,
    /// For `two-reset`: the roots found, the one chosen and by which rule (the orbit `simulate`
    /// reports for the same law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub two_reset: Option<TwoResetReport>,
}

/// Rows of each reproduced table: three controllers × [`TABLE_FREQS_HZ`], controller-major.
pub const TABLE_ROWS: usize = 12;

/// Reproduce Table tab:rms_iae_2 (set 1) or tab:rms_iae_08 (set 2) under a reset law.
pub fn reproduce_table(set: u8, law: ResetLaw) -> Result<Vec<TableRow>> {
    table_source(set)?;
    all_rows(set, law).into_iter().collect()
}

/// The browser has no threads: there the rows run in turn.
#[cfg(target_arch = "wasm32")]
fn all_rows(set: u8, law: ResetLaw) -> Vec<Result<TableRow>> {
    (0..TABLE_ROWS)
        .map(|i| reproduce_row(set, i, law))
        .collect()
}

/// Every row is independent: natively they run on scoped threads (the table is a batch job).
#[cfg(not(target_arch = "wasm32"))]
#[allow(clippy::disallowed_methods)]
fn all_rows(set: u8, law: ResetLaw) -> Vec<Result<TableRow>> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..TABLE_ROWS)
            .map(|i| scope.spawn(move || reproduce_row(set, i, law)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(Error::Infeasible("a table row panicked".into())))
            })
            .collect()
    })
}

/// Row `index` (< [`TABLE_ROWS`], controller-major) of a table: one simulation, so that a caller
/// can spread a table over frames or threads.
pub fn reproduce_row(set: u8, index: usize, law: ResetLaw) -> Result<TableRow> {
    let (paper, prefix) = table_source(set)?;
    let k = index % TABLE_FREQS_HZ.len();
    let (controller, values) = paper
        .get(index / TABLE_FREQS_HZ.len())
        .ok_or(Error::Parameter {
            name: "table row".into(),
            requirement: "must be below 12",
            value: index as f64,
        })?;
    let kind = match *controller {
        "FOSRE CgLp" => "fosre",
        "SOSRE CgLp" => "sosre",
        _ => "pid",
    };
    row(controller, &format!("{prefix}-{kind}"), k, values[k], law)
}

/// A printed table: (controller, [(rms, iae); 4]) per row.
type PrintedTable = [(&'static str, [(f64, f64); 4]); 3];

/// The printed table of a set and the preset prefix of its controllers.
fn table_source(set: u8) -> Result<(&'static PrintedTable, &'static str)> {
    match set {
        1 => Ok((&PAPER_SET1, "set1")),
        2 => Ok((&PAPER_SET2, "set2")),
        _ => Err(Error::Parameter {
            name: "table set".into(),
            requirement: "must be 1 or 2",
            value: f64::from(set),
        }),
    }
}

fn row(
    controller: &str,
    name: &str,
    k: usize,
    paper_values: (f64, f64),
    law: ResetLaw,
) -> Result<TableRow> {
    let built = preset(name)?.build()?;
    let f = TABLE_FREQS_HZ[k];
    let w = crate::units::hz_to_rad_s(f);
    let row_law = if built.element.is_none() {
        ResetLaw::Exact
    } else {
        law
    };
    // Long enough for the transient of the exact law to die out; two-reset needs one period.
    let periods = match row_law {
        ResetLaw::TwoReset => 2.0,
        _ => (8.0f64).max(4.0 * f),
    };
    let mut opts = SimOptions::new(Reference::sine(1.0, w)?, periods / f, row_law);
    opts.samples = (periods as usize) * 2000;
    let r = simulate_closed_loop(&built, &opts)?;
    let ss = r.steady_state.ok_or_else(|| {
        Error::Infeasible(format!(
            "{controller} at {f} Hz has no steady state: {}",
            r.stopped.as_ref().map_or_else(
                || "the run ended before a whole period".to_string(),
                ToString::to_string
            )
        ))
    })?;
    Ok(TableRow {
        controller: controller.to_string(),
        preset: name.to_string(),
        freq_hz: f,
        rms: ss.rms,
        iae: ss.iae_per_period * IAE_WINDOW_S[k] * f,
        iae_window_s: IAE_WINDOW_S[k],
        resets_per_period: ss.resets_per_period,
        paper_rms: paper_values.0,
        paper_iae: paper_values.1,
        reset_law: row_law.label(),
        valid: r.two_reset_valid,
        periodic: ss.periodic,
        two_reset: r.two_reset,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pid_rows_are_the_analytic_sensitivity() {
        let rows = reproduce_table(1, ResetLaw::TwoReset).unwrap();
        let pid = preset("set1-pid").unwrap().build().unwrap();
        let s = pid.closed_loop().unwrap().reference_to_error();
        for r in rows.iter().filter(|r| r.controller == "PID") {
            let expect = s.freq_response(crate::units::hz_to_rad_s(r.freq_hz)).norm() / 2f64.sqrt();
            assert!((r.rms / expect - 1.0).abs() < 1e-9, "{r:?}");
            // docs/conventions.md: the paper's PID RMS is ≈ 1.15× smaller than the exact linear result.
            let ratio = r.rms / r.paper_rms;
            assert!(
                (1.05..1.25).contains(&ratio),
                "PID {} Hz ratio {ratio}",
                r.freq_hz
            );
        }
    }

    #[test]
    fn sosre_set1_at_two_hz_matches_the_paper() {
        // At its ω_lb the SOSRE loop is linear in steady state: the one row where every law agrees.
        let rows = reproduce_table(1, ResetLaw::TwoReset).unwrap();
        let r = rows
            .iter()
            .find(|r| r.controller == "SOSRE CgLp" && r.freq_hz == 2.0)
            .unwrap();
        assert_eq!(r.valid, Some(true));
        assert!((r.rms / r.paper_rms - 1.0).abs() < 0.05, "{r:?}");
        assert_eq!(r.resets_per_period, 2.0);
        assert!(reproduce_table(3, ResetLaw::Exact).is_err());
    }
}
