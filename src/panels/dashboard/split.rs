//! The dashboard's splitters: the gap between the two columns and the gaps between the rows
//! can be dragged (double-click puts them back to the equal split). Where they sit is kept in
//! egui's memory as fractions, so the layout follows the window's size.

use egui::{CursorIcon, Id, Pos2, Rect, Role, Sense, WidgetInfo};

/// No plot narrower or lower than this (points), unless the window cannot hold that.
pub(super) const MIN_PX: f32 = 120.0;

/// The splits as fractions of the space the plots share (a view's own layout, in egui's memory).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Splits {
    /// The left column's share of the two columns' width.
    left: f32,
    /// Where row 1 ends, as a share of the three rows' height.
    row1_end: f32,
    /// Where row 2 ends, as a share of the three rows' height.
    row2_end: f32,
}

impl Default for Splits {
    /// Today's equal split: two equal columns, three equal rows.
    fn default() -> Self {
        Self {
            left: 0.5,
            row1_end: 1.0 / 3.0,
            row2_end: 2.0 / 3.0,
        }
    }
}

fn id() -> Id {
    Id::unique("dashboard-splits")
}

/// `v` within `lo..=hi`, `lo` winning if the range is empty (a window too small for the minimum).
fn within(v: f32, lo: f32, hi: f32) -> f32 {
    v.min(hi).max(lo)
}

impl Splits {
    pub fn load(ctx: &egui::Context) -> Self {
        ctx.data(|d| d.get_temp::<Self>(id())).unwrap_or_default()
    }

    pub fn store(self, ctx: &egui::Context) {
        ctx.data_mut(|d| d.insert_temp(id(), self));
    }

    /// The widths of the left and right column out of `total` (the gap excluded).
    pub fn columns(&self, total: f32) -> (f32, f32) {
        let min = MIN_PX.min(total / 2.0);
        let left = within(self.left * total, min, total - min);
        (left, total - left)
    }

    /// The heights of row 1 and row 2 out of `total`, the three rows' height (gaps excluded);
    /// the last row takes the rest.
    pub fn rows(&self, total: f32) -> (f32, f32) {
        let (b1, b2) = self.row_ends(total);
        (b1, b2 - b1)
    }

    /// Where rows 1 and 2 end (points from the top of row 1, gaps excluded), clamped so that
    /// every row keeps its minimum.
    fn row_ends(&self, total: f32) -> (f32, f32) {
        let min = MIN_PX.min(total / 3.0);
        let b1 = within(self.row1_end * total, min, total - 2.0 * min);
        let b2 = within(self.row2_end * total, b1 + min, total - min);
        (b1, b2)
    }

    pub fn reset_columns(&mut self) {
        self.left = Self::default().left;
    }

    pub fn reset_rows(&mut self) {
        let d = Self::default();
        (self.row1_end, self.row2_end) = (d.row1_end, d.row2_end);
    }

    /// Move the column split to `left` points (clamped).
    pub fn set_left(&mut self, left: f32, total: f32) {
        let min = MIN_PX.min(total / 2.0);
        self.left = within(left, min, total - min) / total;
    }

    /// Move the end of row 1 to `end` points below row 1's top (row 2 gives or takes; the
    /// last row keeps its height).
    pub fn set_row1_end(&mut self, end: f32, total: f32) {
        let min = MIN_PX.min(total / 3.0);
        let (_, b2) = self.row_ends(total);
        self.row1_end = within(end, min, b2 - min) / total;
        self.row2_end = b2 / total;
    }

    /// Move the end of row 2 (the last row gives or takes; row 1 keeps its height).
    pub fn set_row2_end(&mut self, end: f32, total: f32) {
        let min = MIN_PX.min(total / 3.0);
        let (b1, _) = self.row_ends(total);
        self.row1_end = b1 / total;
        self.row2_end = within(end, b1 + min, total - min) / total;
    }
}

/// What the user did to a splitter this frame.
pub(super) enum Moved {
    /// Dragged: where its centre line should now be (screen points along the drag axis).
    To(f32),
    /// Double-clicked: back to the equal split.
    Reset,
}

/// A splitter over the gap `gap` between two plots, `across` true for a vertical gap (dragged
/// left and right). Its grab area is at least 8 points thick (the gap between rows is 3), and it
/// is drawn only when hovered or dragged, so the dashboard looks as before.
pub(super) fn splitter(
    ui: &egui::Ui,
    id: Id,
    gap: Rect,
    across: bool,
    label: &'static str,
) -> Option<Moved> {
    let grab = 2.0 * ui.style().interaction.resize_grab_radius_side.max(4.0);
    let size = if across {
        egui::vec2(gap.width().max(grab), gap.height())
    } else {
        egui::vec2(gap.width(), gap.height().max(grab))
    };
    let hit = Rect::from_center_size(gap.center(), size);
    let cursor = if across {
        CursorIcon::ResizeHorizontal
    } else {
        CursorIcon::ResizeVertical
    };
    let r = ui.interact(hit, id, Sense::click_and_drag());
    r.widget_info(|| WidgetInfo::labeled(Role::Splitter, true, label));
    let r = r.on_hover_and_drag_cursor(cursor);
    if r.hovered() || r.dragged() {
        let stroke = if r.dragged() {
            ui.visuals().widgets.active.fg_stroke
        } else {
            ui.visuals().widgets.hovered.fg_stroke
        };
        let c = gap.center();
        let (a, b) = if across {
            (Pos2::new(c.x, gap.top()), Pos2::new(c.x, gap.bottom()))
        } else {
            (Pos2::new(gap.left(), c.y), Pos2::new(gap.right(), c.y))
        };
        ui.painter().line_segment([a, b], stroke);
    }
    if r.double_clicked() {
        return Some(Moved::Reset);
    }
    let along = |p: Pos2| if across { p.x } else { p.y };
    let centre = along(gap.center());
    // Where in the grab area the press landed, so the split does not jump to the pointer.
    let offset_id = id.with("grab-offset");
    if r.drag_started() {
        let press = ui.input(|i| i.pointer.press_origin()).map(along);
        let offset = press.map_or(0.0, |p| p - centre);
        ui.data_mut(|d| d.insert_temp(offset_id, offset));
    }
    if r.dragged() {
        let offset = ui.data(|d| d.get_temp::<f32>(offset_id)).unwrap_or(0.0);
        let pointer = r.interact_pointer_pos().map(along)?;
        return Some(Moved::To(pointer - offset));
    }
    None
}
