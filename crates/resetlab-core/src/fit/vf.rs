//! The steps of vector fitting: the real basis of a pole set, the least-squares problems of the
//! pole relocation and of the residues, and the poles as zeros of σ.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::lti::eigenvalues;

/// |d̃| of the relaxed σ outside [TOL_LOW, TOL_HIGH] (σ is scaled to mean 1 by the relaxation
/// row) makes A − b c̃ᵀ/d̃ ill-conditioned: the step is redone with d̃ fixed at the bound
/// (Gustavsen's rule, with his vectfit3's fallback).
const TOL_LOW: f64 = 1e-8;
const TOL_HIGH: f64 = 1e8;
/// Singular values below this fraction of the largest are dropped in the least squares (after
/// the columns are scaled to unit norm).
const RCOND: f64 = 1e-13;

/// One pole of the model: a real pole, or a complex pair given by its member with Im > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Pole {
    Real(f64),
    Pair(Complex64),
}

impl Pole {
    /// The pole (the member with Im > 0 of a pair) as a complex number.
    pub(super) fn value(self) -> Complex64 {
        match self {
            Self::Real(a) => Complex64::new(a, 0.0),
            Self::Pair(a) => a,
        }
    }
}

/// The number of real unknowns (= the order) of a pole set.
pub(super) fn order(poles: &[Pole]) -> usize {
    poles
        .iter()
        .map(|p| match p {
            Pole::Real(_) => 1,
            Pole::Pair(_) => 2,
        })
        .sum()
}

/// The real basis at s into `out`: 1/(s − a) for a real pole; 1/(s − a) + 1/(s − ā) and
/// j/(s − a) − j/(s − ā) for a pair, whose real coefficients c′, c″ make the residue c′ + jc″.
pub(super) fn basis(poles: &[Pole], s: Complex64, out: &mut Vec<Complex64>) {
    out.clear();
    let j = Complex64::new(0.0, 1.0);
    for &p in poles {
        match p {
            Pole::Real(a) => out.push(1.0 / (s - a)),
            Pole::Pair(a) => {
                let (u, v) = (1.0 / (s - a), 1.0 / (s - a.conj()));
                out.push(u + v);
                out.push(j * (u - v));
            }
        }
    }
}

/// A least-squares problem min ‖M x − b‖ accumulated row by row into a triangular factor (QR of
/// [R; new rows] per block), so that memory stays O(columns²) however many rows the data has.
pub(super) struct Lsq {
    cols: usize,
    r: DMatrix<f64>,
    qtb: DVector<f64>,
    block: DMatrix<f64>,
    rhs: DVector<f64>,
    filled: usize,
}

impl Lsq {
    pub(super) fn new(cols: usize) -> Self {
        let rows = (4 * cols).max(64);
        Self {
            cols,
            r: DMatrix::zeros(cols, cols),
            qtb: DVector::zeros(cols),
            block: DMatrix::zeros(rows, cols),
            rhs: DVector::zeros(rows),
            filled: 0,
        }
    }

    pub(super) fn push(&mut self, row: &[f64], b: f64) {
        let k = self.filled;
        for (j, &v) in row.iter().enumerate().take(self.cols) {
            self.block[(k, j)] = v;
        }
        self.rhs[k] = b;
        self.filled += 1;
        if self.filled == self.block.nrows() {
            self.flush();
        }
    }

    fn flush(&mut self) {
        let (m, k) = (self.cols, self.filled);
        if k == 0 {
            return;
        }
        let mut stacked = DMatrix::zeros(m + k, m);
        stacked.view_mut((0, 0), (m, m)).copy_from(&self.r);
        stacked
            .view_mut((m, 0), (k, m))
            .copy_from(&self.block.view((0, 0), (k, m)));
        let mut b = DVector::zeros(m + k);
        b.rows_mut(0, m).copy_from(&self.qtb);
        b.rows_mut(m, k).copy_from(&self.rhs.rows(0, k));
        let qr = stacked.qr();
        qr.q_tr_mul(&mut b);
        self.r = qr.unpack_r();
        self.qtb = b.rows(0, m).into_owned();
        self.filled = 0;
    }

