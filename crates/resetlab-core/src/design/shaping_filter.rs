//! The shaping filter C_s of the reset trigger, designed as the TU Delft toolbox's
//! `design_Cs_maxPhase` poses it (docs/conventions.md, "The C_s designer"), solved here by
//! elimination and a scan instead of `fmincon`.
//!
//! **The filter.** C_s(x) = A(x)/B(x), x = s/ω_r (ω_r the reset element's corner),
//! A = Σ a_k x^k, B = Σ b_k x^k, k = 0 … p, a₀ = b₀ = 1, A and B stable.
//!
//! **The toolbox's conditions.** With P(x) = A(x)B(−x) = Σ c_n x^n, for m = 1 … p
//! Eq_m: c_{2m−2} + c_{2m−1} = 0. Why they matter: on the imaginary axis B(−jν) is the conjugate
//! of B(jν), so P(jν) = C_s(jν)|B(jν)|² carries C_s's phase. Eq_m says exactly that
//! P(x) = (1 − x)Q(x²) + c_{2p}x^{2p} (Q of degree p − 1, c_{2p} = (−1)^p a_p b_p), hence
//!
//! tan ∠C_s(jν) = −ν Q(−ν²) / (Q(−ν²) + a_p b_p ν^{2p}).
//!
//! Where a_p b_p ν^{2p} is negligible, ∠C_s = −arctan ν, the phase of the base-linear FORE
//! 1/(s/ω_r + 1): the trigger q = C_s v is in phase with the element's linear state, the resets
//! fall on its zero crossings and change nothing, and the element's first harmonic is its
//! base-linear one (its gain kept); where a_p b_p ν^{2p} dominates, ∠C_s → 0 and the element
//! resets as without C_s. The toolbox states Eq_m without derivation (it cites the thesis);
//! this is what they provably do.
//!
//! **The problem** (the toolbox's, its defaults fixed): maximise φ(ω_pk) = ∠C_s(jω_pk) subject to
//! Eq_1 … Eq_p; a_p = k_∞ b_p; dφ/dω = 0 at ω_pk, d²φ/dω² < 0 there and φ ≤ φ(ω_pk) over
//! ω_pk·10^{±0.6} (the toolbox's 9 points, here 241); φ(ω_pk) ≤ φ_max if a cap is given; every
//! root of A and B with damping ≥ [`CS_MIN_DAMPING`] and within [`CS_ROOT_SPAN`] of ω_pk (the
//! toolbox's section bounds). 2p unknowns, p + 2 equations: p = 2 leaves isolated points, each
//! order above one more degree of freedom.
//!
//! **The method.** Eq_m leave P fixed by Q's p − 1 free coefficients and h = a_p b_p; with
//! R = Q(−ν²), dφ/dν = N/|P(jν)|², N = −R² + hν^{2p}((2p − 1)R − νR′), linear in h: the peak
//! condition gives h. P's 2p roots must split p / p, A taking the left ones and B(−x) the right
//! ones (the only stable factorisation; a₀ = b₀ = 1 fix the scale), so k_∞ = Π_right|ρ|/Π_left|ρ|.
//! One equation ln k(Q) = ln k_∞ remains: for p = 2 a scan of Q's coefficient (4001 points) for
//! sign changes, each bisected to the last bits; for p = 3, 4 the same scan of the top free
//! coefficient (201 points; in the polish 401 for p = 3, 301 for p = 4) inside a maximisation over
//! the others (a grid of 601 points for p = 3, of 31 × 31 for p = 4 in coordinates where its
//! solutions are not a thin band, then Nelder–Mead from the three best). Every root found is
//! checked against every inequality, the best kept, and the result evaluated afresh from its
//! coefficients ([`cs_residuals`]).
//!
//! **Infeasible.** p = 1 is closed form: a₁ = k/(1 − k), b₁ = 1/(1 − k) (stable for 0 < k < 1),
//! a lag whose only stationary phase is a minimum at ν = (1 − k)/√k: never a peak. For p ≥ 2 a
//! problem without a solution is said so, with the point nearest to k_∞ and the k_∞ reached
//! (the toolbox's own example, p = 2, k_∞ = 0.3, ω_pk = 3.24 ω_r, reaches only k_∞ ≥ 0.588
//! for a maximum there).

pub(super) mod candidate;

use num_complex::Complex64;

pub use candidate::{CS_BAND_DECADES, CS_MIN_DAMPING, CS_ROOT_SPAN};

use crate::catalogue::FactorSpec;
use crate::design::Block;
use crate::error::{self, Error, Param, Result};
use candidate::{band_excess, from_roots, phase, poly_roots, slope_curvature, split};

mod search;

/// Highest order p the designer takes (the toolbox's example uses 2, its documentation 4).
/// Above it the search space has three or more dimensions, which its grids do not cover.
pub const CS_MAX_ORDER: usize = 4;

