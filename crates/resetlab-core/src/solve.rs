//! Scalar solvers, written once and tested once against functions with known answers:
//! bisection on a bracket (at the arithmetic or the geometric midpoint), on a function's sign or
//! on a predicate, also stepped by hand ([`Bracket`]) where a resumable job must stop between
//! steps; Newton's method kept inside a bracket; the secant method; golden-section search for a
//! minimum or a maximum on an interval.
//!
//! Tolerances and iteration caps are arguments (`eps`, `max_niter`, as nalgebra's `try_*`
//! methods take them), so that every caller keeps its own stop rule and its results. Nothing
//! panics: an empty, inverted or non-finite interval, a NaN from the function, an interval whose
//! ends do not bracket a sign change and a secant that does not converge are [`Error::Solve`].
//! The bracketed methods always have an answer inside their bracket, so for them `max_niter`
//! only limits the precision; the secant has none and fails when it runs out of iterations.

use crate::error::{Error, Num, Result};

/// Where bisection splits its bracket.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    /// At (lo + hi)/2.
    Linear,
    /// At √(lo·hi), for a positive bracket spanning decades (a frequency): each step halves the
    /// bracket in log scale, and the last steps still split it to the last bit.
    Log,
}

/// A bracket [lo, hi] of a root, halved one step at a time. [`bisect`] and [`bisect_by`] step it
/// in a loop; a resumable job (the tuner's γ, the two-reset orbit's t₁) keeps it between steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    lo: f64,
    hi: f64,
    split: Split,
}

impl Bracket {
    /// A bracket with finite lo < hi (and 0 < lo for [`Split::Log`]).
    pub fn new(lo: f64, hi: f64, split: Split) -> Result<Self> {
        let (ok, requirement) = match split {
            Split::Linear => (
                lo.is_finite() && hi.is_finite() && lo < hi,
                "needs a bracket of finite numbers lo < hi",
            ),
            Split::Log => (
                lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi,
                "in log space needs a bracket of finite numbers 0 < lo < hi",
            ),
        };
        if ok {
            Ok(Self { lo, hi, split })
        } else {
            Err(Error::Solve {
                method: "bisection",
                requirement,
                got: format!("[{}, {}]", Num(lo), Num(hi)),
            })
        }
    }

    pub fn lo(&self) -> f64 {
        self.lo
    }

    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// The point the next step tries: (lo + hi)/2 or √(lo·hi).
    pub fn mid(&self) -> f64 {
        match self.split {
            Split::Linear => 0.5 * (self.lo + self.hi),
            Split::Log => (self.lo * self.hi).sqrt(),
        }
    }

    /// Halve the bracket: the midpoint becomes lo when `lo_side` (the root lies above it), else hi.
    pub fn halve(&mut self, lo_side: bool) {
        let mid = self.mid();
        if lo_side {
            self.lo = mid;
        } else {
            self.hi = mid;
        }
    }

    /// No number lies strictly between lo and hi any more: the bracket is split to the last bit
    /// (both midpoints of neighbouring numbers round to one of them).
    pub fn exhausted(&self) -> bool {
        let mid = self.mid();
        mid <= self.lo || mid >= self.hi
    }

    /// hi − lo is below `eps`, absolute for [`Split::Linear`], relative to lo for [`Split::Log`].
    pub fn narrower_than(&self, eps: f64) -> bool {
        let scale = match self.split {
            Split::Linear => 1.0,
            Split::Log => self.lo,
        };
        self.hi - self.lo < eps * scale
    }

    fn done(&self, eps: f64) -> bool {
        self.exhausted() || self.narrower_than(eps)
    }
}

/// A value of the function, NaN refused (±∞ has a sign and an order, and is kept).
fn checked(method: &'static str, x: f64, v: f64) -> Result<f64> {
    if v.is_nan() {
        Err(Error::Solve {
            method,
            requirement: "needs function values that are not NaN",
            got: format!("f({}) = NaN", Num(x)),
        })
    } else {
        Ok(v)
    }
}

/// A root of `f` in [lo, hi] by bisection on its sign: f(lo) and f(hi) must have opposite signs
/// (or one of them be 0, which is then the root). Stops at an exact zero, when the bracket is
/// [`Bracket::narrower_than`] `eps` or split to the last bit (`eps` = 0), or after `max_niter`
/// steps, and returns the midpoint of the last bracket.
pub fn bisect(
    mut f: impl FnMut(f64) -> Result<f64>,
    lo: f64,
    hi: f64,
    split: Split,
    eps: f64,
    max_niter: usize,
) -> Result<f64> {
    let mut br = Bracket::new(lo, hi, split)?;
    let f_lo = checked("bisection", lo, f(lo)?)?;
    if f_lo == 0.0 {
        return Ok(lo);
    }
    let f_hi = checked("bisection", hi, f(hi)?)?;
    if f_hi == 0.0 {
        return Ok(hi);
    }
    let s_lo = f_lo.signum();
    if s_lo == f_hi.signum() {
        return Err(Error::Solve {
            method: "bisection",
            requirement: "needs f(lo) and f(hi) of opposite signs",
            got: format!(
                "f({}) = {} and f({}) = {}",
                Num(lo),
                Num(f_lo),
                Num(hi),
                Num(f_hi)
            ),
        });
    }
    for _ in 0..max_niter {
        if br.done(eps) {
            break;
        }
        let mid = br.mid();
        let v = checked("bisection", mid, f(mid)?)?;
        if v == 0.0 {
            return Ok(mid);
        }
        br.halve(v.signum() == s_lo);
    }
    Ok(br.mid())
}

