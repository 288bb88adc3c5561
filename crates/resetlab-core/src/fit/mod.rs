//! A rational model of measured FRF data by vector fitting (Gustavsen & Semlyen 1999, with the
//! relaxed non-triviality condition of Gustavsen 2006): G(s) ≈ Σᵢ rᵢ/(s − pᵢ) + d with N poles
//! (1 … [`FIT_ORDER_MAX`]), the residues and d fitted at the data's own frequencies.
//!
//! # How
//!
//! - **Start**: N/2 complex pairs with imaginary parts log-spaced over the data band and damping
//!   1 % (Re = −Im/100), and one real pole at the band's geometric middle when N is odd.
//! - **Relocation**, repeated: σ(s) = Σ c̃ᵢ/(s − aᵢ) + d̃ and σG are fitted together by linear
//!   least squares, the relaxation row Re Σ_k σ(jω_k) = K standing for d̃ = 1; the zeros of σ,
//!   eig(A − b c̃ᵀ/d̃), are the next poles. Unstable ones are flipped (Re → −Re). Pairs are
//!   handled in real arithmetic (each pair's residue c′ + jc″ by two real unknowns). At most
//!   [`FIT_ITERATIONS_MAX`] relocations; the loop stops when no pole moves by more than 10⁻⁹
//!   relative (exact data converges so in a few), or when three relocations in a row have not
//!   lowered the weighted error by 0.1 % (noisy data fitted with spare poles: they wander while
//!   the error stays at the noise's). The result is the relocation with the smallest weighted
//!   error.
//! - **Residues**: for the final poles, rᵢ and d by linear least squares. Every least squares is
//!   a QR accumulated over blocks of rows (memory independent of the data's length), solved by
//!   an SVD with unit-norm columns.
//! - **Weights**: 1/|G| by default (the relative error, as dB and degrees measure it), or 1.
//! - **d**: fitted when [`FitOptions::proper`] (a proper model), else 0 (strictly proper, as a
//!   physical plant is: prefer it when the data rolls off).
//!
//! The model is given as a real state space in modal form ([`FitResult::state_space`]: one 2×2
//! block per pair, never a polynomial), and as zeros, poles and gain in Hz ([`FitResult::zpk`]).
//!
//! # What a fit cannot promise
//!
//! - **Outside the data band** the model is whatever its poles make it: nothing was fitted
//!   there. Its DC gain, its roll-off and its relative degree are not measured quantities.
//! - **Delays** have no rational form: a fit approximates e^{−sτ} by extra poles and zeros, and
//!   these zeros lie in the right half plane (a Padé-like all-pass), so a fitted model of a
//!   delayed plant is non-minimum phase, and more so for higher orders.
//! - **Noise** is fitted too when the order is high enough: the error then falls below the
//!   noise, and poles appear that belong to no physical mode (look for pairs with tiny
//!   residues). The error over frequency ([`FitResult::error_db`], [`FitResult::error_deg`]) is
//!   what the fit achieves on the data, not an accuracy of the plant.
//! - **Stability** is forced: a pole the relocation puts in the right half plane is flipped, so
//!   an unstable plant is fitted by a stable model with the same magnitude and a different
//!   phase; the error shows it.

mod model;
#[cfg(test)]
mod tests;
mod vf;

pub use model::Zpk;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{data_error, DataPlace, Error, Num, Param, Result, Work};
use crate::frf::FrfData;
use crate::units::{db, hz_to_rad_s};
use vf::{Pole, Samples};

/// Highest order (number of poles) a fit takes.
pub const FIT_ORDER_MAX: usize = 40;
/// Most pole relocations of one fit.
pub const FIT_ITERATIONS_MAX: usize = 30;
/// Largest (rows × columns²) of a fit's least squares, rows the data's rows and columns
/// 2N + 2: ≈ 0.2 s per relocation at the limit. Beyond it, thin the data or lower the order.
pub const FIT_WORK_MAX: f64 = 2e8;
/// A relocation that moves no pole by more than this (relative) has converged.
const POLE_TOL: f64 = 1e-9;
/// Relocations that lower the weighted error by less than this fraction of the best so far, that
/// many in a row, end the fit (with more poles than the data needs, the spare ones wander from
/// one relocation to the next while the error stays at the noise's).
const STALL_GAIN: f64 = 1e-3;
const STALL_COUNT: usize = 3;

/// How the data rows are weighted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FitWeight {
    /// 1/|G|: the relative error, which dB and degrees measure (the default).
    Relative,
    /// 1: the absolute error, dominated by the largest |G|.
    Uniform,
}

