//! Crossing location inside a bracket of the step loop: the first sign change of the trigger's
//! Chebyshev series on the step, polished by Newton steps on the exact q and q̇, or (where that
//! does not settle) bisection on the exact flow with the dyadic exponentials.

use super::{sgn, FlowRun, LOCATE_COST};
use crate::sim::flow::Cheb;
use crate::sim::integrals::LEVELS;
use crate::solve;

/// Sub-intervals of a bracket scanned for the first sign change of the series.
const ROOT_SCAN: usize = 8;

impl FlowRun {
    /// The crossing in [a, a + Δ/2^level] of the step from `self.z` (q leaves `s_prev` there):
    /// its offset, with the state there in `self.zc`.
    pub(super) fn locate(&mut self, poly: &mut Option<Cheb>, a: f64, level: usize) -> f64 {
        self.stats.located += 1;
        self.work += LOCATE_COST;
        let b = a + self.step / 2f64.powi(level as i32);
        let p = *poly.get_or_insert_with(|| self.kit.poly(&self.z));
        let s = f64::from(self.s_prev);
        #[cfg(test)]
        let skip = self.force_bisect;
        #[cfg(not(test))]
        let skip = false;
        if let Some(guess) = first_crossing(&p, a, b, s).filter(|_| !skip) {
            if let Some(tau) = self.polish(guess, a, b) {
                return tau;
            }
        }
        self.stats.bisected += 1;
        self.bisect(a, level)
    }

    /// Advance to `guess` and correct by Newton steps on the exact q and q̇; `None` when they do not
    /// settle inside [a, b].
    fn polish(&mut self, guess: f64, a: f64, b: f64) -> Option<f64> {
        let n = self.kit.n;
        let slack = 1e-12 * self.step;
        let mut target = guess;
        for _ in 0..3 {
            let kit = &mut self.kit;
            let reached = kit.flow.advance(&self.z, target, &mut self.zc, &mut kit.b2);
            let (q, d) = (kit.q_at(&self.zc), kit.dq_at(&self.zc));
            let delta = -q / d;
            let tau = reached + delta;
            if !delta.is_finite() || tau < a - slack || tau > b + slack {
                return None;
            }
            let x = delta.abs() * kit.flow.m_norm;
            if x <= 1e-5 {
                // z(τ + δ) = z + δ M z (+ δ²/2 M² z): the remainder is below 10⁻¹⁶ relative.
                kit.flow.m.apply(&self.zc, &mut kit.b3);
                if x > 1e-8 {
                    kit.flow.m.apply(&kit.b3, &mut kit.b2);
                    for i in 0..n {
                        self.zc[i] += delta * kit.b3[i] + 0.5 * delta * delta * kit.b2[i];
                    }
                } else {
                    for i in 0..n {
                        self.zc[i] += delta * kit.b3[i];
                    }
                }
                return Some(tau);
            }
            target = tau;
        }
        None
    }

    /// Bisection on [a, a + Δ/2^level] with the dyadic exponentials to Δ·2⁻⁴⁵ (the state just
    /// after the sign change in `self.zc`). Not `solve::bisect`: each step applies the next dyadic
    /// exponential to the state at lo, so the times are sums of Δ/2^k and the state comes with them.
    fn bisect(&mut self, a: f64, level: usize) -> f64 {
        let n = self.kit.n;
        let kit = &mut self.kit;
        let mut z_lo = std::mem::take(&mut kit.b1);
        kit.flow.advance(&self.z, a, &mut z_lo, &mut kit.b2);
        let mut lo = a;
        for k in level + 1..=LEVELS {
            kit.flow.dyadic(k).apply(&z_lo, &mut kit.b3);
            let em = kit.q_at(&kit.b3);
            if sgn(em) == self.s_prev || em == 0.0 {
                lo += self.step / 2f64.powi(k as i32);
                z_lo[..n].copy_from_slice(&kit.b3[..n]);
            }
        }
        kit.flow.dyadic(LEVELS).apply(&z_lo, &mut self.zc);
        kit.b1 = z_lo;
        lo + self.step / 2f64.powi(LEVELS as i32)
    }
}

/// The first point in [a, b] where s·p goes from > 0 to ≤ 0 (a start at or below zero is the
/// previous crossing's rounding and is skipped), refined on the series.
fn first_crossing(p: &Cheb, a: f64, b: f64, s: f64) -> Option<f64> {
    let f = |t: f64| s * p.eval(t);
    let mut lo = a;
    let mut armed = f(a) > 0.0;
    for i in 1..=ROOT_SCAN {
        let hi = if i == ROOT_SCAN {
            b
        } else {
            a + (b - a) * i as f64 / ROOT_SCAN as f64
        };
        let fh = f(hi);
        if armed && fh <= 0.0 {
            let d = p.derivative();
            // A NaN on the series (the solver refuses it) leaves the crossing to the bisection.
            return solve::newton_bracketed(|t| Ok((f(t), s * d.eval(t))), lo, hi, 1e-15, 100).ok();
        }
        armed |= fh > 0.0;
        lo = hi;
    }
    None
}
