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

use num_complex::Complex64;

use super::flow::{dot, refine, Cheb, Flow};
use super::SteadyState;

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

/// 16-point Gauss–Legendre nodes and weights on [0, 1] (exact for the series squared, degree 34,
/// to its last coefficients' size, and for the harmonics' factor e^{−jnωs} over a step of T/400).
const GL16: [(f64, f64); 16] = [
    (0.005299532504175031, 0.013576229705877088),
    (0.0277124884633837, 0.031126761969323728),
    (0.06718439880608412, 0.0475792558412463),
    (0.1222977958224985, 0.062314485627767036),
    (0.19106187779867811, 0.07479799440828835),
    (0.2709916111713863, 0.08457825969750132),
    (0.35919822461037054, 0.09130170752246182),
    (0.4524937450811813, 0.09472530522753432),
    (0.5475062549188188, 0.09472530522753432),
    (0.6408017753896295, 0.09130170752246182),
    (0.7290083888286136, 0.08457825969750132),
    (0.8089381222013219, 0.07479799440828835),
    (0.8777022041775016, 0.062314485627767036),
    (0.9328156011939159, 0.0475792558412463),
    (0.9722875115366163, 0.031126761969323728),
    (0.994700467495825, 0.013576229705877088),
];

/// Sub-intervals scanned for sign changes of e or ė on a partial piece.
const SCAN: usize = 16;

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
        for slot in self.rot.iter_mut() {
            r *= r1;
            *slot = r;
        }
    }

    /// Add a whole step from `t` (inside the window) on which e keeps `sign`, given the values of
    /// `full_rows` at its start state and |e| at an interior extremum, if any.
    pub fn full(&mut self, t: f64, vals: &[f64], sign: f64, ends: Ends, peak: Option<f64>) {
        self.e2 += vals[..8].iter().map(|v| v * v).sum::<f64>();
        self.abs += sign * vals[8];
        if !self.coeff.is_empty() {
            self.rotations(t);
            for (i, c) in self.coeff.iter_mut().enumerate() {
                let v = Complex64::new(vals[9 + 2 * i], vals[10 + 2 * i]);
                *c += v * self.rot[i];
            }
        }
        self.max_abs = self
            .max_abs
            .max(ends.e_a.abs())
            .max(ends.e_b.abs())
            .max(peak.unwrap_or(0.0));
    }

    /// Whether a full step from `t` lies inside the window.
    pub fn inside(&self, t: f64, len: f64) -> bool {
        t >= self.window.t0 && t + len <= self.window.t1
    }

    /// Add the piece [t + lo, t + hi] of a step from t whose e is the series `p`, cut to the
    /// window; e keeps `sign` on it, or (`None`) may change sign.
    pub fn part(&mut self, t: f64, p: &Cheb, lo: f64, hi: f64, sign: Option<f64>) {
        let lo = lo.max(self.window.t0 - t);
        let hi = hi.min(self.window.t1 - t);
        if hi.is_nan() || lo.is_nan() || hi <= lo {
            return;
        }
        let len = hi - lo;
        let mut vals = [0.0; 16];
        for (v, &(x, _)) in vals.iter_mut().zip(&GL16) {
            *v = p.eval(lo + x * len);
        }
        self.e2 += len
            * vals
                .iter()
                .zip(&GL16)
                .map(|(v, g)| g.1 * v * v)
                .sum::<f64>();
        let anti = p.integral();
        match sign {
            Some(s) => self.abs += s * (anti.eval(hi) - anti.eval(lo)),
            None => {
                // Split at the sign changes of e.
                let mut a = lo;
                let mut fa = p.eval(lo);
                let mut sum = 0.0;
                for i in 1..=SCAN {
                    let b = lo + len * i as f64 / SCAN as f64;
                    let fb = p.eval(b);
                    if fa * fb < 0.0 {
                        let s = fa.signum();
                        let d = p.derivative();
                        let r = refine(|x| (s * p.eval(x), s * d.eval(x)), a, b, 1e-15);
                        sum += (anti.eval(r) - anti.eval(a)).abs();
                        a = r;
                    }
                    fa = fb;
                }
                sum += (anti.eval(hi) - anti.eval(a)).abs();
                self.abs += sum;
            }
        }
        if !self.coeff.is_empty() {
            for (&v, &(x, wt)) in vals.iter().zip(&GL16) {
                self.rotations(t + lo + x * len);
                let f = v * wt * len;
                for (c, r) in self.coeff.iter_mut().zip(&self.rot) {
                    *c += r * f;
                }
            }
        }
        let peak = peak_of(p, lo, hi);
        self.max_abs = self
            .max_abs
            .max(p.eval(lo).abs())
            .max(p.eval(hi).abs())
            .max(peak);
    }

    /// The exact fallback for the piece [t + lo, t + hi] of a step from state `z` at t (cut to
    /// the window): the dyadic decomposition, splitting at a sign change of e when `sign` is None.
    #[allow(clippy::too_many_arguments)]
    pub fn part_exact(
        &mut self,
        flow: &Flow,
        sc: &mut Scratch,
        z: &[f64],
        t: f64,
        lo: f64,
        hi: f64,
        sign: Option<f64>,
    ) {
        self.fallbacks += 1;
        let mut za = std::mem::take(&mut sc.a);
        flow.advance(z, lo, &mut za, &mut sc.d);
        match sign {
            Some(s) => self.dyadic_piece(flow, sc, &za, t + lo, hi - lo, s),
            None => {
                let mut zb = std::mem::take(&mut sc.b);
                flow.advance(z, hi, &mut zb, &mut sc.d);
                let (e_a, e_b) = (self.e(&za), self.e(&zb));
                if e_a * e_b >= 0.0 {
                    let s = if e_a != 0.0 {
                        e_a.signum()
                    } else {
                        e_b.signum()
                    };
                    self.dyadic_piece(flow, sc, &za, t + lo, hi - lo, s);
                } else {
                    // Bisect the crossing in [lo, hi].
                    let s_a = e_a.signum();
                    let (mut a, mut b) = (lo, hi);
                    for _ in 0..60 {
                        let mid = 0.5 * (a + b);
                        flow.advance(z, mid, &mut zb, &mut sc.d);
                        if self.e(&zb) * s_a > 0.0 {
                            a = mid;
                        } else {
                            b = mid;
                        }
                    }
                    self.dyadic_piece(flow, sc, &za, t + lo, a - lo, s_a);
                    flow.advance(z, a, &mut zb, &mut sc.d);
                    self.dyadic_piece(flow, sc, &zb, t + a, hi - a, -s_a);
                }
                sc.b = zb;
            }
        }
        sc.a = za;
    }

    /// Add the dyadic piece of level `lev` from time `t` in state `z` (ending in `z_end`), on
    /// which e keeps `sign`.
    #[allow(clippy::too_many_arguments)]
    fn dyadic(
        &mut self,
        flow: &Flow,
        sc: &mut Scratch,
        z: &[f64],
        z_end: &[f64],
        t: f64,
        lev: usize,
        sign: f64,
    ) {
        let (e_a, e_b) = (self.e(z), self.e(z_end));
        self.e2 += match self.quad.get(lev) {
            Some(rows) => rows
                .iter()
                .map(|g| dot(g, &z[..self.n]).powi(2))
                .sum::<f64>(),
            None => self.lengths[lev] * (e_a * e_a + e_a * e_b + e_b * e_b) / 3.0,
        };
        self.abs += sign * dot(&self.lin[lev], &z[..self.n]);
        if !self.coeff.is_empty() {
            self.rotations(t);
            for (i, c) in self.coeff.iter_mut().enumerate() {
                let (re, im) = &self.harm[lev][i];
                let v = Complex64::new(dot(re, &z[..self.n]), dot(im, &z[..self.n]));
                *c += v * self.rot[i];
            }
        }
        self.max_abs = self.max_abs.max(e_a.abs()).max(e_b.abs());
        let (d_a, d_b) = (self.de(z), self.de(z_end));
        if d_a * d_b < 0.0 {
            let peak = self.extremum_exact(flow, sc, z, lev, d_a);
            self.max_abs = self.max_abs.max(peak);
        }
    }

    /// |e| where ė = 0 inside a dyadic piece of level `lev` from z, by bisection on the exact flow.
    pub fn extremum_exact(
        &self,
        flow: &Flow,
        sc: &mut Scratch,
        z: &[f64],
        lev: usize,
        d_a: f64,
    ) -> f64 {
        let n = self.n;
        sc.c[..n].copy_from_slice(&z[..n]);
        for k in lev + 1..=LEVELS {
            flow.dyadic(k).apply(&sc.c, &mut sc.d);
            if self.de(&sc.d) * d_a > 0.0 {
                let (c, d) = (&mut sc.c, &sc.d);
                c[..n].copy_from_slice(&d[..n]);
            }
        }
        self.e(&sc.c).abs()
    }

    /// A piece from `z` at time `a`, `len` ≤ Δ long, e keeping `sign`, cut to the window and
    /// decomposed into dyadic pieces.
    fn dyadic_piece(
        &mut self,
        flow: &Flow,
        sc: &mut Scratch,
        z: &[f64],
        a: f64,
        len: f64,
        sign: f64,
    ) {
        let Window { t0, t1, .. } = self.window;
        let b = a + len;
        let (lo, hi) = (a.max(t0), b.min(t1));
        if hi <= lo {
            return;
        }
        let n = self.n;
        let mut zc = flow.buffer();
        let mut zn = flow.buffer();
        flow.advance(z, lo - a, &mut zc, &mut sc.d);
        // Binary expansion of hi − lo, as the bisection walks it.
        let mut rest = hi - lo;
        let mut t = lo;
        for lev in 0..=LEVELS {
            if rest >= self.lengths[lev] {
                flow.dyadic(lev).apply(&zc, &mut zn);
                self.dyadic(flow, sc, &zc, &zn, t, lev, sign);
                zc[..n].copy_from_slice(&zn[..n]);
                t += self.lengths[lev];
                rest -= self.lengths[lev];
            }
        }
    }

    /// Record the states at the period boundaries inside [a, a + len] of a piece from `z` at a.
    pub fn boundaries(&mut self, flow: &Flow, sc: &mut Scratch, z: &[f64], a: f64, len: f64) {
        let Window { t0, period, .. } = self.window;
        let b = a + len;
        // Boundaries are met in time order: nothing to do before the next unrecorded one.
        if self.next_boundary >= self.boundary.len() || t0 + self.next_boundary as f64 * period > b
        {
            return;
        }
        let first = ((a - t0) / period).ceil().max(0.0) as usize;
        let mut k = first;
        while k < self.boundary.len() {
            let tk = t0 + k as f64 * period;
            if tk > b {
                break;
            }
            if tk >= a && self.boundary[k].is_none() {
                let mut zk = flow.buffer();
                flow.advance(z, tk - a, &mut zk, &mut sc.d);
                zk.truncate(self.n);
                self.boundary[k] = Some(zk);
                self.next_boundary = self.next_boundary.max(k + 1);
            }
            k += 1;
        }
    }

    /// The metrics, given every reset instant of the run.
    pub fn finish(&self, resets: &[f64]) -> SteadyState {
        let Window {
            t0,
            t1,
            period,
            periods,
        } = self.window;
        let span = t1 - t0;
        // A reset on a window boundary (the open loop's e = sin ωt crosses zero exactly there) is
        // located to rounding on either side of it: count the window shifted back by 10⁻⁹ T so it
        // is counted once, at the start.
        let eps = 1e-9 * period;
        let resets_in = resets
            .iter()
            .filter(|&&t| t >= t0 - eps && t < t1 - eps)
            .count();
        let harmonics: Vec<Complex64> = self
            .coeff
            .iter()
            .map(|c| c * Complex64::new(0.0, 2.0 / span))
            .collect();
        SteadyState {
            rms: (self.e2.max(0.0) / span).sqrt(),
            iae_per_period: self.abs / periods as f64,
            max_abs: self.max_abs,
            resets_per_period: resets_in as f64 / periods as f64,
            periodic: self.periodic(),
            periods_used: periods,
            window_start_s: t0,
            period_s: period,
            harmonics,
        }
    }

    /// The state repeats from one period boundary to the next to 10⁻⁶ of its size.
    fn periodic(&self) -> bool {
        let states: Vec<&Vec<f64>> = self.boundary.iter().flatten().collect();
        if states.len() < 2 || states.len() != self.boundary.len() {
            return false;
        }
        let amax = |z: &[f64]| z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = states.iter().map(|z| amax(z)).fold(0.0, f64::max);
        states.windows(2).all(|p| {
            let d = p[1]
                .iter()
                .zip(p[0])
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            d <= 1e-6 * scale + 1e-300
        })
    }
}