/// Bisection on a predicate: `lo_side(x)` says whether x lies on lo's side of the point sought
/// (|L(jω)| ≥ 1 below a crossover, a margin above its target …), which the caller must know holds
/// at lo and fails at hi. Stops as [`bisect`] does, and returns the last bracket.
pub fn bisect_by(
    mut lo_side: impl FnMut(f64) -> Result<bool>,
    lo: f64,
    hi: f64,
    split: Split,
    eps: f64,
    max_niter: usize,
) -> Result<Bracket> {
    let mut br = Bracket::new(lo, hi, split)?;
    for _ in 0..max_niter {
        if br.done(eps) {
            break;
        }
        let side = lo_side(br.mid())?;
        br.halve(side);
    }
    Ok(br)
}

/// A root in [lo, hi] where g falls through zero; g returns (g(x), g′(x)). g(hi) ≤ 0 is checked;
/// above lo g must be positive, while g(lo) itself may be a root's rounding (a previous crossing,
/// where a scan resumes), so it is not evaluated. Newton steps while they stay inside the
/// shrinking bracket, a bisection step otherwise (also where g′ is 0 or not finite). Starts at
/// the midpoint; stops when a step, or the bracket, is below `eps`·max(|lo|, |hi|, hi − lo) (plus
/// the smallest normal number, for a bracket at 0), or after `max_niter` iterations, and returns
/// the last iterate. For a rising g, pass −g.
pub fn newton_bracketed(
    mut g: impl FnMut(f64) -> Result<(f64, f64)>,
    mut lo: f64,
    mut hi: f64,
    eps: f64,
    max_niter: usize,
) -> Result<f64> {
    let method = "bracketed Newton";
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(Error::Solve {
            method,
            requirement: "needs a bracket of finite numbers lo < hi",
            got: format!("[{}, {}]", Num(lo), Num(hi)),
        });
    }
    let g_hi = checked(method, hi, g(hi)?.0)?;
    if g_hi > 0.0 {
        return Err(Error::Solve {
            method,
            requirement: "needs g(hi) ≤ 0 (g falling through zero in [lo, hi])",
            got: format!("g({}) = {}", Num(hi), Num(g_hi)),
        });
    }
    let tol = eps * lo.abs().max(hi.abs()).max(hi - lo) + f64::MIN_POSITIVE;
    let mut x = 0.5 * (lo + hi);
    for _ in 0..max_niter {
        let (v, dv) = g(x)?;
        let v = checked(method, x, v)?;
        if v == 0.0 {
            return Ok(x);
        }
        if v > 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - v / dv;
        let next = if dv != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        let done = (next - x).abs() <= tol || hi - lo <= tol;
        x = next;
        if done {
            break;
        }
    }
    Ok(x)
}

/// A root of `f` by the secant method from x0, x1 (no bracket: it converges fast near a simple
/// root, and may wander off from a poor start). Stops at an exact zero or when a step is at most
/// `eps`·|x|; not converged within `max_niter` steps, or stalled on equal values away from a root,
/// it fails.
pub fn secant(
    mut f: impl FnMut(f64) -> Result<f64>,
    mut x0: f64,
    mut x1: f64,
    eps: f64,
    max_niter: usize,
) -> Result<f64> {
    let method = "the secant method";
    if !(x0.is_finite() && x1.is_finite() && x0 != x1) {
        return Err(Error::Solve {
            method,
            requirement: "needs two distinct finite starting points",
            got: format!("{} and {}", Num(x0), Num(x1)),
        });
    }
    let mut f0 = checked(method, x0, f(x0)?)?;
    let mut f1 = checked(method, x1, f(x1)?)?;
    for _ in 0..max_niter {
        if f1 == 0.0 {
            return Ok(x1);
        }
        if f1 == f0 || !(f0.is_finite() && f1.is_finite()) {
            return Err(Error::Solve {
                method,
                requirement: "needs two different finite values to take a step",
                got: format!(
                    "f({}) = {} and f({}) = {}",
                    Num(x0),
                    Num(f0),
                    Num(x1),
                    Num(f1)
                ),
            });
        }
        let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
        if !x2.is_finite() {
            return Err(Error::Solve {
                method,
                requirement: "needs finite iterates",
                got: format!("a step from {} to {}", Num(x1), Num(x2)),
            });
        }
        (x0, f0) = (x1, f1);
        x1 = x2;
        f1 = checked(method, x1, f(x1)?)?;
        if (x1 - x0).abs() <= eps * x1.abs() {
            return Ok(x1);
        }
    }
    Err(Error::Solve {
        method,
        requirement: "needs to converge within the iterations allowed",
        got: format!(
            "a last step of {} at x = {} after {max_niter}",
            Num(x1 - x0),
            Num(x1)
        ),
    })
}

