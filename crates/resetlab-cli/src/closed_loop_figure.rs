//! The closed-loop figure of `resetlab figures` (beyond the paper): for each of the four table
//! loops, the predicted |S₁| (describing-function sensitivity), |S_∞| (pseudo-sensitivity) and
//! |S₃|, the base-linear sensitivity, the bands where the prediction is not self-consistent
//! (more than two predicted crossings of the reset input per period) with the usual 15 harmonics
//! and with 999 (|S_∞| too: the fast transients after the resets live in high harmonics, and
//! 15 hide them below the loop's bandwidth — see docs/closed-loop.md), and the exact simulated
//! steady state at 20 frequencies (max|e| and RMS·√2, which equal |S| for a sinusoidal e) under
//! the literal law and under the figures' law, with the paper's table RMS·√2. SVG plus CSV
//! (long format: series, frequency, value; every value finite). The numbers come from the core;
//! the colours are the app's Closed-loop view's (`figure_style`): |S_n| in harmonic n's colour,
//! |S_∞| black, the base-linear loop green and dashed, the simulation red, the paper teal.

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;

use resetlab_core::design::BuiltDesign;
use resetlab_core::hosisf::{HosisfResponse, SimulatedOptions, SimulatedResponse};
use resetlab_core::palette::{self, Dash};
use resetlab_core::paper::{PAPER_SET1, PAPER_SET2, TABLE_FREQS_HZ};
use resetlab_core::presets::preset;
use resetlab_core::sim::ResetLaw;
use resetlab_core::units::{db, hz_list_to_rad_s, log_space};

use crate::figure_style::{
    decade_label, legend, legend_width, log_ticks, marker, rgb, styled_line, value_label, Drawn,
    Marker, Sample, FONT, INK,
};

/// The four table loops of the figure.
pub const LOOPS: [&str; 4] = ["set1-sosre", "set1-fosre", "set2-sosre", "set2-fosre"];
/// Prediction grid (Hz) and points.
const PRED_HZ: (f64, f64, usize) = (0.1, 1000.0, 400);
/// The usual highest harmonic, and the one that resolves the post-reset transients.
const ORDERS: [usize; 2] = [15, 999];
/// Grid points for N = 999 (the maximum and the crossings cost O(N^2.5) per frequency: 40 points
/// per decade keep the figure to seconds).
const FULL_POINTS: usize = 160;
/// Simulated frequencies (Hz) and points.
const SIM_HZ: (f64, f64, usize) = (0.2, 500.0, 20);

/// A curve, a set of markers or the bands of one figure.
enum Layer {
    Line(String, RGBColor, Dash, Vec<(f64, f64)>),
    Points(String, Marker, RGBColor, Vec<(f64, f64)>),
}

/// One closed-loop figure.
pub struct ClosedLoopFigure {
    pub file: String,
    title: String,
    layers: Vec<Layer>,
    /// Per highest harmonic N of [`ORDERS`]: the frequency intervals (Hz) where the prediction
    /// has more than two crossings per period, and (frequency, crossings) on the grid.
    bands: Vec<(usize, Vec<(f64, f64)>)>,
    crossings: Vec<(usize, Vec<(f64, usize)>)>,
}

/// The second law's simulated points (the app simulates one law: this colour is the figure's).
const ORANGE: RGBColor = RGBColor(255, 127, 14);
/// The base-linear loop, as the app draws it: loose dashes.
const BASE_LINEAR_DASH: Dash = Dash::Dashed { length: 10.0 };
/// |S_∞| with 999 harmonics beside the usual 15: dense dashes.
const FULL_DASH: Dash = Dash::Dashed { length: 5.0 };
/// Band shades for N = 15 and N = 999: opaque and light, drawn first, so every viewer shows them
/// the same.
const SHADES: [RGBColor; 2] = [RGBColor(246, 200, 200), RGBColor(253, 236, 214)];

