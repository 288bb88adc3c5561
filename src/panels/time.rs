//! Time responses: the closed loop under the chosen law, the step response, the element's orbit.

use egui_plot::{HLine, Legend, Plot, Points};

use super::{Panel, View};
use crate::action::Action;
use crate::plots::{time_label, time_line};
use crate::state::Tab;

pub struct TimePanel;

impl Panel for TimePanel {
    fn tab(&self) -> Tab {
        Tab::Time
    }

    fn title(&self) -> &'static str {
        "Time responses"
    }

    fn explain(&self) -> &'static str {
        "Exact hybrid simulation: between resets the loop is linear (matrix exponentials); resets at the zero crossings of e (red dots).\nThe reset law decides the result: 'exact' chatters on the paper's loops, 'two-reset' is the ideal orbit.\nTry: SOSRE set 1 at 2 Hz (its w_lb): exactly two resets per period."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, _actions: &mut Vec<Action>) {
        let t = match view.time {
            Some(Ok(t)) => t,
            Some(Err(e)) => return super::error(ui, e),
            None => {
                ui.spinner();
                return;
            }
        };
        if view.time_stale && view.dragging {
            ui.label("(time responses update when you release the slider)");
        }
        if view.simulating {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("simulating the current design; the plots below are the previous run");
            });
        }
        let sim = &view.shared.sim;
        let h = (ui.available_height() / 3.0 - 20.0).max(90.0);
        let c = &t.closed;
        ui.label(format!(
            "Closed loop, r = {} sin(2π·{} t), law {}: {} resets{}",
            sim.amplitude,
            sim.freq_hz,
            c.law,
            c.resets_s.len(),
            c.stopped
                .as_ref()
                .map(|s| format!(" - {s}"))
                .unwrap_or_default()
        ));
        Plot::new("closed-e")
            .height(h)
            .legend(Legend::default())
            .label_formatter(time_label(""))
            .y_axis_label("e")
            .show(ui, |p| {
                p.line(time_line("e (tracking error)", &c.t, &c.e));
                let marks: Vec<[f64; 2]> =
                    c.resets_s.iter().take(2000).map(|&t| [t, 0.0]).collect();
                p.points(
                    Points::new("resets", marks)
                        .radius(2.0)
                        .color(egui::Color32::RED),
                );
            });
        Plot::new("closed-u")
            .height(h)
            .legend(Legend::default())
            .label_formatter(time_label(""))
            .y_axis_label("u")
            .show(ui, |p| p.line(time_line("u (plant input)", &c.t, &c.u)));
        ui.horizontal(|ui| {
            let m = &t.step_metrics;
            ui.label(format!(
                "Step: overshoot {:.1} %, rise {} , settling (2 %) {}, peak |u| {:.3}",
                m.overshoot_percent,
                m.rise_time_s
                    .map(|v| format!("{:.3} ms", v * 1e3))
                    .unwrap_or_else(|| "-".into()),
                m.settling_time_s
                    .map(|v| format!("{:.3} ms", v * 1e3))
                    .unwrap_or_else(|| "not settled".into()),
                m.peak_control_input
            ));
        });
        let half = (ui.available_width() / 2.0 - 8.0).max(100.0);
        ui.horizontal(|ui| {
            Plot::new("step")
                .width(half)
                .height(h)
                .legend(Legend::default())
                .label_formatter(time_label(""))
                .show(ui, |p| {
                    p.line(time_line("y (step response)", &t.step.t, &t.step.y));
                    p.hline(HLine::new("r = 1", 1.0));
                });
            Plot::new("x2")
                .width(half)
                .height(h)
                .legend(Legend::default())
                .label_formatter(time_label(""))
                .show(ui, |p| {
                    if let Some(o) = &t.orbit {
                        p.line(time_line(
                            "x2 (element alone, steady state)",
                            &o.t,
                            &o.x_reset,
                        ));
                        p.line(time_line("x2 base-linear", &o.t, &o.x_reset_linear));
                    }
                });
        });
    }

    fn csv(&self, view: &View<'_>) -> String {
        super::time_csv(view)
    }
}
