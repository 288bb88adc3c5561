//! Steady-state metrics as exact integrals over the flow pieces of a run (MATH.md "Metrics").
//!
//! Between events the run is ż = M z and e = q z, so over a piece of length δ starting in z:
//! - ∫ e = l(δ) z with l(δ) = q ∫₀^δ e^{Ms} ds (∫|e| is ±∫e: pieces end at zero crossings);
//! - ∫ e(t₀+s) e^{−jnω(t₀+s)} ds = e^{−jnωt₀} h_n(δ) z with h_n(δ) = q ∫₀^δ e^{Ms} e^{−jnωs} ds;
//! - ∫ e² by 8-point Gauss–Legendre on the exact e: Σᵢ (gᵢ z)² with rows gᵢ = √(wᵢδ) q e^{Mxᵢδ}.
//!   (The exact quadratic form zᵀW(δ)z would lose e² to cancellation: e = r − y is 10⁻⁵ of the
//!   state in a tracking loop, and W's rounding is relative to the state. Each gᵢ z is an e value
//!   with an absolute error of ε|z|, and the rule's error on a piece of Δ ≤ T/400 is ≤ 10⁻¹²).
//!
//! The engine advances by dyadic pieces δ_k = Δ/2^k (full steps, and the binary expansion of a
//! partial step), so l and h_n are needed only at those lengths. They follow from the finest
//! level (a second-order Taylor term, relative error ~ (‖M‖δ_45)² ≈ 10⁻²⁶) by doubling:
//! l(2δ) = l(δ) + l(δ) e^{Mδ}, h_n(2δ) = h_n(δ) + e^{−jnωδ} h_n(δ) e^{Mδ}. Pieces below Δ/2⁸ (the
//! tail of a partial step) take ∫e² from their end values (exact for linear e). Nothing depends
//! on the output samples, so RMS, IAE, max|e| and the harmonics of e are the same whatever
//! `samples` is.

use nalgebra::{DVector, RowDVector};
use num_complex::Complex64;

use super::engine::{Hybrid, Powers, LEVELS};
use super::SteadyState;

/// Most harmonics of e a run can report (n = 1 … MAX_HARMONICS).
pub const MAX_HARMONICS: usize = 99;

/// Dyadic levels that carry a Gauss–Legendre rule for ∫e² (pieces down to Δ/2⁷).
const GL_LEVELS: usize = 8;

/// 8-point Gauss–Legendre nodes and weights on [0, 1].
const GL8: [(f64, f64); 8] = [
    (0.019855071751231912, 0.05061426814518853),
    (0.10166676129318664, 0.11119051722668721),
    (0.2372337950418355, 0.15685332293894344),
    (0.4082826787521751, 0.18134189168918083),
    (0.5917173212478248, 0.18134189168918083),
    (0.7627662049581645, 0.15685332293894344),
    (0.8983332387068134, 0.11119051722668721),
    (0.9801449282487681, 0.05061426814518853),
];

