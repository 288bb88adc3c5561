//! The app state, its analysis caches and its panels.
//!
//! Frequency-domain plot data (ψ, HOSIDF) are recomputed in the frame a slider moves: a
//! sweep takes about a millisecond. Time-domain results (exact hybrid simulations) are recomputed
//! only when the design or the simulation settings changed and no slider is being dragged, and are
//! cached otherwise, so dragging never stalls.

use std::f64::consts::PI;
use std::sync::{Arc, Mutex};

use egui_plot::{HLine, Legend, Plot, Points, VLine};
use resetlab_core::design::{Design, ElementSpec, HosidfOf, Margins};
use resetlab_core::presets::{preset, PRESETS};
use resetlab_core::psi::{psi_response, PsiMethod};
use resetlab_core::sim::{
    open_loop_orbit, orbit_samples, simulate_closed_loop, OrbitSamples, Reference, ResetLaw,
    SimOptions, SimResult, StepMetrics,
};
use resetlab_core::stability::{lemma1, HBetaReport, Lemma1Report};
use resetlab_core::tune::{TuneProgress, TuneReport, TuneRequest, Tuner};
use serde::{Deserialize, Serialize};

use crate::plots::{hz_axis, hz_label, log_line, time_label, time_line, DESIGN_COLORS};
use crate::share::SharedState;

const HZ: f64 = 2.0 * PI;
const SAVE_SHORTCUT: egui::KeyboardShortcut =
    egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::S);
const OPEN_SHORTCUT: egui::KeyboardShortcut =
    egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::O);
/// At most this many designs are pinned for comparison.
pub const MAX_PINNED: usize = 3;

/// Which plot the central panel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Tab {
    Psi,
    Bode,
    Normalised,
    Time,
    Results,
    Tune,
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

/// The assistant's state between frames.
#[derive(Default)]
pub enum TuneState {
    #[default]
    Idle,
    Running(Box<Tuner>, f64, String),
    Done(Box<(Design, TuneReport)>),
    Failed(String),
}

/// The simulation settings of the time-domain plots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimSettings {
    pub freq_hz: f64,
    pub amplitude: f64,
    /// `exact`, `dwell:S`, `sampled:HZ` or `two-reset`.
    pub law: String,
    pub periods: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            freq_hz: 2.0,
            amplitude: 1.0,
            law: "exact".into(),
            periods: 6.0,
        }
    }
}

/// Everything needed to restore the view: the design, the comparison, the plot choices.
#[derive(Serialize, Deserialize)]
#[serde(default)]
pub struct ResetLabApp {
    /// What a link carries (and what "reset to preset" and loading a file replace).
    pub shared: SharedState,
    pub pinned: Vec<(String, Design)>,
    pub tune_inputs: TuneInputs,
    #[serde(skip)]
    pub tune_state: TuneState,
    #[serde(skip)]
    freq: Option<Result<FreqAnalysis, String>>,
    #[serde(skip)]
    pinned_freq: Vec<Option<FreqAnalysis>>,
    #[serde(skip)]
    time: Option<Result<TimeAnalysis, String>>,
    #[serde(skip)]
    time_dirty: bool,
    /// Run the time simulations on a thread so a long run never stalls the UI (natively; the
    /// browser has no threads, there they run in the frame). Off by default so tests are
    /// deterministic; `new` turns it on in the desktop app.
    #[serde(skip)]
    pub background_sims: bool,
    /// The simulation running on its thread, if any.
    #[serde(skip)]
    time_job: Option<std::sync::mpsc::Receiver<Result<TimeAnalysis, String>>>,
    #[serde(skip)]
    first_frame_logged: bool,
    /// The notice last written to the log, so each new one is logged once.
    #[serde(skip)]
    logged_notice: Option<String>,
    /// A message for the user (a bad link, a saved file, ...).
    #[serde(skip)]
    pub notice: Option<String>,
    #[serde(skip)]
    json_text: String,
    /// Where the current plot is drawn (for the PNG export).
    #[serde(skip)]
    plot_rect: Option<egui::Rect>,
    #[serde(skip)]
    paper_table: Option<Result<Vec<resetlab_core::paper::TableRow>, String>>,
    /// A requested screenshot, filled in by the integration a frame later.
    #[serde(skip)]
    screenshot: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    /// A file dialog's result, filled in by its thread (natively) or promise (web).
    #[serde(skip)]
    opened: crate::files::OpenSlot,
    pub show_explain: bool,
}

impl Default for ResetLabApp {
    fn default() -> Self {
        let name = "fig-fosre";
        Self {
            shared: SharedState {
                preset_name: name.into(),
                // A constant name from the preset table (tested: every preset builds).
                design: preset(name).expect("the default preset exists"),
                of: HosidfOf::Cglp,
                harmonics: [true, true, true, false],
                tab: Tab::Psi,
                sim: SimSettings::default(),
            },
            pinned: Vec::new(),
            tune_inputs: TuneInputs::default(),
            tune_state: TuneState::Idle,
            freq: None,
            pinned_freq: Vec::new(),
            time: None,
            time_dirty: true,
            background_sims: false,
            time_job: None,
            first_frame_logged: false,
            logged_notice: None,
            notice: None,
            json_text: String::new(),
            plot_rect: None,
            paper_table: None,
            screenshot: Arc::new(Mutex::new(None)),
            opened: Default::default(),
            show_explain: true,
        }
    }
}

/// Frequency-domain results of one design.
#[derive(Clone)]
pub struct FreqAnalysis {
    pub f_hz: Vec<f64>,
    pub psi_exact_deg: Vec<f64>,
    pub psi_crone_deg: Vec<f64>,
    pub w_lb_hz: Vec<f64>,
    pub w_lb_crone_hz: Vec<f64>,
    /// (n, magnitude dB, phase deg)
    pub harmonics: Vec<(usize, Vec<f64>, Vec<f64>)>,
    /// (n, |L_n|/|L_1| in dB)
    pub normalised_db: Vec<(usize, Vec<f64>)>,
    pub of_used: HosidfOf,
    /// Margins and stability checks: computed for the Results tab only, once per design and never
    /// while a slider is dragged (they cost more than all the plots together).
    pub checks: Option<Checks>,
}

/// What the Results tab shows beyond the plots' data.
#[derive(Clone)]
pub struct Checks {
    pub margins: Result<Margins, String>,
    pub lemma1: Option<Lemma1Report>,
    pub h_beta: Option<HBetaReport>,
    pub base_linear_stable: Option<bool>,
}

/// Time-domain results.
pub struct TimeAnalysis {
    pub orbit: Option<OrbitSamples>,
    pub closed: SimResult,
    pub step: SimResult,
    pub step_metrics: StepMetrics,
}

fn log_grid_hz(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
        .collect()
}

fn db(x: f64) -> f64 {
    20.0 * x.max(1e-300).log10()
}

