//! Reliability of the reset trigger (docs/conventions.md, "Stability and reliability from data"):
//! σ_t, how far the predicted reset instants lie from where the first harmonic puts them, and
//! σ_d, how close the predicted trigger comes to an extra zero crossing (or how far past it).
//!
//! The trigger q(θ) = Σ_n |c_n| sin(nθ + ∠c_n), c_n = C_s(jnω) S_n^y, has odd harmonics only,
//! so q(θ + π) = −q(θ) and half a period tells everything. The half period is the one from the
//! maximum of the first harmonic q₁ to its minimum; rotating the coefficients by e^{jnθ_max}
//! puts it at φ ∈ [0, π], where q₁ = |c₁| cos φ crosses zero at φ = π/2.
//!
//! - σ_t = 100 · (width of the smallest interval holding π/2 and every zero of q in (0, π))/π.
//! - One zero: σ_d = 100 (1 − d/q_∞), d the smallest |q| at an extremum with q q″ > 0 (q bends
//!   back towards zero: a near miss), 0 without one; q_∞ = max|q|.
//! - Several zeros: σ_d = 100 (1 + d/q_∞), d the largest |q| at an extremum in that interval
//!   that moves against q₁'s slope (q q″ < 0 and q₁′ q″ > 0); absent without one.
//!
//! These are the toolbox's definitions (its `computePseudoSens_SF_withMetrics`), which samples
//! q; here the zeros and extrema are found exactly (to rounding) by root-finding, so a sampled
//! evaluation converges to these values as its step shrinks. Each extremum of the period has
//! one copy (up to sign) in any half-open window of length π, and the conditions and |q| are
//! invariant under q → −q, so the toolbox's window between q's own maximum and minimum (the
//! one-zero case) holds the same extrema as [0, π).

use std::f64::consts::PI;
use std::fmt;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::periodic::eval3;
use super::{HosisfResponse, LureForm};

/// Why σ_t or σ_d has no value at a frequency.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SigmaAbsent {
    /// The trigger's first harmonic vanishes (or is not finite): no nominal reset instant.
    NoFirstHarmonic,
    /// The trigger touches zero without crossing it in the half period (a double zero).
    NoCrossing,
    /// Extra zeros, but no extremum between them moves against q₁'s slope (σ_d only; the
    /// toolbox returns NaN there).
    NoOpposingExtremum,
}

impl fmt::Display for SigmaAbsent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SigmaAbsent::NoFirstHarmonic => "the trigger's first harmonic vanishes",
            SigmaAbsent::NoCrossing => "the trigger touches zero without crossing it",
            SigmaAbsent::NoOpposingExtremum => {
                "extra crossings, but no extremum between them moves against the first harmonic"
            }
        })
    }
}

/// σ_t or σ_d at one frequency (%), or why it has none.
pub type Sigma = std::result::Result<f64, SigmaAbsent>;

/// The trigger's reliability at one frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct TriggerReliability {
    /// σ_t (%).
    pub sigma_t_percent: Sigma,
    /// σ_d (%): below 100 one clean crossing per half period, above 100 extra ones.
    pub sigma_d_percent: Sigma,
    /// Zeros of the predicted trigger in the half period (1: two resets per period).
    pub crossings_per_half_period: usize,
    /// Where they lie, as phase offsets from q₁'s zero (rad; θ = ωt): the reset instants move by
    /// these divided by ω.
    pub crossing_offsets: Vec<f64>,
    /// θ = ωt ∈ [0, 2π) where q₁ falls through zero (r = sin ωt): the nominal reset; the
    /// predicted ones are at it plus `crossing_offsets`, and π later (0 without a first harmonic).
    pub first_zero_phase: f64,
}

/// Bisection depth limit (cells of π/M·2⁻⁴⁰).
const MAX_DEPTH: u32 = 40;

#[derive(Clone, Copy)]
struct Pt {
    x: f64,
    v: f64,
    d: f64,
    dd: f64,
}

struct Search<'a> {
    orders: &'a [usize],
    c: &'a [Complex64],
    /// Rounding levels of q and q′ (4ε Σ|c|, 4ε Σ n|c|): a root is done below them.
    tol: [f64; 2],
    /// B₂ = Σ n²|c| ≥ |q″|, B₃ = Σ n³|c| ≥ |q‴|.
    b2: f64,
    b3: f64,
    zeros: Vec<f64>,
    /// Extrema (φ, q, q″).
    extrema: Vec<(f64, f64, f64)>,
    /// Cells holding one extremum that moves away from zero and no zero: located only when
    /// σ_d needs them (most triggers have a clean crossing and no near miss).
    lazy: Vec<(Pt, Pt)>,
}

