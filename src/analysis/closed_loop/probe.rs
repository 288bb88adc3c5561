//! The reset-instant probe of the reliability plot: at one frequency, the exact steady state of
//! the loop and of the same loop with its gain 1 % higher, and where each resets within a period
//! — beside where the prediction puts the resets. Where σ_t is large the resets sit where the
//! trigger is nearly flat and move under the small perturbation; where σ_t ≈ 0 they do not.

use std::f64::consts::PI;
use std::sync::Arc;

use resetlab_core::design::BuiltDesign;
use resetlab_core::hosisf::{SimulatedOptions, SimulatedSweep};
use resetlab_core::sim::{Budget, ResetLaw, SimJob, SimOptions};
use resetlab_core::units::hz_to_rad_s;

use crate::jobs::{Step, Work};

/// The perturbation: the loop gain times this.
pub const PERTURBATION: f64 = 1.01;
/// Flow steps per piece.
const STEPS_PER_PIECE: u64 = 2000;

/// Reset instants within one period of the steady state (ms after a zero of r = sin ωt, ascending).
pub type Instants = Result<Vec<f64>, String>;

#[derive(Clone, Debug)]
pub struct ProbeResult {
    pub f_hz: f64,
    pub law: String,
    /// The nominal loop's and the perturbed loop's simulated resets.
    pub nominal_ms: Instants,
    pub perturbed_ms: Instants,
}

impl ProbeResult {
    /// The largest distance (ms) from a perturbed reset to the nearest nominal one, when both ran.
    pub fn moved_ms(&self) -> Option<f64> {
        let (Ok(a), Ok(b)) = (&self.nominal_ms, &self.perturbed_ms) else {
            return None;
        };
        let period = 1e3 / self.f_hz;
        let near = |t: f64| {
            a.iter()
                .map(|&s| {
                    let d = (t - s).rem_euclid(period);
                    d.min(period - d)
                })
                .fold(f64::INFINITY, f64::min)
        };
        b.iter().map(|&t| near(t)).reduce(f64::max)
    }
}

pub struct ProbeWork {
    runs: Vec<Arc<BuiltDesign>>,
    law: ResetLaw,
    f_hz: f64,
    done: Vec<Instants>,
    job: Option<(SimJob, SimOptions)>,
}

impl ProbeWork {
    /// The probe at `f_hz` under `law`; the perturbed loop is built here (an error is its result).
    pub fn new(built: Arc<BuiltDesign>, law: ResetLaw, f_hz: f64) -> Self {
        let mut runs = vec![built.clone()];
        let mut done = Vec::new();
        match built.with_loop_gain(PERTURBATION) {
            Ok(p) => runs.push(Arc::new(p)),
            Err(e) => done.push(Err(e.to_string())),
        }
        Self {
            runs,
            law,
            f_hz,
            done,
            job: None,
        }
    }

    fn piece(&mut self) {
        let w = hz_to_rad_s(self.f_hz);
        let k = self.done.len();
        let built = self.runs[k.min(self.runs.len() - 1)].clone();
        if self.job.is_none() {
            let started = SimulatedSweep::new(&built, SimulatedOptions::new(self.law, 1))
                .and_then(|s| s.sim_options(w))
                .and_then(|o| SimJob::closed_loop(&built, &o).map(|j| (j, o)));
            match started {
                Ok(j) => self.job = Some(j),
                Err(e) => {
                    self.done.push(Err(e.to_string()));
                    return;
                }
            }
        }
        let Some((job, _)) = self.job.as_mut() else {
            return;
        };
        let advanced = job.advance(Budget::Steps(STEPS_PER_PIECE));
        if advanced.is_err() || job.is_done() {
            if let Some((job, o)) = self.job.take() {
                let run = advanced.and_then(|_| job.finish());
                self.done.push(match run {
                    Ok(r) => match &r.stopped {
                        Some(why) => Err(why.to_string()),
                        None => Ok(last_period_ms(&r.signals.resets_s, o.t_end, w)),
                    },
                    Err(e) => Err(e.to_string()),
                });
            }
        }
    }
}

/// The resets of the last whole period before `t_end`, as ms after the period's start.
fn last_period_ms(resets_s: &[f64], t_end: f64, w: f64) -> Vec<f64> {
    let period = 2.0 * PI / w;
    let start = ((t_end / period).floor() - 1.0) * period;
    resets_s
        .iter()
        .filter(|&&t| t >= start && t < start + period)
        .map(|&t| (t - start) * 1e3)
        .collect()
}

impl Work for ProbeWork {
    type Progress = ();
    type Output = ProbeResult;
    fn step(&mut self) -> Step<(), ProbeResult> {
        if self.done.len() < 2 {
            self.piece();
        }
        if self.done.len() >= 2 {
            let mut d = std::mem::take(&mut self.done).into_iter();
            let nominal_ms = d.next().unwrap_or_else(|| Err("not run".into()));
            let perturbed_ms = d.next().unwrap_or_else(|| Err("not run".into()));
            // A perturbed loop that did not build is the first result: keep the order.
            let (nominal_ms, perturbed_ms) = if self.runs.len() == 1 {
                (perturbed_ms, nominal_ms)
            } else {
                (nominal_ms, perturbed_ms)
            };
            return Step::Done(ProbeResult {
                f_hz: self.f_hz,
                law: self.law.label(),
                nominal_ms,
                perturbed_ms,
            });
        }
        Step::Running(())
    }
}
