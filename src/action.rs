//! What the user asked for in a frame. The side panel and the views return these; only the app
//! shell applies them, after drawing, so no panel mutates the app.

use resetlab_core::design::{Design, HosidfOf};

use crate::state::{AppState, SimSettings, Tab, TuneInputs};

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
}

/// What an edit of the state made stale: the analyses drop what was derived from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stale {
    Nothing,
    /// The design (its build and everything computed from it).
    Design,
    /// The simulation settings (the time responses).
    Sim,
    /// Which part of the loop the views show (the sweeps, not the build).
    View,
    /// The pinned designs.
    Pins,
}

impl Action {
    /// Apply an action that only edits the state; what it made stale. The others (presets,
    /// jobs, files, the clipboard) come back for the app shell.
    pub fn edit(self, state: &mut AppState) -> Result<Stale, Action> {
        let shared = &mut state.shared;
        Ok(match self {
            Action::EditDesign(d) => {
                shared.design = *d;
                Stale::Design
            }
            Action::EditSim(sim) => {
                shared.sim = sim;
                Stale::Sim
            }
            Action::SetTab(tab) => {
                shared.tab = tab;
                Stale::Nothing
            }
            Action::SetOf(of) => {
                shared.of = of;
                Stale::View
            }
            Action::SetNormOf(of) => {
                shared.norm_of = of;
                Stale::View
            }
            Action::SetHarmonics(h) => {
                shared.harmonics = h;
                Stale::Nothing
            }
            Action::SetShowExplain(b) => {
                state.show_explain = b;
                Stale::Nothing
            }
            Action::SetTuneInputs(t) => {
                state.tune_inputs = t;
                Stale::Nothing
            }
            Action::Pin => {
                state.pin();
                Stale::Pins
            }
            Action::ClearPins => {
                state.pinned.clear();
                Stale::Pins
            }
            other => return Err(other),
        })
    }
}
