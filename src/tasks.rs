//! The app's long computations as [`Work`]: the time responses (run by the store), the paper's
//! table, the tuning guideline and the 3rd-harmonic peak search (run on request, one [`Lane`]
//! each here); the dashboard's live run and the closed-loop view's data in `live`.

use std::sync::Arc;

use resetlab_core::design::{BuiltDesign, Design};
use resetlab_core::paper::{reproduce_row, TableRow, TABLE_ROWS};
use resetlab_core::sim::ResetLaw;
use resetlab_core::tune::{TuneProgress, TuneReport, TuneRequest, TuneStep, Tuner};

use crate::analysis::{TimeAnalysis, TimeRun};
use crate::jobs::{Exec, Lane, Step, Work};
use crate::state::{SimSettings, TuneInputs};

mod live;
pub mod map;
pub use live::{Live, LiveFrame};

/// The time responses of one design and settings (three pieces).
pub struct SimWork(TimeRun);

impl SimWork {
    pub fn new(built: Arc<BuiltDesign>, sim: SimSettings) -> Self {
        Self(TimeRun::new(built, sim))
    }
}

impl Work for SimWork {
    type Progress = &'static str;
    type Output = Result<TimeAnalysis, String>;
    fn step(&mut self) -> Step<&'static str, Self::Output> {
        match self.0.step() {
            Some(done) => Step::Done(done),
            None => Step::Running(self.0.stage()),
        }
    }
}

/// The paper's RMS/IAE table of one set under one law, one row (one simulation) per piece.
pub struct TableWork {
    set: u8,
    law: ResetLaw,
    rows: Vec<TableRow>,
}

impl TableWork {
    pub fn new(set: u8, law: ResetLaw) -> Self {
        Self {
            set,
            law,
            rows: Vec::with_capacity(TABLE_ROWS),
        }
    }
}

/// The rows done so far (of [`TABLE_ROWS`]).
pub type TableProgress = Vec<TableRow>;

impl Work for TableWork {
    type Progress = TableProgress;
    type Output = Result<Vec<TableRow>, String>;
    fn step(&mut self) -> Step<TableProgress, Self::Output> {
        match reproduce_row(self.set, self.rows.len(), self.law) {
            Ok(row) => self.rows.push(row),
            Err(e) => return Step::Done(Err(e.to_string())),
        }
        if self.rows.len() < TABLE_ROWS {
            Step::Running(self.rows.clone())
        } else {
            Step::Done(Ok(std::mem::take(&mut self.rows)))
        }
    }
}

/// How far a tuner got: fraction, message, the trace so far.
#[derive(Clone)]
pub struct TuneStatus {
    pub fraction: f64,
    pub message: String,
    pub trace: Vec<TuneStep>,
}

/// The Sec. 5 guideline, one tuner step per piece.
pub struct TuneWork(Box<Tuner>);

impl TuneWork {
    pub fn new(design: Design, req: TuneRequest) -> Result<Self, String> {
        Tuner::new(design, req)
            .map(|t| Self(Box::new(t)))
            .map_err(|e| e.to_string())
    }
}

impl Work for TuneWork {
    type Progress = TuneStatus;
    type Output = Result<Box<(Design, TuneReport)>, String>;
    fn step(&mut self) -> Step<TuneStatus, Self::Output> {
        match self.0.step() {
            TuneProgress::Running { fraction, message } => Step::Running(TuneStatus {
                fraction,
                message,
                trace: self.0.trace().to_vec(),
            }),
            TuneProgress::Done(b) => Step::Done(Ok(b)),
            TuneProgress::Failed(msg) => Step::Done(Err(msg)),
        }
    }
}

/// The open loop's 3rd-harmonic peak (one piece: the core's search is not resumable).
pub struct PeakWork(Design);

impl PeakWork {
    pub fn new(design: Design) -> Self {
        Self(design)
    }
}

impl Work for PeakWork {
    type Progress = ();
    type Output = Result<f64, String>;
    fn step(&mut self) -> Step<(), Self::Output> {
        Step::Done(resetlab_core::tune::third_harmonic_peak_hz(&self.0).map_err(|e| e.to_string()))
    }
}

/// The trigger's shaping filter C_s of maximum phase (`design::design_cs`, one piece): the
/// design with its `loop.c_s` replaced (a version-1 design written as its general loop first),
/// and what was reached; an infeasible problem is the core's message.
pub struct CsWork {
    design: Design,
    spec: resetlab_core::design::CsDesignSpec,
}

impl CsWork {
    pub fn new(design: Design, spec: resetlab_core::design::CsDesignSpec) -> Self {
        Self { design, spec }
    }

