//! Every difference between the desktop and the browser, in one place: the clock, the page's
//! link and fragment, saving bytes, reading a dropped file, running a future, and background
//! threads (which exist natively only: nothing else in the app names `std::thread`).

/// How long work may run: on a worker thread, in bounded slices per frame, or at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Exec {
    /// Run to completion inside the frame that asks (deterministic: tests and benches).
    Inline,
    /// A bounded piece per frame: pieces until `budget_s` has passed, at least one.
    Sliced { budget_s: f64 },
    /// On a worker thread; the frame only collects the result.
    Worker,
}

/// What the running app uses: worker threads natively; time slices in the browser, which has
/// no threads.
pub fn default_exec() -> Exec {
    if cfg!(target_arch = "wasm32") {
        default_exec_web()
    } else {
        Exec::Worker
    }
}

/// The browser's slices: pieces until 12 ms of a frame are spent (at least one).
pub fn default_exec_web() -> Exec {
    Exec::Sliced { budget_s: 0.012 }
}

/// Start `f` on a named thread natively; `false` if none could be started (always in the
/// browser, which has no threads: the caller then works in time slices).
#[cfg(not(target_arch = "wasm32"))]
#[allow(clippy::disallowed_methods)] // The one place the app may start a thread.
pub fn spawn(name: &str, f: impl FnOnce() + Send + 'static) -> bool {
    std::thread::Builder::new()
        .name(name.into())
        .spawn(f)
        .is_ok()
}

/// Start `f` on a named thread natively; `false` if none could be started (always in the
/// browser, which has no threads: the caller then works in time slices).
#[cfg(target_arch = "wasm32")]
pub fn spawn(_name: &str, _f: impl FnOnce() + Send + 'static) -> bool {
    false
}

/// `Send` where work may move to a thread (native); anything in the browser, whose futures hold
/// JavaScript values.
#[cfg(not(target_arch = "wasm32"))]
pub trait MaybeSend: Send {}
#[cfg(not(target_arch = "wasm32"))]
impl<T: Send> MaybeSend for T {}
/// `Send` where work may move to a thread (native); anything in the browser, whose futures hold
/// JavaScript values.
#[cfg(target_arch = "wasm32")]
pub trait MaybeSend {}
#[cfg(target_arch = "wasm32")]
impl<T> MaybeSend for T {}

/// Run a future to its end without blocking the frame: on a thread natively (a portal dialog
/// blocks until the user answers), on the browser's event loop on the web.
pub fn spawn_future(job: impl std::future::Future<Output = ()> + MaybeSend + 'static) {
    #[cfg(target_arch = "wasm32")]
    wasm_bindgen_futures::spawn_local(job);
    #[cfg(not(target_arch = "wasm32"))]
    if !spawn("resetlab-dialog", move || pollster::block_on(job)) {
        log::warn!("resetlab: could not start a thread for the file dialog");
    }
}

/// Read a dropped file and hand its bytes to `deliver`: at once natively, through a promise on
/// the web (browsers only read files asynchronously).
pub fn read_dropped(
    file: &egui::DroppedFileHandle,
    deliver: impl FnOnce(Result<Vec<u8>, String>) + 'static,
) {
    #[cfg(not(target_arch = "wasm32"))]
    deliver(file.bytes());
    #[cfg(target_arch = "wasm32")]
    {
        let file = file.clone();
        wasm_bindgen_futures::spawn_local(async move { deliver(file.bytes_async().await) });
    }
}

/// Append one frame's figures to the page's `window.__resetlabFrames` if a page script created
/// that array (the browser test does, per phase; nothing is kept otherwise). Nothing natively.
pub fn record_frame(_figures: &[f64]) {
    #[cfg(target_arch = "wasm32")]
    {
        let Some(w) = web_sys::window() else {
            return;
        };
        let key = wasm_bindgen::JsValue::from_str("__resetlabFrames");
        let Ok(v) = js_sys::Reflect::get(&w, &key) else {
            return;
        };
        // `dyn_into`, not `Array::from`: that is JavaScript's Array.from, a copy.
        use wasm_bindgen::JsCast as _;
        if let Ok(frames) = v.dyn_into::<js_sys::Array>() {
            let row: js_sys::Array = _figures
                .iter()
                .map(|&x| wasm_bindgen::JsValue::from_f64(x))
                .collect();
            frames.push(&row);
        }
    }
}

/// Seconds from an arbitrary origin.
pub fn now_s() -> f64 {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window()
            .and_then(|w| w.performance())
            .map(|p| p.now() / 1000.0)
            .unwrap_or(0.0)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        use std::sync::OnceLock;
        static START: OnceLock<std::time::Instant> = OnceLock::new();
        START
            .get_or_init(std::time::Instant::now)
            .elapsed()
            .as_secs_f64()
    }
}

/// Where the web build is served, for links made natively: `RESETLAB_WEB_URL` (e.g.
/// `https://example.org/resetlab/`). Natively without it there is no page to link to.
pub const WEB_URL_VAR: &str = "RESETLAB_WEB_URL";

/// The page URL without its fragment (web); natively the web build's URL from
/// [`WEB_URL_VAR`], if set.
pub fn page_base_url() -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window()
            .and_then(|w| w.location().href().ok())
            .map(|h| h.split('#').next().unwrap_or_default().to_string())
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::env::var(WEB_URL_VAR)
            .ok()
            .map(|u| u.trim().split('#').next().unwrap_or_default().to_string())
            .filter(|u| u.starts_with("http://") || u.starts_with("https://"))
    }
}

