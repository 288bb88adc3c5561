//! The loop's block diagram, drawn with egui's painter:
//!
//! ```text
//!                        ┌ C_s ┐- - q - -┐ (reset input)
//! r ─►(Σ)─ e ─► C_pre ─ v ─┼──────────► R ──►(Σ)─► C_pos ─► G ──┬─► y
//!      ▲−                  └──► C_par ──────────┘+              │
//!      └─────────────────────────────────────────────────────────┘
//! ```
//!
//! Each block is a box with its name and its factors' short formulas; the selected one is
//! highlighted, hovering shows every factor with its values, and a click selects it (each box is
//! also an accessible button named "<block> block").

use std::sync::Arc;

use egui::text::{LayoutJob, TextWrapping};
use egui::{Align2, Color32, FontId, Galley, Painter, Pos2, Rect, Sense, Shape, Stroke, Vec2};

use super::text::BoxSpec;
use super::BlockId;

/// The diagram's width in its own units (scaled to the width on screen).
const UNITS: f32 = 1000.0;
/// Lines a box shows before it says how many more there are.
const MAX_LINES: usize = 6;
const LINE_H: f32 = 16.0;
const HEADER_H: f32 = 20.0;
const GAP: f32 = 28.0;
const SUM_R: f32 = 11.0;

/// Where each block lies along the diagram (in `UNITS`) and in which row (−1 above the main
/// path, 0 on it, 1 below).
fn place(id: BlockId) -> (f32, f32, i8) {
    match id {
        BlockId::Pre => (78.0, 188.0, 0),
        BlockId::Trigger => (222.0, 342.0, -1),
        BlockId::Reset => (240.0, 360.0, 0),
        BlockId::Par => (240.0, 360.0, 1),
        BlockId::Pos => (440.0, 680.0, 0),
        BlockId::Plant => (715.0, 880.0, 0),
    }
}

/// The x (in `UNITS`) of the first summing junction, the branch point v, the second junction
/// and the output node y.
const SUM1: f32 = 45.0;
const V_NODE: f32 = 208.0;
const SUM2: f32 = 405.0;
const Y_NODE: f32 = 915.0;
/// Where the trigger's dashed path comes down into R's reset input.
const Q_X: f32 = 352.0;

fn box_height(lines: usize) -> f32 {
    HEADER_H + lines.min(MAX_LINES) as f32 * LINE_H + 8.0
}