    fn run(&self) -> Result<(Design, String), String> {
        let cs = resetlab_core::design::design_cs(&self.spec).map_err(|e| e.to_string())?;
        if let resetlab_core::design::CsVerdict::Infeasible { message, .. } = &cs.verdict {
            return Err(format!("infeasible: {message}"));
        }
        let block = cs.block().map_err(|e| e.to_string())?;
        let mut d = self.design.to_general().map_err(|e| e.to_string())?;
        let l = d
            .loop_
            .as_mut()
            .ok_or_else(|| "the design has no general loop".to_string())?;
        l.c_s = Some(block);
        let phase = cs.phase_at_peak.map_or(f64::NAN, f64::to_degrees);
        let worst = cs.residuals.as_ref().map_or(0.0, |r| r.max_violation());
        Ok((
            d,
            format!(
                "C_s of order {} set: {phase:.2}° at {:.4} Hz (largest constraint residual {worst:.1e})",
                self.spec.order,
                resetlab_core::units::rad_s_to_hz(self.spec.w_pk)
            ),
        ))
    }
}

impl Work for CsWork {
    type Progress = ();
    type Output = Result<(Design, String), String>;
    fn step(&mut self) -> Step<(), Self::Output> {
        Step::Done(self.run())
    }
}

/// The tuning assistant's last outcome.
#[derive(Default)]
pub enum TuneState {
    #[default]
    Idle,
    Done(Box<(Design, TuneReport)>),
    Failed(String),
}

/// The lanes (one per kind of work: a newer request cancels the older of its kind only) and
/// the outcomes they delivered.
pub struct Jobs {
    /// How work runs: `Inline` by default (tests, benches); the app picks the platform's.
    pub exec: Exec,
    pub table: Lane<TableWork>,
    pub tune: Lane<TuneWork>,
    pub peak: Lane<PeakWork>,
    pub cs: Lane<CsWork>,
    /// The C_s designer's last outcome: what was set, or why nothing was.
    pub cs_status: Option<Result<String, String>>,
    /// A designed C_s's design, for the app to load.
    pub cs_ready: Option<Design>,
    pub table_rows: Option<Result<Vec<TableRow>, String>>,
    pub tune_state: TuneState,
}

impl Default for Jobs {
    fn default() -> Self {
        Self {
            exec: Exec::Inline,
            table: Lane::new("paper-table"),
            tune: Lane::new("tuning"),
            peak: Lane::new("peak"),
            cs: Lane::new("cs-designer"),
            cs_status: None,
            cs_ready: None,
            table_rows: None,
            tune_state: TuneState::Idle,
        }
    }
}

impl Jobs {
    pub fn run_table(&mut self, set: u8, law: ResetLaw, ctx: &egui::Context) {
        self.table.start(TableWork::new(set, law), self.exec, ctx);
    }

    pub fn run_tuning(&mut self, design: Design, inputs: &TuneInputs, ctx: &egui::Context) {
        let req = TuneRequest {
            w_lb_hz: inputs.w_lb_hz,
            w_c_hz: inputs.w_c_hz,
            pm_deg: inputs.pm_deg,
        };
        match TuneWork::new(design, req) {
            Ok(work) => self.tune.start(work, self.exec, ctx),
            Err(e) => {
                self.tune.cancel();
                self.tune_state = TuneState::Failed(e);
            }
        }
    }

    pub fn locate_peak(&mut self, design: Design, ctx: &egui::Context) {
        self.peak.start(PeakWork::new(design), self.exec, ctx);
    }

    pub fn design_cs(
        &mut self,
        design: Design,
        spec: resetlab_core::design::CsDesignSpec,
        ctx: &egui::Context,
    ) {
        self.cs_status = None;
        self.cs.start(CsWork::new(design, spec), self.exec, ctx);
    }

    /// Collect what the lanes finished (and advance sliced work by a frame's budget); the peak
    /// frequency the search found, for the app to place.
    pub fn poll(&mut self, ctx: &egui::Context) -> Option<f64> {
        if let Some(rows) = self.table.poll(ctx) {
            self.table_rows = Some(rows);
        }
        if let Some(r) = self.tune.poll(ctx) {
            self.tune_state = match r {
                Ok(b) => TuneState::Done(b),
                Err(e) => TuneState::Failed(e),
            };
        }
        if let Some(r) = self.cs.poll(ctx) {
            self.cs_status = Some(match r {
                Ok((d, msg)) => {
                    self.cs_ready = Some(d);
                    Ok(msg)
                }
                Err(e) => Err(e),
            });
        }
        match self.peak.poll(ctx) {
            Some(Ok(f)) => return Some(f),
            Some(Err(e)) => self.tune_state = TuneState::Failed(e),
            None => {}
        }
        None
    }
}