    /// The least-squares solution with the columns scaled to unit norm and singular values
    /// below [`RCOND`] of the largest dropped (minimum norm then); `None` if it is not finite.
    pub(super) fn solve(mut self) -> Option<DVector<f64>> {
        self.flush();
        let m = self.cols;
        let scale: Vec<f64> = (0..m)
            .map(|j| {
                let n = self.r.column(j).norm();
                if n > 0.0 && n.is_finite() {
                    1.0 / n
                } else {
                    1.0
                }
            })
            .collect();
        let mut r = self.r;
        for (j, &s) in scale.iter().enumerate() {
            r.column_mut(j).scale_mut(s);
        }
        let svd = nalgebra::linalg::SVD::try_new(r, true, true, f64::EPSILON, 10_000)?;
        let top = svd.singular_values.max();
        let mut y = svd.solve(&self.qtb, top * RCOND).ok()?;
        for (j, &s) in scale.iter().enumerate() {
            y[j] *= s;
        }
        y.iter().all(|v| v.is_finite()).then_some(y)
    }
}

/// Samples of the data: s_k = jω_k, the values f_k and the weights w_k.
pub(super) struct Samples {
    pub s: Vec<Complex64>,
    pub f: Vec<Complex64>,
    pub w: Vec<f64>,
}

/// One pole relocation: σ(s) = Σ c̃ φ(s) + d̃ and (σf)(s) = Σ c φ(s) + d fitted together,
/// w_k[(σf)(s_k) − σ(s_k) f_k] ≈ 0, with Gustavsen's relaxed non-triviality row
/// Re Σ_k σ(s_k) = K in place of d̃ = 1; the new poles are the zeros of σ, eig(A − b c̃ᵀ/d̃),
/// with unstable ones flipped into the left half plane.
pub(super) fn relocate(poles: &[Pole], data: &Samples, proper: bool) -> Result<Vec<Pole>> {
    let sol = sigma(poles, data, proper, None)?;
    let d = sol[sol.len() - 1];
    let (c, d) = if (TOL_LOW..=TOL_HIGH).contains(&d.abs()) {
        (sol, d)
    } else {
        let fixed = d.signum() * d.abs().clamp(TOL_LOW, TOL_HIGH);
        (sigma(poles, data, proper, Some(fixed))?, fixed)
    };
    let n = order(poles);
    let c_sigma = &c.as_slice()[n + usize::from(proper)..][..n];
    zeros_of_sigma(poles, c_sigma, d)
}

/// The unknowns [c, d, c̃, d̃] (d only when `proper`; d̃ only when not `fixed`) of the pole
/// relocation; with d̃ fixed its value is appended.
fn sigma(poles: &[Pole], data: &Samples, proper: bool, fixed: Option<f64>) -> Result<DVector<f64>> {
    let n = order(poles);
    let p = usize::from(proper);
    let cols = 2 * n + p + usize::from(fixed.is_none());
    let mut lsq = Lsq::new(cols);
    let mut phi = Vec::with_capacity(n);
    let (mut row_re, mut row_im) = (vec![0.0; cols], vec![0.0; cols]);
    let mut sum_re = vec![0.0; n];
    let k_count = data.s.len() as f64;
    for ((&s, &f), &w) in data.s.iter().zip(&data.f).zip(&data.w) {
        basis(poles, s, &mut phi);
        for (j, &b) in phi.iter().enumerate() {
            let (x, y) = (w * b, -w * f * b);
            row_re[j] = x.re;
            row_im[j] = x.im;
            row_re[n + p + j] = y.re;
            row_im[n + p + j] = y.im;
            sum_re[j] += b.re;
        }
        if proper {
            row_re[n] = w;
            row_im[n] = 0.0;
        }
        let wf = w * f;
        match fixed {
            None => {
                row_re[cols - 1] = -wf.re;
                row_im[cols - 1] = -wf.im;
                lsq.push(&row_re, 0.0);
                lsq.push(&row_im, 0.0);
            }
            Some(dt) => {
                lsq.push(&row_re, wf.re * dt);
                lsq.push(&row_im, wf.im * dt);
            }
        }
    }
    if fixed.is_none() {
        // Re Σ_k σ(s_k) = K, weighted like the data rows (‖w f‖/K).
        let norm_wf = data
            .f
            .iter()
            .zip(&data.w)
            .map(|(f, w)| (w * f).norm_sqr())
            .sum::<f64>()
            .sqrt();
        let scale = norm_wf / k_count;
        let mut row = vec![0.0; cols];
        for j in 0..n {
            row[n + p + j] = scale * sum_re[j];
        }
        row[cols - 1] = scale * k_count;
        lsq.push(&row, scale * k_count);
    }
    let mut x = lsq.solve().ok_or_else(|| {
        Error::Infeasible(
            "vector fitting: the pole relocation's least squares has no finite solution".into(),
        )
    })?;
    if let Some(dt) = fixed {
        x = x.push(dt);
    }
    Ok(x)
}