/// Intervals of `f` where `bad` holds, from midpoint to midpoint of the grid.
fn bands(f: &[f64], bad: &[bool]) -> Vec<(f64, f64)> {
    let mid = |i: usize| (f[i] * f[i + 1]).sqrt();
    let mut out = Vec::new();
    let mut start = None;
    for (i, &flagged) in bad.iter().enumerate().take(f.len()) {
        match (flagged, start) {
            (true, None) => start = Some(if i == 0 { f[0] } else { mid(i - 1) }),
            (false, Some(s)) => {
                out.push((s, mid(i - 1)));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, f[f.len() - 1]));
    }
    out
}

fn db_points(f: &[f64], v: impl Iterator<Item = Option<f64>>) -> Vec<(f64, f64)> {
    f.iter()
        .zip(v)
        .filter_map(|(&x, y)| y.map(|y| (x, db(y))))
        .collect()
}

/// The simulated layers of one law: max|e| and RMS·√2 where the run settled, and the stopped
/// frequencies drawn at the predicted |S_∞|.
fn simulated_layers(
    law: &str,
    f: &[f64],
    sim: &SimulatedResponse,
    at_pseudo: &[f64],
    filled: Marker,
    color: RGBColor,
) -> Vec<Layer> {
    let steady = |g: fn(&resetlab_core::sim::SteadyState) -> f64| {
        db_points(f, sim.points.iter().map(|p| p.steady.as_ref().map(g)))
    };
    let stopped: Vec<(f64, f64)> = f
        .iter()
        .zip(&sim.points)
        .zip(at_pseudo)
        .filter(|((_, p), _)| p.stopped.is_some())
        .map(|((&x, _), &y)| (x, db(y)))
        .collect();
    let mut out = vec![
        Layer::Points(
            format!("simulated max|e| ({law})"),
            filled,
            color,
            steady(|s| s.max_abs),
        ),
        Layer::Points(
            format!("simulated RMS·√2 ({law})"),
            Marker::Hollow,
            color,
            steady(|s| s.rms * std::f64::consts::SQRT_2),
        ),
    ];
    if !stopped.is_empty() {
        out.push(Layer::Points(
            format!("stopped, no steady state ({law}; drawn at |S_∞|, N = 15)"),
            Marker::Cross,
            color,
            stopped,
        ));
    }
    out
}

/// The prediction at the simulated frequencies' |S_∞| (to place the stopped markers).
fn pseudo_at(b: &BuiltDesign, w: &[f64]) -> Result<Vec<f64>, String> {
    Ok(b.closed_loop_hosisf(w, 15)
        .map_err(|e| e.to_string())?
        .pseudo_sensitivity)
}

