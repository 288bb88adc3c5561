//! The maps of `resetlab figures`: a metric over two parameters of a paper loop as a heat map
//! (SVG, cells in the core palette's sequential scale, grey where a cell has no value, a colour
//! bar beside it) with its CSV (x, y, value, reason), from the core's `map` on every core.

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use resetlab_core::map::{
    compute_parallel, Axis, Map, MapPlan, MapSpec, Metric, MetricKind, Place,
};
use resetlab_core::palette::{sequential, NO_VALUE};
use resetlab_core::presets::preset;
use resetlab_core::sim::ResetLaw;

use crate::figure_style::{rgb, value_label, Drawn, FONT};

pub struct MapFigure {
    pub file: String,
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub x_label: String,
    pub y_label: String,
    pub value_label: String,
    pub map: Map,
}

/// Cells per axis of the figures' maps.
const N: usize = 48;

/// The two maps: the DF phase margin and the pseudo-sensitivity at 10 Hz of the set-1 FOSRE
/// loop over γ × ω_rα.
pub fn map_figures() -> Result<Vec<MapFigure>, String> {
    let e = |x: resetlab_core::Error| x.to_string();
    let design = preset("set1-fosre").map_err(e)?;
    let x = Axis::new("gamma", -0.6, 0.9, N, false).map_err(e)?;
    let y = Axis::new("w_ra_hz", 0.5, 8.0, N, true).map_err(e)?;
    let law = ResetLaw::Exact;
    let cases = [
        (
            "map_pm_set1_fosre",
            "DF phase margin of set-1 FOSRE over γ × ω_rα",
            "DF phase margin (deg)",
            Metric::new(MetricKind::PhaseMarginDeg, None, 15, law).map_err(e)?,
        ),
        (
            "map_pseudo_10hz_set1_fosre",
            "pseudo-sensitivity at 10 Hz (N = 15) of set-1 FOSRE over γ × ω_rα",
            "|S_∞| at 10 Hz",
            Metric::new(
                MetricKind::PseudoSensitivity,
                Some(Place::At { hz: 10.0 }),
                15,
                law,
            )
            .map_err(e)?,
        ),
    ];
    let mut figs = Vec::new();
    for (file, title, value, metric) in cases {
        let spec = MapSpec {
            x: x.clone(),
            y: y.clone(),
            metric,
        };
        let map = compute_parallel(MapPlan::new(&design, spec).map_err(e)?);
        figs.push(MapFigure {
            file: file.into(),
            title: title.into(),
            x: x.clone(),
            y: y.clone(),
            x_label: "γ".into(),
            y_label: "ω_rα (Hz)".into(),
            value_label: value.into(),
            map,
        });
    }
    Ok(figs)
}

impl MapFigure {
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        let mut csv = format!(
            "{},{},{},reason\n",
            self.x.param, self.y.param, self.value_label
        );
        for (j, y) in self.map.ys.iter().enumerate() {
            for (i, x) in self.map.xs.iter().enumerate() {
                let (v, why) = match self.map.get(i, j) {
                    Some(Ok(v)) => (format!("{v:e}"), String::new()),
                    Some(Err(r)) => (String::new(), format!("\"{}\"", r.replace('"', "\"\""))),
                    None => (String::new(), "\"not computed\"".into()),
                };
                let _ = writeln!(csv, "{x:e},{y:e},{v},{why}");
            }
        }
        let csv_path = dir.join(format!("{}.csv", self.file));
        std::fs::write(&csv_path, csv).map_err(|e| format!("{}: {e}", csv_path.display()))?;
        let svg_path = dir.join(format!("{}.svg", self.file));
        self.svg(&svg_path)
            .map_err(|e| format!("{}: {e}", svg_path.display()))
    }

    /// The value range of the cells that have one.
    fn range(&self) -> (f64, f64) {
        let vals = self
            .map
            .cells
            .iter()
            .filter_map(|c| c.as_ref()?.as_ref().ok());
        let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
        if lo.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo - 0.5, lo + 0.5)
        } else {
            (0.0, 1.0)
        }
    }

    /// The axis value at a fractional cell index (cells are drawn on 0 … n in index space, so
    /// a log axis' cells are equal squares).
    fn at(axis: &Axis, t: f64) -> f64 {
        let n = axis.n.max(2) as f64 - 1.0;
        let u = ((t - 0.5) / n).clamp(0.0, 1.0);
        if axis.log {
            axis.lo * (axis.hi / axis.lo).powf(u)
        } else {
            axis.lo + (axis.hi - axis.lo) * u
        }
    }

    fn svg(&self, path: &Path) -> Drawn {
        const CHART: (u32, u32) = (640, 560);
        const BAR: u32 = 150;
        let root = SVGBackend::new(path, (CHART.0 + BAR, CHART.1)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, ("sans-serif", 18))?;
        let (plot, strip) = root.split_horizontally(CHART.0);
        let (nx, ny) = (self.map.xs.len(), self.map.ys.len());
        let (lo, hi) = self.range();
        let mut chart = ChartBuilder::on(&plot)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)?;
        let fx = |t: &f64| value_label(&round3(Self::at(&self.x, *t)));
        let fy = |t: &f64| value_label(&round3(Self::at(&self.y, *t)));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;
        chart.draw_series(
            (0..ny)
                .flat_map(|j| (0..nx).map(move |i| (i, j)))
                .map(|(i, j)| {
                    let c = match self.map.get(i, j) {
                        Some(Ok(v)) => sequential((v - lo) / (hi - lo)),
                        _ => NO_VALUE,
                    };
                    let (x, y) = (i as f64, j as f64);
                    Rectangle::new([(x, y), (x + 1.0, y + 1.0)], rgb(c).filled())
                }),
        )?;
        // The colour bar: hi at the top, lo at the bottom, the grey of a cell without a value.
        let (top, bottom, x0, x1) = (40, CHART.1 as i32 - 90, 16, 40);
        let steps = 100;
        for k in 0..steps {
            let t = 1.0 - k as f64 / steps as f64;
            let y0 = top + (bottom - top) * k / steps;
            let y1 = top + (bottom - top) * (k + 1) / steps;
            strip.draw(&Rectangle::new(
                [(x0, y0), (x1, y1 + 1)],
                rgb(sequential(t)).filled(),
            ))?;
        }
        let font = FONT
            .into_text_style(&strip)
            .pos(Pos::new(HPos::Left, VPos::Center));
        for (y, v) in [
            (top, hi),
            ((top + bottom) / 2, (lo + hi) / 2.0),
            (bottom, lo),
        ] {
            strip.draw(&Text::new(
                value_label(&round3(v)),
                (x1 + 6, y),
                font.clone(),
            ))?;
        }
        strip.draw(&Text::new(
            self.value_label.clone(),
            (x0, top - 20),
            font.clone(),
        ))?;
        let ny_ = bottom + 30;
        strip.draw(&Rectangle::new(
            [(x0, ny_ - 8), (x1, ny_ + 8)],
            rgb(NO_VALUE).filled(),
        ))?;
        strip.draw(&Text::new("no value".to_string(), (x1 + 6, ny_), font))?;
        root.present()?;
        Ok(())
    }
}

/// Three significant digits for a tick.
fn round3(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let p = 10f64.powi(2 - v.abs().log10().floor() as i32);
    (v * p).round() / p
}
