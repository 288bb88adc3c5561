//! The element alone: r = sin(ωt) into the reset element (e = r), its output u with the jumps
//! beside the base-linear output (A_ρ = I), the resetting state, and the phase portrait e against
//! the resetting state where the jumps show as vertical strokes.

use std::sync::Arc;

use egui_plot::{Legend, Plot, Points};
use resetlab_core::element::ResetElement;
use resetlab_core::hosidf::harmonics_at;
use resetlab_core::sim::{simulate_open_loop, Reference, ResetLaw, SimOptions, SimResult};
use resetlab_core::units::hz_to_rad_s;

use super::{Panel, View};
use crate::action::Action;
use crate::animation::{self, sample_at};
use crate::plots::time_line;
use crate::state::{SharedState, Tab};
use crate::store::Needs;

pub struct ElementPanel;

/// The two runs of the element: with its reset and with A_ρ = I (linear).
pub struct ElementRuns {
    pub reset: SimResult,
    pub linear: SimResult,
    /// The element's first harmonic at the input frequency: (|G₁|, ∠G₁ in degrees).
    pub df: (f64, f64),
}

/// The same element without reset: A_ρ = I.
pub fn base_linear(el: &ResetElement) -> ResetElement {
    let mut lin = el.clone();
    lin.a_rho.fill_with_identity();
    lin
}

/// Simulate the element of `shared` alone for its input frequency and amplitude.
pub fn element_runs(shared: &SharedState) -> Result<ElementRuns, String> {
    let el = shared
        .design
        .build_element_only()
        .map_err(|e| e.to_string())?;
    let sim = &shared.sim;
    let w = hz_to_rad_s(sim.freq_hz);
    let reference = Reference::sine(sim.amplitude, w).map_err(|e| e.to_string())?;
    let periods = sim.periods.clamp(1.0, 20.0);
    let mut opts = SimOptions::new(reference, periods / sim.freq_hz, ResetLaw::Exact);
    opts.samples = 2000;
    opts.max_resets = 10_000;
    let reset = simulate_open_loop(&el, &opts).map_err(|e| e.to_string())?;
    let linear = simulate_open_loop(&base_linear(&el), &opts).map_err(|e| e.to_string())?;
    let g1 = harmonics_at(&el, w, &[1])
        .map_err(|e| e.to_string())?
        .first()
        .copied()
        .unwrap_or_default();
    Ok(ElementRuns {
        reset,
        linear,
        df: (g1.norm(), g1.arg().to_degrees()),
    })
}

/// The runs of the current element, computed once per element and input (kept in egui's memory).
fn cached_runs(ui: &egui::Ui, shared: &SharedState) -> Arc<Result<ElementRuns, String>> {
    let key = serde_json::to_string(&(&shared.design.element, &shared.sim)).unwrap_or_default();
    let id = egui::Id::unique("element-runs");
    let hit = ui.ctx().data(|d| {
        d.get_temp::<(String, Arc<Result<ElementRuns, String>>)>(id)
            .filter(|(k, _)| *k == key)
            .map(|(_, r)| r)
    });
    hit.unwrap_or_else(|| {
        let runs = Arc::new(element_runs(shared));
        ui.ctx()
            .data_mut(|d| d.insert_temp(id, (key, runs.clone())));
        runs
    })
}

/// The plot line width chosen in the presentation bar.
fn width(ui: &egui::Ui) -> f32 {
    crate::style::line_width(ui.ctx())
}

impl Panel for ElementPanel {
    fn tab(&self) -> Tab {
        Tab::Element
    }

    fn needs(&self, _ctx: &egui::Context) -> Needs {
        Needs {
            freq: true,
            ..Needs::default()
        }
    }

