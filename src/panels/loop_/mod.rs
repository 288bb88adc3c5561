//! The loop: its block diagram (docs/conventions.md, "The general loop": e = r − y, v = C_pre e,
//! the reset element R driven by v and reset when q = C_s v crosses zero,
//! u = C_pos (u_R + C_par v), y = G u) and, for a version-2 design, the editor of its blocks.
//!
//! A version-1 design is the paper's loop (C_pre = C_s = 1, C_par = 0,
//! C_pos = k_p · PID · lead · LPF), shown read-only with the button that makes it a general loop
//! (`Design::to_general`, sent as an `EditDesign` like every other edit). The diagram is in
//! `diagram`, what its boxes say in `text`, the block editor in `editor`. The view reads only
//! the design and its build; the reset element stays in the side panel.

mod cs;
mod diagram;
mod editor;
mod plant;
mod text;

use resetlab_core::design::{BuiltDesign, Design, HosidfOf};
use resetlab_core::units::hz_to_rad_s;

use plant::PlantInfo;

use super::{Panel, View};
use crate::action::Action;
use crate::state::{SharedState, Tab};
use crate::store::Needs;

pub struct LoopPanel;

/// A block of the general loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlockId {
    Pre,
    Trigger,
    Reset,
    Par,
    Pos,
    Plant,
}

impl BlockId {
    /// The block's symbol.
    pub fn name(self) -> &'static str {
        match self {
            BlockId::Pre => "C_pre",
            BlockId::Trigger => "C_s",
            BlockId::Reset => "R",
            BlockId::Par => "C_par",
            BlockId::Pos => "C_pos",
            BlockId::Plant => "G",
        }
    }

    /// The title of its box.
    pub fn header(self) -> &'static str {
        match self {
            BlockId::Trigger => "C_s (trigger)",
            BlockId::Reset => "R (reset)",
            BlockId::Plant => "G (plant)",
            other => other.name(),
        }
    }

    /// What it does in the loop.
    pub fn role(self) -> &'static str {
        match self {
            BlockId::Pre => "v = C_pre e, before the reset element, its trigger and C_par",
            BlockId::Trigger => {
                "the trigger (shaping filter): R resets when q = C_s v crosses zero; R's state \
still integrates v"
            }
            BlockId::Reset => "the reset element, driven by v",
            BlockId::Par => "the parallel path: u = C_pos (u_R + C_par v)",
            BlockId::Pos => "after the element and the parallel path; the crossover rule scales it",
            BlockId::Plant => "the plant: y = G u",
        }
    }
}

fn selected_id() -> egui::Id {
    egui::Id::unique("loop-selected-block")
}

/// The block being edited (C_pos until another is clicked).
fn selected(ctx: &egui::Context) -> BlockId {
    ctx.data(|d| d.get_temp::<BlockId>(selected_id()))
        .unwrap_or(BlockId::Pos)
}

/// Why the last "Edit as a general loop" failed, with the design it failed for.
fn convert_error_id() -> egui::Id {
    egui::Id::unique("loop-convert-error")
}

impl Panel for LoopPanel {
    fn tab(&self) -> Tab {
        Tab::Loop
    }

    fn title(&self) -> &'static str {
        "Loop"
    }

    fn explain(&self) -> &'static str {
        "The loop as a block diagram: e = r − y, v = C_pre e; the reset element R is driven by v and reset when \
q = C_s v crosses zero (the dashed trigger path); u = C_pos (u_R + C_par v); y = G u. Each box lists its factors; \
hover for their values, click to edit one.\n\
A version-1 design is the paper's loop (C_pre = C_s = 1, C_par = 0, C_pos = k_p · PID · lead · LPF), shown \
read-only: \"Edit as a general loop\" writes the same loop as blocks (every view gives the same numbers) and \
makes them editable. The reset element stays in the side panel.\n\
Try: edit the paper's loop as a general loop, then add a lead/lag to C_s: the resets move, the phase margin changes."
    }

    fn needs(&self, _ctx: &egui::Context) -> Needs {
        // The design and its build (its rules' k_p and α); the sweeps give the build's error.
        Needs {
            freq: true,
            ..Needs::default()
        }
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>) {
        if let Some(e) = &view.freq.build_error {
            super::error(ui, e);
        }
        let info = PlantInfo {
            fit: view.plant_fit,
            variations: view.variations,
        };
        let cs = cs::CsInfo {
            status: view.cs_status,
            running: view.cs_running,
        };
        draw(ui, view.shared, view.built(), (info, cs), actions);
    }

    fn show_unbuilt(
        &self,
        ui: &mut egui::Ui,
        shared: &SharedState,
        actions: &mut Vec<Action>,
    ) -> bool {
        let cs = cs::CsInfo {
            status: None,
            running: false,
        };
        draw(ui, shared, None, (PlantInfo::default(), cs), actions);
        true
    }

    fn csv(&self, view: &View<'_>) -> String {
        blocks_csv(view)
    }
}

