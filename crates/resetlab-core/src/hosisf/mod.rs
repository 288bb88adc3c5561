//! Closed-loop frequency analysis of a reset control loop: the higher-order sinusoidal-input
//! sensitivity functions (HOSISFs) and the pseudo-sensitivity of van Eijk, Kostić and HosseinNia
//! (IEEE Control Systems Letters, 2025), as fixed in docs/conventions.md ("Closed-loop frequency analysis").
//!
//! For r = sin(ωt) and the loop in Lur'e form ([`LureForm`]), with H_n the reset element's HOSIDF
//! (D in H₁) and R_bl its base-linear transfer function:
//!
//! - S₁^y = G_wy/(1 − G_uy H₁), S₁^z = G_wz + G_uz H₁ S₁^y (the DF sensitivity; the paper's loop
//!   gives 1/(1 + L_lin H₁) for both);
//! - n ≥ 3 odd: X_n = H_n S₁^y e^{j(n−1)∠S₁^y} / (1 − G_uy(jnω) R_bl(jnω)),
//!   S_n^y = G_uy(jnω) X_n, S_n^z = G_uz(jnω) X_n. H_n belongs to a zero-phase input; the reset
//!   input's first harmonic has phase ∠S₁^y, which shifts harmonic n by n∠S₁^y; the harmonics
//!   then circulate through the base-linear loop. Even harmonics vanish.
//! - e(t) ≈ Σ_n |S_n^z| sin(nωt + ∠S_n^z), y_R(t) likewise with S_n^y;
//!   pseudo-sensitivity |S_∞(ω)| = max_t |e(t)|; σ₂ = (√(Σ|S_n^z|²) − |S₁^z|)/|S₁^z| in %.
//!
//! The prediction assumes the reset input crosses zero twice per period, where its first harmonic
//! does; the predicted y_R(t) is checked for that (`predicted_crossings_per_period`: 2 is
//! self-consistent, more means the real loop resets more often and the prediction is not to be
//! trusted). L_lin, H_n and R_bl are evaluated at nω directly, so any frequency grid works.
//!
//! `reliability`: σ_t, σ_d of the predicted reset trigger. `shaping`: the Ψ bound of nonlinearity shaping with a complementary pair F, F⁻¹ (where the
//! filter's weight stays below Ψ, the shaped loop's σ₂ stays below a target).

mod lure;
mod periodic;
#[cfg(test)]
mod periodic_tests;
mod reliability;
#[cfg(test)]
mod reliability_tests;
mod shaping;
#[cfg(test)]
mod shaping_tests;
mod signal;
mod simulated;
#[cfg(test)]
mod tests;

pub use lure::{Chain, LoopChains, LureAt, LureForm, Resolvent};
pub use reliability::{
    reliability, trigger_harmonics, trigger_reliability, Sigma, SigmaAbsent, TriggerReliability,
};
pub use shaping::{psi_bound, shaping_bound, shaping_weight, ShapingBound};
pub use signal::PeriodicSignal;
pub use simulated::{
    SimulatedOptions, SimulatedPoint, SimulatedResponse, SimulatedSweep,
    DEFAULT_MAX_RESETS_PER_PERIOD, MAX_SIMULATED_FREQUENCIES, MIN_WINDOW_PERIODS, SETTLE_FACTOR,
    STEP_BUDGET,
};

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::design::BuiltDesign;
use crate::error::{frequencies, Error, Param, Result};
use crate::hosidf::Harmonic;
use periodic::{max_and_crossings, PhaseGrid};

/// Default highest harmonic (docs/cli.md `--max-harmonic`).
pub const DEFAULT_MAX_HARMONIC: usize = 15;
/// Largest accepted highest harmonic (the HOSIDF's limit).
pub const MAX_HARMONIC_LIMIT: usize = crate::hosidf::MAX_ORDER;
/// Most (frequency, harmonic) pairs one sweep computes and stores.
pub const MAX_SWEEP_POINTS: usize = 10_000_000;