/// Largest |e| at an interior extremum of the series on [lo, hi] (0 if none is found), from the
/// sign changes of its derivative on a scan. The extremum is located to 10⁻⁹ of the piece: the
/// value there is then exact to ~10⁻¹⁸ of |e|.
pub(crate) fn peak_of(p: &Cheb, lo: f64, hi: f64) -> f64 {
    peak_scan(p, lo, hi, SCAN)
}

/// As `peak_of`, for a piece whose exact end slopes have opposite signs: one scan interval first.
pub(crate) fn peak_between(p: &Cheb, lo: f64, hi: f64) -> f64 {
    let d = p.derivative();
    if d.eval(lo) * d.eval(hi) < 0.0 {
        return peak_scan(p, lo, hi, 1);
    }
    peak_scan(p, lo, hi, SCAN)
}

fn peak_scan(p: &Cheb, lo: f64, hi: f64, scan: usize) -> f64 {
    let d = p.derivative();
    let dd = d.derivative();
    let mut best = 0.0f64;
    let mut a = lo;
    let mut fa = d.eval(lo);
    for i in 1..=scan {
        let b = if i == scan {
            hi
        } else {
            lo + (hi - lo) * i as f64 / scan as f64
        };
        let fb = d.eval(b);
        if fa * fb < 0.0 {
            let s = fa.signum();
            let r = refine(|x| (s * d.eval(x), s * dd.eval(x)), a, b, 1e-9);
            best = best.max(p.eval(r).abs());
        }
        a = b;
        fa = fb;
    }
    best
}
