//! The general factors: a transfer function as num/den or as zeros/poles/gain, a state space, and
//! the delay's Padé realisation. Each is bounded in order (docs/conventions.md, "Input limits"): a
//! pasted link or an opened file may carry any list, and a polynomial of order 10⁴ took minutes.
//!
//! Zeros/poles are realised as a cascade of first- and second-order sections, never as one
//! expanded polynomial: roots that span decades give coefficients whose rounding moves them.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{finite, Error, Result};
use crate::lti::StateSpace;

/// Highest order of one general factor (num/den, zeros/poles, a state space).
pub const MAX_FACTOR_ORDER: usize = 40;
/// The delay's Padé order when none is given: [6/6] keeps the phase within 1° up to ωτ ≈ 9.
pub const DEFAULT_PADE_ORDER: usize = 6;
/// Highest Padé order (its coefficients span (τ)^N: beyond 10 the realisation loses digits).
pub const MAX_PADE_ORDER: usize = 10;
/// Longest delay (s).
const MAX_DELAY_S: f64 = 10.0;

const TAU: f64 = std::f64::consts::TAU;

/// A root in Hz: a real number, or [re, im] for a complex one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Root {
    Real(f64),
    Complex([f64; 2]),
}

impl Root {
    /// The root in rad/s.
    pub fn rad_s(self) -> Complex64 {
        match self {
            Root::Real(x) => Complex64::new(TAU * x, 0.0),
            Root::Complex([re, im]) => Complex64::new(TAU * re, TAU * im),
        }
    }
}

/// p(s), coefficients in descending powers.
pub(crate) fn horner(p: &[f64], s: Complex64) -> Complex64 {
    p.iter()
        .fold(Complex64::ZERO, |acc, &c| acc * s + Complex64::new(c, 0.0))
}

pub(super) fn zpk_eval(zeros: &[Root], poles: &[Root], k: f64, s: Complex64) -> Complex64 {
    let num: Complex64 = zeros.iter().map(|z| s - z.rad_s()).product();
    let den: Complex64 = poles.iter().map(|p| s - p.rad_s()).product();
    k * num / den
}

/// C (sI − A)⁻¹ B + D by LU; a malformed matrix gives NaN (its state space is the error).
pub(super) fn ss_eval(a: &[Vec<f64>], b: &[f64], c: &[f64], d: f64, s: Complex64) -> Complex64 {
    match ss_state_space(a, b, c, d) {
        Ok(sys) => sys.eval(s),
        Err(_) => Complex64::new(f64::NAN, f64::NAN),
    }
}

fn order_limit(what: &str, n: usize) -> Result<()> {
    if n > MAX_FACTOR_ORDER {
        return Err(Error::Infeasible(format!(
            "{what} of order {n} is beyond the limit of {MAX_FACTOR_ORDER} per factor (docs/conventions.md, \"Input limits\")"
        )));
    }
    Ok(())
}

pub(super) fn tf_state_space(num: &[f64], den: &[f64]) -> Result<StateSpace> {
    order_limit(
        "a transfer function",
        den.len().max(num.len()).saturating_sub(1),
    )?;
    StateSpace::from_num_den(num, den)
}

pub(super) fn ss_state_space(a: &[Vec<f64>], b: &[f64], c: &[f64], d: f64) -> Result<StateSpace> {
    let n = a.len();
    order_limit("a state-space factor", n)?;
    if a.iter().any(|row| row.len() != n) {
        return Err(Error::Dimension(format!(
            "a state-space factor's A must be {n}×{n} (one row per state)"
        )));
    }
    StateSpace::new(
        DMatrix::from_fn(n, n, |i, j| a[i][j]),
        DVector::from_column_slice(b),
        RowDVector::from_row_slice(c),
        d,
    )
}

