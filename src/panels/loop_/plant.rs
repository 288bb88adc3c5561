//! The plant's sources in the Loop view, above its factors: the plant typed as a transfer
//! function ("G(s) =", applied on Enter or Apply, the core's parse error in red under it and the
//! design unchanged), "Open FRF…" (measured data: the first variation becomes the plant, every
//! one is drawn on the Bode view), and, for a measured plant, "Fit a model" (vector fitting of
//! the order chosen; "Use the model" makes the plant the fitted state space, so that the time
//! views and H_β work, the data staying on the Bode view beside it).

use resetlab_core::catalogue::FactorSpec;
use resetlab_core::design::{Block, Design};
use resetlab_core::frf::FrfData;

use super::text::num;
use crate::action::Action;
use crate::plant::{FIT_ORDERS, FIT_ORDER_DEFAULT};
use crate::state::PlantFit;

/// What the plant's sources show besides the design: the last fit (of the current data) and how
/// many variations the Bode view draws.
#[derive(Clone, Copy, Default)]
pub struct PlantInfo<'a> {
    pub fit: Option<&'a PlantFit>,
    pub variations: usize,
}

/// The text field's state between frames: what is typed, the plant text it was filled from
/// (filled again when the plant changes elsewhere) and the last failure.
#[derive(Clone, Default)]
struct TfField {
    text: String,
    from: Option<String>,
    error: Option<String>,
}

fn field_id() -> egui::Id {
    egui::Id::unique("loop-plant-tf")
}

fn order_id() -> egui::Id {
    egui::Id::unique("loop-plant-fit-order")
}

/// A general loop's plant: the typed field, the FRF row, the fit row when measured. Whether the
/// plant changed (the typed one applied).
pub fn general_sources(
    ui: &mut egui::Ui,
    plant: &mut Block,
    info: PlantInfo<'_>,
    actions: &mut Vec<Action>,
) -> bool {
    let prefill = match plant.factors.as_slice() {
        [FactorSpec::Tf { num, den }] => Some(crate::plant::ratio_text(num, den)),
        _ => None,
    };
    let mut changed = false;
    if let Some(text) = tf_field(ui, prefill) {
        match crate::plant::parse_plant(&text) {
            Ok((num, den)) => {
                *plant = Block::of(FactorSpec::Tf { num, den });
                changed = true;
            }
            Err(e) => tf_failed(ui.ctx(), e),
        }
    }
    frf_row(ui, info, actions);
    let data = plant.factors.iter().find_map(|f| match f {
        FactorSpec::Frf(d) => Some(d),
        _ => None,
    });
    if let Some(data) = data {
        fit_row(ui, data, info.fit, actions);
    }
    changed
}

/// A version-1 design's plant: the typed field (its num/den: the paper's loop and its rules
/// stay) and the FRF row (measured data makes it a general loop).
pub fn paper_sources(
    ui: &mut egui::Ui,
    d: &Design,
    info: PlantInfo<'_>,
    actions: &mut Vec<Action>,
) {
    if let Some(text) = tf_field(ui, crate::plant::tf_text(d)) {
        match crate::plant::typed(d, &text) {
            Ok(edited) => actions.push(Action::EditDesign(Box::new(edited))),
            Err(e) => tf_failed(ui.ctx(), e),
        }
    }
    ui.weak(
        "A typed plant keeps the paper's loop (its rules give k_p and α for it); measured data \
makes the design a general loop.",
    );
    frf_row(ui, info, actions);
}

