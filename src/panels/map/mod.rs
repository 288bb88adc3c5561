//! The Map view: one metric of the design over two of its parameters, as a heat map with a
//! colour bar and contour lines, the current design as a marker that follows the sliders, a
//! hover readout of the cell's value (or why it has none) and a click that loads that cell's
//! design. The map refines coarse to fine while a job computes it (`tasks::map`).

mod heat;
mod menus;

use std::fmt::Write as _;

use egui_plot::{Legend, MarkerShape, Plot, Points};

use super::{Panel, View};
use crate::action::Action;
use crate::map_settings::current_value;
use crate::state::Tab;
use crate::store::Needs;
use crate::tasks::map::{cell_design, MapSnapshot};

use heat::PlotAxis;

pub struct MapPanel;

/// The tick labels of a log axis: the value, not its log₁₀.
fn log_axis(mark: egui_plot::GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let v = 10f64.powf(mark.value);
    format!("{}", (v * 1e4).round() / 1e4)
}

impl Panel for MapPanel {
    fn tab(&self) -> Tab {
        Tab::Map
    }

    fn needs(&self, _ctx: &egui::Context) -> Needs {
        Needs {
            freq: true,
            map: true,
            ..Needs::default()
        }
    }

    fn title(&self) -> &'static str {
        "Map"
    }

    fn explain(&self) -> &'static str {
        "One result of the design (the DF phase margin by default) over two of its parameters: each cell is the design with both set, built once and evaluated as the single-design commands do (docs/conventions.md, \"Maps of the tuning landscape\").\nThe map refines coarse to fine: a block shows its computed corner until its own cells are in; nothing shown is ever changed later, only refined. Grey: no value there (hover for the reason).\nThe cross is the current design (it follows the sliders); a click on a cell loads that cell's design. At resolution 1 × 1 the map is the current design.\nTry: map gamma against w_ra_hz and click where the phase margin is 45 deg."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>) {
        let shared = view.shared;
        menus::menus(ui, &shared.design, &shared.map, actions);
        let task = view.map;
        ui.horizontal(|ui| {
            if let Some(e) = task.error() {
                super::error(ui, e);
            }
            match task.latest() {
                Some(snap) if task.running() => {
                    ui.spinner();
                    ui.add(
                        egui::ProgressBar::new(snap.progress.fraction as f32)
                            .text(format!("refining: {}", snap.progress_text()))
                            .desired_width(360.0),
                    );
                }
                Some(snap) => {
                    ui.label(format!("map {}", snap.progress_text()));
                }
                None if task.running() => {
                    ui.spinner();
                    ui.label("computing the first lattice");
                }
                None => {}
            }
            if ui.button("Export CSV").clicked() {
                actions.push(Action::ExportCsv);
            }
            if ui.button("Export PNG").clicked() {
                actions.push(Action::ExportPng);
            }
        });
        let Some(snap) = task.latest().cloned() else {
            return;
        };
        map_plot(ui, view, &snap, actions);
    }

    fn csv(&self, view: &View<'_>) -> String {
        view.map.latest().map_or_else(String::new, |s| csv(s))
    }
}

/// Every computed cell: x, y, the value (empty without one) and the reason (empty with one).
pub fn csv(snap: &MapSnapshot) -> String {
    let spec = &snap.spec;
    let kind = spec.metric.kind;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{},{},{} ({}),reason",
        spec.x.param,
        spec.y.param,
        kind.name(),
        if kind.unit().is_empty() {
            "1"
        } else {
            kind.unit()
        }
    );
    for (j, y) in snap.map.ys.iter().enumerate() {
        for (i, x) in snap.map.xs.iter().enumerate() {
            match snap.map.get(i, j) {
                Some(Ok(v)) => {
                    let _ = writeln!(out, "{x:e},{y:e},{v:e},");
                }
                Some(Err(why)) => {
                    let why = why.replace('"', "'");
                    let _ = writeln!(out, "{x:e},{y:e},,\"{why}\"");
                }
                None => {}
            }
        }
    }
    out
}

fn map_plot(ui: &mut egui::Ui, view: &View<'_>, snap: &MapSnapshot, actions: &mut Vec<Action>) {
    let spec = &snap.spec;
    let unit = spec.metric.kind.unit();
    let (xa, ya) = (
        PlotAxis::new(&snap.map.xs, spec.x.log),
        PlotAxis::new(&snap.map.ys, spec.y.log),
    );
    let range = heat::value_range(snap);
    let img = heat::image(snap, range);
    let levels = view.shared.map.levels.clone();
    let design = &view.shared.design;
    let marker = match (
        current_value(design, &spec.x.param),
        current_value(design, &spec.y.param),
    ) {
        (Some(x), Some(y)) => Some([xa.plot(x), ya.plot(y)]),
        _ => None,
    };
    let height = (ui.available_height() - 70.0).max(240.0);
    let mut plot = Plot::new("map")
        .height(height)
        .legend(Legend::default())
        .x_axis_label(axis_label(&spec.x.param, spec.x.log))
        .y_axis_label(axis_label(&spec.y.param, spec.y.log))
        .show_x(false)
        .show_y(false)
        .label_formatter(|_| None);
    if xa.log {
        plot = plot.x_axis_formatter(log_axis);
    }
    if ya.log {
        plot = plot.y_axis_formatter(log_axis);
    }
    let mut hovered = None;
    let mut clicked = None;
    let ctx = ui.ctx().clone();
    plot.show(ui, |p| {
        heat::draw_cells(p, &ctx, img, &xa, &ya);
        heat::draw_contours(p, snap, &xa, &ya, &levels, unit);
        if let Some(m) = marker {
            p.points(
                Points::new("current design", vec![m])
                    .shape(MarkerShape::Cross)
                    .radius(8.0)
                    .color(egui::Color32::RED),
            );
        }
        let cell = p
            .pointer_coordinate()
            .and_then(|at| Some((xa.index(at.x)?, ya.index(at.y)?)));
        if p.response().hovered() {
            hovered = cell;
        }
        if p.response().clicked() {
            clicked = cell;
        }
    });
    if let Some((i, j)) = clicked {
        if let Ok(d) = cell_design(view.shared, i, j) {
            actions.push(Action::EditDesign(Box::new(d)));
        }
    }
    heat::colour_bar(ui, range, unit, &levels);
    let failed = snap
        .map
        .cells
        .iter()
        .flatten()
        .filter(|c| c.is_err())
        .count();
    ui.horizontal_wrapped(|ui| {
        match hovered.and_then(|(i, j)| snap.readout(i, j)) {
            Some(text) => ui.label(text),
            None => ui.label("hover a cell for its value; click it to load that design"),
        };
        if marker.is_none() {
            ui.label("(the current design's value of an axis is left to a rule: no marker)");
        }
    });
    if failed > 0 {
        let first = snap
            .map
            .cells
            .iter()
            .flatten()
            .find_map(|c| c.as_ref().err());
        ui.label(format!(
            "{failed} cells without a value (grey); the first: {}",
            first.map_or("", String::as_str)
        ));
    }
}

fn axis_label(param: &str, log: bool) -> String {
    if log {
        format!("{param} (log)")
    } else {
        param.to_string()
    }
}
