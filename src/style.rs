//! How the plots look, the same in every view: one colour per harmonic, one line style per
//! pinned design, the ω_lb and ω_c markers, curves thinned to the plot's pixels, and a hover
//! readout that gives the curves' values at the hovered frequency.

use egui::Color32;
use egui_plot::{LineStyle, PlotUi, VLine};

/// Harmonics n = 1, 3, 5, 7 in the paper's order of colours (blue, red, yellow, purple).
const HARMONIC_COLORS: [Color32; 4] = [
    Color32::from_rgb(0, 114, 189),
    Color32::from_rgb(217, 83, 25),
    Color32::from_rgb(237, 177, 32),
    Color32::from_rgb(126, 47, 142),
];

/// Colour of harmonic `n` (odd n; n ≥ 9 grey).
pub fn harmonic_color(n: usize) -> Color32 {
    match n {
        1 => HARMONIC_COLORS[0],
        3 => HARMONIC_COLORS[1],
        5 => HARMONIC_COLORS[2],
        7 => HARMONIC_COLORS[3],
        _ => Color32::from_gray(140),
    }
}

/// Line style of design `k`: 0 the current one (solid), 1… the pinned ones.
pub fn design_style(k: usize) -> LineStyle {
    match k {
        0 => LineStyle::Solid,
        1 => LineStyle::dashed_loose(),
        2 => LineStyle::dotted_dense(),
        _ => LineStyle::dashed_dense(),
    }
}

/// Colours of the curves that are not harmonics.
pub const LINEAR_COLOR: Color32 = Color32::from_rgb(119, 172, 48);
pub const PID_COLOR: Color32 = Color32::from_gray(110);
pub const PSEUDO_COLOR: Color32 = Color32::from_rgb(20, 20, 20);
pub const SIM_COLOR: Color32 = Color32::from_rgb(200, 30, 30);
pub const PAPER_COLOR: Color32 = Color32::from_rgb(0, 150, 150);
pub const RESET_COLOR: Color32 = Color32::RED;
pub const BAND_COLOR: Color32 = Color32::from_rgba_premultiplied(120, 60, 0, 40);

/// Where the teaching strip leaves the plot line width of this frame (presentation: thick lines).
const LINE_WIDTH_ID: &str = "plot-line-width";

/// Publish the plot line width for this frame (the teaching strip does, once per frame).
pub fn set_line_width(ctx: &egui::Context, width: f32) {
    ctx.data_mut(|d| d.insert_temp(egui::Id::unique(LINE_WIDTH_ID), width));
}

/// The plot line width every view uses: 1.5 px, or thicker for a projector.
pub fn line_width(ctx: &egui::Context) -> f32 {
    ctx.data(|d| d.get_temp::<f32>(egui::Id::unique(LINE_WIDTH_ID)))
        .unwrap_or(1.5)
}

/// Mark ω_lb (dashed) and ω_c (dotted) on a log₁₀-frequency plot.
pub fn freq_markers(p: &mut PlotUi<'_>, w_lb_hz: &[f64], w_c_hz: Option<f64>) {
    for f in w_lb_hz.iter().filter(|f| f.is_finite() && **f > 0.0) {
        p.vline(
            VLine::new(format!("ω_lb = {f:.3} Hz"), f.log10())
                .color(Color32::from_gray(90))
                .style(LineStyle::dashed_loose()),
        );
    }
    if let Some(f) = w_c_hz.filter(|f| f.is_finite() && *f > 0.0) {
        p.vline(
            VLine::new(format!("ω_c = {f:.1} Hz"), f.log10())
                .color(Color32::from_gray(90))
                .style(LineStyle::dotted_loose()),
        );
    }
}

