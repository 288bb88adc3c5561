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
//!
//! **With a shaping filter** C_s in the trigger path (docs/conventions.md, "HOSIDF with a shaping
//! filter") the element still integrates v = sin(ωt) but resets where q = C_s v crosses zero, at
//! ωt = φ + kπ with φ = −∠C_s(jω) ([`shaping_phase`]). Half-wave antisymmetry and x⁺ = A_ρ x⁻
//! give the free part z of the state after a reset, (I + A_ρE) z = (I − A_ρ) ζ(φ), E = e^{Aπ/ω},
//! with ζ(φ) = (ω cos φ I + A sin φ) Λ⁻¹ B = −x_p(φ/ω) the negated unreset response there, and
//! the Fourier integral of C e^{A(t − t₀)} z over the two half periods gives, for odd n,
//!
//! H_n^φ = C (A − jnωI)⁻¹ Θ_n^φ (+ C(jωI − A)⁻¹B + D for n = 1),
//! Θ_n^φ = −(2jω/π) e^{−jnφ} (I + E)(I + A_ρE)⁻¹(I − A_ρ) ζ(φ),
//!
//! and 0 for even n. So H_n^φ = e^{−jnφ} C (jnωI − A)⁻¹ jθ^φ with the real vector
//! θ^φ = (2ω/π)(I + E)(I + A_ρE)⁻¹(I − A_ρ) ζ(φ), which at φ = 0 is Θ_D B above. ζ needs no Λ⁻¹:
//! (jωI − A)⁻¹ = −(A + jωI)Λ⁻¹, so ζ(φ) = −Im[e^{jφ}(jωI − A)⁻¹B], from the resolvent G₁ needs
//! anyway (in modal coordinates Λ is diagonal and ζ is formed directly, see [`Modal`]).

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

/// Per-ω work shared by every harmonic: Θ_D B (θ^φ with a reset phase) and (jωI − A)⁻¹ B.
struct AtFrequency {
    theta_b: DVector<f64>,
    resolvent_b: DVector<Complex64>,
    /// The reset phase φ (resets at ωt = φ + kπ); `None` is the paper's φ = 0, computed as before.
    phi: Option<f64>,
}

/// The per-ω work, for resets at ωt = φ + kπ (`None`: the paper's φ = 0). With ŵ = ω ζ(φ) =
/// −ω Im[e^{jφ}(jωI − A)⁻¹B] (ω²Λ⁻¹B at φ = 0), Θ B = −(2/π)(I + E)Δ_r⁻¹(A_ρ − I) ŵ is θ^φ of the
/// module docs, by the same operations at every φ.
fn at_frequency(elem: &ResetElement, w: f64, phi: Option<f64>) -> Result<AtFrequency> {
    let a = &elem.sys.a;
    let n = a.nrows();
    let jw = Complex64::new(0.0, w);
    // (jωI − A)⁻¹ B, needed by G₁ and by ω²Λ⁻¹B.
    let resolvent_b = resolvent_apply(a, jw, &elem.sys.b).ok_or_else(|| pole_error(w))?;
    let lam_b = match phi {
        // ω²Λ⁻¹B = ω·Im[(A − jωI)⁻¹B] = −ω·Im[(jωI − A)⁻¹B].
        None => DVector::from_fn(n, |i, _| -w * resolvent_b[i].im),
        // Im[(P + jQ)(cos φ + j sin φ)] = P sin φ + Q cos φ.
        Some(phi) => {
            let (sin, cos) = phi.sin_cos();
            DVector::from_fn(n, |i, _| {
                -w * (resolvent_b[i].re * sin + resolvent_b[i].im * cos)
            })
        }
    };
    let e = (a * (PI / w)).exp();
    let id = DMatrix::<f64>::identity(n, n);
    let delta = &id + &e;
    let delta_r = &id + &elem.a_rho * &e;
    let rhs = (&elem.a_rho - &id) * lam_b;
    let y = delta_r
        .lu()
        .solve(&rhs)
        .ok_or_else(|| singular_delta_r(w))?;
    let theta_b = (delta * y) * (-2.0 / PI);
    Ok(AtFrequency {
        theta_b,
        resolvent_b,
        phi,
    })
}

/// The reset phase φ = −∠C_s(jω) of a shaping filter in the trigger path, from its response
/// C_s(jω) at the fundamental: under v = sin ωt the trigger |C_s| sin(ωt − φ) crosses zero at
/// ωt = φ + kπ. An error where C_s(jω) is 0 or not finite (then q has no crossings to speak of).
pub fn shaping_phase(cs_jw: Complex64) -> Result<f64> {
    if !(cs_jw.re.is_finite() && cs_jw.im.is_finite()) || cs_jw.norm() == 0.0 {
        return Err(Error::Infeasible(format!(
            "the shaping filter's response C_s(jω) = {cs_jw} has no phase: the trigger has no zero crossings to reset on"
        )));
    }
    Ok(-cs_jw.arg())
}

