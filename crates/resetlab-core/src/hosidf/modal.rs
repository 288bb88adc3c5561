//! The element in modal coordinates, where the HOSIDF costs O(n) per frequency and harmonic:
//! Λ = ω²I + A² is diagonal there, and one resetting state makes Ã_ρ − I rank one. The shaped
//! HOSIDF (resets at ωt = φ + kπ) differs only in its right-hand side, ω ζ̃(φ) with
//! ζ̃ᵢ = (ω cos φ + μᵢ sin φ) B̃ᵢ/(ω² + μᵢ²) in place of ω²Λ⁻¹B̃ (its φ = 0 value), and in the turn
//! e^{−jnφ} of each harmonic's reset part (docs/conventions.md, "HOSIDF with a shaping filter").

use std::f64::consts::PI;
use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::{finite_harmonic, singular_delta_r};
use crate::element::ResetElement;
use crate::error::Result;

/// The element in modal coordinates x = V ξ: A = V diag(μ) V⁻¹, B̃ = V⁻¹B, C̃ = CV, Ã_ρ = V⁻¹A_ρV.
/// In these coordinates Λ = ω²I + A² is diagonal (ω² + μᵢ²), so Θ_D B needs no inverse of Λ either.
#[derive(Debug, Clone)]
pub struct Modal {
    mu: Vec<Complex64>,
    b: Vec<Complex64>,
    c: Vec<Complex64>,
    rho: DMatrix<Complex64>,
    /// Ã_ρ − I = u vᵀ when one state resets (every single-state reset element): then Δ_r is a
    /// rank-one update of the diagonal I + E and each frequency costs O(n), not an LU.
    pub(super) rank_one: Option<Box<RankOne>>,
    /// V_{rᵢ} B̃ᵢ for the resetting state r: X_r/E of the base-linear element is
    /// Σᵢ V_{rᵢ}B̃ᵢ/(jω − μᵢ) (ψ).
    reset_residues: Option<Vec<Complex64>>,
    d: f64,
}

/// Ã_ρ − I = u vᵀ, with the products a frequency needs formed once: vᵢuᵢ (Sherman–Morrison's
/// denominator), vᵢB̃ᵢ (the right-hand side), C̃ᵢuᵢ and C̃ᵢB̃ᵢ (the output sums).
#[derive(Debug, Clone)]
pub(super) struct RankOne {
    vu: Vec<Complex64>,
    vb: Vec<Complex64>,
    cu: Vec<Complex64>,
    cb: Vec<Complex64>,
}

impl RankOne {
    fn new(u: &[Complex64], v: &[Complex64], b: &[Complex64], c: &[Complex64]) -> Self {
        let prod = |x: &[Complex64], y: &[Complex64]| x.iter().zip(y).map(|(p, q)| p * q).collect();
        Self {
            vu: prod(v, u),
            vb: prod(v, b),
            cu: prod(c, u),
            cb: prod(c, b),
        }
    }
}

/// The reset phase of a sweep point: φ with (cos φ, sin φ), or the paper's φ = 0 as before.
#[derive(Clone, Copy)]
struct Phase {
    phi: f64,
    cos: f64,
    sin: f64,
}

impl Phase {
    fn new(phi: f64) -> Self {
        let (sin, cos) = phi.sin_cos();
        Self { phi, cos, sin }
    }

    /// e^{−jnφ}.
    fn turn(&self, n: usize) -> Complex64 {
        Complex64::from_polar(1.0, -(n as f64) * self.phi)
    }

    /// ω(ω cos φ + μ sin φ), the numerator of ω ζ̃ᵢ/B̃ᵢ for mode μ (over ω² + μ²); exactly ω² at
    /// φ = 0, so that the right-hand side is then the paper's to the bit.
    fn numer(&self, w: f64, m: Complex64) -> Complex64 {
        (m * self.sin + w * self.cos) * w
    }
}

/// e^{μt} for t > 0, without the sine and cosine when μ is real (the CRONE and first-order modes).
fn exp_mode(mu: Complex64, t: f64) -> Complex64 {
    if mu.im == 0.0 {
        Complex64::new((mu.re * t).exp(), 0.0)
    } else {
        (mu * t).exp()
    }
}

