//! Single-input single-output LTI systems in state-space form, and the linear blocks of the paper's
//! loop (Fig. closed-loop): lead/lag, PI, tamed derivative, 2nd-order low-pass, plant from num/den
//! or from a transfer function typed as text ([`parse_tf`]).
//!
//! Every block is realised directly as a small state space (never by expanding products of
//! polynomials), so cascades of many first-order sections keep their conditioning.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{finite, frequency, Error, Result};

/// Largest |k_p| a PI section takes.
pub const KP_MAX: f64 = 1e12;

/// ẋ = A x + B u, y = C x + D u (SISO).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    pub c: RowDVector<f64>,
    pub d: f64,
}

/// Highest order of a transfer function given as num/den (a plant, a factor).
pub const MAX_TF_ORDER: usize = 40;

impl StateSpace {
    /// Builds and validates a state space: A square, B and C of matching length, all finite.
    pub fn new(a: DMatrix<f64>, b: DVector<f64>, c: RowDVector<f64>, d: f64) -> Result<Self> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(Error::Dimension(format!(
                "A must be square, got {}×{}",
                a.nrows(),
                a.ncols()
            )));
        }
        if b.len() != n || c.len() != n {
            return Err(Error::Dimension(format!(
                "A is {n}×{n} but B has {} rows and C has {} columns",
                b.len(),
                c.len()
            )));
        }
        if a.iter()
            .chain(b.iter())
            .chain(c.iter())
            .any(|x| !x.is_finite())
        {
            return Err(Error::Infeasible(
                "state-space matrices must contain only finite numbers".into(),
            ));
        }
        finite("D", d)?;
        Ok(Self { a, b, c, d })
    }

    /// A static gain k (no state).
    pub fn gain(k: f64) -> Self {
        Self {
            a: DMatrix::zeros(0, 0),
            b: DVector::zeros(0),
            c: RowDVector::zeros(0),
            d: k,
        }
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Transfer function at a complex frequency s: C (sI − A)⁻¹ B + D.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        let n = self.order();
        let (a, b, c) = (&self.a, &self.b, &self.c);
        // The loop's blocks are of order 1 and 2 and are evaluated at every frequency of every
        // sweep, for every harmonic: closed forms there, no allocation and no LU.
        match n {
            0 => return Complex64::new(self.d, 0.0),
            1 => return c[0] * b[0] / (s - a[(0, 0)]) + self.d,
            2 => {
                let (p, q) = (s - a[(0, 0)], s - a[(1, 1)]);
                let det = p * q - a[(0, 1)] * a[(1, 0)];
                let x0 = q * b[0] + a[(0, 1)] * b[1];
                let x1 = a[(1, 0)] * b[0] + p * b[1];
                return (c[0] * x0 + c[1] * x1) / det + self.d;
            }
            _ => {}
        }
        let x = resolvent_apply(&self.a, s, &self.b);
        match x {
            Some(x) => dot_real_row(&self.c, &x) + self.d,
            None => Complex64::new(f64::INFINITY, 0.0),
        }
    }

    /// Frequency response at ω rad/s.
    pub fn freq_response(&self, w: f64) -> Complex64 {
        self.eval(Complex64::new(0.0, w))
    }

    /// `next ∘ self`: the output of `self` drives `next` (u → self → next → y).
    pub fn then(&self, next: &StateSpace) -> StateSpace {
        let (n1, n2) = (self.order(), next.order());
        let n = n1 + n2;
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, n1), (n2, n2)).copy_from(&next.a);
        // B2 C1 couples the first system's output into the second one's states.
        a.view_mut((n1, 0), (n2, n1))
            .copy_from(&(&next.b * &self.c));
        let mut b = DVector::zeros(n);
        b.rows_mut(0, n1).copy_from(&self.b);
        b.rows_mut(n1, n2).copy_from(&(&next.b * self.d));
        let mut c = RowDVector::zeros(n);
        c.columns_mut(0, n1).copy_from(&(&self.c * next.d));
        c.columns_mut(n1, n2).copy_from(&next.c);
        StateSpace {
            a,
            b,
            c,
            d: next.d * self.d,
        }
    }

    /// Series connection of a chain, first element first.
    pub fn chain(blocks: &[StateSpace]) -> StateSpace {
        blocks
            .iter()
            .fold(StateSpace::gain(1.0), |acc, blk| acc.then(blk))
    }

    /// Parallel connection: y = self(u) + other(u).
    pub fn plus(&self, other: &StateSpace) -> StateSpace {
        let (n1, n2) = (self.order(), other.order());
        let n = n1 + n2;
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, n1), (n2, n2)).copy_from(&other.a);
        let mut b = DVector::zeros(n);
        b.rows_mut(0, n1).copy_from(&self.b);
        b.rows_mut(n1, n2).copy_from(&other.b);
        let mut c = RowDVector::zeros(n);
        c.columns_mut(0, n1).copy_from(&self.c);
        c.columns_mut(n1, n2).copy_from(&other.c);
        StateSpace {
            a,
            b,
            c,
            d: self.d + other.d,
        }
    }

    /// Eigenvalues of A (the poles, for a minimal realisation).
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        eigenvalues(&self.a)
    }

    /// All eigenvalues of A in the open left half plane.
    pub fn is_hurwitz(&self) -> Result<bool> {
        Ok(self.poles()?.iter().all(|p| p.re < 0.0))
    }

    /// Lead/lag (s/ω_z + 1)/(s/ω_p + 1), ω in rad/s. Realised so that the state tracks the input
    /// at DC (b = ω_p), which keeps magnitudes comparable across sections.
    pub fn lead_lag(w_z: f64, w_p: f64) -> Result<StateSpace> {
        frequency("lead/lag zero frequency", w_z)?;
        frequency("lead/lag pole frequency", w_p)?;
        Ok(Self::lead_lag_unchecked(w_z, w_p))
    }

    pub(crate) fn lead_lag_unchecked(w_z: f64, w_p: f64) -> StateSpace {
        let r = w_p / w_z;
        StateSpace {
            a: DMatrix::from_element(1, 1, -w_p),
            b: DVector::from_element(1, w_p),
            c: RowDVector::from_element(1, 1.0 - r),
            d: r,
        }
    }

    /// First-order low-pass 1/(s/ω_p + 1).
    pub fn low_pass1(w_p: f64) -> Result<StateSpace> {
        frequency("low-pass corner", w_p)?;
        Ok(StateSpace {
            a: DMatrix::from_element(1, 1, -w_p),
            b: DVector::from_element(1, w_p),
            c: RowDVector::from_element(1, 1.0),
            d: 0.0,
        })
    }

    /// PI: k_p (1 + ω_i/s); |k_p| ≤ 1e12 keeps every loop gain and state inside f64.
    pub fn pi(kp: f64, w_i: f64) -> Result<StateSpace> {
        finite("k_p", kp)?;
        frequency("ω_i", w_i)?;
        Ok(StateSpace {
            a: DMatrix::zeros(1, 1),
            b: DVector::from_element(1, w_i),
            c: RowDVector::from_element(1, kp),
            d: kp,
        })
    }

    /// Tamed derivative (s/ω_d + 1)/(s/ω_t + 1).
    pub fn tamed_derivative(w_d: f64, w_t: f64) -> Result<StateSpace> {
        frequency("ω_d", w_d)?;
        frequency("ω_t", w_t)?;
        Ok(Self::lead_lag_unchecked(w_d, w_t))
    }

    /// Second-order low-pass 1/((s/ω_f)² + 2s/ω_f + 1) (critically damped, as in the paper's D(s)).
    pub fn low_pass2(w_f: f64) -> Result<StateSpace> {
        frequency("ω_f", w_f)?;
        // States x₁ = y, x₂ = ẏ/ω_f: both O(input) in magnitude.
        Ok(StateSpace {
            a: DMatrix::from_row_slice(2, 2, &[0.0, w_f, -w_f, -2.0 * w_f]),
            b: DVector::from_column_slice(&[0.0, w_f]),
            c: RowDVector::from_row_slice(&[1.0, 0.0]),
            d: 0.0,
        })
    }

    /// A transfer function typed as text (`3.038e4/(s^2 + 0.7413 s + 243.3)`, [`parse_tf`]),
    /// realised as [`StateSpace::from_num_den`] does.
    pub fn from_text(text: &str) -> Result<StateSpace> {
        let (num, den) = parse_tf(text)?;
        Self::from_num_den(&num, &den)
    }

    /// Proper rational transfer function num(s)/den(s), coefficients in descending powers of s.
    /// Realised in observable canonical form after normalising den to be monic.
    pub fn from_num_den(num: &[f64], den: &[f64]) -> Result<StateSpace> {
        let strip = |p: &[f64]| -> Vec<f64> {
            let first = p.iter().position(|&x| x != 0.0).unwrap_or(p.len());
            p[first..].to_vec()
        };
        for &x in num.iter().chain(den.iter()) {
            finite("transfer-function coefficient", x)?;
        }
        let num = strip(num);
        let den = strip(den);
        // A hostile file may carry any length: refuse before forming an n×n matrix.
        let order = den.len().max(num.len()).saturating_sub(1);
        if order > MAX_TF_ORDER {
            return Err(Error::Infeasible(format!(
                "a transfer function of order {order} is beyond the limit of {MAX_TF_ORDER} (docs/conventions.md, \"Input limits\")"
            )));
        }
        if den.is_empty() {
            return Err(Error::Infeasible(
                "the denominator polynomial is zero".into(),
            ));
        }
        if num.len() > den.len() {
            return Err(Error::Infeasible(format!(
                "improper transfer function: numerator degree {} > denominator degree {}",
                num.len() - 1,
                den.len() - 1
            )));
        }
        let n = den.len() - 1;
        let lead = den[0];
        let den: Vec<f64> = den.iter().map(|x| x / lead).collect();
        // Pad the numerator to degree n.
        let mut nump = vec![0.0; n + 1 - num.len()];
        nump.extend(num.iter().map(|x| x / lead));
        let d = nump[0];
        // Observable canonical form: A has −den in its first column and ones on the superdiagonal.
        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        for i in 0..n {
            a[(i, 0)] = -den[i + 1];
            if i + 1 < n {
                a[(i, i + 1)] = 1.0;
            }
            b[i] = nump[i + 1] - den[i + 1] * d;
        }
        let mut c = RowDVector::zeros(n);
        if n > 0 {
            c[0] = 1.0;
        }
        Ok(StateSpace::new(a, b, c, d)?.balanced())
    }
}

