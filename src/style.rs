//! How the plots look, the same in every view: one colour per harmonic, one line style per
//! pinned design, the ω_lb and ω_c markers, curves thinned to the plot's pixels, and a hover
//! readout that gives the curves' values at the hovered frequency.

use egui::Color32;
use egui_plot::{Line, LineStyle, PlotPoints, PlotUi, VLine};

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

/// A short sample of `style` in the text colour, drawn as the plots draw it (egui_plot's dash
/// length and golden-ratio gap, dots of the line's width), for a legend outside a plot.
pub fn line_sample(ui: &mut egui::Ui, style: LineStyle, width: f32) -> egui::Response {
    let (rect, response) = ui.allocate_exact_size(egui::vec2(36.0, 12.0), egui::Sense::hover());
    let color = ui.visuals().text_color();
    let (a, b) = (rect.left_center(), rect.right_center());
    let painter = ui.painter();
    match style {
        LineStyle::Solid => {
            painter.line_segment([a, b], egui::Stroke::new(width, color));
        }
        LineStyle::Dashed { length } => {
            let gap = length * (std::f32::consts::GOLDEN_RATIO - 1.0);
            let stroke = egui::Stroke::new(width, color);
            painter.extend(egui::Shape::dashed_line(&[a, b], stroke, length, gap));
        }
        LineStyle::Dotted { spacing } => {
            painter.extend(egui::Shape::dotted_line(&[a, b], color, spacing, width));
        }
    }
    response.on_hover_text(format!("{style} in the plots"))
}

/// Colours of the curves that are not harmonics.
pub const LINEAR_COLOR: Color32 = Color32::from_rgb(119, 172, 48);
pub const PID_COLOR: Color32 = Color32::from_gray(110);
/// ψ and the pseudo-sensitivity: the strongest text colour of the theme (near black on the
/// light theme, as in the paper's figures; near white on the dark one, where black would vanish).
pub fn pseudo_color(ctx: &egui::Context) -> Color32 {
    ctx.global_style().visuals.strong_text_color()
}
pub const SIM_COLOR: Color32 = Color32::from_rgb(200, 30, 30);
pub const PAPER_COLOR: Color32 = Color32::from_rgb(0, 150, 150);
pub const RESET_COLOR: Color32 = Color32::RED;
/// ψ of the realised CRONE cascade beside the exact ψ.
pub const REALISED_COLOR: Color32 = Color32::from_rgb(77, 190, 238);
pub const BAND_COLOR: Color32 = Color32::from_rgba_premultiplied(120, 60, 0, 40);

/// The central panel without its fill: the window is cleared to the panel colour (the app's
/// `clear_color`), and painting it again is a window's worth of pixels per frame that a software
/// rasteriser (headless or GPU-less browsers) pays for.
pub fn central_frame(ctx: &egui::Context) -> egui::Frame {
    egui::Frame::central_panel(&ctx.global_style()).fill(Color32::TRANSPARENT)
}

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
    // Thinner than the curves, but as thick as they get for a projector.
    let width = 0.75 * line_width(p.ctx());
    for f in w_lb_hz.iter().filter(|f| f.is_finite() && **f > 0.0) {
        p.vline(
            VLine::new(format!("ω_lb = {f:.3} Hz"), f.log10())
                .color(Color32::from_gray(90))
                .style(LineStyle::dashed_loose())
                .width(width),
        );
    }
    if let Some(f) = w_c_hz.filter(|f| f.is_finite() && *f > 0.0) {
        p.vline(
            VLine::new(format!("ω_c = {f:.1} Hz"), f.log10())
                .color(Color32::from_gray(90))
                .style(LineStyle::dotted_loose())
                .width(width),
        );
    }
}

