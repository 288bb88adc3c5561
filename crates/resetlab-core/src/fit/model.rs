//! A fitted model as a function of frequency, as a real modal state space and as zeros, poles and
//! gain.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::FitResult;
use crate::error::{Error, Result};
use crate::lti::{eigenvalues, StateSpace};
use crate::units::RAD_PER_HZ;

/// A Markov parameter (or d) whose part in G at the top of the band is below this fraction of
/// |G| there counts as zero when [`FitResult::zpk`] finds the relative degree: the zeros it would
/// make lie beyond the band, where they change the model by less than this.
const NEGLIGIBLE: f64 = 1e-9;

/// A model as zeros, poles and gain: G(s) = k Πᵢ(s − 2π zᵢ) / Πᵢ(s − 2π pᵢ), s in rad/s, the
/// zeros and poles given in Hz as [re, im].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Zpk {
    pub zeros_hz: Vec<[f64; 2]>,
    pub poles_hz: Vec<[f64; 2]>,
    pub k: f64,
}

impl Zpk {
    /// G(jω), ω in rad/s.
    pub fn eval(&self, w: f64) -> Complex64 {
        let s = Complex64::new(0.0, w);
        let root = |z: &[f64; 2]| Complex64::new(z[0], z[1]) * RAD_PER_HZ;
        let num: Complex64 = self.zeros_hz.iter().map(|z| s - root(z)).product();
        let den: Complex64 = self.poles_hz.iter().map(|p| s - root(p)).product();
        self.k * num / den
    }
}

/// One term of the partial fractions: a real pole, or a pair by its member with Im > 0.
enum Term {
    Real { p: f64, r: f64 },
    Pair { p: Complex64, r: Complex64 },
}

impl FitResult {
    /// G(jω) of the model, ω in rad/s.
    pub fn eval(&self, w: f64) -> Complex64 {
        let s = Complex64::new(0.0, w);
        self.poles
            .iter()
            .zip(&self.residues)
            .map(|(&p, &r)| r / (s - p))
            .sum::<Complex64>()
            + self.d
    }

    /// The poles and residues as real terms and pairs; a pair must be p, p̄ one after the other
    /// with conjugate residues (as [`super::fit_frf`] gives them), a real pole a real residue.
    fn terms(&self) -> Result<Vec<Term>> {
        let bad = || {
            Error::Infeasible(
                "a fitted model's poles must be real, with real residues, or conjugate pairs \
                 p, p̄ one after the other with conjugate residues"
                    .into(),
            )
        };
        if self.poles.len() != self.residues.len() {
            return Err(bad());
        }
        let mut out = Vec::with_capacity(self.poles.len());
        let mut k = 0;
        while k < self.poles.len() {
            let (p, r) = (self.poles[k], self.residues[k]);
            if p.im == 0.0 {
                if r.im != 0.0 {
                    return Err(bad());
                }
                out.push(Term::Real { p: p.re, r: r.re });
                k += 1;
            } else {
                let pair = self.poles.get(k + 1).zip(self.residues.get(k + 1));
                match pair {
                    Some((&q, &s)) if q == p.conj() && s == r.conj() && p.im > 0.0 => {
                        out.push(Term::Pair { p, r });
                        k += 2;
                    }
                    _ => return Err(bad()),
                }
            }
        }
        Ok(out)
    }

    /// The model as a real state space in modal form: a pole p with residue r is the 1×1 block
    /// (p) with B = √|r| and C = r/√|r|; a pair σ ± jω with residues α ± jβ is the block
    /// [[σ, ω], [−ω, σ]] with B = (b, 0) and C = (2α, 2β)/b, b = √(2|r|) (B and C of equal size),
    /// so that C(sI − A)⁻¹B + D is exactly the sum of the partial fractions.
    pub fn state_space(&self) -> Result<StateSpace> {
        let terms = self.terms()?;
        let n = self.poles.len();
        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        let mut c = RowDVector::zeros(n);
        let mut k = 0;
        let size = |r: f64| if r > 0.0 { r.sqrt() } else { 1.0 };
        for t in &terms {
            match *t {
                Term::Real { p, r } => {
                    let g = size(r.abs());
                    a[(k, k)] = p;
                    b[k] = g;
                    c[k] = r / g;
                    k += 1;
                }
                Term::Pair { p, r } => {
                    let g = size(2.0 * r.norm());
                    a[(k, k)] = p.re;
                    a[(k, k + 1)] = p.im;
                    a[(k + 1, k)] = -p.im;
                    a[(k + 1, k + 1)] = p.re;
                    b[k] = g;
                    c[k] = 2.0 * r.re / g;
                    c[k + 1] = 2.0 * r.im / g;
                    k += 2;
                }
            }
        }
        StateSpace::new(a, b, c, self.d)
    }

