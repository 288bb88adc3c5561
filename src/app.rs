//! The app shell: holds the state and runs one frame: collect what jobs and files delivered,
//! bring the analyses up to date, draw the side panel and the view, then apply what they asked.

use resetlab_core::design::Design;
use resetlab_core::presets::preset;

use crate::action::Action;
use crate::analysis::FreqAnalysis;
use crate::controls::Controls;
use crate::export::Screenshot;
use crate::files::OpenSlot;
use crate::loading::Incoming;
use crate::panels::View;
use crate::state::AppState;
use crate::store::Store;
use crate::tasks::{Jobs, LiveFrame, TuneState};

/// The app: what it remembers (`state`, persisted by eframe) and what it derives.
#[derive(Default)]
pub struct ResetLabApp {
    pub state: AppState,
    /// Everything the views show, kept with what it was computed from.
    pub store: Store,
    /// The work run on request (the paper table, the tuner, the peak search).
    pub jobs: Jobs,
    /// A message for the user (a bad link, a saved file, ...).
    pub notice: Option<String>,
    markers: crate::platform::LogMarkers,
    controls: Controls,
    /// Where the current view is drawn (for the PNG export).
    plot_rect: Option<egui::Rect>,
    screenshot: Screenshot,
    /// A file dialog's or a drop's result, filled in off the frame.
    opened: OpenSlot,
    /// The open lesson's check, recomputed only when its inputs change.
    lesson_checks: crate::lessons::CheckCache,
    /// Frames drawn (the first applies the remembered zoom).
    frames: u64,
    frame_start_s: f64, // when this frame began (s): the browser's live run gets what is left
}