/// The closed-loop prediction over a frequency grid (rad/s). Harmonic n of e is
/// |S_n| sin(nωt + ∠S_n) for r = sin(ωt), the convention of the HOSIDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HosisfResponse {
    /// Frequencies ω (rad/s).
    pub freq: Vec<f64>,
    /// The highest harmonic N asked for (harmonics are the odd n ≤ N).
    pub max_harmonic: usize,
    /// S_n^z (r → e) for n = 1, 3, …, N.
    pub hosisf: Vec<Harmonic>,
    /// S_n^y (r → reset input y_R) for the same n.
    pub reset_input: Vec<Harmonic>,
    /// |S₁^z|, the describing-function sensitivity.
    pub df_sensitivity_abs: Vec<f64>,
    /// |S_∞| = max_t |e(t)| of the predicted e per unit amplitude.
    pub pseudo_sensitivity: Vec<f64>,
    /// Predicted RMS of e per unit amplitude, √(Σ|S_n^z|²/2).
    pub predicted_rms: Vec<f64>,
    /// Zero crossings of the predicted y_R(t) per period (2: the prediction is self-consistent).
    pub predicted_crossings_per_period: Vec<usize>,
    /// σ₂ = (√(Σ|S_n^z|²) − |S₁^z|)/|S₁^z| · 100.
    pub sigma2_percent: Vec<f64>,
    /// |1/(1 + L_bl)|: the loop with the element's base-linear system (A_ρ = I).
    pub base_linear_sensitivity_abs: Vec<f64>,
    /// Per frequency, the lowest harmonic left out because nω lies above the last frequency of
    /// the loop's data (measured FRFs are never extrapolated); `None`: every harmonic is in.
    /// Empty when no harmonic was left out at any frequency.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub truncated_from: Vec<Option<usize>>,
}

impl HosisfResponse {
    /// The odd harmonic orders 1, 3, …, ≤ N.
    pub fn orders(&self) -> Vec<usize> {
        odd_orders(self.max_harmonic)
    }

    /// S_n^z over the grid, if computed.
    pub fn harmonic(&self, n: usize) -> Option<&Harmonic> {
        self.hosisf.iter().find(|h| h.n == n)
    }

    /// The predicted e(t) at grid point `k` (None outside the grid).
    pub fn predicted_error(&self, k: usize) -> Option<PeriodicSignal> {
        signal_at(&self.freq, &self.hosisf, k)
    }

    /// The predicted reset input y_R(t) at grid point `k`.
    pub fn predicted_reset_input(&self, k: usize) -> Option<PeriodicSignal> {
        signal_at(&self.freq, &self.reset_input, k)
    }
}

fn signal_at(freq: &[f64], hs: &[Harmonic], k: usize) -> Option<PeriodicSignal> {
    let w = *freq.get(k)?;
    Some(PeriodicSignal {
        w,
        orders: hs.iter().map(|h| h.n).collect(),
        coefficients: hs.iter().map(|h| h.values[k]).collect(),
    })
}

fn odd_orders(max_harmonic: usize) -> Vec<usize> {
    (1..=max_harmonic).step_by(2).collect()
}

fn check_max_harmonic(n: usize) -> Result<()> {
    if (1..=MAX_HARMONIC_LIMIT).contains(&n) {
        Ok(())
    } else {
        Err(Error::Parameter {
            name: Param::MaxHarmonic,
            requirement: "must lie in 1 … 999",
            value: n as f64,
        })
    }
}

/// The prediction at one frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct HosisfPoint {
    pub w: f64,
    /// S_n^z for the odd n ≤ N.
    pub error: PeriodicSignal,
    /// S_n^y for the same n.
    pub reset_input: PeriodicSignal,
    pub df_sensitivity_abs: f64,
    pub pseudo_sensitivity: f64,
    pub predicted_rms: f64,
    pub predicted_crossings_per_period: usize,
    pub sigma2_percent: f64,
    pub base_linear_sensitivity_abs: f64,
    /// The lowest harmonic left out above the data's last frequency (`None`: all are in).
    pub truncated_from: Option<usize>,
}

/// Per-sweep state: orders, the shared phase grid and scratch buffers.
struct Sweep<'a> {
    lure: &'a LureForm,
    orders: Vec<usize>,
    grid: PhaseGrid,
    h: Vec<Complex64>,
    sz: Vec<Complex64>,
    sy: Vec<Complex64>,
    s: Vec<Complex64>,
    g: Vec<LureAt>,
    rbl: Vec<Complex64>,
    /// C_s(jnω) and the predicted trigger q's harmonics C_s S_n^y (unused for C_s = 1).
    cs: Vec<Complex64>,
    sq: Vec<Complex64>,
    work: Vec<Complex64>,
    /// The lowest harmonic left out at the last frequency (data end there).
    truncated_from: Option<usize>,
}