/// Eigenvalues of a real square matrix: balanced first (closed loops mix gains of 10⁶ with poles
/// of 10⁻¹, and unbalanced Schur iterations then report spurious right-half-plane poles), then a
/// Schur decomposition, with no panic on non-convergence.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex64>> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(Error::NotFinite {
            what: "a system matrix",
            context: " (its eigenvalues cannot be computed)".into(),
        });
    }
    let schur = nalgebra::linalg::Schur::try_new(balance(a), f64::EPSILON, 10_000)
        .ok_or_else(|| Error::Infeasible("eigenvalue iteration did not converge".into()))?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

/// Diagonal similarity D⁻¹AD with powers of two (Parlett–Reinsch, as LAPACK's gebal without
/// permutation): rows and columns get comparable norms, the eigenvalues are unchanged exactly.
pub fn balance(a: &DMatrix<f64>) -> DMatrix<f64> {
    balancing(a, a.nrows()).0
}

/// Balance the leading `free` indices of a square matrix (the others keep their scale): returns
/// D⁻¹MD and the diagonal of D.
pub fn balancing(a: &DMatrix<f64>, free: usize) -> (DMatrix<f64>, DVector<f64>) {
    const RADIX: f64 = 2.0;
    let n = a.nrows();
    let mut m = a.clone();
    let mut d = DVector::from_element(n, 1.0);
    for _sweep in 0..100 {
        let mut done = true;
        for i in 0..free.min(n) {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += m[(j, i)].abs();
                r += m[(i, j)].abs();
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            while c < r / RADIX {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            while c > r * RADIX {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                d[i] *= f;
                m.row_mut(i).scale_mut(1.0 / f);
                m.column_mut(i).scale_mut(f);
            }
        }
        if done {
            break;
        }
    }
    (m, d)
}

/// e^{Mt} computed on the balanced matrix: e^{Mt} = D e^{D⁻¹MD t} D⁻¹, exact in exact arithmetic,
/// and far more accurate when M mixes entries of 10¹⁴ with entries of 1 (Padé scaling and
/// squaring would square a norm dominated by the large entries).
pub fn expm_balanced(m: &DMatrix<f64>, t: f64) -> DMatrix<f64> {
    let (mb, d) = balancing(m, m.nrows());
    let e = (mb * t).exp();
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| d[i] * e[(i, j)] / d[j])
}

