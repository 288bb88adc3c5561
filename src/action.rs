//! What the user asked for in a frame. The side panel and the views return these; only the app
//! shell applies them, after drawing, so no panel mutates the app.

use resetlab_core::design::{Design, HosidfOf};

use crate::state::{AppState, MapSettings, SimSettings, Tab, TuneInputs};

#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Load a preset (also "reset to preset").
    LoadPreset(String),
    /// A slider or selector changed the design.
    EditDesign(Box<Design>),
    EditSim(SimSettings),
    SetTab(Tab),
    SetOf(HosidfOf),
    /// The normalised view's part of the loop.
    SetNormOf(HosidfOf),
    SetHarmonics([bool; 4]),
    SetShowExplain(bool),
    SetTuneInputs(TuneInputs),
    CopyLink,
    ExportCsv,
    ExportPng,
    SaveDesign,
    OpenDialog,
    /// Choose an FRF file (CSV) for the plant.
    OpenFrfDialog,
    /// Fit the measured plant with this many poles.
    FitPlant(usize),
    /// Replace the measured plant by its fitted model (the data stays a variation).
    UsePlantModel,
    /// Stop drawing the plant's variations.
    ForgetPlantData,
    /// Text from the paste box: a design JSON or a link.
    LoadPasted(String),
    Pin,
    ClearPins,
    /// Reproduce the paper's table of set 1 or 2 under the side panel's law.
    RunTable(u8),
    StopTable,
    RunTuning,
    StopTuning,
    ApplyTuned,
    LocatePeak,
    /// Simulate the reset instants at this frequency (Hz), nominal and perturbed.
    ProbeResets(f64),
    /// Design the trigger's C_s of maximum phase and set it in the loop (a job).
    DesignCs(resetlab_core::design::CsDesignSpec),
    /// The Map view's settings changed.
    SetMap(Box<MapSettings>),
}

impl Action {
    /// Apply an action that only edits the state (the store sees what changed by its keys). The
    /// others (presets, jobs, files, the clipboard) come back for the app shell.
    pub fn edit(self, state: &mut AppState) -> Result<(), Action> {
        let shared = &mut state.shared;
        match self {
            Action::EditDesign(d) => shared.design = *d,
            Action::EditSim(sim) => shared.sim = sim,
            Action::SetTab(tab) => shared.tab = tab,
            Action::SetOf(of) => shared.of = of,
            Action::SetNormOf(of) => shared.norm_of = of,
            Action::SetHarmonics(h) => shared.harmonics = h,
            Action::SetShowExplain(b) => state.show_explain = b,
            Action::SetTuneInputs(t) => state.tune_inputs = t,
            Action::Pin => state.pin(),
            Action::ClearPins => state.pinned.clear(),
            Action::FitPlant(order) => crate::plant::fit_plant(state, order),
            Action::UsePlantModel => crate::plant::use_model(state),
            Action::ForgetPlantData => state.plant_variations.clear(),
            Action::ProbeResets(f) => state.probe_hz = Some(f),
            Action::SetMap(m) => shared.map = *m,
            other => return Err(other),
        }
        Ok(())
    }
}