/// 1/z by one real division (num-complex's `z⁻¹` and `a / z` divide twice): the sweep's inner loop
/// is these reciprocals. Overflows where `a / z` does (|z|² out of range), and 1/0 is not finite,
/// which `finite_harmonic` reports.
fn recip(z: Complex64) -> Complex64 {
    let q = 1.0 / z.norm_sqr();
    Complex64::new(z.re * q, -z.im * q)
}

/// The modal form of one element, kept in the element's memo with the matrices it was computed
/// from. The element's fields are public, so a lookup compares them (O(n²), against O(n³) for the
/// decomposition) and decomposes again if they changed; a clone of the element keeps the form.
struct Cached {
    src: Source,
    modal: Option<Arc<Modal>>,
}

/// What the modal form depends on.
struct Source {
    a: DMatrix<f64>,
    b: DVector<f64>,
    c: nalgebra::RowDVector<f64>,
    d: f64,
    a_rho: DMatrix<f64>,
    reset_state: Option<usize>,
}

impl Source {
    fn of(elem: &ResetElement) -> Self {
        Self {
            a: elem.sys.a.clone(),
            b: elem.sys.b.clone(),
            c: elem.sys.c.clone(),
            d: elem.sys.d,
            a_rho: elem.a_rho.clone(),
            reset_state: elem.reset_state,
        }
    }

    fn is_of(&self, elem: &ResetElement) -> bool {
        self.a == elem.sys.a
            && self.b == elem.sys.b
            && self.c == elem.sys.c
            && self.d.to_bits() == elem.sys.d.to_bits()
            && self.a_rho == elem.a_rho
            && self.reset_state == elem.reset_state
    }
}

impl Modal {
    /// The element's modal form, decomposed once per element and shared by every sweep (ψ, the
    /// HOSIDF, the margins, the closed-loop prediction): [`Modal::new`] at its first use.
    pub fn of(elem: &ResetElement) -> Option<Arc<Modal>> {
        let kept = elem.modal.get();
        if let Some(c) = kept.as_ref().and_then(|k| k.downcast_ref::<Cached>()) {
            if c.src.is_of(elem) {
                return c.modal.clone();
            }
        }
        let modal = Self::new(elem).map(Arc::new);
        let src = Source::of(elem);
        elem.modal.set(Arc::new(Cached {
            src,
            modal: modal.clone(),
        }));
        modal
    }

    /// `None` when A is not safely diagonalisable (repeated or clustered eigenvalues: cond(V) > 10⁶,
    /// or an eigen-residual above 10⁻¹²‖A‖).
    pub fn new(elem: &ResetElement) -> Option<Self> {
        let a = &elem.sys.a;
        let (mu, v) = crate::lti::eigenvectors(a).ok()?;
        let ac = a.map(|x| Complex64::new(x, 0.0));
        let norm_a = a.norm().max(1e-300);
        // Every eigenpair to 10⁻¹²‖A‖ (A V − V diag(μ), column by column).
        let av = &ac * &v;
        for (k, &m) in mu.iter().enumerate() {
            let resid = (av.column(k) - v.column(k) * m).norm();
            // (NaN fails too.)
            if resid.is_nan() || resid > 1e-12 * norm_a {
                return None;
            }
        }
        let vinv = v.clone().try_inverse()?;
        if v.norm() * vinv.norm() > 1e6 {
            return None;
        }
        let bc = elem.sys.b.map(|x| Complex64::new(x, 0.0));
        let cc = elem.sys.c.map(|x| Complex64::new(x, 0.0));
        let rho = &vinv * elem.a_rho.map(|x| Complex64::new(x, 0.0)) * &v;
        let b: Vec<Complex64> = (&vinv * bc).iter().copied().collect();
        let c: Vec<Complex64> = (cc * &v).iter().copied().collect();
        let rank_one = rank_one(&elem.a_rho).map(|(a, k, by_column)| {
            let a = a.map(|x| Complex64::new(x, 0.0));
            let (u, vt): (Vec<Complex64>, Vec<Complex64>) = if by_column {
                // (A_ρ − I) = a e_kᵀ: u = V⁻¹a, vᵀ = e_kᵀV.
                let u = &vinv * a;
                (
                    u.iter().copied().collect(),
                    v.row(k).iter().copied().collect(),
                )
            } else {
                // (A_ρ − I) = e_k aᵀ: u = V⁻¹e_k, vᵀ = aᵀV.
                let vt = a.transpose() * &v;
                (
                    vinv.column(k).iter().copied().collect(),
                    vt.iter().copied().collect(),
                )
            };
            Box::new(RankOne::new(&u, &vt, &b, &c))
        });
        let reset_residues = elem
            .reset_state
            .map(|r| v.row(r).iter().zip(&b).map(|(vr, bi)| vr * bi).collect());
        Some(Self {
            mu,
            b,
            c,
            rho,
            rank_one,
            reset_residues,
            d: elem.sys.d,
        })
    }

