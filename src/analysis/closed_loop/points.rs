//! The simulated points of the closed-loop view: the exact steady state at a few frequencies,
//! one after another, each as the core's resumable job in pieces (a background job).

use std::sync::Arc;

use resetlab_core::design::BuiltDesign;
use resetlab_core::hosisf::{SimulatedOptions, SimulatedSweep};
use resetlab_core::sim::{Budget, ResetLaw, SimJob, SimOptions, StopReason};
use resetlab_core::units::{db, hz_to_rad_s, log_space};

use crate::jobs::{Step, Work};

/// Simulated frequencies (Hz): those of the closed-loop figure.
pub const SIMULATED_HZ: (f64, f64, usize) = (0.2, 500.0, 20);
/// Flow steps per piece of a simulated frequency.
const STEPS_PER_PIECE: u64 = 2000;

/// One simulated frequency.
#[derive(Clone, Debug)]
pub struct SimPoint {
    pub f_hz: f64,
    /// max|e| and RMS·√2 per unit amplitude in dB, resets per period (None: the run stopped).
    pub max_db: Option<f64>,
    pub rms_db: Option<f64>,
    pub resets_per_period: Option<f64>,
    pub stopped: Option<StopReason>,
}

/// The exact steady state at [`SIMULATED_HZ`], one frequency after another, each as the core's
/// resumable job in pieces of [`STEPS_PER_PIECE`] flow steps.
pub struct SimPointsWork {
    built: Arc<BuiltDesign>,
    law: ResetLaw,
    f_hz: Vec<f64>,
    done: Vec<SimPoint>,
    job: Option<(SimJob, SimOptions)>,
}

impl SimPointsWork {
    pub fn new(built: Arc<BuiltDesign>, law: ResetLaw) -> Self {
        Self {
            built,
            law,
            f_hz: log_space(SIMULATED_HZ.0, SIMULATED_HZ.1, SIMULATED_HZ.2),
            done: Vec::new(),
            job: None,
        }
    }

    fn piece(&mut self) -> Result<(), String> {
        let f = self.f_hz[self.done.len()];
        let w = hz_to_rad_s(f);
        let sweep = SimulatedSweep::new(&self.built, SimulatedOptions::new(self.law, 1))
            .map_err(|e| e.to_string())?;
        if self.job.is_none() {
            let started = sweep
                .sim_options(w)
                .and_then(|o| SimJob::closed_loop(&self.built, &o).map(|j| (j, o)));
            match started {
                Ok(j) => self.job = Some(j),
                Err(e) => {
                    self.done.push(SimPoint {
                        f_hz: f,
                        max_db: None,
                        rms_db: None,
                        resets_per_period: None,
                        stopped: Some(StopReason::NotSimulated(e)),
                    });
                    return Ok(());
                }
            }
        }
        let Some((job, _)) = self.job.as_mut() else {
            return Ok(());
        };
        let advanced = job.advance(Budget::Steps(STEPS_PER_PIECE));
        if advanced.is_err() || job.is_done() {
            if let Some((job, o)) = self.job.take() {
                let run = advanced.and_then(|_| job.finish());
                let p = sweep.point(w, &o, run);
                self.done.push(point(f, p));
            }
        }
        Ok(())
    }
}

fn point(f_hz: f64, p: resetlab_core::hosisf::SimulatedPoint) -> SimPoint {
    let s = p.steady.as_ref();
    SimPoint {
        f_hz,
        max_db: s.map(|s| db(s.max_abs)),
        rms_db: s.map(|s| db(s.rms * std::f64::consts::SQRT_2)),
        resets_per_period: s.map(|s| s.resets_per_period),
        stopped: p.stopped,
    }
}

impl Work for SimPointsWork {
    type Progress = Vec<SimPoint>;
    type Output = Result<Vec<SimPoint>, String>;
    fn step(&mut self) -> Step<Vec<SimPoint>, Self::Output> {
        if let Err(e) = self.piece() {
            return Step::Done(Err(e));
        }
        if self.done.len() >= self.f_hz.len() {
            return Step::Done(Ok(std::mem::take(&mut self.done)));
        }
        Step::Running(self.done.clone())
    }
}
