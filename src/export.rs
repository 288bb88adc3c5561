//! What leaves the app as a file: CSV of a view's series, a PNG of the plot, the design JSON.
//! Where the bytes go (a file, a download) is the platform's business.

use std::fmt::Write as _;
use std::sync::{Arc, Mutex};

use resetlab_core::design::Design;
use resetlab_core::sim::SimResult;

use crate::platform::save_bytes;
use crate::state::{AppState, SharedState, Tab};

/// The file name of an export of a view: `resetlab-<view>.<ext>`.
pub fn file_name(tab: Tab, ext: &str) -> String {
    format!("resetlab-{tab:?}.{ext}").to_lowercase()
}

/// Frequency series as CSV (long format: one row per series and frequency, units in the header).
pub fn freq_csv(f_hz: &[f64], head: &str, series: &[(String, &[f64])]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "series,frequency (Hz),{head}");
    for (name, ys) in series {
        for (f, y) in f_hz.iter().zip(ys.iter()) {
            let _ = writeln!(out, "{name},{f:e},{y:e}");
        }
    }
    out
}

/// A closed-loop run as CSV: t, r, e, u, y.
pub fn time_csv(run: &SimResult) -> String {
    let c = &run.signals;
    let mut out = String::new();
    // The element's output and resetting state, where the loop has a reset element: u_R jumps at
    // the resets, which fall between samples (the instants and both sides of each jump are the
    // CLI's `resets_s` and `u_r_at_resets`).
    let element = c.u_r.len() == c.t.len() && c.x_reset.len() == c.t.len() && !c.t.is_empty();
    let _ = write!(
        out,
        "t (s),r (reference),e (tracking error; closed loop; exact hybrid simulation; law {}),u (plant input),y (plant output)",
        run.law
    );
    if element {
        let _ = write!(
            out,
            ",u_R (reset element output; jumps at the {} resets),x_r (resetting state)",
            c.resets_s.len()
        );
    }
    out.push('\n');
    for i in 0..c.t.len() {
        let _ = write!(
            out,
            "{:e},{:e},{:e},{:e},{:e}",
            c.t[i], c.r[i], c.e[i], c.u[i], c.y[i]
        );
        if element {
            let _ = write!(out, ",{:e},{:e}", c.u_r[i], c.x_reset[i]);
        }
        out.push('\n');
    }
    out
}

/// Save a view's CSV; the notice for the user.
pub fn save_csv(tab: Tab, csv: &str) -> String {
    save_bytes(&file_name(tab, "csv"), csv.as_bytes(), "text/plain")
}

/// Save the design in the CLI's schema; the notice for the user.
pub fn save_design(design: &Design) -> String {
    let json = serde_json::to_string_pretty(design).unwrap_or_default();
    save_bytes("resetlab-design.json", json.as_bytes(), "text/plain")
}

/// What "Copy link" puts on the clipboard: the page's (or the configured web build's) URL with
/// the state, or natively without one the `RESETLAB_STATE='v1=…'` line that restores it.
pub fn link_text(state: &SharedState) -> String {
    let fragment = crate::share::encode(state);
    match crate::platform::page_base_url() {
        Some(base) => format!("{base}#{fragment}"),
        None => format!("RESETLAB_STATE='{fragment}'"),
    }
}

/// Put a link that restores the shared state on the clipboard; the notice for the user. A link
/// never drops data silently: a design holding measured data, or too large for a link, gets no
/// link (the clipboard is left alone) and the notice says to save the design JSON instead.
pub fn copy_link(ctx: &egui::Context, state: &AppState) -> String {
    if let Some(why) = crate::share::refusal(&state.shared) {
        return why;
    }
    let text = link_text(&state.shared);
    let mut notice = if text.starts_with("RESETLAB_STATE=") {
        format!(
            "copied the RESETLAB_STATE=... line (start the app with it; set {} to the web build's URL to copy a link)",
            crate::platform::WEB_URL_VAR
        )
    } else {
        "link copied to the clipboard".into()
    };
    if !state.plant_variations.is_empty() {
        notice.push_str(
            "; the measured FRF drawn beside the plant on the Bode view is not in the link (open its CSV again)",
        );
    }
    ctx.copy_text(text);
    notice
}

/// RGBA PNG of an egui image.
pub fn encode_png(img: &egui::ColorImage) -> Result<Vec<u8>, String> {
    let [w, h] = img.size;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        let data: Vec<u8> = img
            .pixels
            .iter()
            .flat_map(|c| c.to_srgba_unmultiplied())
            .collect();
        writer.write_image_data(&data).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// A screenshot asked for in one frame, delivered by the integration in a later one.
#[derive(Clone, Default)]
pub struct Screenshot(Arc<Mutex<Option<Arc<egui::ColorImage>>>>);

impl Screenshot {
    /// Ask the integration for a screenshot of the next frame.
    pub fn request(&self, ctx: &egui::Context) {
        let (slot, waker) = (self.0.clone(), ctx.clone());
        ctx.request_screenshot(move |img| {
            if let Ok(mut s) = slot.lock() {
                *s = Some(img);
            }
            waker.request_repaint();
        });
    }

    /// Once it has arrived: crop it to `plot`, encode PNG, save it; the notice for the user.
    pub fn finish(
        &self,
        ctx: &egui::Context,
        plot: Option<egui::Rect>,
        tab: Tab,
    ) -> Option<String> {
        let img = self.0.lock().ok().and_then(|mut s| s.take())?;
        let region = match plot {
            Some(r) => img.region(&r, Some(ctx.pixels_per_point())),
            None => (*img).clone(),
        };
        Some(match encode_png(&region) {
            Ok(bytes) => save_bytes(&file_name(tab, "png"), &bytes, "image/png"),
            Err(e) => format!("Error: PNG encoding failed: {e}"),
        })
    }
}
