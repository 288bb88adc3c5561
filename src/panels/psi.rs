//! ψ(ω): where the reset does nothing (ω_lb).

use egui_plot::{HLine, Legend};

use super::{Panel, View};
use crate::action::Action;
use crate::curves::{self, Curve};
use crate::plots::{freq_plot, YUnit};
use crate::state::Tab;
use crate::style;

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
        // The exact ψ dark, the realised cascade's light blue; pinned designs by line style.
        let mut curves = Vec::new();
        for (prefix, k, fa) in view.designs() {
            if fa.psi_exact_deg.is_empty() {
                continue;
            }
            let line = style::design_style(k);
            curves.push(
                Curve::new(
                    format!("{prefix}{EXACT}"),
                    &fa.f_hz,
                    &fa.psi_exact_deg,
                    style::pseudo_color(ui.ctx()),
                )
                .style(line),
            );
            if k == 0 {
                curves.push(Curve::new(
                    CRONE,
                    &fa.f_hz,
                    &fa.psi_crone_deg,
                    style::REALISED_COLOR,
                ));
            }
        }
        let width = style::line_width(ui.ctx());
        freq_plot("psi", YUnit::Deg, AXIS)
            .legend(Legend::default())
            .label_formatter(curves::curves_readout(&curves, "°"))
            .show(ui, |p| {
                p.hline(HLine::new("ψ = 0", 0.0).width(0.75 * width));
                style::freq_markers(p, &a.w_lb_hz, view.crossover_hz());
                curves::draw(p, &curves);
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
