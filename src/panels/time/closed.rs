//! The closed-loop run animated: a cursor (the shared animation cursor) through e(t), the reset
//! element's input, and its resetting state, each reset flashing as the cursor passes it, slow
//! motion around a chosen reset, and the phase portrait e against the resetting state.

use egui_plot::{Legend, Line, Plot, PlotPoints, Points};
use resetlab_core::sim::SimResult;

use super::reset_marks;
use crate::animation::{self, sample_at, value_after, Frame};
use crate::plots::{time_label, time_line};
use crate::style::RESET_COLOR;

/// The cursor's memory key in this view.
const CURSOR_ID: &str = "time-cursor";

/// The controls, e(t) with its resets, and (with an element) its resetting state beside the
/// phase portrait; the cursor's frame for the plots below.
pub fn show(ui: &mut egui::Ui, c: &SimResult, period_s: f64, h: f32) -> Frame {
    let lw = crate::style::line_width(ui.ctx());
    let t_end = c.t.last().copied().unwrap_or(period_s);
    let frame = animation::controls(ui, CURSOR_ID, t_end, period_s, &c.resets_s);
    let (drawn, marks) = reset_marks(&c.resets_s);
    if drawn < c.resets_s.len() {
        ui.label(format!(
            "{drawn} of {} resets drawn (red dots)",
            c.resets_s.len()
        ));
    }
    Plot::new("closed-e")
        .height(h)
        .legend(Legend::default())
        .label_formatter(time_label(""))
        .y_axis_label("e")
        .show(ui, |p| {
            p.line(time_line("e (tracking error = the element's input)", &c.t, &c.e).width(lw));
            p.points(
                Points::new(format!("resets ({drawn} of {})", c.resets_s.len()), marks)
                    .radius(2.0)
                    .color(RESET_COLOR),
            );
            animation::marks(p, &frame, &c.resets_s, lw, |_| 0.0);
        });
    if c.x_reset.is_empty() {
        ui.label("No reset element: no resetting state to draw.");
        return frame;
    }
    let half = (ui.available_width() / 2.0 - 8.0).max(100.0);
    let flash = !frame.flashing.is_empty();
    let x_after = |tr: f64| value_after(&c.t, &c.x_reset, tr);
    ui.horizontal(|ui| {
        Plot::new("closed-x")
            .width(half)
            .height(h)
            .legend(Legend::default())
            .label_formatter(time_label(""))
            .y_axis_label("resetting state")
            .show(ui, |p| {
                p.line(time_line("resetting state (closed loop)", &c.t, &c.x_reset).width(lw));
                let at: Vec<[f64; 2]> = (c.resets_s.iter())
                    .take(drawn)
                    .map(|&tr| [tr, x_after(tr)])
                    .collect();
                p.points(
                    Points::new("after each reset", at)
                        .radius(2.0)
                        .color(RESET_COLOR),
                );
                animation::marks(p, &frame, &c.resets_s, lw, x_after);
            });
        Plot::new("closed-portrait")
            .width(half)
            .height(h)
            .legend(Legend::default())
            .x_axis_label("e")
            .y_axis_label("resetting state")
            .show(ui, |p| {
                let pts: Vec<[f64; 2]> = (c.e.iter().zip(&c.x_reset))
                    .map(|(e, x)| [*e, *x])
                    .collect();
                p.line(Line::new("e against the resetting state", PlotPoints::from(pts)).width(lw));
                let now = [
                    sample_at(&c.t, &c.e, frame.cursor.t),
                    sample_at(&c.t, &c.x_reset, frame.cursor.t),
                ];
                let color = if flash {
                    RESET_COLOR
                } else {
                    egui::Color32::YELLOW
                };
                p.points(
                    Points::new("cursor", vec![now])
                        .radius(3.0 + 2.0 * lw)
                        .color(color),
                );
            });
    });
    frame
}
