//! Steady-state metrics as exact integrals over the flow pieces of a run (docs/conventions.md "Metrics").
//!
//! Between events the run is ż = M z and e = q z, so over a piece of length δ starting in z:
//! - ∫ e = l(δ) z with l(δ) = q ∫₀^δ e^{Ms} ds (∫|e| is ±∫e: pieces end at zero crossings);
//! - ∫ e(t₀+s) e^{−jnω(t₀+s)} ds = e^{−jnωt₀} h_n(δ) z with h_n(δ) = q ∫₀^δ e^{Ms} e^{−jnωs} ds;
//! - ∫ e² by 8-point Gauss–Legendre on the exact e: Σᵢ (gᵢ z)² with rows gᵢ = √(wᵢδ) q e^{Mxᵢδ}.
//!   (The exact quadratic form zᵀW(δ)z would lose e² to cancellation: e = r − y is 10⁻⁵ of the
//!   state in a tracking loop, and W's rounding is relative to the state. Each gᵢ z is an e value
//!   with an absolute error of ε|z|, and the rule's error on a piece of Δ ≤ T/400 is ≤ 10⁻¹²).
//!
//! A full step is the common piece: its rows (gᵢ, l(Δ), h_n(Δ)) are stacked under the step
//! exponential, so the engine gets them from the same product that advances the state. A partial
//! step (up to a crossing, or cut by the window) uses e's Chebyshev series on the step, which is
//! first checked against the exact gᵢ z of that step: ∫e from its antiderivative, ∫e² and the
//! harmonics by 16-point Gauss–Legendre on it, max|e| at the roots of its derivative. Where the
//! series fails the check (a mode much faster than the step), the piece falls back to the dyadic
//! decomposition: l and h_n at the lengths δ_k = Δ/2^k follow from the finest level (a
//! second-order Taylor term) by doubling, l(2δ) = l(δ) + l(δ) e^{Mδ},
//! h_n(2δ) = h_n(δ) + e^{−jnωδ} h_n(δ) e^{Mδ}; pieces below Δ/2⁸ take ∫e² from their end values.
//! Nothing depends on the output samples, so RMS, IAE, max|e| and the harmonics of e are the same
//! whatever `samples` is.
//!
//! Its parts: this module holds the rows and the running sums (`Integrals`), `series` the fast
//! paths (a whole step from the stacked rows, a partial one from the series, max|e| of a series),
//! `dyadic` the exact fallback, and `finish` the period boundaries and the final metrics.

mod dyadic;
mod finish;
mod series;

pub(crate) use series::peak_between;

use num_complex::Complex64;

use super::flow::{dot, Flow};

/// Most harmonics of e a run can report (n = 1 … MAX_HARMONICS).
pub const MAX_HARMONICS: usize = 99;

/// Depth of the dyadic decomposition of the exact fallback (pieces down to Δ·2⁻⁴⁵).
pub(crate) const LEVELS: usize = 45;
/// Dyadic levels that carry a Gauss–Legendre rule for ∫e² (pieces down to Δ/2⁷).
const GL_LEVELS: usize = 8;

/// 8-point Gauss–Legendre nodes and weights on [0, 1].
pub(crate) const GL8: [(f64, f64); 8] = [
    (0.019855071751231912, 0.05061426814518853),
    (0.10166676129318664, 0.11119051722668721),
    (0.2372337950418355, 0.15685332293894344),
    (0.4082826787521751, 0.18134189168918083),
    (0.5917173212478248, 0.18134189168918083),
    (0.7627662049581645, 0.15685332293894344),
    (0.8983332387068134, 0.11119051722668721),
    (0.9801449282487681, 0.05061426814518853),
];

/// The analysed window: the last `periods` whole periods ending at `t1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Window {
    pub t0: f64,
    pub t1: f64,
    pub period: f64,
    pub periods: usize,
}

impl Window {
    /// The second half of the run in whole periods (at least the last period), or `None` when
    /// the run is shorter than one period.
    pub fn second_half(t_end: f64, period: f64) -> Option<Self> {
        let whole = (t_end / period * (1.0 + 1e-12)).floor();
        if whole.is_nan() || whole < 1.0 {
            return None;
        }
        let whole = whole as usize;
        let periods = (whole / 2).max(1);
        Some(Self {
            t0: (whole - periods) as f64 * period,
            t1: whole as f64 * period,
            period,
            periods,
        })
    }
}

/// e and ė at both ends of a step, exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ends {
    pub e_a: f64,
    pub e_b: f64,
    pub d_a: f64,
    pub d_b: f64,
}

/// Scratch for the exact fallback (never touched on the fast path).
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
}

impl Scratch {
    pub fn new(flow: &Flow) -> Self {
        Self {
            a: flow.buffer(),
            b: flow.buffer(),
            c: flow.buffer(),
            d: flow.buffer(),
        }
    }
}