fn not_finite(w: f64, why: &str) -> Error {
    Error::NotFinite {
        what: "the closed-loop prediction",
        context: format!(" at {:.6e} Hz: {why}", crate::units::rad_s_to_hz(w)),
    }
}

fn finite_c(z: Complex64) -> bool {
    z.re.is_finite() && z.im.is_finite()
}

impl<'a> Sweep<'a> {
    fn new(lure: &'a LureForm, max_harmonic: usize) -> Result<Self> {
        check_max_harmonic(max_harmonic)?;
        let orders = odd_orders(max_harmonic);
        let k = orders.len();
        Ok(Self {
            lure,
            grid: PhaseGrid::new(&orders),
            orders,
            h: vec![Complex64::ZERO; k],
            sz: vec![Complex64::ZERO; k],
            sy: vec![Complex64::ZERO; k],
            s: vec![Complex64::ZERO; k],
            g: vec![
                LureAt {
                    wz: Complex64::ZERO,
                    uz: Complex64::ZERO,
                    wy: Complex64::ZERO,
                    uy: Complex64::ZERO,
                };
                k
            ],
            rbl: vec![Complex64::ZERO; k],
            cs: vec![Complex64::ZERO; k],
            sq: vec![Complex64::ZERO; k],
            work: Vec::with_capacity(3 * k),
            truncated_from: None,
        })
    }

    /// Fill `sz`, `sy` at ω and return (|S₁|, |S_bl|, |S_∞|, crossings).
    fn at(&mut self, w: f64) -> Result<(f64, f64, f64, usize)> {
        let lure = self.lure;
        // Harmonics above the data's last frequency are left out (never extrapolated).
        let w_max = lure.w_max();
        let kept = self
            .orders
            .iter()
            .take_while(|&&n| n as f64 * w <= w_max)
            .count();
        if kept == 0 || w < lure.w_min() {
            return Err(Error::Infeasible(format!(
                "{:.6e} Hz lies outside the loop's data ({:.6e} … {:.6e} Hz): nothing is extrapolated",
                crate::units::rad_s_to_hz(w),
                crate::units::rad_s_to_hz(lure.w_min()),
                crate::units::rad_s_to_hz(w_max)
            )));
        }
        self.truncated_from = self.orders.get(kept).copied();
        let shaped = !lure.trigger().is_unit();
        if shaped {
            lure.trigger_many(&[Complex64::new(0.0, w)], &mut self.cs[..1]);
        }
        let phi = if shaped { -self.cs[0].arg() } else { 0.0 };
        lure.element_hosidf(w, phi, &self.orders, &mut self.h)?;
        for (s, &n) in self.s.iter_mut().zip(&self.orders) {
            *s = Complex64::new(0.0, n as f64 * w);
        }
        lure.eval_many(&self.s, &mut self.work, &mut self.g);
        lure.base_linear_element_many(&self.s, &mut self.rbl);
        if shaped {
            lure.trigger_many(&self.s, &mut self.cs);
        }
        let g1 = self.g[0];
        if ![g1.wz, g1.uz, g1.wy, g1.uy].iter().all(|&z| finite_c(z)) {
            return Err(not_finite(
                w,
                "the linear part of the loop has a pole at jω",
            ));
        }
        let h1 = self.h[0];
        let den = 1.0 - g1.uy * h1;
        if den.norm() <= 1e-300 {
            return Err(not_finite(
                w,
                "1 − G_uy·H₁ = 0 (the describing-function loop is on its stability boundary)",
            ));
        }
        let s1y = g1.wy / den;
        // S₁^z = G_wz + G_uz H₁ S₁^y = (G_wz + H₁ (G_uz G_wy − G_wz G_uy))/(1 − G_uy H₁): the
        // bracket is exactly 0 when y_R is a filtered e (as in every loop `LureForm` builds), which
        // avoids the cancellation 1 − LH₁/(1 + LH₁) where |S₁| ≪ 1.
        let det = g1.uz * g1.wy - g1.wz * g1.uy;
        let s1z = (g1.wz + h1 * det) / den;
        // Base-linear sensitivity: the same loop with R_bl in place of H₁.
        let rbl = self.rbl[0];
        let s_bl = (g1.wz + rbl * det) / (1.0 - g1.uy * rbl);
        if !(finite_c(s1y) && finite_c(s1z) && finite_c(s_bl)) || s1z == Complex64::ZERO {
            return Err(not_finite(
                w,
                "the first-harmonic or base-linear sensitivity is singular",
            ));
        }
        self.sz[0] = s1z;
        self.sy[0] = s1y;
        // e^{jn∠S₁^y}·|S₁^y| = S₁^y e^{j(n−1)∠S₁^y}.
        let unit = if s1y.norm() > 0.0 {
            s1y / s1y.norm()
        } else {
            Complex64::new(1.0, 0.0)
        };
        let mut phase = unit;
        let mut p = 1;
        for k in 1..self.orders.len() {
            let n = self.orders[k];
            while p < n {
                phase *= unit;
                p += 1;
            }
            let hn = self.h[k];
            if hn == Complex64::ZERO || k >= kept {
                self.sz[k] = Complex64::ZERO;
                self.sy[k] = Complex64::ZERO;
                continue;
            }
            let (g, rbl_n) = (self.g[k], self.rbl[k]);
            let x = hn * s1y.norm() * phase / (1.0 - g.uy * rbl_n);
            self.sz[k] = g.uz * x;
            self.sy[k] = g.uy * x;
            if !(finite_c(self.sz[k]) && finite_c(self.sy[k])) {
                return Err(not_finite(
                    w,
                    &format!("harmonic {n} meets a pole of the base-linear loop at {n}ω"),
                ));
            }
        }
        // Resets follow the trigger q = C_s y_R: its crossings are counted.
        let trigger = if shaped {
            for k in 0..self.orders.len() {
                self.sq[k] = self.cs[k] * self.sy[k];
            }
            &self.sq
        } else {
            &self.sy
        };
        let (s_inf, crossings) = max_and_crossings(&mut self.grid, &self.sz, trigger);
        Ok((s1z.norm(), s_bl.norm(), s_inf, crossings))
    }
}