fn figure_of(name: &str, law: ResetLaw) -> Result<ClosedLoopFigure, String> {
    let e = |x: resetlab_core::Error| x.to_string();
    let b = preset(name).map_err(e)?.build().map_err(e)?;
    let f = log_space(PRED_HZ.0, PRED_HZ.1, PRED_HZ.2);
    let w = hz_list_to_rad_s(&f);
    let p: HosisfResponse = b.closed_loop_hosisf(&w, ORDERS[0]).map_err(e)?;
    let f_full = log_space(PRED_HZ.0, PRED_HZ.1, FULL_POINTS);
    let full: HosisfResponse = b
        .closed_loop_hosisf(&hz_list_to_rad_s(&f_full), ORDERS[1])
        .map_err(e)?;
    let s3 = p.harmonic(3).ok_or("no third harmonic")?;
    let mut layers = vec![
        Layer::Line(
            "|S_1| (DF sensitivity)".into(),
            rgb(palette::harmonic(1)),
            Dash::Solid,
            db_points(&f, p.df_sensitivity_abs.iter().map(|&v| Some(v))),
        ),
        Layer::Line(
            "|S_∞| (pseudo-sensitivity, N = 15)".into(),
            INK,
            Dash::Solid,
            db_points(&f, p.pseudo_sensitivity.iter().map(|&v| Some(v))),
        ),
        Layer::Line(
            "|S_∞| (N = 999)".into(),
            INK,
            FULL_DASH,
            db_points(&f_full, full.pseudo_sensitivity.iter().map(|&v| Some(v))),
        ),
        Layer::Line(
            "|S_3|".into(),
            rgb(palette::harmonic(3)),
            Dash::Solid,
            db_points(&f, s3.values.iter().map(|z| Some(z.norm()))),
        ),
        Layer::Line(
            "base-linear |1/(1+L_bl)|".into(),
            rgb(palette::LINEAR),
            BASE_LINEAR_DASH,
            db_points(&f, p.base_linear_sensitivity_abs.iter().map(|&v| Some(v))),
        ),
    ];
    let fs = log_space(SIM_HZ.0, SIM_HZ.1, SIM_HZ.2);
    let ws = hz_list_to_rad_s(&fs);
    let at = pseudo_at(&b, &ws)?;
    let mut laws = vec![ResetLaw::Exact];
    if law != ResetLaw::Exact {
        laws.push(law);
    }
    for (i, l) in laws.into_iter().enumerate() {
        let sim = b
            .closed_loop_simulated(&ws, &SimulatedOptions::new(l, 1))
            .map_err(e)?;
        let (filled, color) = if i == 0 {
            (Marker::Filled, rgb(palette::SIM))
        } else {
            (Marker::Triangle, ORANGE)
        };
        layers.extend(simulated_layers(&l.label(), &fs, &sim, &at, filled, color));
    }
    let (set, kind) = name.split_once('-').ok_or("preset name")?;
    let table = if set == "set1" {
        &PAPER_SET1
    } else {
        &PAPER_SET2
    };
    let controller = format!("{} CgLp", kind.to_uppercase());
    if let Some((_, rows)) = table.iter().find(|(c, _)| *c == controller) {
        layers.push(Layer::Points(
            "paper table RMS·√2".into(),
            Marker::Cross,
            rgb(palette::PAPER),
            TABLE_FREQS_HZ
                .iter()
                .zip(rows)
                .map(|(&x, &(rms, _))| (x, db(rms * std::f64::consts::SQRT_2)))
                .collect(),
        ));
    }
    let mut band_sets = Vec::new();
    let mut crossing_sets = Vec::new();
    for (n, (f, r)) in ORDERS.iter().zip([(&f, &p), (&f_full, &full)]) {
        let c = &r.predicted_crossings_per_period;
        let bad: Vec<bool> = c.iter().map(|&c| c > 2).collect();
        band_sets.push((*n, bands(f, &bad)));
        crossing_sets.push((*n, f.iter().copied().zip(c.iter().copied()).collect()));
    }
    Ok(ClosedLoopFigure {
        file: format!("fig_closed_loop_{}", name.replace('-', "_")),
        title: format!(
            "Closed loop, {name}: prediction (lines), simulation (points), shaded: > 2 predicted crossings/period"
        ),
        layers,
        bands: band_sets,
        crossings: crossing_sets,
    })
}

/// The closed-loop figure of every table loop; `law` is the figures' reset law (the literal law
/// is always simulated as well).
pub fn closed_loop_figures(law: ResetLaw) -> Result<Vec<ClosedLoopFigure>, String> {
    LOOPS.iter().map(|name| figure_of(name, law)).collect()
}

impl ClosedLoopFigure {
    fn series(&self) -> impl Iterator<Item = (&str, &[(f64, f64)])> {
        self.layers.iter().map(|l| match l {
            Layer::Line(n, _, _, p) | Layer::Points(n, _, _, p) => (n.as_str(), p.as_slice()),
        })
    }

    pub fn write(&self, dir: &Path) -> Result<(), String> {
        let mut csv = String::from("series,frequency (Hz),value\n");
        let quote = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
        for (name, pts) in self.series() {
            for (x, y) in pts {
                let _ = writeln!(csv, "{},{x:e},{y:e}", quote(&format!("{name} (dB)")));
            }
        }
        for (n, pts) in &self.crossings {
            let name = quote(&format!("predicted crossings per period (N = {n})"));
            for (x, c) in pts {
                let _ = writeln!(csv, "{name},{x:e},{c}");
            }
        }
        for (n, bands) in &self.bands {
            let name = quote(&format!("band > 2 crossings, N = {n} (from Hz, to Hz)"));
            for (a, b) in bands {
                let _ = writeln!(csv, "{name},{a:e},{b:e}");
            }
        }
        let csv_path = dir.join(format!("{}.csv", self.file));
        std::fs::write(&csv_path, csv).map_err(|e| format!("{}: {e}", csv_path.display()))?;
        let svg_path = dir.join(format!("{}.svg", self.file));
        self.svg(&svg_path)
            .map_err(|e| format!("{}: {e}", svg_path.display()))
    }