/// What to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FitOptions {
    /// Number of poles N, 1 … [`FIT_ORDER_MAX`].
    pub order: usize,
    /// A direct term d is fitted (a proper model); `false`: d = 0 (strictly proper).
    pub proper: bool,
    pub weight: FitWeight,
}

impl FitOptions {
    /// N poles, a direct term, relative weights.
    pub fn new(order: usize) -> Self {
        Self {
            order,
            proper: true,
            weight: FitWeight::Relative,
        }
    }
}

/// A fitted model G(s) = Σᵢ rᵢ/(s − pᵢ) + d (s in rad/s) and its error on the data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitResult {
    /// The N poles (rad/s): real ones, and pairs as p, p̄ one after the other, by |p|.
    pub poles: Vec<Complex64>,
    /// The residue of each pole (conjugate for the two of a pair).
    pub residues: Vec<Complex64>,
    /// The direct term (0 for a strictly proper fit).
    pub d: f64,
    /// The data's frequencies (Hz), where the errors are given.
    pub freq_hz: Vec<f64>,
    /// 20 log₁₀(|G_fit|/|G_data|) at each frequency (dB).
    pub error_db: Vec<f64>,
    /// ∠(G_fit/G_data), wrapped to (−180°, 180°], at each frequency.
    pub error_deg: Vec<f64>,
    /// The largest |error_db|.
    pub max_error_db: f64,
    /// The largest |error_deg|.
    pub max_error_deg: f64,
    /// The relocations done (≤ [`FIT_ITERATIONS_MAX`]).
    pub iterations: usize,
}

/// A rational model of `data` by vector fitting (the module doc says how, and what it cannot
/// promise). Errors: an order outside 1 … [`FIT_ORDER_MAX`] or above the data's rows − 2, invalid
/// data ([`FrfData::validate`]), |G| = 0 in a row, or more work than [`FIT_WORK_MAX`].
pub fn fit_frf(data: &FrfData, options: &FitOptions) -> Result<FitResult> {
    let n = options.order;
    if !(1..=FIT_ORDER_MAX).contains(&n) {
        return Err(Error::Parameter {
            name: Param::Named("fit order (number of poles)"),
            requirement: "must be an integer in 1 … 40",
            value: n as f64,
        });
    }
    data.validate()?;
    let rows = data.len();
    if rows < n + 2 {
        return Err(data_error(
            &data.name,
            DataPlace::Whole,
            format!(
                "{rows} rows are too few for a fit of order {n} (it needs at least {})",
                n + 2
            ),
        ));
    }
    let work = rows as f64 * ((2 * n + 2) as f64).powi(2);
    if work > FIT_WORK_MAX {
        return Err(Error::Budget {
            what: Work::Named("the fit"),
            value: work,
            unit: "rows × columns²",
            limit: FIT_WORK_MAX,
            hint: "fit every k-th row of the data, or a lower order",
        });
    }
    let samples = samples(data, options.weight)?;
    let w = &data.w_rad_s();
    let mut poles = start_poles(n, w[0], w[rows - 1]);
    let mut best: Option<(f64, Vec<Pole>, nalgebra::DVector<f64>)> = None;
    let (mut iterations, mut stalled) = (0, 0);
    for _ in 0..FIT_ITERATIONS_MAX {
        iterations += 1;
        let next = vf::relocate(&poles, &samples, options.proper)?;
        let coef = vf::residues(&next, &samples, options.proper)?;
        let err = weighted_rms(&next, &coef, &samples, options.proper);
        let best_err = best.as_ref().map_or(f64::INFINITY, |b| b.0);
        stalled = if err < best_err * (1.0 - STALL_GAIN) {
            0
        } else {
            stalled + 1
        };
        if err.is_finite() && err < best_err {
            best = Some((err, next.clone(), coef));
        }
        let moved = largest_move(&poles, &next);
        poles = next;
        if moved < POLE_TOL || stalled == STALL_COUNT {
            break;
        }
    }
    let Some((_, poles, coef)) = best else {
        return Err(Error::NotFinite {
            what: "the fitted model",
            context: format!(" of the FRF data '{}'", data.name),
        });
    };
    Ok(result(data, &poles, &coef, options.proper, iterations))
}

