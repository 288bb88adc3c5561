//! The Ψ bound of nonlinearity shaping with a complementary pair (docs/conventions.md, "Stability
//! and reliability from data"; the 2026 reset-control toolbox): F in C_pre and F⁻¹ in C_pos leave
//! L₁ unchanged and scale the predicted harmonics of e.
//!
//! For a target σ₂,max (a ratio: 0.15 is 15 %), from the closed-loop prediction of the loop
//! without the pair,
//!
//!   Ψ(ω) = |S₁^z(ω)| √((σ₂,max² + 2σ₂,max) / Σ_{n≥3} |S_n^z(ω)|²)   (∞ where the harmonics vanish),
//!
//! and for the filter F the weight W(ω) = |F(jω)| max_{odd n, 3 ≤ n ≤ N} |F⁻¹(jnω)|. With the pair
//! in the loop the prediction's harmonics are |S_n^z'| = |F(jω)| |F⁻¹(jnω)| |S_n^z| exactly (the
//! element's input is scaled by F(jω), its n-th harmonic passes F⁻¹(jnω), and every loop path is
//! unchanged; `shaping_tests` checks it), so where W(ω) ≤ Ψ(ω)
//!
//!   Σ_{n≥3} |S_n^z'|² ≤ W² Σ_{n≥3} |S_n^z|² ≤ |S₁^z|² (σ₂,max² + 2σ₂,max), i.e. σ₂' ≤ σ₂,max
//!
//! — for the prediction with harmonics up to N, at the frequencies computed (a bound on samples,
//! not between them), and only as far as the prediction is trusted (two crossings per period).

use serde::{Deserialize, Serialize};

use super::{check_max_harmonic, odd_orders, HosisfResponse};
use crate::design::{chain_of, Block};
use crate::error::{frequencies, Error, Param, Result};
use crate::lti::Chain;
use num_complex::Complex64;

/// Ψ and the filter's weight over the prediction's frequencies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapingBound {
    /// Frequencies ω (rad/s), those of the prediction.
    pub freq: Vec<f64>,
    /// The target σ₂,max (a ratio).
    pub sigma2_max: f64,
    /// Ψ(ω) (∞ where the loop's harmonics vanish).
    pub psi: Vec<f64>,
    /// W(ω) = |F(jω)| max_{odd 3 ≤ n ≤ N} |F⁻¹(jnω)|.
    pub weight: Vec<f64>,
    /// W(ω) ≤ Ψ(ω): the shaped loop's predicted σ₂ is at most σ₂,max there.
    pub guaranteed: Vec<bool>,
}

fn check_sigma2_max(sigma2_max: f64) -> Result<()> {
    if sigma2_max.is_finite() && sigma2_max > 0.0 && sigma2_max <= 10.0 {
        Ok(())
    } else {
        Err(Error::Parameter {
            name: Param::Named("σ₂,max (a ratio)"),
            requirement: "must lie in (0, 10]",
            value: sigma2_max,
        })
    }
}

/// Ψ(ω) for the target `sigma2_max` (a ratio) from the prediction `resp` of the loop without the
/// complementary pair: ∞ where Σ_{n≥3} |S_n^z|² = 0 (the harmonics vanish or none is computed).
pub fn psi_bound(resp: &HosisfResponse, sigma2_max: f64) -> Result<Vec<f64>> {
    check_sigma2_max(sigma2_max)?;
    let target = sigma2_max * sigma2_max + 2.0 * sigma2_max;
    let first = resp.harmonic(1).ok_or_else(|| {
        Error::Infeasible("the prediction has no first harmonic: Ψ needs S₁".into())
    })?;
    Ok((0..resp.freq.len())
        .map(|k| {
            let higher: f64 = resp
                .hosisf
                .iter()
                .filter(|h| h.n >= 3)
                .map(|h| h.values[k].norm_sqr())
                .sum();
            if higher > 0.0 {
                first.values[k].norm() * (target / higher).sqrt()
            } else {
                f64::INFINITY
            }
        })
        .collect())
}

/// W(ω) = |F(jω)| max_{odd 3 ≤ n ≤ N} |F⁻¹(jnω)| for the filter `f` at `freqs` (rad/s), N =
/// `max_harmonic` (0 for N < 3: no harmonic to scale; ∞ where F has a zero at some jnω).
pub fn shaping_weight(f: &Chain, freqs: &[f64], max_harmonic: usize) -> Result<Vec<f64>> {
    frequencies("frequency list", freqs)?;
    check_max_harmonic(max_harmonic)?;
    let orders: Vec<usize> = odd_orders(max_harmonic).into_iter().skip(1).collect();
    Ok(freqs
        .iter()
        .map(|&w| {
            let at = |n: usize| f.eval(Complex64::new(0.0, n as f64 * w)).norm();
            let inv = orders.iter().map(|&n| 1.0 / at(n)).fold(0.0, f64::max);
            if orders.is_empty() {
                0.0
            } else {
                at(1) * inv
            }
        })
        .collect())
}

/// Ψ, the weight of the filter block `f` (F; F⁻¹ is its reciprocal) and where W ≤ Ψ, on the
/// prediction `resp` of the loop without the pair, for the target `sigma2_max` (a ratio).
pub fn shaping_bound(resp: &HosisfResponse, f: &Block, sigma2_max: f64) -> Result<ShapingBound> {
    let psi = psi_bound(resp, sigma2_max)?;
    let chain = chain_of(f, "the shaping filter F")?;
    let weight = shaping_weight(&chain, &resp.freq, resp.max_harmonic)?;
    let guaranteed = psi.iter().zip(&weight).map(|(&p, &w)| w <= p).collect();
    Ok(ShapingBound {
        freq: resp.freq.clone(),
        sigma2_max,
        psi,
        weight,
        guaranteed,
    })
}