/// Minimum or maximum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Goal {
    Min,
    Max,
}

impl Goal {
    /// The value golden-section search minimises: f itself, or −f (negation is exact, so the
    /// maximiser is the minimiser's mirror to the bit).
    fn signed(self, v: f64) -> f64 {
        match self {
            Goal::Min => v,
            Goal::Max => -v,
        }
    }
}

/// The result of a golden-section search: the better of the last two interior points evaluated
/// (x, and f there), and the last bracket [lo, hi].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    pub x: f64,
    pub fx: f64,
    pub lo: f64,
    pub hi: f64,
}

/// The golden ratio's conjugate (√5 − 1)/2 ≈ 0.618: the part of the bracket each step keeps.
const INV_PHI: f64 = 0.5 * (2.236_067_977_499_79 - 1.0);

fn interval(lo: f64, hi: f64) -> Result<()> {
    if lo.is_finite() && hi.is_finite() && lo < hi {
        Ok(())
    } else {
        Err(Error::Solve {
            method: "golden-section search",
            requirement: "needs an interval of finite numbers lo < hi",
            got: format!("[{}, {}]", Num(lo), Num(hi)),
        })
    }
}

/// Golden-section search for the minimum or maximum (`goal`) of a unimodal `f` on [lo, hi]
/// (Numerical Recipes' `golden`): one new point per step, the other interior point kept from the
/// step before; on a tie the left part [lo, x₂] is kept. An extremum at an end is approached as
/// closely as the steps allow. Stops when hi − lo ≤ `eps` or after `max_niter` steps.
pub fn golden(
    mut f: impl FnMut(f64) -> Result<f64>,
    lo: f64,
    hi: f64,
    goal: Goal,
    eps: f64,
    max_niter: usize,
) -> Result<Extremum> {
    interval(lo, hi)?;
    let method = "golden-section search";
    let mut h = |x: f64| -> Result<f64> { Ok(goal.signed(checked(method, x, f(x)?)?)) };
    let (mut x0, mut x3) = (lo, hi);
    let (mut x1, mut x2) = (x3 - INV_PHI * (x3 - x0), x0 + INV_PHI * (x3 - x0));
    let (mut f1, mut f2) = (h(x1)?, h(x2)?);
    for _ in 0..max_niter {
        if x3 - x0 <= eps {
            break;
        }
        if f1 <= f2 {
            (x3, x2, f2) = (x2, x1, f1);
            x1 = x3 - INV_PHI * (x3 - x0);
            f1 = h(x1)?;
        } else {
            (x0, x1, f1) = (x1, x2, f2);
            x2 = x0 + INV_PHI * (x3 - x0);
            f2 = h(x2)?;
        }
    }
    let (x, fx) = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
    Ok(Extremum {
        x,
        fx: goal.signed(fx),
        lo: x0,
        hi: x3,
    })
}

/// Golden-section search as [`golden`], with both interior points c = hi − 0.618(hi − lo) and
/// d = lo + 0.618(hi − lo) taken afresh from the bracket at every step (Kiefer's form): two
/// evaluations a step instead of one, points that never drift off the ratio by rounding, and on a
/// tie the right part [c, hi] kept. The tuner's ω_l and 3rd-harmonic searches were made with it,
/// and their results are kept with it.
pub fn golden_fresh(
    mut f: impl FnMut(f64) -> Result<f64>,
    mut lo: f64,
    mut hi: f64,
    goal: Goal,
    eps: f64,
    max_niter: usize,
) -> Result<Extremum> {
    interval(lo, hi)?;
    let method = "golden-section search";
    let mut h = |x: f64| -> Result<f64> { Ok(goal.signed(checked(method, x, f(x)?)?)) };
    let mut best = None;
    for _ in 0..max_niter {
        if hi - lo <= eps {
            break;
        }
        let c = hi - INV_PHI * (hi - lo);
        let d = lo + INV_PHI * (hi - lo);
        let (fc, fd) = (h(c)?, h(d)?);
        best = Some(if fc <= fd { (c, fc) } else { (d, fd) });
        if fc < fd {
            hi = d;
        } else {
            lo = c;
        }
    }
    let (x, fx) = match best {
        Some(b) => b,
        None => {
            let x = 0.5 * (lo + hi);
            (x, h(x)?)
        }
    };
    Ok(Extremum {
        x,
        fx: goal.signed(fx),
        lo,
        hi,
    })
}

#[cfg(test)]
mod tests;
