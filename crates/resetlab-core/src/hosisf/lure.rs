//! The Lur'e form of a reset control loop (docs/conventions.md, "Closed-loop frequency analysis"): the reset
//! element R between four linear transfer functions,
//!
//! z = G_wz w + G_uz u_R,   y_R = G_wy w + G_uy u_R,   u_R = R(y_R),
//!
//! with w = r (exogenous), z = e (performance), y_R the reset input, u_R the reset output.
//!
//! The loop is held as paths, not as four finished transfer functions, so a shaping filter in the
//! reset path and a parallel linear path fit without changing anything downstream:
//!
//! e → C_s → ┬→ R ───┬→ (+) → C_post → y,   e = r − y,
//!           └→ C_par┘
//!
//! gives, with P_par = C_post C_par C_s (the purely linear loop through the parallel path),
//! G_wz = 1/(1 + P_par), G_uz = −C_post/(1 + P_par), G_wy = C_s/(1 + P_par),
//! G_uy = −C_s C_post/(1 + P_par). The paper's loop has C_s = 1, no C_par, and C_post = L_lin
//! (lead, PID, plant): G_wz = G_wy = 1, G_uz = G_uy = −L_lin.

use std::sync::Arc;

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::design::{BuiltDesign, Lead, LeadKind};
use crate::element::ResetElement;
use crate::error::{Error, Result};
use crate::hosidf::{harmonics_at, Modal};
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

/// How one block of a chain is evaluated.
#[derive(Clone)]
enum Evaluator {
    State(Resolvent),
    /// A closed-form evaluation of the same transfer function (faster, and more accurate than
    /// a realisation with a large feedthrough or repeated poles).
    Formula(Arc<dyn Fn(Complex64) -> Complex64 + Send + Sync>),
}

impl Evaluator {
    fn mul_many(&self, s: &[Complex64], out: &mut [Complex64]) {
        match self {
            Evaluator::State(r) => r.mul_many(s, out),
            Evaluator::Formula(f) => {
                for (o, &sk) in out.iter_mut().zip(s) {
                    *o *= f(sk);
                }
            }
        }
    }

    fn eval(&self, s: Complex64) -> Complex64 {
        match self {
            Evaluator::State(r) => r.eval(s),
            Evaluator::Formula(f) => f(s),
        }
    }
}

impl std::fmt::Debug for Evaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Evaluator::State(r) => r.fmt(f),
            Evaluator::Formula(_) => f.write_str("Formula(..)"),
        }
    }
}

/// A series chain of linear blocks, first block first; empty means the unit gain. Each block is a
/// state space (kept for time-domain use) evaluated either through its prepared Schur form or by
/// a closed-form formula of the same transfer function.
#[derive(Debug, Clone)]
pub struct Chain {
    blocks: Vec<StateSpace>,
    evaluators: Vec<Evaluator>,
}

impl Chain {
    /// The chain of `blocks` (first block first), each evaluated through its realisation.
    pub fn new(blocks: Vec<StateSpace>) -> Result<Self> {
        let mut chain = Self::unit();
        for b in blocks {
            chain.push(b)?;
        }
        Ok(chain)
    }

    /// The unit gain.
    pub fn unit() -> Self {
        Self {
            blocks: Vec::new(),
            evaluators: Vec::new(),
        }
    }

    /// Append a block evaluated through its realisation.
    pub fn push(&mut self, sys: StateSpace) -> Result<()> {
        self.evaluators
            .push(Evaluator::State(Resolvent::new(&sys)?));
        self.blocks.push(sys);
        Ok(())
    }

    /// Append a block whose transfer function `formula` gives in closed form; `sys` is its
    /// realisation (the two must agree: the caller's tests check that they do).
    pub fn push_formula(
        &mut self,
        sys: StateSpace,
        formula: impl Fn(Complex64) -> Complex64 + Send + Sync + 'static,
    ) {
        self.evaluators.push(Evaluator::Formula(Arc::new(formula)));
        self.blocks.push(sys);
    }

    /// The blocks, first first.
    pub fn blocks(&self) -> &[StateSpace] {
        &self.blocks
    }

    /// The whole chain as one state space.
    pub fn state_space(&self) -> StateSpace {
        StateSpace::chain(&self.blocks)
    }

