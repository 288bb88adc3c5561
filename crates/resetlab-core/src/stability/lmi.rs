//! The H_β condition with more than one resetting state (Theorem, n_r > 1): a search for a
//! certificate (β, P_ρ).
//!
//! With C₀ = [βC_p, 0, P_ρ] the function H_θ(s) = C₀(sI − A_cl)⁻¹B₀ = β G_p(s) + P_ρ G_r(s) is an
//! n_r × n_r transfer matrix, affine in θ = (β, P_ρ). It must be strictly positive real:
//! He H_θ(jω) = H + Hᴴ ≻ 0 at every ω and −He(C₀A_clB₀) ≻ 0 (the high-frequency limit of
//! ω² He H_θ), with P_ρ ≻ 0 and A_ρᵀP_ρA_ρ − P_ρ ⪯ 0. Scaling θ changes nothing, so trace P_ρ = 1.
//!
//! The smallest eigenvalue of an affine Hermitian matrix is concave in θ, so the worst relative
//! margin over the sweep of `super::h_beta` (DC, 10⁻⁴ … 10⁷ Hz widened to two decades beyond A_cl's poles, at 200 points per decade, and the
//! limit) is a concave function of θ, and the ellipsoid method maximises it with the subgradients
//! vᴴ(∂He H/∂θ)v. A θ with a positive margin is a certificate, checked again on a sweep four times
//! as dense. No certificate is not a proof that none exists (that would need the dual SDP): the
//! verdict is then "not checked", with the best margin found.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::closed_loop::ClosedLoop;
use crate::lti::HessenbergResolvent;
use crate::{Error, Result};

mod check;
mod hermitian;

use check::reset_margin;
pub use check::{check, RESET_TOLERANCE};
use hermitian::{min_eig, min_eig_2, quad};

/// β and P_ρ (trace 1) that satisfy the condition, with the margin they have.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HBetaCertificate {
    pub beta: Vec<f64>,
    /// P_ρ by rows.
    pub p_rho: Vec<Vec<f64>>,
    /// The worst relative margin on the check's sweep (four times as dense as the search's):
    /// min over ω of λ_min(He H_θ(jω)) / ‖He H_θ(jω)‖_F, and the same of the high-frequency limit
    /// (> 0).
    pub margin: f64,
}

/// The search handles up to this many resetting states (the SORE's two): its cost grows as
/// (n_r + n_r(n_r + 1)/2 − 1)² ellipsoid steps over the whole sweep.
pub const MAX_RESET_STATES: usize = 2;

/// Ellipsoid steps per squared dimension at most (the volume shrinks by e^{−1/(2d)} a step: 10¹⁰ in
/// each of d directions takes ≈ 46 d² steps).
const MAX_ITER_PER_DIM2: usize = 60;

/// What the search found: a certificate, or the best (non-positive) margin and what bound it.
pub enum Search {
    Found(HBetaCertificate),
    /// `bound` < 0: no θ of the search region (P_ρ ≻ 0, ‖β‖ up to 8.6·10³ times its scale) has
    /// a positive margin on the sweep.
    NotFound {
        margin: f64,
        binding: Binding,
        bound: f64,
    },
}

/// The part of the condition that bounds the best margin the search found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Binding {
    /// He H_θ(jω) at this ω (rad/s; 0 is DC).
    Freq(f64),
    /// The high-frequency limit −He(C₀AB₀).
    Limit,
    /// P_ρ ≻ 0.
    PositiveDefinite,
    /// No P_ρ tried met A_ρᵀP_ρA_ρ ⪯ P_ρ.
    ResetCondition,
    /// A value of the condition was not finite, and the search stopped.
    NotFinite,
}

impl Binding {
    /// Where, for a note: "1.2345 Hz", "DC", "the high-frequency limit", …
    pub fn describe(self) -> String {
        match self {
            Binding::Freq(0.0) => "DC".into(),
            Binding::Freq(w) => format!("{:.4} Hz", crate::units::rad_s_to_hz(w)),
            Binding::Limit => "the high-frequency limit".into(),
            Binding::PositiveDefinite => "P_ρ ≻ 0".into(),
            Binding::ResetCondition => "A_ρᵀP_ρA_ρ ⪯ P_ρ, met by no P_ρ tried".into(),
            Binding::NotFinite => "a value that is not finite, where the search stopped".into(),
        }
    }
}

