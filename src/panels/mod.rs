//! The views of the central panel: one file each, behind one small trait. A new view is a new
//! file here, a [`Tab`] and one line in [`PANELS`].

mod bode;
pub mod closed_loop;
pub mod dashboard;
pub mod element;
mod loop_;
mod map;
mod normalised;
mod psi;
mod reliability;
mod results;
mod theta;
mod time;
mod tune;

use resetlab_core::design::BuiltDesign;
use resetlab_core::paper::TableRow;

use crate::action::Action;
use crate::analysis::{Checks, FreqAnalysis, PlantCurves, TimeAnalysis};
use crate::state::{AppState, PlantFit, SharedState, Tab, TuneInputs};
use crate::store::{Needs, Store};
use crate::tasks::{Jobs, TableProgress, TuneState, TuneStatus};

/// Everything a view may read: the current analysis and the state it came from.
pub struct View<'a> {
    pub shared: &'a SharedState,
    pub freq: &'a FreqAnalysis,
    /// The pinned designs' names and analyses (`None`: it does not build).
    pub pinned: Vec<(&'a str, Option<&'a FreqAnalysis>)>,
    pub checks: Option<&'a Checks>,
    pub time: Option<&'a Result<TimeAnalysis, String>>,
    /// The time responses are of an older design or settings.
    pub time_stale: bool,
    pub simulating: bool,
    pub dragging: bool,
    pub table: Option<&'a Result<Vec<TableRow>, String>>,
    /// The rows done so far while the table runs.
    pub table_progress: Option<&'a TableProgress>,
    pub table_running: bool,
    pub tune_inputs: &'a TuneInputs,
    pub tune: &'a TuneState,
    pub tune_status: Option<&'a TuneStatus>,
    pub tune_running: bool,
    pub locating_peak: bool,
    /// The C_s designer's job: its last outcome, and whether it runs.
    pub cs_status: Option<&'a Result<String, String>>,
    pub cs_running: bool,
    /// The dashboard's live run and the closed-loop prediction.
    pub live: &'a crate::tasks::Live,
    /// The plant beside its measured variations (the Bode view), when there are some.
    pub plant: Option<&'a PlantCurves>,
    /// The plant's measured variations (the app state's).
    pub variations: usize,
    /// The last fit of the plant, when it is of the plant's current data.
    pub plant_fit: Option<&'a PlantFit>,
    /// The current build's crossover (Hz), when it builds.
    w_c_hz: Option<f64>,
    /// The current build, when it builds.
    built: Option<&'a BuiltDesign>,
    /// The Map view's map.
    pub map: &'a crate::tasks::map::MapTask,
}

impl<'a> View<'a> {
    /// The view of the analyses and jobs of `state` (whose current analysis is `freq`).
    pub fn new(
        state: &'a AppState,
        freq: &'a FreqAnalysis,
        store: &'a Store,
        jobs: &'a Jobs,
        dragging: bool,
    ) -> Self {
        let pinned = store.pinned();
        View {
            shared: &state.shared,
            freq,
            pinned: (state.pinned.iter())
                .enumerate()
                .map(|(i, (n, _))| (n.as_str(), pinned.get(i).and_then(Option::as_ref)))
                .collect(),
            checks: store.checks(),
            time: store.time(),
            time_stale: store.time_stale(),
            simulating: store.sim.running(),
            dragging,
            table: jobs.table_rows.as_ref(),
            table_progress: jobs.table.progress(),
            table_running: jobs.table.running(),
            tune_inputs: &state.tune_inputs,
            tune: &jobs.tune_state,
            tune_status: jobs.tune.progress(),
            tune_running: jobs.tune.running(),
            locating_peak: jobs.peak.running(),
            cs_status: jobs.cs_status.as_ref(),
            cs_running: jobs.cs.running(),
            live: &store.live,
            plant: store.plant_curves(),
            variations: state.plant_variations.len(),
            plant_fit: current_fit(state),
            w_c_hz: store.w_c_hz(),
            built: store.current_build(),
            map: &store.map,
        }
    }

    /// The designs a frequency view draws: (name prefix, design index k for `style::design_style`,
    /// analysis): the current one (k = 0; no prefix unless designs are pinned), then the pinned
    /// ones that build (k = their place in the pin list + 1).
    pub fn designs(&self) -> Vec<(String, usize, &'a FreqAnalysis)> {
        let pinned: Vec<(String, usize, &FreqAnalysis)> = (self.pinned.iter().enumerate())
            .filter_map(|(i, (name, a))| a.map(|a| (format!("{name} "), i + 1, a)))
            .collect();
        let current = if pinned.is_empty() { "" } else { "current " };
        let mut all = vec![(current.to_string(), 0, self.freq)];
        all.extend(pinned);
        all
    }