/// Draw the diagram of `boxes` with `selected` highlighted; the block clicked, if any.
pub fn show(ui: &mut egui::Ui, boxes: &[BoxSpec], selected: BlockId) -> Option<BlockId> {
    let lines = |row: i8| {
        (boxes.iter())
            .filter(|b| place(b.id).2 == row)
            .map(|b| b.lines.len())
            .max()
            .unwrap_or(1)
    };
    let (h_top, h_main, h_bot) = (
        box_height(lines(-1)),
        box_height(lines(0)),
        box_height(lines(1)),
    );
    let width = ui.available_width().max(400.0);
    let height = 8.0 + h_top + GAP + h_main + GAP + h_bot + 30.0;
    let (resp, painter) = ui.allocate_painter(Vec2::new(width, height), Sense::hover());
    let area = resp.rect;
    let x = |u: f32| area.left() + u * area.width() / UNITS;
    let top = area.top() + 8.0;
    let main = top + h_top + GAP;
    let bottom = main + h_main + GAP;
    let rows = [(top, h_top), (main, h_main), (bottom, h_bot)];
    let rect_of = |id: BlockId| {
        let (x0, x1, row) = place(id);
        let (y0, h) = rows[(row + 1) as usize];
        Rect::from_min_max(Pos2::new(x(x0), y0), Pos2::new(x(x1), y0 + h))
    };
    let visuals = ui.visuals().clone();
    let ink = visuals.text_color();
    let faint = visuals.weak_text_color();
    let wire = Stroke::new(1.5, ink);
    let ym = main + h_main / 2.0;
    let yt = top + h_top / 2.0;
    let yb = bottom + h_bot / 2.0;
    let y_fb = bottom + h_bot + 20.0;
    let par_absent = boxes.iter().any(|b| b.id == BlockId::Par && b.absent);
    let par_wire = if par_absent {
        Stroke::new(1.0, faint)
    } else {
        wire
    };
    let p = |u: f32, y: f32| Pos2::new(x(u), y);
    let pre = rect_of(BlockId::Pre);
    let trig = rect_of(BlockId::Trigger);
    let reset = rect_of(BlockId::Reset);
    let par = rect_of(BlockId::Par);
    let pos = rect_of(BlockId::Pos);
    let plant = rect_of(BlockId::Plant);
    // The main path.
    arrow(
        &painter,
        &[p(5.0, ym), p(SUM1, ym) - Vec2::X * SUM_R],
        wire,
        false,
    );
    arrow(
        &painter,
        &[p(SUM1, ym) + Vec2::X * SUM_R, pre.left_center()],
        wire,
        false,
    );
    painter.line_segment([pre.right_center(), p(V_NODE, ym)], wire);
    painter.circle_filled(p(V_NODE, ym), 3.0, ink);
    arrow(&painter, &[p(V_NODE, ym), reset.left_center()], wire, false);
    arrow(
        &painter,
        &[reset.right_center(), p(SUM2, ym) - Vec2::X * SUM_R],
        wire,
        false,
    );
    arrow(
        &painter,
        &[p(SUM2, ym) + Vec2::X * SUM_R, pos.left_center()],
        wire,
        false,
    );
    arrow(
        &painter,
        &[pos.right_center(), plant.left_center()],
        wire,
        false,
    );
    painter.line_segment([plant.right_center(), p(Y_NODE, ym)], wire);
    painter.circle_filled(p(Y_NODE, ym), 3.0, ink);
    arrow(&painter, &[p(Y_NODE, ym), p(985.0, ym)], wire, false);
    // The trigger: dashed from v into C_s, and from C_s into R's reset input.
    let dash = Stroke::new(1.5, ink);
    let q_in = [p(V_NODE, ym), p(V_NODE, yt), trig.left_center()];
    arrow(&painter, &q_in, dash, true);
    let q_out = [trig.right_center(), p(Q_X, yt), p(Q_X, reset.top())];
    arrow(&painter, &q_out, dash, true);
    // The parallel path and the feedback.
    let par_path = [p(V_NODE, ym), p(V_NODE, yb), par.left_center()];
    arrow(&painter, &par_path, par_wire, par_absent);
    let par_out = [par.right_center(), p(SUM2, yb), p(SUM2, ym + SUM_R)];
    arrow(&painter, &par_out, par_wire, par_absent);
    let feedback = [
        p(Y_NODE, ym),
        p(Y_NODE, y_fb),
        p(SUM1, y_fb),
        p(SUM1, ym + SUM_R),
    ];
    arrow(&painter, &feedback, wire, false);
    for c in [p(SUM1, ym), p(SUM2, ym)] {
        painter.circle_stroke(c, SUM_R, wire);
    }
    // The signals' names and the junctions' signs.
    let small = FontId::proportional(12.0);
    let label = |at: Pos2, text: &str, align: Align2| {
        painter.text(at, align, text, small.clone(), faint);
    };
    label(p(8.0, ym - 4.0), "r", Align2::LEFT_BOTTOM);
    label(p(62.0, ym - 4.0), "e", Align2::LEFT_BOTTOM);
    label(p(V_NODE + 4.0, ym - 4.0), "v", Align2::LEFT_BOTTOM);
    label(
        p(Q_X + 5.0, (yt + reset.top()) / 2.0),
        "q (resets R at 0)",
        Align2::LEFT_CENTER,
    );
    label(p(363.0, ym - 4.0), "u_R", Align2::LEFT_BOTTOM);
    label(p(SUM2 - 14.0, ym - 12.0), "+", Align2::CENTER_CENTER);
    label(p(SUM2 + 14.0, ym + 14.0), "+", Align2::CENTER_CENTER);
    label(p(SUM1 - 14.0, ym + 14.0), "−", Align2::CENTER_CENTER);
    label(p(SUM1 - 14.0, ym - 12.0), "+", Align2::CENTER_CENTER);
    label(p(684.0, ym - 4.0), "u", Align2::LEFT_BOTTOM);
    label(p(Y_NODE + 8.0, ym - 4.0), "y", Align2::LEFT_BOTTOM);
    // The boxes, last: they are what a pointer finds.
    let mut clicked = None;
    for b in boxes {
        let rect = rect_of(b.id);
        if block_box(ui, &painter, rect, b, b.id == selected) {
            clicked = Some(b.id);
        }
    }
    clicked
}

