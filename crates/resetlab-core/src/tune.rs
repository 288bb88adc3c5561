//! The tuning guideline of Sec. 5 ("Tuning guidelines"), automated:
//!
//! - step 1: choose ω_lb; step 2: λ = −0.1; step 3: β = 1;
//! - step 4: optimise ω_l and ω_rα to minimise |ψ(ω)| below ω_lb subject to ψ(ω_lb) = 0. The
//!   constraint is eliminated with the closed-form inverse ω_rα(ω_lb) of eq:w_lb, leaving a 1-D
//!   search over ω_l ∈ [10⁻³ ω_lb, ω_lb] (cost: RMS of ψ over two decades below ω_lb);
//! - step 5: if ψ(ω_c) is not below −85°, β −= 0.1 and back to step 4;
//! - step 6: when β reaches 0, λ −= 0.1 and back to step 3;
//! - step 7: pick γ ∈ [−1, 1) for the phase margin (bisection on the DF margin, with the α and
//!   k_p rules re-applied at every trial).
//!
//! [`Tuner`] runs the steps one at a time so that a UI can show progress without blocking a frame.

use serde::{Deserialize, Serialize};

use crate::design::{CglpSpec, Design, ElementSpec};
use crate::error::{positive, Error, Result};
use crate::hosidf::harmonics_at;
use crate::psi::w_ra_for_w_lb;
use crate::solve::{self, Bracket, Goal, Split};
use crate::units::{db, hz_to_rad_s, log_point, rad_s_to_hz};

/// ψ(ω_c) must be below this (step 5).
pub const PSI_C_LIMIT_DEG: f64 = -85.0;

/// What the user asks for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneRequest {
    /// ω_lb (Hz): a working frequency, or the peak of the open loop's 3rd harmonic.
    pub w_lb_hz: f64,
    /// Crossover ω_c (Hz).
    pub w_c_hz: f64,
    /// Required DF phase margin (degrees).
    pub pm_deg: f64,
}

/// One line of the trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneStep {
    pub step: String,
    pub lambda: f64,
    pub beta: f64,
    pub w_l_hz: f64,
    pub w_ra_hz: f64,
    pub gamma: Option<f64>,
    /// RMS of ψ (deg) over ω_lb/100 … ω_lb
    pub psi_cost_deg: f64,
    pub psi_c_deg: f64,
    pub phase_margin_deg: Option<f64>,
}

/// The outcome and its metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneReport {
    pub request: TuneRequest,
    pub trace: Vec<TuneStep>,
    pub psi_at_w_lb_rad: f64,
    pub psi_cost_deg: f64,
    pub psi_c_deg: f64,
    pub phase_margin_deg: f64,
    /// max over ω_lb/10 … ω_lb of |L₃|/|L₁| of the open loop (dB): the low-frequency harmonic level.
    pub low_freq_harmonic_db: f64,
    pub kp: f64,
    pub alpha: f64,
}

/// Progress of a [`Tuner`].
#[derive(Debug, Clone, PartialEq)]
pub enum TuneProgress {
    Running { fraction: f64, message: String },
    Done(Box<(Design, TuneReport)>),
    Failed(String),
}

enum Phase {
    Shape,
    Gamma { bracket: Bracket, iter: usize },
    Finished,
}

/// The guideline as a state machine: call [`Tuner::step`] until it is done.
pub struct Tuner {
    base: Design,
    req: TuneRequest,
    lambda: f64,
    beta: f64,
    w_l_hz: f64,
    w_ra_hz: f64,
    phase: Phase,
    trace: Vec<TuneStep>,
    shape_steps: usize,
}

fn psi_exact_deg(lambda: f64, beta: f64, w_ra: f64, w_l: f64, w: f64) -> f64 {
    let den = num_complex::Complex64::new(2.0 * beta * w_ra, w)
        + w_ra * w_ra * crate::crone::fractional(lambda, w_l, w);
    -den.arg().to_degrees()
}

/// RMS of ψ over a log grid ω_lb/100 … ω_lb, for the ω_rα that puts ψ(ω_lb) = 0.
fn psi_cost(lambda: f64, beta: f64, w_l: f64, w_lb: f64) -> Result<(f64, f64)> {
    let w_ra = w_ra_for_w_lb(w_lb, lambda, w_l)?;
    let n = 60;
    let s: f64 = (0..n)
        .map(|k| {
            let w = log_point(w_lb / 100.0, w_lb, k, n);
            psi_exact_deg(lambda, beta, w_ra, w_l, w).powi(2)
        })
        .sum();
    Ok(((s / n as f64).sqrt(), w_ra))
}