/// He H_θ(ω) = M₀ + Σ θ_k M_k at one frequency (ω = ∞: the limit condition), each term divided
/// by the sum of the terms' norms so that every frequency weighs alike; the n_r × n_r terms are
/// stored one after the other, by columns.
struct Sample {
    w: f64,
    n_r: usize,
    m: Vec<Complex64>,
}

/// P_ρ = I/n_r + Σ θ_{n_r+m} S_m with S_m the trace-free symmetric basis; β = θ[..n_r] · scale.
struct Param {
    n_r: usize,
    beta_scale: f64,
    basis: Vec<DMatrix<f64>>,
}

impl Param {
    fn new(n_r: usize, beta_scale: f64) -> Self {
        let mut basis = Vec::new();
        for i in 0..n_r {
            for j in i + 1..n_r {
                let mut s = DMatrix::zeros(n_r, n_r);
                s[(i, j)] = 1.0;
                s[(j, i)] = 1.0;
                basis.push(s);
            }
        }
        for i in 0..n_r.saturating_sub(1) {
            let mut s = DMatrix::zeros(n_r, n_r);
            s[(i, i)] = 1.0;
            s[(n_r - 1, n_r - 1)] = -1.0;
            basis.push(s);
        }
        Self {
            n_r,
            beta_scale,
            basis,
        }
    }

    fn dim(&self) -> usize {
        self.n_r + self.basis.len()
    }

    fn p(&self, th: &[f64]) -> DMatrix<f64> {
        let mut p = DMatrix::identity(self.n_r, self.n_r) / self.n_r as f64;
        for (s, t) in self.basis.iter().zip(&th[self.n_r..]) {
            p += s * *t;
        }
        p
    }

    fn beta(&self, th: &[f64]) -> Vec<f64> {
        th[..self.n_r].iter().map(|t| t * self.beta_scale).collect()
    }
}

/// The samples of He H_θ: G_p = C_y X and G_r = E_r X with X = (jωI − A)⁻¹B₀ at each frequency
/// of `ws`, and the limit −He(C₀AB₀).
fn samples(cl: &ClosedLoop, reset: &[usize], ws: &[f64], par: &Param) -> Result<Vec<Sample>> {
    let n = cl.a.nrows();
    let n_r = reset.len();
    let b0 = DMatrix::from_fn(n, n_r, |i, k| f64::from(i == reset[k]));
    let res = HessenbergResolvent::new(&cl.a);
    let cols: Vec<DVector<f64>> = (0..n_r)
        .map(|k| res.project(&b0.column(k).into()))
        .collect();
    let mut out = Vec::with_capacity(ws.len() + 1);
    let c_p = cl.reset_surface();
    for &w in ws {
        let mut gp = DMatrix::<Complex64>::zeros(1, n_r);
        let mut gr = DMatrix::<Complex64>::zeros(n_r, n_r);
        for (k, col) in cols.iter().enumerate() {
            let x = res.apply(Complex64::new(0.0, w), col).ok_or_else(|| {
                Error::Infeasible(
                    "the base-linear closed loop has a pole on the imaginary axis".into(),
                )
            })?;
            gp[(0, k)] = crate::lti::dot_real_row(&c_p, &x);
            for (i, &r) in reset.iter().enumerate() {
                gr[(i, k)] = x[r];
            }
        }
        out.push(Sample::new(w, &gp, &gr, par, true));
    }
    // The limit: ω² He H_θ(jω) → −He(β C_y A B₀ + P_ρ E_r A B₀).
    let ab0 = &cl.a * &b0;
    let gp: DMatrix<f64> = DMatrix::from_row_slice(1, n_r, (&c_p * &ab0).as_slice());
    let gr = DMatrix::from_fn(n_r, n_r, |i, k| ab0[(reset[i], k)]);
    let c = |m: &DMatrix<f64>| m.map(|x| Complex64::new(x, 0.0));
    out.push(Sample::new(f64::INFINITY, &c(&gp), &c(&gr), par, false));
    Ok(out)
}

