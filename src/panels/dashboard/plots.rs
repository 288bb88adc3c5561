//! The dashboard's plots: ψ, the HOSIDF magnitudes, e(t), the element's state, the normalised
//! harmonics.

use egui_plot::{Legend, Line, Plot, PlotPoints, Points};

use crate::panels::View;
use crate::style;

pub(super) fn psi_plot(ui: &mut egui::Ui, view: &View<'_>, w: f32, h: f32) {
    let a = view.freq;
    let curves = vec![(
        "ψ".to_string(),
        style::log_points(&a.f_hz, &a.psi_exact_deg),
    )];
    Plot::new("dash-psi")
        .width(w)
        .height(h)
        .x_axis_formatter(crate::plots::hz_axis)
        .label_formatter(style::freq_readout(&curves, "°"))
        .y_axis_label("ψ (deg)")
        .show(ui, |p| {
            style::freq_markers(p, &a.w_lb_hz, view.live.w_c_hz());
            for (name, pts) in &curves {
                p.line(
                    Line::new(name.clone(), PlotPoints::from(pts.clone()))
                        .color(style::PSEUDO_COLOR),
                );
            }
        });
}

pub(super) fn harmonics_plot(ui: &mut egui::Ui, view: &View<'_>, w: f32, h: f32) {
    let a = view.freq;
    let curves: Vec<(String, Vec<[f64; 2]>, usize)> = a
        .harmonics
        .iter()
        .filter(|(n, _, _)| [1, 3, 5].contains(n))
        .map(|(n, mag, _)| (format!("|G_{n}|"), style::log_points(&a.f_hz, mag), *n))
        .collect();
    let readout: Vec<(String, Vec<[f64; 2]>)> = curves
        .iter()
        .map(|(n, p, _)| (n.clone(), p.clone()))
        .collect();
    Plot::new("dash-hosidf")
        .width(w)
        .height(h)
        .legend(Legend::default())
        .x_axis_formatter(crate::plots::hz_axis)
        .label_formatter(style::freq_readout(&readout, "dB"))
        .y_axis_label(format!("HOSIDF of {:?} (dB)", a.of_used))
        .show(ui, |p| {
            style::freq_markers(p, &a.w_lb_hz, view.live.w_c_hz());
            for (name, pts, n) in curves {
                p.line(Line::new(name, PlotPoints::from(pts)).color(style::harmonic_color(n)));
            }
        });
}

pub(super) fn error_plot(ui: &mut egui::Ui, view: &View<'_>, w: f32, h: f32, columns: usize) {
    let Some(d) = view.live.live_data() else {
        ui.allocate_ui(egui::vec2(w, h), |ui| ui.spinner());
        return;
    };
    let pts = style::thin(&d.t, &d.e, columns);
    let resets: Vec<[f64; 2]> = d.resets_s.iter().take(2000).map(|&t| [t, 0.0]).collect();
    let title = match (&d.stopped, d.done) {
        (Some(s), _) => format!("e(t): {} resets, {s}", d.resets_s.len()),
        (None, true) => format!("e(t): {} resets", d.resets_s.len()),
        (None, false) => format!("e(t) so far: {} resets", d.resets_s.len()),
    };
    Plot::new("dash-e")
        .width(w)
        .height(h)
        .include_x(0.0)
        .include_x(d.t_end)
        .label_formatter(crate::plots::time_label(""))
        .y_axis_label(title)
        .show(ui, |p| {
            p.line(Line::new("e", PlotPoints::from(pts)).color(style::harmonic_color(1)));
            p.points(
                Points::new("resets", resets)
                    .radius(2.0)
                    .color(style::RESET_COLOR),
            );
        });
}

pub(super) fn state_plot(ui: &mut egui::Ui, view: &View<'_>, w: f32, h: f32, columns: usize) {
    let orbit = view.live.live_data().and_then(|d| d.orbit.as_deref());
    Plot::new("dash-x")
        .width(w)
        .height(h)
        .legend(Legend::default())
        .label_formatter(crate::plots::time_label(""))
        .y_axis_label("x_reset, element alone")
        .show(ui, |p| {
            if let Some(o) = orbit {
                p.line(
                    Line::new(
                        "reset",
                        PlotPoints::from(style::thin(&o.t, &o.x_reset, columns)),
                    )
                    .color(style::harmonic_color(1)),
                );
                p.line(
                    Line::new(
                        "base-linear twin",
                        PlotPoints::from(style::thin(&o.t, &o.x_reset_linear, columns)),
                    )
                    .color(style::LINEAR_COLOR)
                    .style(egui_plot::LineStyle::dashed_loose()),
                );
            }
        });
}

pub(super) fn normalised_plot(ui: &mut egui::Ui, view: &View<'_>, h: f32) {
    let a = view.freq;
    let curves: Vec<(String, Vec<[f64; 2]>, usize)> = a
        .normalised_db
        .iter()
        .map(|(n, v)| (format!("|G_{n}|/|G_1|"), style::log_points(&a.f_hz, v), *n))
        .collect();
    let readout: Vec<(String, Vec<[f64; 2]>)> = curves
        .iter()
        .map(|(n, p, _)| (n.clone(), p.clone()))
        .collect();
    Plot::new("dash-normalised")
        .height(h)
        .legend(Legend::default())
        .x_axis_formatter(crate::plots::hz_axis)
        .label_formatter(style::freq_readout(&readout, "dB"))
        .y_axis_label("|G_n|/|G_1| (dB)")
        .show(ui, |p| {
            p.hline(egui_plot::HLine::new("-40 dB", -40.0));
            style::freq_markers(p, &a.w_lb_hz, view.live.w_c_hz());
            for (name, pts, n) in curves {
                p.line(Line::new(name, PlotPoints::from(pts)).color(style::harmonic_color(n)));
            }
        });
}
