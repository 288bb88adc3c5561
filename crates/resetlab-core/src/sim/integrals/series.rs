//! The fast paths of the metrics: a whole step inside the window from the values of the stacked
//! full-step rows, a partial step from e's Chebyshev series on it (16-point Gauss–Legendre, the
//! antiderivative, sign changes), and the largest |e| at an interior extremum of a series.

use num_complex::Complex64;

use super::{Ends, Integrals};
use crate::sim::flow::Cheb;
use crate::solve;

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

impl Integrals {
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
                        let g = |x: f64| Ok((s * p.eval(x), s * d.eval(x)));
                        // A NaN on the series has no crossing to split at.
                        if let Ok(r) = solve::newton_bracketed(g, a, b, 1e-15, 100) {
                            sum += (anti.eval(r) - anti.eval(a)).abs();
                            a = r;
                        }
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
            let g = |x: f64| Ok((s * d.eval(x), s * dd.eval(x)));
            if let Ok(r) = solve::newton_bracketed(g, a, b, 1e-9, 100) {
                best = best.max(p.eval(r).abs());
            }
        }
        a = b;
        fa = fb;
    }
    best
}