/// "G(s) = [text] [Apply]"; the text to apply when Enter or Apply was pressed.
fn tf_field(ui: &mut egui::Ui, prefill: Option<String>) -> Option<String> {
    let ctx = ui.ctx().clone();
    let mut f: TfField = ctx.data(|d| d.get_temp(field_id())).unwrap_or_default();
    if f.from != prefill {
        f.text = prefill.clone().unwrap_or_default();
        f.from = prefill;
        f.error = None;
    }
    let mut apply = false;
    let tip =
        "The plant as a transfer function in s (rad/s): e.g. 3.038e4/(s^2 + 0.7413 s + 243.3), \
(s/100+1)/(s/1000+1), 1/(s*(s+1)); proper, order ≤ 40. Enter or Apply replaces the plant.";
    ui.horizontal(|ui| {
        let label = ui.label("G(s) =");
        let edit = egui::TextEdit::singleline(&mut f.text)
            .hint_text("3.038e4/(s^2 + 0.7413 s + 243.3)")
            .desired_width((ui.available_width() - 70.0).max(120.0));
        let r = ui.add(edit).labelled_by(label.id).on_hover_text(tip);
        apply |= r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        apply |= ui.button("Apply").on_hover_text(tip).clicked();
    });
    if let Some(e) = &f.error {
        ui.colored_label(egui::Color32::RED, format!("G(s) not applied: {e}"));
    }
    if apply {
        f.error = None;
    }
    let out = apply.then(|| f.text.clone());
    ctx.data_mut(|d| d.insert_temp(field_id(), f));
    out
}

/// The typed plant did not parse: say why under the field (the design is left as it was).
fn tf_failed(ctx: &egui::Context, e: String) {
    ctx.data_mut(|d| {
        let f: &mut TfField = d.get_temp_mut_or_default(field_id());
        f.error = Some(e);
    });
    ctx.request_repaint();
}

/// "Open FRF…" and the variations the Bode view draws.
fn frf_row(ui: &mut egui::Ui, info: PlantInfo<'_>, actions: &mut Vec<Action>) {
    ui.horizontal_wrapped(|ui| {
        let tip = "Measured FRF data of the plant: a CSV of f (Hz) and, per variation, magnitude \
(dB) and phase (deg) or re and im (docs/app.md). The first variation becomes the plant; every one \
is drawn on the Bode view. A .csv or .txt file dropped on the window does the same.";
        if ui.button("Open FRF…").on_hover_text(tip).clicked() {
            actions.push(Action::OpenFrfDialog);
        }
        if info.variations > 0 {
            let s = if info.variations == 1 { "" } else { "s" };
            ui.label(format!(
                "{} measured variation{s} drawn on the Bode view",
                info.variations
            ));
            if ui.button("Forget the plant data").clicked() {
                actions.push(Action::ForgetPlantData);
            }
        }
    });
}

/// A measured plant: what it is, and the fit of a model to it.
fn fit_row(ui: &mut egui::Ui, data: &FrfData, fit: Option<&PlantFit>, actions: &mut Vec<Action>) {
    let (lo, hi) = match (data.freq_hz.first(), data.freq_hz.last()) {
        (Some(a), Some(b)) => (num(*a), num(*b)),
        _ => ("?".into(), "?".into()),
    };
    ui.label(format!(
        "The plant is measured: '{}', {} points, {lo} … {hi} Hz. The frequency views interpolate \
it (nothing is extrapolated); the time views and H_β need a model: fit one.",
        data.name,
        data.len()
    ));
    let ctx = ui.ctx().clone();
    let mut order: usize = ctx
        .data(|d| d.get_temp(order_id()))
        .unwrap_or(FIT_ORDER_DEFAULT);
    ui.horizontal(|ui| {
        ui.strong("Fit a model");
        ui.add(egui::Slider::new(&mut order, FIT_ORDERS).text("order N (poles)"))
            .on_hover_text("the number of poles of the rational model (vector fitting, relative weights, a direct term)");
        if ui.button("Fit the data").clicked() {
            actions.push(Action::FitPlant(order));
        }
    });
    ctx.data_mut(|d| d.insert_temp(order_id(), order));
    match fit.map(|f| (f.order, &f.result)) {
        Some((n, Ok(r))) => {
            ui.label(format!(
                "order {n}: max error {:.3} dB, {:.2}° over the data ({} relocations)",
                r.max_error_db, r.max_error_deg, r.iterations
            ));
            let tip = "the plant becomes the fitted state space (the time views and H_β work); \
the data stays on the Bode view beside the model";
            if ui.button("Use the model").on_hover_text(tip).clicked() {
                actions.push(Action::UsePlantModel);
            }
        }
        Some((n, Err(e))) => {
            ui.colored_label(
                egui::Color32::RED,
                format!("the fit of order {n} failed: {e}"),
            );
        }
        None => {}
    }
}