/// Precomputed rows and the running sums.
#[derive(Debug, Clone)]
pub(crate) struct Integrals {
    window: Window,
    w: f64,
    n: usize,
    q: Vec<f64>,
    qm: Vec<f64>,
    /// Gauss–Legendre rows gᵢ(δ_k) for k < GL_LEVELS; l(δ_k), h_n(δ_k) (real and imaginary
    /// parts) for k = 0 … LEVELS.
    quad: Vec<Vec<Vec<f64>>>,
    lin: Vec<Vec<f64>>,
    harm: Vec<Vec<(Vec<f64>, Vec<f64>)>>,
    lengths: Vec<f64>,
    // Running sums over the window.
    e2: f64,
    abs: f64,
    max_abs: f64,
    coeff: Vec<Complex64>,
    rot: Vec<Complex64>,
    /// States at t₀ + kT (k = 0 … periods), for the periodicity test.
    boundary: Vec<Option<Vec<f64>>>,
    /// Index of the first boundary not recorded yet.
    next_boundary: usize,
    /// Partial pieces that took the exact dyadic path (the series failed its check).
    pub fallbacks: usize,
}

impl Integrals {
    /// `n_harm` harmonics of e (n = 1 … n_harm) are accumulated besides RMS, IAE and max|e|;
    /// `q`, `qm` = q M are the rows of e and ė.
    pub fn new(flow: &Flow, q: &[f64], qm: &[f64], window: Window, n_harm: usize) -> Self {
        let n = flow.n;
        let n_harm = n_harm.min(MAX_HARMONICS);
        let w = std::f64::consts::TAU / window.period;
        let lengths: Vec<f64> = (0..=LEVELS)
            .map(|k| flow.step / 2f64.powi(k as i32))
            .collect();
        let d = lengths[LEVELS];
        let quad = (0..GL_LEVELS)
            .map(|k| {
                GL8.iter()
                    .map(|&(x, wt)| {
                        let s = (wt * lengths[k]).sqrt();
                        flow.row_at(q, x * lengths[k])
                            .into_iter()
                            .map(|v| v * s)
                            .collect()
                    })
                    .collect()
            })
            .collect();
        let mut lin = vec![vec![0.0; n]; LEVELS + 1];
        lin[LEVELS] = q
            .iter()
            .zip(qm)
            .map(|(a, b)| a * d + b * (d * d / 2.0))
            .collect();
        // h_n(δ) ≈ q δ + (q M − jnω q) δ²/2 at the finest level.
        let mut harm: Vec<Vec<(Vec<f64>, Vec<f64>)>> = vec![Vec::new(); LEVELS + 1];
        harm[LEVELS] = (1..=n_harm)
            .map(|k| {
                let nw = k as f64 * w;
                let re = q
                    .iter()
                    .zip(qm)
                    .map(|(a, b)| a * d + b * (d * d / 2.0))
                    .collect();
                let im = q.iter().map(|a| -nw * a * (d * d / 2.0)).collect();
                (re, im)
            })
            .collect();
        for lev in (0..LEVELS).rev() {
            let p = flow.dyadic(lev + 1);
            let dl = lengths[lev + 1];
            let next = p.left(&lin[lev + 1]);
            lin[lev] = lin[lev + 1].iter().zip(&next).map(|(a, b)| a + b).collect();
            harm[lev] = harm[lev + 1]
                .iter()
                .enumerate()
                .map(|(i, (re, im))| {
                    let rot = Complex64::from_polar(1.0, -((i + 1) as f64) * w * dl);
                    let (pr, pi) = (p.left(re), p.left(im));
                    let re2 = (0..n)
                        .map(|j| re[j] + pr[j] * rot.re - pi[j] * rot.im)
                        .collect();
                    let im2 = (0..n)
                        .map(|j| im[j] + pr[j] * rot.im + pi[j] * rot.re)
                        .collect();
                    (re2, im2)
                })
                .collect();
        }
        Self {
            window,
            w,
            n,
            q: q.to_vec(),
            qm: qm.to_vec(),
            quad,
            lin,
            harm,
            lengths,
            e2: 0.0,
            abs: 0.0,
            max_abs: 0.0,
            coeff: vec![Complex64::new(0.0, 0.0); n_harm],
            rot: vec![Complex64::new(0.0, 0.0); n_harm],
            boundary: vec![None; window.periods + 1],
            next_boundary: 0,
            fallbacks: 0,
        }
    }

    /// The rows a full step needs, in the order `full` reads their values: g₁ … g₈, l(Δ), then
    /// Re h_n(Δ), Im h_n(Δ) for n = 1 … n_harm.
    pub fn full_rows(&self) -> Vec<&[f64]> {
        let mut rows: Vec<&[f64]> = self.quad[0].iter().map(|r| r.as_slice()).collect();
        rows.push(&self.lin[0]);
        for (re, im) in &self.harm[0] {
            rows.push(re);
            rows.push(im);
        }
        rows
    }

    /// [a, b] meets the window (boundaries included).
    pub fn overlaps(&self, a: f64, b: f64) -> bool {
        b >= self.window.t0 && a <= self.window.t1
    }

    fn e(&self, z: &[f64]) -> f64 {
        dot(&self.q, &z[..self.n])
    }

    fn de(&self, z: &[f64]) -> f64 {
        dot(&self.qm, &z[..self.n])
    }

    /// e^{−jnωt} for n = 1 … n_harm into `self.rot`.
    fn rotations(&mut self, t: f64) {
        let r1 = Complex64::from_polar(1.0, -self.w * t);
        let mut r = Complex64::new(1.0, 0.0);
        for slot in &mut self.rot {
            r *= r1;
            *slot = r;
        }
    }

    /// Whether a full step from `t` lies inside the window.
    pub fn inside(&self, t: f64, len: f64) -> bool {
        t >= self.window.t0 && t + len <= self.window.t1
    }
}
