//! The design's sliders and selectors of the side panel, drawn from the core's catalogue
//! (`resetlab_core::catalogue`, docs/catalogue.md): the element type combo lists its kinds, and
//! each element's and the loop's sliders are one loop over their `ParamSpec`s (label, unit,
//! range, scale, tooltip), so a new element kind appears here with its catalogue entry. Each
//! edits the design it is given (the side panel's copy) and says whether it changed.

use resetlab_core::catalogue::{self, ParamSpec, Scale};
use resetlab_core::design::{Design, ElementSpec};

/// The loop's parameters the side panel shows, in its order; the catalogue's others (ω_i, ω_d,
/// ω_t, k_p) are set in a design file or with the CLI.
const LOOP_SLIDERS: [&str; 3] = ["alpha", "w_f_hz", "w_c_hz"];

/// The element type: switching keeps the parameters both types have (ω_rα, β, γ), the others
/// start at the catalogue's defaults, and a CgLp lead stays only for a type that forms one.
pub fn element_type_combo(ui: &mut egui::Ui, d: &mut Design) -> bool {
    let current = d
        .element
        .as_ref()
        .map(|e| e.kind_name())
        .unwrap_or("none (PID)");
    let mut chosen = None;
    egui::ComboBox::from_label("element type")
        .selected_text(current)
        .show_ui(ui, |ui| {
            // The general element is its matrices: edited in its JSON, not chosen here.
            for kind in catalogue::ELEMENTS
                .iter()
                .filter(|e| e.from_params())
                .map(|e| e.kind)
            {
                if ui.selectable_label(current == kind, kind).clicked() && current != kind {
                    chosen = Some(kind);
                }
            }
        });
    match chosen {
        Some(kind) => d.set_element_kind(kind).is_ok(),
        None => false,
    }
}

/// `range` widened to hold `v`: a design from a file or a link may lie outside the usual range,
/// and the slider must show the value used, not a clamped one.
pub fn holding(v: f64, range: std::ops::RangeInclusive<f64>) -> std::ops::RangeInclusive<f64> {
    let (lo, hi) = (*range.start(), *range.end());
    // A log slider (positive range) can only widen to a positive value.
    if v.is_finite() && (lo <= 0.0 || v > 0.0) {
        lo.min(v)..=hi.max(v)
    } else {
        range
    }
}

/// The slider of one parameter showing `v`, with its tooltip; the new value if it was moved.
pub fn param_slider(ui: &mut egui::Ui, p: &ParamSpec, v: f64) -> Option<f64> {
    let mut x = v;
    let mut slider =
        egui::Slider::new(&mut x, holding(v, p.range.0..=p.range.1)).text(p.slider_text());
    if p.scale == Scale::Log {
        slider = slider.logarithmic(true);
    }
    if p.integer {
        slider = slider.integer();
    }
    let changed = ui.add(slider).on_hover_text(p.tooltip).changed();
    changed.then_some(if p.integer { x.round() } else { x })
}

/// The element's sliders (or what its kind says in their place).
pub fn element_sliders(ui: &mut egui::Ui, el: &mut ElementSpec) -> bool {
    let Ok(entry) = el.entry() else {
        return false;
    };
    if let Some(note) = entry.note {
        ui.label(note);
    }
    let mut changed = false;
    for p in entry.params {
        // Read after the sliders above: a left-out ω_h follows the ω_l just moved.
        let Some(v) = el.param(p.name) else {
            continue;
        };
        if let Some(x) = param_slider(ui, p, v) {
            changed |= el.set_param(p.name, x).is_ok();
        }
    }
    changed
}

/// The loop's sliders; a value that may come from its rule (α) has a checkbox for the rule.
pub fn loop_sliders(ui: &mut egui::Ui, d: &mut Design) -> bool {
    let mut changed = false;
    for name in LOOP_SLIDERS {
        let Some(p) = catalogue::param(name) else {
            continue;
        };
        // A parameter the design has no place for (α without a CgLp lead) has no slider.
        let Ok(mut value) = d.param(name) else {
            continue;
        };
        let mut edited = false;
        if let Some(rule) = p.rule {
            let mut from_rule = value.is_none();
            let toggled = ui
                .horizontal(|ui| {
                    ui.checkbox(&mut from_rule, rule.label)
                        .on_hover_text(rule.tooltip)
                        .changed()
                })
                .inner;
            if toggled {
                value = (!from_rule).then_some(p.default);
                edited = true;
            }
        }
        if let Some(x) = value.and_then(|v| param_slider(ui, p, v)) {
            value = Some(x);
            edited = true;
        }
        if edited {
            changed |= match value {
                Some(x) => d.set_param(name, x),
                None => d.clear_param(name),
            }
            .is_ok();
        }
    }
    changed
}
