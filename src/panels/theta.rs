//! θ_N in the Results view: the verdict beside H_β (holds / not proven / not applicable, never
//! "unstable"), the toolbox's fixed-branch test and the branch-free half-plane test side by side,
//! and θ_N(ω) over the analysis grid with the smallest arc that holds every angle.

use egui_plot::{HLine, Line, Plot, PlotPoints, Points, Span};
use resetlab_core::stability::{ThetaReport, ThetaVerdict};
use resetlab_core::units::rad_s_to_hz;

use crate::style;

/// The θ_N row of the Results grid.
pub fn row(ui: &mut egui::Ui, theta: &Result<ThetaReport, String>) {
    ui.label("θ_N (sufficient)");
    match theta {
        Ok(t) => {
            let detail = match &t.summary {
                Some(s) => format!(
                    "{}: arc {:.1}° (branch-free test: {}), spread {:.1}° on [−90°, 270°) (toolbox test: {}); closest to failing at {:.3} Hz",
                    t.verdict.label(),
                    s.arc_deg,
                    pass(s.arc_deg < 180.0),
                    s.spread_deg,
                    pass(s.toolbox_test),
                    rad_s_to_hz(s.worst_freq)
                ),
                None => t.verdict.label().to_string(),
            };
            ui.label(detail).on_hover_text(&t.reason);
        }
        Err(e) => {
            ui.label(format!("not evaluated: {e}"));
        }
    }
    ui.end_row();
}

fn pass(ok: bool) -> &'static str {
    if ok {
        "passes"
    } else {
        "fails"
    }
}

/// θ_N(ω) on the branch [−90°, 270°) against log f, the smallest arc shaded (green where it is
/// under 180°: every N(ω) in one open half-plane), the toolbox's windows as lines.
pub fn plot(ui: &mut egui::Ui, theta: &Result<ThetaReport, String>, height: f32) {
    let Ok(t) = theta else {
        return;
    };
    let (Some(s), ThetaVerdict::Holds | ThetaVerdict::NotProven) = (&t.summary, t.verdict) else {
        ui.label(format!("θ_N: {} ({})", t.verdict.label(), t.reason));
        return;
    };
    let pts: Vec<[f64; 2]> = t
        .freq
        .iter()
        .zip(&t.theta_deg)
        .filter(|(w, d)| d.is_finite() && **w > 0.0)
        .map(|(&w, &d)| [rad_s_to_hz(w).log10(), d])
        .collect();
    let readout = pts.clone();
    let worst = rad_s_to_hz(s.worst_freq).log10();
    let colour = if s.arc_deg < 180.0 {
        style::OK_COLOR
    } else {
        style::BAND_COLOR
    };
    // The arc on the branch: past 270° it wraps to −90°, then it is drawn as two spans.
    let a = if s.arc_start_deg >= 270.0 {
        s.arc_start_deg - 360.0
    } else {
        s.arc_start_deg
    };
    let b = a + s.arc_deg;
    let spans: Vec<(f64, f64)> = if b <= 270.0 {
        vec![(a, b)]
    } else {
        vec![(a, 270.0), (-90.0, b - 360.0)]
    };
    let lw = style::line_width(ui.ctx());
    Plot::new("theta-n")
        .height(height)
        .x_axis_formatter(crate::plots::hz_axis)
        .y_axis_label("θ_N (°)")
        .include_y(-90.0)
        .include_y(270.0)
        .label_formatter(move |pos| {
            let x = crate::curves::hovered_x(pos);
            let near = readout
                .iter()
                .min_by(|p, q| (p[0] - x).abs().total_cmp(&(q[0] - x).abs()))?;
            Some(format!(
                "{:.4} Hz: θ_N = {:.2}°",
                10f64.powf(near[0]),
                near[1]
            ))
        })
        .show(ui, |p| {
            for (lo, hi) in spans {
                p.span(
                    Span::new(format!("smallest arc ({:.1}°)", s.arc_deg), lo..=hi)
                        .axis(egui_plot::Axis::Y)
                        .fill(colour),
                );
            }
            for y in [-90.0, 0.0, 180.0, 270.0] {
                p.hline(
                    HLine::new("toolbox windows (−90°, 180°), (0°, 270°)", y)
                        .style(egui_plot::LineStyle::dashed_loose())
                        .color(style::LINEAR_COLOR),
                );
            }
            p.line(
                Line::new("θ_N", PlotPoints::from(pts))
                    .color(style::harmonic_color(1))
                    .width(lw),
            );
            if let Some(w) = t
                .freq
                .iter()
                .zip(&t.theta_deg)
                .find(|(w, _)| (rad_s_to_hz(**w).log10() - worst).abs() < 1e-12)
            {
                p.points(
                    Points::new("closest to failing", vec![[worst, *w.1]])
                        .radius(5.0)
                        .color(style::SIM_COLOR),
                );
            }
        });
}
