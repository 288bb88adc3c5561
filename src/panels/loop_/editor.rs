//! The editor of a version-2 design's loop: the loop's switches (the parallel path, the
//! crossover rule) and the selected block's factors, each with the catalogue's sliders for its
//! parameters, up/down/remove, and an "Add factor" menu of the catalogue's kinds. It edits the
//! copy it is given and says whether it changed; the panel sends the copy as an `EditDesign`
//! every frame a slider moves, as the side panel does, so the views follow the drag.

use resetlab_core::catalogue::{self, FactorSpec, FACTORS};
use resetlab_core::design::{Block, BuiltDesign, ControllerSpec, Design, LoopSpec};

use super::plant::PlantInfo;
use super::text::{fixed_text, num};
use super::BlockId;
use crate::action::Action;
use crate::sliders::param_slider;

/// What a factor's row asks of its block.
enum RowOp {
    Up(usize),
    Down(usize),
    Remove(usize),
}

/// The loop's switches and the `selected` block's editor for `d` (a version-2 design; anything
/// else is left alone). Whether `d` changed; the plant's sources (a file, a fit) ask by
/// `actions`.
pub fn show(
    ui: &mut egui::Ui,
    d: &mut Design,
    selected: BlockId,
    built: Option<&BuiltDesign>,
    (info, actions): (PlantInfo<'_>, &mut Vec<Action>),
) -> bool {
    let Design {
        loop_: Some(l),
        controller,
        ..
    } = d
    else {
        return false;
    };
    let mut changed = switches(ui, l, controller, built);
    ui.separator();
    ui.strong(format!("{}: {}", selected.header(), selected.role()));
    changed |= match selected {
        BlockId::Reset => {
            ui.label(
                "The reset element is edited in the side panel: its type and its sliders. It is \
driven by v and reset when q = C_s v crosses zero.",
            );
            false
        }
        BlockId::Pre => optional_block_ui(ui, &mut l.c_pre),
        BlockId::Trigger => optional_block_ui(ui, &mut l.c_s),
        BlockId::Par => match &mut l.c_par {
            Some(b) => block_ui(ui, b, 0),
            None => {
                ui.label("No parallel path (C_par = 0): tick \"parallel path\" above.");
                false
            }
        },
        BlockId::Pos => optional_block_ui(ui, &mut l.c_pos),
        BlockId::Plant => plant_source_ui(ui, &mut l.plant, info, actions),
    };
    changed
}

/// The parallel path (C_par present or 0) and the crossover rule (k_p scales C_pos so that
/// |L₁(jω_c)| = 1) with its frequency.
fn switches(
    ui: &mut egui::Ui,
    l: &mut LoopSpec,
    c: &mut ControllerSpec,
    built: Option<&BuiltDesign>,
) -> bool {
    let mut changed = false;
    let mut par = l.c_par.is_some();
    let tip = "C_par: u = C_pos (u_R + C_par v), a linear path beside R (a PCI's proportional \
branch, or R's feedthrough moved out of R); off is C_par = 0";
    if ui
        .checkbox(&mut par, "parallel path")
        .on_hover_text(tip)
        .changed()
    {
        l.c_par = par.then(|| match catalogue::factor("gain") {
            Some(g) => Block::of(g.default_spec()),
            None => Block::default(),
        });
        changed = true;
    }
    let mut rule = l.crossover_rule_hz.is_some();
    let gain = built.and_then(BuiltDesign::general).map(|g| g.gain);
    let tip = "k_p: C_pos is scaled so that |L₁(jω_c)| = 1 with the element's first harmonic \
(docs/conventions.md); off: the loop is taken as written, the gain the rule gave kept as a \
gain factor of C_pos";
    if ui
        .checkbox(&mut rule, "k_p by the crossover rule |L₁(jω_c)| = 1")
        .on_hover_text(tip)
        .changed()
    {
        if rule {
            l.crossover_rule_hz = Some(c.w_c_hz);
        } else if let Some(f) = l.crossover_rule_hz.take() {
            // The loop stays the same: ω_c where the rule put it, the rule's gain as a factor.
            c.w_c_hz = f;
            if let Some(k) = gain {
                let pos = l.c_pos.get_or_insert_with(Block::default);
                pos.factors.insert(0, FactorSpec::Gain { k });
            }
        }
        changed = true;
    }
    if let (Some(f), Some(p)) = (l.crossover_rule_hz, catalogue::param("w_c_hz")) {
        if let Some(x) = param_slider(ui, p, f) {
            l.crossover_rule_hz = Some(x);
            changed = true;
        }
        match gain {
            Some(k) => ui.label(format!("k_p = {} (the rule's gain in C_pos)", num(k))),
            None => ui.label("k_p: the rule has no value while the loop does not build"),
        };
    }
    changed
}

/// A block that may be absent (C_pre, C_s, C_pos: absent is 1); emptied, it is absent again.
fn optional_block_ui(ui: &mut egui::Ui, slot: &mut Option<Block>) -> bool {
    let mut b = slot.clone().unwrap_or_default();
    if !block_ui(ui, &mut b, 0) {
        return false;
    }
    *slot = (!b.factors.is_empty()).then_some(b);
    true
}

/// Where the plant G comes from: typed as a transfer function, measured FRF data (a file) or a
/// model fitted to that data (`super::plant`), then its factors, edited like any other block's
/// (a model as num/den, zeros/poles/gain, a state space, or catalogue factors such as a delay).
pub fn plant_source_ui(
    ui: &mut egui::Ui,
    plant: &mut Block,
    info: PlantInfo<'_>,
    actions: &mut Vec<Action>,
) -> bool {
    let typed = super::plant::general_sources(ui, plant, info, actions);
    ui.separator();
    let edited = block_ui(ui, plant, 1);
    typed || edited
}

/// A block's factors, then its "Add factor" menu; at least `keep` factors stay (the plant's
/// one). Whether the block changed.
fn block_ui(ui: &mut egui::Ui, b: &mut Block, keep: usize) -> bool {
    let n = b.factors.len();
    if n == 0 {
        ui.label("No factors: the block is 1.");
    }
    let mut changed = false;
    let mut op = None;
    for (i, f) in b.factors.iter_mut().enumerate() {
        ui.push_id(i, |ui| {
            egui::Frame::group(ui.style()).show(ui, |ui| {
                ui.set_width(ui.available_width());
                let (edited, row_op) = factor_ui(ui, f, i, n, n > keep);
                changed |= edited;
                op = op.take().or(row_op);
            });
        });
    }
    match op {
        Some(RowOp::Up(i)) if i > 0 => b.factors.swap(i - 1, i),
        Some(RowOp::Down(i)) if i + 1 < n => b.factors.swap(i, i + 1),
        Some(RowOp::Remove(i)) if i < n => {
            b.factors.remove(i);
        }
        _ => {}
    }
    changed |= op.is_some();
    if let Some(f) = add_factor_menu(ui) {
        b.factors.push(f);
        changed = true;
    }
    changed
}

/// One factor: its title and formula, up/down/remove, a slider per parameter (or its
/// coefficients as text), and the core's message when it cannot be realised.
fn factor_ui(
    ui: &mut egui::Ui,
    f: &mut FactorSpec,
    i: usize,
    n: usize,
    removable: bool,
) -> (bool, Option<RowOp>) {
    let entry = f.entry();
    let mut op = None;
    ui.horizontal(|ui| {
        ui.strong(format!("{}. {}", i + 1, entry.title));
        if ui.add_enabled(i > 0, egui::Button::new("Up")).clicked() {
            op = Some(RowOp::Up(i));
        }
        if ui
            .add_enabled(i + 1 < n, egui::Button::new("Down"))
            .clicked()
        {
            op = Some(RowOp::Down(i));
        }
        let remove = ui
            .add_enabled(removable, egui::Button::new("Remove"))
            .on_disabled_hover_text("the loop needs a plant: add another factor first");
        if remove.clicked() {
            op = Some(RowOp::Remove(i));
        }
    });
    ui.weak(entry.formula);
    let mut edited = false;
    for p in entry.params {
        // Read after the sliders above: a parameter may follow one just moved.
        let Some(v) = f.param(p.name) else {
            continue;
        };
        if let Some(x) = param_slider(ui, p, v) {
            edited |= f.set_param(p.name, x).is_ok();
        }
    }
    if let Some(text) = fixed_text(f) {
        // Read-only: these are written in a design JSON (the plant's transfer function is typed
        // above its factors: see `plant_source_ui`).
        let tip = match f {
            FactorSpec::Frf(_) => "measured data: open another file with \"Open FRF…\"",
            _ => "no scalar parameters: edit its coefficients in the design JSON (Save / Open design JSON)",
        };
        ui.label(text).on_hover_text(tip);
    }
    if let FactorSpec::Frf(_) = f {
        // Data is never realised: the fit above the factors says what needs a model.
    } else if let Err(e) = f.state_space() {
        ui.colored_label(egui::Color32::RED, format!("cannot be realised: {e}"));
    }
    (edited, op)
}

/// The catalogue's factor kinds; the one chosen, at its defaults.
fn add_factor_menu(ui: &mut egui::Ui) -> Option<FactorSpec> {
    let mut added = None;
    ui.menu_button("Add factor", |ui| {
        // Measured data comes from a file ("Open FRF…" under the plant), never empty.
        for e in FACTORS.iter().filter(|e| e.kind != "frf") {
            if ui.button(e.title).on_hover_text(e.formula).clicked() {
                added = Some(e.default_spec());
                ui.close();
            }
        }
    });
    added
}
