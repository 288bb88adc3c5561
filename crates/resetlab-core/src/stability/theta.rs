//! θ_N, the frequency-domain stability test of a loop with a first-order reset element (the 2026
//! reset-control toolbox; docs/conventions.md, "Stability and reliability from data"). Only
//! base-linear frequency responses enter — no state space of the plant, so measured data will do —
//! and A_ρ does not.
//!
//! With R's base-linear FRF C_R(ω) = C(jωI − A)⁻¹B + D_r and L = C_pre C_pos G:
//!
//! - M₁ = 1 + L (C_R + C_par), M₂ = L C_s (C_R − D_r), M₃ = (1 + L (C_par + D_r)) (C_R − D_r);
//! - N(ω) = (Re(M̄₁M₂), Re(M̄₁M₃)) and θ_N(ω) = atan2(N_y, N_x), reported on the toolbox's branch
//!   [−90°, 270°).
//!
//! The condition: every N(ω) lies in one open half-plane through the origin. It is *sufficient*
//! (a failed test proves nothing: "not proven", never "unstable"), proven for first-order reset
//! elements only (one state), and it presumes a stable base-linear loop. The toolbox tests it as a
//! spread max θ_N − min θ_N < 180° on its fixed branch, which is conservative where the angles
//! straddle −90°; the verdict here is the branch-free test (the smallest arc of the circle that
//! holds every angle is shorter than 180°: the largest gap between the sorted angles exceeds
//! 180°), and the toolbox's test is reported beside it.
//!
//! N is evaluated as N_x = Re(ā L C_s R₀) + |L|²|R₀|² Re C_s and N_y = |a|² Re R₀ + |R₀|² Re(L̄ a),
//! with R₀ = C_R − D_r = C(jωI − A)⁻¹B (the element realised without its feedthrough, never
//! subtracted), P = C_par + D_r and a = 1 + L P — the same numbers as the products above (a test
//! compares them), without the cancellation of 1 + L(…) where |L| ≪ 1. A common positive factor
//! does not change the angle: L and a are scaled by 1/max(1, |L|) against overflow.
//!
//! Sampled ([`theta_grid`]): 10⁻⁶ … 10⁹ Hz for models (its ends stand for the limits ω → 0 and
//! ω → ∞ where the direction of N has settled), the data's band for measured data, 200 points per
//! decade; `sample` bisects every cell where θ_N turns by more than 5°, `arc` refines the ends of
//! the smallest arc between the points. A holding verdict is a claim about these samples.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::design::{BuiltDesign, LoopChains};
use crate::element::ResetElement;
use crate::error::{frequencies, Result};
use crate::lti::{Resolvent, StateSpace};
use crate::units::{hz_to_rad_s, log_space, rad_s_to_hz};

mod arc;
pub use arc::{on_branch, smallest_arc, ThetaSummary, THETA_REFINE};
use arc::{refine_ends, summarise};
mod sample;
use sample::{resolve, step, Unresolved};
pub use sample::{THETA_MAX_ADDED, THETA_MAX_DEPTH, THETA_MAX_STEP_DEG};

/// The band of the analysis grid (Hz) for a loop of models: the core's whole frequency range, so
/// that its ends stand for the limits ω → 0 and ω → ∞. A loop with measured data is sampled over
/// its data's band instead (nothing is extrapolated).
pub const THETA_BAND_HZ: (f64, f64) = (1e-6, 1e9);
/// Points per decade of the analysis grid.
pub const THETA_POINTS_PER_DECADE: usize = 200;
/// An end of the grid stands for its limit when the direction of N moves by less than this over
/// the last decade (degrees).
pub const THETA_SETTLED_DEG: f64 = 0.5;

/// The answer of θ_N: the condition holds on the samples, it does not (which proves nothing), or
/// the test does not apply to this loop (and why).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThetaVerdict {
    Holds,
    NotProven,
    NotApplicable,
}

impl ThetaVerdict {
    /// "holds", "not proven" or "not applicable", for display.
    pub fn label(self) -> &'static str {
        match self {
            Self::Holds => "holds",
            Self::NotProven => "not proven",
            Self::NotApplicable => "not applicable",
        }
    }
}

