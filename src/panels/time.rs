//! Time responses: the closed loop under the chosen law (animated: `closed`), the step response,
//! the element's orbit.

use egui_plot::{HLine, Legend, Plot, Points};

mod closed;

use super::{Panel, View};
use crate::action::Action;
use crate::animation;
use crate::plots::{time_label, time_line};
use crate::state::Tab;
use crate::store::Needs;

pub struct TimePanel;

impl Panel for TimePanel {
    fn tab(&self) -> Tab {
        Tab::Time
    }

    fn needs(&self, _ctx: &egui::Context) -> Needs {
        Needs {
            freq: true,
            time: true,
            ..Needs::default()
        }
    }

    fn title(&self) -> &'static str {
        "Time responses"
    }

    fn explain(&self) -> &'static str {
        "Exact hybrid simulation: between resets the loop is linear (matrix exponentials); resets at the zero crossings of e (red dots).\nThe reset law decides the result: 'exact' chatters on the paper's loops, 'two-reset' is the ideal orbit.\nAnimation: play or scrub the cursor through e(t) (the element's input), u_R (its output, with the jumps at the resets) and the resetting state; each reset flashes as the cursor passes it; 'slow around reset k' slows the cursor (by the slow-motion factor) near one reset; the phase portrait (e against the resetting state) shows the resets as vertical jumps at e = 0.\nTry: SOSRE set 1 at 2 Hz (its w_lb): exactly two resets per period."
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
        let h = (ui.available_height() / 3.0 - 45.0).max(90.0);
        let lw = crate::style::line_width(ui.ctx());
        let c = &t.closed;
        ui.label(format!(
            "Closed loop (exact hybrid simulation), r = {} sin(2π·{} t), law {}: {} resets",
            sim.amplitude,
            sim.freq_hz,
            c.law,
            c.signals.resets_s.len(),
        ));
        if let Some(why) = &c.stopped {
            let unstable = why.is_unstable() || c.unstable_pole.is_some();
            let pole = c
                .unstable_pole
                .map(|p| format!(" (base-linear pole {:.3e} {:+.3e}j rad/s)", p.re, p.im))
                .unwrap_or_default();
            let what = if unstable {
                "Unstable loop"
            } else {
                "Run stopped"
            };
            ui.colored_label(
                egui::Color32::RED,
                format!("{what}: {why}{pole}. No steady-state metrics; the plot shows the run up to the stop."),
            );
        }
        let frame = if c.signals.t.is_empty() {
            ui.label("Nothing was simulated (see the message above).");
            None
        } else {
            Some(closed::show(ui, c, 1.0 / sim.freq_hz, h))
        };
        {
            // A plain label: it wraps in a narrow window.
            let m = &t.step_metrics;
            ui.label(format!(
                "Step response ({}, {}; reset law: {}): overshoot {:.1} %, rise {} , settling (2 %) {}, peak |u| {:.3}",
                fmt_s(t.step_window.t_end_s),
                t.step_window.why,
                t.step.law,
                m.overshoot_percent,
                m.rise_time_s
                    .map(|v| format!("{:.3} ms", v * 1e3))
                    .unwrap_or_else(|| "-".into()),
                m.settling_time_s
                    .map(|v| format!("{:.3} ms", v * 1e3))
                    .unwrap_or_else(|| "not settled".into()),
                m.peak_control_input
            ));
        }
        if let Some(why) = &t.step.stopped {
            ui.colored_label(egui::Color32::RED, format!("Step response stopped: {why}"));
        }
        let third = (ui.available_width() / 3.0 - 8.0).max(100.0);
        ui.horizontal(|ui| {
            if let Some(frame) = &frame {
                Plot::new("closed-u")
                    .width(third)
                    .height(h)
                    .legend(Legend::default())
                    .label_formatter(time_label(""))
                    .y_axis_label("u")
                    .show(ui, |p| {
                        p.line(time_line("u (plant input)", &c.signals.t, &c.signals.u).width(lw));
                        animation::marks(p, frame, &c.signals.resets_s, lw, |tr| {
                            animation::value_after(&c.signals.t, &c.signals.u, tr)
                        });
                    });
            }
            Plot::new("step")
                .width(third)
                .height(h)
                .legend(Legend::default())
                .label_formatter(time_label(""))
                .y_axis_label("y")
                .show(ui, |p| {
                    p.line(
                        time_line("y (step response)", &t.step.signals.t, &t.step.signals.y)
                            .width(lw),
                    );
                    p.hline(HLine::new("r = 1", 1.0).width(lw));
                });
            Plot::new("x2")
                .width(third)
                .height(h)
                .legend(Legend::default())
                .label_formatter(time_label(""))
                .y_axis_label("element, one period")
                .show(ui, |p| {
                    if let Some(o) = &t.orbit {
                        p.line(time_line("e (element input)", &o.t, &o.e).width(lw));
                        p.line(time_line("u_R (element output)", &o.t, &o.u).width(lw));
                        p.line(time_line("x2 (resetting state)", &o.t, &o.x_reset).width(lw));
                        p.line(
                            time_line("x2 base-linear (no reset)", &o.t, &o.x_reset_linear)
                                .width(lw),
                        );
                        let (_, marks) = reset_marks(&o.resets_s);
                        let at: Vec<[f64; 2]> = marks
                            .iter()
                            .map(|m| [m[0], animation::value_after(&o.t, &o.x_reset, m[0])])
                            .collect();
                        p.points(
                            Points::new(format!("resets of x2 ({})", at.len()), at)
                                .radius(3.0)
                                .color(egui::Color32::RED),
                        );
                    }
                });
        });
        if t.orbit.is_some() {
            ui.label("Right: the element alone driven by e = sin(2πft) at the reference frequency, in its periodic steady state: its input, output and x2 with its resets, beside x2 without resets.");
        }
    }

    fn csv(&self, view: &View<'_>) -> String {
        super::time_csv(view)
    }
}

/// At most this many reset marks per plot (beyond, the plot says how many are drawn).
pub const MAX_RESET_MARKS: usize = 2000;

/// The reset marks drawn (on e = 0) and how many.
pub fn reset_marks(resets_s: &[f64]) -> (usize, Vec<[f64; 2]>) {
    let marks: Vec<[f64; 2]> = (resets_s.iter())
        .take(MAX_RESET_MARKS)
        .map(|&t| [t, 0.0])
        .collect();
    (marks.len(), marks)
}

fn fmt_s(t: f64) -> String {
    if t < 0.1 {
        format!("{:.1} ms", t * 1e3)
    } else {
        format!("{t:.3} s")
    }
}
