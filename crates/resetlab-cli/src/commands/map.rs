//! `resetlab map`: one scalar result of the design over two of its parameters, every cell the
//! design with both set and the result of the single-design command (`design`, `psi`,
//! `closed-loop`, `check`) for it, computed on every core. JSON (rows along y, `null` where a
//! cell has no value, its reason in `failed`) or, with `--csv`, one line per cell.

use std::fmt::Write as _;

use clap::Args;
use serde::Serialize;

use resetlab_core::map::{compute_parallel, Axis, MapPlan, MapSpec, Metric, MetricKind, Place};
use resetlab_core::sim::ResetLaw;

use super::Doc;
use crate::args::{parse_reset_law, DesignArgs};
use crate::fail::Fail;

fn parse_axis(s: &str) -> Result<Axis, String> {
    Axis::parse(s).map_err(|e| e.to_string())
}

/// `LO..HI` in Hz.
fn parse_band(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("'{s}' is not a band: write LO..HI (Hz)");
    let (lo, hi) = s.split_once("..").ok_or_else(bad)?;
    let num = |t: &str| t.trim().parse::<f64>().map_err(|_| bad());
    Ok((num(lo)?, num(hi)?))
}

#[derive(Args, Debug, Clone)]
pub struct MapArgs {
    #[command(flatten)]
    pub design: DesignArgs,
    /// The x axis: a parameter (see docs/conventions.md, "Maps of the tuning landscape"; a general loop's block factor as BLOCK.INDEX.PARAM, e.g. c_s.0.w_z_hz) over LO … HI in N values, equally spaced or, with :log, in equal ratios.
    #[arg(long, value_name = "NAME:LO..HI:N[:log]", value_parser = parse_axis, allow_hyphen_values = true)]
    pub x: Axis,
    /// The y axis, as --x.
    #[arg(long, value_name = "NAME:LO..HI:N[:log]", value_parser = parse_axis, allow_hyphen_values = true)]
    pub y: Axis,
    /// The result mapped: phase_margin_deg | base_linear_phase_margin_deg | crossover_hz | w_lb_hz | psi_deg | df_sensitivity_abs | pseudo_sensitivity | sigma2_percent | predicted_crossings_per_period | h_beta | theta_n | simulated_rms (slow: a simulation per cell).
    #[arg(long, value_name = "NAME")]
    pub metric: String,
    /// The frequency (Hz) a metric of frequency is read at.
    #[arg(
        long = "at-hz",
        value_name = "HZ",
        allow_hyphen_values = true,
        conflicts_with = "band_hz"
    )]
    pub at_hz: Option<f64>,
    /// Instead of --at-hz: the peak over POINTS log-spaced frequencies LO … HI (Hz).
    #[arg(long = "band-hz", value_name = "LO..HI", value_parser = parse_band, allow_hyphen_values = true)]
    pub band_hz: Option<(f64, f64)>,
    /// With --band-hz: the number of frequencies.
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub points: usize,
    /// Highest harmonic N of the closed-loop prediction (as closed-loop --max-harmonic).
    #[arg(long = "max-harmonic", value_name = "N", default_value_t = 15)]
    pub max_harmonic: usize,
    /// The reset law of simulated_rms: exact | dwell:SECONDS | sampled:HZ | two-reset.
    #[arg(long = "reset-law", value_name = "LAW", value_parser = parse_reset_law, default_value = "exact")]
    pub reset_law: ResetLaw,
    /// Print CSV (x,y,value,reason; one line per cell, rows along y) instead of JSON.
    #[arg(long)]
    pub csv: bool,
}

#[derive(Serialize)]
pub struct AxisOut {
    pub name: String,
    pub log: bool,
    pub values: Vec<f64>,
}

#[derive(Serialize)]
pub struct FailedCell {
    pub i: usize,
    pub j: usize,
    pub reason: String,
}

#[derive(Serialize)]
pub struct MapOutput {
    pub x: AxisOut,
    pub y: AxisOut,
    pub metric: String,
    pub unit: String,
    pub at_hz: Option<f64>,
    pub band_hz: Option<[f64; 2]>,
    pub points: Option<usize>,
    pub values: Vec<Vec<Option<f64>>>,
    pub failed: Vec<FailedCell>,
}