/// Θ_D(ω) B, the real vector every harmonic is built from.
pub fn theta_d_b(elem: &ResetElement, w: f64) -> Result<DVector<f64>> {
    crate::error::frequency("ω", w)?;
    Ok(at_frequency(elem, w, None)?.theta_b)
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
    let at = at_frequency(elem, w, None)?;
    ns.iter().map(|&n| harmonic_from(elem, w, n, &at)).collect()
}

/// G_n from the per-ω work; with a reset phase φ the reset's part turns by e^{−jnφ}.
fn harmonic_from(elem: &ResetElement, w: f64, n: usize, at: &AtFrequency) -> Result<Complex64> {
    let sys = &elem.sys;
    let j = Complex64::new(0.0, 1.0);
    let turn = |g: Complex64| match at.phi {
        Some(phi) => g * Complex64::from_polar(1.0, -(n as f64) * phi),
        None => g,
    };
    if n == 1 {
        // C (jωI − A)⁻¹ (B + jΘB) + D, with (jωI − A)⁻¹B already known.
        let x_theta = resolvent_apply(&sys.a, Complex64::new(0.0, w), &at.theta_b)
            .ok_or_else(|| pole_error(w))?;
        let g = dot_real_row(&sys.c, &at.resolvent_b) + turn(j * dot_real_row(&sys.c, &x_theta));
        return finite_harmonic(g + sys.d, 1, w);
    }
    if n.is_multiple_of(2) {
        return Ok(Complex64::new(0.0, 0.0));
    }
    let v = DVector::from_fn(at.theta_b.len(), |i, _| j * at.theta_b[i]);
    let x = resolvent_apply_c(&sys.a, Complex64::new(0.0, n as f64 * w), &v)
        .ok_or_else(|| pole_error(n as f64 * w))?;
    finite_harmonic(turn(dot_real_row(&sys.c, &x)), n, w)
}

/// H_n^φ(ω) for the listed harmonics at one frequency ω (rad/s) when the element resets at
/// ωt = φ + kπ under v = sin ωt: a shaping filter C_s in the trigger path with φ = −∠C_s(jω)
/// ([`shaping_phase`]; module docs). φ = 0 is [`harmonics_at`] bit for bit (the same operations;
/// `phase_zero_is_the_unshaped_hosidf`).
pub fn harmonics_at_shaped(
    elem: &ResetElement,
    w: f64,
    phi: f64,
    ns: &[usize],
) -> Result<Vec<Complex64>> {
    crate::error::frequency("ω", w)?;
    crate::error::finite("reset phase φ", phi)?;
    check_orders(ns)?;
    let at = at_frequency(elem, w, Some(phi))?;
    ns.iter().map(|&n| harmonic_from(elem, w, n, &at)).collect()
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
    sweep(elem, freqs, ns, None::<fn(f64) -> f64>)
}

/// The shaped HOSIDF H_n^φ over a grid of frequencies (rad/s), the reset phase at each given by
/// `phi_of_w(ω)`: for a shaping filter C_s in the trigger path, `|w| shaping_phase(cs(w))` with
/// any evaluator of C_s(jω), e.g. `|w| -cs.freq_response(w).arg()` for a state space. A phase is
/// used as given (the formula is π-periodic in φ, so any branch serves); a non-finite one is an
/// error. The same modal fast path as [`hosidf`].
pub fn hosidf_shaped(
    elem: &ResetElement,
    freqs: &[f64],
    phi_of_w: impl Fn(f64) -> f64,
    ns: &[usize],
) -> Result<HosidfResponse> {
    sweep(elem, freqs, ns, Some(phi_of_w))
}

fn sweep(
    elem: &ResetElement,
    freqs: &[f64],
    ns: &[usize],
    phi_of_w: Option<impl Fn(f64) -> f64>,
) -> Result<HosidfResponse> {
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
        let phi = match &phi_of_w {
            Some(f) => Some(crate::error::finite("reset phase φ", f(w))?),
            None => None,
        };
        match (&modal, phi) {
            (Some(m), None) => m.harmonics(w, ns, &mut buf)?,
            (Some(m), Some(phi)) => m.harmonics_shaped(w, phi, ns, &mut buf)?,
            (None, _) => {
                let at = at_frequency(elem, w, phi)?;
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
mod shaped_tests;
#[cfg(test)]
mod tests;