/// What to design: rad/s; the phase cap in rad.
#[derive(Debug, Clone, PartialEq)]
pub struct CsDesignSpec {
    /// p, 1 … [`CS_MAX_ORDER`].
    pub order: usize,
    /// ω_r: x = s/ω_r (the reset element's corner).
    pub w_r: f64,
    /// ω_pk: where C_s's phase has its maximum.
    pub w_pk: f64,
    /// k_∞ = a_p/b_p = C_s(∞) > 0.
    pub k_inf: f64,
    /// φ_max: the phase at ω_pk must not exceed it.
    pub phase_cap: Option<f64>,
}

/// Whether the problem has a solution.
#[derive(Debug, Clone, PartialEq)]
pub enum CsVerdict {
    Feasible,
    /// No C_s meets every constraint: `residual` is the least-infeasible point's largest
    /// violation ([`CsResiduals::max_violation`]; ∞ where there is no point at all), `message`
    /// says which constraint cannot be met and what was reached.
    Infeasible {
        residual: f64,
        message: String,
    },
}

/// Every constraint of the problem evaluated from the coefficients (each ≈ 0 or of the sign
/// its doc says for a feasible C_s).
#[derive(Debug, Clone, PartialEq)]
pub struct CsResiduals {
    /// Eq_1 … Eq_p: c_{2m−2} + c_{2m−1} of A(x)B(−x).
    pub eq: Vec<f64>,
    /// a_p/(b_p k_∞) − 1.
    pub k_inf: f64,
    /// dφ/d ln ω at ω_pk (rad).
    pub slope: f64,
    /// d²φ/d(ln ω)² at ω_pk (rad), < 0.
    pub curvature: f64,
    /// max φ(ω) − φ(ω_pk) over ω_pk·10^{±0.6}, ω ≠ ω_pk (rad), ≤ 0.
    pub band_excess: f64,
    /// Smallest −Re r/|r| over A's and B's roots, ≥ [`CS_MIN_DAMPING`].
    pub min_damping: f64,
    /// Largest |log₁₀(|r|/ν_pk)| over the roots (decades), ≤ 4.
    pub root_decades: f64,
    /// φ(ω_pk) − φ_max (rad), ≤ 0; absent without a cap.
    pub cap_excess: Option<f64>,
}

impl CsResiduals {
    /// The largest violation of any constraint (0 when all hold).
    pub fn max_violation(&self) -> f64 {
        let pos = |v: f64| {
            if v.is_nan() {
                f64::INFINITY
            } else {
                v.max(0.0)
            }
        };
        self.eq
            .iter()
            .map(|v| pos(v.abs()))
            .chain([
                pos(self.k_inf.abs()),
                pos(self.slope.abs()),
                pos(self.curvature),
                pos(self.band_excess),
                pos(CS_MIN_DAMPING - self.min_damping),
                pos(self.root_decades - CS_ROOT_SPAN.log10()),
                self.cap_excess.map_or(0.0, pos),
            ])
            .fold(0.0, f64::max)
    }
}

/// A C_s: ascending coefficients in x = s/ω_r.
#[derive(Debug, Clone, PartialEq)]
pub struct CsFilter {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub w_r: f64,
}

impl CsFilter {
    /// C_s(jω) = A(jω/ω_r)/B(jω/ω_r), ω in rad/s.
    pub fn response(&self, w: f64) -> Complex64 {
        let x = Complex64::new(0.0, w / self.w_r);
        candidate::horner_d(&self.a, x).0 / candidate::horner_d(&self.b, x).0
    }

    /// The filter as a loop block: one `tf` factor, descending powers of s in rad/s,
    /// Σ a_k (s/ω_r)^k → coefficient a_k/ω_r^k of s^k.
    pub fn block(&self) -> Block {
        let desc = |c: &[f64]| -> Vec<f64> {
            let mut scale = 1.0;
            let mut out: Vec<f64> = c
                .iter()
                .map(|v| {
                    let s = v * scale;
                    scale /= self.w_r;
                    s
                })
                .collect();
            out.reverse();
            out
        };
        Block::of(FactorSpec::Tf {
            num: desc(&self.a),
            den: desc(&self.b),
        })
    }
}

/// The designer's answer.
#[derive(Debug, Clone, PartialEq)]
pub struct CsDesign {
    pub spec: CsDesignSpec,
    /// The solution, or for an infeasible problem its least-infeasible point; absent where no
    /// C_s of this order has k_∞ and a stable factorisation at all (`verdict` says why).
    pub filter: Option<CsFilter>,
    /// φ(ω_pk) (rad, unwrapped from 0 at ω = 0) and the constraints, of `filter`.
    pub phase_at_peak: Option<f64>,
    pub residuals: Option<CsResiduals>,
    /// Where the phase is highest over ω_pk·10^{±3} (rad/s): ω_pk for a solution whose phase
    /// has no higher peak outside the band; absent where the highest phase is at an end of that
    /// range (no peak inside it, e.g. an order-1 lag).
    pub peak_w: Option<f64>,
    pub verdict: CsVerdict,
}

