//! The curves of a frequency plot (name, points against log₁₀ f, colour, line style), drawn
//! thinned to the plot's pixels, and the hover readout that gives every curve's value at the
//! hovered frequency (not the cursor's y).

use egui::Color32;
use egui_plot::{Line, LineStyle, PlotPoints, PlotUi};

use crate::style::line_width;
use crate::thin::thin_points;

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

pub fn hovered_x(pos: &egui_plot::HoverPosition<'_>) -> f64 {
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
    use crate::style::LINEAR_COLOR;
    #[test]
    fn the_readout_interpolates_between_points() {
        let pts = [[0.0, 0.0], [1.0, 10.0], [2.0, 0.0]];
        assert_eq!(value_at(&pts, 0.25), Some(2.5));
        assert_eq!(value_at(&pts, 1.5), Some(5.0));
        assert_eq!(value_at(&pts, 2.0), Some(0.0));
        assert_eq!(value_at(&pts, 2.5), None);
        assert_eq!(value_at(&pts, -0.5), None);
    }

    #[test]
    fn the_curves_readout_names_the_frequency_and_each_value() {
        // y = 20 log10 f (a line in log f): at 31.62 Hz (x = 1.5) the readout is 30 dB.
        let f: Vec<f64> = (0..=40).map(|i| 10f64.powf(i as f64 / 10.0)).collect();
        let y: Vec<f64> = f.iter().map(|f| 20.0 * f.log10()).collect();
        let curves = [Curve::new("L", &f, &y, LINEAR_COLOR)];
        let text = |x: f64| {
            let named = curves
                .iter()
                .map(|c| (c.name.as_str(), c.points.as_slice()));
            readout_text(x, named, "dB")
        };
        assert_eq!(text(1.5), "31.623 Hz\nL: 30.00 dB");
        // Outside the curve: the frequency only.
        assert_eq!(text(5.0), "100000 Hz");
    }
}
