//! The side panel: preset, element, loop and simulation settings, share/export, comparison.
//! It edits copies and returns [`Action`]s; the app applies them.

use resetlab_core::design::Design;
use resetlab_core::sim::ResetLaw;

use crate::action::Action;
use crate::state::{AppState, SharedState, MAX_PINNED};

const SAVE_SHORTCUT: egui::KeyboardShortcut =
    egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::S);
const OPEN_SHORTCUT: egui::KeyboardShortcut =
    egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::O);

/// The side panel's own state between frames: the paste box.
#[derive(Default)]
pub struct Controls {
    pub paste: String,
}

impl Controls {
    /// The side panel on the left of `ui`, scrolled; what the user asked for.
    pub fn panel(
        &mut self,
        ui: &mut egui::Ui,
        state: &AppState,
        notice: Option<&str>,
    ) -> Vec<Action> {
        let mut actions = Vec::new();
        egui::Panel::left("controls")
            .min_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| actions = self.show(ui, state, notice));
            });
        actions
    }

    /// Draw the panel for `state` (and the last notice); what the user asked for.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        state: &AppState,
        notice: Option<&str>,
    ) -> Vec<Action> {
        let mut actions = Vec::new();
        ui.heading("resetlab");
        preset_choice(ui, &state.shared, &mut actions);
        ui.separator();
        let mut design = state.shared.design.clone();
        let general = design.loop_.is_some();
        let mut changed = crate::sliders::element_type_combo(ui, &mut design);
        if changed && general {
            // A general loop carries its lead as a factor of C_pos: never a `cglp` beside it.
            design.cglp = None;
        }
        match &mut design.element {
            Some(el) => changed |= crate::sliders::element_sliders(ui, el),
            None if general => {
                ui.label("No reset element: R = 1 in the general loop.");
            }
            None => {
                ui.label("Linear controller (PID): no reset element.");
            }
        }
        if general {
            // α, ω_f and ω_c belong to the paper's loop; a general loop's are its blocks.
            ui.label(
                "A general loop: its blocks and its crossover rule are edited in the Loop view.",
            );
        } else {
            changed |= crate::sliders::loop_sliders(ui, &mut design);
        }
        if changed {
            actions.push(Action::EditDesign(Box::new(design)));
        }
        ui.separator();
        simulation(ui, &state.shared, &mut actions);
        ui.separator();
        self.share_and_export(ui, state.show_explain, notice, &mut actions);
        ui.separator();
        compare(ui, &state.pinned, &mut actions);
        actions
    }

    fn share_and_export(
        &mut self,
        ui: &mut egui::Ui,
        show_explain: bool,
        notice: Option<&str>,
        actions: &mut Vec<Action>,
    ) {
        ui.label("Share and export");
        // Ctrl+S / Ctrl+O (Cmd on macOS); eframe keeps the browser from taking them on the web.
        let (save_key, open_key) = ui.ctx().input_mut(|i| {
            (
                i.consume_shortcut(&SAVE_SHORTCUT),
                i.consume_shortcut(&OPEN_SHORTCUT),
            )
        });
        ui.horizontal_wrapped(|ui| {
            let buttons = [
                (
                    "Copy link",
                    "Copy a link that restores this design and view exactly",
                    Action::CopyLink,
                ),
                (
                    "Export CSV",
                    "Every series of the current plot, with units in the header",
                    Action::ExportCsv,
                ),
                (
                    "Export PNG",
                    "The current plot as a PNG image",
                    Action::ExportPng,
                ),
            ];
            for (label, tip, action) in buttons {
                if ui.button(label).on_hover_text(tip).clicked() {
                    actions.push(action);
                }
            }
            if ui
                .button("Save design JSON")
                .on_hover_text(
                    "The design in the CLI's schema (resetlab ... --design FILE); Ctrl+S",
                )
                .clicked()
                || save_key
            {
                actions.push(Action::SaveDesign);
            }
        });
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Open design JSON...")
                .on_hover_text(
                    "Choose a design JSON file (the CLI's schema); Ctrl+O; or drop one on the window",
                )
                .clicked()
                || open_key
            {
                actions.push(Action::OpenDialog);
            }
        });
        ui.collapsing("Paste a design JSON or a link", |ui| {
            ui.add(
                egui::TextEdit::multiline(&mut self.paste)
                    .desired_rows(4)
                    .hint_text("a design JSON, or a link made with Copy link"),
            );
            if ui.button("Load").clicked() {
                actions.push(Action::LoadPasted(self.paste.clone()));
            }
        });
        if let Some(n) = notice {
            ui.label(n);
        }
        let mut explain = show_explain;
        if ui.checkbox(&mut explain, "Explain the plots").changed() {
            actions.push(Action::SetShowExplain(explain));
        }
    }
}

