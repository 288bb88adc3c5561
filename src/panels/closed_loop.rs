//! The closed loop over frequency: the HOSISFs |S_n|, the pseudo-sensitivity |S_∞|, the
//! base-linear and PID-loop sensitivities (the prediction, live while a slider moves), against
//! the exact simulation's max|e| and RMS·√2 at a few frequencies (a job) and the paper's table.

use egui_plot::{Legend, MarkerShape, Plot, PlotUi, Points, Span};

use super::{Panel, View};
use crate::action::Action;
use crate::analysis::closed_loop::{
    paper_points, SimPoint, MAX_HARMONIC, PREDICTION_HZ, SIMULATED_HZ,
};
use crate::curves;
use crate::state::Tab;
use crate::store::Needs;
use crate::style;

/// Draw the closed-loop plot (the view and the dashboard's panel). `compact`: no legend.
pub fn plot(ui: &mut egui::Ui, view: &View<'_>, id: &str, height: f32, compact: bool) {
    let live = view.live;
    let pred = match live.prediction() {
        Some(Ok(p)) => p,
        Some(Err(e)) => return super::error(ui, e),
        None => {
            ui.spinner();
            return;
        }
    };
    let mut curves: Vec<(String, Vec<[f64; 2]>, egui::Color32, egui_plot::LineStyle)> = Vec::new();
    for (n, v) in &pred.s_db {
        curves.push((
            format!("|S_{n}|"),
            curves::log_points(&pred.f_hz, v),
            style::harmonic_color(*n),
            egui_plot::LineStyle::Solid,
        ));
    }
    curves.push((
        "|S_∞| (pseudo-sensitivity)".into(),
        curves::log_points(&pred.f_hz, &pred.pseudo_db),
        style::pseudo_color(ui.ctx()),
        egui_plot::LineStyle::Solid,
    ));
    curves.push((
        "base-linear".into(),
        curves::log_points(&pred.f_hz, &pred.base_linear_db),
        style::LINEAR_COLOR,
        egui_plot::LineStyle::dashed_loose(),
    ));
    // On the default grid only (a measured loop's prediction spans its data).
    let default_grid = pred.f_hz.first() == Some(&PREDICTION_HZ.0)
        && pred.f_hz.last() == Some(&PREDICTION_HZ.1)
        && pred.f_hz.len() == PREDICTION_HZ.2;
    if let Some(pid) = live.pid_db().filter(|_| default_grid) {
        curves.push((
            "PID loop (set 1)".into(),
            curves::log_points(&pred.f_hz, pid),
            style::PID_COLOR,
            egui_plot::LineStyle::dotted_dense(),
        ));
    }
    let readout: Vec<(String, Vec<[f64; 2]>)> = curves
        .iter()
        .map(|(n, p, _, _)| (n.clone(), p.clone()))
        .collect();
    let sims = live.sim_points();
    let paper = paper_points(&view.shared.preset_name);
    let mut plot = Plot::new(id.to_owned())
        .height(height)
        .x_axis_formatter(crate::plots::hz_axis)
        .label_formatter(move |pos| {
            let mut text = curves::freq_readout(&readout, "dB")(pos)?;
            // A simulated point near the cursor: its resets per period.
            if let egui_plot::HoverPosition::NearDataPoint {
                plot_name, index, ..
            } = pos
            {
                // The points drawn are those with a steady state: the index counts only them.
                if plot_name.starts_with("simulated") {
                    if let Some(s) = sims.iter().filter(|s| s.max_db.is_some()).nth(*index) {
                        text.push_str(&sim_text(s));
                    }
                }
            }
            Some(text)
        })
        .y_axis_label("|e|/|r| (dB)");
    if !compact {
        plot = plot.legend(Legend::default());
    }
    let lw = style::line_width(ui.ctx());
    plot.show(ui, |p| {
        bands(p, &pred.bands);
        style::freq_markers(p, &view.freq.w_lb_hz, Some(pred.w_c_hz));
        for (name, pts, color, line_style) in curves {
            p.line(
                egui_plot::Line::new(name, egui_plot::PlotPoints::from(pts))
                    .color(color)
                    .style(line_style)
                    .width(lw),
            );
        }
        let sims = live.sim_points();
        let max: Vec<[f64; 2]> = sims
            .iter()
            .filter_map(|s| s.max_db.map(|v| [s.f_hz.log10(), v]))
            .collect();
        let rms: Vec<[f64; 2]> = sims
            .iter()
            .filter_map(|s| s.rms_db.map(|v| [s.f_hz.log10(), v]))
            .collect();
        p.points(
            Points::new("simulated max|e|", max)
                .radius(3.5)
                .color(style::SIM_COLOR),
        );
        p.points(
            Points::new("simulated RMS·√2", rms)
                .radius(3.5)
                .filled(false)
                .color(style::SIM_COLOR),
        );
        if !paper.is_empty() {
            p.points(
                Points::new("paper table RMS·√2", paper)
                    .shape(MarkerShape::Cross)
                    .radius(5.0)
                    .color(style::PAPER_COLOR),
            );
        }
    });
}