impl Sample {
    /// He of β G_p + P_ρ G_r per parameter (negated at the limit, where the condition is
    /// −He(C₀AB₀) ≻ 0).
    fn new(
        w: f64,
        gp: &DMatrix<Complex64>,
        gr: &DMatrix<Complex64>,
        par: &Param,
        finite: bool,
    ) -> Self {
        let n_r = par.n_r;
        let sign = if finite { 1.0 } else { -1.0 };
        let he = |h: DMatrix<Complex64>| (&h + h.adjoint()) * Complex64::new(sign, 0.0);
        let real = |m: &DMatrix<f64>| m.map(|x| Complex64::new(x, 0.0));
        let mut terms = vec![he(real(&(DMatrix::identity(n_r, n_r) / n_r as f64)) * gr)];
        for k in 0..n_r {
            let mut e = DMatrix::<Complex64>::zeros(n_r, 1);
            e[k] = Complex64::new(par.beta_scale, 0.0);
            terms.push(he(e * gp));
        }
        for s in &par.basis {
            terms.push(he(real(s) * gr));
        }
        let scale: f64 = terms.iter().map(|x| x.norm()).sum();
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let m = terms
            .iter()
            .flat_map(|x| x.iter().map(|z| z / scale).collect::<Vec<_>>())
            .collect();
        Self { w, n_r, m }
    }

    fn term(&self, k: usize) -> &[Complex64] {
        let q = self.n_r * self.n_r;
        &self.m[k * q..(k + 1) * q]
    }

    /// λ_min at θ and its subgradient vᴴ M_k v (n_r ≤ 2, in closed form).
    fn margin(&self, th: &[f64], g: &mut [f64]) -> f64 {
        let q = self.n_r * self.n_r;
        let mut h = [Complex64::new(0.0, 0.0); 4];
        h[..q].copy_from_slice(self.term(0));
        for (k, t) in th.iter().enumerate() {
            for (hi, mi) in h[..q].iter_mut().zip(self.term(k + 1)) {
                *hi += mi * *t;
            }
        }
        let (lam, v) = if self.n_r == 1 {
            (
                h[0].re,
                [Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0)],
            )
        } else {
            min_eig_2(h[0].re, h[1], h[3].re)
        };
        for (k, gk) in g.iter_mut().enumerate() {
            *gk = quad(self.term(k + 1), &v[..self.n_r], self.n_r);
        }
        lam
    }
}

/// The concave objective: the worst sample margin and λ_min(P_ρ)·n_r, with a subgradient; and
/// which of them is the worst.
fn objective(samples: &[Sample], par: &Param, th: &[f64]) -> (f64, Vec<f64>, Binding) {
    let mut best = (f64::INFINITY, vec![0.0; par.dim()], Binding::Limit);
    let mut g = vec![0.0; par.dim()];
    for s in samples {
        let m = s.margin(th, &mut g);
        if m < best.0 || m.is_nan() {
            best.0 = m;
            best.1.copy_from_slice(&g);
            best.2 = if s.w.is_finite() {
                Binding::Freq(s.w)
            } else {
                Binding::Limit
            };
            if m.is_nan() {
                return best;
            }
        }
    }
    let (lp, v) = min_eig(par.p(th).map(|x| Complex64::new(x, 0.0)));
    let lp = lp * par.n_r as f64;
    if lp < best.0 {
        let mut g = vec![0.0; par.dim()];
        for (m, s) in par.basis.iter().enumerate() {
            let sc = s.map(|x| Complex64::new(x, 0.0));
            g[par.n_r + m] = (v.adjoint() * sc * &v)[(0, 0)].re * par.n_r as f64;
        }
        best = (lp, g, Binding::PositiveDefinite);
    }
    best
}

/// λ_min(P_ρ − A_ρᵀP_ρA_ρ) relative to the size of its terms ([`reset_margin`]; must be ≥ 0) and
/// a subgradient of λ_min.
fn reset_condition(par: &Param, a_rho: &DMatrix<f64>, th: &[f64]) -> (f64, Vec<f64>) {
    let p = par.p(th);
    let (lam, v) = reset_margin(&p, a_rho);
    let mut g = vec![0.0; par.dim()];
    for (j, s) in par.basis.iter().enumerate() {
        let d = s - a_rho.transpose() * s * a_rho;
        g[par.n_r + j] = (v.transpose() * d * &v)[(0, 0)];
    }
    (lam, g)
}

