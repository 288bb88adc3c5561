//! The dashboard, the view on start: ψ(ω), the HOSIDF magnitudes n = 1, 3, 5, the closed-loop
//! e(t) with its resets, the element's resetting state against its base-linear twin, and one
//! panel of the user's choice, on one screen. The time response runs live: every new parameter
//! set restarts the core's resumable simulation, and its partial result is drawn each frame.
//!
//! [`Live`] (in `live`) also keeps what the closed-loop view needs (the prediction of the one
//! build, the simulated points), so both views share it; `plots` draws the dashboard's plots.

mod live;
mod plots;

pub use live::Live;
use plots::{error_plot, harmonics_plot, normalised_plot, psi_plot, state_plot};

use super::{closed_loop, Panel, View};
use crate::action::Action;
use crate::state::Tab;

/// Which panel the dashboard's last row shows (kept in egui's memory: a view's own choice).
fn extra_id() -> egui::Id {
    egui::Id::unique("dashboard-extra-closed-loop")
}

fn extra_is_closed_loop(ctx: &egui::Context) -> bool {
    ctx.data(|d| d.get_temp::<bool>(extra_id()))
        .unwrap_or(false)
}

pub struct DashboardPanel;

impl Panel for DashboardPanel {
    fn tab(&self) -> Tab {
        Tab::Dashboard
    }

    fn title(&self) -> &'static str {
        "Dashboard"
    }

    fn explain(&self) -> &'static str {
        "Everything at once: psi(w) with w_lb, the HOSIDF magnitudes n = 1, 3, 5, the closed-loop e(t) with its resets (red dots), the element's resetting state against its base-linear twin, and a panel of your choice.\nThe time response is simulated live: drag a slider and it restarts with the new parameters, drawn as it runs.\nTry: drag lambda and watch psi, |H_3| and e(t) move together."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, _actions: &mut Vec<Action>) {
        let gap = ui.spacing().item_spacing;
        let w = ((ui.available_width() - gap.x) / 2.0).max(150.0);
        let rows_h = (ui.available_height() - 3.0 * gap.y - 28.0).max(300.0);
        let h = rows_h / 3.0;
        let columns = w as usize;
        ui.horizontal(|ui| {
            psi_plot(ui, view, w, h);
            harmonics_plot(ui, view, w, h);
        });
        ui.horizontal(|ui| {
            error_plot(ui, view, w, h, columns);
            state_plot(ui, view, w, h, columns);
        });
        let mut cl = extra_is_closed_loop(ui.ctx());
        ui.horizontal(|ui| {
            ui.label("Last row:");
            ui.radio_value(&mut cl, false, "normalised harmonics");
            ui.radio_value(&mut cl, true, "closed loop");
        });
        ui.ctx().data_mut(|d| d.insert_temp(extra_id(), cl));
        let h = ui.available_height().max(120.0);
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