/// Real roots and the upper members of conjugate pairs, after checking that every complex root
/// has its conjugate in the list.
fn split_roots(what: &'static str, roots: &[Root]) -> Result<(Vec<f64>, Vec<Complex64>)> {
    let mut real = Vec::new();
    let mut upper = Vec::new();
    let mut lower = Vec::new();
    for r in roots {
        let z = r.rad_s();
        finite(what, z.re)?;
        finite(what, z.im)?;
        match z.im.partial_cmp(&0.0) {
            Some(std::cmp::Ordering::Greater) => upper.push(z),
            Some(std::cmp::Ordering::Less) => lower.push(z.conj()),
            _ => real.push(z.re),
        }
    }
    let key = |z: &Complex64| (z.re, z.im);
    upper.sort_by(|a, b| {
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    lower.sort_by(|a, b| {
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let paired = upper.len() == lower.len()
        && upper
            .iter()
            .zip(&lower)
            .all(|(u, l)| (u - l).norm() <= 1e-9 * u.norm().max(1.0));
    if !paired {
        return Err(Error::Infeasible(format!(
            "every complex {what} needs its conjugate in the list (a real transfer function)"
        )));
    }
    Ok((real, upper))
}

/// Monic polynomials (descending powers) of degree 1 or 2, one per real root or conjugate pair.
fn sections(real: &[f64], pairs: &[Complex64]) -> Vec<Vec<f64>> {
    pairs
        .iter()
        .map(|z| vec![1.0, -2.0 * z.re, z.norm_sqr()])
        .chain(real.iter().map(|&r| vec![1.0, -r]))
        .collect()
}

pub(super) fn zpk_state_space(zeros: &[Root], poles: &[Root], k: f64) -> Result<StateSpace> {
    order_limit("a zeros/poles/gain factor", poles.len().max(zeros.len()))?;
    finite("k", k)?;
    if zeros.len() > poles.len() {
        return Err(Error::Infeasible(format!(
            "improper zeros/poles/gain factor: {} zeros > {} poles",
            zeros.len(),
            poles.len()
        )));
    }
    let (zr, zc) = split_roots("zero", zeros)?;
    let (pr, pc) = split_roots("pole", poles)?;
    let mut nums = sections(&zr, &zc);
    let dens = sections(&pr, &pc);
    // Pair each denominator section with numerator sections of at most its degree: quadratic
    // zeros go with quadratic poles first, then the rest one by one.
    let mut chain = StateSpace::gain(k);
    nums.sort_by_key(|p| std::cmp::Reverse(p.len()));
    let mut numer_for = |deg: usize| -> Vec<f64> {
        if let Some(i) = nums.iter().position(|p| p.len() - 1 == deg) {
            return nums.remove(i);
        }
        if deg == 2 {
            // Two first-order zeros make a quadratic numerator.
            let firsts: Vec<usize> = nums
                .iter()
                .enumerate()
                .filter(|(_, p)| p.len() == 2)
                .map(|(i, _)| i)
                .take(2)
                .collect();
            if firsts.len() == 2 {
                let b = nums.remove(firsts[1]);
                let a = nums.remove(firsts[0]);
                return vec![1.0, a[1] + b[1], a[1] * b[1]];
            }
        }
        if let Some(i) = nums.iter().position(|p| p.len() - 1 < deg) {
            return nums.remove(i);
        }
        vec![1.0]
    };
    let mut blocks = Vec::with_capacity(dens.len());
    for den in &dens {
        let num = numer_for(den.len() - 1);
        blocks.push(StateSpace::from_num_den(&num, den)?);
    }
    for b in &blocks {
        chain = chain.then(b);
    }
    Ok(chain)
}

/// The [N/N] Padé approximation of e^{−sτ}: Σ c_k (−sτ)^k / Σ c_k (sτ)^k,
/// c_k = (2N − k)! N! / ((2N)! k! (N − k)!).
pub(super) fn pade(tau_s: f64, order: usize) -> Result<StateSpace> {
    if !(tau_s.is_finite() && (0.0..=MAX_DELAY_S).contains(&tau_s)) {
        return Err(Error::Parameter {
            name: "τ".into(),
            requirement: "must lie in [0, 10] s",
            value: tau_s,
        });
    }
    if !(1..=MAX_PADE_ORDER).contains(&order) {
        return Err(Error::Parameter {
            name: "Padé order".into(),
            requirement: "must lie in 1 … 10",
            value: order as f64,
        });
    }
    if tau_s == 0.0 {
        return Ok(StateSpace::gain(1.0));
    }
    let n = order;
    // c_k by the recurrence c_{k+1} = c_k (N − k)/((2N − k)(k + 1)), c_0 = 1.
    let mut c = vec![1.0; n + 1];
    for k in 0..n {
        c[k + 1] = c[k] * (n - k) as f64 / (((2 * n - k) * (k + 1)) as f64);
    }
    // Descending powers of s: the coefficient of s^k is c_k (∓τ)^k.
    let num: Vec<f64> = (0..=n)
        .rev()
        .map(|k| c[k] * (-tau_s).powi(k as i32))
        .collect();
    let den: Vec<f64> = (0..=n).rev().map(|k| c[k] * tau_s.powi(k as i32)).collect();
    StateSpace::from_num_den(&num, &den)
}