    fn title(&self) -> &'static str {
        "Element alone"
    }

    fn explain(&self) -> &'static str {
        "The reset element alone, driven by e = A sin(2πft) (the side panel's simulation frequency and amplitude): \
u is its output with the jumps at the zero crossings of e (red dots), beside the base-linear output (A_ρ = I, no reset). \
The phase portrait plots the resetting state against e: a reset is a vertical stroke at e = 0.\n\
Try: the Clegg integrator (its DF phase is −38.1° at every frequency), then lower γ of a FORE."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, _actions: &mut Vec<Action>) {
        let shared = view.shared;
        if shared.design.element.is_none() {
            ui.label("This design has no reset element (a PID): choose an element type.");
            return;
        }
        let runs = cached_runs(ui, shared);
        let r = match runs.as_ref() {
            Ok(r) => r,
            Err(e) => return super::error(ui, e),
        };
        let lw = width(ui);
        let (mag, ph) = r.df;
        ui.label(format!(
            "e = {} sin(2π·{} t) into the {} element: {} resets; first harmonic G₁ = {mag:.4} ∠ {ph:.1}° (base-linear: no jumps)",
            shared.sim.amplitude,
            shared.sim.freq_hz,
            shared.design.element.as_ref().map(|e| e.kind_name()).unwrap_or(""),
            r.reset.signals.resets_s.len(),
        ));
        let c = &r.reset.signals;
        let period = 1.0 / shared.sim.freq_hz;
        let t_end = c.t.last().copied().unwrap_or(period);
        let frame = animation::controls(ui, "element-cursor", t_end, period, &c.resets_s);
        let flash = !frame.flashing.is_empty();
        let t_now = frame.cursor.t;
        let (e_now, x_now) = (
            sample_at(&c.t, &c.e, t_now),
            sample_at(&c.t, &c.x_reset, t_now),
        );
        let h = (ui.available_height() / 2.0 - 12.0).max(120.0);
        Plot::new("element-u")
            .height(h)
            .legend(Legend::default())
            .x_axis_label("t (s)")
            .show(ui, |p| {
                p.line(time_line("e (input)", &c.t, &c.e).width(lw));
                p.line(time_line("u (output, with reset)", &c.t, &c.u).width(lw));
                p.line(
                    time_line(
                        "u base-linear (A_ρ = I)",
                        &r.linear.signals.t,
                        &r.linear.signals.u,
                    )
                    .width(lw)
                    .style(egui_plot::LineStyle::dashed_loose()),
                );
                let marks: Vec<[f64; 2]> = c.resets_s.iter().map(|&t| [t, 0.0]).collect();
                p.points(
                    Points::new("resets", marks)
                        .radius(3.0)
                        .color(egui::Color32::RED),
                );
                animation::marks(p, &frame, &c.resets_s, lw, |_| 0.0);
            });
        let half = (ui.available_width() / 2.0 - 8.0).max(100.0);
        ui.horizontal(|ui| {
            Plot::new("element-x")
                .width(half)
                .height(h)
                .legend(Legend::default())
                .x_axis_label("t (s)")
                .show(ui, |p| {
                    p.line(time_line("resetting state", &c.t, &c.x_reset).width(lw));
                    p.line(
                        time_line(
                            "resetting state, base-linear",
                            &r.linear.signals.t,
                            &r.linear.signals.x_reset,
                        )
                        .width(lw)
                        .style(egui_plot::LineStyle::dashed_loose()),
                    );
                    animation::marks(p, &frame, &c.resets_s, lw, |tr| {
                        animation::value_after(&c.t, &c.x_reset, tr)
                    });
                });
            let size = egui::vec2(half, h);
            let ex = (&c.e[..], &c.x_reset[..]);
            let twin = Some((&r.linear.signals.e[..], &r.linear.signals.x_reset[..]));
            let now = [e_now, x_now];
            animation::portrait(ui, "element-portrait", size, ex, twin, now, flash, lw);
        });
    }

    fn csv(&self, view: &View<'_>) -> String {
        let Ok(r) = element_runs(view.shared) else {
            return String::new();
        };
        let c = &r.reset.signals;
        let mut out = String::from("t (s),e,u,u base-linear,resetting state\n");
        for i in 0..c.t.len() {
            let x = c.x_reset.get(i).copied().unwrap_or(f64::NAN);
            let ul = r.linear.signals.u.get(i).copied().unwrap_or(f64::NAN);
            out.push_str(&format!("{},{},{},{},{}\n", c.t[i], c.e[i], c.u[i], ul, x));
        }
        out
    }
}