/// At most four points per column of equal x width (`columns` of them across the curve): the
/// first, the smallest, the largest and the last point of each keep their order, so peaks and
/// resets survive the thinning. Shorter curves are returned whole. Non-finite values are dropped.
pub fn thin(x: &[f64], y: &[f64], columns: usize) -> Vec<[f64; 2]> {
    let n = x.len().min(y.len());
    if n <= 2 * columns.max(1) {
        return whole(n, |i| [x[i], y[i]]);
    }
    thin_by(n, |i| [x[i], y[i]], (x[n - 1] - x[0]) / columns as f64)
}

/// [`thin`] of (x, y) points with columns `width` wide in x (one pixel of the plot: then the
/// thinned polyline is within a pixel of the whole curve).
pub fn thin_points(points: &[[f64; 2]], width: f64) -> Vec<[f64; 2]> {
    let n = points.len();
    let span = match (points.first(), points.last()) {
        (Some(a), Some(b)) => b[0] - a[0],
        _ => 0.0,
    };
    if !(width > 0.0 && span.is_finite()) || n as f64 <= 2.0 * span / width {
        return whole(n, |i| points[i]);
    }
    thin_by(n, |i| points[i], width)
}

/// Instants marked on one horizontal line (the resets under e(t)), at most one per column of
/// `columns` across [t0, t1]: markers closer than a column overlap exactly, so the plot looks the
/// same with a fraction of the shapes (a chattering run has thousands of resets, each marker a
/// tessellated circle). Instants outside [t0, t1] or non-finite are dropped.
pub fn thin_instants(ts: &[f64], t0: f64, t1: f64, columns: usize) -> Vec<f64> {
    let width = (t1 - t0) / columns.max(1) as f64;
    let mut out = Vec::new();
    let mut last = None;
    for &t in ts {
        if !(t.is_finite() && t >= t0 && t <= t1) {
            continue;
        }
        let col = if width > 0.0 {
            ((t - t0) / width).floor() as i64
        } else {
            0
        };
        if last != Some(col) {
            out.push(t);
            last = Some(col);
        }
    }
    out
}

fn whole(n: usize, at: impl Fn(usize) -> [f64; 2]) -> Vec<[f64; 2]> {
    (0..n)
        .map(at)
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect()
}

/// The thinning itself: points `at(0..n)` in increasing x, columns `width` wide from the first.
fn thin_by(n: usize, at: impl Fn(usize) -> [f64; 2], width: f64) -> Vec<[f64; 2]> {
    if n == 0 || width.is_nan() || width <= 0.0 {
        return whole(n, at);
    }
    let x0 = at(0)[0];
    let column = |i: usize| ((at(i)[0] - x0) / width).floor();
    let finite = |p: &[f64; 2]| p[0].is_finite() && p[1].is_finite();
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        let col = column(i);
        let (mut lo, mut hi, mut j) = (i, i, i);
        while j < n && column(j) == col {
            if at(j)[1] < at(lo)[1] {
                lo = j;
            }
            if at(j)[1] > at(hi)[1] {
                hi = j;
            }
            j += 1;
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        for k in [i, a, b, j.max(i + 1) - 1] {
            let p = at(k);
            if finite(&p) && out.last() != Some(&p) {
                out.push(p);
            }
        }
        i = j.max(i + 1);
    }
    out
}

/// One curve of a frequency plot: its name, its points against log₁₀ f (all of them: the
/// readout interpolates these, the drawing thins them), colour and line style.
pub struct Curve {
    pub name: String,
    pub points: Vec<[f64; 2]>,
    pub color: Color32,
    pub style: LineStyle,
}

impl Curve {
    /// A solid curve of (f in Hz, y).
    pub fn new(name: impl Into<String>, f_hz: &[f64], y: &[f64], color: Color32) -> Self {
        Curve {
            name: name.into(),
            points: log_points(f_hz, y),
            color,
            style: LineStyle::Solid,
        }
    }

