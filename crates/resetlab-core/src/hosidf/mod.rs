//! Higher-order sinusoidal-input describing functions of a reset element (paper, after
//! "HOSIDF has been introduced"; docs/conventions.md):
//!
//! G₁(ω) = C (jωI − A)⁻¹ (I + jΘ_D) B + D,  G_n(ω) = C (jnωI − A)⁻¹ jΘ_D B (odd n ≥ 3), 0 for even n.
//!
//! Θ_D is evaluated without cancellation: Γ_r − Λ⁻¹ = Δ_r⁻¹ (A_ρ − I) Λ⁻¹, so
//! Θ_D B = −(2/π) Δ Δ_r⁻¹ (A_ρ − I) ω²Λ⁻¹ B, and with Λ = (A − jωI)(A + jωI) and A real,
//! ω²Λ⁻¹ B = ω · Im[(A − jωI)⁻¹ B]  (because (A−jωI)⁻¹ − (A+jωI)⁻¹ = 2jω Λ⁻¹).
//! Λ = ω²I + A² itself is never formed: with CRONE poles near 10⁵ rad/s it is badly conditioned.
//! e^{(π/ω)A} is a true matrix exponential (Padé scaling and squaring).
//!
//! Convention: e = sin(ωt) gives the steady-state output Σ_n |G_n| sin(nωt + ∠G_n).

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::element::ResetElement;
use crate::error::{frequencies, Error, Param, Result};
use crate::lti::{dot_real_row, resolvent_apply, resolvent_apply_c, StateSpace};

/// One harmonic over a frequency grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Harmonic {
    pub n: usize,
    pub values: Vec<Complex64>,
}

/// HOSIDF over a frequency grid (rad/s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HosidfResponse {
    pub freq: Vec<f64>,
    pub harmonics: Vec<Harmonic>,
}

impl HosidfResponse {
    /// The HOSIDF of `element → tail`: the reset element first, the linear rest after it, so the
    /// n-th harmonic is G_n(ω)·L(jnω) (docs/conventions.md, "In series").
    pub fn then(&self, tail: &StateSpace) -> HosidfResponse {
        self.then_response(|w| tail.freq_response(w))
    }

    /// [`then`](Self::then) for a tail given by its frequency response L(jω) (ω in rad/s): a
    /// closed form or a product of small blocks evaluates faster than one chained state space.
    pub fn then_response(&self, tail: impl Fn(f64) -> Complex64) -> HosidfResponse {
        let harmonics = self
            .harmonics
            .iter()
            .map(|h| Harmonic {
                n: h.n,
                values: self
                    .freq
                    .iter()
                    .zip(&h.values)
                    .map(|(&w, &g)| {
                        if g == Complex64::new(0.0, 0.0) {
                            g
                        } else {
                            g * tail(h.n as f64 * w)
                        }
                    })
                    .collect(),
            })
            .collect();
        HosidfResponse {
            freq: self.freq.clone(),
            harmonics,
        }
    }

    /// The harmonic of order n, if computed.
    pub fn harmonic(&self, n: usize) -> Option<&Harmonic> {
        self.harmonics.iter().find(|h| h.n == n)
    }

    /// |G_n|/|G₁| for every computed n (the paper's normalised harmonics, fig:open_loop_norm).
    /// Requires the first harmonic.
    pub fn normalised(&self) -> Result<Vec<(usize, Vec<f64>)>> {
        let first = self.harmonic(1).ok_or_else(|| {
            Error::Infeasible("normalised harmonics need the first harmonic".into())
        })?;
        Ok(self
            .harmonics
            .iter()
            .map(|h| {
                (
                    h.n,
                    h.values
                        .iter()
                        .zip(&first.values)
                        .map(|(g, g1)| g.norm() / g1.norm())
                        .collect(),
                )
            })
            .collect())
    }
}

/// Per-ω work shared by every harmonic: Θ_D B and (jωI − A)⁻¹ B.
struct AtFrequency {
    theta_b: DVector<f64>,
    resolvent_b: DVector<Complex64>,
}

