//! How the app looks, for a desk or a lecture room: an embedded font with the math glyphs, UI
//! zoom (Ctrl +/−/0, egui's own shortcuts, remembered in the persisted state), a light theme,
//! thick plot lines. The app installs the fonts at start ([`install_fonts`]) and applies the
//! remembered settings before anything is drawn each frame ([`apply`]); the lesson strip only
//! offers the switches ([`presentation_bar`]).

use crate::state::Presentation;

/// DejaVu Sans cut to Latin, Greek, sub/superscripts, arrows and the mathematical operators
/// (licence in the same folder): ω₁, ψ, ∠, ≤, √, ∞ without ASCII stand-ins.
const MATH_FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans-math.ttf");

/// Add the math font behind egui's own fonts (it only supplies the glyphs they lack). Once per
/// context.
pub fn install_fonts(ctx: &egui::Context) {
    let id = egui::Id::unique("resetlab-math-font");
    if ctx.data(|d| d.get_temp::<bool>(id)).unwrap_or(false) {
        return;
    }
    ctx.data_mut(|d| d.insert_temp(id, true));
    ctx.add_font(egui::epaint::text::FontInsert::new(
        "DejaVuSans-math",
        egui::FontData::from_static(MATH_FONT),
        [egui::FontFamily::Proportional, egui::FontFamily::Monospace]
            .into_iter()
            .map(|family| egui::epaint::text::InsertFontFamily {
                family,
                priority: egui::epaint::text::FontPriority::Lowest,
            })
            .collect(),
    ));
}

/// Apply the remembered presentation to the context (theme, zoom) and take up a zoom changed by
/// the keyboard; what to remember, when it changed.
pub fn sync(ctx: &egui::Context, p: &Presentation, first_frame: bool) -> Option<Presentation> {
    let theme = if p.light {
        egui::ThemePreference::Light
    } else {
        egui::ThemePreference::Dark
    };
    if ctx.options(|o| o.theme_preference) != theme {
        ctx.set_theme(theme);
    }
    if first_frame {
        ctx.set_zoom_factor(p.zoom.clamp(0.5, 3.0));
        return None;
    }
    let z = ctx.zoom_factor();
    ((z - p.zoom).abs() > 1e-4).then(|| Presentation {
        zoom: z,
        ..p.clone()
    })
}

/// The presentation switches (top bar); the new settings when one changed.
pub fn presentation_bar(ui: &mut egui::Ui, p: &Presentation) -> Option<Presentation> {
    let mut q = p.clone();
    if ui.button("A−").on_hover_text("Smaller (Ctrl −)").clicked() {
        q.zoom = (q.zoom / 1.1).max(0.5);
    }
    ui.label(format!("{:.0} %", p.zoom * 100.0));
    if ui.button("A+").on_hover_text("Larger (Ctrl +)").clicked() {
        q.zoom = (q.zoom * 1.1).min(3.0);
    }
    if ui.button("100 %").on_hover_text("Ctrl 0").clicked() {
        q.zoom = 1.0;
    }
    ui.checkbox(&mut q.light, "Light theme")
        .on_hover_text("A light theme for projectors");
    ui.checkbox(&mut q.thick_lines, "Thick lines")
        .on_hover_text("Thicker plot lines for the back of the room");
    if (q.zoom - p.zoom).abs() > 1e-6 {
        ui.ctx().set_zoom_factor(q.zoom);
    }
    (q != *p).then_some(q)
}

/// The plot line width to use.
pub fn line_width(p: &Presentation) -> f32 {
    if p.thick_lines {
        3.5
    } else {
        1.5
    }
}

/// Apply `p` to the context for this frame (theme, zoom, plot line width); what to remember
/// when the keyboard changed the zoom.
pub fn apply(ctx: &egui::Context, p: &Presentation, first_frame: bool) -> Option<Presentation> {
    install_fonts(ctx);
    let changed = sync(ctx, p, first_frame);
    let width = line_width(changed.as_ref().unwrap_or(p));
    crate::style::set_line_width(ctx, width);
    changed
}
