//! The dashboard's plots: ψ, the HOSIDF magnitudes, e(t), the element's state, the normalised
//! harmonics.

use egui_plot::{Legend, Line, Plot, PlotPoints, Points};

use crate::curves::{self, Curve};
use crate::panels::View;
use crate::plots::{freq_plot, YUnit};
use crate::style;
use crate::thin;

/// A plot's accessible name (what a screen reader, and the UI tests, find it by).
fn named(name: &str) -> egui::WidgetInfo {
    egui::WidgetInfo::labeled(egui::Role::Image, true, name)
}

pub(super) fn psi_plot(ui: &mut egui::Ui, view: &View<'_>, w: f32, h: f32) {
    let a = view.freq;
    let curves = [Curve::new(
        "ψ",
        &a.f_hz,
        &a.psi_exact_deg,
        style::pseudo_color(ui.ctx()),
    )];
    freq_plot("dash-psi", YUnit::Deg, "ψ (deg)")
        .width(w)
        .height(h)
        .show_background(false)
        .label_formatter(curves::curves_readout(&curves, "°"))
        .show(ui, |p| {
            style::freq_markers(p, &a.w_lb_hz, view.crossover_hz());
            curves::draw(p, &curves);
        })
        .response
        .widget_info(|| named("ψ plot"));
}

pub(super) fn harmonics_plot(ui: &mut egui::Ui, view: &View<'_>, w: f32, h: f32) {
    let a = view.freq;
    let curves: Vec<Curve> = a
        .harmonics
        .iter()
        .filter(|(n, _, _)| [1, 3, 5].contains(n))
        .map(|(n, mag, _)| Curve::new(format!("|G_{n}|"), &a.f_hz, mag, style::harmonic_color(*n)))
        .collect();
    freq_plot(
        "dash-hosidf",
        YUnit::Db,
        format!("HOSIDF of {:?} (dB)", a.of_used),
    )
    .width(w)
    .height(h)
    .show_background(false)
    .legend(Legend::default())
    .label_formatter(curves::curves_readout(&curves, "dB"))
    .show(ui, |p| {
        style::freq_markers(p, &a.w_lb_hz, view.crossover_hz());
        curves::draw(p, &curves);
    })
    .response
    .widget_info(|| named("HOSIDF plot"));
}

pub(super) fn error_plot(ui: &mut egui::Ui, view: &View<'_>, w: f32, h: f32, columns: usize) {
    let Some(d) = view.live.live_data() else {
        ui.allocate_ui(egui::vec2(w, h), |ui| ui.spinner());
        return;
    };
    let pts = thin::thin(&d.t, &d.e, columns);
    let width = style::line_width(ui.ctx());
    let resets: Vec<[f64; 2]> = thin::thin_instants(&d.resets_s, 0.0, d.t_end, columns)
        .into_iter()
        .map(|t| [t, 0.0])
        .collect();
    let title = match (&d.stopped, d.done) {
        (Some(s), _) => {
            let why = crate::analysis::displayable(&s.to_string());
            format!("e(t): {} resets, {why}", d.resets_s.len())
        }
        (None, true) => format!("e(t): {} resets", d.resets_s.len()),
        (None, false) => format!("e(t) so far: {} resets", d.resets_s.len()),
    };
    Plot::new("dash-e")
        .width(w)
        .height(h)
        .show_background(false)
        .include_x(0.0)
        .include_x(d.t_end)
        .label_formatter(crate::plots::time_label(""))
        .y_axis_label(title)
        .show(ui, |p| {
            p.line(
                Line::new("e", PlotPoints::from(pts))
                    .color(style::harmonic_color(1))
                    .width(width),
            );
            p.points(
                Points::new("resets", resets)
                    .radius(2.0)
                    .color(style::RESET_COLOR),
            );
        })
        .response
        .widget_info(|| named("e(t) plot"));
}

pub(super) fn state_plot(ui: &mut egui::Ui, view: &View<'_>, w: f32, h: f32, columns: usize) {
    let orbit = view.live.live_data().and_then(|d| d.orbit.as_deref());
    let width = style::line_width(ui.ctx());
    Plot::new("dash-x")
        .width(w)
        .height(h)
        .show_background(false)
        .legend(Legend::default())
        .label_formatter(crate::plots::time_label(""))
        .y_axis_label("x_reset, element alone")
        .show(ui, |p| {
            if let Some(o) = orbit {
                p.line(
                    Line::new(
                        "reset",
                        PlotPoints::from(thin::thin(&o.t, &o.x_reset, columns)),
                    )
                    .color(style::harmonic_color(1))
                    .width(width),
                );
                p.line(
                    Line::new(
                        "base-linear twin",
                        PlotPoints::from(thin::thin(&o.t, &o.x_reset_linear, columns)),
                    )
                    .color(style::LINEAR_COLOR)
                    .style(egui_plot::LineStyle::dashed_loose())
                    .width(width),
                );
            }
        })
        .response
        .widget_info(|| named("state plot"));
}

pub(super) fn normalised_plot(ui: &mut egui::Ui, view: &View<'_>, h: f32) {
    let a = view.freq;
    let curves: Vec<Curve> = a
        .normalised_db
        .iter()
        .map(|(n, v)| {
            Curve::new(
                format!("|G_{n}|/|G_1|"),
                &a.f_hz,
                v,
                style::harmonic_color(*n),
            )
        })
        .collect();
    let width = style::line_width(ui.ctx());
    freq_plot("dash-normalised", YUnit::Db, "|G_n|/|G_1| (dB)")
        .height(h)
        .show_background(false)
        .legend(Legend::default())
        .label_formatter(curves::curves_readout(&curves, "dB"))
        .show(ui, |p| {
            p.hline(egui_plot::HLine::new("-40 dB", -40.0).width(0.75 * width));
            style::freq_markers(p, &a.w_lb_hz, view.crossover_hz());
            curves::draw(p, &curves);
        })
        .response
        .widget_info(|| named("normalised harmonics plot"));
}