/// θ_N of a loop on its analysis grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThetaReport {
    pub verdict: ThetaVerdict,
    /// Why: the arc and the grid, what failed, or why the test does not apply.
    pub reason: String,
    /// `None` when the test does not apply.
    pub summary: Option<ThetaSummary>,
    /// The sampled frequencies (rad/s, increasing: the grid, the points bisection added where θ_N
    /// turned fast, the refined ends of the arc) and θ_N there on [−90°, 270°) (NaN where N is
    /// zero or not finite; empty when the test does not apply).
    pub freq: Vec<f64>,
    pub theta_deg: Vec<f64>,
    /// Whether the grid's ends stand for the limits ω → 0 and ω → ∞ (a loop of models; their
    /// directions settled within [`THETA_SETTLED_DEG`] over the last decade); `false` for data.
    pub limits: [bool; 2],
}

impl ThetaReport {
    fn not_applicable(why: String) -> Self {
        Self {
            verdict: ThetaVerdict::NotApplicable,
            reason: why,
            summary: None,
            freq: Vec::new(),
            theta_deg: Vec::new(),
            limits: [false; 2],
        }
    }

    /// θ_N presumes a stable base-linear loop: a "holds" becomes "not proven" when it is not
    /// (`Some(false)`), and says it was not checked when that is unknown (`None`, measured data).
    pub fn with_base_linear(mut self, stable: Option<bool>) -> Self {
        match (self.verdict, stable) {
            (ThetaVerdict::Holds, Some(false)) => {
                self.verdict = ThetaVerdict::NotProven;
                self.reason = format!(
                    "the angular condition holds, but the base-linear loop is not stable, which θ_N presumes ({})",
                    self.reason
                );
            }
            (ThetaVerdict::Holds, None) => self.reason.push_str(
                "; the base-linear loop's stability, which θ_N presumes, is not checked here (no state space: judge it by the Nyquist plot of the data)",
            ),
            _ => {}
        }
        self
    }
}

/// Why θ_N does not apply to `element` (`Err`), or the element it applies to.
fn applicable(element: Option<&ResetElement>) -> std::result::Result<&ResetElement, String> {
    let el = element.ok_or_else(|| {
        "no reset element: θ_N is a test for reset loops (a linear loop is stable when its base-linear loop is: base_linear_stable)".to_string()
    })?;
    let n = el.order();
    if n != 1 {
        return Err(format!(
            "θ_N is proven for first-order reset elements (one state: Clegg, GCI, FORE, a PCI's integrator, a one-state general element); this element has {n} states (use H_β)"
        ));
    }
    let rho = el.a_rho[(0, 0)];
    if rho.abs() > 1.0 {
        return Err(format!(
            "A_ρ = {rho}: |A_ρ| > 1 breaks the reset condition that θ_N's theorem shares with H_β (no P_ρ fits)"
        ));
    }
    Ok(el)
}

/// A loop prepared for N(ω): the element's strictly proper part R₀ = C(sI − A)⁻¹B, its
/// feedthrough D_r and the loop's paths.
pub struct NyquistVector<'a> {
    r0: Resolvent,
    d_r: f64,
    chains: &'a LoopChains,
}

impl<'a> NyquistVector<'a> {
    /// Prepare `element` (any order: this is only the formula) in the loop `chains`.
    pub fn new(element: &ResetElement, chains: &'a LoopChains) -> Result<Self> {
        let sys = &element.sys;
        let strict = StateSpace {
            a: sys.a.clone(),
            b: sys.b.clone(),
            c: sys.c.clone(),
            d: 0.0,
        };
        Ok(Self {
            r0: Resolvent::new(&strict)?,
            d_r: sys.d,
            chains,
        })
    }

    /// N(ω) = (N_x, N_y) at ω (rad/s), up to a positive factor (module docs); not finite at a
    /// pole of a block on the imaginary axis, or outside a block's data.
    pub fn at(&self, w: f64) -> (f64, f64) {
        let s = Complex64::new(0.0, w);
        let c = self.chains;
        let l = c.pre.eval(s) * c.post.eval(s);
        let cs = c.trigger.eval(s);
        let p = c.parallel.as_ref().map_or(Complex64::ZERO, |p| p.eval(s)) + self.d_r;
        let r0 = self.r0.eval(s);
        let k = 1.0 / l.norm().max(1.0);
        let (l, a) = (l * k, (1.0 + l * p) * k);
        let nx = (a.conj() * l * cs * r0).re + l.norm_sqr() * r0.norm_sqr() * cs.re;
        let ny = a.norm_sqr() * r0.re + r0.norm_sqr() * (l.conj() * a).re;
        (nx, ny)
    }

