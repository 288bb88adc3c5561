//! Eigenvectors of a real matrix from its real Schur form, O(n³) for all of them.
//!
//! A = D Q T Qᵀ D⁻¹ with D the balancing (as for [`super::eigenvalues`]) and T quasi upper
//! triangular: an eigenvector of T for the eigenvalue of a diagonal block is found by back
//! substitution through the blocks above it (what LAPACK's `trevc` does), and D Q maps it to A's.
//! Inverse iteration would cost one LU per eigenvalue, O(n⁴): 11 ms for a 65-state CRONE-64
//! element against ≈ 1 ms.

use nalgebra::DMatrix;
use num_complex::Complex64;

use super::balancing;
use crate::error::{Error, Result};

/// The eigenvalues of `a` (in the order of [`super::eigenvalues`]) and unit eigenvectors as the
/// columns of V, A V ≈ V diag(μ). A real eigenvalue has a real vector; the two of a complex pair
/// are conjugate. Nothing is checked here: for repeated or clustered eigenvalues V is near
/// singular, which the caller tests (cond(V), the residual).
pub fn eigenvectors(a: &DMatrix<f64>) -> Result<(Vec<Complex64>, DMatrix<Complex64>)> {
    let n = a.nrows();
    if n == 0 {
        return Ok((Vec::new(), DMatrix::zeros(0, 0)));
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(Error::NotFinite {
            what: "a system matrix",
            context: " (its eigenvectors cannot be computed)".into(),
        });
    }
    let (ab, d) = balancing(a, n);
    let schur = nalgebra::linalg::Schur::try_new(ab, f64::EPSILON, 10_000)
        .ok_or_else(|| Error::Infeasible("eigenvalue iteration did not converge".into()))?;
    let mu: Vec<Complex64> = schur.complex_eigenvalues().iter().copied().collect();
    let (q, t) = schur.unpack();
    // Diagonal blocks (start, size), as nalgebra delimits them (a zero subdiagonal ends a block).
    let mut blocks = Vec::new();
    let mut m = 0;
    while m < n {
        let size = if m + 1 < n && t[(m + 1, m)] != 0.0 {
            2
        } else {
            1
        };
        blocks.push((m, size));
        m += size;
    }
    // A pivot smaller than this is replaced by it (LAPACK's smin): a clustered pair then gives a
    // large but finite vector, which the caller's checks reject.
    let small = f64::EPSILON * t.amax().max(f64::MIN_POSITIVE);
    let mut v = DMatrix::<Complex64>::zeros(n, n);
    let mut y = vec![Complex64::new(0.0, 0.0); n];
    for (b, &(k, size)) in blocks.iter().enumerate() {
        let lam = mu[k];
        y.iter_mut().for_each(|z| *z = Complex64::new(0.0, 0.0));
        let end = if size == 1 {
            y[k] = Complex64::new(1.0, 0.0);
            k + 1
        } else {
            // (B − λI) z = 0 for the 2×2 block B: z = (t₁₂, λ − t₁₁) (t₁₂ ≠ 0 in a complex pair).
            y[k] = Complex64::new(t[(k, k + 1)], 0.0);
            y[k + 1] = lam - t[(k, k)];
            k + 2
        };
        for &(i, s) in blocks[..b].iter().rev() {
            // r_p = Σ_{j beyond the block} T_pj y_j for the block's rows p.
            let r = |p: usize, y: &[Complex64]| -> Complex64 {
                (i + s..end).map(|j| t[(p, j)] * y[j]).sum()
            };
            if s == 1 {
                y[i] = -r(i, &y) / pivot(t[(i, i)] - lam, small);
            } else {
                // The 2×2 system (T_blk − λI) w = −r by Cramer's rule.
                let (a11, a12) = (t[(i, i)] - lam, Complex64::new(t[(i, i + 1)], 0.0));
                let (a21, a22) = (Complex64::new(t[(i + 1, i)], 0.0), t[(i + 1, i + 1)] - lam);
                let (r1, r2) = (-r(i, &y), -r(i + 1, &y));
                let det = pivot(a11 * a22 - a12 * a21, small * small);
                y[i] = (r1 * a22 - a12 * r2) / det;
                y[i + 1] = (a11 * r2 - a21 * r1) / det;
            }
        }
        // x = D Q y, normalised.
        let mut x: Vec<Complex64> = (0..n)
            .map(|p| d[p] * (0..end).map(|j| q[(p, j)] * y[j]).sum::<Complex64>())
            .collect();
        let norm = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(Error::Infeasible(
                "an eigenvector is not finite (eigenvalues too close)".into(),
            ));
        }
        x.iter_mut().for_each(|z| *z /= norm);
        for (p, z) in x.iter().enumerate() {
            v[(p, k)] = *z;
            if size == 2 {
                v[(p, k + 1)] = z.conj();
            }
        }
    }
    Ok((mu, v))
}

/// `z`, or `small` in its place when |z| is below it.
fn pivot(z: Complex64, small: f64) -> Complex64 {
    if z.norm() < small {
        Complex64::new(small, 0.0)
    } else {
        z
    }
}