/// The zeros of σ(s) = Σ c̃ φ(s) + d̃ as eig(A − b c̃ᵀ/d̃) in the real realisation of the basis
/// (a = [a] and b = 1 for a real pole; [[a′, a″], [−a″, a′]] and b = (2, 0) for a pair), unstable
/// ones flipped (Re → −Re), grouped into real poles and pairs.
fn zeros_of_sigma(poles: &[Pole], c: &[f64], d: f64) -> Result<Vec<Pole>> {
    let n = order(poles);
    let mut a = DMatrix::zeros(n, n);
    let mut b = DVector::zeros(n);
    let mut k = 0;
    for &p in poles {
        match p {
            Pole::Real(x) => {
                a[(k, k)] = x;
                b[k] = 1.0;
                k += 1;
            }
            Pole::Pair(x) => {
                a[(k, k)] = x.re;
                a[(k, k + 1)] = x.im;
                a[(k + 1, k)] = -x.im;
                a[(k + 1, k + 1)] = x.re;
                b[k] = 2.0;
                k += 2;
            }
        }
    }
    let ct = nalgebra::RowDVector::from_row_slice(c);
    let h = a - (&b * ct) / d;
    let z = eigenvalues(&h)?;
    let mut out: Vec<Pole> = Vec::with_capacity(poles.len());
    let (mut upper, mut lower) = (0, 0);
    for lam in z {
        let re = -lam.re.abs();
        if lam.im > 0.0 {
            upper += 1;
            out.push(Pole::Pair(Complex64::new(re, lam.im)));
        } else if lam.im < 0.0 {
            lower += 1;
        } else {
            out.push(Pole::Real(re));
        }
    }
    if upper != lower {
        return Err(Error::Infeasible(
            "vector fitting: the relocated poles are not in conjugate pairs".into(),
        ));
    }
    Ok(out)
}

/// The residues and d of the model Σ c φ(s) + d (d only when `proper`) for fixed poles, by
/// weighted least squares; the real unknowns in basis order, then d.
pub(super) fn residues(poles: &[Pole], data: &Samples, proper: bool) -> Result<DVector<f64>> {
    let n = order(poles);
    let cols = n + usize::from(proper);
    let mut lsq = Lsq::new(cols);
    let mut phi = Vec::with_capacity(n);
    let (mut row_re, mut row_im) = (vec![0.0; cols], vec![0.0; cols]);
    for ((&s, &f), &w) in data.s.iter().zip(&data.f).zip(&data.w) {
        basis(poles, s, &mut phi);
        for (j, &b) in phi.iter().enumerate() {
            row_re[j] = (w * b).re;
            row_im[j] = (w * b).im;
        }
        if proper {
            row_re[n] = w;
            row_im[n] = 0.0;
        }
        lsq.push(&row_re, (w * f).re);
        lsq.push(&row_im, (w * f).im);
    }
    lsq.solve().ok_or_else(|| {
        Error::Infeasible(
            "vector fitting: the residues' least squares has no finite solution".into(),
        )
    })
}