    /// X_r(jω)/E(jω) of the base-linear element (A_ρ = I) for its resetting state r, at O(n)
    /// without an LU: what ψ's sweeps and root scans evaluate thousands of times per design.
    /// `None` without a single resetting state.
    pub fn reset_state_transfer(&self, w: f64) -> Option<Complex64> {
        let k = self.reset_residues.as_ref()?;
        let jw = Complex64::new(0.0, w);
        Some(k.iter().zip(&self.mu).map(|(k, m)| k / (jw - m)).sum())
    }

    /// Θ̃_D B̃ (modal) at ω from e = e^{(π/ω)μ} and ŵ = ω²Λ⁻¹B̃: −(2/π)(I + E) Δ_r⁻¹ (Ã_ρ − I) ŵ,
    /// by an LU of Δ_r (more than one resetting state).
    fn theta(&self, w: f64, e: &[Complex64], lam_b: &[Complex64]) -> Result<Vec<Complex64>> {
        let n = self.mu.len();
        let one = Complex64::new(1.0, 0.0);
        let singular = || singular_delta_r(w);
        // ω²Λ⁻¹B̃, diagonal; then Δ_r y = (Ã_ρ − I) ŵ with Δ_r = I + Ã_ρ diag(e).
        let mut delta_r = DMatrix::<Complex64>::from_fn(n, n, |i, j| self.rho[(i, j)] * e[j]);
        let mut rhs = DVector::<Complex64>::zeros(n);
        for i in 0..n {
            delta_r[(i, i)] += one;
            rhs[i] = -lam_b[i]
                + lam_b
                    .iter()
                    .enumerate()
                    .map(|(j, l)| self.rho[(i, j)] * l)
                    .sum::<Complex64>();
        }
        let y = delta_r.lu().solve(&rhs).ok_or_else(singular)?;
        Ok((0..n).map(|i| (one + e[i]) * y[i] * (-2.0 / PI)).collect())
    }

    /// G_n(ω) for the listed orders into `out`.
    pub fn harmonics(&self, w: f64, ns: &[usize], out: &mut [Complex64]) -> Result<()> {
        self.harmonics_at_phase(w, None, ns, out)
    }

    /// The shaped H_n^φ(ω) (resets at ωt = φ + kπ, [`super::harmonics_at_shaped`]) for the listed
    /// orders into `out`, at the cost of [`Modal::harmonics`]. φ is taken as given (finite).
    pub fn harmonics_shaped(
        &self,
        w: f64,
        phi: f64,
        ns: &[usize],
        out: &mut [Complex64],
    ) -> Result<()> {
        self.harmonics_at_phase(w, Some(Phase::new(phi)), ns, out)
    }

    fn harmonics_at_phase(
        &self,
        w: f64,
        phase: Option<Phase>,
        ns: &[usize],
        out: &mut [Complex64],
    ) -> Result<()> {
        if let Some(r) = &self.rank_one {
            return self.harmonics_rank_one(r, w, phase, ns, out);
        }
        let n = self.mu.len();
        let jw = Complex64::new(0.0, w);
        let e: Vec<Complex64> = self.mu.iter().map(|m| (m * (PI / w)).exp()).collect();
        let lam_b: Vec<Complex64> = match phase {
            None => self
                .mu
                .iter()
                .zip(&self.b)
                .map(|(m, b)| b * (w * w) / (m * m + w * w))
                .collect(),
            Some(p) => self
                .mu
                .iter()
                .zip(&self.b)
                .map(|(&m, b)| b * p.numer(w, m) / (m * m + w * w))
                .collect(),
        };
        let theta = self.theta(w, &e, &lam_b)?;
        let j = Complex64::new(0.0, 1.0);
        let turn = |order: usize| phase.map(|p| p.turn(order));
        for (slot, &order) in out.iter_mut().zip(ns) {
            *slot = if order == 1 {
                // C̃(jω − μ)⁻¹(B̃ + e^{−jφ} jθ) + D.
                let t = turn(1).unwrap_or(Complex64::new(1.0, 0.0));
                (0..n)
                    .map(|i| self.c[i] * (self.b[i] + t * j * theta[i]) / (jw - self.mu[i]))
                    .sum::<Complex64>()
                    + self.d
            } else if order.is_multiple_of(2) {
                Complex64::new(0.0, 0.0)
            } else {
                let s = Complex64::new(0.0, order as f64 * w);
                let g = (0..n)
                    .map(|i| self.c[i] * j * theta[i] / (s - self.mu[i]))
                    .sum::<Complex64>();
                turn(order).map_or(g, |t| g * t)
            };
            *slot = finite_harmonic(*slot, order, w)?;
        }
        Ok(())
    }

