//! Higher-order sinusoidal-input describing functions of a reset element (paper, after
//! "HOSIDF has been introduced"; MATH.md):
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
use crate::error::{frequencies, Error, Result};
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
    /// n-th harmonic is G_n(ω)·L(jnω) (MATH.md, "In series").
    pub fn then(&self, tail: &StateSpace) -> HosidfResponse {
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
                            g * tail.freq_response(h.n as f64 * w)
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
    crate::error::positive("ω", w)?;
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
    crate::error::positive("ω", w)?;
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
        return Ok(g + sys.d);
    }
    if n.is_multiple_of(2) {
        return Ok(Complex64::new(0.0, 0.0));
    }
    let v = DVector::from_fn(at.theta_b.len(), |i, _| j * at.theta_b[i]);
    let x = resolvent_apply_c(&sys.a, Complex64::new(0.0, n as f64 * w), &v)
        .ok_or_else(|| pole_error(n as f64 * w))?;
    Ok(dot_real_row(&sys.c, &x))
}

fn pole_error(w: f64) -> Error {
    Error::Infeasible(format!(
        "the base-linear element has a pole on the imaginary axis at ω = {w} rad/s"
    ))
}

fn check_orders(ns: &[usize]) -> Result<()> {
    if ns.is_empty() {
        return Err(Error::Empty("harmonic list"));
    }
    if let Some(&bad) = ns.iter().find(|&&n| n == 0) {
        return Err(Error::Parameter {
            name: "harmonic order",
            requirement: "must be ≥ 1",
            value: bad as f64,
        });
    }
    Ok(())
}

/// The HOSIDF of the element over a grid of frequencies (rad/s).
pub fn hosidf(elem: &ResetElement, freqs: &[f64], ns: &[usize]) -> Result<HosidfResponse> {
    frequencies("frequency list", freqs)?;
    check_orders(ns)?;
    let mut harmonics: Vec<Harmonic> = ns
        .iter()
        .map(|&n| Harmonic {
            n,
            values: Vec::with_capacity(freqs.len()),
        })
        .collect();
    for &w in freqs {
        let at = at_frequency(elem, w)?;
        for h in harmonics.iter_mut() {
            h.values.push(harmonic_from(elem, w, h.n, &at)?);
        }
    }
    Ok(HosidfResponse {
        freq: freqs.to_vec(),
        harmonics,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::crone::Crone;
    use nalgebra::{DVector, RowDVector};

    fn grid() -> Vec<f64> {
        (0..25).map(|k| 0.05 * 10f64.powf(k as f64 / 6.0)).collect()
    }

    #[test]
    fn clegg_describing_function_is_analytic() {
        // G₁ = (1/ω)(4/π − j): |G₁|ω = 1.6190, ∠G₁ = −38.146°; G_n = 4/(nπω).
        let e = ResetElement::clegg();
        for w in grid() {
            let g = harmonics_at(&e, w, &[1, 2, 3, 5, 7, 9]).unwrap();
            let g1 = Complex64::new(4.0 / PI, -1.0) / w;
            assert!((g[0] - g1).norm() <= 1e-9 * g1.norm());
            assert!((g[0].norm() * w - 1.6190).abs() < 5e-5);
            assert!((g[0].arg().to_degrees() + 38.146).abs() < 5e-4);
            assert_eq!(g[1], Complex64::new(0.0, 0.0));
            for (k, n) in [3usize, 5, 7, 9].iter().enumerate() {
                let expect = 4.0 / (*n as f64 * PI * w);
                assert!((g[k + 2] - expect).norm() <= 1e-9 * expect, "n={n} w={w}");
            }
        }
    }

    #[test]
    fn identity_reset_reduces_to_base_linear() {
        let crone = Crone::new(-0.4, 2.0 * PI * 2.5, None, None).unwrap();
        let mut elems = vec![
            ResetElement::fore(30.0, 1.0).unwrap(),
            ResetElement::sore(30.0, 0.5, 1.0).unwrap(),
            ResetElement::sosre(12.0, 1.0, 1.0).unwrap(),
            ResetElement::fosre(2.0 * PI * 2.0, 1.0, 1.0, crone).unwrap(),
        ];
        elems.push(
            ResetElement::general(
                DMatrix::from_row_slice(2, 2, &[-3.0, 1.0, -2.0, -0.5]),
                DVector::from_column_slice(&[1.0, 2.0]),
                RowDVector::from_row_slice(&[0.5, -1.0]),
                0.3,
                DMatrix::identity(2, 2),
            )
            .unwrap(),
        );
        for e in &elems {
            for w in grid() {
                let g = harmonics_at(e, w, &[1, 3, 5, 7]).unwrap();
                let lin = e.sys.freq_response(w);
                assert!(
                    (g[0] - lin).norm() <= 1e-12 * lin.norm(),
                    "{:?} w={w}",
                    e.kind
                );
                for gn in &g[1..] {
                    assert!(gn.norm() <= 1e-12 * lin.norm());
                }
            }
        }
    }

    #[test]
    fn cancellation_free_theta_matches_literal_formula() {
        let elems = [
            ResetElement::fore(3.0, 0.2).unwrap(),
            ResetElement::sore(5.0, 0.7, -0.3).unwrap(),
            ResetElement::sosre(4.0, 1.0, 0.2).unwrap(),
            ResetElement::fosre(
                2.0 * PI * 3.18,
                1.0,
                0.2,
                Crone::new(-0.1, 2.0 * PI * 0.8, Some(2.0 * PI * 80.0), Some(3)).unwrap(),
            )
            .unwrap(),
        ];
        for e in &elems {
            for &w in &[0.7, 3.0, 10.0, 40.0] {
                let lit = theta_d_literal(e, w).unwrap() * &e.sys.b;
                let ours = theta_d_b(e, w).unwrap();
                let err = (&lit - &ours).norm() / ours.norm().max(1e-300);
                assert!(err < 1e-8, "{:?} w={w}: rel err {err}", e.kind);
            }
        }
    }

    #[test]
    fn fore_first_harmonic_matches_known_gfore_df() {
        // Far above ω_r a zero-reset FORE is an integrator ω_r/s: its DF tends to ω_r × Clegg's.
        let wr = 1.0;
        let e = ResetElement::fore(wr, 0.0).unwrap();
        let w = 1e4;
        let g = harmonics_at(&e, w, &[1]).unwrap()[0];
        let clegg = Complex64::new(4.0 / PI, -1.0) / w * wr;
        assert!((g - clegg).norm() < 1e-3 * clegg.norm());
    }

    #[test]
    fn bad_input_is_an_error() {
        let e = ResetElement::clegg();
        assert!(hosidf(&e, &[], &[1]).is_err());
        assert!(hosidf(&e, &[1.0, -2.0], &[1]).is_err());
        assert!(hosidf(&e, &[f64::NAN], &[1]).is_err());
        assert!(hosidf(&e, &[1.0], &[0]).is_err());
        assert!(hosidf(&e, &[1.0], &[]).is_err());
    }
}