/// ψ and the HOSIDF of a design (what the plots need).
pub fn analyse(design: &Design, of: HosidfOf) -> Result<FreqAnalysis, String> {
    let built = design.build().map_err(|e| e.to_string())?;
    let f_hz = log_grid_hz(0.1, 1000.0, 400);
    let w: Vec<f64> = f_hz.iter().map(|f| HZ * f).collect();
    let mut a = FreqAnalysis {
        f_hz: f_hz.clone(),
        psi_exact_deg: Vec::new(),
        psi_crone_deg: Vec::new(),
        w_lb_hz: Vec::new(),
        w_lb_crone_hz: Vec::new(),
        harmonics: Vec::new(),
        normalised_db: Vec::new(),
        of_used: of,
        checks: None,
    };
    let ns = [1, 3, 5, 7];
    if let Some(el) = &built.element {
        if el.reset_state.is_some() {
            let ex = psi_response(el, &w, PsiMethod::Exact).map_err(|e| e.to_string())?;
            let cr = psi_response(el, &w, PsiMethod::Crone).map_err(|e| e.to_string())?;
            a.psi_exact_deg = ex.psi.iter().map(|p| p.to_degrees()).collect();
            a.psi_crone_deg = cr.psi.iter().map(|p| p.to_degrees()).collect();
            a.w_lb_hz = ex.w_lb.iter().map(|w| w / HZ).collect();
            a.w_lb_crone_hz = cr.w_lb.iter().map(|w| w / HZ).collect();
        }
        let of = if built.lead.is_none() && of == HosidfOf::Cglp {
            HosidfOf::Element
        } else {
            of
        };
        a.of_used = of;
        let h = built.hosidf(of, &w, &ns).map_err(|e| e.to_string())?;
        a.harmonics = h
            .harmonics
            .iter()
            .map(|hn| {
                (
                    hn.n,
                    hn.values.iter().map(|g| db(g.norm())).collect(),
                    hn.values.iter().map(|g| g.arg().to_degrees()).collect(),
                )
            })
            .collect();
        a.normalised_db = h
            .normalised()
            .map_err(|e| e.to_string())?
            .into_iter()
            .filter(|(n, _)| *n > 1)
            .map(|(n, v)| (n, v.into_iter().map(db).collect()))
            .collect();
    } else {
        // A PID: its open loop is linear, the first harmonic is all there is.
        let l = built.linear_open_loop(&w).map_err(|e| e.to_string())?;
        a.harmonics = vec![(
            1,
            l.iter().map(|g| db(g.norm())).collect(),
            l.iter().map(|g| g.arg().to_degrees()).collect(),
        )];
        a.of_used = HosidfOf::OpenLoop;
    }
    Ok(a)
}

/// Margins and stability checks of a design (the Results tab).
pub fn checks(design: &Design) -> Checks {
    let built = match design.build() {
        Ok(b) => b,
        Err(e) => {
            return Checks {
                margins: Err(e.to_string()),
                lemma1: None,
                h_beta: None,
                base_linear_stable: None,
            }
        }
    };
    Checks {
        margins: built.margins().map_err(|e| e.to_string()),
        h_beta: built.h_beta().ok(),
        base_linear_stable: built
            .base_linear_closed_loop()
            .and_then(|c| c.is_hurwitz())
            .ok(),
        lemma1: built.element.as_ref().and_then(|el| lemma1(el).ok()),
    }
}

/// The time responses: element x2 against its base-linear twin, the closed loop under the chosen
/// law, and the step response.
pub fn simulate(design: &Design, sim: &SimSettings) -> Result<TimeAnalysis, String> {
    let err = |e: resetlab_core::Error| e.to_string();
    let built = design.build().map_err(err)?;
    let law = ResetLaw::parse(&sim.law).map_err(err)?;
    let w = HZ * sim.freq_hz;
    let orbit = match &built.element {
        Some(el) => {
            let o = open_loop_orbit(el, w).map_err(err)?;
            Some(orbit_samples(el, &o, 600).map_err(err)?)
        }
        None => None,
    };
    let periods = sim.periods.clamp(1.0, 50.0);
    let row_law = if built.element.is_none() {
        ResetLaw::Exact
    } else {
        law
    };
    let mut opts = SimOptions::new(
        Reference::sine(sim.amplitude, w).map_err(err)?,
        periods / sim.freq_hz,
        row_law,
    );
    opts.samples = 3000;
    opts.max_resets = 50_000;
    let closed = simulate_closed_loop(&built, &opts).map_err(err)?;
    let mut step_opts = SimOptions::new(Reference::step(1.0).map_err(err)?, 0.05, ResetLaw::Exact);
    step_opts.samples = 2000;
    step_opts.max_resets = 50_000;
    let step = simulate_closed_loop(&built, &step_opts).map_err(err)?;
    let metrics = step.step_metrics();
    Ok(TimeAnalysis {
        orbit,
        closed,
        step,
        step_metrics: metrics,
    })
}

