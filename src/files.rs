//! Opening a file the user chooses: a file dialog (natively the XDG portal or zenity through rfd,
//! off the frame so the UI keeps drawing; in the browser its file input), or a file dropped on the
//! window. Both end in the same slot, read by the app on its next frame. A design JSON (or a link
//! in a text file) loads as a design; FRF data (a `.csv` or `.txt` file, or whatever "Open FRF…"
//! chose) becomes the plant.

use std::sync::{Arc, Mutex};

/// What a dialog or a drop delivered.
pub enum Opened {
    /// A file's name and contents.
    File(String, Vec<u8>),
    /// An FRF file's name and contents (for the plant).
    Frf(String, Vec<u8>),
    /// The file could not be read.
    Failed(String),
    /// No file was chosen (cancelled, or no dialog could be shown).
    NoneChosen,
}

/// Where a dialog started in one frame leaves its result for a later frame.
#[derive(Clone, Default)]
pub struct OpenSlot(Arc<Mutex<Option<Opened>>>);

impl OpenSlot {
    /// Take the result, if the dialog has finished.
    pub fn take(&self) -> Option<Opened> {
        self.0.lock().ok().and_then(|mut s| s.take())
    }

    fn put(&self, opened: Opened) {
        if let Ok(mut s) = self.0.lock() {
            *s = Some(opened);
        }
    }
}

/// Show a dialog for one design JSON, or (`frf`) one FRF file (CSV) for the plant; the result goes
/// to `slot` and wakes the UI. The notice for the user meanwhile.
pub fn pick(slot: OpenSlot, ctx: egui::Context, frf: bool) -> String {
    let (title, what, extensions): (_, _, &[&str]) = if frf {
        (
            "Open FRF data for the plant",
            "FRF data (CSV)",
            &["csv", "txt"],
        )
    } else {
        ("Open a resetlab design", "design JSON", &["json"])
    };
    crate::platform::spawn_future(async move {
        let file = rfd::AsyncFileDialog::new()
            .set_title(title)
            .add_filter(what, extensions)
            .pick_file()
            .await;
        slot.put(match file {
            Some(f) if frf => Opened::Frf(f.file_name(), f.read().await),
            Some(f) => Opened::File(f.file_name(), f.read().await),
            None => Opened::NoneChosen,
        });
        ctx.request_repaint();
    });
    format!("choosing {}...", if frf { "an FRF file" } else { "a file" })
}

/// Read a file dropped on the window into `slot` (at once natively, later on the web).
fn read_dropped(file: &egui::DroppedFileHandle, slot: &OpenSlot, ctx: &egui::Context) {
    let name = file
        .path()
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "the dropped file".into());
    let (slot, ctx) = (slot.clone(), ctx.clone());
    crate::platform::read_dropped(file, move |bytes| {
        slot.put(match bytes {
            Ok(b) if crate::plant::is_frf_file(&name) => Opened::Frf(name, b),
            Ok(b) => Opened::File(name, b),
            Err(e) => Opened::Failed(format!("could not read {name}: {e}")),
        });
        ctx.request_repaint();
    });
}

/// While files hover over the window: say what dropping one does.
fn drop_hint(ctx: &egui::Context) {
    if ctx.input(|i| i.raw.hovered_files.is_empty()) {
        return;
    }
    egui::Area::new(egui::Id::unique("drop-hint"))
        .order(egui::Order::Foreground)
        .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.heading("Drop a design JSON to load it, or FRF data (.csv) for the plant");
            });
        });
}

/// This frame's files: read the ones dropped on the window into `slot`, show the drop hint, and
/// take what a dialog or an earlier drop delivered. One design at a time: of several files
/// dropped together the last one wins.
pub fn take(slot: &OpenSlot, ctx: &egui::Context) -> Option<Opened> {
    for file in &ctx.input(|i| i.raw.dropped_files.clone()) {
        read_dropped(file, slot, ctx);
    }
    let opened = slot.take();
    drop_hint(ctx);
    opened
}
