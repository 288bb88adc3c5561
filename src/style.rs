//! How the plots look, the same in every view: one colour per harmonic, one line style per
//! pinned design, the line width (thicker for a projector), the ω_lb and ω_c markers. Curves are
//! thinned to the plot's pixels in `thin` and drawn with their hover readout by `curves`.

use egui::Color32;
use egui_plot::{LineStyle, PlotUi, VLine};

use resetlab_core::palette::{self, Dash, Rgb};

/// A colour of the core's palette (the table the CLI's figures draw with too).
const fn rgb([r, g, b]: Rgb) -> Color32 {
    Color32::from_rgb(r, g, b)
}

/// Colour of harmonic `n` (odd n; n ≥ 9 grey): [`palette::harmonic`].
pub fn harmonic_color(n: usize) -> Color32 {
    rgb(palette::harmonic(n))
}

/// Line style of design `k`: 0 the current one (solid), 1… the pinned ones
/// ([`palette::design`]; egui_plot's dashes have the palette's golden-ratio gap).
pub fn design_style(k: usize) -> LineStyle {
    match palette::design(k) {
        Dash::Solid => LineStyle::Solid,
        Dash::Dashed { length } => LineStyle::Dashed { length },
        Dash::Dotted { spacing } => LineStyle::Dotted { spacing },
    }
}

/// A short sample of `style` in the text colour, drawn as the plots draw it (egui_plot's dash
/// length and golden-ratio gap, dots of the line's width), for a legend outside a plot.
pub fn line_sample(ui: &mut egui::Ui, style: LineStyle, width: f32) -> egui::Response {
    let (rect, response) = ui.allocate_exact_size(egui::vec2(36.0, 12.0), egui::Sense::hover());
    let color = ui.visuals().text_color();
    let (a, b) = (rect.left_center(), rect.right_center());
    let painter = ui.painter();
    match style {
        LineStyle::Solid => {
            painter.line_segment([a, b], egui::Stroke::new(width, color));
        }
        LineStyle::Dashed { length } => {
            let gap = length * (std::f32::consts::GOLDEN_RATIO - 1.0);
            let stroke = egui::Stroke::new(width, color);
            painter.extend(egui::Shape::dashed_line(&[a, b], stroke, length, gap));
        }
        LineStyle::Dotted { spacing } => {
            painter.extend(egui::Shape::dotted_line(&[a, b], color, spacing, width));
        }
    }
    response.on_hover_text(format!("{style} in the plots"))
}

/// Colours of the curves that are not harmonics.
pub const LINEAR_COLOR: Color32 = rgb(palette::LINEAR);
pub const PID_COLOR: Color32 = rgb(palette::PID);
/// ψ and the pseudo-sensitivity: the strongest text colour of the theme (near black on the
/// light theme, as in the paper's figures; near white on the dark one, where black would vanish).
pub fn pseudo_color(ctx: &egui::Context) -> Color32 {
    ctx.global_style().visuals.strong_text_color()
}
pub const SIM_COLOR: Color32 = rgb(palette::SIM);
pub const PAPER_COLOR: Color32 = rgb(palette::PAPER);
pub const RESET_COLOR: Color32 = Color32::RED;
/// ψ of the realised CRONE cascade beside the exact ψ.
pub const REALISED_COLOR: Color32 = rgb(palette::REALISED);

/// The k-th measured plant variation's points (the Bode view).
pub fn data_color(k: usize) -> Color32 {
    const DATA: [Color32; 4] = [PAPER_COLOR, REALISED_COLOR, PID_COLOR, SIM_COLOR];
    DATA[k % DATA.len()]
}
pub const BAND_COLOR: Color32 = Color32::from_rgba_premultiplied(120, 60, 0, 40);
/// A region where a sufficient condition holds (θ_N's arc under 180°).
pub const OK_COLOR: Color32 = Color32::from_rgba_premultiplied(0, 90, 30, 40);

/// The central panel without its fill: the window is cleared to the panel colour (the app's
/// `clear_color`), and painting it again is a window's worth of pixels per frame that a software
/// rasteriser (headless or GPU-less browsers) pays for.
pub fn central_frame(ctx: &egui::Context) -> egui::Frame {
    egui::Frame::central_panel(&ctx.global_style()).fill(Color32::TRANSPARENT)
}

/// Where the teaching strip leaves the plot line width of this frame (presentation: thick lines).
const LINE_WIDTH_ID: &str = "plot-line-width";

/// Publish the plot line width for this frame (the teaching strip does, once per frame).
pub fn set_line_width(ctx: &egui::Context, width: f32) {
    ctx.data_mut(|d| d.insert_temp(egui::Id::unique(LINE_WIDTH_ID), width));
}

/// The plot line width every view uses: 1.5 px, or thicker for a projector.
pub fn line_width(ctx: &egui::Context) -> f32 {
    ctx.data(|d| d.get_temp::<f32>(egui::Id::unique(LINE_WIDTH_ID)))
        .unwrap_or(1.5)
}

/// Mark ω_lb (dashed) and ω_c (dotted) on a log₁₀-frequency plot.
pub fn freq_markers(p: &mut PlotUi<'_>, w_lb_hz: &[f64], w_c_hz: Option<f64>) {
    // Thinner than the curves, but as thick as they get for a projector.
    let width = 0.75 * line_width(p.ctx());
    for f in w_lb_hz.iter().filter(|f| f.is_finite() && **f > 0.0) {
        p.vline(
            VLine::new(format!("ω_lb = {f:.3} Hz"), f.log10())
                .color(Color32::from_gray(90))
                .style(LineStyle::dashed_loose())
                .width(width),
        );
    }
    if let Some(f) = w_c_hz.filter(|f| f.is_finite() && *f > 0.0) {
        p.vline(
            VLine::new(format!("ω_c = {f:.1} Hz"), f.log10())
                .color(Color32::from_gray(90))
                .style(LineStyle::dotted_loose())
                .width(width),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The app's colours and line styles, as they were written here before they moved to the
    /// core's palette: bit for bit the same.
    #[test]
    fn the_app_draws_with_the_core_palette_unchanged() {
        let harmonics = [
            (1, Color32::from_rgb(0, 114, 189)),
            (3, Color32::from_rgb(217, 83, 25)),
            (5, Color32::from_rgb(237, 177, 32)),
            (7, Color32::from_rgb(126, 47, 142)),
            (9, Color32::from_gray(140)),
        ];
        for (n, c) in harmonics {
            assert_eq!(harmonic_color(n), c, "n = {n}");
            assert_eq!(c.to_array()[..3], palette::harmonic(n));
        }
        let styles = [
            LineStyle::Solid,
            LineStyle::dashed_loose(),
            LineStyle::dotted_dense(),
            LineStyle::dashed_dense(),
            LineStyle::dashed_dense(),
        ];
        for (k, s) in styles.into_iter().enumerate() {
            assert_eq!(design_style(k), s, "k = {k}");
        }
        assert_eq!(LINEAR_COLOR, Color32::from_rgb(119, 172, 48));
        assert_eq!(PID_COLOR, Color32::from_gray(110));
        assert_eq!(SIM_COLOR, Color32::from_rgb(200, 30, 30));
        assert_eq!(PAPER_COLOR, Color32::from_rgb(0, 150, 150));
        assert_eq!(REALISED_COLOR, Color32::from_rgb(77, 190, 238));
    }
}
