//! |L_n|/|L_1|: how large the harmonics the describing function neglects are.

use egui_plot::{HLine, Legend};
use resetlab_core::design::HosidfOf;

use super::{Panel, View};
use crate::action::Action;
use crate::curves::{self, Curve};
use crate::plots::{freq_plot, YUnit};
use crate::state::Tab;
use crate::style;

pub struct NormalisedPanel;

impl Panel for NormalisedPanel {
    fn tab(&self) -> Tab {
        Tab::Normalised
    }

    fn title(&self) -> &'static str {
        "Normalised harmonics"
    }

    fn explain(&self) -> &'static str {
        "|Xn|/|X1| of the chosen part: the open loop by default, as fig:open_loop_norm. Below -40 dB the harmonics are negligible (the paper's rule of thumb).\nThe dip is at w_lb; the peaks near w_n/3, w_n/5 come from the plant resonance.\nTry: tune w_lb onto the 3rd-harmonic peak (set 2 of the paper)."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>) {
        let a = view.freq;
        let labels = a.normalised_labels();
        ui.horizontal(|ui| {
            ui.label("normalised harmonics of");
            let mut of = view.shared.norm_of;
            for (choice, label) in [
                (HosidfOf::OpenLoop, "open loop"),
                (HosidfOf::Cglp, "CgLp"),
                (HosidfOf::Element, "element"),
            ] {
                ui.radio_value(&mut of, choice, label);
            }
            if of != view.shared.norm_of {
                actions.push(Action::SetNormOf(of));
            }
        });
        ui.label(format!(
            "{} of the {} ({}): below the -40 dB line the harmonics are negligible (the paper's rule of thumb).",
            labels.ratio_axis().trim_end_matches(" (dB)"),
            labels.part,
            labels.basis
        ));
        if let Some(e) = &a.normalised_error {
            if !a.has_element {
                // Not a failure: a linear loop simply has no higher harmonics.
                ui.label(e);
                return;
            }
            super::error(ui, e);
            {
                ui.label("The element's harmonics do not need the whole design: choose \"element\" above, or change what the message names.");
            }
            return;
        }
        // Colour per harmonic (as in the Bode view), line style per design.
        let mut curves = Vec::new();
        for (prefix, k, fa) in view.designs() {
            let l = fa.normalised_labels();
            for (n, v) in &fa.normalised_db {
                curves.push(
                    Curve::new(
                        format!("{prefix}{}", l.ratio(*n)),
                        &fa.f_hz,
                        v,
                        style::harmonic_color(*n),
                    )
                    .style(style::design_style(k)),
                );
            }
        }
        let width = style::line_width(ui.ctx());
        freq_plot("normalised", YUnit::Db, labels.ratio_axis())
            .legend(Legend::default())
            .label_formatter(curves::curves_readout(&curves, "dB"))
            .show(ui, |p| {
                p.hline(
                    HLine::new("-40 dB (negligible below)", -40.0)
                        .color(egui::Color32::from_gray(90))
                        .width(0.75 * width),
                );
                style::freq_markers(p, &a.w_lb_hz, view.crossover_hz());
                curves::draw(p, &curves);
            });
    }

    fn csv(&self, view: &View<'_>) -> String {
        let a = view.freq;
        let l = a.normalised_labels();
        let series: Vec<(String, &[f64])> = a
            .normalised_db
            .iter()
            .map(|(n, v)| (format!("{} (dB)", l.ratio(*n)), v.as_slice()))
            .collect();
        let head = format!("{} of the {} ({})", l.ratio_axis(), l.part, l.basis);
        crate::export::freq_csv(&a.f_hz, &head, &series)
    }
}
