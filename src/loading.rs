//! Designs coming in: shared links, and design JSON or links as text (a file from the dialog, a
//! drop, a paste). Each is parsed and built once here; the build goes with it to the analyses.
//! Whatever does not parse or build comes back as the message for the user.

use resetlab_core::design::{BuiltDesign, Design};

use crate::files::Opened;
use crate::state::{AppState, SharedState, SimSettings};
use crate::store::Store;

/// What came in, checked: it parses and its design builds.
pub enum Incoming {
    /// A link's whole state.
    Link(Box<SharedState>, BuiltDesign),
    /// A design JSON.
    Design(Box<Design>, BuiltDesign),
}

impl Incoming {
    /// Put it in place of the shared state (a link) or its design (a file); its build.
    pub fn install(self, shared: &mut SharedState) -> BuiltDesign {
        match self {
            Incoming::Link(state, built) => {
                *shared = *state;
                built
            }
            Incoming::Design(design, built) => {
                shared.preset_name = "loaded".into();
                shared.design = *design;
                built
            }
        }
    }
}

/// A link's fragment (`v1=…`, with or without '#'), decoded and built.
pub fn link(fragment: &str, store: &mut Store) -> Result<Incoming, String> {
    let s = crate::share::decode(fragment)?;
    crate::analysis::check_settings(&s.sim).map_err(|e| {
        format!("the link's simulation settings are out of range ({e}); showing the default preset")
    })?;
    let built = store.build(&s.design).map_err(|e| {
        format!("the link's design does not build ({e}); showing the default preset")
    })?;
    Ok(Incoming::Link(Box::new(s), built))
}

/// Text the user gave: a link (or bare fragment), or a design JSON in the CLI's schema. The
/// notice says what was loaded, or (starting with "Error") why not.
pub fn text(source: &str, text: &str, store: &mut Store) -> Result<(Incoming, String), String> {
    let trimmed = text.trim();
    if let Some(fragment) = crate::share::state_fragment(trimmed) {
        return match link(fragment, store) {
            Ok(i) => Ok((i, format!("state restored from {source}"))),
            Err(e) => Err(format!("Error: {source}: {e}")),
        };
    }
    let d = serde_json::from_str::<Design>(trimmed)
        .map_err(|e| format!("Error: {source} is not a design JSON: {e}"))?;
    let built = store
        .build(&d)
        .map_err(|e| format!("Error: {source}: the design does not build: {e}"))?;
    Ok((
        Incoming::Design(Box::new(d), built),
        format!("design loaded from {source}"),
    ))
}

/// What a file dialog or a drop delivered.
pub fn opened(opened: Opened, store: &mut Store) -> Result<(Incoming, String), String> {
    match opened {
        Opened::File(name, bytes) => match String::from_utf8(bytes) {
            Ok(t) => text(&name, &t, store),
            Err(_) => Err(format!("Error: {name} is not a text file")),
        },
        // The app gives FRF data to the plant (`crate::plant::load_frf`) before this.
        Opened::Frf(name, _) => Err(format!("Error: {name} is FRF data, not a design")),
        Opened::Failed(e) => Err(format!("Error: {e}")),
        // rfd cannot tell "cancelled" from "no dialog available here" (no XDG portal, no
        // zenity): say both, and the other ways in.
        Opened::NoneChosen => Err(
            "no file chosen (if no dialog appeared, this system has neither an XDG portal \
             nor zenity: drop the file on the window or paste its text)"
                .into(),
        ),
    }
}

/// The state eframe remembered from the last run, or the default. Settings outside the app's
/// domain (an older or damaged run) fall back to the defaults: a slider never shows a value
/// other than the one used.
pub fn remembered(storage: Option<&dyn eframe::Storage>) -> AppState {
    let mut state: AppState = storage
        .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
        .unwrap_or_default();
    if crate::analysis::check_settings(&state.shared.sim).is_err() {
        state.shared.sim = SimSettings::default();
    }
    state
}