    /// The product of the blocks' transfer functions at s.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.evaluators
            .iter()
            .fold(Complex64::new(1.0, 0.0), |acc, e| acc * e.eval(s))
    }

    /// out\[k\] = the chain at s\[k\].
    pub fn eval_many(&self, s: &[Complex64], out: &mut [Complex64]) {
        out.iter_mut().for_each(|o| *o = Complex64::new(1.0, 0.0));
        for e in &self.evaluators {
            e.mul_many(s, out);
        }
    }
}

/// G_wz, G_uz, G_wy, G_uy at one complex frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LureAt {
    pub wz: Complex64,
    pub uz: Complex64,
    pub wy: Complex64,
    pub uy: Complex64,
}

/// How the reset element's describing functions are evaluated over a sweep.
#[derive(Debug, Clone)]
enum ElementPath {
    /// The modal HOSIDF (one eigen-decomposition per design).
    Modal(Modal),
    /// The direct formulas, for an A that is not safely diagonalisable.
    Direct,
    /// No reset element (a linear loop): R = 1.
    Linear,
}

/// A reset control loop in Lur'e form, prepared for frequency sweeps.
#[derive(Debug, Clone)]
pub struct LureForm {
    /// The reset element R; `None` for a linear loop (R = 1: H₁ = R_bl = 1, no harmonics).
    pub element: Option<ResetElement>,
    shaping: Chain,
    parallel: Option<Chain>,
    post: Chain,
    base_linear: Option<Resolvent>,
    path: ElementPath,
}

impl LureForm {
    /// The loop e → C_s → {R, C_par} → (+) → C_post → y, e = r − y (module docs). `shaping` is C_s
    /// (unit if empty), `parallel` the optional C_par, `post` everything after the sum.
    pub fn new(
        element: Option<ResetElement>,
        shaping: Chain,
        parallel: Option<Chain>,
        post: Chain,
    ) -> Result<Self> {
        let base_linear = element
            .as_ref()
            .map(|e| Resolvent::new(&e.sys))
            .transpose()?;
        let path = match &element {
            None => ElementPath::Linear,
            Some(e) => Modal::new(e).map_or(ElementPath::Direct, ElementPath::Modal),
        };
        Ok(Self {
            element,
            shaping,
            parallel,
            post,
            base_linear,
            path,
        })
    }

    /// The paper's loop (Fig. closed-loop) of a built design: C_s = 1, no parallel path,
    /// C_post = lead (with its low-pass) · PI · tamed derivative · plant. For a PID design the
    /// reset element is absent and the loop is linear. The lead and the PID are evaluated by their
    /// formulas (the lead's realisation has a feedthrough of (ω_f/ω_r)², which costs a Schur form
    /// digits at low frequencies), the plant through its realisation.
    pub fn from_design(design: &BuiltDesign) -> Result<Self> {
        let mut post = Chain::unit();
        let w_f = design.w_f;
        let lead = design.lead.clone();
        // The FOSRE numerator's CRONE factor with its corners computed once (`Crone::eval`
        // recomputes them per call): (s/ω_r² + 2β/ω_r)/CRONE(s) + 1 (docs/conventions.md "CgLp").
        let crone = match &lead {
            Some(Lead {
                kind: LeadKind::Fosre { w_ra, beta, crone },
                alpha,
            }) => Some((alpha * w_ra, *beta, crone.zeros(), crone.poles())),
            _ => None,
        };
        post.push_formula(design.lead_state_space()?, move |s| {
            let one = Complex64::new(1.0, 0.0);
            match (&lead, &crone) {
                (Some(l), Some((w_r, beta, zeros, poles))) => {
                    let c: Complex64 = zeros
                        .iter()
                        .zip(poles)
                        .map(|(z, p)| (one + s / z) / (one + s / p))
                        .product();
                    ((s / (w_r * w_r) + 2.0 * beta / w_r) / c + 1.0) * l.lpf_eval(w_f, s)
                }
                (Some(l), None) => l.eval_no_lpf(s) * l.lpf_eval(w_f, s),
                (None, _) => 1.0 / ((s / w_f) * (s / w_f) + 2.0 * s / w_f + 1.0),
            }
        });
        let (kp, w_i, w_d, w_t) = (design.kp, design.w_i, design.w_d, design.w_t);
        post.push_formula(design.controller_state_space()?, move |s| {
            kp * (1.0 + w_i / s) * (s / w_d + 1.0) / (s / w_t + 1.0)
        });
        post.push(design.plant.clone())?;
        Self::new(design.element.clone(), Chain::unit(), None, post)
    }

