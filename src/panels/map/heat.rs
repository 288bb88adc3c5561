//! Drawing a map: the cells as a texture (one pixel per cell, nearest filtering) at the axes'
//! coordinates (log₁₀ of a log axis), failed cells grey, the colour bar, the contour lines
//! (the core's marching squares) and which cell a plot position is in.

use egui::{Color32, ColorImage, TextureOptions};
use egui_plot::{Line, PlotImage, PlotPoint, PlotPoints, PlotUi};
use resetlab_core::map::contour::contour;
use resetlab_core::palette;

use crate::tasks::map::MapSnapshot;

/// The plotted coordinates of one axis: its values, or their log₁₀ on a log axis.
pub struct PlotAxis {
    pub at: Vec<f64>,
    /// The distance between neighbours (a one-value axis gets a nominal width).
    pub step: f64,
    pub log: bool,
}

impl PlotAxis {
    pub fn new(values: &[f64], log: bool) -> Self {
        let at: Vec<f64> = if log {
            values.iter().map(|v| v.log10()).collect()
        } else {
            values.to_vec()
        };
        let step = match at.as_slice() {
            [a, .., b] => (b - a) / (at.len() - 1) as f64,
            [_] if log => 0.1,
            [v] => (v.abs() * 0.1).max(1e-3),
            [] => 1.0,
        };
        Self { at, step, log }
    }

    /// The plotted coordinate of a value of the parameter.
    pub fn plot(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }

    /// The index of the cell that holds plotted coordinate `p` (within half a step).
    pub fn index(&self, p: f64) -> Option<usize> {
        let first = *self.at.first()?;
        let k = ((p - first) / self.step).round();
        (k >= 0.0 && (k as usize) < self.at.len()).then_some(k as usize)
    }

    /// The centre and the size of the whole axis (half a step beyond the ends).
    fn span(&self) -> (f64, f64) {
        let (a, b) = (self.at[0], self.at[self.at.len() - 1]);
        ((a + b) / 2.0, b - a + self.step)
    }
}

/// The lowest and highest value shown (`None`: no value yet).
pub fn value_range(snap: &MapSnapshot) -> Option<(f64, f64)> {
    let (nx, ny) = (snap.map.xs.len(), snap.map.ys.len());
    let mut range: Option<(f64, f64)> = None;
    for j in 0..ny {
        for i in 0..nx {
            if let Some(Ok(v)) = snap.shown(i, j) {
                let (lo, hi) = range.unwrap_or((*v, *v));
                range = Some((lo.min(*v), hi.max(*v)));
            }
        }
    }
    range
}

/// The colour of value `v` on the range.
pub fn colour(v: f64, (lo, hi): (f64, f64)) -> Color32 {
    let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    let [r, g, b] = palette::sequential(t);
    Color32::from_rgb(r, g, b)
}

/// One pixel per cell, row 0 at the top (the highest y); a cell not shown yet is transparent.
pub fn image(snap: &MapSnapshot, range: Option<(f64, f64)>) -> ColorImage {
    let (nx, ny) = (snap.map.xs.len(), snap.map.ys.len());
    let [r, g, b] = palette::NO_VALUE;
    let grey = Color32::from_rgb(r, g, b);
    let mut pixels = Vec::with_capacity(nx * ny);
    for row in 0..ny {
        let j = ny - 1 - row;
        for i in 0..nx {
            pixels.push(match (snap.shown(i, j), range) {
                (Some(Ok(v)), Some(range)) => colour(*v, range),
                (Some(_), _) => grey,
                (None, _) => Color32::TRANSPARENT,
            });
        }
    }
    ColorImage::new([nx, ny], pixels)
}

/// The map's cells into the plot, as an image (uploaded once per change of the pixels).
pub fn draw_cells(
    p: &mut PlotUi<'_>,
    ctx: &egui::Context,
    img: ColorImage,
    x: &PlotAxis,
    y: &PlotAxis,
) {
    let tex = ctx.load_texture_cached(
        "resetlab-map",
        egui::Id::unique("resetlab-map-texture"),
        img,
        TextureOptions::NEAREST,
    );
    let ((cx, w), (cy, h)) = (x.span(), y.span());
    p.image(PlotImage::new(
        "map",
        tex.id(),
        PlotPoint::new(cx, cy),
        egui::vec2(w as f32, h as f32),
    ));
}

/// The contour segments of `level` over the values shown, in plotted coordinates.
pub fn contour_segments(
    snap: &MapSnapshot,
    x: &PlotAxis,
    y: &PlotAxis,
    level: f64,
) -> Vec<[[f64; 2]; 2]> {
    let (nx, ny) = (snap.map.xs.len(), snap.map.ys.len());
    let z: Vec<Option<f64>> = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .map(|(i, j)| snap.shown(i, j).and_then(|c| c.as_ref().ok().copied()))
        .collect();
    contour(&x.at, &y.at, &z, level)
}

/// The contour lines, one colour for all, a label per level in the legend.
pub fn draw_contours(
    p: &mut PlotUi<'_>,
    snap: &MapSnapshot,
    x: &PlotAxis,
    y: &PlotAxis,
    levels: &[f64],
    unit: &str,
) {
    for &level in levels {
        let name = format!("contour {level} {unit}");
        for [a, b] in contour_segments(snap, x, y, level) {
            p.line(
                Line::new(name.clone(), PlotPoints::from(vec![a, b]))
                    .color(Color32::WHITE)
                    .width(1.5),
            );
        }
    }
}

/// The colour bar under the map: the scale from lo to hi with their labels and the unit, a
/// tick at each contour level, the grey of a cell without a value.
pub fn colour_bar(ui: &mut egui::Ui, range: Option<(f64, f64)>, unit: &str, levels: &[f64]) {
    let Some((lo, hi)) = range else {
        ui.label("no value yet");
        return;
    };
    ui.horizontal(|ui| {
        ui.label(format!("{lo:.4} {unit}"));
        let width = (ui.available_width() - 220.0).clamp(80.0, 500.0);
        let (rect, _) = ui.allocate_exact_size(egui::vec2(width, 16.0), egui::Sense::hover());
        let painter = ui.painter_at(rect);
        let steps = 64;
        for k in 0..steps {
            let t0 = k as f32 / steps as f32;
            let t1 = (k + 1) as f32 / steps as f32;
            let r = egui::Rect::from_min_max(
                egui::pos2(rect.left() + t0 * width, rect.top()),
                egui::pos2(rect.left() + t1 * width + 0.5, rect.bottom()),
            );
            let v = lo + (hi - lo) * (k as f64 + 0.5) / steps as f64;
            painter.rect_filled(r, 0.0, colour(v, (lo, hi)));
        }
        for &l in levels.iter().filter(|l| (lo..=hi).contains(*l) && hi > lo) {
            let xp = rect.left() + ((l - lo) / (hi - lo)) as f32 * width;
            painter.line_segment(
                [egui::pos2(xp, rect.top()), egui::pos2(xp, rect.bottom())],
                egui::Stroke::new(1.5, Color32::WHITE),
            );
        }
        ui.label(format!("{hi:.4} {unit}"));
        let [r, g, b] = palette::NO_VALUE;
        let (sw, _) = ui.allocate_exact_size(egui::vec2(16.0, 16.0), egui::Sense::hover());
        ui.painter()
            .rect_filled(sw, 0.0, Color32::from_rgb(r, g, b));
        ui.label("no value");
    });
}