impl CsDesign {
    /// No C_s yet: infeasible with `message` and an infinite residual (a search then fills in
    /// what it found).
    fn none(spec: &CsDesignSpec, message: String) -> Self {
        Self {
            spec: spec.clone(),
            filter: None,
            phase_at_peak: None,
            residuals: None,
            peak_w: None,
            verdict: CsVerdict::Infeasible {
                residual: f64::INFINITY,
                message,
            },
        }
    }

    pub fn feasible(&self) -> bool {
        self.verdict == CsVerdict::Feasible
    }

    /// The solution as a loop block ([`CsFilter::block`]); an error for an infeasible problem.
    pub fn block(&self) -> Result<Block> {
        match (&self.verdict, &self.filter) {
            (CsVerdict::Feasible, Some(f)) => Ok(f.block()),
            (CsVerdict::Infeasible { message, .. }, _) => Err(Error::Infeasible(message.clone())),
            (CsVerdict::Feasible, None) => Err(Error::Infeasible("no C_s was found".into())),
        }
    }
}

/// Tolerance of the verdict: every constraint of [`cs_residuals`] to 1e-6.
pub const CS_TOLERANCE: f64 = 1e-6;

/// Solve the toolbox's C_s problem (module docs).
pub fn design_cs(spec: &CsDesignSpec) -> Result<CsDesign> {
    validate(spec)?;
    let nu = spec.w_pk / spec.w_r;
    if spec.order == 1 {
        return order_one(spec);
    }
    let found = search::run(spec.order, nu, spec.k_inf.ln(), spec.phase_cap);
    let mut design = CsDesign::none(spec, found.message(spec));
    let Some(u) = found.best.as_ref().or(found.nearest.as_ref()) else {
        return Ok(design);
    };
    let s =
        split(spec.order, nu, u).ok_or_else(|| Error::Infeasible("lost the C_s found".into()))?;
    let (zeros, poles) = s.zeros_poles(nu);
    let filter = CsFilter {
        a: from_roots(&zeros),
        b: from_roots(&poles),
        w_r: spec.w_r,
    };
    fill(&mut design, filter)?;
    if found.best.is_some() {
        let worst = design
            .residuals
            .as_ref()
            .map_or(f64::INFINITY, |r| r.max_violation());
        design.verdict = if worst <= CS_TOLERANCE {
            CsVerdict::Feasible
        } else {
            CsVerdict::Infeasible {
                residual: worst,
                message: format!("the C_s found fails its own check by {worst:e}"),
            }
        };
    } else if let (CsVerdict::Infeasible { residual, .. }, Some(r)) =
        (&mut design.verdict, &design.residuals)
    {
        *residual = r.max_violation();
    }
    Ok(design)
}

/// The filter's phase, residuals and peak, into `design`.
fn fill(design: &mut CsDesign, filter: CsFilter) -> Result<()> {
    let r = cs_residuals(&filter.a, &filter.b, &design.spec)?;
    let nu = design.spec.w_pk / design.spec.w_r;
    let (zeros, poles) = roots_of(&filter)?;
    design.phase_at_peak = Some(phase(&zeros, &poles, nu));
    design.peak_w = peak(&zeros, &poles, nu).map(|v| v * design.spec.w_r);
    design.residuals = Some(r);
    design.filter = Some(filter);
    Ok(())
}

fn roots_of(f: &CsFilter) -> Result<(Vec<Complex64>, Vec<Complex64>)> {
    let none = || Error::Infeasible("the roots of C_s could not be computed".into());
    Ok((
        poly_roots(&f.a).ok_or_else(none)?,
        poly_roots(&f.b).ok_or_else(none)?,
    ))
}

/// ν of the highest phase over ν_pk·10^{±3}: 601 log-spaced points, then golden section
/// between the best one's neighbours; `None` at an end of the range.
fn peak(zeros: &[Complex64], poles: &[Complex64], nu_pk: f64) -> Option<f64> {
    let n = 601;
    let t = |i: usize| nu_pk.log10() - 3.0 + 6.0 * i as f64 / (n - 1) as f64;
    let f = |t: f64| phase(zeros, poles, 10f64.powf(t));
    let best = (0..n)
        .max_by(|&i, &j| f(t(i)).total_cmp(&f(t(j))))
        .filter(|&i| i > 0 && i < n - 1)?;
    let (mut lo, mut hi) = (t(best - 1), t(best + 1));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (c, d) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(c) >= f(d) {
            hi = d;
        } else {
            lo = c;
        }
    }
    Some(10f64.powf(0.5 * (lo + hi)))
}