impl Tuner {
    /// Start from `base` (its controller and plant are kept; its element becomes a FOSRE CgLp).
    pub fn new(base: Design, req: TuneRequest) -> Result<Self> {
        positive("ω_lb (Hz)", req.w_lb_hz)?;
        positive("ω_c (Hz)", req.w_c_hz)?;
        if !(req.pm_deg.is_finite() && req.pm_deg > 0.0 && req.pm_deg < 90.0) {
            return Err(Error::Parameter {
                name: "phase margin (deg)".into(),
                requirement: "must lie in (0, 90)",
                value: req.pm_deg,
            });
        }
        if req.w_lb_hz >= req.w_c_hz {
            return Err(Error::Infeasible(format!(
                "ω_lb = {} Hz must lie below the crossover ω_c = {} Hz",
                req.w_lb_hz, req.w_c_hz
            )));
        }
        Ok(Self {
            base,
            req,
            lambda: -0.1,
            beta: 1.0,
            w_l_hz: 0.0,
            w_ra_hz: 0.0,
            phase: Phase::Shape,
            trace: Vec::new(),
            shape_steps: 0,
        })
    }

    fn design(&self, gamma: f64) -> Design {
        let mut d = self.base.clone();
        d.name = "tuned".into();
        d.description = format!(
            "FOSRE CgLp tuned for ω_lb = {} Hz, ω_c = {} Hz, PM {}° (Sec. 5 guideline)",
            self.req.w_lb_hz, self.req.w_c_hz, self.req.pm_deg
        );
        d.element = Some(ElementSpec::Fosre {
            w_ra_hz: self.w_ra_hz,
            beta: self.beta,
            gamma,
            lambda: self.lambda,
            w_l_hz: self.w_l_hz,
            w_h_hz: None,
            crone_n: None,
        });
        d.cglp = Some(CglpSpec { alpha: None });
        d.controller.kp = None;
        d.controller.w_c_hz = self.req.w_c_hz;
        d
    }

    /// DF phase margin at γ with the α and k_p rules.
    fn pm(&self, gamma: f64) -> Result<f64> {
        Ok(self.design(gamma).build()?.margins()?.phase_margin_deg)
    }

