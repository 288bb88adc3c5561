//! The HOSIDF Bode plot: magnitude and phase of the odd harmonics.

use egui_plot::Legend;
use resetlab_core::design::HosidfOf;

use super::{Panel, View};
use crate::action::Action;
use crate::analysis::HARMONICS;
use crate::curves::{self, Curve};
use crate::plots::{freq_plot, YUnit};
use crate::state::Tab;
use crate::style;

pub struct BodePanel;

/// Both plots' y-axis width, so that their linked frequency axes line up.
const Y_AXIS_WIDTH: f32 = 44.0;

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
        // Colour per harmonic, line style per design (the current one solid).
        let curves = |magnitude: bool| -> Vec<Curve> {
            let mut out = Vec::new();
            for (prefix, k, fa) in view.designs() {
                let l = fa.bode_labels();
                for (n, mag, ph) in fa.harmonics.iter().filter(|(n, ..)| show(*n)) {
                    let y = if magnitude { mag } else { ph };
                    out.push(
                        Curve::new(
                            format!("{prefix}{}", l.series(*n)),
                            &fa.f_hz,
                            y,
                            style::harmonic_color(*n),
                        )
                        .style(style::design_style(k)),
                    );
                }
            }
            out
        };
        let (mag, phase) = (curves(true), curves(false));
        let w_c = view.crossover_hz();
        freq_plot("bode-mag", YUnit::Db, format!("|{}_n| (dB)", labels.symbol))
            .height(h)
            .y_axis_min_width(Y_AXIS_WIDTH)
            .legend(Legend::default())
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .label_formatter(curves::curves_readout(&mag, "dB"))
            .show(ui, |p| {
                style::freq_markers(p, &a.w_lb_hz, w_c);
                curves::draw(p, &mag);
            });
        freq_plot(
            "bode-phase",
            YUnit::Deg,
            format!("∠{}_n (deg)", labels.symbol),
        )
        .height(h)
        .y_axis_min_width(Y_AXIS_WIDTH)
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        .label_formatter(curves::curves_readout(&phase, "°"))
        .show(ui, |p| {
            style::freq_markers(p, &a.w_lb_hz, w_c);
            curves::draw(p, &phase);
        });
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