impl ResetLabApp {
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        let mut app = Self {
            state: crate::loading::remembered(cc.storage),
            ..Self::default()
        };
        app.jobs.exec = crate::platform::default_exec();
        crate::presentation::install_fonts(&cc.egui_ctx);
        if let Some(fragment) = crate::platform::start_fragment() {
            app.apply_fragment(&fragment);
        }
        app
    }

    /// Restore a shared state from a URL fragment; a bad one gives a message and the default preset.
    pub fn apply_fragment(&mut self, fragment: &str) {
        if fragment.trim_start_matches('#').is_empty() {
            return;
        }
        if let Some(lesson) = crate::lessons::from_fragment(fragment) {
            match lesson {
                Ok(i) => self.open_lesson(i),
                Err(msg) => self.notice = Some(msg),
            }
            return;
        }
        match crate::loading::link(fragment, &mut self.store) {
            Ok(incoming) => self.install(incoming),
            Err(msg) => {
                let exec = self.jobs.exec;
                *self = Self::default();
                self.jobs.exec = exec;
                self.notice = Some(msg);
            }
        }
    }

    /// Load a design JSON or a link's state from text (a file, a drop, a paste); anything else
    /// leaves the design alone. Whether it loaded; the notice says what happened.
    pub fn load_text(&mut self, source: &str, text: &str) -> bool {
        let loaded = crate::loading::text(source, text, &mut self.store);
        self.take_loaded(loaded)
    }

    fn take_loaded(&mut self, loaded: Result<(Incoming, String), String>) -> bool {
        let ok = loaded.is_ok();
        self.notice = Some(match loaded {
            Ok((incoming, notice)) => {
                self.install(incoming);
                notice
            }
            Err(notice) => notice,
        });
        ok
    }

    /// Put a checked design or state in place, with its build.
    fn install(&mut self, incoming: Incoming) {
        let built = incoming.install(&mut self.state.shared);
        self.store.adopt(&self.state.shared.design, built);
        self.state.forget_plant_data();
    }

    /// FRF data (a CSV text, as a dialog or a drop delivers it) as the plant; the notice says
    /// what happened, the design is unchanged on an error. Whether it loaded.
    pub fn load_frf(&mut self, source: &str, text: &str) -> bool {
        let loaded = crate::plant::load_frf(&mut self.state, &mut self.store, source, text);
        let ok = loaded.is_ok();
        self.notice = Some(loaded.unwrap_or_else(|e| e));
        ok
    }

    /// Load a named preset (also the "reset to preset" action).
    pub fn load_preset(&mut self, name: &str) {
        if let Ok(d) = preset(name) {
            self.set_design(name, d);
            self.state.forget_plant_data();
        }
    }

    /// Replace the design (a preset, a tuning result); the store sees the new value.
    fn set_design(&mut self, name: &str, design: Design) {
        self.state.shared.preset_name = name.into();
        self.state.shared.design = design;
    }

    /// The current frequency-domain analysis (computed on demand).
    pub fn analysis(&mut self) -> &Result<FreqAnalysis, String> {
        self.store
            .serve_sweeps(&self.state, crate::store::Needs::SWEEPS);
        self.store.freq_result()
    }

    /// Draw the whole app into `ui` (used by eframe and by the UI tests).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let first = self.frames == 0;
        self.frames += 1;
        if let Some(p) = crate::presentation::apply(&ctx, &self.state.presentation, first) {
            self.state.presentation = p;
        }
        let dragging = ctx.input(|i| i.pointer.any_down());
        match crate::files::take(&self.opened, &ctx) {
            Some(crate::files::Opened::Frf(name, bytes)) => {
                self.load_frf(&name, &String::from_utf8_lossy(&bytes));
            }
            Some(opened) => {
                let loaded = crate::loading::opened(opened, &mut self.store);
                self.take_loaded(loaded);
            }
            None => {}
        }
        self.poll_jobs(&ctx);
        let tab = self.state.shared.tab;
        let needs = crate::panels::panel(tab).needs(&ctx);
        let frame = LiveFrame {
            exec: self.jobs.exec,
            dragging,
            start_s: self.frame_start_s,
        };
        self.store.serve(&self.state, needs, &frame, &ctx);
        let mut actions = Vec::new();
        self.teaching(ui, &mut actions);
        let notice = self.notice.as_deref();
        actions.extend(self.controls.panel(ui, &self.state, notice));
        let view = View::current(&self.state, &self.store, &self.jobs, dragging);
        let frame = crate::style::central_frame(&ctx);
        let central = egui::CentralPanel::default().frame(frame).show(ui, |ui| {
            crate::panels::central(ui, view.as_ref(), &self.state, &mut actions)
        });
        self.plot_rect = Some(central.inner);
        if !actions.is_empty() {
            ctx.request_repaint();
        }
        for action in actions {
            self.apply(action, &ctx);
        }
        if let Some(n) = self.screenshot.finish(&ctx, self.plot_rect, tab) {
            self.notice = Some(n);
        }
        if let Some(n) = crate::platform::late_notice(&ctx) {
            self.notice = Some(n);
        }
        self.markers.log(self.notice.as_deref());
    }

    /// Every series of the current view as CSV (long format, units in the header).
    pub fn current_csv(&mut self) -> String {
        // The CSV is of the curves on screen: the sweeps (a job's results are exported as they are).
        self.store
            .serve_sweeps(&self.state, crate::store::Needs::SWEEPS);
        match View::current(&self.state, &self.store, &self.jobs, false) {
            Some(Ok(view)) => crate::panels::panel(self.state.shared.tab).csv(&view),
            _ => String::new(),
        }
    }

    /// Place what the jobs finished.
    fn poll_jobs(&mut self, ctx: &egui::Context) {
        if let Some(f) = self.jobs.poll(ctx) {
            self.state.tune_inputs.w_lb_hz = f;
        }
        if let Some(d) = self.jobs.cs_ready.take() {
            self.state.shared.design = d;
        }
    }

    /// Do what the panels asked for this frame.
    fn apply(&mut self, action: Action, ctx: &egui::Context) {
        let action = match action.edit(&mut self.state) {
            Ok(()) => return,
            Err(action) => action,
        };
        match action {
            Action::LoadPreset(name) => self.load_preset(&name),
            Action::CopyLink => self.notice = Some(crate::export::copy_link(ctx, &self.state)),
            Action::ExportCsv => {
                let csv = self.current_csv();
                self.notice = Some(crate::export::save_csv(self.state.shared.tab, &csv));
            }
            Action::ExportPng => self.screenshot.request(ctx),
            Action::SaveDesign => {
                self.notice = Some(crate::export::save_design(&self.state.shared.design));
            }
            Action::OpenDialog | Action::OpenFrfDialog => {
                let frf = action == Action::OpenFrfDialog;
                let slot = self.opened.clone();
                self.notice = Some(crate::files::pick(slot, ctx.clone(), frf));
            }
            Action::LoadPasted(text) => {
                if self.load_text("pasted text", &text) {
                    self.controls.paste.clear();
                }
            }
            Action::RunTable(set) => self.jobs.run_table(set, self.state.shared.sim.law, ctx),
            Action::StopTable => self.jobs.table.cancel(),
            Action::RunTuning => {
                let design = self.state.shared.design.clone();
                self.jobs.run_tuning(design, &self.state.tune_inputs, ctx);
            }
            Action::StopTuning => self.jobs.tune.cancel(),
            Action::ApplyTuned => {
                if let TuneState::Done(b) = &self.jobs.tune_state {
                    let d = b.0.clone();
                    self.set_design("tuned", d);
                }
            }
            Action::LocatePeak => self.jobs.locate_peak(self.state.shared.design.clone(), ctx),
            Action::DesignCs(spec) => {
                self.jobs
                    .design_cs(self.state.shared.design.clone(), spec, ctx);
            }
            // Edits of the state alone, applied above.
            Action::EditDesign(_)
            | Action::EditSim(_)
            | Action::SetTab(_)
            | Action::SetOf(_)
            | Action::SetNormOf(_)
            | Action::SetHarmonics(_)
            | Action::SetShowExplain(_)
            | Action::SetTuneInputs(_)
            | Action::Pin
            | Action::ClearPins
            | Action::FitPlant(_)
            | Action::UsePlantModel
            | Action::ForgetPlantData
            | Action::ProbeResets(_)
            | Action::SetMap(_) => {}
        }
    }

    /// Open lesson `index` (its design and view); out of range does nothing.
    pub fn open_lesson(&mut self, index: usize) {
        crate::lessons::open(&mut self.state, index);
    }

    /// The strip above the panels (presentation, lessons); opens or closes what it asks for.
    fn teaching(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        let fresh = !self.store.time_stale() && !self.store.sim.running();
        let time = (self.store.time()).and_then(|t| t.as_ref().ok().filter(|_| fresh));
        let time = time.map(|t| &t.closed);
        let checks = &mut self.lesson_checks;
        match crate::lessons::strip(ui, &mut self.state, time, checks, actions) {
            Some(crate::lessons::LessonAction::Open(i)) => self.open_lesson(i),
            Some(crate::lessons::LessonAction::Close) => self.state.lesson = None,
            None => {}
        }
    }
}

impl eframe::App for ResetLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_start_s = crate::platform::now_s();
        self.show(ui);
        (self.store.live).log_frame(_frame.info().cpu_usage, self.frame_start_s);
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32() // the central panel's fill: see style
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.state);
    }
}
