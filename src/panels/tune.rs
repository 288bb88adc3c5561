//! The tuning assistant: the Sec. 5 guideline as a job, its trace, and "Apply".

use resetlab_core::tune::TuneStep;

use super::{Panel, View};
use crate::action::Action;
use crate::state::Tab;
use crate::store::Needs;
use crate::tasks::TuneState;

pub struct TunePanel;

impl Panel for TunePanel {
    fn tab(&self) -> Tab {
        Tab::Tune
    }

    fn needs(&self, _ctx: &egui::Context) -> Needs {
        Needs {
            freq: true,
            ..Needs::default()
        }
    }

    fn title(&self) -> &'static str {
        "Tuning assistant"
    }

    fn explain(&self) -> &'static str {
        "The seven steps of Sec. 5, automated: psi(w_lb) = 0 exactly by the closed-form inverse of eq:w_lb, psi(w_c) < -85 deg, gamma by bisection on the DF margin.\nUnreachable requests stop with the limit that was hit.\nTry: ask for 80 deg and read the limit; then Apply a 45 deg design."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>) {
        ui.label("Sec. 5 guideline: lambda = -0.1, beta = 1; optimise omega_l and omega_ra (psi(omega_lb) = 0); lower beta, then lambda, until psi(omega_c) < -85 deg; pick gamma for the phase margin.");
        inputs(ui, view, actions);
        ui.horizontal(|ui| {
            if ui.button("Run tuning").clicked() {
                actions.push(Action::RunTuning);
            }
            if view.tune_running && ui.button("Stop").clicked() {
                actions.push(Action::StopTuning);
            }
            if !view.tune_running
                && matches!(view.tune, TuneState::Done(_))
                && ui
                    .button("Apply")
                    .on_hover_text("Load the tuned design into the sliders")
                    .clicked()
            {
                actions.push(Action::ApplyTuned);
            }
        });
        let trace: &[TuneStep] = match (view.tune_running, view.tune) {
            (true, _) => {
                let (fraction, message, trace) = match view.tune_status {
                    Some(s) => (s.fraction, s.message.as_str(), s.trace.as_slice()),
                    None => (0.0, "starting", &[][..]),
                };
                ui.add(egui::ProgressBar::new(fraction as f32).text(message));
                trace
            }
            (false, TuneState::Done(b)) => {
                let r = &b.1;
                ui.label(format!(
                    "Tuned: psi(omega_lb) = {:.2e} rad, psi(omega_c) = {:.2} deg, psi cost {:.3} deg, DF phase margin {:.2}°, low-frequency |L3|/|L1| {:.1} dB",
                    r.psi_at_w_lb_rad, r.psi_c_deg, r.psi_cost_deg, r.phase_margin_deg, r.low_freq_harmonic_db
                ));
                &r.trace
            }
            (false, TuneState::Failed(msg)) => {
                super::error(ui, msg);
                &[]
            }
            (false, TuneState::Idle) => &[],
        };
        egui::ScrollArea::vertical().show(ui, |ui| trace_grid(ui, trace));
    }

    fn csv(&self, view: &View<'_>) -> String {
        super::time_csv(view)
    }
}

/// The request: target ω_lb, crossover, phase margin; and the peak search that sets ω_lb.
fn inputs(ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>) {
    let mut inp = view.tune_inputs.clone();
    ui.add(
        egui::Slider::new(&mut inp.w_lb_hz, 0.05..=100.0)
            .logarithmic(true)
            .text("target ω_lb (Hz)"),
    )
    .on_hover_text("The frequency where the reset element must behave linearly");
    ui.add(
        egui::Slider::new(&mut inp.w_c_hz, 1.0..=5000.0)
            .logarithmic(true)
            .text("crossover ω_c (Hz)"),
    )
    .on_hover_text("Crossover frequency of the loop");
    ui.add(egui::Slider::new(&mut inp.pm_deg, 1.0..=89.0).text("phase margin (deg)"))
        .on_hover_text("Required first-harmonic (DF) phase margin");
    if inp != *view.tune_inputs {
        actions.push(Action::SetTuneInputs(inp));
    }
    ui.horizontal(|ui| {
        if ui
            .button("Locate 3rd-harmonic peak")
            .on_hover_text("Set the target omega_lb to the peak of the current design's open-loop |L3| (the paper's set 2 choice)")
            .clicked()
        {
            actions.push(Action::LocatePeak);
        }
        if view.locating_peak {
            ui.spinner();
            ui.label("locating the peak");
        }
    });
}

fn trace_grid(ui: &mut egui::Ui, trace: &[TuneStep]) {
    egui::Grid::new("trace").striped(true).show(ui, |ui| {
        for h in [
            "step",
            "λ",
            "β",
            "ω_l (Hz)",
            "ω_rα (Hz)",
            "γ",
            "psi cost (deg)",
            "psi(ω_c) (deg)",
            "PM (deg)",
        ] {
            ui.strong(h);
        }
        ui.end_row();
        for s in trace {
            ui.label(&s.step);
            ui.label(format!("{:.1}", s.lambda));
            ui.label(format!("{:.1}", s.beta));
            ui.label(format!("{:.4}", s.w_l_hz));
            ui.label(format!("{:.4}", s.w_ra_hz));
            ui.label(s.gamma.map(|g| format!("{g:.4}")).unwrap_or_default());
            ui.label(format!("{:.3}", s.psi_cost_deg));
            ui.label(format!("{:.2}", s.psi_c_deg));
            ui.label(
                s.phase_margin_deg
                    .map(|p| format!("{p:.2}"))
                    .unwrap_or_default(),
            );
            ui.end_row();
        }
    });
}