    /// The model as zeros, poles (Hz) and gain ([`Zpk`]).
    ///
    /// With d ≠ 0 the zeros are eig(A − BC/d) of [`Self::state_space`]. With d = 0 (or d whose
    /// part in G at the band's top is below 10⁻⁹ of |G| there) the relative degree r is the first
    /// Markov parameter CA^{r−1}B that is not negligible by the same measure, and the n − r finite
    /// zeros are the eigenvalues of the zero dynamics, A − B(CA^{r−1}B)⁻¹CA^r on the kernel of
    /// C, CA, …, CA^{r−1} (computed in frequency units of the top of the band). The gain is taken
    /// in the middle of the band, so that the form equals the fit there; the negligible terms
    /// change it elsewhere in the band by less than 10⁻⁹ relative.
    pub fn zpk(&self) -> Result<Zpk> {
        let ss = self.state_space()?;
        let (w_lo, w_hi) = match (self.freq_hz.first(), self.freq_hz.last()) {
            (Some(&lo), Some(&hi)) if lo > 0.0 && hi >= lo => (lo * RAD_PER_HZ, hi * RAD_PER_HZ),
            _ => {
                return Err(Error::Infeasible(
                    "a fitted model needs its data's frequencies for zeros, poles and gain".into(),
                ))
            }
        };
        let p_max = self.poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
        // The top of the band, or beyond the fastest pole, where the Markov series converges.
        let w_s = w_hi.max(2.0 * p_max);
        let scale = ss.freq_response(w_s).norm();
        let zeros = if self.d.abs() > NEGLIGIBLE * scale {
            eigenvalues(&(&ss.a - (&ss.b * &ss.c) / self.d))?
        } else {
            zero_dynamics(&ss, w_s, scale)?
        };
        let s_ref = Complex64::new(0.0, (w_lo * w_hi).sqrt());
        let g = ss.eval(s_ref);
        // k = G(s) Π(s − p)/Π(s − z) in logarithms (40 factors of 10⁵ overflow).
        let mut log_k = g.ln();
        log_k += self
            .poles
            .iter()
            .map(|&p| (s_ref - p).ln())
            .sum::<Complex64>();
        log_k -= zeros.iter().map(|&z| (s_ref - z).ln()).sum::<Complex64>();
        let k = log_k.exp().re;
        if !k.is_finite() {
            return Err(Error::NotFinite {
                what: "the gain of the fitted model",
                context: String::new(),
            });
        }
        let hz = |v: &Complex64| [v.re / RAD_PER_HZ, v.im / RAD_PER_HZ];
        let mut zeros_hz: Vec<[f64; 2]> = zeros.iter().map(hz).collect();
        zeros_hz.sort_by(|x, y| {
            x[0].hypot(x[1])
                .total_cmp(&y[0].hypot(y[1]))
                .then(y[1].total_cmp(&x[1]))
        });
        Ok(Zpk {
            zeros_hz,
            poles_hz: self.poles.iter().map(hz).collect(),
            k,
        })
    }
}

/// The finite zeros of a strictly proper (or nearly so) system, the eigenvalues of its zero
/// dynamics, computed with A/w_s (|G(jw_s)| = `scale`).
fn zero_dynamics(ss: &StateSpace, w_s: f64, scale: f64) -> Result<Vec<Complex64>> {
    let n = ss.order();
    let a = &ss.a / w_s;
    // Markov parameters h_k = C (A/w_s)^{k−1} B: their part in G(jw_s) is about |h_k|/w_s.
    let mut rows: Vec<RowDVector<f64>> = Vec::with_capacity(n);
    let mut row = ss.c.clone();
    let mut r = None;
    for k in 1..=n {
        rows.push(row.clone());
        let h = (&row * &ss.b)[0];
        if h.abs() / w_s > NEGLIGIBLE * scale {
            r = Some((k, h));
            break;
        }
        row = &row * &a;
    }
    let Some((r, h)) = r else {
        return Ok(Vec::new());
    };
    if r == n {
        return Ok(Vec::new());
    }
    // An orthonormal basis V of the kernel of [C; CA; …; CA^{r−1}]: the last n − r columns of the
    // full Q of [Oᵀ | I].
    let mut m = DMatrix::zeros(n, r + n);
    for (j, o) in rows.iter().enumerate() {
        m.column_mut(j).copy_from(&o.transpose());
    }
    m.view_mut((0, r), (n, n)).fill_with_identity();
    let q = m.qr().q();
    let v = q.columns(r, n - r).into_owned();
    // `row` is C (A/w_s)^{r−1}, the last row of O; C (A/w_s)^r is the next one.
    let car = &row * &a;
    let zd = &a - (&ss.b * car) / h;
    let reduced = v.transpose() * zd * &v;
    Ok(eigenvalues(&reduced)?
        .into_iter()
        .map(|z| z * w_s)
        .collect())
}
