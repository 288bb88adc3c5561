//! Stability checks: Lemma 1 for the open-loop element (a unique, globally attracting periodic
//! steady state for every input frequency).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::element::ResetElement;
use crate::lti::eigenvalues;
use crate::Result;

/// Outcome of Lemma 1: sup_{δ>0} ρ(A_ρ e^{Aδ}) < 1, evaluated on a log grid of δ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lemma1Report {
    /// max ρ < 1 on the whole grid.
    pub holds: bool,
    /// The largest spectral radius found on the grid.
    pub max_spectral_radius: f64,
    /// The δ (s) where it was found.
    pub argmax_delta_s: f64,
    /// ρ(A_ρ), the limit for δ → 0: it is 1 whenever some state does not reset, which the Lemma
    /// allows since δ = 0 itself is excluded.
    pub limit_delta_to_zero: f64,
    /// The δ grid (s) that was searched.
    pub delta_range_s: (f64, f64),
}

fn spectral_radius(m: &DMatrix<f64>) -> Result<f64> {
    Ok(eigenvalues(m)?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max))
}

/// Lemma 1 on 800 log-spaced δ from 10⁻³/|λ|max to 10³/|λ|min of A (10⁻⁶ … 10⁶ s for A = 0).
pub fn lemma1(elem: &ResetElement) -> Result<Lemma1Report> {
    let a = &elem.sys.a;
    let mags: Vec<f64> = eigenvalues(a)?
        .iter()
        .map(|z| z.norm())
        .filter(|&m| m > 0.0)
        .collect();
    let (lo, hi) = if mags.is_empty() {
        (1e-6, 1e6)
    } else {
        let max = mags.iter().cloned().fold(0.0, f64::max);
        let min = mags.iter().cloned().fold(f64::INFINITY, f64::min);
        (1e-3 / max, 1e3 / min)
    };
    let steps = 800;
    let mut best = (0.0f64, lo);
    for k in 0..steps {
        let delta = lo * (hi / lo).powf(k as f64 / (steps - 1) as f64);
        let m = &elem.a_rho * (a * delta).exp();
        let rho = spectral_radius(&m)?;
        if rho > best.0 {
            best = (rho, delta);
        }
    }
    Ok(Lemma1Report {
        holds: best.0 < 1.0,
        max_spectral_radius: best.0,
        argmax_delta_s: best.1,
        limit_delta_to_zero: spectral_radius(&elem.a_rho)?,
        delta_range_s: (lo, hi),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DVector, RowDVector};

    #[test]
    fn clegg_and_fore_satisfy_lemma1() {
        let r = lemma1(&ResetElement::clegg()).unwrap();
        assert!(r.holds && r.max_spectral_radius == 0.0);
        // FORE: ρ = |γ| e^{−ω_r δ} ≤ |γ|, the supremum at the smallest δ.
        let r = lemma1(&ResetElement::fore(10.0, 0.5).unwrap()).unwrap();
        assert!(r.holds);
        let expect = 0.5 * (-10.0 * r.delta_range_s.0).exp();
        assert!((r.max_spectral_radius - expect).abs() < 1e-12);
    }

    #[test]
    fn gci_with_gamma_one_fails_and_unstable_reset_fails() {
        // γ = 1 on a pure integrator: ρ = 1 for every δ.
        assert!(!lemma1(&ResetElement::gci(1.0).unwrap()).unwrap().holds);
        // An anti-stable base system with partial reset: ρ grows without bound.
        let e = ResetElement::general(
            DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 1.0, -1.0]),
            DVector::from_column_slice(&[1.0, 0.0]),
            RowDVector::from_row_slice(&[0.0, 1.0]),
            0.0,
            DMatrix::from_diagonal(&DVector::from_column_slice(&[1.0, 0.0])),
        )
        .unwrap();
        let r = lemma1(&e).unwrap();
        assert!(!r.holds && r.max_spectral_radius > 1.0);
    }

    #[test]
    fn sosre_limit_is_one_but_lemma_holds() {
        let r = lemma1(&ResetElement::sosre(12.0, 1.0, 0.2).unwrap()).unwrap();
        assert_eq!(r.limit_delta_to_zero, 1.0);
        assert!(r.holds, "{r:?}");
    }
}