/// Search for (β, P_ρ) on the sweep `ws` (rad/s; DC may be included), the resetting states
/// `reset` of the closed loop with their reset matrix `a_rho` (n_r × n_r). A_cl must be Hurwitz
/// (the caller checks).
pub fn search(
    cl: &ClosedLoop,
    reset: &[usize],
    a_rho: &DMatrix<f64>,
    ws: &[f64],
) -> Result<Search> {
    let n_r = reset.len();
    if n_r == 0 || n_r > MAX_RESET_STATES {
        return Err(Error::Infeasible(format!(
            "the H_β search takes 1 to {MAX_RESET_STATES} resetting states, not {n_r}"
        )));
    }
    // β's scale: G_r against G_p over the sweep, so that the parameters are of one size.
    let probe = Param::new(n_r, 1.0);
    let raw = samples(cl, reset, ws, &probe)?;
    let norm = |z: &[Complex64]| z.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
    let ratio = |s: &Sample| norm(s.term(0)) / (1..=n_r).map(|k| norm(s.term(k))).sum::<f64>();
    let mut ratios: Vec<f64> = raw.iter().map(ratio).filter(|r| r.is_finite()).collect();
    ratios.sort_by(f64::total_cmp);
    let beta_scale = ratios
        .get(ratios.len() / 2)
        .copied()
        .unwrap_or(1.0)
        .max(1e-300);
    let par = Param::new(n_r, beta_scale);
    let smp = samples(cl, reset, ws, &par)?;
    let d = par.dim();
    // The ellipsoid: Σ β_k²/10⁸ + Σ (P_ρ's free entries)² ≤ 1 in scaled units. P_ρ ≻ 0 with trace 1
    // keeps the sum of their squares below 1/4, so it holds every β with ‖β‖ ≤ 8.6·10³ (√0.75·10⁴).
    let mut c = vec![0.0; d];
    let mut q = DMatrix::<f64>::zeros(d, d);
    for k in 0..d {
        q[(k, k)] = if k < n_r { 1e8 } else { 1.0 };
    }
    let tol = RESET_TOLERANCE;
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut worst = (f64::NEG_INFINITY, Binding::ResetCondition);
    // For concave F and θ in the current ellipsoid E, F(θ) ≤ F(c) + gᵀ(θ − c) ≤ F(c) + √(gᵀQg):
    // the least such bound caps every θ of the initial region.
    let mut upper = f64::INFINITY;
    let mut since_found = 0;
    for _ in 0..MAX_ITER_PER_DIM2 * d * d {
        let (rc, g_rc) = reset_condition(&par, a_rho, &c);
        let (g, f) = if rc < -tol {
            (g_rc, None)
        } else {
            let (f, g, w) = objective(&smp, &par, &c);
            if f.is_nan() {
                if best.is_none() {
                    worst = (f64::NEG_INFINITY, Binding::NotFinite);
                }
                break;
            }
            if f > worst.0 {
                worst = (f, w);
            }
            if f > 0.0 && best.as_ref().is_none_or(|b| f > b.0) {
                best = Some((f, c.clone()));
            }
            (g, Some(f))
        };
        let gv = DVector::from_column_slice(&g);
        let qg = &q * &gv;
        let gqg = gv.dot(&qg);
        if !(gqg.is_finite() && gqg > 0.0) {
            break;
        }
        if let Some(f) = f {
            upper = upper.min(f + gqg.sqrt());
        }
        if best.is_some() {
            since_found += 1;
            // Some more steps for a margin clear of rounding, then stop.
            if since_found > 10 * d * d {
                break;
            }
        } else if upper < 0.0 {
            break;
        }
        // Central cut keeping {θ : gᵀ(θ − c) ≥ 0}, where every better θ lies (concavity).
        let b = qg / gqg.sqrt();
        let df = d as f64;
        for k in 0..d {
            c[k] += b[k] / (df + 1.0);
        }
        q = if d == 1 {
            // In one dimension: bisection of the interval.
            &b * b.transpose() * 0.25
        } else {
            (&q - &b * b.transpose() * (2.0 / (df + 1.0))) * (df * df / (df * df - 1.0))
        };
    }
    Ok(match best {
        Some((margin, th)) => {
            let p = par.p(&th);
            Search::Found(HBetaCertificate {
                beta: par.beta(&th),
                p_rho: (0..n_r)
                    .map(|i| p.row(i).iter().copied().collect())
                    .collect(),
                margin,
            })
        }
        None => Search::NotFound {
            margin: worst.0,
            binding: worst.1,
            bound: upper,
        },
    })
}

#[cfg(test)]
mod tests;
