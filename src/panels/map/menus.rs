//! The Map view's menus: the two axes (parameter, lo, hi, log), the resolution, the metric
//! with its frequency or band, the contour levels. Each edit is one `Action::SetMap`.

use resetlab_core::design::Design;
use resetlab_core::map::{param_names, MetricKind, Needs, METRICS};

use crate::action::Action;
use crate::map_settings::{default_axis, MapAxisSettings, MapSettings, RESOLUTIONS};

/// A metric's menu entry (the slow one says so).
pub fn metric_label(kind: MetricKind) -> String {
    let unit = kind.unit();
    let mut s = kind.name().to_string();
    if !unit.is_empty() {
        s.push_str(&format!(" ({unit})"));
    }
    if kind.slow() {
        s.push_str(" — slow: a simulation per cell");
    }
    s
}

fn axis_row(
    ui: &mut egui::Ui,
    label: &str,
    design: &Design,
    axis: &mut MapAxisSettings,
    other: &str,
) -> bool {
    let mut changed = false;
    let names = param_names(design);
    let mut chosen = axis.param.clone();
    egui::ComboBox::from_label(label)
        .selected_text(&chosen)
        .show_ui(ui, |ui| {
            for n in names.iter().filter(|n| n.as_str() != other) {
                ui.selectable_value(&mut chosen, n.clone(), n);
            }
        });
    if chosen != axis.param {
        *axis = default_axis(design, &chosen, axis.n);
        changed = true;
    }
    let speed = ((axis.hi - axis.lo).abs() / 200.0).max(1e-6);
    changed |= ui
        .add(
            egui::DragValue::new(&mut axis.lo)
                .speed(speed)
                .prefix("lo "),
        )
        .changed();
    changed |= ui
        .add(
            egui::DragValue::new(&mut axis.hi)
                .speed(speed)
                .prefix("hi "),
        )
        .changed();
    changed |= ui.checkbox(&mut axis.log, "log").changed();
    changed
}

/// The menus; the edited settings, if any.
pub fn menus(ui: &mut egui::Ui, design: &Design, current: &MapSettings, actions: &mut Vec<Action>) {
    let mut s = current.resolved(design);
    let mut changed = false;
    ui.horizontal_wrapped(|ui| {
        let y = s.y.param.clone();
        changed |= axis_row(ui, "x axis", design, &mut s.x, &y);
        ui.separator();
        let x = s.x.param.clone();
        changed |= axis_row(ui, "y axis", design, &mut s.y, &x);
    });
    ui.horizontal_wrapped(|ui| {
        let mut n = s.x.n.max(s.y.n);
        egui::ComboBox::from_label("resolution")
            .selected_text(format!("{n} × {n}"))
            .show_ui(ui, |ui| {
                for r in RESOLUTIONS {
                    ui.selectable_value(&mut n, r, format!("{r} × {r}"));
                }
            });
        if n != s.x.n || n != s.y.n {
            s.x.n = n;
            s.y.n = n;
            changed = true;
        }
        ui.separator();
        let mut kind = s.kind();
        egui::ComboBox::from_label("metric")
            .selected_text(metric_label(kind))
            .show_ui(ui, |ui| {
                for m in METRICS {
                    ui.selectable_value(&mut kind, m, metric_label(m));
                }
            });
        if kind != s.kind() {
            s.metric = kind.name().into();
            changed = true;
        }
        match kind.needs() {
            Needs::Nothing => {}
            needs => {
                if needs == Needs::FrequencyOrBand {
                    changed |= ui.checkbox(&mut s.band, "peak over a band").changed();
                }
                if s.band && needs == Needs::FrequencyOrBand {
                    changed |= hz(ui, &mut s.band_lo_hz, "from ");
                    changed |= hz(ui, &mut s.band_hi_hz, "to ");
                    changed |= ui
                        .add(
                            egui::DragValue::new(&mut s.band_points)
                                .range(2..=500)
                                .suffix(" points"),
                        )
                        .changed();
                } else {
                    changed |= hz(ui, &mut s.freq_hz, "at ");
                }
            }
        }
        ui.separator();
        changed |= levels(ui, &mut s.levels);
    });
    if changed {
        actions.push(Action::SetMap(Box::new(s)));
    }
}

fn hz(ui: &mut egui::Ui, v: &mut f64, prefix: &str) -> bool {
    let speed = (v.abs() / 100.0).max(1e-3);
    ui.add(
        egui::DragValue::new(v)
            .speed(speed)
            .range(1e-3..=1e5)
            .prefix(prefix)
            .suffix(" Hz"),
    )
    .changed()
}

/// The contour levels as a comma-separated list (the text is kept while it is edited; a list
/// that parses replaces the levels).
fn levels(ui: &mut egui::Ui, levels: &mut Vec<f64>) -> bool {
    let label = ui.label("contours at:");
    let id = egui::Id::unique("map-levels-text");
    let shown = levels
        .iter()
        .map(|l| format!("{l}"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut text = ui
        .data_mut(|d| d.get_temp::<String>(id))
        .unwrap_or_else(|| shown.clone());
    let r = ui
        .add(egui::TextEdit::singleline(&mut text).desired_width(140.0))
        .labelled_by(label.id);
    if r.has_focus() || r.changed() {
        ui.data_mut(|d| d.insert_temp(id, text.clone()));
    } else {
        ui.data_mut(|d| d.remove::<String>(id));
    }
    if !r.changed() {
        return false;
    }
    let parsed: Result<Vec<f64>, _> = text
        .split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(str::parse::<f64>)
        .collect();
    match parsed {
        Ok(p) if p != *levels && p.iter().all(|v| v.is_finite()) => {
            *levels = p;
            true
        }
        _ => false,
    }
}