impl ResetLabApp {
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        let mut app: Self = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        if let Some(fragment) = url_fragment() {
            app.apply_fragment(&fragment);
        }
        app.background_sims = cfg!(not(target_arch = "wasm32"));
        app
    }

    fn apply_shared(&mut self, s: SharedState) {
        self.shared = s;
        self.invalidate();
    }

    /// Restore a shared state from a URL fragment; a bad one gives a message and the default preset.
    pub fn apply_fragment(&mut self, fragment: &str) {
        if fragment.trim_start_matches('#').is_empty() {
            return;
        }
        match crate::share::decode(fragment) {
            Ok(s) => self.apply_shared(s),
            Err(msg) => {
                *self = Self::default();
                self.notice = Some(msg);
            }
        }
    }

    /// Load a named preset (also the "reset to preset" action).
    pub fn load_preset(&mut self, name: &str) {
        if let Ok(d) = preset(name) {
            self.set_design(name, d);
        }
    }

    /// Replace the design (a preset, a loaded file, a tuning result) and mark analyses stale.
    fn set_design(&mut self, name: &str, design: Design) {
        self.shared.preset_name = name.into();
        self.shared.design = design;
        self.invalidate();
    }

    /// Load a design JSON (the CLI's schema) or a shared link's state from text the user gave:
    /// a file, a drop or a paste. Anything else leaves the design alone and says why.
    pub fn load_text(&mut self, source: &str, text: &str) {
        let trimmed = text.trim();
        if let Some(fragment) = crate::share::state_fragment(trimmed) {
            match crate::share::decode(fragment) {
                Ok(s) => {
                    self.apply_shared(s);
                    self.notice = Some(format!("state restored from {source}"));
                }
                Err(e) => self.notice = Some(format!("Error: {source}: {e}")),
            }
            return;
        }
        self.notice = Some(match serde_json::from_str::<Design>(trimmed) {
            Ok(d) => match d.build() {
                Ok(_) => {
                    self.set_design("loaded", d);
                    format!("design loaded from {source}")
                }
                Err(e) => format!("Error: {source}: the design does not build: {e}"),
            },
            Err(e) => format!("Error: {source} is not a design JSON: {e}"),
        });
    }

    /// Load what a file dialog or a drop delivered.
    fn load_opened(&mut self, opened: crate::files::Opened) {
        use crate::files::Opened;
        self.notice = match opened {
            Opened::File(name, bytes) => match String::from_utf8(bytes) {
                Ok(text) => return self.load_text(&name, &text),
                Err(_) => Some(format!("Error: {name} is not a text file")),
            },
            Opened::Failed(e) => Some(format!("Error: {e}")),
            // rfd cannot tell "cancelled" from "no dialog available here" (no XDG portal, no
            // zenity): say both, and the other ways in.
            Opened::NoneChosen => Some(
                "no file chosen (if no dialog appeared, this system has neither an XDG portal \
                 nor zenity: drop the file on the window or paste its text)"
                    .into(),
            ),
        };
    }

    /// Mark the analyses stale after the design was edited in place (what a slider does).
    pub fn invalidate(&mut self) {
        self.freq = None;
        self.time_dirty = true;
    }

    /// The current frequency-domain analysis (computed on demand).
    pub fn analysis(&mut self) -> &Result<FreqAnalysis, String> {
        if self.freq.is_none() {
            self.freq = Some(analyse(&self.shared.design, self.shared.of));
        }
        self.freq.get_or_insert_with(|| Err("not computed".into()))
    }

    /// The current time-domain analysis, if computed.
    pub fn time_analysis(&self) -> Option<&Result<TimeAnalysis, String>> {
        self.time.as_ref()
    }

    /// Simulate the current design: on a thread when `background_sims` (a newer start replaces
    /// an older one, whose result is then dropped), else at once.
    fn start_simulation(&mut self, ctx: &egui::Context) {
        #[cfg(not(target_arch = "wasm32"))]
        if self.background_sims {
            let (tx, rx) = std::sync::mpsc::channel();
            let (design, sim, ctx) = (
                self.shared.design.clone(),
                self.shared.sim.clone(),
                ctx.clone(),
            );
            std::thread::spawn(move || {
                // A send fails only if a newer run replaced this one: nothing to do then.
                let _ = tx.send(simulate(&design, &sim));
                ctx.request_repaint();
            });
            self.time_job = Some(rx);
            return;
        }
        let _ = ctx;
        self.time = Some(simulate(&self.shared.design, &self.shared.sim));
    }

    /// Take a finished background simulation.
    fn poll_simulation(&mut self) {
        use std::sync::mpsc::TryRecvError;
        let Some(rx) = &self.time_job else { return };
        match rx.try_recv() {
            Ok(result) => self.time = Some(result),
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => {
                self.time = Some(Err("the simulation thread stopped without a result".into()))
            }
        }
        self.time_job = None;
    }

    /// Whether a background simulation is still running.
    pub fn simulating(&self) -> bool {
        self.time_job.is_some()
    }

    /// Files from a finished dialog or dropped on the window this frame.
    fn take_files(&mut self, ctx: &egui::Context) {
        // One design at a time: of several files dropped together the last one wins.
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        for file in &dropped {
            crate::files::read_dropped(file, &self.opened, ctx);
        }
        if let Some(opened) = self.opened.take() {
            self.load_opened(opened);
        }
        if ctx.input(|i| !i.raw.hovered_files.is_empty()) {
            egui::Area::new(egui::Id::unique("drop-hint"))
                .order(egui::Order::Foreground)
                .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
                .show(ctx, |ui| {
                    egui::Frame::popup(ui.style()).show(ui, |ui| {
                        ui.heading("Drop a design JSON to load it");
                    });
                });
        }
    }

    /// Draw the whole app into `ui` (used by eframe and by the UI tests).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let dragging = ui.ctx().input(|i| i.pointer.any_down());
        self.take_files(ui.ctx());
        let _ = self.analysis();
        if self.pinned_freq.len() != self.pinned.len() {
            self.pinned_freq = self
                .pinned
                .iter()
                .map(|(_, d)| analyse(d, self.shared.of).ok())
                .collect();
        }
        self.step_tuner();
        if self.shared.tab == Tab::Results {
            if let Some(Ok(a)) = &mut self.freq {
                if a.checks.is_none() && !dragging {
                    a.checks = Some(checks(&self.shared.design));
                }
            }
        }
        let wants_time = matches!(self.shared.tab, Tab::Time | Tab::Results);
        let never_run = self.time.is_none() && self.time_job.is_none();
        if wants_time && (self.time_dirty || never_run) && !dragging {
            self.time_dirty = false;
            self.start_simulation(ui.ctx());
        }
        self.poll_simulation();
        egui::Panel::left("controls")
            .min_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.side_panel(ui));
            });
        egui::CentralPanel::default().show(ui, |ui| self.central(ui, dragging));
        self.finish_png_export(ui.ctx());
        if !self.first_frame_logged {
            // A marker for the headless-browser test (and a sign of life in the console).
            log::info!("resetlab: first frame");
            self.first_frame_logged = true;
        }
        if self.notice != self.logged_notice {
            // The browser test reads these from the console (egui draws no DOM text).
            if let Some(n) = &self.notice {
                log::info!("resetlab: notice: {n}");
            }
            self.logged_notice = self.notice.clone();
        }
    }

    fn side_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("resetlab");
        let mut chosen = None;
        egui::ComboBox::from_label("Preset")
            .selected_text(&self.shared.preset_name)
            .show_ui(ui, |ui| {
                for (name, desc) in PRESETS {
                    if ui
                        .selectable_label(self.shared.preset_name == *name, *name)
                        .on_hover_text(*desc)
                        .clicked()
                    {
                        chosen = Some(*name);
                    }
                }
            });
        if let Some(n) = chosen {
            self.load_preset(n);
        }
        if ui
            .button("Reset to preset")
            .on_hover_text("Discard the slider changes and reload the preset")
            .clicked()
        {
            let n = self.shared.preset_name.clone();
            self.load_preset(&n);
        }
        ui.separator();
        let mut changed = element_type_combo(ui, &mut self.shared.design);
        if let Some(el) = &mut self.shared.design.element {
            changed |= element_sliders(ui, el);
        } else {
            ui.label("Linear controller (PID): no reset element.");
        }
        changed |= loop_sliders(ui, &mut self.shared.design);
        if changed {
            self.invalidate();
        }
        ui.separator();
        ui.label("Simulation");
        let mut sim_changed = false;
        sim_changed |= ui
            .add(
                egui::Slider::new(&mut self.shared.sim.freq_hz, 0.05..=200.0)
                    .logarithmic(true)
                    .text("reference frequency (Hz)"),
            )
            .on_hover_text("Frequency of the sine reference r(t) = A sin(2πft)")
            .changed();
        sim_changed |= ui
            .add(egui::Slider::new(&mut self.shared.sim.amplitude, 0.01..=10.0).text("amplitude"))
            .on_hover_text("Amplitude A of the sine reference")
            .changed();
        sim_changed |= ui
            .add(
                egui::Slider::new(&mut self.shared.sim.periods, 1.0..=50.0)
                    .text("periods simulated"),
            )
            .on_hover_text("Simulated time in reference periods; metrics use the second half")
            .changed();
        egui::ComboBox::from_label("reset law")
            .selected_text(&self.shared.sim.law)
            .show_ui(ui, |ui| {
                for law in ["exact", "two-reset", "dwell:0.001", "sampled:10000"] {
                    sim_changed |= ui
                        .selectable_value(&mut self.shared.sim.law, law.to_string(), law)
                        .changed();
                }
            });
        if sim_changed {
            self.time_dirty = true;
        }
        ui.separator();
        ui.label("Share and export");
        // Ctrl+S / Ctrl+O (Cmd on macOS); eframe keeps the browser from taking them on the web.
        let (save_key, open_key) = ui.ctx().input_mut(|i| {
            (
                i.consume_shortcut(&SAVE_SHORTCUT),
                i.consume_shortcut(&OPEN_SHORTCUT),
            )
        });
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Copy link")
                .on_hover_text("Copy a link that restores this design and view exactly")
                .clicked()
            {
                let link = format!("{}#{}", page_base_url(), crate::share::encode(&self.shared));
                ui.ctx().copy_text(link);
                self.notice = Some("link copied to the clipboard".into());
            }
            if ui
                .button("Export CSV")
                .on_hover_text("Every series of the current plot, with units in the header")
                .clicked()
            {
                let csv = self.current_csv();
                self.notice = Some(save_text(
                    &format!("resetlab-{:?}.csv", self.shared.tab).to_lowercase(),
                    &csv,
                ));
            }
            if ui
                .button("Export PNG")
                .on_hover_text("The current plot as a PNG image")
                .clicked()
            {
                let slot = self.screenshot.clone();
                let ctx = ui.ctx().clone();
                ui.ctx().request_screenshot(move |img| {
                    if let Ok(mut s) = slot.lock() {
                        *s = Some(img);
                    }
                    ctx.request_repaint();
                });
            }
            if ui
                .button("Save design JSON")
                .on_hover_text(
                    "The design in the CLI's schema (resetlab ... --design FILE); Ctrl+S",
                )
                .clicked()
                || save_key
            {
                let json = serde_json::to_string_pretty(&self.shared.design).unwrap_or_default();
                self.notice = Some(save_text("resetlab-design.json", &json));
            }
        });
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Open design JSON...")
                .on_hover_text(
                    "Choose a design JSON file (the CLI's schema); Ctrl+O; or drop one on the window",
                )
                .clicked()
                || open_key
            {
                crate::files::pick_json(self.opened.clone(), ui.ctx().clone());
                self.notice = Some("choosing a file...".into());
            }
        });
        ui.collapsing("Paste a design JSON or a link", |ui| {
            ui.add(
                egui::TextEdit::multiline(&mut self.json_text)
                    .desired_rows(4)
                    .hint_text("a design JSON, or a link made with Copy link"),
            );
            if ui.button("Load").clicked() {
                let text = std::mem::take(&mut self.json_text);
                self.load_text("pasted text", &text);
                if self
                    .notice
                    .as_deref()
                    .is_some_and(|n| n.starts_with("Error"))
                {
                    self.json_text = text;
                }
            }
        });
        if let Some(n) = &self.notice {
            ui.label(n.clone());
        }
        ui.checkbox(&mut self.show_explain, "Explain the plots");
        ui.separator();
        ui.label("Compare");
        ui.horizontal(|ui| {
            if ui
                .add_enabled(
                    self.pinned.len() < MAX_PINNED,
                    egui::Button::new("Pin design"),
                )
                .on_hover_text("Keep the current design as a reference curve (up to 3)")
                .clicked()
            {
                let label = format!("{} #{}", self.shared.preset_name, self.pinned.len() + 1);
                self.pinned.push((label, self.shared.design.clone()));
                self.pinned_freq.clear();
            }
            if ui.button("Clear pins").clicked() {
                self.pinned.clear();
                self.pinned_freq.clear();
            }
        });
        for (i, (name, _)) in self.pinned.iter().enumerate() {
            ui.colored_label(DESIGN_COLORS[(i + 1) % DESIGN_COLORS.len()], name);
        }
    }

    fn central(&mut self, ui: &mut egui::Ui, dragging: bool) {
        ui.horizontal(|ui| {
            for (tab, label) in [
                (Tab::Psi, "ψ(ω)"),
                (Tab::Bode, "HOSIDF Bode"),
                (Tab::Normalised, "Normalised harmonics"),
                (Tab::Time, "Time responses"),
                (Tab::Results, "Results"),
                (Tab::Tune, "Tuning assistant"),
            ] {
                ui.selectable_value(&mut self.shared.tab, tab, label);
            }
        });
        if self.show_explain {
            explain(ui, self.shared.tab);
        }
        ui.separator();
        self.plot_rect = Some(ui.available_rect_before_wrap());
        let a = match &self.freq {
            Some(Ok(a)) => a.clone(),
            Some(Err(e)) => {
                ui.colored_label(egui::Color32::RED, format!("Error: {e}"));
                ui.label("Change the parameter named above, or reset to the preset.");
                return;
            }
            None => return,
        };
        match self.shared.tab {
            Tab::Psi => self.psi_plot(ui, &a),
            Tab::Bode => self.bode_plot(ui, &a),
            Tab::Normalised => self.normalised_plot(ui, &a),
            Tab::Time => self.time_plots(ui, dragging),
            Tab::Results => {
                self.results(ui, &a);
                self.paper_table_panel(ui);
            }
            Tab::Tune => self.tune_panel(ui),
        }
    }

    fn psi_plot(&self, ui: &mut egui::Ui, a: &FreqAnalysis) {
        ui.label("ψ(ω) = arg X2/E of the base-linear element: the reset does nothing where ψ = 0 (ω_lb); the closer ψ is to 0, the smaller the harmonics.");
        if a.psi_exact_deg.is_empty() {
            ui.label("This design has no single resetting state: ψ is undefined.");
            return;
        }
        Plot::new("psi")
            .legend(Legend::default())
            .x_axis_formatter(hz_axis)
            .label_formatter(hz_label("°"))
            .y_axis_label("ψ (deg)")
            .show(ui, |p| {
                p.hline(HLine::new("ψ = 0", 0.0));
                for f in &a.w_lb_hz {
                    p.vline(VLine::new(format!("ω_lb = {f:.3} Hz"), f.log10()));
                }
                p.line(log_line("ψ exact", &a.f_hz, &a.psi_exact_deg).color(DESIGN_COLORS[0]));
                p.line(
                    log_line("ψ CRONE", &a.f_hz, &a.psi_crone_deg)
                        .color(DESIGN_COLORS[0])
                        .style(egui_plot::LineStyle::dashed_dense()),
                );
                for (i, pa) in self.pinned_freq.iter().enumerate() {
                    if let Some(pa) = pa {
                        if !pa.psi_exact_deg.is_empty() {
                            p.line(
                                log_line(&self.pinned[i].0, &pa.f_hz, &pa.psi_exact_deg)
                                    .color(DESIGN_COLORS[(i + 1) % DESIGN_COLORS.len()]),
                            );
                        }
                    }
                }
            });
    }

    fn bode_plot(&mut self, ui: &mut egui::Ui, a: &FreqAnalysis) {
        ui.horizontal(|ui| {
            ui.label("HOSIDF of");
            let mut changed = false;
            for (of, label) in [
                (HosidfOf::Element, "element"),
                (HosidfOf::Cglp, "CgLp"),
                (HosidfOf::OpenLoop, "open loop"),
            ] {
                changed |= ui.radio_value(&mut self.shared.of, of, label).changed();
            }
            ui.separator();
            for (i, n) in [1, 3, 5, 7].iter().enumerate() {
                ui.checkbox(&mut self.shared.harmonics[i], format!("n = {n}"));
            }
            if changed {
                self.freq = None;
                self.pinned_freq.clear();
            }
        });
        let h = (ui.available_height() / 2.0 - 10.0).max(100.0);
        let link = ui.scope_id().with("bode-x");
        let show = |n: usize| {
            [1, 3, 5, 7]
                .iter()
                .position(|&k| k == n)
                .is_some_and(|i| self.shared.harmonics[i])
        };
        let styles = [
            egui_plot::LineStyle::Solid,
            egui_plot::LineStyle::dashed_loose(),
            egui_plot::LineStyle::dotted_dense(),
            egui_plot::LineStyle::dashed_dense(),
        ];
        let curves = |p: &mut egui_plot::PlotUi<'_>, magnitude: bool| {
            let mut all: Vec<(String, egui::Color32, &FreqAnalysis)> =
                vec![("current".into(), DESIGN_COLORS[0], a)];
            for (i, pa) in self.pinned_freq.iter().enumerate() {
                if let Some(pa) = pa {
                    all.push((
                        self.pinned[i].0.clone(),
                        DESIGN_COLORS[(i + 1) % DESIGN_COLORS.len()],
                        pa,
                    ));
                }
            }
            for (name, color, fa) in all {
                for (k, (n, mag, ph)) in fa.harmonics.iter().enumerate() {
                    if show(*n) {
                        let y = if magnitude { mag } else { ph };
                        p.line(
                            log_line(format!("{name} n={n}"), &fa.f_hz, y)
                                .color(color)
                                .style(styles[k % styles.len()]),
                        );
                    }
                }
            }
        };
        Plot::new("bode-mag")
            .height(h)
            .legend(Legend::default())
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .x_axis_formatter(hz_axis)
            .label_formatter(hz_label("dB"))
            .y_axis_label("magnitude (dB)")
            .show(ui, |p| curves(p, true));
        Plot::new("bode-phase")
            .height(h)
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .x_axis_formatter(hz_axis)
            .label_formatter(hz_label("°"))
            .y_axis_label("phase (deg)")
            .show(ui, |p| curves(p, false));
    }

    fn normalised_plot(&self, ui: &mut egui::Ui, a: &FreqAnalysis) {
        ui.label("|L_n|/|L_1|: below the -40 dB line the harmonics are negligible (the paper's rule of thumb).");
        Plot::new("normalised")
            .legend(Legend::default())
            .x_axis_formatter(hz_axis)
            .label_formatter(hz_label("dB"))
            .y_axis_label("|G_n|/|G_1| (dB)")
            .show(ui, |p| {
                p.hline(HLine::new("-40 dB", -40.0));
                for (n, v) in &a.normalised_db {
                    p.line(log_line(format!("n = {n}"), &a.f_hz, v));
                }
                for (i, pa) in self.pinned_freq.iter().enumerate() {
                    if let Some(pa) = pa {
                        for (n, v) in &pa.normalised_db {
                            p.line(
                                log_line(format!("{} n = {n}", self.pinned[i].0), &pa.f_hz, v)
                                    .color(DESIGN_COLORS[(i + 1) % DESIGN_COLORS.len()]),
                            );
                        }
                    }
                }
            });
    }

    fn time_plots(&self, ui: &mut egui::Ui, dragging: bool) {
        let t = match &self.time {
            Some(Ok(t)) => t,
            Some(Err(e)) => {
                ui.colored_label(egui::Color32::RED, format!("Error: {e}"));
                return;
            }
            None => {
                ui.spinner();
                return;
            }
        };
        if self.time_dirty && dragging {
            ui.label("(time responses update when you release the slider)");
        }
        if self.simulating() {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("simulating the current design; the plots below are the previous run");
            });
        }
        let h = (ui.available_height() / 3.0 - 20.0).max(90.0);
        ui.label(format!(
            "Closed loop, r = {} sin(2π·{} t), law {}: {} resets{}",
            self.shared.sim.amplitude,
            self.shared.sim.freq_hz,
            t.closed.law,
            t.closed.resets_s.len(),
            t.closed
                .stopped
                .as_ref()
                .map(|s| format!(" - {s}"))
                .unwrap_or_default()
        ));
        let c = &t.closed;
        Plot::new("closed-e")
            .height(h)
            .legend(Legend::default())
            .label_formatter(time_label(""))
            .y_axis_label("e")
            .show(ui, |p| {
                p.line(time_line("e (tracking error)", &c.t, &c.e));
                let marks: Vec<[f64; 2]> =
                    c.resets_s.iter().take(2000).map(|&t| [t, 0.0]).collect();
                p.points(
                    Points::new("resets", marks)
                        .radius(2.0)
                        .color(egui::Color32::RED),
                );
            });
        Plot::new("closed-u")
            .height(h)
            .legend(Legend::default())
            .label_formatter(time_label(""))
            .y_axis_label("u")
            .show(ui, |p| p.line(time_line("u (plant input)", &c.t, &c.u)));
        ui.horizontal(|ui| {
            let m = &t.step_metrics;
            ui.label(format!(
                "Step: overshoot {:.1} %, rise {} , settling (2 %) {}, peak |u| {:.3}",
                m.overshoot_percent,
                m.rise_time_s
                    .map(|v| format!("{:.3} ms", v * 1e3))
                    .unwrap_or_else(|| "-".into()),
                m.settling_time_s
                    .map(|v| format!("{:.3} ms", v * 1e3))
                    .unwrap_or_else(|| "not settled".into()),
                m.peak_control_input
            ));
        });
        let half = (ui.available_width() / 2.0 - 8.0).max(100.0);
        ui.horizontal(|ui| {
            Plot::new("step")
                .width(half)
                .height(h)
                .legend(Legend::default())
                .label_formatter(time_label(""))
                .show(ui, |p| {
                    p.line(time_line("y (step response)", &t.step.t, &t.step.y));
                    p.hline(HLine::new("r = 1", 1.0));
                });
            Plot::new("x2")
                .width(half)
                .height(h)
                .legend(Legend::default())
                .label_formatter(time_label(""))
                .show(ui, |p| {
                    if let Some(o) = &t.orbit {
                        p.line(time_line(
                            "x2 (element alone, steady state)",
                            &o.t,
                            &o.x_reset,
                        ));
                        p.line(time_line("x2 base-linear", &o.t, &o.x_reset_linear));
                    }
                });
        });
    }

    /// When a requested screenshot has arrived: crop it to the plot, encode PNG, save it.
    fn finish_png_export(&mut self, ctx: &egui::Context) {
        let img = self.screenshot.lock().ok().and_then(|mut s| s.take());
        let Some(img) = img else {
            return;
        };
        let region = match self.plot_rect {
            Some(r) => img.region(&r, Some(ctx.pixels_per_point())),
            None => (*img).clone(),
        };
        self.notice = Some(match encode_png(&region) {
            Ok(bytes) => save_bytes(
                &format!("resetlab-{:?}.png", self.shared.tab).to_lowercase(),
                &bytes,
                "image/png",
            ),
            Err(e) => format!("Error: PNG encoding failed: {e}"),
        });
    }

    /// Every series of the current plot as CSV (long format, units in the header).
    pub fn current_csv(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::new();
        let Some(Ok(a)) = &self.freq else {
            return out;
        };
        let mut freq = |head: &str, series: Vec<(String, &Vec<f64>)>| {
            let _ = writeln!(out, "series,frequency (Hz),{head}");
            for (name, ys) in series {
                for (f, y) in a.f_hz.iter().zip(ys) {
                    let _ = writeln!(out, "{name},{f:e},{y:e}");
                }
            }
        };
        match self.shared.tab {
            Tab::Psi => freq(
                "psi (deg)",
                vec![
                    ("psi exact".into(), &a.psi_exact_deg),
                    ("psi CRONE".into(), &a.psi_crone_deg),
                ],
            ),
            Tab::Bode => {
                let mut v = Vec::new();
                for (n, m, p) in &a.harmonics {
                    v.push((format!("n={n} magnitude (dB)"), m));
                    v.push((format!("n={n} phase (deg)"), p));
                }
                freq("value", v)
            }
            Tab::Normalised => freq(
                "|Ln|/|L1| (dB)",
                a.normalised_db
                    .iter()
                    .map(|(n, v)| (format!("n={n}"), v))
                    .collect(),
            ),
            Tab::Time | Tab::Results | Tab::Tune => {
                if let Some(Ok(t)) = &self.time {
                    let _ = writeln!(out, "t (s),r,e,u (plant input),y");
                    let c = &t.closed;
                    for i in 0..c.t.len() {
                        let _ = writeln!(
                            out,
                            "{:e},{:e},{:e},{:e},{:e}",
                            c.t[i], c.r[i], c.e[i], c.u[i], c.y[i]
                        );
                    }
                }
            }
        }
        out
    }

    /// Advance a running tuner by at most ~15 ms of work, so the frame never blocks.
    pub fn step_tuner(&mut self) {
        let start = web_time_now();
        loop {
            let TuneState::Running(t, f, m) = &mut self.tune_state else {
                return;
            };
            match t.step() {
                TuneProgress::Running { fraction, message } => {
                    *f = fraction;
                    *m = message;
                    if web_time_now() - start > 0.015 {
                        return;
                    }
                }
                TuneProgress::Done(b) => {
                    self.tune_state = TuneState::Done(b);
                    return;
                }
                TuneProgress::Failed(msg) => {
                    self.tune_state = TuneState::Failed(msg);
                    return;
                }
            }
        }
    }

    fn tune_panel(&mut self, ui: &mut egui::Ui) {
        ui.label("Sec. 5 guideline: lambda = -0.1, beta = 1; optimise omega_l and omega_ra (psi(omega_lb) = 0); lower beta, then lambda, until psi(omega_c) < -85 deg; pick gamma for the phase margin.");
        let inp = &mut self.tune_inputs;
        ui.add(
            egui::Slider::new(&mut inp.w_lb_hz, 0.05..=100.0)
                .logarithmic(true)
                .text("target ω_lb (Hz)"),
        )
        .on_hover_text("The frequency where the reset element must behave linearly");
        ui.add(
            egui::Slider::new(&mut inp.w_c_hz, 1.0..=5000.0)
                .logarithmic(true)
                .text("crossover ω_c (Hz)"),
        )
        .on_hover_text("Crossover frequency of the loop");
        ui.add(egui::Slider::new(&mut inp.pm_deg, 1.0..=89.0).text("phase margin (deg)"))
            .on_hover_text("Required first-harmonic (DF) phase margin");
        if ui
            .button("Locate 3rd-harmonic peak")
            .on_hover_text("Set the target omega_lb to the peak of the current design's open-loop |L3| (the paper's set 2 choice)")
            .clicked()
        {
            match resetlab_core::tune::third_harmonic_peak_hz(&self.shared.design) {
                Ok(f) => self.tune_inputs.w_lb_hz = f,
                Err(e) => self.tune_state = TuneState::Failed(e.to_string()),
            }
        }
        let running = matches!(self.tune_state, TuneState::Running(..));
        ui.horizontal(|ui| {
            if ui
                .add_enabled(!running, egui::Button::new("Run tuning"))
                .clicked()
            {
                let req = TuneRequest {
                    w_lb_hz: self.tune_inputs.w_lb_hz,
                    w_c_hz: self.tune_inputs.w_c_hz,
                    pm_deg: self.tune_inputs.pm_deg,
                };
                self.tune_state = match Tuner::new(self.shared.design.clone(), req) {
                    Ok(t) => TuneState::Running(Box::new(t), 0.0, "starting".into()),
                    Err(e) => TuneState::Failed(e.to_string()),
                };
            }
            let mut apply = None;
            if let TuneState::Done(b) = &self.tune_state {
                if ui
                    .button("Apply")
                    .on_hover_text("Load the tuned design into the sliders")
                    .clicked()
                {
                    apply = Some(b.0.clone());
                }
            }
            if let Some(d) = apply {
                self.set_design("tuned", d);
            }
        });
        let trace: Vec<resetlab_core::tune::TuneStep> = match &self.tune_state {
            TuneState::Running(t, f, m) => {
                ui.add(egui::ProgressBar::new(*f as f32).text(m.clone()));
                ui.ctx().request_repaint();
                t.trace().to_vec()
            }
            TuneState::Done(b) => {
                let r = &b.1;
                ui.label(format!(
                    "Tuned: psi(omega_lb) = {:.2e} rad, psi(omega_c) = {:.2} deg, psi cost {:.3} deg, DF phase margin {:.2}°, low-frequency |L3|/|L1| {:.1} dB",
                    r.psi_at_w_lb_rad, r.psi_c_deg, r.psi_cost_deg, r.phase_margin_deg, r.low_freq_harmonic_db
                ));
                r.trace.clone()
            }
            TuneState::Failed(msg) => {
                ui.colored_label(egui::Color32::RED, format!("Error: {msg}"));
                Vec::new()
            }
            TuneState::Idle => Vec::new(),
        };
        egui::ScrollArea::vertical().show(ui, |ui| {
            egui::Grid::new("trace").striped(true).show(ui, |ui| {
                for h in [
                    "step",
                    "λ",
                    "β",
                    "ω_l (Hz)",
                    "ω_rα (Hz)",
                    "γ",
                    "psi cost (deg)",
                    "psi(ω_c) (deg)",
                    "PM (deg)",
                ] {
                    ui.strong(h);
                }
                ui.end_row();
                for s in &trace {
                    ui.label(&s.step);
                    ui.label(format!("{:.1}", s.lambda));
                    ui.label(format!("{:.1}", s.beta));
                    ui.label(format!("{:.4}", s.w_l_hz));
                    ui.label(format!("{:.4}", s.w_ra_hz));
                    ui.label(s.gamma.map(|g| format!("{g:.4}")).unwrap_or_default());
                    ui.label(format!("{:.3}", s.psi_cost_deg));
                    ui.label(format!("{:.2}", s.psi_c_deg));
                    ui.label(
                        s.phase_margin_deg
                            .map(|p| format!("{p:.2}"))
                            .unwrap_or_default(),
                    );
                    ui.end_row();
                }
            });
        });
    }

    fn paper_table_panel(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        ui.horizontal(|ui| {
            ui.label(
                "The paper's RMS/IAE tables, reproduced under the reset law of the side panel:",
            );
            for set in [1u8, 2] {
                if ui.button(format!("Set {set}")).clicked() {
                    let law = ResetLaw::parse(&self.shared.sim.law).unwrap_or(ResetLaw::TwoReset);
                    self.paper_table = Some(
                        resetlab_core::paper::reproduce_table(set, law).map_err(|e| e.to_string()),
                    );
                }
            }
        });
        match &self.paper_table {
            Some(Ok(rows)) => {
                egui::ScrollArea::vertical()
                    .id_salt("paper-table")
                    .show(ui, |ui| {
                        egui::Grid::new("paper").striped(true).show(ui, |ui| {
                            for h in [
                                "controller",
                                "f (Hz)",
                                "RMS",
                                "paper RMS",
                                "IAE",
                                "paper IAE",
                                "resets/period",
                                "law",
                                "orbit valid",
                            ] {
                                ui.strong(h);
                            }
                            ui.end_row();
                            for r in rows {
                                ui.label(&r.controller);
                                ui.label(format!("{}", r.freq_hz));
                                ui.label(format!(
                                    "{:.3e} ({:+.0} %)",
                                    r.rms,
                                    100.0 * (r.rms / r.paper_rms - 1.0)
                                ));
                                ui.label(format!("{:.2e}", r.paper_rms));
                                ui.label(format!(
                                    "{:.3e} ({:+.0} %)",
                                    r.iae,
                                    100.0 * (r.iae / r.paper_iae - 1.0)
                                ));
                                ui.label(format!("{:.2e}", r.paper_iae));
                                ui.label(format!("{:.1}", r.resets_per_period));
                                ui.label(&r.reset_law);
                                ui.label(match r.valid {
                                    Some(true) => "yes",
                                    Some(false) => "no: extra crossings",
                                    None => "",
                                });
                                ui.end_row();
                            }
                        });
                    });
                ui.label("IAE over 2, 2, 1.5, 0.5 s windows; the paper's PID RMS is ~1.15x below the exact linear value (docs/paper-reproduction.md).");
            }
            Some(Err(e)) => {
                ui.colored_label(egui::Color32::RED, format!("Error: {e}"));
            }
            None => {}
        }
    }

    fn results(&self, ui: &mut egui::Ui, a: &FreqAnalysis) {
        egui::Grid::new("results").striped(true).show(ui, |ui| {
            let lbs = |v: &[f64]| {
                if v.is_empty() {
                    "none".to_string()
                } else {
                    v.iter()
                        .map(|f| format!("{f:.4}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            };
            ui.label("ω_lb (exact ψ)");
            ui.label(format!("{} Hz", lbs(&a.w_lb_hz)));
            ui.end_row();
            ui.label("ω_lb (CRONE ψ)");
            ui.label(format!("{} Hz", lbs(&a.w_lb_crone_hz)));
            ui.end_row();
            let Some(c) = &a.checks else {
                return;
            };
            if let Ok(m) = &c.margins {
                ui.label("k_p");
                ui.label(format!("{:.4}", m.kp));
                ui.end_row();
                if let Some(al) = m.alpha {
                    ui.label("α");
                    ui.label(format!("{al:.4}"));
                    ui.end_row();
                }
                ui.label("DF phase margin");
                ui.label(format!("{:.2}°", m.phase_margin_deg));
                ui.end_row();
                ui.label("base-linear phase margin");
                ui.label(format!("{:.2}°", m.base_linear_phase_margin_deg));
                ui.end_row();
                ui.label("crossover");
                ui.label(format!("{:.2} Hz", m.crossover_hz));
                ui.end_row();
            }
            if let Err(e) = &c.margins {
                ui.label("margins");
                ui.colored_label(egui::Color32::RED, e);
                ui.end_row();
            }
            if let Some(s) = c.base_linear_stable {
                ui.label("base-linear loop");
                ui.label(if s { "Hurwitz (stable)" } else { "UNSTABLE" });
                ui.end_row();
            }
            if let Some(l) = &c.lemma1 {
                ui.label("Lemma 1");
                ui.label(format!(
                    "{} (max ρ = {:.6}, ρ(A_ρ) = {:.3} as δ -> 0)",
                    if l.holds { "holds" } else { "fails" },
                    l.max_spectral_radius,
                    l.limit_delta_to_zero
                ));
                ui.end_row();
            }
            if let Some(h) = &c.h_beta {
                ui.label("H_β");
                let detail = match (h.beta_interval, h.certificate_freq) {
                    (Some((lo, hi)), _) => format!("β in ({lo:.4e}, {hi:.4e})"),
                    (None, Some(w)) => format!("certificate at {:.2} Hz", w / HZ),
                    _ => h.note.clone(),
                };
                ui.label(format!(
                    "{}: {detail}",
                    if h.holds { "holds" } else { "fails" }
                ));
                ui.end_row();
            }
            if self.simulating() {
                ui.label("time responses");
                ui.horizontal(|ui| {
                    ui.spinner();
                    ui.label("simulating; the rows below are the previous run");
                });
                ui.end_row();
            }
            if let Some(Ok(t)) = &self.time {
                if let Some(ss) = &t.closed.steady_state {
                    ui.label("resets per period");
                    ui.label(format!("{:.1} ({})", ss.resets_per_period, t.closed.law));
                    ui.end_row();
                    ui.label("steady-state RMS of e");
                    ui.label(format!("{:.4e}", ss.rms));
                    ui.end_row();
                    ui.label("IAE per period");
                    ui.label(format!("{:.4e}", ss.iae_per_period));
                    ui.end_row();
                }
            }
        });
    }
}

/// What each plot shows, its equation, and what to try (the "Explain" panel).
fn explain(ui: &mut egui::Ui, tab: Tab) {
    let text = match tab {
        Tab::Psi => "psi(w) = arg X2(jw)/E(jw) with no reset (Remark 1). FOSRE: X2/E = 1/(s + 2 beta w_ra + w_ra^2 (s/w_l+1)^lambda).\nWhere psi = 0 (w_lb, eq:w_lb) the reset has no effect and the higher harmonics vanish.\nTry: move lambda towards -1 (psi leaves 0 at low frequency) or raise w_l (psi flattens below w_lb).",
        Tab::Bode => "HOSIDF: G1 = C(jwI-A)^-1 (I + j Theta_D) B + D, Gn = C(jnwI-A)^-1 j Theta_D B (odd n); the CgLp and open loop multiply by D(jnw) and L(jnw).\nThe first harmonic is the describing function; the others are what the DF neglects.\nTry: compare n = 3 of the FOSRE and the SOSRE presets below 10 Hz (pin one of them).",
        Tab::Normalised => "|Ln|/|L1| of the open loop (fig:open_loop_norm). Below -40 dB the harmonics are negligible (the paper's rule of thumb).\nThe dip is at w_lb; the peaks near w_n/3, w_n/5 come from the plant resonance.\nTry: tune w_lb onto the 3rd-harmonic peak (set 2 of the paper).",
        Tab::Time => "Exact hybrid simulation: between resets the loop is linear (matrix exponentials); resets at the zero crossings of e (red dots).\nThe reset law decides the result: 'exact' chatters on the paper's loops, 'two-reset' is the ideal orbit.\nTry: SOSRE set 1 at 2 Hz (its w_lb): exactly two resets per period.",
        Tab::Results => "Margins from the first harmonic (DF) and from the base-linear loop; Lemma 1: sup rho(A_rho e^(A delta)) < 1; H_beta: Re[(beta Cp, 0, 1)(jwI - Acl)^-1 B0] > 0.\nk_p gives |L1(jw_c)| = 1; alpha gives the CgLp unit gain at w_c (MATH.md).\nTry: lower gamma and watch the DF margin grow while the base-linear one stays.",
        Tab::Tune => "The seven steps of Sec. 5, automated: psi(w_lb) = 0 exactly by the closed-form inverse of eq:w_lb, psi(w_c) < -85 deg, gamma by bisection on the DF margin.\nUnreachable requests stop with the limit that was hit.\nTry: ask for 80 deg and read the limit; then Apply a 45 deg design.",
    };
    egui::CollapsingHeader::new("Explain")
        .default_open(false)
        .show(ui, |ui| {
            ui.label(text);
        });
}

/// The page URL without its fragment (web), or a placeholder base natively.
fn page_base_url() -> String {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window()
            .and_then(|w| w.location().href().ok())
            .map(|h| h.split('#').next().unwrap_or_default().to_string())
            .unwrap_or_default()
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        "resetlab://".to_string()
    }
}

/// The URL fragment the page was opened with (web), or `RESETLAB_STATE` natively.
fn url_fragment() -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window().and_then(|w| w.location().hash().ok())
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::env::var("RESETLAB_STATE").ok()
    }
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

/// Save bytes: a file natively, a download in the browser.
fn save_bytes(name: &str, bytes: &[u8], mime: &str) -> String {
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
        match std::fs::write(name, bytes) {
            Ok(()) => format!("saved {name}"),
            Err(e) => format!("Error: could not save {name}: {e}"),
        }
    }
}