fn sums(sz: &[Complex64]) -> (f64, f64) {
    let total: f64 = sz.iter().map(|z| z.norm_sqr()).sum();
    let s1 = sz[0].norm();
    ((total / 2.0).sqrt(), (total.sqrt() - s1) / s1 * 100.0)
}

/// The closed-loop prediction over `freqs` (rad/s), harmonics up to `max_harmonic`.
pub fn hosisf(lure: &LureForm, freqs: &[f64], max_harmonic: usize) -> Result<HosisfResponse> {
    frequencies("frequency list", freqs)?;
    check_max_harmonic(max_harmonic)?;
    let points = freqs.len() * odd_orders(max_harmonic).len();
    if points > MAX_SWEEP_POINTS {
        return Err(Error::Budget {
            what: "the closed-loop sweep".into(),
            value: points as f64,
            unit: "frequency-harmonic pairs",
            limit: MAX_SWEEP_POINTS as f64,
            hint: "use fewer frequencies or a lower --max-harmonic",
        });
    }
    let mut out = sweep_in_parts(lure, freqs, max_harmonic)?;
    if out.truncated_from.iter().all(Option::is_none) {
        out.truncated_from.clear();
    }
    Ok(out)
}

/// Below this many frequencies a sweep runs on one thread (a thread's start and a busy
/// machine's scheduling cost more than half of a short sweep).
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_MIN: usize = 4096;

/// The sweep on every core natively (contiguous shares, joined in order: the same numbers as
/// one pass, and the error of the lowest frequency that fails); one pass in the browser.
#[cfg(not(target_arch = "wasm32"))]
#[allow(clippy::disallowed_methods)] // native only: the wasm32 twin below runs one pass
fn sweep_in_parts(lure: &LureForm, freqs: &[f64], max_harmonic: usize) -> Result<HosisfResponse> {
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get().min(8));
    if workers <= 1 || freqs.len() < PARALLEL_MIN {
        return sweep_serial(lure, freqs, max_harmonic);
    }
    let share = freqs.len().div_ceil(workers);
    let parts: Vec<Result<HosisfResponse>> = std::thread::scope(|scope| {
        let handles: Vec<_> = freqs
            .chunks(share)
            .map(|part| scope.spawn(move || sweep_serial(lure, part, max_harmonic)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join().unwrap_or_else(|_| {
                    Err(Error::Infeasible(
                        "a closed-loop sweep thread panicked".into(),
                    ))
                })
            })
            .collect()
    });
    let mut parts = parts.into_iter();
    let mut out = parts
        .next()
        .unwrap_or_else(|| sweep_serial(lure, &[], max_harmonic))?;
    for part in parts {
        out.append(part?);
    }
    Ok(out)
}

