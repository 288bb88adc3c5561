//! Opening a file the user chooses: a file dialog (natively the XDG portal or zenity through rfd,
//! on a thread so the UI keeps drawing; in the browser its file input), or a file dropped on the
//! window. Both end in the same slot, read by the app on its next frame.

use std::sync::{Arc, Mutex};

/// What a dialog or a drop delivered.
pub enum Opened {
    /// A file's name and contents.
    File(String, Vec<u8>),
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

/// Show a dialog for one JSON file; the result goes to `slot` and wakes the UI.
pub fn pick_json(slot: OpenSlot, ctx: egui::Context) {
    let job = async move {
        let file = rfd::AsyncFileDialog::new()
            .set_title("Open a resetlab design")
            .add_filter("design JSON", &["json"])
            .pick_file()
            .await;
        slot.put(match file {
            Some(f) => Opened::File(f.file_name(), f.read().await),
            None => Opened::NoneChosen,
        });
        ctx.request_repaint();
    };
    #[cfg(target_arch = "wasm32")]
    wasm_bindgen_futures::spawn_local(job);
    #[cfg(not(target_arch = "wasm32"))]
    {
        // A thread, not the UI loop: a portal dialog blocks until the user answers.
        std::thread::spawn(move || pollster::block_on(job));
    }
}

/// Read a file dropped on the window into `slot`: at once natively, through a promise on the web
/// (browsers only read files asynchronously).
pub fn read_dropped(file: &egui::DroppedFileHandle, slot: &OpenSlot, ctx: &egui::Context) {
    let name = file
        .path()
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "the dropped file".into());
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = ctx;
        slot.put(match file.bytes() {
            Ok(b) => Opened::File(name, b),
            Err(e) => Opened::Failed(format!("could not read {name}: {e}")),
        });
    }
    #[cfg(target_arch = "wasm32")]
    {
        let (file, slot, ctx) = (file.clone(), slot.clone(), ctx.clone());
        wasm_bindgen_futures::spawn_local(async move {
            slot.put(match file.bytes_async().await {
                Ok(b) => Opened::File(name, b),
                Err(e) => Opened::Failed(format!("could not read {name}: {e}")),
            });
            ctx.request_repaint();
        });
    }
}