/// The URL fragment the page was opened with (web), or `RESETLAB_STATE` natively.
pub fn start_fragment() -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window().and_then(|w| w.location().hash().ok())
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::env::var("RESETLAB_STATE").ok()
    }
}

/// Save bytes: natively through a save dialog (or into [`SAVE_DIR_VAR`]), a download in the
/// browser. Returns the notice for the user (natively the dialog's outcome comes later, through
/// [`late_notice`]).
pub fn save_bytes(name: &str, bytes: &[u8], mime: &str) -> String {
    #[cfg(target_arch = "wasm32")]
    {
        use wasm_bindgen::JsCast as _;
        let result = (|| -> Option<()> {
            let doc = web_sys::window()?.document()?;
            let arr = js_sys::Uint8Array::from(bytes);
            let parts = js_sys::Array::of1(&arr);
            let opts = web_sys::BlobPropertyBag::new();
            opts.set_type(mime);
            let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &opts).ok()?;
            let url = web_sys::Url::create_object_url_with_blob(&blob).ok()?;
            let a = doc
                .create_element("a")
                .ok()?
                .dyn_into::<web_sys::HtmlAnchorElement>()
                .ok()?;
            a.set_href(&url);
            a.set_download(name);
            a.click();
            web_sys::Url::revoke_object_url(&url).ok()
        })();
        match result {
            Some(()) => format!("downloaded {name}"),
            None => format!("Error: could not download {name}"),
        }
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = mime;
        // Scripts and tests: straight into a directory, no dialog.
        if let Ok(dir) = std::env::var(SAVE_DIR_VAR) {
            let path = std::path::Path::new(&dir).join(name);
            return match std::fs::write(&path, bytes) {
                Ok(()) => format!("saved {}", path.display()),
                Err(e) => format!("Error: could not save {}: {e}", path.display()),
            };
        }
        let asked = format!("choose where to save {name}...");
        let (name, bytes) = (name.to_string(), bytes.to_vec());
        PENDING_SAVES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        spawn_future(async move {
            let chosen = rfd::AsyncFileDialog::new()
                .set_title("Save")
                .set_file_name(&name)
                .save_file()
                .await;
            let notice = match chosen {
                Some(f) => match std::fs::write(f.path(), &bytes) {
                    Ok(()) => format!("saved {}", f.path().display()),
                    Err(e) => format!("Error: could not save {}: {e}", f.path().display()),
                },
                None => format!(
                    "{name} not saved (cancelled, or no file dialog on this system: set \
                     {SAVE_DIR_VAR} to a directory to save without one)"
                ),
            };
            if let Ok(mut slot) = LATE_NOTICE.lock() {
                *slot = Some(notice);
            }
            PENDING_SAVES.fetch_sub(1, std::sync::atomic::Ordering::Relaxed);
        });
        asked
    }
}

/// Natively: save into this directory without a dialog (scripts, tests).
pub const SAVE_DIR_VAR: &str = "RESETLAB_SAVE_DIR";

#[cfg(not(target_arch = "wasm32"))]
static PENDING_SAVES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
#[cfg(not(target_arch = "wasm32"))]
static LATE_NOTICE: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

/// What a save dialog finished with since the last frame; while one is still open, the next
/// frame comes soon to look again.
pub fn late_notice(ctx: &egui::Context) -> Option<String> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let notice = LATE_NOTICE.lock().ok().and_then(|mut s| s.take());
        if PENDING_SAVES.load(std::sync::atomic::Ordering::Relaxed) > 0 {
            ctx.request_repaint_after(std::time::Duration::from_millis(200));
        }
        notice
    }
    #[cfg(target_arch = "wasm32")]
    {
        let _ = ctx;
        None
    }
}

thread_local! {
    static MARKED: std::cell::RefCell<std::collections::HashSet<String>> =
        std::cell::RefCell::new(std::collections::HashSet::new());
}

/// Log `resetlab: mark NAME X Y` once per name and position, with the centre of a widget in CSS pixels (egui
/// points), so the headless-browser test can click what egui draws on its canvas.
pub fn mark(name: &str, rect: egui::Rect) {
    // Again whenever the widget moves (a view's content may arrive after its first frame).
    let c = rect.center();
    let line = format!("resetlab: mark {name} {:.0} {:.0}", c.x, c.y);
    log_once(&line.clone(), || line);
}

/// Log a line once per key (for the browser test; the console is its only window on the app).
pub fn log_once(key: &str, line: impl FnOnce() -> String) {
    MARKED.with(|m| {
        if m.borrow_mut().insert(key.to_string()) {
            log::info!("{}", line());
        }
    });
}

/// Markers in the log for the headless-browser test, which reads the console (egui draws no
/// DOM text): the first frame, and each new notice once.
#[derive(Default)]
pub struct LogMarkers {
    first_frame: bool,
    notice: Option<String>,
}

impl LogMarkers {
    pub fn log(&mut self, notice: Option<&str>) {
        if !self.first_frame {
            log::info!("resetlab: first frame");
            self.first_frame = true;
        }
        if notice != self.notice.as_deref() {
            if let Some(n) = notice {
                log::info!("resetlab: notice: {n}");
            }
            self.notice = notice.map(str::to_string);
        }
    }
}

/// Whether the page's address has `item` in its query (`?a=1&b=2`); never natively.
pub fn query_has(item: &str) -> bool {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window()
            .and_then(|w| w.location().search().ok())
            .is_some_and(|q| q.trim_start_matches('?').split('&').any(|p| p == item))
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = item;
        false
    }
}