    pub fn style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// Draw `curves` thinned to the plot's pixel columns (one column = one screen point of the
/// last frame's transform) with the presentation line width.
pub fn draw(p: &mut PlotUi<'_>, curves: &[Curve]) {
    let width = line_width(p.ctx());
    let column = p.transform().dvalue_dpos()[0].abs();
    for c in curves {
        p.line(
            Line::new(
                c.name.clone(),
                PlotPoints::from(thin_points(&c.points, column)),
            )
            .color(c.color)
            .style(c.style)
            .width(width),
        );
    }
}

/// [`freq_readout`] of [`Curve`]s.
pub fn curves_readout<'a>(
    curves: &'a [Curve],
    unit: &'static str,
) -> impl Fn(&egui_plot::HoverPosition<'_>) -> Option<String> + 'a {
    move |pos| {
        let x = hovered_x(pos);
        Some(readout_text(
            x,
            curves
                .iter()
                .map(|c| (c.name.as_str(), c.points.as_slice())),
            unit,
        ))
    }
}

fn hovered_x(pos: &egui_plot::HoverPosition<'_>) -> f64 {
    match pos {
        egui_plot::HoverPosition::NearDataPoint { position, .. } => position.x,
        egui_plot::HoverPosition::Elsewhere { position } => position.x,
    }
}

/// The readout's text: the frequency at log₁₀ f = `x` (five significant digits) and each
/// curve's value there.
fn readout_text<'a>(
    x: f64,
    curves: impl Iterator<Item = (&'a str, &'a [[f64; 2]])>,
    unit: &str,
) -> String {
    let f = 10f64.powf(x);
    let decimals = (4 - f.log10().floor() as i32).clamp(0, 12) as usize;
    let mut text = format!("{f:.decimals$} Hz");
    for (name, pts) in curves {
        if let Some(v) = value_at(pts, x) {
            text.push_str(&format!("\n{name}: {v:.2} {unit}"));
        }
    }
    text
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
        let x = hovered_x(pos);
        Some(readout_text(
            x,
            curves.iter().map(|(n, p)| (n.as_str(), p.as_slice())),
            unit,
        ))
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
    fn thinned_instants_cover_the_same_columns() {
        // 5000 resets over 1 s (chattering), 300 columns: every column that had a reset keeps
        // exactly one, the first of its own; empty columns stay empty.
        let ts: Vec<f64> = (0..5000).map(|k| (k as f64 / 5000.0).powf(1.7)).collect();
        let thin = thin_instants(&ts, 0.0, 1.0, 300);
        let col = |t: f64| ((t / (1.0 / 300.0)).floor()) as i64;
        let mut all: Vec<i64> = ts.iter().map(|&t| col(t)).collect();
        all.dedup();
        let kept: Vec<i64> = thin.iter().map(|&t| col(t)).collect();
        assert_eq!(kept, all);
        assert!(
            thin.len() <= 301 && thin.len() < ts.len() / 10,
            "{}",
            thin.len()
        );
        for t in &thin {
            let first = ts.iter().find(|&&x| col(x) == col(*t));
            assert_eq!(first, Some(t));
        }
    }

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

    /// Distance (px) from `q` to the segment a–b.
    fn to_segment(q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (q[0] - a[0] - t * dx).hypot(q[1] - a[1] - t * dy)
    }

    /// The largest distance, in pixels of a `w` × `h` plot showing the curve's full range,
    /// from a point of the whole curve to the thinned polyline.
    fn max_deviation_px(full: &[[f64; 2]], thinned: &[[f64; 2]], w: f64, h: f64) -> f64 {
        let (x0, x1) = (full[0][0], full[full.len() - 1][0]);
        let y0 = full.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
        let y1 = full.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        let px = |p: &[f64; 2]| [(p[0] - x0) / (x1 - x0) * w, (p[1] - y0) / (y1 - y0) * h];
        let t: Vec<[f64; 2]> = thinned.iter().map(px).collect();
        full.iter()
            .map(|p| {
                let q = px(p);
                // Segments that reach within 2 px of q in x (the polyline is ordered in x).
                let k = t.partition_point(|s| s[0] < q[0] - 2.0).saturating_sub(1);
                t[k..]
                    .windows(2)
                    .take_while(|s| s[0][0] <= q[0] + 2.0)
                    .map(|s| to_segment(q, s[0], s[1]))
                    .fold(f64::MAX, f64::min)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_thinned_frequency_curve_stays_within_a_pixel_of_the_whole_one() {
        // |G| in dB of a lightly damped resonance (ζ = 0.002 at 30 Hz: a 48 dB peak a few
        // samples wide), 0.1…1000 Hz on 20 000 log-spaced points, in a 300 × 200 px plot.
        let n = 20_000;
        let f: Vec<f64> = (0..n)
            .map(|i| 10f64.powf(-1.0 + 4.0 * i as f64 / (n - 1) as f64))
            .collect();
        let y: Vec<f64> = f
            .iter()
            .map(|f| {
                let r = f / 30.0;
                -10.0 * ((1.0 - r * r).powi(2) + (2.0 * 0.002 * r).powi(2)).log10()
            })
            .collect();
        let full = log_points(&f, &y);
        for (w, h) in [(300.0, 200.0), (1200.0, 400.0)] {
            let thinned = thin_points(&full, 4.0 / w);
            assert!(thinned.len() <= 4 * w as usize, "{}", thinned.len());
            let dev = max_deviation_px(&full, &thinned, w, h);
            assert!(dev < 1.0, "{w} px wide: {dev} px");
        }
        // The peak's height survives.
        let thinned = thin_points(&full, 4.0 / 300.0);
        let peak = thinned.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        let truth = y.iter().copied().fold(f64::MIN, f64::max);
        assert_eq!(peak, truth);
        // Nothing to thin: fewer than two points per column come back whole.
        let few: Vec<[f64; 2]> = full.iter().step_by(100).copied().collect();
        assert_eq!(thin_points(&few, 4.0 / 1000.0), few);
    }

    #[test]
    fn a_thinned_sawtooth_with_resets_stays_within_a_pixel() {
        // e(t)-like: a sine whose value jumps to 0 at every reset (k/7 s), 50 000 samples.
        let n = 50_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
        let e: Vec<f64> = t
            .iter()
            .map(|t| {
                let since = t - (t * 7.0).floor() / 7.0;
                (std::f64::consts::TAU * 3.0 * t).sin() * (1.0 - (-40.0 * since).exp())
            })
            .collect();
        let full: Vec<[f64; 2]> = t.iter().zip(&e).map(|(t, e)| [*t, *e]).collect();
        let thinned = thin(&t, &e, 500);
        assert!(thinned.len() <= 2000, "{}", thinned.len());
        let dev = max_deviation_px(&full, &thinned, 500.0, 300.0);
        assert!(dev < 1.0, "{dev} px");
    }

    #[test]
    fn the_curves_readout_names_the_frequency_and_each_value() {
        // y = 20 log10 f (a line in log f): at 31.62 Hz (x = 1.5) the readout is 30 dB.
        let f: Vec<f64> = (0..=40).map(|i| 10f64.powf(i as f64 / 10.0)).collect();
        let y: Vec<f64> = f.iter().map(|f| 20.0 * f.log10()).collect();
        let curves = [Curve::new("L", &f, &y, LINEAR_COLOR)];
        let text = readout_text(
            1.5,
            curves
                .iter()
                .map(|c| (c.name.as_str(), c.points.as_slice())),
            "dB",
        );
        assert_eq!(text, "31.623 Hz\nL: 30.00 dB");
        // Outside the curve: the frequency only.
        let text = readout_text(
            5.0,
            curves
                .iter()
                .map(|c| (c.name.as_str(), c.points.as_slice())),
            "dB",
        );
        assert_eq!(text, "100000 Hz");
    }
}