impl Search<'_> {
    fn pt(&self, x: f64) -> Pt {
        let (v, d, dd) = eval3(self.orders, self.c, x);
        Pt { x, v, d, dd }
    }

    /// Zeros and extrema in (a, b]: a cell where q′ keeps its sign is monotone; one where q″
    /// keeps its sign has at most one extremum, which splits it into two monotone pieces;
    /// anything else is bisected.
    fn cell(&mut self, a: Pt, b: Pt, depth: u32) {
        let h = b.x - a.x;
        let pos = |x: f64| x > 0.0;
        if (pos(a.d) == pos(b.d) && a.d.abs() + b.d.abs() > self.b2 * h) || depth >= MAX_DEPTH {
            self.monotone(a, b);
            return;
        }
        if pos(a.dd) == pos(b.dd) && a.dd.abs() + b.dd.abs() > self.b3 * h {
            if pos(a.d) == pos(b.d) {
                self.monotone(a, b);
            } else if pos(a.v) == pos(b.v) && a.v * a.dd < 0.0 {
                // q bends away from zero on both sides of its extremum: no zero inside.
                self.lazy.push((a, b));
            } else {
                let m = self.extremum(a, b);
                self.extrema.push((m.x, m.v, m.dd));
                self.monotone(a, m);
                self.monotone(m, b);
            }
            return;
        }
        let mid = self.pt(0.5 * (a.x + b.x));
        self.cell(a, mid, depth + 1);
        self.cell(mid, b, depth + 1);
    }

    /// q is monotone on (a, b]: a zero where its sign changes.
    fn monotone(&mut self, a: Pt, b: Pt) {
        if (a.v > 0.0) != (b.v > 0.0) {
            let z = self.root(a, b, self.tol[0], |p| (p.v, p.d));
            self.zeros.push(z.x);
        }
    }

    /// The one extremum in (a, b], where q′ changes sign.
    fn extremum(&self, a: Pt, b: Pt) -> Pt {
        self.root(a, b, self.tol[1], |p| (p.d, p.dd))
    }

    /// Locate the lazy extrema.
    fn settle(&mut self) {
        for (a, b) in std::mem::take(&mut self.lazy) {
            let m = self.extremum(a, b);
            self.extrema.push((m.x, m.v, m.dd));
        }
    }

    /// The one sign change of f (with derivative) in (a, b]: safeguarded Newton, bisection
    /// where a step leaves the bracket.
    fn root(&self, a: Pt, b: Pt, tol: f64, f: impl Fn(&Pt) -> (f64, f64)) -> Pt {
        let (fa, fb) = (f(&a).0, f(&b).0);
        if fb == 0.0 {
            return b;
        }
        let lo_pos = fa > 0.0;
        let (mut lo, mut hi) = (a.x, b.x);
        let mut x = a.x - fa * (b.x - a.x) / (fb - fa);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let mut p = self.pt(x);
        for _ in 0..100 {
            let (fx, dfx) = f(&p);
            if fx.abs() <= tol {
                break;
            }
            if (fx > 0.0) == lo_pos {
                lo = x;
            } else {
                hi = x;
            }
            let next = x - fx / dfx;
            let next = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if (next - x).abs() <= 2.0 * f64::EPSILON * x.abs().max(1.0) || hi - lo <= 1e-15 {
                p = self.pt(next);
                break;
            }
            x = next;
            p = self.pt(x);
        }
        p
    }
}

