//! The HOSIDF Bode plot: magnitude and phase of the odd harmonics.

use egui_plot::{Legend, Plot};
use resetlab_core::design::HosidfOf;

use super::{Panel, View};
use crate::action::Action;
use crate::analysis::{FreqAnalysis, HARMONICS};
use crate::plots::{hz_axis, hz_label, log_line, DESIGN_COLORS};
use crate::state::Tab;

pub struct BodePanel;

impl Panel for BodePanel {
    fn tab(&self) -> Tab {
        Tab::Bode
    }

    fn title(&self) -> &'static str {
        "HOSIDF Bode"
    }

    fn explain(&self) -> &'static str {
        "HOSIDF: G1 = C(jwI-A)^-1 (I + j Theta_D) B + D, Gn = C(jnwI-A)^-1 j Theta_D B (odd n); the CgLp and open loop multiply by D(jnw) and L(jnw).\nThe first harmonic is the describing function; the others are what the DF neglects.\nTry: compare n = 3 of the FOSRE and the SOSRE presets below 10 Hz (pin one of them)."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>) {
        let shared = view.shared;
        ui.horizontal(|ui| {
            ui.label("HOSIDF of");
            let mut of = shared.of;
            for (choice, label) in [
                (HosidfOf::Element, "element"),
                (HosidfOf::Cglp, "CgLp"),
                (HosidfOf::OpenLoop, "open loop"),
            ] {
                ui.radio_value(&mut of, choice, label);
            }
            if of != shared.of {
                actions.push(Action::SetOf(of));
            }
            ui.separator();
            let mut shown = shared.harmonics;
            for (i, n) in HARMONICS.iter().enumerate() {
                ui.checkbox(&mut shown[i], format!("n = {n}"));
            }
            if shown != shared.harmonics {
                actions.push(Action::SetHarmonics(shown));
            }
        });
        let a = view.freq;
        let labels = a.bode_labels();
        ui.label(format!("HOSIDF: {}", labels.title));
        if a.of_used != shared.of && a.has_element {
            ui.label(format!(
                "(this design has no {}: the {} is shown)",
                crate::analysis::part_name(shared.of).0,
                labels.part
            ));
        }
        if let Some(e) = &a.harmonics_error {
            super::error(ui, e);
            ui.label(
                "ψ and the element's HOSIDF do not need the whole design: choose \"element\" above, or change what the message names.",
            );
            return;
        }
        let h = (ui.available_height() / 2.0 - 10.0).max(100.0);
        let link = ui.scope_id().with("bode-x");
        let show = |n: usize| {
            HARMONICS
                .iter()
                .position(|&k| k == n)
                .is_some_and(|i| shared.harmonics[i])
        };
        let styles = [
            egui_plot::LineStyle::Solid,
            egui_plot::LineStyle::dashed_loose(),
            egui_plot::LineStyle::dotted_dense(),
            egui_plot::LineStyle::dashed_dense(),
        ];
        let curves = |p: &mut egui_plot::PlotUi<'_>, magnitude: bool| {
            let mut all: Vec<(&str, egui::Color32, &FreqAnalysis)> =
                vec![("current", DESIGN_COLORS[0], view.freq)];
            all.extend(view.pins());
            for (name, color, fa) in all {
                let l = fa.bode_labels();
                for (k, (n, mag, ph)) in fa.harmonics.iter().enumerate() {
                    if show(*n) {
                        let y = if magnitude { mag } else { ph };
                        p.line(
                            log_line(format!("{name} {}", l.series(*n)), &fa.f_hz, y)
                                .color(color)
                                .style(styles[k % styles.len()]),
                        );
                    }
                }
            }
        };
        Plot::new("bode-mag")
            .height(h)
            .legend(Legend::default())
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .x_axis_formatter(hz_axis)
            .label_formatter(hz_label("dB"))
            .y_axis_label(format!("|{}_n| (dB)", labels.symbol))
            .show(ui, |p| curves(p, true));
        Plot::new("bode-phase")
            .height(h)
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .x_axis_formatter(hz_axis)
            .label_formatter(hz_label("°"))
            .y_axis_label(format!("∠{}_n (deg)", labels.symbol))
            .show(ui, |p| curves(p, false));
    }

    fn csv(&self, view: &View<'_>) -> String {
        let a = view.freq;
        let l = a.bode_labels();
        let mut series: Vec<(String, &[f64])> = Vec::new();
        for (n, m, p) in &a.harmonics {
            series.push((format!("|{}| (dB)", l.series(*n)), m));
            series.push((format!("arg {} (deg)", l.series(*n)), p));
        }
        crate::export::freq_csv(&a.f_hz, &format!("value: {}", l.title), &series)
    }
}