/// The diagram, then the editor (version 2) or the paper's loop and its conversion (version 1).
fn draw(
    ui: &mut egui::Ui,
    shared: &SharedState,
    built: Option<&BuiltDesign>,
    (info, cs_info): (PlantInfo<'_>, cs::CsInfo<'_>),
    actions: &mut Vec<Action>,
) {
    let d = &shared.design;
    let mut sel = selected(ui.ctx());
    let boxes = match &d.loop_ {
        Some(l) => text::general_boxes(d, l, built),
        None => text::paper_boxes(d, built),
    };
    if let Some(b) = diagram::show(ui, &boxes, sel) {
        sel = b;
        ui.ctx().data_mut(|m| m.insert_temp(selected_id(), b));
    }
    ui.separator();
    egui::ScrollArea::vertical().show(ui, |ui| {
        if d.loop_.is_some() {
            let mut edited = d.clone();
            if editor::show(ui, &mut edited, sel, built, (info, actions)) {
                actions.push(Action::EditDesign(Box::new(edited)));
            }
            if sel == BlockId::Trigger {
                cs::show(ui, built, cs_info, actions);
            }
        } else {
            paper_loop(ui, shared, built, actions);
            ui.separator();
            let b = boxes.iter().find(|b| b.id == sel);
            ui.strong(format!("{}: {}", sel.header(), sel.role()));
            ui.label(b.map_or("", |b| b.details.as_str()));
            if sel == BlockId::Plant {
                plant::paper_sources(ui, d, info, actions);
            }
            if sel == BlockId::Trigger {
                // Setting a C_s writes the paper's loop as its general loop first.
                cs::show(ui, built, cs_info, actions);
            }
        }
    });
}

/// A version-1 design: what it is, and the button that writes it as a general loop.
fn paper_loop(
    ui: &mut egui::Ui,
    shared: &SharedState,
    built: Option<&BuiltDesign>,
    actions: &mut Vec<Action>,
) {
    let d = &shared.design;
    ui.label(
        "The paper's loop (a version-1 design), read-only here: C_pre = 1, C_s = 1, C_par = 0, \
C_pos = k_p · PID · lead · LPF; its parameters are the side panel's.",
    );
    let n = text::num;
    let alpha = match (&d.cglp, built.and_then(|b| b.lead.as_ref())) {
        (None, _) => "There is no CgLp lead (no α).".to_string(),
        (Some(s), lead) => match (s.alpha, lead) {
            (Some(a), _) => format!("α = {} stays as given, in the lead's ω_r = α ω_rα.", n(a)),
            (None, Some(l)) => format!(
                "The α rule is then fixed at its value: α = {} (the lead's ω_r = α ω_rα becomes a number).",
                n(l.alpha)
            ),
            (None, None) => "The α rule is then fixed at its value (the lead's ω_r = α ω_rα becomes a number).".to_string(),
        },
    };
    let w_c = n(d.controller.w_c_hz);
    let kp = match (d.controller.kp, built) {
        (Some(k), _) => format!("k_p = {} becomes a gain factor of C_pos.", n(k)),
        (None, b) => format!(
            "k_p stays a rule: |L₁(jω_c)| = 1 at ω_c = {w_c} Hz (crossover_rule_hz), so a new plant gets its own k_p{}.",
            b.map_or(String::new(), |b| format!(" (now k_p = {})", n(b.kp)))
        ),
    };
    ui.label(format!("Edit as a general loop: the same loop written as blocks (C_pos = k_p · lead · PI · tamed derivative, G = the plant as num/den), every view giving the same numbers. {alpha} {kp} \"Reset to preset\" brings the paper's loop back."));
    let button = ui
        .add_enabled(built.is_some(), egui::Button::new("Edit as a general loop"))
        .on_disabled_hover_text("the design must build first (the α and k_p rules need it)");
    if button.clicked() {
        match d.to_general() {
            Ok(g) => {
                actions.push(Action::EditDesign(Box::new(g)));
                // A general loop has no CgLp of its own: its lead is a factor of C_pos.
                if shared.of == HosidfOf::Cglp {
                    actions.push(Action::SetOf(HosidfOf::OpenLoop));
                }
                if shared.norm_of == HosidfOf::Cglp {
                    actions.push(Action::SetNormOf(HosidfOf::OpenLoop));
                }
            }
            Err(e) => {
                let failed = (d.clone(), e.to_string());
                ui.ctx()
                    .data_mut(|m| m.insert_temp(convert_error_id(), failed));
            }
        }
    }
    // The message stays with the design it is about (not with the next preset).
    let failed = ui
        .ctx()
        .data(|m| m.get_temp::<(Design, String)>(convert_error_id()));
    if let Some((_, e)) = failed.filter(|(of, _)| of == d) {
        super::error(ui, &e);
    }
}

/// Each block's frequency response on the views' grid: |·| in dB and the phase in degrees, of
/// the realised loop (a version-1 design's as its general loop; C_pos with the rule's k_p).
fn blocks_csv(view: &View<'_>) -> String {
    let general_built;
    let g = match view.built().and_then(BuiltDesign::general) {
        Some(g) => g,
        None => {
            let Ok(b) = view.shared.design.to_general().and_then(|d| d.build()) else {
                return String::new();
            };
            general_built = b;
            match general_built.general() {
                Some(g) => g,
                None => return String::new(),
            }
        }
    };
    let mut chains = vec![("C_pre", &g.pre), ("C_s", &g.trigger)];
    if let Some(p) = &g.par {
        chains.push(("C_par", p));
    }
    chains.extend([("C_pos", &g.pos), ("G", &g.plant)]);
    let mut out = String::from("f (Hz)");
    for (name, _) in &chains {
        out.push_str(&format!(",|{name}| (dB),∠{name} (deg)"));
    }
    out.push('\n');
    for &f in &view.freq.f_hz {
        out.push_str(&format!("{f}"));
        let s = resetlab_core::Complex64::new(0.0, hz_to_rad_s(f));
        for (_, c) in &chains {
            let h = c.eval(s);
            let db = resetlab_core::units::db(h.norm());
            out.push_str(&format!(",{db},{}", h.arg().to_degrees()));
        }
        out.push('\n');
    }
    out
}
