//! The closed-loop run animated: a cursor (the shared animation cursor) through e(t), the reset
//! element's input, its output u_R with the jumps drawn at the reset instants, and its resetting
//! state, each reset flashing as the cursor passes it, slow motion around a chosen reset, and the
//! phase portrait e against the resetting state.

use egui_plot::{Legend, Line, Plot, PlotPoints, Points};
use resetlab_core::sim::SimResult;

use super::reset_marks;
use crate::animation::{self, sample_at, value_after, Frame};
use crate::plots::{time_label, time_line};
use crate::style::RESET_COLOR;

/// The cursor's memory key in this view.
const CURSOR_ID: &str = "time-cursor";

/// The controls, e(t) with its resets, and (with an element) its output u_R beside it, its
/// resetting state beside the phase portrait; the cursor's frame for the plots below.
pub fn show(ui: &mut egui::Ui, run: &SimResult, period_s: f64, h: f32) -> Frame {
    let c = &run.signals;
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
    let has_u_r = !c.u_r.is_empty();
    let half = (ui.available_width() / 2.0 - 8.0).max(100.0);
    let e_width = if has_u_r { half } else { ui.available_width() };
    // One line either way, so the plots below do not move when a reset flashes.
    let flashing_sides =
        (frame.flashing.clone().last()).and_then(|k| Some((k, *run.u_r_at_resets.get(k)?)));
    if let Some((k, [a, b])) = flashing_sides {
        ui.colored_label(
            RESET_COLOR,
            format!(
                "u_R jumps {a:.6e} → {b:.6e} at reset {} (Δ = {:.6e})",
                k + 1,
                b - a
            ),
        );
    } else if has_u_r {
        ui.label(format!(
            "u_R = {:.6e} at the cursor",
            sample_at(&c.t, &c.u_r, frame.cursor.t)
        ));
    }
    ui.horizontal(|ui| {
        Plot::new("closed-e")
            .width(e_width)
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
        if has_u_r {
            Plot::new("closed-ur")
                .width(half)
                .height(h)
                .legend(Legend::default())
                .label_formatter(time_label(""))
                .y_axis_label("u_R")
                .show(ui, |p| {
                    let pts = animation::with_jumps(&c.t, &c.u_r, &c.resets_s, &run.u_r_at_resets);
                    p.line(
                        Line::new(
                            "u_R (the element's output, jumps at the resets)",
                            PlotPoints::from(pts),
                        )
                        .width(lw),
                    );
                    animation::marks(p, &frame, &c.resets_s, lw, |tr| {
                        let k = c.resets_s.partition_point(|&r| r < tr);
                        match run.u_r_at_resets.get(k) {
                            Some(&[_, after]) => after,
                            None => value_after(&c.t, &c.u_r, tr),
                        }
                    });
                });
        }
    });
    if c.x_reset.is_empty() {
        ui.label("No reset element: no resetting state to draw.");
        return frame;
    }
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
        let now = [
            sample_at(&c.t, &c.e, frame.cursor.t),
            sample_at(&c.t, &c.x_reset, frame.cursor.t),
        ];
        let size = egui::vec2(half, h);
        let ex = (&c.e[..], &c.x_reset[..]);
        animation::portrait(ui, "closed-portrait", size, ex, None, now, flash, lw);
    });
    frame
}
