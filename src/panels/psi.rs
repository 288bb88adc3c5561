//! ψ(ω): where the reset does nothing (ω_lb).

use egui_plot::{HLine, Legend, Plot, VLine};

use super::{Panel, View};
use crate::action::Action;
use crate::plots::{hz_axis, hz_label, log_line, DESIGN_COLORS};
use crate::state::Tab;

pub struct PsiPanel;

/// The view's quantity (title, axis, legend and CSV names from here only).
const QUANTITY: &str = "ψ(ω) = arg X2/E of the base-linear reset element";
const AXIS: &str = "ψ (deg)";
const EXACT: &str = "ψ exact (the fractional operator itself)";
const CRONE: &str = "ψ CRONE (the realised cascade)";

impl Panel for PsiPanel {
    fn tab(&self) -> Tab {
        Tab::Psi
    }

    fn title(&self) -> &'static str {
        "ψ(ω)"
    }

    fn explain(&self) -> &'static str {
        "psi(w) = arg X2(jw)/E(jw) with no reset (Remark 1). FOSRE: X2/E = 1/(s + 2 beta w_ra + w_ra^2 (s/w_l+1)^lambda).\nWhere psi = 0 (w_lb, eq:w_lb) the reset has no effect and the higher harmonics vanish.\nTry: move lambda towards -1 (psi leaves 0 at low frequency) or raise w_l (psi flattens below w_lb)."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, _actions: &mut Vec<Action>) {
        let a = view.freq;
        ui.label(format!("{QUANTITY}: the reset does nothing where ψ = 0 (ω_lb); the closer ψ is to 0, the smaller the harmonics."));
        if let Some(e) = &a.build_error {
            ui.colored_label(
                egui::Color32::from_rgb(200, 120, 0),
                format!("ψ needs only the element; the rest of the design does not build: {e}"),
            );
        }
        if a.psi_exact_deg.is_empty() {
            ui.label("This design has no single resetting state: ψ is undefined.");
            return;
        }
        Plot::new("psi")
            .legend(Legend::default())
            .x_axis_formatter(hz_axis)
            .label_formatter(hz_label("°"))
            .y_axis_label(AXIS)
            .show(ui, |p| {
                p.hline(HLine::new("ψ = 0", 0.0));
                for f in &a.w_lb_hz {
                    p.vline(VLine::new(format!("ω_lb = {f:.3} Hz"), f.log10()));
                }
                p.line(log_line(EXACT, &a.f_hz, &a.psi_exact_deg).color(DESIGN_COLORS[0]));
                p.line(
                    log_line(CRONE, &a.f_hz, &a.psi_crone_deg)
                        .color(DESIGN_COLORS[0])
                        .style(egui_plot::LineStyle::dashed_dense()),
                );
                for (name, color, pa) in view.pins() {
                    if !pa.psi_exact_deg.is_empty() {
                        p.line(log_line(name, &pa.f_hz, &pa.psi_exact_deg).color(color));
                    }
                }
            });
    }

    fn csv(&self, view: &View<'_>) -> String {
        let a = view.freq;
        crate::export::freq_csv(
            &a.f_hz,
            &format!("{AXIS}: {QUANTITY}"),
            &[
                (EXACT.into(), &a.psi_exact_deg),
                (CRONE.into(), &a.psi_crone_deg),
            ],
        )
    }
}
