//! Plot helpers: log-frequency axes in Hz, fixed colours for compared designs.

use egui_plot::{GridMark, Line, PlotPoints};

/// Colours of the current design and up to three pinned ones.
pub const DESIGN_COLORS: [egui::Color32; 4] = [
    egui::Color32::from_rgb(31, 119, 180),
    egui::Color32::from_rgb(214, 39, 40),
    egui::Color32::from_rgb(44, 160, 44),
    egui::Color32::from_rgb(148, 103, 189),
];

/// A curve against log₁₀ f, dropping non-finite points (never a NaN curve).
pub fn log_line(name: impl Into<String>, f_hz: &[f64], y: &[f64]) -> Line<'static> {
    let pts: Vec<[f64; 2]> = f_hz
        .iter()
        .zip(y)
        .filter(|(f, v)| v.is_finite() && **f > 0.0)
        .map(|(f, v)| [f.log10(), *v])
        .collect();
    Line::new(name.into(), PlotPoints::from(pts))
}

/// A curve against time.
pub fn time_line(name: impl Into<String>, t: &[f64], y: &[f64]) -> Line<'static> {
    let pts: Vec<[f64; 2]> = t
        .iter()
        .zip(y)
        .filter(|(_, v)| v.is_finite())
        .map(|(t, v)| [*t, *v])
        .collect();
    Line::new(name.into(), PlotPoints::from(pts))
}

/// Tick labels of a log₁₀-frequency axis, in Hz.
pub fn hz_axis(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let f = 10f64.powf(mark.value);
    if f >= 1.0 {
        format!("{f:.0} Hz")
    } else {
        format!("{f:.3} Hz")
    }
}

/// The hovered curve's name (empty off a curve) and point.
fn hovered<'a>(pos: &'a egui_plot::HoverPosition<'a>) -> (&'a str, &'a egui_plot::PlotPoint) {
    match pos {
        egui_plot::HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => (plot_name, position),
        egui_plot::HoverPosition::Elsewhere { position } => ("", position),
    }
}

/// Hover readout of a log-frequency plot, with units.
pub fn hz_label(unit: &'static str) -> impl Fn(&egui_plot::HoverPosition<'_>) -> Option<String> {
    move |pos| {
        let (name, p) = hovered(pos);
        let f = 10f64.powf(p.x);
        Some(
            format!("{name}\n{f:.4} Hz\n{:.4} {unit}", p.y)
                .trim_start()
                .to_string(),
        )
    }
}

/// Hover readout of a time plot.
pub fn time_label(unit: &'static str) -> impl Fn(&egui_plot::HoverPosition<'_>) -> Option<String> {
    move |pos| {
        let (name, p) = hovered(pos);
        Some(
            format!("{name}\n{:.6} s\n{:.4e} {unit}", p.x, p.y)
                .trim_start()
                .to_string(),
        )
    }
}