impl StateSpace {
    /// The same system with its states rescaled by powers of two so that [[A, B], [C, 0]] is
    /// balanced (input and output unscaled): same transfer function, better conditioned numerics.
    pub fn balanced(&self) -> StateSpace {
        let n = self.order();
        let mut big = DMatrix::zeros(n + 1, n + 1);
        big.view_mut((0, 0), (n, n)).copy_from(&self.a);
        big.view_mut((0, n), (n, 1)).copy_from(&self.b);
        big.view_mut((n, 0), (1, n)).copy_from(&self.c);
        let (m, _) = balancing(&big, n);
        StateSpace {
            a: m.view((0, 0), (n, n)).into_owned(),
            b: m.view((0, n), (n, 1)).column(0).into_owned(),
            c: m.view((n, 0), (1, n)).row(0).into_owned(),
            d: self.d,
        }
    }
}

/// (sI − A)⁻¹ v for a real A and complex s, by LU with partial pivoting. `None` if singular.
pub(crate) fn resolvent_apply(
    a: &DMatrix<f64>,
    s: Complex64,
    v: &DVector<f64>,
) -> Option<DVector<Complex64>> {
    let n = a.nrows();
    let mut m = DMatrix::<Complex64>::from_fn(n, n, |i, j| Complex64::new(-a[(i, j)], 0.0));
    for i in 0..n {
        m[(i, i)] += s;
    }
    let rhs = DVector::<Complex64>::from_fn(n, |i, _| Complex64::new(v[i], 0.0));
    m.lu().solve(&rhs)
}

