//! Small Hermitian eigenproblems of the H_β search: the smallest eigenvalue and its vector
//! (bounded iterations, NaN on bad data), in closed form for 2 × 2, and vᴴMv.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// The smallest eigenvalue of a Hermitian matrix and a unit eigenvector; NaN (and e₁) if the
/// matrix is not finite or the iteration does not converge (bounded: never a hang on bad data).
pub(super) fn min_eig<T: nalgebra::ComplexField<RealField = f64>>(
    h: DMatrix<T>,
) -> (f64, DVector<T>) {
    let n = h.nrows();
    let fallback = || {
        (
            f64::NAN,
            DVector::from_fn(n, |i, _| T::from_real(f64::from(i == 0))),
        )
    };
    if !h.iter().all(|x| x.clone().is_finite()) {
        return fallback();
    }
    let Some(e) = nalgebra::SymmetricEigen::try_new(h, f64::EPSILON, 1000) else {
        return fallback();
    };
    let (k, lam) = e
        .eigenvalues
        .iter()
        .enumerate()
        .fold((0, f64::INFINITY), |b, (k, &l)| {
            if l < b.1 || l.is_nan() {
                (k, l)
            } else {
                b
            }
        });
    (lam, e.eigenvectors.column(k).into_owned())
}

/// The smaller of two margins, NaN if either is (`f64::min` would drop a NaN).
pub(super) fn worse(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

/// vᴴ M v for M stored by columns.
pub(super) fn quad(m: &[Complex64], v: &[Complex64], n: usize) -> f64 {
    let mut acc = Complex64::new(0.0, 0.0);
    for j in 0..n {
        for i in 0..n {
            acc += v[i].conj() * m[i + j * n] * v[j];
        }
    }
    acc.re
}

/// The smaller eigenvalue of the Hermitian [[a, b̄], [b, c]] (a, c real; b the lower entry) and
/// a unit eigenvector.
pub(super) fn min_eig_2(a: f64, b: Complex64, c: f64) -> (f64, [Complex64; 2]) {
    let half = 0.5 * (a - c);
    let lam = 0.5 * (a + c) - (half * half + b.norm_sqr()).sqrt();
    // (M − λI)v = 0: the larger of the two rows' null vectors, for accuracy.
    let v1 = [b.conj(), Complex64::new(lam - a, 0.0)];
    let v2 = [Complex64::new(lam - c, 0.0), b];
    let n1 = v1[0].norm_sqr() + v1[1].norm_sqr();
    let n2 = v2[0].norm_sqr() + v2[1].norm_sqr();
    let (v, n) = if n1 >= n2 { (v1, n1) } else { (v2, n2) };
    if n > 0.0 {
        let s = 1.0 / n.sqrt();
        (lam, [v[0] * s, v[1] * s])
    } else {
        // A multiple of I: any vector.
        (lam, [Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0)])
    }
}