/// One block's box; whether it was clicked.
fn block_box(ui: &egui::Ui, painter: &Painter, rect: Rect, b: &BoxSpec, selected: bool) -> bool {
    let id = ui.scope_id().with(("loop-block", b.id.name()));
    let resp = ui.interact(rect, id, Sense::click());
    let name = format!("{} block", b.id.name());
    resp.widget_info(|| {
        egui::WidgetInfo::selected(egui::accesskit::Role::Button, true, selected, &name)
    });
    let v = ui.visuals();
    let (fill, stroke) = if selected {
        let c = v.selection.stroke.color;
        (
            v.selection.bg_fill.gamma_multiply(0.35),
            Stroke::new(2.5, c),
        )
    } else if resp.hovered() {
        (v.faint_bg_color, v.widgets.hovered.fg_stroke)
    } else {
        (
            v.extreme_bg_color,
            Stroke::new(1.0, v.widgets.noninteractive.fg_stroke.color),
        )
    };
    let text_color = if b.absent && !selected {
        v.weak_text_color()
    } else {
        v.text_color()
    };
    if b.absent && !selected {
        painter.rect_filled(rect, 4.0, fill);
        let c = [
            rect.left_top(),
            rect.right_top(),
            rect.right_bottom(),
            rect.left_bottom(),
            rect.left_top(),
        ];
        painter.extend(Shape::dashed_line(
            &c,
            Stroke::new(1.0, text_color),
            5.0,
            4.0,
        ));
    } else {
        painter.rect(rect, 4.0, fill, stroke, egui::StrokeKind::Inside);
    }
    let w = rect.width() - 8.0;
    let header = fitted(
        painter,
        b.id.header(),
        FontId::proportional(14.0),
        text_color,
        w,
    );
    let mut y = rect.top() + 3.0;
    put(painter, &header, rect.center().x, y, text_color);
    y += HEADER_H;
    let n = b.lines.len();
    let shown = if n > MAX_LINES { MAX_LINES - 1 } else { n };
    let more = (n > shown).then(|| format!("… {} more", n - shown));
    for line in b.lines.iter().take(shown).chain(more.as_ref()) {
        let g = fitted(painter, line, FontId::proportional(13.0), text_color, w);
        put(painter, &g, rect.center().x, y, text_color);
        y += LINE_H;
    }
    let resp = resp.on_hover_text(&b.details);
    resp.clicked()
}

/// `text` on one line, elided with "…" beyond `max_w`.
fn fitted(painter: &Painter, text: &str, font: FontId, color: Color32, max_w: f32) -> Arc<Galley> {
    let mut job = LayoutJob::simple_singleline(text.to_string(), font, color);
    job.wrap = TextWrapping::truncate_at_width(max_w.max(10.0));
    painter.layout_job(job)
}

/// A galley centred on `cx`, its top at `y`.
fn put(painter: &Painter, g: &Arc<Galley>, cx: f32, y: f32, color: Color32) {
    let at = Pos2::new(cx - g.size().x / 2.0, y);
    painter.galley(at, g.clone(), color);
}

/// A wire through `points` (dashed or not) with an arrow head at its end.
fn arrow(painter: &Painter, points: &[Pos2], stroke: Stroke, dashed: bool) {
    if dashed {
        painter.extend(Shape::dashed_line(points, stroke, 6.0, 4.0));
    } else {
        painter.line(points.to_vec(), stroke);
    }
    let [.., a, b] = points else {
        return;
    };
    let dir = (*b - *a).normalized();
    if !dir.x.is_finite() || !dir.y.is_finite() {
        return;
    }
    let normal = Vec2::new(-dir.y, dir.x);
    let head = vec![
        *b,
        *b - dir * 8.0 + normal * 4.0,
        *b - dir * 8.0 - normal * 4.0,
    ];
    painter.add(Shape::convex_polygon(head, stroke.color, Stroke::NONE));
}
