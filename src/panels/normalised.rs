//! |L_n|/|L_1|: how large the harmonics the describing function neglects are.

use egui_plot::{HLine, Legend, Plot};

use super::{Panel, View};
use crate::action::Action;
use crate::plots::{hz_axis, hz_label, log_line};
use crate::state::Tab;

pub struct NormalisedPanel;

impl Panel for NormalisedPanel {
    fn tab(&self) -> Tab {
        Tab::Normalised
    }

    fn title(&self) -> &'static str {
        "Normalised harmonics"
    }

    fn explain(&self) -> &'static str {
        "|Ln|/|L1| of the open loop (fig:open_loop_norm). Below -40 dB the harmonics are negligible (the paper's rule of thumb).\nThe dip is at w_lb; the peaks near w_n/3, w_n/5 come from the plant resonance.\nTry: tune w_lb onto the 3rd-harmonic peak (set 2 of the paper)."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, _actions: &mut Vec<Action>) {
        let a = view.freq;
        ui.label("|L_n|/|L_1|: below the -40 dB line the harmonics are negligible (the paper's rule of thumb).");
        Plot::new("normalised")
            .legend(Legend::default())
            .x_axis_formatter(hz_axis)
            .label_formatter(hz_label("dB"))
            .y_axis_label("|G_n|/|G_1| (dB)")
            .show(ui, |p| {
                p.hline(HLine::new("-40 dB", -40.0));
                for (n, v) in &a.normalised_db {
                    p.line(log_line(format!("n = {n}"), &a.f_hz, v));
                }
                for (name, color, pa) in view.pins() {
                    for (n, v) in &pa.normalised_db {
                        p.line(log_line(format!("{name} n = {n}"), &pa.f_hz, v).color(color));
                    }
                }
            });
    }

    fn csv(&self, view: &View<'_>) -> String {
        let a = view.freq;
        let series: Vec<(String, &[f64])> = a
            .normalised_db
            .iter()
            .map(|(n, v)| (format!("n={n}"), v.as_slice()))
            .collect();
        crate::export::freq_csv(&a.f_hz, "|Ln|/|L1| (dB)", &series)
    }
}