fn sim_text(s: &SimPoint) -> String {
    match (s.resets_per_period, &s.stopped) {
        (Some(r), _) => format!("\nsimulated at {:.3} Hz: {r:.1} resets/period", s.f_hz),
        (None, Some(why)) => format!("\nsimulated at {:.3} Hz: stopped: {why}", s.f_hz),
        (None, None) => String::new(),
    }
}

/// Shade and name the bands where the prediction is not self-consistent.
fn bands(p: &mut PlotUi<'_>, bands: &[(f64, f64, usize)]) {
    for (a, b, m) in bands {
        p.span(
            Span::new(
                format!("prediction not self-consistent (up to {m} crossings/period)"),
                a.log10()..=b.log10(),
            )
            .fill(style::BAND_COLOR),
        );
    }
}

pub struct ClosedLoopPanel;

impl Panel for ClosedLoopPanel {
    fn tab(&self) -> Tab {
        Tab::ClosedLoop
    }

    fn needs(&self, _ctx: &egui::Context) -> Needs {
        Needs {
            freq: true,
            prediction: true,
            reliability: true,
            sim_points: true,
            ..Needs::default()
        }
    }

    fn title(&self) -> &'static str {
        "Closed loop"
    }

    fn explain(&self) -> &'static str {
        "HOSISFs (van Eijk, Kostić, HosseinNia 2025): for r = sin(wt), e(t) = sum |S_n| sin(nwt + arg S_n); S_1 = 1/(1 + L H_1), the higher ones circulate through the base-linear loop. |S_inf| = max |e(t)| per unit amplitude (pseudo-sensitivity).\nShaded: the predicted reset input crosses zero more than twice per period, so the prediction is not self-consistent there.\nBelow: sigma_2 (how much of e is harmonics), sigma_t (how far the predicted resets lie from where the first harmonic puts them, % of half a period) and sigma_d (< 100: one clean crossing, larger = closer to an extra one; > 100: extra crossings, shaded); then the Psi bound for sigma_2,max = 15 % with the weight of the loop's C_pre as F.\nPoints: the exact simulation's max|e| (filled) and RMS·√2 (hollow) under the chosen law, the paper's table (crosses).\nTry: move λ and watch |S_3| and the band; compare the points with |S_inf| above 100 Hz."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>) {
        let live = view.live;
        ui.horizontal(|ui| {
            ui.label(format!(
                "Prediction with harmonics up to {MAX_HARMONIC}, {} frequencies.",
                PREDICTION_HZ.2
            ));
            if live.sim_points_running() {
                ui.spinner();
                ui.label(format!(
                    "simulating ({} of {} frequencies, law {})",
                    live.sim_points().len(),
                    SIMULATED_HZ.2,
                    view.shared.sim.law.label()
                ));
            } else if let Some(e) = live.sim_points_error() {
                super::error(ui, e);
            }
        });
        let h = (ui.available_height() - 60.0).max(400.0);
        plot(ui, view, "closed-loop", 0.5 * h, false);
        if let Some(rel) = live.reliability() {
            ui.label("Reliability of the reset trigger (hover for the predicted reset instants):");
            super::reliability::plot(ui, rel, live.probe(), 0.28 * h, actions);
            if live.probe_running() {
                ui.horizontal(|ui| {
                    ui.spinner();
                    ui.label("simulating the reset instants (nominal and perturbed)");
                });
            }
            super::reliability::psi_plot(ui, rel, 0.22 * h);
        }
    }

    fn csv(&self, view: &View<'_>) -> String {
        match view.live.prediction() {
            Some(Ok(p)) => {
                let mut series: Vec<(String, &[f64])> = p
                    .s_db
                    .iter()
                    .map(|(n, v)| (format!("|S_{n}| (dB)"), v.as_slice()))
                    .collect();
                series.push(("|S_inf| (dB)".into(), &p.pseudo_db));
                series.push(("base-linear sensitivity (dB)".into(), &p.base_linear_db));
                crate::export::freq_csv(&p.f_hz, "dB", &series)
            }
            _ => String::new(),
        }
    }
}