/// At most `columns` × 2 points of (x, y): per column of equal x width the first, the smallest
/// and the largest and the last point keep their order, so peaks and resets survive the thinning.
/// Shorter curves are returned whole. Non-finite values are dropped.
pub fn thin(x: &[f64], y: &[f64], columns: usize) -> Vec<[f64; 2]> {
    let n = x.len().min(y.len());
    let finite = |i: &usize| x[*i].is_finite() && y[*i].is_finite();
    if n <= 2 * columns.max(1) {
        return (0..n).filter(finite).map(|i| [x[i], y[i]]).collect();
    }
    let (x0, x1) = (x[0], x[n - 1]);
    let width = (x1 - x0) / columns as f64;
    if width.is_nan() || width <= 0.0 {
        return (0..n).filter(finite).map(|i| [x[i], y[i]]).collect();
    }
    let mut out = Vec::with_capacity(2 * columns + 2);
    let mut i = 0;
    while i < n {
        let col = ((x[i] - x0) / width).floor();
        let mut lo = i;
        let mut hi = i;
        let mut j = i;
        while j < n && ((x[j] - x0) / width).floor() == col {
            if y[j] < y[lo] {
                lo = j;
            }
            if y[j] > y[hi] {
                hi = j;
            }
            j += 1;
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        for k in [i, a, b, j - 1] {
            if finite(&k) && out.last() != Some(&[x[k], y[k]]) {
                out.push([x[k], y[k]]);
            }
        }
        i = j.max(i + 1);
    }
    out
}

/// The value of a curve (log₁₀ f, y) at log₁₀ f = `x`, linearly interpolated; `None` outside.
pub fn value_at(points: &[[f64; 2]], x: f64) -> Option<f64> {
    let k = points.partition_point(|p| p[0] < x);
    if k == 0 || k >= points.len() {
        return points
            .get(k)
            .filter(|p| (p[0] - x).abs() < 1e-12)
            .map(|p| p[1]);
    }
    let (a, b) = (points[k - 1], points[k]);
    let t = (x - a[0]) / (b[0] - a[0]);
    Some(a[1] + t * (b[1] - a[1]))
}

/// A hover readout of a log-frequency plot: the hovered frequency and every curve's value
/// there (not the cursor's y). `curves`: (name, points against log₁₀ f).
pub fn freq_readout<'a>(
    curves: &'a [(String, Vec<[f64; 2]>)],
    unit: &'static str,
) -> impl Fn(&egui_plot::HoverPosition<'_>) -> Option<String> + 'a {
    move |pos| {
        let x = match pos {
            egui_plot::HoverPosition::NearDataPoint { position, .. } => position.x,
            egui_plot::HoverPosition::Elsewhere { position } => position.x,
        };
        let mut text = format!("{:.4} Hz", 10f64.powf(x));
        for (name, pts) in curves {
            if let Some(v) = value_at(pts, x) {
                text.push_str(&format!("\n{name}: {v:.2} {unit}"));
            }
        }
        Some(text)
    }
}

/// Points of a curve against log₁₀ f (positive, finite frequencies and values only).
pub fn log_points(f_hz: &[f64], y: &[f64]) -> Vec<[f64; 2]> {
    f_hz.iter()
        .zip(y)
        .filter(|(f, v)| v.is_finite() && **f > 0.0)
        .map(|(f, v)| [f.log10(), *v])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_extremes_and_the_ends() {
        // A sine of 10⁴ samples with one spike: thinned to 100 columns it keeps ±1 and the spike.
        let x: Vec<f64> = (0..10_000).map(|i| i as f64 * 1e-4).collect();
        let mut y: Vec<f64> = x
            .iter()
            .map(|t| (std::f64::consts::TAU * 3.0 * t).sin())
            .collect();
        y[5_432] = 7.0;
        let p = thin(&x, &y, 100);
        assert!(p.len() <= 400, "{}", p.len());
        let max = p.iter().map(|q| q[1]).fold(f64::MIN, f64::max);
        let min = p.iter().map(|q| q[1]).fold(f64::MAX, f64::min);
        assert_eq!(max, 7.0);
        assert!((min + 1.0).abs() < 1e-6, "{min}");
        assert_eq!(p[0], [0.0, 0.0]);
        assert_eq!(p.last().copied(), Some([x[9_999], y[9_999]]));
        assert!(p.windows(2).all(|w| w[0][0] <= w[1][0]));
    }

    #[test]
    fn the_readout_interpolates_between_points() {
        let pts = [[0.0, 0.0], [1.0, 10.0], [2.0, 0.0]];
        assert_eq!(value_at(&pts, 0.25), Some(2.5));
        assert_eq!(value_at(&pts, 1.5), Some(5.0));
        assert_eq!(value_at(&pts, 2.0), Some(0.0));
        assert_eq!(value_at(&pts, 2.5), None);
        assert_eq!(value_at(&pts, -0.5), None);
    }
}