/// Save text: a file in the working directory natively, a download in the browser.
fn save_text(name: &str, text: &str) -> String {
    save_bytes(name, text.as_bytes(), "text/plain")
}

/// Seconds from an arbitrary origin (works natively and in the browser).
fn web_time_now() -> f64 {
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

/// The element type: switching keeps ω_rα, β, γ where both types have them.
fn element_type_combo(ui: &mut egui::Ui, d: &mut Design) -> bool {
    let current = d
        .element
        .as_ref()
        .map(|e| e.kind_name())
        .unwrap_or("none (PID)");
    let mut chosen = None;
    egui::ComboBox::from_label("element type")
        .selected_text(current)
        .show_ui(ui, |ui| {
            for kind in ["clegg", "gci", "fore", "sore", "sosre", "fosre"] {
                if ui.selectable_label(current == kind, kind).clicked() && current != kind {
                    chosen = Some(kind);
                }
            }
        });
    let Some(kind) = chosen else {
        return false;
    };
    let (w_ra_hz, beta, gamma) = match &d.element {
        Some(ElementSpec::Fosre {
            w_ra_hz,
            beta,
            gamma,
            ..
        })
        | Some(ElementSpec::Sore {
            w_ra_hz,
            beta,
            gamma,
        })
        | Some(ElementSpec::Sosre {
            w_ra_hz,
            beta,
            gamma,
        }) => (*w_ra_hz, *beta, *gamma),
        Some(ElementSpec::Fore { w_ra_hz, gamma }) => (*w_ra_hz, 1.0, *gamma),
        Some(ElementSpec::Gci { gamma }) => (2.0, 1.0, *gamma),
        _ => (2.0, 1.0, 0.2),
    };
    d.element = Some(match kind {
        "clegg" => ElementSpec::Clegg,
        "gci" => ElementSpec::Gci { gamma },
        "fore" => ElementSpec::Fore { w_ra_hz, gamma },
        "sore" => ElementSpec::Sore {
            w_ra_hz,
            beta,
            gamma,
        },
        "sosre" => ElementSpec::Sosre {
            w_ra_hz,
            beta,
            gamma,
        },
        _ => ElementSpec::Fosre {
            w_ra_hz,
            beta,
            gamma,
            lambda: -0.4,
            w_l_hz: 2.5,
            w_h_hz: None,
            crone_n: None,
        },
    });
    // A CgLp lead exists for FORE, SORE, SOSRE and FOSRE lags only.
    d.cglp = match kind {
        "clegg" | "gci" => None,
        _ => Some(d.cglp.clone().unwrap_or_default()),
    };
    true
}

/// A log slider in Hz with a tooltip.
fn freq_slider(
    ui: &mut egui::Ui,
    v: &mut f64,
    range: std::ops::RangeInclusive<f64>,
    label: &str,
    tip: &str,
) -> bool {
    ui.add(egui::Slider::new(v, range).logarithmic(true).text(label))
        .on_hover_text(tip)
        .changed()
}

fn gamma_slider(ui: &mut egui::Ui, gamma: &mut f64) -> bool {
    ui.add(egui::Slider::new(gamma, -1.0..=1.0).text("γ"))
        .on_hover_text("γ: reset coefficient of the resetting state; γ -> -1 gives more phase lead and larger jumps (harmonics)")
        .changed()
}

fn beta_slider(ui: &mut egui::Ui, beta: &mut f64) -> bool {
    ui.add(egui::Slider::new(beta, 0.0..=2.0).text("β"))
        .on_hover_text("β: damping of the base-linear element; lowering it brings ψ(ω_c) towards -90° (tuning step 5)")
        .changed()
}

const WRA_TIP: &str = "ω_rα: corner of the reset lag (ω_r = α ω_rα); for a SOSRE ω_lb = ω_rα, for a FOSRE it sets ω_lb through eq:w_lb";

fn element_sliders(ui: &mut egui::Ui, el: &mut ElementSpec) -> bool {
    let mut changed = false;
    match el {
        ElementSpec::Clegg => {
            ui.label("Clegg integrator: no parameters");
        }
        ElementSpec::Gci { gamma } => changed |= gamma_slider(ui, gamma),
        ElementSpec::Fore { w_ra_hz, gamma } => {
            changed |= freq_slider(ui, w_ra_hz, 0.01..=1000.0, "ω_rα (Hz)", WRA_TIP);
            changed |= gamma_slider(ui, gamma);
        }
        ElementSpec::Sore {
            w_ra_hz,
            beta,
            gamma,
        }
        | ElementSpec::Sosre {
            w_ra_hz,
            beta,
            gamma,
        } => {
            changed |= freq_slider(ui, w_ra_hz, 0.01..=1000.0, "ω_rα (Hz)", WRA_TIP);
            changed |= beta_slider(ui, beta);
            changed |= gamma_slider(ui, gamma);
        }
        ElementSpec::Fosre {
            w_ra_hz,
            beta,
            gamma,
            lambda,
            w_l_hz,
            w_h_hz,
            crone_n,
        } => {
            changed |= ui
                .add(egui::Slider::new(lambda, -0.99..=0.0).text("λ"))
                .on_hover_text("λ -> -1: more phase lead, larger harmonics at low frequencies; λ = 0 removes ω_lb")
                .changed();
            changed |= freq_slider(ui, w_l_hz, 0.001..=100.0, "ω_l (Hz)",
                "ω_l: lower corner of the fractional operator (s/ω_l+1)^λ; raising it brings ψ closer to 0 below ω_lb without losing phase at crossover");
            changed |= freq_slider(ui, w_ra_hz, 0.01..=1000.0, "ω_rα (Hz)", WRA_TIP);
            changed |= beta_slider(ui, beta);
            changed |= gamma_slider(ui, gamma);
            let mut wh = w_h_hz.unwrap_or(1e4 * *w_l_hz);
            if freq_slider(
                ui,
                &mut wh,
                1.0..=1e7,
                "ω_h (Hz)",
                "ω_h: upper corner of the CRONE band (default 10^4 ω_l)",
            ) {
                *w_h_hz = Some(wh);
                changed = true;
            }
            let mut n = crone_n.unwrap_or(resetlab_core::crone::Crone::default_order(*w_l_hz, wh));
            if ui
                .add(egui::Slider::new(&mut n, 1..=12).text("CRONE N"))
                .on_hover_text("Number of CRONE zero/pole pairs (default: decades + 1)")
                .changed()
            {
                *crone_n = Some(n);
                changed = true;
            }
        }
        ElementSpec::General { .. } => {
            ui.label("User element (edit its JSON)");
        }
    }
    changed
}

fn loop_sliders(ui: &mut egui::Ui, d: &mut Design) -> bool {
    let mut changed = false;
    if let Some(c) = &mut d.cglp {
        let mut alpha = c.alpha.unwrap_or(1.0);
        let mut rule = c.alpha.is_none();
        ui.horizontal(|ui| {
            changed |= ui
                .checkbox(&mut rule, "α from rule")
                .on_hover_text("α gives the CgLp unit first-harmonic gain at ω_c (MATH.md)")
                .changed();
        });
        if !rule {
            changed |= ui
                .add(
                    egui::Slider::new(&mut alpha, 0.1..=10.0)
                        .logarithmic(true)
                        .text("α"),
                )
                .on_hover_text("α: ω_r = α ω_rα, the corner of the lead D(s)")
                .changed();
        }
        c.alpha = if rule { None } else { Some(alpha) };
    }
    let ctl = &mut d.controller;
    changed |= freq_slider(
        ui,
        &mut ctl.w_f_hz,
        10.0..=1e5,
        "ω_f (Hz)",
        "ω_f: corner of the 2nd-order low-pass of D(s) (and of the PID)",
    );
    changed |= freq_slider(
        ui,
        &mut ctl.w_c_hz,
        1.0..=1e4,
        "ω_c (Hz)",
        "ω_c: target crossover; k_p gives |L1(jω_c)| = 1",
    );
    changed
}

impl eframe::App for ResetLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, self);
    }
}