/// Same as [`resolvent_apply`] for a complex right-hand side.
pub(crate) fn resolvent_apply_c(
    a: &DMatrix<f64>,
    s: Complex64,
    v: &DVector<Complex64>,
) -> Option<DVector<Complex64>> {
    let n = a.nrows();
    let mut m = DMatrix::<Complex64>::from_fn(n, n, |i, j| Complex64::new(-a[(i, j)], 0.0));
    for i in 0..n {
        m[(i, i)] += s;
    }
    m.lu().solve(v)
}

/// (sI − A)⁻¹ for many s at O(n²) each: A = Q H Qᵀ with H upper Hessenberg, computed once, so
/// that (sI − A)⁻¹v = Q (sI − H)⁻¹ Qᵀv and each Hessenberg solve eliminates one subdiagonal
/// (Laub's frequency-response method). A dense LU per frequency costs O(n³): for the closed loop
/// of a CRONE element of order 64 over thousands of frequencies that is seconds.
pub(crate) struct HessenbergResolvent {
    q: DMatrix<f64>,
    h: DMatrix<f64>,
}

impl HessenbergResolvent {
    pub(crate) fn new(a: &DMatrix<f64>) -> Self {
        let (q, h) = nalgebra::linalg::Hessenberg::new(a.clone()).unpack();
        Self { q, h }
    }

    /// Qᵀ v: the right-hand side in Hessenberg coordinates, once per vector.
    pub(crate) fn project(&self, v: &DVector<f64>) -> DVector<f64> {
        self.q.tr_mul(v)
    }

    /// (sI − A)⁻¹ v from `vh` = Qᵀ v, by Gaussian elimination with partial pivoting between the
    /// two rows a subdiagonal entry touches. `None` if sI − A is singular.
    pub(crate) fn apply(&self, s: Complex64, vh: &DVector<f64>) -> Option<DVector<Complex64>> {
        let n = self.h.nrows();
        let mut m = DMatrix::<Complex64>::from_fn(n, n, |i, j| {
            if i > j + 1 {
                Complex64::new(0.0, 0.0)
            } else {
                Complex64::new(-self.h[(i, j)], 0.0)
            }
        });
        for i in 0..n {
            m[(i, i)] += s;
        }
        let mut x: Vec<Complex64> = vh.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        for k in 0..n.saturating_sub(1) {
            if m[(k + 1, k)].norm() > m[(k, k)].norm() {
                m.swap_rows(k, k + 1);
                x.swap(k, k + 1);
            }
            let piv = m[(k, k)];
            let sub = m[(k + 1, k)];
            if sub.norm() == 0.0 {
                continue;
            }
            if piv.norm() == 0.0 {
                return None;
            }
            let l = sub / piv;
            for j in k..n {
                let mk = m[(k, j)];
                m[(k + 1, j)] -= l * mk;
            }
            let xk = x[k];
            x[k + 1] -= l * xk;
        }
        for i in (0..n).rev() {
            let mut acc = x[i];
            for j in i + 1..n {
                acc -= m[(i, j)] * x[j];
            }
            let d = m[(i, i)];
            if d.norm() == 0.0 {
                return None;
            }
            x[i] = acc / d;
        }
        // Q y with a real Q: two real products, no complex copy of Q.
        let re = &self.q * DVector::from_iterator(n, x.iter().map(|z| z.re));
        let im = &self.q * DVector::from_iterator(n, x.iter().map(|z| z.im));
        let out = DVector::from_fn(n, |i, _| Complex64::new(re[i], im[i]));
        out.iter().all(|z| z.is_finite()).then_some(out)
    }
}

pub(crate) fn dot_real_row(c: &RowDVector<f64>, x: &DVector<Complex64>) -> Complex64 {
    c.iter().zip(x.iter()).map(|(ci, xi)| xi * *ci).sum()
}

mod chain;
mod eigen;
mod parse;
mod resolvent;
#[cfg(test)]
mod tests;
pub use {chain::Chain, eigen::eigenvectors, parse::parse_tf, resolvent::Resolvent};
