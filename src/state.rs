//! What the app remembers and a link carries: plain serde data, no egui. `share`, the analyses
//! and the panels read it; only the app shell changes it.

use resetlab_core::design::{Design, HosidfOf};
use resetlab_core::fit::FitResult;
use resetlab_core::frf::FrfData;
use resetlab_core::presets::preset;
use resetlab_core::sim::ResetLaw;
use serde::{Deserialize, Serialize};

pub use crate::map_settings::{MapAxisSettings, MapSettings};

/// The preset the app opens with.
pub const DEFAULT_PRESET: &str = "fig-fosre";
/// At most this many designs are pinned for comparison.
pub const MAX_PINNED: usize = 3;

/// Which view the central panel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Tab {
    Psi,
    Bode,
    Normalised,
    Time,
    Results,
    Tune,
    /// The reset element alone, driven by a sine.
    Element,
    /// Everything at once (the view on start).
    Dashboard,
    /// The closed-loop prediction against the simulation.
    ClosedLoop,
    /// The loop's block diagram and, for a general loop, the editor of its blocks.
    Loop,
    /// A metric over two of the design's parameters (a heat map).
    Map,
}

/// The simulation settings of the time-domain views.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimSettings {
    pub freq_hz: f64,
    pub amplitude: f64,
    /// Stored as its CLI form (`exact`, `dwell:S`, `sampled:HZ`, `two-reset`), so links and saved
    /// states written before the law was typed still read.
    #[serde(with = "law_label")]
    pub law: ResetLaw,
    pub periods: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            freq_hz: 2.0,
            amplitude: 1.0,
            law: ResetLaw::Exact,
            periods: 6.0,
        }
    }
}

mod law_label {
    use resetlab_core::sim::ResetLaw;
    use serde::{Deserialize as _, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(law: &ResetLaw, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&law.label())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<ResetLaw, D::Error> {
        let text = String::deserialize(d)?;
        ResetLaw::parse(&text).map_err(serde::de::Error::custom)
    }
}

/// Inputs of the tuning assistant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneInputs {
    pub w_lb_hz: f64,
    pub w_c_hz: f64,
    pub pm_deg: f64,
}

impl Default for TuneInputs {
    fn default() -> Self {
        Self {
            w_lb_hz: 2.0,
            w_c_hz: 150.0,
            pm_deg: 45.0,
        }
    }
}

/// The part of the app state a link carries (and what "reset to preset" and loading a file
/// replace).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SharedState {
    pub preset_name: String,
    pub design: Design,
    /// The Bode view's part of the loop.
    pub of: HosidfOf,
    /// The normalised view's part (the open loop by default, as the paper's figure; links made
    /// before it existed read as that).
    #[serde(default = "open_loop")]
    pub norm_of: HosidfOf,
    pub harmonics: [bool; 4],
    pub tab: Tab,
    pub sim: SimSettings,
    /// The Map view's axes, metric and contour levels (links made before it existed read as
    /// the defaults).
    #[serde(default)]
    pub map: MapSettings,
}

impl Default for SharedState {
    fn default() -> Self {
        Self {
            preset_name: DEFAULT_PRESET.into(),
            // A constant name from the preset table (tested: every preset builds).
            design: preset(DEFAULT_PRESET).expect("the default preset exists"),
            of: HosidfOf::Cglp,
            norm_of: HosidfOf::OpenLoop,
            harmonics: [true, true, true, false],
            tab: Tab::Dashboard,
            sim: SimSettings::default(),
            map: MapSettings::default(),
        }
    }
}

fn open_loop() -> HosidfOf {
    HosidfOf::OpenLoop
}

/// How the app looks for a room (remembered): UI zoom, light theme, plot line width.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Presentation {
    pub zoom: f32,
    pub light: bool,
    pub thick_lines: bool,
}

impl Default for Presentation {
    fn default() -> Self {
        Self {
            zoom: 1.0,
            light: false,
            thick_lines: false,
        }
    }
}

/// A fit of the measured plant: the data it was made from, the order asked, its result.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantFit {
    pub data: FrfData,
    pub order: usize,
    pub result: Result<FitResult, String>,
}

/// What the app remembers between runs (eframe's storage): the shared state, the pinned
/// designs, the tuning inputs, the explain switch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AppState {
    pub shared: SharedState,
    pub pinned: Vec<(String, Design)>,
    pub tune_inputs: TuneInputs,
    pub show_explain: bool,
    /// The open lesson (index into the lesson list), if any.
    pub lesson: Option<usize>,
    /// Presentation: UI zoom factor, light theme, thick plot lines.
    pub presentation: Presentation,
    /// The plant's measured variations (an FRF file's), drawn on the Bode view beside the plant
    /// (a design has one plant: the first variation, or the model fitted to it). Cleared when
    /// another design is loaded.
    pub plant_variations: Vec<FrfData>,
    /// The last fit of the measured plant (recomputed on request, not remembered).
    #[serde(skip)]
    pub plant_fit: Option<PlantFit>,
    /// The frequency (Hz) of the reset-instant probe of the closed-loop view (not remembered).
    #[serde(skip)]
    pub probe_hz: Option<f64>,
}

impl AppState {
    /// Keep the current design as a reference curve (the caller checks [`MAX_PINNED`]).
    pub fn pin(&mut self) {
        let label = format!("{} #{}", self.shared.preset_name, self.pinned.len() + 1);
        self.pinned.push((label, self.shared.design.clone()));
    }

    /// Another design came in: the plant's variations and fit were of the old one.
    pub fn forget_plant_data(&mut self) {
        self.plant_variations.clear();
        self.plant_fit = None;
    }
}

impl Default for AppState {
    fn default() -> Self {
        Self {
            shared: SharedState::default(),
            pinned: Vec::new(),
            tune_inputs: TuneInputs::default(),
            show_explain: true,
            lesson: None,
            presentation: Default::default(),
            plant_variations: Vec::new(),
            plant_fit: None,
            probe_hz: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_law_reads_and_writes_its_cli_form() {
        // The form links carried before the law was typed: a plain string.
        let old = r#"{"freq_hz":2.0,"amplitude":1.0,"law":"dwell:0.001","periods":6.0}"#;
        let s: SimSettings = serde_json::from_str(old).unwrap();
        assert_eq!(s.law, ResetLaw::Dwell { tau_s: 0.001 });
        assert_eq!(serde_json::to_string(&s).unwrap(), old);
        let bad = old.replace("dwell:0.001", "sometimes");
        assert!(serde_json::from_str::<SimSettings>(&bad).is_err());
    }
}