pub fn run(a: MapArgs) -> Result<MapOutput, Fail> {
    let design = a.design.load()?;
    let kind = MetricKind::from_name(&a.metric).map_err(|e| Fail::flag("--metric", e))?;
    let place = match (a.at_hz, a.band_hz) {
        (Some(hz), _) => Some(Place::At { hz }),
        (None, Some((lo_hz, hi_hz))) => Some(Place::Peak {
            lo_hz,
            hi_hz,
            points: a.points,
        }),
        (None, None) => None,
    };
    let metric = Metric::new(kind, place, a.max_harmonic, a.reset_law)
        .map_err(|e| Fail::flag("--metric", e))?;
    let spec = MapSpec {
        x: a.x.clone(),
        y: a.y.clone(),
        metric,
    };
    let plan = MapPlan::new(&design, spec)?;
    let map = compute_parallel(plan);
    let nx = map.xs.len();
    let mut failed = Vec::new();
    let values = (0..map.ys.len())
        .map(|j| {
            (0..nx)
                .map(|i| match map.get(i, j) {
                    Some(Ok(v)) => Some(*v),
                    Some(Err(why)) => {
                        failed.push(FailedCell {
                            i,
                            j,
                            reason: why.clone(),
                        });
                        None
                    }
                    None => None,
                })
                .collect()
        })
        .collect();
    Ok(MapOutput {
        x: AxisOut {
            name: a.x.param.clone(),
            log: a.x.log,
            values: map.xs,
        },
        y: AxisOut {
            name: a.y.param.clone(),
            log: a.y.log,
            values: map.ys,
        },
        metric: kind.name().into(),
        unit: kind.unit().into(),
        at_hz: a.at_hz,
        band_hz: a.band_hz.filter(|_| a.at_hz.is_none()).map(|(l, h)| [l, h]),
        points: a.band_hz.filter(|_| a.at_hz.is_none()).map(|_| a.points),
        values,
        failed,
    })
}

/// The map as CSV: a header naming the axes and the metric, then x,y,value,reason per cell
/// (value empty where the cell failed; the reason quoted).
pub fn csv(out: &MapOutput) -> String {
    let mut s = format!("{},{},{},reason\n", out.x.name, out.y.name, out.metric);
    let why = |i: usize, j: usize| {
        out.failed
            .iter()
            .find(|f| f.i == i && f.j == j)
            .map(|f| format!("\"{}\"", f.reason.replace('"', "\"\"")))
            .unwrap_or_default()
    };
    for (j, row) in out.values.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            let v = v.map(|v| format!("{v:e}")).unwrap_or_default();
            let _ = writeln!(
                s,
                "{:e},{:e},{v},{}",
                out.x.values[i],
                out.y.values[j],
                why(i, j)
            );
        }
    }
    s
}

pub const DOC: Doc = Doc {
    example: "map --preset set1-fosre --x gamma:-0.4..0.6:3 --y w_ra_hz:1..4:2:log --metric pseudo_sensitivity --at-hz 10",
    keys: &[
        ("x", "the x axis"),
        ("x.name", "its parameter"),
        ("x.log", "whether its values are in equal ratios"),
        ("x.values", "its values, i = 0 … N − 1 (lo and hi exact)"),
        ("y", "the y axis"),
        ("y.name", "its parameter"),
        ("y.log", "whether its values are in equal ratios"),
        ("y.values", "its values, j = 0 … N − 1"),
        ("metric", "the result mapped (--metric)"),
        ("unit", "its unit: deg, Hz, %, per period, verdict (1 holds, 0 not checked or not proven, −1 fails or not applicable), or empty for a ratio"),
        ("at_hz", "the frequency it is read at, or null"),
        ("band_hz", "the band whose peak it is, or null"),
        ("points", "the band's number of frequencies, or null"),
        ("values", "rows along y, each along x: values[j][i] is the cell (x.values[i], y.values[j]); null where the cell has no value (see failed)"),
        ("failed", "the cells without a value: [{\"i\", \"j\", \"reason\"}], empty when none"),
        ("failed.*", "i and j as in values, and why (the design does not build, the metric is not defined, the result is not finite …)"),
    ],
};