    /// The rank-one case in one pass per frequency, nothing allocated. Δ_r = (I + E) + u (Ev)ᵀ and
    /// the right-hand side is u (v·ŵ), so by Sherman–Morrison Θ̃_D B̃ = u f with
    /// f = −(2/π) (v·ŵ) / (1 + Σ vⱼuⱼ eⱼ/(1 + eⱼ)) ((I + E) cancels), and then
    /// G₁ = Σ C̃ᵢ(B̃ᵢ + j uᵢ f)/(jω − μᵢ) + D,  G_n = j f Σ C̃ᵢuᵢ/(jnω − μᵢ). With a reset phase,
    /// ŵ = ω ζ̃(φ) and j f turns by e^{−jnφ}.
    fn harmonics_rank_one(
        &self,
        r: &RankOne,
        w: f64,
        phase: Option<Phase>,
        ns: &[usize],
        out: &mut [Complex64],
    ) -> Result<()> {
        let zero = Complex64::new(0.0, 0.0);
        let one = Complex64::new(1.0, 0.0);
        let (mut sigma, mut alpha) = (one, zero);
        for (j, &m) in self.mu.iter().enumerate() {
            let e = exp_mode(m, PI / w);
            let dj = one + e;
            if dj == zero {
                return Err(singular_delta_r(w));
            }
            sigma += r.vu[j] * e * recip(dj);
            // vⱼ ŵⱼ with ŵ = ω²Λ⁻¹B̃ diagonal: ω²/(μⱼ² + ω²) (ω ζ̃ with a phase).
            alpha += match phase {
                None => r.vb[j] * (w * w) * recip(m * m + w * w),
                Some(p) => r.vb[j] * p.numer(w, m) * recip(m * m + w * w),
            };
        }
        if sigma == zero {
            return Err(singular_delta_r(w));
        }
        let jf = Complex64::new(0.0, 1.0) * (alpha / sigma * (-2.0 / PI));
        for (slot, &order) in out.iter_mut().zip(ns) {
            let g = if order.is_multiple_of(2) {
                zero
            } else {
                let s = Complex64::new(0.0, order as f64 * w);
                // Σ C̃ᵢuᵢ/(s − μᵢ) and, for the first harmonic, Σ C̃ᵢB̃ᵢ/(s − μᵢ).
                let (mut gu, mut gb) = (zero, zero);
                for (i, &m) in self.mu.iter().enumerate() {
                    let q = recip(s - m);
                    gu += r.cu[i] * q;
                    if order == 1 {
                        gb += r.cb[i] * q;
                    }
                }
                let jf = phase.map_or(jf, |p| jf * p.turn(order));
                if order == 1 {
                    gb + jf * gu + self.d
                } else {
                    jf * gu
                }
            };
            *slot = finite_harmonic(g, order, w)?;
        }
        Ok(())
    }
}

/// A_ρ − I as one column (`true`) or one row (`false`) k with entries `a`, if it has that form:
/// one resetting state, as in every single-state reset element.
fn rank_one(a_rho: &DMatrix<f64>) -> Option<(DVector<f64>, usize, bool)> {
    let n = a_rho.nrows();
    let m = a_rho - DMatrix::<f64>::identity(n, n);
    let cols: Vec<usize> = (0..n)
        .filter(|&j| m.column(j).iter().any(|&x| x != 0.0))
        .collect();
    if let [k] = cols[..] {
        return Some((m.column(k).into_owned(), k, true));
    }
    let rows: Vec<usize> = (0..n)
        .filter(|&i| m.row(i).iter().any(|&x| x != 0.0))
        .collect();
    if let [k] = rows[..] {
        return Some((m.row(k).transpose(), k, false));
    }
    None
}