    /// θ_N(ω) on [−90°, 270°); `None` where N is zero or not finite.
    pub fn theta_deg(&self, w: f64) -> Option<f64> {
        let (x, y) = self.at(w);
        (x.is_finite() && y.is_finite() && (x, y) != (0.0, 0.0)).then(|| on_branch(y.atan2(x)))
    }
}

/// The analysis grid of a loop (rad/s) and whether its ends stand for the limits: 10⁻⁶ … 10⁹ Hz
/// for models, the data's band for a loop with measured data; [`THETA_POINTS_PER_DECADE`] per
/// decade, both ends included.
pub fn theta_grid(chains: &LoopChains) -> (Vec<f64>, bool) {
    let par = chains.parallel.as_ref();
    let w_min = [&chains.pre, &chains.trigger, &chains.post]
        .into_iter()
        .chain(par)
        .map(|c| c.w_min())
        .fold(0.0, f64::max);
    let w_max = [&chains.pre, &chains.trigger, &chains.post]
        .into_iter()
        .chain(par)
        .map(|c| c.w_max())
        .fold(f64::INFINITY, f64::min);
    let (lo, hi) = (hz_to_rad_s(THETA_BAND_HZ.0), hz_to_rad_s(THETA_BAND_HZ.1));
    let data = w_min > 0.0 || w_max.is_finite();
    let (lo, hi) = (lo.max(w_min), hi.min(w_max));
    if hi <= lo || hi.is_nan() || lo.is_nan() {
        return (vec![lo], !data);
    }
    let steps = ((hi / lo).log10() * THETA_POINTS_PER_DECADE as f64)
        .ceil()
        .max(1.0) as usize;
    (log_space(lo, hi, steps + 1), !data)
}

/// θ_N per frequency of `freqs` (rad/s) on [−90°, 270°): `None` everywhere when the test does not
/// apply to the element, and where N is zero or not finite.
pub fn theta_n_deg(
    element: Option<&ResetElement>,
    chains: &LoopChains,
    freqs: &[f64],
) -> Result<Vec<Option<f64>>> {
    frequencies("frequency list", freqs)?;
    let Ok(el) = applicable(element) else {
        return Ok(vec![None; freqs.len()]);
    };
    let nv = NyquistVector::new(el, chains)?;
    Ok(freqs.iter().map(|&w| nv.theta_deg(w)).collect())
}

/// θ_N on the loop's analysis grid ([`theta_grid`]).
pub fn theta_n(element: Option<&ResetElement>, chains: &LoopChains) -> Result<ThetaReport> {
    let (grid, limits) = theta_grid(chains);
    let note = format!(
        "the analysis grid ({}, {THETA_POINTS_PER_DECADE} points per decade)",
        if limits {
            "10⁻⁶ … 10⁹ Hz"
        } else {
            "the data's band"
        }
    );
    theta_n_sampled(element, chains, &grid, limits, &note)
}

/// θ_N on the grid `freqs` (rad/s, increasing); no claim about the limits.
pub fn theta_n_on(
    element: Option<&ResetElement>,
    chains: &LoopChains,
    freqs: &[f64],
) -> Result<ThetaReport> {
    frequencies("frequency list", freqs)?;
    theta_n_sampled(element, chains, freqs, false, "the grid given")
}

