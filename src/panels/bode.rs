//! The HOSIDF Bode plot: magnitude and phase of the odd harmonics.

use egui_plot::{Legend, PlotPoints, PlotUi, Points};
use resetlab_core::design::HosidfOf;

use super::{Panel, View};
use crate::action::Action;
use crate::analysis::{PlantCurves, HARMONICS};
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
            if view.plant.is_some() {
                ui.separator();
                plant_toggle(ui);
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
        let (mut mag, mut phase) = (curves(true), curves(false));
        if let Some(c) = &a.data_band_hz {
            ui.label(format!(
                "The loop holds measured data ({:.4} … {:.4} Hz): the curves span {:.4} … {:.4} Hz, where every harmonic up to n = {} lies inside it (nothing is extrapolated).",
                c.0,
                c.1,
                a.f_hz.first().copied().unwrap_or(0.0),
                a.f_hz.last().copied().unwrap_or(0.0),
                HARMONICS[HARMONICS.len() - 1]
            ));
        }
        let plant = view.plant.filter(|_| plant_shown(ui.ctx()));
        if let Some(p) = plant {
            ui.label(plant_caption(p));
            if let Some(m) = &p.model {
                mag.push(Curve::new(&m.name, &m.f_hz, &m.db, style::LINEAR_COLOR));
                phase.push(Curve::new(&m.name, &m.f_hz, &m.deg, style::LINEAR_COLOR));
            }
        }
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
                draw_data(p, plant, true);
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
            draw_data(p, plant, false);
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

fn plant_toggle_id() -> egui::Id {
    egui::Id::unique("bode-plant-data")
}

/// Whether the plant and its data are drawn (on until unticked).
fn plant_shown(ctx: &egui::Context) -> bool {
    ctx.data(|d| d.get_temp(plant_toggle_id())).unwrap_or(true)
}

/// "plant data": draw the plant G, its model and its measured variations, beside the harmonics.
fn plant_toggle(ui: &mut egui::Ui) {
    let mut on = plant_shown(ui.ctx());
    let tip = "the plant G alone beside the harmonics: each measured variation as points, the \
plant's model (typed or fitted) as the green curve";
    if ui
        .checkbox(&mut on, "plant data")
        .on_hover_text(tip)
        .changed()
    {
        ui.ctx().data_mut(|d| d.insert_temp(plant_toggle_id(), on));
    }
}

/// What the plant's points and curve are.
fn plant_caption(p: &PlantCurves) -> String {
    let data: Vec<String> = (p.data.iter())
        .map(|d| {
            let band = match (d.f_hz.first(), d.f_hz.last()) {
                (Some(a), Some(b)) => format!(", {a} … {b} Hz"),
                _ => String::new(),
            };
            format!("{} ({} points{band})", d.name, d.f_hz.len())
        })
        .collect();
    let model = match &p.model {
        Some(m) => format!("; {}: the plant's model, the green curve", m.name),
        None => "; the plant is this data".to_string(),
    };
    format!("plant data |G|, ∠G as points: {}{model}", data.join(", "))
}

/// The measured variations' points (magnitude or phase), one colour each.
fn draw_data(p: &mut PlotUi<'_>, plant: Option<&PlantCurves>, magnitude: bool) {
    let Some(plant) = plant else {
        return;
    };
    for (k, d) in plant.data.iter().enumerate() {
        let y = if magnitude { &d.db } else { &d.deg };
        let pts = curves::log_points(&d.f_hz, y);
        p.points(
            Points::new(format!("G data: {}", d.name), PlotPoints::from(pts))
                .radius(1.5)
                .color(style::data_color(k)),
        );
    }
}