    /// Steps 4–6 for the current (λ, β): optimise ω_l, then test ψ(ω_c).
    fn shape(&mut self) -> Result<Option<TuneProgress>> {
        let w_lb = hz_to_rad_s(self.req.w_lb_hz);
        // Scan log ω_l over 10⁻³ … 1 × ω_lb, then refine by golden section around the best. The
        // upper bound is part of the problem: with ω_l above ω_lb the fractional action (the lag
        // that takes ψ towards −90° near crossover) is pushed out of band, ψ flattens everywhere
        // and step 5 can never be met, so the unconstrained optimum is useless.
        let cost = |lw: f64| psi_cost(self.lambda, self.beta, 10f64.powf(lw), w_lb).map(|c| c.0);
        let (a0, b0) = ((w_lb * 1e-3).log10(), w_lb.log10());
        let n = 50;
        let grid: Vec<f64> = (0..n)
            .map(|k| a0 + (b0 - a0) * k as f64 / (n - 1) as f64)
            .collect();
        let mut best = (f64::INFINITY, grid[0]);
        for &g in &grid {
            let c = cost(g)?;
            if c < best.0 {
                best = (c, g);
            }
        }
        let step = (b0 - a0) / (n - 1) as f64;
        let (a, b) = ((best.1 - step).max(a0), (best.1 + step).min(b0));
        let m = solve::golden_fresh(cost, a, b, Goal::Min, 0.0, 60)?;
        let w_l = 10f64.powf(0.5 * (m.lo + m.hi));
        let (c, w_ra) = psi_cost(self.lambda, self.beta, w_l, w_lb)?;
        self.w_l_hz = rad_s_to_hz(w_l);
        self.w_ra_hz = rad_s_to_hz(w_ra);
        let psi_c = psi_exact_deg(
            self.lambda,
            self.beta,
            w_ra,
            w_l,
            hz_to_rad_s(self.req.w_c_hz),
        );
        self.trace.push(TuneStep {
            step: format!(
                "optimise ω_l, ω_rα for λ = {:.1}, β = {:.1}",
                self.lambda, self.beta
            ),
            lambda: self.lambda,
            beta: self.beta,
            w_l_hz: self.w_l_hz,
            w_ra_hz: self.w_ra_hz,
            gamma: None,
            psi_cost_deg: c,
            psi_c_deg: psi_c,
            phase_margin_deg: None,
        });
        self.shape_steps += 1;
        if psi_c < PSI_C_LIMIT_DEG {
            let hi_pm = self.pm(1.0 - 1e-9)?;
            let lo_pm = self.pm(-1.0)?;
            if self.req.pm_deg > lo_pm {
                return Ok(Some(TuneProgress::Failed(format!(
                    "phase margin {:.2}° is unreachable: γ = −1 (the most phase lead) gives {lo_pm:.2}°",
                    self.req.pm_deg
                ))));
            }
            if self.req.pm_deg < hi_pm {
                return Ok(Some(TuneProgress::Failed(format!(
                    "phase margin {:.2}° is unreachable: even γ → 1 (no reset) gives {hi_pm:.2}°; lower the base-linear margin",
                    self.req.pm_deg
                ))));
            }
            self.phase = Phase::Gamma {
                bracket: Bracket::new(-1.0, 1.0 - 1e-9, Split::Linear)?,
                iter: 0,
            };
            return Ok(None);
        }
        // Step 5: decrease β; step 6: when β reaches 0, decrease λ and restart at β = 1.
        self.beta = ((self.beta - 0.1) * 10.0).round() / 10.0;
        if self.beta <= 1e-9 {
            self.lambda = ((self.lambda - 0.1) * 10.0).round() / 10.0;
            self.beta = 1.0;
            if self.lambda <= -1.0 + 1e-9 {
                return Ok(Some(TuneProgress::Failed(format!(
                    "λ reached −1 without ψ(ω_c) < {PSI_C_LIMIT_DEG}° at ω_c = {} Hz: choose a higher ω_c or a lower ω_lb",
                    self.req.w_c_hz
                ))));
            }
        }
        Ok(None)
    }

    /// One bisection step of step 7: PM grows as γ decreases (more phase lead).
    fn gamma_step(&mut self, mut bracket: Bracket, iter: usize) -> Result<Option<TuneProgress>> {
        let pm = self.pm(bracket.mid())?;
        bracket.halve(pm > self.req.pm_deg);
        if iter + 1 >= 40 || bracket.narrower_than(1e-10) {
            return self.finish(bracket.mid()).map(Some);
        }
        self.phase = Phase::Gamma {
            bracket,
            iter: iter + 1,
        };
        Ok(None)
    }

    fn finish(&mut self, gamma: f64) -> Result<TuneProgress> {
        let design = self.design(gamma);
        let built = design.build()?;
        let m = built.margins()?;
        let w_lb = hz_to_rad_s(self.req.w_lb_hz);
        let el = built
            .element
            .as_ref()
            .ok_or_else(|| Error::Infeasible("tuned design lost its element".into()))?;
        let psi_lb = crate::psi::psi(el, w_lb, crate::psi::PsiMethod::Exact)?;
        let (cost, _) = psi_cost(self.lambda, self.beta, hz_to_rad_s(self.w_l_hz), w_lb)?;
        let psi_c = psi_exact_deg(
            self.lambda,
            self.beta,
            hz_to_rad_s(self.w_ra_hz),
            hz_to_rad_s(self.w_l_hz),
            hz_to_rad_s(self.req.w_c_hz),
        );
        // Low-frequency harmonic level of the open loop, ω_lb/10 … ω_lb.
        let mut level = f64::NEG_INFINITY;
        for k in 0..40 {
            let w = log_point(w_lb / 10.0, w_lb, k, 40);
            let g = harmonics_at(el, w, &[1, 3])?;
            let r = (g[1] * built.tail_freq_response(3.0 * w)).norm()
                / (g[0] * built.tail_freq_response(w)).norm();
            level = level.max(db(r));
        }
        self.trace.push(TuneStep {
            step: "choose γ for the phase margin".into(),
            lambda: self.lambda,
            beta: self.beta,
            w_l_hz: self.w_l_hz,
            w_ra_hz: self.w_ra_hz,
            gamma: Some(gamma),
            psi_cost_deg: cost,
            psi_c_deg: psi_c,
            phase_margin_deg: Some(m.phase_margin_deg),
        });
        self.phase = Phase::Finished;
        let report = TuneReport {
            request: self.req.clone(),
            trace: self.trace.clone(),
            psi_at_w_lb_rad: psi_lb,
            psi_cost_deg: cost,
            psi_c_deg: psi_c,
            phase_margin_deg: m.phase_margin_deg,
            low_freq_harmonic_db: level,
            kp: m.kp,
            alpha: m.alpha.unwrap_or(f64::NAN),
        };
        Ok(TuneProgress::Done(Box::new((design, report))))
    }