fn theta_n_sampled(
    element: Option<&ResetElement>,
    chains: &LoopChains,
    freqs: &[f64],
    limits: bool,
    note: &str,
) -> Result<ThetaReport> {
    let el = match applicable(element) {
        Ok(el) => el,
        Err(why) => return Ok(ThetaReport::not_applicable(why)),
    };
    let nv = NyquistVector::new(el, chains)?;
    let theta_at = |w: f64| nv.theta_deg(w);
    let grid_theta: Vec<Option<f64>> = freqs.iter().map(|&w| theta_at(w)).collect();
    // Every step between neighbours below THETA_MAX_STEP_DEG (bisection), then the arc's ends
    // refined (an extreme of θ_N is sampled only to O(h²)).
    let (mut fs, theta, unresolved) = resolve(freqs, &grid_theta, theta_at);
    let bad = fs
        .iter()
        .zip(&theta)
        .find(|(_, t)| t.is_none())
        .map(|(&w, _)| w);
    let mut ds: Vec<f64> = theta.iter().map(|t| t.unwrap_or(f64::NAN)).collect();
    if bad.is_none() && unresolved.is_none() && fs.len() > 2 {
        for (w, t) in refine_ends(&fs, &ds, theta_at) {
            let at = fs.partition_point(|&x| x < w);
            fs.insert(at, w);
            ds.insert(at, t);
        }
    }
    let hz = |w: f64| rad_s_to_hz(w);
    let (lo, hi) = (hz(freqs[0]), hz(freqs[freqs.len() - 1]));
    let grid = format!(
        "sampled on {note}: {lo:.4e} … {hi:.4e} Hz, {} points, {} more where θ_N turned by more than {THETA_MAX_STEP_DEG}° between neighbours, the arc's ends refined",
        freqs.len(),
        fs.len() - freqs.len()
    );
    // Where the grid's ends stand for the limits: their direction has settled over a decade.
    let n = freqs.len() - 1;
    let decade = THETA_POINTS_PER_DECADE.min(n);
    let settled = |end: usize, inner: usize| match (grid_theta[end], grid_theta[inner]) {
        (Some(a), Some(b)) => step(a, b).abs() < THETA_SETTLED_DEG,
        _ => false,
    };
    let ends = if limits {
        [settled(0, decade), settled(n, n - decade)]
    } else {
        [false; 2]
    };
    let limit_text = if limits {
        let say = |ok: bool, which: &str, f: f64| {
            if ok {
                format!("{which} at {f:.0e} Hz (settled)")
            } else {
                format!("{which} is not taken: the direction at {f:.0e} Hz has not settled")
            }
        };
        format!(
            "; the ends stand for the limits, evaluated there: {}, {}",
            say(ends[0], "ω → 0", lo),
            say(ends[1], "ω → ∞", hi)
        )
    } else {
        "; within the loop's data or the grid given, no limits (nothing is extrapolated)".into()
    };
    let (fin_w, fin_d): (Vec<f64>, Vec<f64>) = fs
        .iter()
        .zip(&ds)
        .filter(|(_, d)| d.is_finite())
        .map(|(&w, &d)| (w, d))
        .unzip();
    let summary = (!fin_d.is_empty()).then(|| summarise(&fin_w, &fin_d));
    let (verdict, reason) = match (bad, unresolved, &summary) {
        (Some(w), _, _) => (
            ThetaVerdict::NotProven,
            format!(
                "N(ω) is zero or not finite at {:.6e} Hz (a pole on the imaginary axis?): no open half-plane is shown to hold it; {grid}{limit_text}",
                hz(w)
            ),
        ),
        (None, Some(Unresolved::Turn(w, d)), _) => (
            ThetaVerdict::NotProven,
            format!(
                "θ_N turns by {d:.1}° within 2⁻{THETA_MAX_DEPTH} of a grid cell at {:.6e} Hz: N passes through the origin, or within rounding of it, and no open half-plane is shown to hold it; {grid}{limit_text}",
                hz(w)
            ),
        ),
        (None, Some(Unresolved::Budget(w)), _) => (
            ThetaVerdict::NotProven,
            format!(
                "θ_N turns too often to be resolved within {THETA_MAX_ADDED} added points (near {:.6e} Hz): not decided; {grid}{limit_text}",
                hz(w)
            ),
        ),
        (None, None, Some(s)) if s.arc_deg < 180.0 => (
            ThetaVerdict::Holds,
            format!(
                "every sampled N(ω) lies in one open half-plane: the smallest arc holding θ_N is {:.3}° < 180° (sufficient for a first-order reset element, shown on the samples only); {grid}{limit_text}",
                s.arc_deg
            ),
        ),
        (None, None, Some(s)) => (
            ThetaVerdict::NotProven,
            format!(
                "the smallest arc holding θ_N is {:.3}° ≥ 180° (worst near {:.4e} Hz): the sufficient condition is not met, which does not make the loop unstable; {grid}{limit_text}",
                s.arc_deg,
                hz(s.worst_freq)
            ),
        ),
        (None, None, None) => (ThetaVerdict::NotProven, format!("no sample; {grid}")),
    };
    Ok(ThetaReport {
        verdict,
        reason,
        summary,
        freq: fs,
        theta_deg: ds,
        limits: ends,
    })
}

impl BuiltDesign {
    /// θ_N of the design's loop on its analysis grid (a version-1 design's paper loop too).
    pub fn theta_n(&self) -> Result<ThetaReport> {
        theta_n(self.element.as_ref(), &self.loop_chains()?)
    }

    /// θ_N at `freqs` (rad/s); `None` where it does not apply.
    pub fn theta_n_deg(&self, freqs: &[f64]) -> Result<Vec<Option<f64>>> {
        theta_n_deg(self.element.as_ref(), &self.loop_chains()?, freqs)
    }
}