/// Every constraint of the problem for given coefficients (ascending in x = s/ω_r, p + 1 each,
/// a₀ = b₀ = 1), evaluated from them alone: the conditions by the product A(x)B(−x), the phase and its
/// derivatives from the roots of A and B (companion matrices).
pub fn cs_residuals(a: &[f64], b: &[f64], spec: &CsDesignSpec) -> Result<CsResiduals> {
    validate(spec)?;
    let p = spec.order;
    if a.len() != p + 1 || b.len() != p + 1 {
        return Err(Error::Dimension(format!(
            "C_s of order {p} needs {} coefficients in A and B, got {} and {}",
            p + 1,
            a.len(),
            b.len()
        )));
    }
    for &v in a.iter().chain(b) {
        error::finite("a C_s coefficient", v)?;
    }
    if a[0] != 1.0 || b[0] != 1.0 {
        return Err(Error::Parameter {
            name: Param::Named("a₀ (and b₀) of C_s"),
            requirement: "must be 1 (C_s(0) = 1, the problem's normalisation)",
            value: if a[0] != 1.0 { a[0] } else { b[0] },
        });
    }
    let mut c = vec![0.0; 2 * p + 1];
    for (k, ak) in a.iter().enumerate() {
        for (l, bl) in b.iter().enumerate() {
            c[k + l] += ak * bl * if l.is_multiple_of(2) { 1.0 } else { -1.0 };
        }
    }
    let eq = (1..=p).map(|m| c[2 * m - 2] + c[2 * m - 1]).collect();
    let f = CsFilter {
        a: a.to_vec(),
        b: b.to_vec(),
        w_r: spec.w_r,
    };
    let (zeros, poles) = roots_of(&f)?;
    let nu = spec.w_pk / spec.w_r;
    let (slope, curvature) = slope_curvature(&zeros, &poles, nu);
    let (excess, at) = band_excess(&zeros, &poles, nu);
    let all = || zeros.iter().chain(&poles);
    Ok(CsResiduals {
        eq,
        k_inf: a[p] / (b[p] * spec.k_inf) - 1.0,
        slope,
        curvature,
        band_excess: excess,
        min_damping: all()
            .map(|r| -r.re / r.norm())
            .fold(f64::INFINITY, f64::min),
        root_decades: all()
            .map(|r| (r.norm() / nu).log10().abs())
            .fold(0.0, f64::max),
        cap_excess: spec.phase_cap.map(|cap| at - cap),
    })
}

fn validate(spec: &CsDesignSpec) -> Result<()> {
    if !(1..=CS_MAX_ORDER).contains(&spec.order) {
        return Err(Error::Parameter {
            name: Param::Named("C_s order p"),
            requirement: "must be an integer in 1 … 4",
            value: spec.order as f64,
        });
    }
    error::frequency("ω_r (the C_s corner)", spec.w_r)?;
    error::frequency("ω_pk (the C_s phase peak)", spec.w_pk)?;
    error::positive("k_∞ (the C_s high-frequency gain)", spec.k_inf)?;
    if let Some(cap) = spec.phase_cap {
        error::finite("the C_s phase cap", cap)?;
    }
    Ok(())
}

/// p = 1: Eq_1 is b₁ = a₁ + 1 and k_∞ fixes a₁ = k/(1 − k); for 0 < k < 1 a stable lag whose
/// phase's only stationary point ν = 1/√(a₁b₁) = (1 − k)/√k is a minimum.
fn order_one(spec: &CsDesignSpec) -> Result<CsDesign> {
    let k = spec.k_inf;
    let mut design = CsDesign::none(
        spec,
        format!(
            "an order-1 C_s with k_∞ = {k} is not stable (Eq_1 gives b₁ = 1/(1 − k_∞), which \
             needs k_∞ < 1); an order-1 C_s never has a phase maximum: use order ≥ 2"
        ),
    );
    if k < 1.0 {
        let filter = CsFilter {
            a: vec![1.0, k / (1.0 - k)],
            b: vec![1.0, 1.0 / (1.0 - k)],
            w_r: spec.w_r,
        };
        fill(&mut design, filter)?;
        let residual = design
            .residuals
            .as_ref()
            .map_or(f64::INFINITY, |r| r.max_violation());
        design.verdict = CsVerdict::Infeasible {
            residual,
            message: format!(
                "an order-1 C_s is fixed by k_∞ (a₁ = k/(1 − k), b₁ = 1/(1 − k)): a lag whose \
                 phase has its only stationary point, a minimum, at ω = {:e} rad/s \
                 ((1 − k)/√k · ω_r); it has no phase maximum: use order ≥ 2",
                (1.0 - k) / k.sqrt() * spec.w_r
            ),
        };
    }
    Ok(design)
}