    /// Do one unit of work (an ω_l optimisation or one γ bisection step).
    pub fn step(&mut self) -> TuneProgress {
        let out = match self.phase {
            Phase::Shape => self.shape(),
            Phase::Gamma { bracket, iter } => self.gamma_step(bracket, iter),
            Phase::Finished => Ok(Some(TuneProgress::Failed("the tuner has finished".into()))),
        };
        match out {
            Ok(Some(p)) => {
                if !matches!(p, TuneProgress::Running { .. }) {
                    self.phase = Phase::Finished;
                }
                p
            }
            Ok(None) => {
                let (fraction, message) = match self.phase {
                    Phase::Shape => (
                        0.5 * (self.shape_steps as f64 / 90.0).min(1.0),
                        format!("λ = {:.1}, β = {:.1}: shaping ψ", self.lambda, self.beta),
                    ),
                    Phase::Gamma { iter, .. } => (
                        0.5 + 0.5 * iter as f64 / 40.0,
                        format!("choosing γ (bisection step {iter})"),
                    ),
                    Phase::Finished => (1.0, "done".into()),
                };
                TuneProgress::Running { fraction, message }
            }
            Err(e) => {
                self.phase = Phase::Finished;
                TuneProgress::Failed(e.to_string())
            }
        }
    }

    /// The trace so far.
    pub fn trace(&self) -> &[TuneStep] {
        &self.trace
    }
}

/// The frequency (Hz) of the peak of the open loop's 3rd harmonic |L₃| below ω_c/3 — the paper's
/// other choice of ω_lb (set 2: cancel that peak). Scans 0.01 Hz … ω_c/3, refines by golden section.
pub fn third_harmonic_peak_hz(design: &Design) -> Result<f64> {
    let built = design.build()?;
    let el = built.element.as_ref().ok_or_else(|| {
        Error::Infeasible("a linear design (PID) has no 3rd harmonic to locate".into())
    })?;
    let l3 = |w: f64| -> Result<f64> {
        Ok((harmonics_at(el, w, &[3])?[0] * built.tail_freq_response(3.0 * w)).norm())
    };
    let (lo, hi) = (hz_to_rad_s(0.01).ln(), (built.w_c / 3.0).ln());
    let n = 400;
    let mut best = (f64::NEG_INFINITY, lo);
    for k in 0..n {
        let x = lo + (hi - lo) * k as f64 / (n - 1) as f64;
        let v = l3(x.exp())?;
        if v > best.0 {
            best = (v, x);
        }
    }
    let step = (hi - lo) / (n - 1) as f64;
    let m = solve::golden_fresh(
        |x| l3(x.exp()),
        best.1 - step,
        best.1 + step,
        Goal::Max,
        0.0,
        60,
    )?;
    Ok(rad_s_to_hz((0.5 * (m.lo + m.hi)).exp()))
}

/// Run the whole guideline.
pub fn tune(base: Design, req: TuneRequest) -> Result<(Design, TuneReport)> {
    let mut t = Tuner::new(base, req)?;
    for _ in 0..10_000 {
        match t.step() {
            TuneProgress::Running { .. } => {}
            TuneProgress::Done(b) => return Ok(*b),
            TuneProgress::Failed(msg) => return Err(Error::Infeasible(msg)),
        }
    }
    Err(Error::Infeasible("the tuner did not converge".into()))
}

#[cfg(test)]
mod tests;