    fn bounds(&self) -> (f64, f64, f64, f64) {
        let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
        for (_, pts) in self.series() {
            for &(_, y) in pts {
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        // |S_3| is exactly zero at a SOSRE's ω_lb: keep the axis to where the curves matter.
        let y0 = y0.max(-160.0);
        let pad = ((y1 - y0) * 0.05).max(1.0);
        (PRED_HZ.0, PRED_HZ.1, y0 - pad, y1 + pad)
    }

    fn svg(&self, path: &Path) -> Drawn {
        const CHART: (u32, u32) = (1000, 600);
        let band_names: Vec<String> = self
            .bands
            .iter()
            .map(|(n, _)| format!("> 2 predicted crossings/period, N = {n}: not self-consistent"))
            .collect();
        let mut entries: Vec<(&str, Sample)> = band_names
            .iter()
            .zip(SHADES)
            .map(|(name, shade)| (name.as_str(), Sample::Band(shade)))
            .collect();
        entries.extend(self.layers.iter().map(|l| match l {
            Layer::Line(name, c, dash, _) => (name.as_str(), Sample::Line(*c, *dash)),
            Layer::Points(name, m, c, _) => (name.as_str(), Sample::Mark(*m, *c)),
        }));
        let side = legend_width(entries.iter().map(|e| e.0));
        let root = SVGBackend::new(path, (CHART.0 + side, CHART.1)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, ("sans-serif", 16))?;
        let (plot, strip) = root.split_horizontally(CHART.0);
        let (x0, x1, y0, y1) = self.bounds();
        let (decades, minor) = log_ticks(x0, x1);
        let x = (x0..x1)
            .log_scale()
            .with_key_points(decades)
            .with_light_points(minor);
        let mut ch = ChartBuilder::on(&plot)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x, y0..y1)?;
        ch.configure_mesh()
            .x_desc("frequency (Hz)")
            .y_desc("|e| per unit amplitude (dB)")
            .x_label_formatter(&|f| decade_label(*f))
            .y_label_formatter(&value_label)
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(200, 200, 200))
            .draw()?;
        // The wider set (N = 999) first, the N = 15 bands over it.
        for ((_, bands), shade) in self.bands.iter().zip(SHADES).rev() {
            ch.draw_series(
                bands
                    .iter()
                    .map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], shade.filled())),
            )?;
        }
        let clip = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
            pts.iter().map(|&(x, y)| (x, y.max(y0))).collect()
        };
        for layer in &self.layers {
            match layer {
                Layer::Line(_, c, dash, pts) => styled_line(&mut ch, clip(pts), *c, *dash)?,
                Layer::Points(_, m, c, pts) => {
                    let (m, c) = (*m, *c);
                    ch.draw_series(clip(pts).into_iter().map(|p| marker(m, p, c)))?;
                }
            }
        }
        legend(&strip, 12 + FONT.1 as i32, &entries)?;
        root.present()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::bands;

    #[test]
    fn bands_cover_the_flagged_runs() {
        let f = [1.0, 2.0, 4.0, 8.0, 16.0];
        assert_eq!(bands(&f, &[false; 5]), []);
        let b = bands(&f, &[false, true, true, false, true]);
        assert_eq!(b.len(), 2);
        assert!((b[0].0 - 2f64.sqrt()).abs() < 1e-12 && (b[0].1 - 32f64.sqrt()).abs() < 1e-12);
        assert_eq!(b[1], (128f64.sqrt(), 16.0));
        assert_eq!(bands(&f, &[true; 5]), [(1.0, 16.0)]);
    }
}