fn preset_choice(ui: &mut egui::Ui, shared: &SharedState, actions: &mut Vec<Action>) {
    egui::ComboBox::from_label("Preset")
        .selected_text(&shared.preset_name)
        .show_ui(ui, |ui| {
            // Every preset: the paper's loops, then the general loops (toolbox, PCI, shaped CI).
            for (name, desc) in resetlab_core::presets::all() {
                if ui
                    .selectable_label(shared.preset_name == *name, *name)
                    .on_hover_text(*desc)
                    .clicked()
                {
                    actions.push(Action::LoadPreset(name.to_string()));
                }
            }
        });
    if ui
        .button("Reset to preset")
        .on_hover_text("Discard the slider changes and reload the preset")
        .clicked()
    {
        actions.push(Action::LoadPreset(shared.preset_name.clone()));
    }
}

fn simulation(ui: &mut egui::Ui, shared: &SharedState, actions: &mut Vec<Action>) {
    ui.label("Simulation");
    let mut sim = shared.sim.clone();
    ui.add(
        egui::Slider::new(&mut sim.freq_hz, crate::analysis::SIM_FREQ_HZ)
            .logarithmic(true)
            .text("reference frequency (Hz)"),
    )
    .on_hover_text("Frequency of the sine reference r(t) = A sin(2πft)");
    ui.add(egui::Slider::new(&mut sim.amplitude, crate::analysis::SIM_AMPLITUDE).text("amplitude"))
        .on_hover_text("Amplitude A of the sine reference");
    ui.add(
        egui::Slider::new(&mut sim.periods, crate::analysis::SIM_PERIODS).text("periods simulated"),
    )
    .on_hover_text("Simulated time in reference periods; metrics use the second half");
    egui::ComboBox::from_label("reset law")
        .selected_text(sim.law.label())
        .show_ui(ui, |ui| {
            for law in ResetLaw::OFFERED {
                ui.selectable_value(&mut sim.law, law, law.label());
            }
        });
    crate::lessons::law_slider(ui, &mut sim.law);
    if sim != shared.sim {
        actions.push(Action::EditSim(sim));
    }
}

fn compare(ui: &mut egui::Ui, pinned: &[(String, Design)], actions: &mut Vec<Action>) {
    ui.label("Compare");
    ui.horizontal(|ui| {
        if ui
            .add_enabled(pinned.len() < MAX_PINNED, egui::Button::new("Pin design"))
            .on_hover_text("Keep the current design as a reference curve (up to 3)")
            .clicked()
        {
            actions.push(Action::Pin);
        }
        if ui.button("Clear pins").clicked() {
            actions.push(Action::ClearPins);
        }
    });
    // The plots tell the designs apart by line style (the colours are the harmonics'): the
    // list shows each design's.
    let width = crate::style::line_width(ui.ctx());
    if !pinned.is_empty() {
        ui.horizontal(|ui| {
            crate::style::line_sample(ui, crate::style::design_style(0), width);
            ui.label("current design");
        });
    }
    for (i, (name, _)) in pinned.iter().enumerate() {
        ui.horizontal(|ui| {
            crate::style::line_sample(ui, crate::style::design_style(i + 1), width);
            ui.label(name);
        });
    }
}