    /// The shaping filter C_s in the reset path.
    pub fn shaping(&self) -> &Chain {
        &self.shaping
    }

    /// The parallel linear path C_par, if any.
    pub fn parallel(&self) -> Option<&Chain> {
        self.parallel.as_ref()
    }

    /// Everything after the sum (for the paper's loop, L_lin).
    pub fn post(&self) -> &Chain {
        &self.post
    }

    /// The four transfer functions at s.
    pub fn eval(&self, s: Complex64) -> LureAt {
        let cs = self.shaping.eval(s);
        let post = self.post.eval(s);
        let sens = match &self.parallel {
            None => Complex64::new(1.0, 0.0),
            Some(par) => 1.0 / (1.0 + post * par.eval(s) * cs),
        };
        LureAt {
            wz: sens,
            uz: -post * sens,
            wy: cs * sens,
            uy: -cs * post * sens,
        }
    }

    /// The four transfer functions at every s\[k\] into out\[k\]; `work` is scratch space.
    pub fn eval_many(&self, s: &[Complex64], work: &mut Vec<Complex64>, out: &mut [LureAt]) {
        let k = s.len();
        work.resize(3 * k, Complex64::ZERO);
        let (cs, rest) = work.split_at_mut(k);
        let (post, par) = rest.split_at_mut(k);
        self.shaping.eval_many(s, cs);
        self.post.eval_many(s, post);
        if let Some(p) = &self.parallel {
            p.eval_many(s, par);
        }
        for i in 0..k {
            let sens = match &self.parallel {
                None => Complex64::new(1.0, 0.0),
                Some(_) => 1.0 / (1.0 + post[i] * par[i] * cs[i]),
            };
            out[i] = LureAt {
                wz: sens,
                uz: -post[i] * sens,
                wy: cs[i] * sens,
                uy: -cs[i] * post[i] * sens,
            };
        }
    }

    /// R_bl at every s\[k\] into out\[k\] (1 for a linear loop).
    pub fn base_linear_element_many(&self, s: &[Complex64], out: &mut [Complex64]) {
        out.iter_mut().for_each(|o| *o = Complex64::new(1.0, 0.0));
        if let Some(r) = &self.base_linear {
            r.mul_many(s, out);
        }
    }

    /// G_wz at s.
    pub fn g_wz(&self, s: Complex64) -> Complex64 {
        self.eval(s).wz
    }

    /// G_uz at s.
    pub fn g_uz(&self, s: Complex64) -> Complex64 {
        self.eval(s).uz
    }

    /// G_wy at s.
    pub fn g_wy(&self, s: Complex64) -> Complex64 {
        self.eval(s).wy
    }

    /// G_uy at s.
    pub fn g_uy(&self, s: Complex64) -> Complex64 {
        self.eval(s).uy
    }

    /// The reset element's base-linear transfer function R_bl at s (1 for a linear loop).
    pub fn base_linear_element(&self, s: Complex64) -> Complex64 {
        self.base_linear
            .as_ref()
            .map_or(Complex64::new(1.0, 0.0), |r| r.eval(s))
    }

    /// The element's HOSIDF H_n(ω) for the listed orders into `out` (D included in H₁).
    pub(crate) fn element_hosidf(&self, w: f64, ns: &[usize], out: &mut [Complex64]) -> Result<()> {
        match (&self.path, &self.element) {
            (ElementPath::Modal(m), _) => m.harmonics(w, ns, out),
            (ElementPath::Direct, Some(e)) => {
                let h = harmonics_at(e, w, ns)?;
                out.copy_from_slice(&h);
                Ok(())
            }
            _ => {
                for (slot, &n) in out.iter_mut().zip(ns) {
                    *slot = if n == 1 {
                        Complex64::new(1.0, 0.0)
                    } else {
                        Complex64::ZERO
                    };
                }
                Ok(())
            }
        }
    }
}