/// s = jω, the values and the weights; |G| = 0 has no relative error and is refused by row.
fn samples(data: &FrfData, weight: FitWeight) -> Result<Samples> {
    let mut out = Samples {
        s: Vec::with_capacity(data.len()),
        f: Vec::with_capacity(data.len()),
        w: Vec::with_capacity(data.len()),
    };
    for k in 0..data.len() {
        let g = data.value(k);
        if g.norm() == 0.0 {
            return Err(data_error(
                &data.name,
                DataPlace::Row { row: k + 1 },
                format!(
                    "|G| = 0 at {} Hz: a fit measures relative errors, which do not exist there",
                    Num(data.freq_hz[k])
                ),
            ));
        }
        out.s
            .push(Complex64::new(0.0, hz_to_rad_s(data.freq_hz[k])));
        out.f.push(g);
        out.w.push(match weight {
            FitWeight::Relative => 1.0 / g.norm(),
            FitWeight::Uniform => 1.0,
        });
    }
    Ok(out)
}

/// N/2 pairs −β/100 ± jβ, β log-spaced over [w_lo, w_hi], and a real pole −√(w_lo w_hi) for odd N.
fn start_poles(n: usize, w_lo: f64, w_hi: f64) -> Vec<Pole> {
    let pairs = n / 2;
    let mut poles: Vec<Pole> = crate::units::log_space(w_lo, w_hi, pairs)
        .into_iter()
        .map(|b| Pole::Pair(Complex64::new(-b / 100.0, b)))
        .collect();
    if n % 2 == 1 {
        poles.push(Pole::Real(-(w_lo * w_hi).sqrt()));
    }
    poles
}

/// The weighted rms error of the model Σ c φ(s) + d (a pole set and its real coefficients).
fn weighted_rms(
    poles: &[Pole],
    coef: &nalgebra::DVector<f64>,
    data: &Samples,
    proper: bool,
) -> f64 {
    let mut phi = Vec::new();
    let n = vf::order(poles);
    let d = if proper { coef[n] } else { 0.0 };
    let mut sum = 0.0;
    for ((&s, &f), &w) in data.s.iter().zip(&data.f).zip(&data.w) {
        vf::basis(poles, s, &mut phi);
        let g = phi
            .iter()
            .zip(coef.iter())
            .map(|(b, c)| b * c)
            .sum::<Complex64>()
            + d;
        sum += (w * (g - f)).norm_sqr();
    }
    (sum / data.s.len() as f64).sqrt()
}

/// The largest distance from a new pole to the nearest old one, relative to the new pole.
fn largest_move(old: &[Pole], new: &[Pole]) -> f64 {
    new.iter()
        .map(|p| {
            let p = p.value();
            let near = old
                .iter()
                .map(|q| (p - q.value()).norm())
                .fold(f64::INFINITY, f64::min);
            near / p.norm().max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max)
}

/// The fit as poles, residues, d and its errors on the data.
fn result(
    data: &FrfData,
    poles: &[Pole],
    coef: &nalgebra::DVector<f64>,
    proper: bool,
    iterations: usize,
) -> FitResult {
    let mut terms: Vec<(Complex64, Complex64)> = Vec::with_capacity(2 * poles.len());
    let mut k = 0;
    for &p in poles {
        match p {
            Pole::Real(a) => {
                terms.push((Complex64::new(a, 0.0), Complex64::new(coef[k], 0.0)));
                k += 1;
            }
            Pole::Pair(a) => {
                let r = Complex64::new(coef[k], coef[k + 1]);
                terms.push((a, r));
                terms.push((a.conj(), r.conj()));
                k += 2;
            }
        }
    }
    // By |p|, the member with Im > 0 of a pair first (a stable sort keeps p before p̄).
    terms.sort_by(|x, y| x.0.norm().total_cmp(&y.0.norm()));
    let d = if proper { coef[k] } else { 0.0 };
    let mut fit = FitResult {
        poles: terms.iter().map(|t| t.0).collect(),
        residues: terms.iter().map(|t| t.1).collect(),
        d,
        freq_hz: data.freq_hz.clone(),
        error_db: Vec::with_capacity(data.len()),
        error_deg: Vec::with_capacity(data.len()),
        max_error_db: 0.0,
        max_error_deg: 0.0,
        iterations,
    };
    for (k, &f) in data.freq_hz.iter().enumerate() {
        let ratio = fit.eval(hz_to_rad_s(f)) / data.value(k);
        fit.error_db.push(db(ratio.norm()));
        fit.error_deg.push(ratio.arg().to_degrees());
    }
    fit.max_error_db = fit.error_db.iter().fold(0.0, |m, e| m.max(e.abs()));
    fit.max_error_deg = fit.error_deg.iter().fold(0.0, |m, e| m.max(e.abs()));
    fit
}