/// σ_t, σ_d and the zeros of the trigger with harmonics `c` at the odd `orders` (ascending,
/// the first 1), as the module docs define them.
pub fn trigger_reliability(orders: &[usize], c: &[Complex64]) -> TriggerReliability {
    let absent = |why| TriggerReliability {
        sigma_t_percent: Err(why),
        sigma_d_percent: Err(why),
        crossings_per_half_period: 0,
        crossing_offsets: Vec::new(),
        first_zero_phase: 0.0,
    };
    let c1 = c.first().copied().unwrap_or(Complex64::ZERO);
    if orders.first() != Some(&1) || !(c1.norm() > 0.0 && c1.norm().is_finite()) {
        return absent(SigmaAbsent::NoFirstHarmonic);
    }
    // Rotate so that the half period from q₁'s maximum to its minimum is φ ∈ [0, π].
    let th = 0.5 * PI - c1.arg();
    let rot: Vec<Complex64> = orders
        .iter()
        .zip(c)
        .map(|(&n, &ck)| ck * Complex64::from_polar(1.0, (n as f64 * th).rem_euclid(2.0 * PI)))
        .collect();
    let (mut b0, mut b1, mut b2, mut b3) = (0.0, 0.0, 0.0, 0.0);
    for (&n, ck) in orders.iter().zip(&rot) {
        let (n, a) = (n as f64, ck.norm());
        b0 += a;
        b1 += n * a;
        b2 += n * n * a;
        b3 += n * n * n * a;
    }
    let mut s = Search {
        orders,
        c: &rot,
        tol: [4.0 * f64::EPSILON * b0, 4.0 * f64::EPSILON * b1],
        b2,
        b3,
        zeros: Vec::new(),
        extrema: Vec::new(),
        lazy: Vec::new(),
    };
    // Cells of width h ≤ 2|c₁|/B₃ are settled at once where q ≈ q₁ (|q″| ≈ |c₁| there, the
    // test above needs |q″_a| + |q″_b| > B₃h); more than four per period of the highest
    // harmonic would only repeat the bisection's work.
    let top = orders.last().copied().unwrap_or(1);
    let want = (0.5 * PI * b3 / c1.norm()).ceil();
    let m = if want.is_finite() {
        (want as usize).clamp(8, (2 * top + 2).max(8))
    } else {
        (2 * top + 2).max(8)
    };
    let mut a = s.pt(0.0);
    for i in 1..=m {
        let b = s.pt(PI * i as f64 / m as f64);
        s.cell(a, b, 0);
        a = b;
    }
    // The half-open window [0, π): a zero or extremum exactly at π is the copy of one at 0.
    s.zeros.retain(|&x| x < PI);
    let (Some(&first), Some(&last)) = (s.zeros.first(), s.zeros.last()) else {
        return absent(SigmaAbsent::NoCrossing);
    };
    let (lo, hi) = (first.min(0.5 * PI), last.max(0.5 * PI));
    let sigma_t = 100.0 * (hi - lo) / PI;
    // The extrema located so far are those that bend towards zero (or split a zero off).
    let near_miss = s.extrema.iter().any(|e| e.0 < PI && e.1 * e.2 > 0.0);
    let sigma_d = if s.zeros.len() == 1 && !near_miss {
        Ok(0.0)
    } else {
        s.settle();
        s.extrema.retain(|&(x, _, _)| x < PI);
        let ends = s.pt(0.0).v.abs().max(s.pt(PI).v.abs());
        let q_inf = s.extrema.iter().fold(ends, |m, e| m.max(e.1.abs()));
        if s.zeros.len() == 1 {
            let near = s
                .extrema
                .iter()
                .filter(|e| e.1 * e.2 > 0.0)
                .map(|e| e.1.abs())
                .fold(f64::INFINITY, f64::min);
            Ok(100.0 * (1.0 - near / q_inf))
        } else {
            // q₁′ = −|c₁| sin φ < 0 inside: against its slope means q″ < 0 (and q > 0).
            let away = s
                .extrema
                .iter()
                .filter(|e| e.0 >= lo && e.0 <= hi && e.1 * e.2 < 0.0 && e.2 < 0.0)
                .map(|e| e.1.abs())
                .fold(f64::NEG_INFINITY, f64::max);
            if away.is_finite() {
                Ok(100.0 * (1.0 + away / q_inf))
            } else {
                Err(SigmaAbsent::NoOpposingExtremum)
            }
        }
    };
    TriggerReliability {
        sigma_t_percent: Ok(sigma_t),
        sigma_d_percent: sigma_d,
        crossings_per_half_period: s.zeros.len(),
        crossing_offsets: s.zeros.iter().map(|&z| z - 0.5 * PI).collect(),
        first_zero_phase: (th + 0.5 * PI).rem_euclid(2.0 * PI),
    }
}

/// The trigger's harmonics c_n = C_s(jnω) S_n^y at grid point `k` of a prediction of `lure`'s
/// loop (S_n^y itself when C_s = 1; harmonics left out above the data stay 0).
pub fn trigger_harmonics(lure: &LureForm, resp: &HosisfResponse, k: usize) -> Vec<Complex64> {
    let mut out = Vec::new();
    trigger_into(lure, resp, k, &mut Scratch::default(), &mut out);
    out
}

/// The points jnω and C_s there, kept between frequencies.
#[derive(Default)]
struct Scratch {
    s: Vec<Complex64>,
    cs: Vec<Complex64>,
}

fn trigger_into(
    lure: &LureForm,
    resp: &HosisfResponse,
    k: usize,
    scratch: &mut Scratch,
    out: &mut Vec<Complex64>,
) {
    out.clear();
    let Some(&w) = resp.freq.get(k) else {
        return;
    };
    out.extend(resp.reset_input.iter().map(|h| h.values[k]));
    if lure.trigger().is_unit() {
        return;
    }
    let Scratch { s, cs } = scratch;
    s.clear();
    s.extend(
        resp.reset_input
            .iter()
            .map(|h| Complex64::new(0.0, h.n as f64 * w)),
    );
    cs.resize(s.len(), Complex64::ZERO);
    lure.trigger_many(s, cs);
    for (ck, z) in out.iter_mut().zip(cs.iter()) {
        // A left-out harmonic is 0 whatever C_s is (and C_s may have no data there).
        if *ck != Complex64::ZERO {
            *ck *= z;
        }
    }
}

/// σ_t, σ_d and the trigger's zeros at every frequency of a prediction of `lure`'s loop.
pub fn reliability(lure: &LureForm, resp: &HosisfResponse) -> Vec<TriggerReliability> {
    let orders = resp.orders();
    let (mut scratch, mut c) = (Scratch::default(), Vec::new());
    (0..resp.freq.len())
        .map(|k| {
            trigger_into(lure, resp, k, &mut scratch, &mut c);
            trigger_reliability(&orders, &c)
        })
        .collect()
}