/// q e^{Mt} for 0 ≤ t ≤ Δ, by the binary expansion of t/Δ (the exponentials commute).
fn row_at(q: &RowDVector<f64>, pw: &Powers, t: f64) -> RowDVector<f64> {
    let mut frac = (t / pw.step).clamp(0.0, 1.0);
    if frac >= 1.0 {
        return q * &pw.p[0];
    }
    let mut out = q.clone();
    for k in 1..=LEVELS {
        let w = 0.5f64.powi(k as i32);
        if frac >= w {
            out = &out * &pw.p[k];
            frac -= w;
        }
    }
    out
}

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
        if !(whole >= 1.0) {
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

/// Precomputed dyadic integrals and the running sums.
pub(crate) struct Integrals {
    window: Window,
    w: f64,
    q: RowDVector<f64>,
    qm: RowDVector<f64>,
    /// Gauss–Legendre rows gᵢ(δ_k) for k < GL_LEVELS; l(δ_k), h_n(δ_k) for k = 0 … LEVELS.
    quad: Vec<Vec<RowDVector<f64>>>,
    lin: Vec<RowDVector<f64>>,
    harm: Vec<Vec<RowDVector<Complex64>>>,
    lengths: Vec<f64>,
    // Running sums over the window.
    e2: f64,
    abs: f64,
    max_abs: f64,
    coeff: Vec<Complex64>,
    /// States at t₀ + kT (k = 0 … periods), for the periodicity test.
    boundary: Vec<Option<DVector<f64>>>,
}

impl Integrals {
    /// `n_harm` harmonics of e (n = 1 … n_harm) are accumulated besides RMS, IAE and max|e|.
    pub fn new(h: &Hybrid, pw: &Powers, window: Window, n_harm: usize) -> Self {
        let n = h.m.nrows();
        let q = h.q_e.clone();
        let qm = &q * &h.m;
        let w = std::f64::consts::TAU / window.period;
        let lengths: Vec<f64> = (0..=LEVELS)
            .map(|k| pw.step / 2f64.powi(k as i32))
            .collect();
        let d = lengths[LEVELS];
        let quad = (0..GL_LEVELS)
            .map(|k| {
                GL8.iter()
                    .map(|&(x, wt)| row_at(&q, pw, x * lengths[k]) * (wt * lengths[k]).sqrt())
                    .collect()
            })
            .collect();
        let mut lin = vec![RowDVector::zeros(n); LEVELS + 1];
        lin[LEVELS] = &q * d + &qm * (d * d / 2.0);
        let qc = q.map(|x| Complex64::new(x, 0.0));
        let mc = h.m.map(|x| Complex64::new(x, 0.0));
        let mut harm: Vec<Vec<RowDVector<Complex64>>> = vec![Vec::new(); LEVELS + 1];
        harm[LEVELS] = (1..=n_harm.min(MAX_HARMONICS))
            .map(|k| {
                let jnw = Complex64::new(0.0, -(k as f64) * w);
                let k_row = &qc * &mc + &qc * jnw;
                &qc * Complex64::new(d, 0.0) + k_row * Complex64::new(d * d / 2.0, 0.0)
            })
            .collect();
        for lev in (0..LEVELS).rev() {
            let p = &pw.p[lev + 1];
            let dl = lengths[lev + 1];
            lin[lev] = &lin[lev + 1] + &lin[lev + 1] * p;
            let pc = p.map(|x| Complex64::new(x, 0.0));
            harm[lev] = harm[lev + 1]
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let rot = Complex64::from_polar(1.0, -((i + 1) as f64) * w * dl);
                    r + (r * &pc) * rot
                })
                .collect();
        }
        Self {
            window,
            w,
            q,
            qm,
            quad,
            lin,
            harm,
            lengths,
            e2: 0.0,
            abs: 0.0,
            max_abs: 0.0,
            coeff: vec![Complex64::new(0.0, 0.0); n_harm.min(MAX_HARMONICS)],
            boundary: vec![None; window.periods + 1],
        }
    }

    fn e(&self, z: &DVector<f64>) -> f64 {
        self.q.dot(&z.transpose())
    }

    fn de(&self, z: &DVector<f64>) -> f64 {
        self.qm.dot(&z.transpose())
    }

    /// Add the dyadic piece of level `lev` starting at time `t` in state `z`, on which e keeps
    /// the sign `sign`.
    fn dyadic(
        &mut self,
        pw: &Powers,
        z: &DVector<f64>,
        z_end: &DVector<f64>,
        t: f64,
        lev: usize,
        sign: f64,
    ) {
        let zt = z.transpose();
        let (e_a, e_b) = (self.e(z), self.e(z_end));
        self.e2 += match self.quad.get(lev) {
            Some(rows) => rows.iter().map(|g| g.dot(&zt).powi(2)).sum::<f64>(),
            None => self.lengths[lev] * (e_a * e_a + e_a * e_b + e_b * e_b) / 3.0,
        };
        self.abs += sign * self.lin[lev].dot(&zt);
        for (i, c) in self.coeff.iter_mut().enumerate() {
            let rot = Complex64::from_polar(1.0, -((i + 1) as f64) * self.w * t);
            let v: Complex64 = self.harm[lev][i]
                .iter()
                .zip(z.iter())
                .map(|(a, b)| a * b)
                .sum();
            *c += v * rot;
        }
        // Extremum of e inside the piece: de/dt changes sign between its ends.
        self.max_abs = self.max_abs.max(e_a.abs()).max(e_b.abs());
        let (d_a, d_b) = (self.de(z), self.de(z_end));
        if d_a * d_b < 0.0 {
            let peak = self.extremum(pw, z, lev, d_a);
            self.max_abs = self.max_abs.max(peak);
        }
    }

    /// |e| where de/dt = 0 inside a dyadic piece, by bisection on the precomputed exponentials.
    fn extremum(&self, pw: &Powers, z: &DVector<f64>, lev: usize, d_a: f64) -> f64 {
        let mut z_lo = z.clone();
        for k in lev + 1..=LEVELS {
            let z_mid = &pw.p[k] * &z_lo;
            if self.de(&z_mid) * d_a > 0.0 {
                z_lo = z_mid;
            }
        }
        self.e(&z_lo).abs()
    }

    /// A flow piece from time `a` in state `z` for `len` ≤ Δ seconds, e keeping `sign` on it;
    /// `z_full` is the state after a full step when the piece is one. The part inside the window
    /// is added; period-boundary states are recorded.
    pub fn piece(
        &mut self,
        pw: &Powers,
        z: &DVector<f64>,
        z_full: Option<&DVector<f64>>,
        a: f64,
        len: f64,
        sign: f64,
    ) {
        let Window { t0, t1, period, .. } = self.window;
        let b = a + len;
        // Period-boundary states (for the periodicity test).
        let first = ((a - t0) / period).ceil().max(0.0) as usize;
        let mut k = first;
        while k < self.boundary.len() {
            let tk = t0 + k as f64 * period;
            if tk > b {
                break;
            }
            if tk >= a && self.boundary[k].is_none() {
                self.boundary[k] = Some(pw.advance(z, tk - a));
            }
            k += 1;
        }
        let (lo, hi) = (a.max(t0), b.min(t1));
        if hi <= lo {
            return;
        }
        if lo == a && hi == b && len >= self.lengths[0] {
            match z_full {
                Some(z1) => self.dyadic(pw, z, z1, a, 0, sign),
                None => {
                    let z1 = &pw.p[0] * z;
                    self.dyadic(pw, z, &z1, a, 0, sign);
                }
            }
            return;
        }
        let mut zc = if lo > a {
            pw.advance(z, lo - a)
        } else {
            z.clone()
        };
        // Binary expansion of hi − lo, as Powers::advance walks it.
        let mut rest = hi - lo;
        let mut t = lo;
        for lev in 1..=LEVELS {
            if rest >= self.lengths[lev] {
                let z_next = &pw.p[lev] * &zc;
                self.dyadic(pw, &zc, &z_next, t, lev, sign);
                zc = z_next;
                t += self.lengths[lev];
                rest -= self.lengths[lev];
            }
        }
    }

    /// A flow piece on which e may change sign: split at each sign change of the step ends
    /// (bisection), so ∫|e| stays exact. Used where crossings are not events (sampled, orbits).
    pub fn piece_unsigned(&mut self, pw: &Powers, z: &DVector<f64>, a: f64, len: f64) {
        let z_end = pw.advance(z, len);
        let (e_a, e_b) = (self.e(z), self.e(&z_end));
        let s_a = if e_a != 0.0 {
            e_a.signum()
        } else {
            -e_b.signum()
        };
        if e_a * e_b >= 0.0 {
            let s = if e_a != 0.0 { s_a } else { e_b.signum() };
            self.piece(pw, z, Some(&z_end).filter(|_| len >= pw.step), a, len, s);
            return;
        }
        // Bisect the crossing in [0, len].
        let (mut lo, mut hi) = (0.0, len);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.e(&pw.advance(z, mid)) * s_a > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.piece(pw, z, None, a, lo, s_a);
        let z_c = pw.advance(z, lo);
        self.piece(pw, &z_c, None, a + lo, len - lo, -s_a);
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
        let resets_in = resets.iter().filter(|&&t| t >= t0 && t < t1).count();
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
        let states: Vec<&DVector<f64>> = self.boundary.iter().flatten().collect();
        if states.len() < 2 || states.len() != self.boundary.len() {
            return false;
        }
        let scale = states.iter().map(|z| z.amax()).fold(0.0, f64::max);
        states
            .windows(2)
            .all(|p| (p[1] - p[0]).amax() <= 1e-6 * scale + 1e-300)
    }
}