fn at_frequency(elem: &ResetElement, w: f64) -> Result<AtFrequency> {
    let a = &elem.sys.a;
    let n = a.nrows();
    let jw = Complex64::new(0.0, w);
    // (jωI − A)⁻¹ B, needed by G₁ and by ω²Λ⁻¹B.
    let resolvent_b = resolvent_apply(a, jw, &elem.sys.b).ok_or_else(|| {
        Error::Infeasible(format!(
            "the base-linear element has a pole on the imaginary axis at ω = {w} rad/s"
        ))
    })?;
    // ω²Λ⁻¹B = ω·Im[(A − jωI)⁻¹B] = −ω·Im[(jωI − A)⁻¹B].
    let lam_b = DVector::from_fn(n, |i, _| -w * resolvent_b[i].im);
    let e = (a * (PI / w)).exp();
    let id = DMatrix::<f64>::identity(n, n);
    let delta = &id + &e;
    let delta_r = &id + &elem.a_rho * &e;
    let rhs = (&elem.a_rho - &id) * lam_b;
    let y = delta_r.lu().solve(&rhs).ok_or_else(|| {
        Error::Infeasible(format!(
            "Δ_r = I + A_ρ e^(πA/ω) is singular at ω = {w} rad/s: no periodic steady state (Lemma 1)"
        ))
    })?;
    let theta_b = (delta * y) * (-2.0 / PI);
    Ok(AtFrequency {
        theta_b,
        resolvent_b,
    })
}

/// Θ_D(ω) B, the real vector every harmonic is built from.
pub fn theta_d_b(elem: &ResetElement, w: f64) -> Result<DVector<f64>> {
    crate::error::frequency("ω", w)?;
    Ok(at_frequency(elem, w)?.theta_b)
}

/// The paper's literal Θ_D = −(2ω²/π) Δ (Γ_r − Λ⁻¹) with Λ = ω²I + A² inverted: kept to check the
/// cancellation-free form where this one is well conditioned.
pub fn theta_d_literal(elem: &ResetElement, w: f64) -> Result<DMatrix<f64>> {
    let a = &elem.sys.a;
    let n = a.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let lam = &id * (w * w) + a * a;
    let lam_inv = lam
        .try_inverse()
        .ok_or_else(|| Error::Infeasible("Λ is singular".into()))?;
    let e = (a * (PI / w)).exp();
    let delta = &id + &e;
    let delta_r = &id + &elem.a_rho * &e;
    let delta_r_inv = delta_r
        .try_inverse()
        .ok_or_else(|| Error::Infeasible("Δ_r is singular".into()))?;
    let gamma_r = delta_r_inv * &elem.a_rho * &delta * &lam_inv;
    Ok(delta * (gamma_r - lam_inv) * (-2.0 * w * w / PI))
}

/// G_n(ω) for the listed harmonics at one frequency ω (rad/s).
pub fn harmonics_at(elem: &ResetElement, w: f64, ns: &[usize]) -> Result<Vec<Complex64>> {
    crate::error::frequency("ω", w)?;
    check_orders(ns)?;
    let at = at_frequency(elem, w)?;
    ns.iter().map(|&n| harmonic_from(elem, w, n, &at)).collect()
}

fn harmonic_from(elem: &ResetElement, w: f64, n: usize, at: &AtFrequency) -> Result<Complex64> {
    let sys = &elem.sys;
    let j = Complex64::new(0.0, 1.0);
    if n == 1 {
        // C (jωI − A)⁻¹ (B + jΘB) + D, with (jωI − A)⁻¹B already known.
        let x_theta = resolvent_apply(&sys.a, Complex64::new(0.0, w), &at.theta_b)
            .ok_or_else(|| pole_error(w))?;
        let g = dot_real_row(&sys.c, &at.resolvent_b) + j * dot_real_row(&sys.c, &x_theta);
        return finite_harmonic(g + sys.d, 1, w);
    }
    if n.is_multiple_of(2) {
        return Ok(Complex64::new(0.0, 0.0));
    }
    let v = DVector::from_fn(at.theta_b.len(), |i, _| j * at.theta_b[i]);
    let x = resolvent_apply_c(&sys.a, Complex64::new(0.0, n as f64 * w), &v)
        .ok_or_else(|| pole_error(n as f64 * w))?;
    finite_harmonic(dot_real_row(&sys.c, &x), n, w)
}