    /// The current design's crossover ω_c in Hz, when the whole design builds.
    pub fn crossover_hz(&self) -> Option<f64> {
        self.freq
            .build_error
            .is_none()
            .then_some(self.w_c_hz)
            .flatten()
    }

    /// The current build (the rules' k_p and α, a general loop's blocks), when the whole design
    /// builds.
    pub fn built(&self) -> Option<&'a BuiltDesign> {
        self.freq
            .build_error
            .is_none()
            .then_some(self.built)
            .flatten()
    }

    /// The view of the current analysis once computed, or why the design has none.
    pub fn current(
        state: &'a AppState,
        store: &'a Store,
        jobs: &'a Jobs,
        dragging: bool,
    ) -> Option<Result<Self, &'a str>> {
        Some(match store.freq()? {
            Ok(a) => Ok(Self::new(state, a, store, jobs, dragging)),
            Err(e) => Err(e.as_str()),
        })
    }
}

/// The fit of the plant's current data, if one was made.
pub fn current_fit(state: &AppState) -> Option<&PlantFit> {
    let data = crate::plant::measured(&state.shared.design)?;
    state.plant_fit.as_ref().filter(|f| f.data == *data)
}

/// One view.
pub trait Panel: Sync {
    fn tab(&self) -> Tab;
    /// The tab's label.
    fn title(&self) -> &'static str;
    /// What the view shows, its equation, and what to try.
    fn explain(&self) -> &'static str;
    /// What the view reads, for the store to serve (`ctx`: a view's own settings kept there).
    fn needs(&self, _ctx: &egui::Context) -> Needs {
        Needs::SWEEPS
    }
    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>);
    /// A view that edits the design is drawn even when the design has no analysis at all (the
    /// error above it says why), so that the edit can be undone where it was made; whether it
    /// drew (`false`: the error alone).
    fn show_unbuilt(
        &self,
        _ui: &mut egui::Ui,
        _shared: &SharedState,
        _actions: &mut Vec<Action>,
    ) -> bool {
        false
    }
    /// Every series the view shows, as CSV with units in the header.
    fn csv(&self, view: &View<'_>) -> String;
}

/// The views in tab order.
pub const PANELS: &[&dyn Panel] = &[
    &dashboard::DashboardPanel,
    &closed_loop::ClosedLoopPanel,
    &psi::PsiPanel,
    &bode::BodePanel,
    &normalised::NormalisedPanel,
    &time::TimePanel,
    &results::ResultsPanel,
    &tune::TunePanel,
    &element::ElementPanel,
    &loop_::LoopPanel,
    &map::MapPanel,
];

/// The view of a tab.
pub fn panel(tab: Tab) -> &'static dyn Panel {
    PANELS
        .iter()
        .copied()
        .find(|p| p.tab() == tab)
        .unwrap_or(PANELS[0])
}

/// The tab bar, the explanation, and the chosen view (or the design's error; nothing before
/// the first analysis). Returns where the view is drawn (for the PNG export).
pub fn central(
    ui: &mut egui::Ui,
    view: Option<&Result<View<'_>, &str>>,
    state: &AppState,
    actions: &mut Vec<Action>,
) -> egui::Rect {
    let tab = state.shared.tab;
    // Wrapped: ten tabs do not fit in one row of a narrow window.
    ui.horizontal_wrapped(|ui| {
        for p in PANELS {
            let r = ui.selectable_label(tab == p.tab(), p.title());
            crate::platform::mark(&format!("tab:{}", p.title()), r.rect);
            if r.clicked() && tab != p.tab() {
                actions.push(Action::SetTab(p.tab()));
            }
        }
    });
    let current = panel(tab);
    if state.show_explain {
        egui::CollapsingHeader::new("Explain")
            .default_open(false)
            .show(ui, |ui| {
                ui.label(current.explain());
            });
    }
    ui.separator();
    let rect = ui.available_rect_before_wrap();
    match view {
        Some(Ok(v)) => current.show(ui, v, actions),
        Some(Err(e)) => {
            ui.colored_label(egui::Color32::RED, format!("Error: {e}"));
            if !current.show_unbuilt(ui, &state.shared, actions) {
                ui.label("Change the parameter named above, or reset to the preset.");
            }
        }
        None => {}
    }
    rect
}

/// A time-domain view's CSV: the closed-loop run, if there is one.
fn time_csv(view: &View<'_>) -> String {
    match view.time {
        Some(Ok(t)) => crate::export::time_csv(&t.closed),
        _ => String::new(),
    }
}

/// A red error line.
fn error(ui: &mut egui::Ui, e: &str) {
    ui.colored_label(egui::Color32::RED, format!("Error: {e}"));
}