#[cfg(target_arch = "wasm32")]
fn sweep_in_parts(lure: &LureForm, freqs: &[f64], max_harmonic: usize) -> Result<HosisfResponse> {
    sweep_serial(lure, freqs, max_harmonic)
}

impl HosisfResponse {
    /// `other`'s frequencies after these (the same harmonics).
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    fn append(&mut self, other: HosisfResponse) {
        self.freq.extend(other.freq);
        for (a, b) in self.hosisf.iter_mut().zip(other.hosisf) {
            a.values.extend(b.values);
        }
        for (a, b) in self.reset_input.iter_mut().zip(other.reset_input) {
            a.values.extend(b.values);
        }
        self.df_sensitivity_abs.extend(other.df_sensitivity_abs);
        self.pseudo_sensitivity.extend(other.pseudo_sensitivity);
        self.predicted_rms.extend(other.predicted_rms);
        self.predicted_crossings_per_period
            .extend(other.predicted_crossings_per_period);
        self.sigma2_percent.extend(other.sigma2_percent);
        self.base_linear_sensitivity_abs
            .extend(other.base_linear_sensitivity_abs);
        self.truncated_from.extend(other.truncated_from);
    }
}

/// The sweep in one pass (`truncated_from` kept per frequency).
fn sweep_serial(lure: &LureForm, freqs: &[f64], max_harmonic: usize) -> Result<HosisfResponse> {
    let mut sweep = Sweep::new(lure, max_harmonic)?;
    let orders = sweep.orders.clone();
    let m = freqs.len();
    let column = |n: usize| Harmonic {
        n,
        values: Vec::with_capacity(m),
    };
    let mut out = HosisfResponse {
        freq: freqs.to_vec(),
        max_harmonic,
        hosisf: orders.iter().map(|&n| column(n)).collect(),
        reset_input: orders.iter().map(|&n| column(n)).collect(),
        df_sensitivity_abs: Vec::with_capacity(m),
        pseudo_sensitivity: Vec::with_capacity(m),
        predicted_rms: Vec::with_capacity(m),
        predicted_crossings_per_period: Vec::with_capacity(m),
        sigma2_percent: Vec::with_capacity(m),
        base_linear_sensitivity_abs: Vec::with_capacity(m),
        truncated_from: Vec::with_capacity(m),
    };
    for &w in freqs {
        let (s1, sbl, sinf, crossings) = sweep.at(w)?;
        let (rms, sigma2) = sums(&sweep.sz);
        for (k, (hz, hy)) in out
            .hosisf
            .iter_mut()
            .zip(out.reset_input.iter_mut())
            .enumerate()
        {
            hz.values.push(sweep.sz[k]);
            hy.values.push(sweep.sy[k]);
        }
        out.df_sensitivity_abs.push(s1);
        out.base_linear_sensitivity_abs.push(sbl);
        out.pseudo_sensitivity.push(sinf);
        out.predicted_rms.push(rms);
        out.predicted_crossings_per_period.push(crossings);
        out.sigma2_percent.push(sigma2);
        out.truncated_from.push(sweep.truncated_from);
    }
    Ok(out)
}

/// The prediction at one frequency ω (rad/s).
pub fn hosisf_at(lure: &LureForm, w: f64, max_harmonic: usize) -> Result<HosisfPoint> {
    crate::error::frequency("ω", w)?;
    let mut sweep = Sweep::new(lure, max_harmonic)?;
    let (s1, sbl, sinf, crossings) = sweep.at(w)?;
    let (rms, sigma2) = sums(&sweep.sz);
    Ok(HosisfPoint {
        w,
        error: PeriodicSignal::new(w, sweep.orders.clone(), sweep.sz.clone())?,
        reset_input: PeriodicSignal::new(w, sweep.orders.clone(), sweep.sy.clone())?,
        df_sensitivity_abs: s1,
        pseudo_sensitivity: sinf,
        predicted_rms: rms,
        predicted_crossings_per_period: crossings,
        sigma2_percent: sigma2,
        base_linear_sensitivity_abs: sbl,
        truncated_from: sweep.truncated_from,
    })
}

impl BuiltDesign {
    /// The closed-loop prediction of the design's loop (Fig. closed-loop) over `freqs` (rad/s).
    pub fn closed_loop_hosisf(&self, freqs: &[f64], max_harmonic: usize) -> Result<HosisfResponse> {
        hosisf(&LureForm::from_design(self)?, freqs, max_harmonic)
    }
}