/// A harmonic that came out NaN or infinite is an error naming where (an unstable base-linear
/// element overflows e^{(π/ω)A} at low frequencies).
fn finite_harmonic(g: Complex64, n: usize, w: f64) -> Result<Complex64> {
    if g.re.is_finite() && g.im.is_finite() {
        Ok(g)
    } else {
        Err(Error::NotFinite {
            what: "the HOSIDF",
            context: format!(
                " at n = {n}, {:.6e} Hz (is the base-linear element unstable?)",
                w / std::f64::consts::TAU
            ),
        })
    }
}

fn singular_delta_r(w: f64) -> Error {
    Error::Infeasible(format!(
        "Δ_r = I + A_ρ e^(πA/ω) is singular at ω = {w} rad/s: no periodic steady state (Lemma 1)"
    ))
}

fn pole_error(w: f64) -> Error {
    Error::Infeasible(format!(
        "the base-linear element has a pole on the imaginary axis at ω = {w} rad/s"
    ))
}

/// Highest harmonic order accepted.
pub const MAX_ORDER: usize = 999;

pub(crate) fn check_orders(ns: &[usize]) -> Result<()> {
    if ns.is_empty() {
        return Err(Error::Empty(Param::HarmonicList));
    }
    if let Some(&bad) = ns.iter().find(|&&n| n == 0 || n > MAX_ORDER) {
        return Err(Error::Parameter {
            name: Param::HarmonicOrder,
            requirement: "must lie in 1 … 999",
            value: bad as f64,
        });
    }
    Ok(())
}

/// The HOSIDF of the element over a grid of frequencies (rad/s).
///
/// The sweep reuses one eigen-decomposition of A per design when A is diagonalisable with a
/// well-conditioned eigenvector matrix (checked, see [`Modal`]): then e^{(π/ω)A} and every
/// resolvent are diagonal and each frequency costs one small complex solve. Otherwise (a defective
/// A such as a SOSRE with β = 1) every frequency uses the direct formulas.
pub fn hosidf(elem: &ResetElement, freqs: &[f64], ns: &[usize]) -> Result<HosidfResponse> {
    frequencies("frequency list", freqs)?;
    check_orders(ns)?;
    let modal = Modal::of(elem);
    let mut harmonics: Vec<Harmonic> = ns
        .iter()
        .map(|&n| Harmonic {
            n,
            values: Vec::with_capacity(freqs.len()),
        })
        .collect();
    let mut buf = vec![Complex64::new(0.0, 0.0); ns.len()];
    for &w in freqs {
        match &modal {
            Some(m) => m.harmonics(w, ns, &mut buf)?,
            None => {
                let at = at_frequency(elem, w)?;
                for (slot, &n) in buf.iter_mut().zip(ns) {
                    *slot = harmonic_from(elem, w, n, &at)?;
                }
            }
        }
        for (h, g) in harmonics.iter_mut().zip(&buf) {
            h.values.push(*g);
        }
    }
    Ok(HosidfResponse {
        freq: freqs.to_vec(),
        harmonics,
    })
}

mod modal;
pub use modal::Modal;

#[cfg(test)]
mod tests;

/// PROVISIONAL (replaced by the shaped HOSIDF branch at merge).
pub fn harmonics_at_shaped(
    _elem: &ResetElement,
    _w: f64,
    _phi: f64,
    _ns: &[usize],
) -> Result<Vec<Complex64>> {
    Err(crate::error::Error::Infeasible(
        "shaped HOSIDF pending".into(),
    ))
}
