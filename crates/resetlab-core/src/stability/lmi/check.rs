//! The independent check of a certificate: recomputed from the matrices by LU solves on a
//! denser sweep, and the reset condition judged relative to the size of its terms.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::hermitian::{min_eig, worse};
use super::HBetaCertificate;
use crate::closed_loop::ClosedLoop;
use crate::{Error, Result};

/// How far below 0 the relative [`reset_margin`] may be and still count as 0 (rounding of the
/// products).
pub const RESET_TOLERANCE: f64 = 1e-12;

/// λ_min(P_ρ − A_ρᵀP_ρA_ρ) divided by ‖P_ρ‖ + ‖A_ρᵀP_ρA_ρ‖ (the size its rounding scales with: a
/// reset coupling of 10⁷ makes the products 10¹⁴ times P_ρ), and the eigenvector.
pub(super) fn reset_margin(p: &DMatrix<f64>, a_rho: &DMatrix<f64>) -> (f64, DVector<f64>) {
    let apa = a_rho.transpose() * p * a_rho;
    let size = (p.norm() + apa.norm()).max(1e-300);
    let (lam, v) = min_eig(p - apa);
    (lam / size, v)
}

/// The certificate's worst margin on the sweep `ws` (recomputed from the matrices, not from the
/// search's samples; NaN if any value is not finite), the reset condition's relative smallest
/// eigenvalue ([`reset_margin`]) and P_ρ's smallest eigenvalue.
pub fn check(
    cl: &ClosedLoop,
    reset: &[usize],
    a_rho: &DMatrix<f64>,
    ws: &[f64],
    cert: &HBetaCertificate,
) -> Result<(f64, f64, f64)> {
    let n_r = reset.len();
    let p = DMatrix::from_fn(n_r, n_r, |i, j| cert.p_rho[i][j]);
    let c0_beta = DVector::from_column_slice(&cert.beta);
    let n = cl.a.nrows();
    let b0 = DMatrix::from_fn(n, n_r, |i, k| f64::from(i == reset[k]));
    // C₀ = β C_y + P_ρ E_r as one n_r × n matrix.
    let mut c0 = &c0_beta * &cl.reset_surface();
    for (i, &r) in reset.iter().enumerate() {
        for j in 0..n_r {
            c0[(j, r)] += p[(j, i)];
        }
    }
    let c0c = c0.map(|x| Complex64::new(x, 0.0));
    let ac = cl.a.map(|x| Complex64::new(x, 0.0));
    let b0c = b0.map(|x| Complex64::new(x, 0.0));
    let mut worst = f64::INFINITY;
    for &w in ws {
        let mut m = -ac.clone();
        for i in 0..n {
            m[(i, i)] += Complex64::new(0.0, w);
        }
        let x = m.lu().solve(&b0c).ok_or_else(|| {
            Error::Infeasible("the base-linear closed loop has a pole on the imaginary axis".into())
        })?;
        let h = &c0c * x;
        let he = &h + h.adjoint();
        let norm = he.norm().max(1e-300);
        worst = worse(worst, min_eig(he).0 / norm);
    }
    let lim = &c0 * &cl.a * &b0;
    let lim = -(&lim + lim.transpose());
    let norm = lim.norm().max(1e-300);
    worst = worse(worst, min_eig(lim).0 / norm);
    Ok((worst, reset_margin(&p, a_rho).0, min_eig(p).0))
}
