//! The dashboard, the view on start: ψ(ω), the HOSIDF magnitudes n = 1, 3, 5, the closed-loop
//! e(t) with its resets, the element's resetting state against its base-linear twin, and one
//! panel of the user's choice, on one screen, resizable: the gaps between the plots are
//! splitters (`split`). The time response runs live: every new parameter set restarts the core's
//! resumable simulation, and its partial result is drawn each frame.
//!
//! The live run is `tasks::Live`, which also keeps what the closed-loop view needs (the
//! prediction of the one build, the simulated points), so both views share it; `plots` draws
//! the dashboard's plots, `split` the splitters.

mod plots;
mod split;

use egui::Rect;
use plots::{error_plot, harmonics_plot, normalised_plot, psi_plot, state_plot};
use split::{splitter, Moved, Splits, MIN_PX};

use super::{closed_loop, Panel, View};
use crate::action::Action;
use crate::state::Tab;
use crate::store::Needs;

/// Which panel the dashboard's last row shows (kept in egui's memory: a view's own choice).
fn extra_id() -> egui::Id {
    egui::Id::unique("dashboard-extra-closed-loop")
}

pub(super) fn extra_is_closed_loop(ctx: &egui::Context) -> bool {
    ctx.data(|d| d.get_temp::<bool>(extra_id()))
        .unwrap_or(false)
}

fn splitter_id(which: &str) -> egui::Id {
    egui::Id::unique(("dashboard-splitter", which))
}

pub struct DashboardPanel;

impl Panel for DashboardPanel {
    fn tab(&self) -> Tab {
        Tab::Dashboard
    }

    fn needs(&self, ctx: &egui::Context) -> Needs {
        Needs {
            live: true,
            // The last row draws the prediction or the normalised harmonics.
            prediction: extra_is_closed_loop(ctx),
            ..Needs::SWEEPS
        }
    }

    fn title(&self) -> &'static str {
        "Dashboard"
    }

    fn explain(&self) -> &'static str {
        "Everything at once: psi(w) with w_lb, the HOSIDF magnitudes n = 1, 3, 5, the closed-loop e(t) with its resets (red dots), the element's resetting state against its base-linear twin, and a panel of your choice.\nThe time response is simulated live: drag a slider and it restarts with the new parameters, drawn as it runs.\nTry: drag lambda and watch psi, |H_3| and e(t) move together.\nDrag the gaps between the plots to resize them; double-click a gap for the equal split again."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, _actions: &mut Vec<Action>) {
        let ctx = ui.ctx().clone();
        let gap = ui.spacing().item_spacing;
        // The two columns' and the three rows' space, gaps excluded (the last row's choice line
        // gets 28 points).
        let both_w = (ui.available_width() - gap.x).max(300.0);
        let rows_h = (ui.available_height() - 3.0 * gap.y - 28.0).max(300.0);
        let mut splits = Splits::load(&ctx);
        let before = splits;
        let (wl, wr) = splits.columns(both_w);
        let (h1, h2) = splits.rows(rows_h);
        // The curves are thinned to each plot's own width.
        let row1 = ui.horizontal(|ui| {
            psi_plot(ui, view, wl, h1);
            harmonics_plot(ui, view, wr, h1);
        });
        let row2 = ui.horizontal(|ui| {
            error_plot(ui, view, wl, h2, wl as usize);
            state_plot(ui, view, wr, h2, wr as usize);
        });
        let (row1, row2) = (row1.response.rect, row2.response.rect);
        let (left, top) = (row1.left(), row1.top());
        let right = left + both_w + gap.x;
        // Registered after the plots, so the splitters are on top where their grab areas overlap
        // the plots'. A double-click puts that splitter's dimension back to the equal split.
        let columns = Rect::from_x_y_ranges(left + wl..=left + wl + gap.x, top..=row2.bottom());
        let rows12 = Rect::from_x_y_ranges(left..=right, row1.bottom()..=row2.top());
        let rows23 = Rect::from_x_y_ranges(left..=right, row2.bottom()..=row2.bottom() + gap.y);
        let id = splitter_id;
        match splitter(ui, id("columns"), columns, true, "Resize the columns") {
            Some(Moved::To(x)) => splits.set_left(x - 0.5 * gap.x - left, both_w),
            Some(Moved::Reset) => splits.reset_columns(),
            None => {}
        }
        match splitter(ui, id("rows12"), rows12, false, "Resize rows 1 and 2") {
            Some(Moved::To(y)) => splits.set_row1_end(y - 0.5 * gap.y - top, rows_h),
            Some(Moved::Reset) => splits.reset_rows(),
            None => {}
        }
        match splitter(
            ui,
            id("rows23"),
            rows23,
            false,
            "Resize row 2 and the last row",
        ) {
            // Below row 1, its gap and row 2: half the next gap down is the splitter's centre.
            Some(Moved::To(y)) => splits.set_row2_end(y - 1.5 * gap.y - top, rows_h),
            Some(Moved::Reset) => splits.reset_rows(),
            None => {}
        }
        if splits != before {
            // This frame drew the old sizes; the next one draws the new.
            splits.store(&ctx);
            ctx.request_repaint();
        }
        let mut cl = extra_is_closed_loop(ui.ctx());
        ui.horizontal(|ui| {
            ui.label("Last row:");
            ui.radio_value(&mut cl, false, "normalised harmonics");
            ui.radio_value(&mut cl, true, "closed loop");
        });
        ui.ctx().data_mut(|d| d.insert_temp(extra_id(), cl));
        let h = ui.available_height().max(MIN_PX);
        if cl {
            closed_loop::plot(ui, view, "dash-closed-loop", h, true);
        } else {
            normalised_plot(ui, view, h);
        }
    }

    fn csv(&self, view: &View<'_>) -> String {
        match view.live.live_data() {
            Some(d) => {
                let mut out = String::from("t (s),e\n");
                for (t, e) in d.t.iter().zip(&d.e) {
                    out.push_str(&format!("{t},{e}\n"));
                }
                out
            }
            None => String::new(),
        }
    }
}
