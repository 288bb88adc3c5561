//! A SISO state space prepared for many frequency evaluations of the Lur'e form's blocks: its
//! complex Schur form, checked against LU solves of the original realisation, evaluated one point
//! or eight points at a time.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::lti::StateSpace;

/// A SISO state space prepared for many frequency evaluations. A = Q T Qᴴ (complex Schur form of
/// the balanced realisation), so C (sI − A)⁻¹ B + D = C̃ (sI − T)⁻¹ B̃ + D is one back substitution
/// per point, O(n²), and stays defined for the repeated poles of a critically damped low-pass
/// (where an eigenvector basis does not exist). Repeated poles and a large feedthrough can cost
/// the Schur form digits that the original realisation keeps, so the preparation checks it
/// against LU solves of the original at frequencies across the block's poles and keeps LU
/// (exact to rounding, O(n³) per point) where they differ by more than 1e-12.
#[derive(Debug, Clone)]
pub struct Resolvent {
    n: usize,
    /// Upper triangle of T, row-major n×n.
    t: Vec<Complex64>,
    b: Vec<Complex64>,
    c: Vec<Complex64>,
    d: f64,
    /// The original realisation, evaluated by LU when the Schur form is not accurate enough.
    direct: Option<StateSpace>,
}

/// Largest relative difference between the Schur-form and the LU evaluation a prepared block may
/// show at its check frequencies.
const SCHUR_CHECK_TOL: f64 = 1e-12;

impl Resolvent {
    /// Prepare `sys` (its transfer function is unchanged).
    pub fn new(sys: &StateSpace) -> Result<Self> {
        let sys = sys.balanced();
        let n = sys.order();
        if n == 0 {
            return Ok(Self {
                n,
                t: Vec::new(),
                b: Vec::new(),
                c: Vec::new(),
                d: sys.d,
                direct: None,
            });
        }
        let a = sys.a.map(|x| Complex64::new(x, 0.0));
        let norm = sys.a.norm().max(f64::MIN_POSITIVE);
        let schur = nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 10_000).ok_or_else(|| {
            Error::Infeasible(format!(
                "the Schur form of a {n}-state linear block did not converge"
            ))
        })?;
        let (q, t) = schur.unpack();
        let below: f64 = (0..n)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .map(|(i, j)| t[(i, j)].norm())
            .fold(0.0, f64::max);
        if below > 1e-12 * norm {
            return Err(Error::Infeasible(format!(
                "the Schur form of a {n}-state linear block is not triangular (residual {below:e})"
            )));
        }
        let bc = sys.b.map(|x| Complex64::new(x, 0.0));
        let cc = sys.c.map(|x| Complex64::new(x, 0.0));
        let bt = q.adjoint() * bc;
        let ct = cc * &q;
        let tt = DMatrix::from_fn(
            n,
            n,
            |i, j| if j >= i { t[(i, j)] } else { Complex64::ZERO },
        );
        let mut prepared = Self {
            n,
            t: (0..n)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .map(|(i, j)| tt[(i, j)])
                .collect(),
            b: bt.iter().copied().collect(),
            c: ct.iter().copied().collect(),
            d: sys.d,
            direct: None,
        };
        // Check frequencies: four decades either side of every pole magnitude.
        let mut worst = 0.0f64;
        for i in 0..n {
            let r = prepared.t[i * n + i].norm().max(1e-3);
            for k in -4..=4 {
                let s = Complex64::new(0.0, r * 10f64.powi(k));
                let (fast, exact) = (prepared.eval(s), sys.eval(s));
                if exact.re.is_finite() && exact.im.is_finite() && exact.norm() > 0.0 {
                    let err = (fast - exact).norm() / exact.norm();
                    // NaN (a non-finite Schur form) counts as the worst.
                    worst = if err.is_nan() {
                        f64::INFINITY
                    } else {
                        worst.max(err)
                    };
                }
            }
        }
        if worst > SCHUR_CHECK_TOL {
            prepared.direct = Some(sys);
        }
        Ok(prepared)
    }

    /// Whether this block is evaluated by LU on its original realisation (the Schur form failed
    /// its accuracy check).
    pub fn is_direct(&self) -> bool {
        self.direct.is_some()
    }

    /// The transfer function at s (∞ or NaN at a pole; callers check).
    pub fn eval(&self, s: Complex64) -> Complex64 {
        if let Some(sys) = &self.direct {
            return sys.eval(s);
        }
        let n = self.n;
        let mut x = [Complex64::ZERO; 32];
        let mut heap;
        let x: &mut [Complex64] = if n <= 32 {
            &mut x[..n]
        } else {
            heap = vec![Complex64::ZERO; n];
            &mut heap[..]
        };
        let mut acc = Complex64::new(self.d, 0.0);
        for i in (0..n).rev() {
            let row = &self.t[i * n..(i + 1) * n];
            let mut v = self.b[i];
            for j in i + 1..n {
                v += row[j] * x[j];
            }
            x[i] = v / (s - row[i]);
            acc += self.c[i] * x[i];
        }
        acc
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.n
    }

    /// out\[k\] ← out\[k\] · G(s\[k\]) for every k: the same back substitution for up to eight points
    /// at once, real and imaginary parts apart (the inner loops run across points and vectorise).
    pub fn mul_many(&self, s: &[Complex64], out: &mut [Complex64]) {
        const LANES: usize = 8;
        const MAX_N: usize = 32;
        let n = self.n;
        if n > MAX_N || self.direct.is_some() {
            for (o, &sk) in out.iter_mut().zip(s) {
                *o *= self.eval(sk);
            }
            return;
        }
        let mut xr = [[0.0f64; LANES]; MAX_N];
        let mut xi = [[0.0f64; LANES]; MAX_N];
        for (sc, oc) in s.chunks(LANES).zip(out.chunks_mut(LANES)) {
            let lanes = sc.len();
            let mut sr = [0.0; LANES];
            let mut si = [0.0; LANES];
            for l in 0..lanes {
                sr[l] = sc[l].re;
                si[l] = sc[l].im;
            }
            let mut ar = [self.d; LANES];
            let mut ai = [0.0; LANES];
            for i in (0..n).rev() {
                let row = &self.t[i * n..(i + 1) * n];
                let mut vr = [self.b[i].re; LANES];
                let mut vi = [self.b[i].im; LANES];
                for j in i + 1..n {
                    let (tr, ti) = (row[j].re, row[j].im);
                    let (pr, pi) = (&xr[j], &xi[j]);
                    for l in 0..LANES {
                        vr[l] += tr * pr[l] - ti * pi[l];
                        vi[l] += tr * pi[l] + ti * pr[l];
                    }
                }
                let (cr, ci) = (self.c[i].re, self.c[i].im);
                let (pr, pi) = (&mut xr[i], &mut xi[i]);
                for l in 0..LANES {
                    let dr = sr[l] - row[i].re;
                    let di = si[l] - row[i].im;
                    let inv = 1.0 / (dr * dr + di * di);
                    pr[l] = (vr[l] * dr + vi[l] * di) * inv;
                    pi[l] = (vi[l] * dr - vr[l] * di) * inv;
                    ar[l] += cr * pr[l] - ci * pi[l];
                    ai[l] += cr * pi[l] + ci * pr[l];
                }
            }
            for l in 0..lanes {
                oc[l] *= Complex64::new(ar[l], ai[l]);
            }
        }
    }
}
