//! Stability checks: Lemma 1 for the open-loop element (a unique, globally attracting periodic
//! steady state for every input frequency), and the H_β condition for the closed loop (Theorem:
//! for one resetting state the interval of β for which H_β is strictly positive real, or a
//! frequency that certifies there is none; for two, a search for (β, P_ρ); for any, a reset
//! matrix of spectral radius above 1 proves it fails); and θ_N (`theta`), the toolbox's
//! frequency-domain test for first-order reset elements, from base-linear frequency responses
//! only (measured plants too).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::closed_loop::ClosedLoop;
use crate::design::BuiltDesign;
use crate::element::ResetElement;
use crate::lti::{dot_real_row, eigenvalues, HessenbergResolvent};
use crate::solve::{self, Goal};
use crate::units::{hz_to_rad_s, log_space, rad_s_to_hz};
use crate::Result;

mod lmi;
mod theta;
pub use lmi::HBetaCertificate;
pub use theta::{
    on_branch, smallest_arc, theta_grid, theta_n, theta_n_deg, theta_n_on, NyquistVector,
    ThetaReport, ThetaSummary, ThetaVerdict, THETA_BAND_HZ, THETA_MAX_ADDED, THETA_MAX_DEPTH,
    THETA_MAX_STEP_DEG, THETA_POINTS_PER_DECADE, THETA_REFINE, THETA_SETTLED_DEG,
};

/// The three honest answers of a stability check: it was checked and holds, it was checked and
/// fails (with its reason: a certificate frequency, or a reset matrix that no P_ρ fits), or it was
/// not checked (and why) — never "fails" for "not checked".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Holds,
    Fails,
    NotChecked,
}

impl Verdict {
    /// "holds", "fails" or "not checked", for display.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Fails => "fails",
            Verdict::NotChecked => "not checked",
        }
    }
}

/// Outcome of the H_β condition (Theorem): for one resetting state (P_ρ = 1) the exact β interval
/// or a failing frequency; for two, a certificate (β, P_ρ) when the search finds one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HBetaReport {
    /// `verdict == Verdict::Holds`.
    pub holds: bool,
    pub verdict: Verdict,
    /// The open interval of β for which H_β is strictly positive real (when non-empty).
    pub beta_interval: Option<(f64, f64)>,
    /// A frequency (rad/s) that certifies infeasibility: where Re H_β(jω) = β a(ω) + b(ω) has
    /// a(ω) ≈ 0 and b(ω) < 0, or where the lower and upper bounds on β cross. `None` for a failure
    /// that no frequency shows (a reset matrix of spectral radius above 1: see `note`).
    pub certificate_freq: Option<f64>,
    /// Why: the interval's meaning, the violated condition, or why it was not checked.
    pub note: String,
    /// More than one resetting state: the (β, P_ρ) found that satisfies the condition.
    #[serde(default)]
    pub certificate: Option<HBetaCertificate>,
}

impl HBetaReport {
    /// "Not checked", with why (e.g. a loop of measured data has no state space).
    pub fn not_checked(why: impl Into<String>) -> Self {
        Self::new(Verdict::NotChecked, None, None, why)
    }

    fn new(
        verdict: Verdict,
        beta_interval: Option<(f64, f64)>,
        certificate_freq: Option<f64>,
        note: impl Into<String>,
    ) -> Self {
        Self {
            holds: verdict == Verdict::Holds,
            verdict,
            beta_interval,
            certificate_freq,
            note: note.into(),
            certificate: None,
        }
    }
}

/// The band (rad/s) the H_β checks sweep: 10⁻⁴ … 10⁷ Hz, widened to two decades beyond the
/// slowest and the fastest pole of A_cl (a CRONE band may reach 10⁹ Hz, and a lightly damped
/// mode outside the sweep would go unseen), within 10⁻¹⁰ … 10¹³ Hz. `poles`: A_cl's eigenvalues.
fn band(poles: &[Complex64]) -> (f64, f64) {
    let mags: Vec<f64> = poles
        .iter()
        .map(|z| z.norm())
        .filter(|m| m.is_finite() && *m > 0.0)
        .collect();
    let slow_hz = rad_s_to_hz(mags.iter().copied().fold(f64::INFINITY, f64::min));
    let fast_hz = rad_s_to_hz(mags.iter().copied().fold(0.0, f64::max));
    let lo_hz = 1e-4f64.min(slow_hz / 100.0).max(1e-10);
    let hi_hz = 1e7f64.max(fast_hz * 100.0).min(1e13);
    (hz_to_rad_s(lo_hz), hz_to_rad_s(hi_hz))
}

/// The frequencies (rad/s) the H_β checks sample: DC and the band at 200·`density` points per
/// decade.
fn sweep((lo_w, hi_w): (f64, f64), density: usize) -> Vec<f64> {
    let decades = (hi_w / lo_w).log10();
    let steps = (200.0 * decades).round().max(1.0) as usize * density;
    let mut ws = vec![0.0];
    ws.extend(log_space(lo_w, hi_w, steps + 1));
    ws
}

/// H_β(s) = [βC_p, 0, 1](sI − A_cl)⁻¹B₀ (docs/conventions.md, Stability): Re H_β(jω) = β a(ω) + b(ω) is affine in
/// β, so the feasible set is the intersection of half-lines, computed on a dense log sweep
/// (DC and 10⁻⁴ … 10⁷ Hz, widened to two decades beyond A_cl's poles; 200 points per decade)
/// plus the high-frequency condition lim ω² Re H_β(jω) = −C₀ A_cl B₀ > 0 of a strictly proper
/// SPR function. The reset condition (|γ| ≤ 1 for the one resetting state, P_ρ = 1) is assumed:
/// [`BuiltDesign::h_beta`] checks it first.
pub fn h_beta(cl: &ClosedLoop, reset_state: usize) -> Result<HBetaReport> {
    h_beta_on(cl, reset_state, band(&eigenvalues(&cl.a)?))
}

/// [`h_beta`] on the sweep of `band` (rad/s).
fn h_beta_on(cl: &ClosedLoop, reset_state: usize, band: (f64, f64)) -> Result<HBetaReport> {
    let n = cl.a.nrows();
    let mut b0 = DVector::zeros(n);
    b0[reset_state] = 1.0;
    let mut er = nalgebra::RowDVector::zeros(n);
    er[reset_state] = 1.0;
    // Each sample gives (a, b, ω, size): the constraint β a + b > 0, and the size a is measured
    // against to decide a ≈ 0 (no β in the constraint).
    let mut samples: Vec<(f64, f64, f64, f64)> = Vec::new();
    let ws = sweep(band, 1);
    let resolvent = HessenbergResolvent::new(&cl.a);
    let b0h = resolvent.project(&b0);
    let c_p = cl.reset_surface();
    for &w in &ws {
        let x = resolvent
            .apply(Complex64::new(0.0, w), &b0h)
            .ok_or_else(|| {
                crate::Error::Infeasible(
                    "the base-linear closed loop has a pole on the imaginary axis".into(),
                )
            })?;
        let gp = dot_real_row(&c_p, &x);
        samples.push((gp.re, dot_real_row(&er, &x).re, w, gp.norm()));
    }
    // High-frequency condition: −(β C_y + e_rᵀ) A b₀ > 0, i.e. β·(−C_y A b₀) + (−e_rᵀ A b₀) > 0.
    let ab0 = &cl.a * &b0;
    let (a_lim, b_lim) = (-(&c_p * &ab0)[0], -(&er * &ab0)[0]);
    samples.push((a_lim, b_lim, f64::INFINITY, a_lim.abs() + b_lim.abs()));
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut w_lo, mut w_hi) = (0.0, 0.0);
    // a ≈ 0 is decided sample by sample: Re G_p(jω) against |G_p(jω)| (its rounding), the limit
    // against its own terms. A scale shared by the sweep would take the accurate but small a of
    // high frequencies for zero (G_p falls as 1/ω²), and a loop in another time unit (A_cl → kA_cl
    // scales the sweep by 1/k and the limit by k) would get another verdict.
    for &(a, b, w, scale) in &samples {
        if a.abs() <= 1e-14 * scale {
            if b <= 0.0 {
                return Ok(HBetaReport::new(
                    Verdict::Fails,
                    None,
                    Some(w),
                    "Re H_β(jω) ≤ 0 for every β at the certificate frequency",
                ));
            }
        } else if a > 0.0 {
            if -b / a > lo {
                lo = -b / a;
                w_lo = w;
            }
        } else if -b / a < hi {
            hi = -b / a;
            w_hi = w;
        }
    }
    if lo < hi {
        Ok(HBetaReport::new(
            Verdict::Holds,
            Some((lo, hi)),
            None,
            "H_β is strictly positive real for every β in the open interval (on the sweep: DC, 10⁻⁴ … 10⁷ Hz or two decades beyond the loop's poles, 200 points per decade; and at its high-frequency limit)",
        ))
    } else {
        // The two binding frequencies bracket a sign change of a(ω) where b < 0: report the one
        // with the larger violation for the best compromise β.
        let beta_mid = 0.5 * (lo + hi);
        let viol = |w: f64| {
            samples
                .iter()
                .find(|s| s.2 == w)
                .map(|s| beta_mid * s.0 + s.1)
                .unwrap_or(0.0)
        };
        let cert = if viol(w_lo) < viol(w_hi) { w_lo } else { w_hi };
        Ok(HBetaReport::new(
            Verdict::Fails,
            None,
            Some(cert),
            format!(
                "no β works: the sweep needs β > {lo:.6e} (at {:.4} Hz) and β < {hi:.6e} (at {:.4} Hz)",
                rad_s_to_hz(w_lo),
                rad_s_to_hz(w_hi)
            ),
        ))
    }
}

impl BuiltDesign {
    /// H_β for the design: exact for one resetting state; for more (an LMI) a search for a
    /// certificate, "not checked" when it finds none; a linear controller needs only base-linear
    /// stability.
    pub fn h_beta(&self) -> Result<HBetaReport> {
        let cl = self.closed_loop()?;
        // A_cl's poles once: for stability and for the band the checks sweep.
        let poles = eigenvalues(&cl.a)?;
        let stable = poles.iter().all(|p| p.re < 0.0);
        let Some(el) = &self.element else {
            return Ok(HBetaReport::new(
                if stable {
                    Verdict::Holds
                } else {
                    Verdict::Fails
                },
                None,
                None,
                "linear controller: no reset, stability is that of the linear loop",
            ));
        };
        if !stable {
            return Ok(HBetaReport::new(
                Verdict::Fails,
                None,
                None,
                "the base-linear closed loop is not Hurwitz (H_β needs A_cl Hurwitz)",
            ));
        }
        h_beta_reset(&cl, &el.a_rho, el.reset_state, band(&poles))
    }
}

/// H_β of a loop whose element resets by `a_rho` (A_cl Hurwitz, the caller checks): failed at
/// once when the reset matrix of the resetting states has spectral radius above 1; then exact
/// for the single resetting state `reset_state`, else by a search for (β, P_ρ) (`lmi`).
fn h_beta_reset(
    cl: &ClosedLoop,
    a_rho: &DMatrix<f64>,
    reset_state: Option<usize>,
    band: (f64, f64),
) -> Result<HBetaReport> {
    let (reset, a_r) = reset_block(a_rho);
    if let Some(report) = reset_growth(&a_r)? {
        return Ok(report);
    }
    match reset_state {
        Some(r) => h_beta_on(cl, r, band),
        None => h_beta_states(cl, &reset, &a_r, band),
    }
}

/// The resetting states of A_ρ (those whose row or column differs from the identity's) and A_ρ
/// restricted to them, A_ρr. (A coupling entry makes both its row's and its column's state
/// resetting, so A_ρ is diag(A_ρr, I) over these states, the Theorem's form.)
fn reset_block(a_rho: &DMatrix<f64>) -> (Vec<usize>, DMatrix<f64>) {
    let n = a_rho.nrows();
    let id = |i: usize, j: usize| f64::from(i == j);
    let reset: Vec<usize> = (0..n)
        .filter(|&i| (0..n).any(|j| a_rho[(i, j)] != id(i, j) || a_rho[(j, i)] != id(j, i)))
        .collect();
    let a_r = DMatrix::from_fn(reset.len(), reset.len(), |i, j| a_rho[(reset[i], reset[j])]);
    (reset, a_r)
}

/// The Theorem needs P_ρ ≻ 0 with A_ρrᵀP_ρA_ρr ⪯ P_ρ, which no P_ρ has when ρ(A_ρr) > 1 (for an
/// eigenvector v, vᴴA_ρrᵀP_ρA_ρr v = |λ|² vᴴP_ρv): then H_β fails, whatever β. Within rounding
/// of 1 (a reset to −1.0000000000001 x) it is not checked: no tolerance decides that.
fn reset_growth(a_r: &DMatrix<f64>) -> Result<Option<HBetaReport>> {
    if a_r.is_empty() {
        return Ok(None);
    }
    let rho = eigenvalues(a_r)?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    let note = |what: &str| {
        format!(
            "the reset matrix of the resetting states has spectral radius {rho:.15}{what}: no P_ρ ≻ 0 has A_ρᵀP_ρA_ρ ⪯ P_ρ (the Theorem's reset condition), so H_β cannot hold"
        )
    };
    Ok(if rho > 1.0 + 1e-12 {
        Some(HBetaReport::new(Verdict::Fails, None, None, note(" > 1")))
    } else if rho > 1.0 {
        Some(HBetaReport::new(
            Verdict::NotChecked,
            None,
            None,
            format!(
                "the reset matrix of the resetting states has spectral radius {rho:.15}, above 1 by rounding only: the reset condition A_ρᵀP_ρA_ρ ⪯ P_ρ is not decided"
            ),
        ))
    } else {
        None
    })
}

/// H_β with the resetting states `reset` and A_ρ restricted to them, `a_r` (ρ(a_r) ≤ 1), by a
/// search for (β, P_ρ) (`lmi`) on the sweep of `band`.
fn h_beta_states(
    cl: &ClosedLoop,
    reset: &[usize],
    a_r: &DMatrix<f64>,
    band: (f64, f64),
) -> Result<HBetaReport> {
    let not_checked = |why: String| Ok(HBetaReport::new(Verdict::NotChecked, None, None, why));
    if reset.is_empty() {
        return Ok(HBetaReport::new(
            Verdict::Holds,
            None,
            None,
            "no state resets (A_ρ = I): the loop is its base-linear self, which is Hurwitz",
        ));
    }
    if reset.len() > lmi::MAX_RESET_STATES {
        return not_checked(format!(
            "{} resetting states: H_β is an LMI in β and P_ρ, searched for at most {} (a SORE has 2)",
            reset.len(),
            lmi::MAX_RESET_STATES
        ));
    }
    match lmi::search(cl, reset, a_r, &sweep(band, 1))? {
        lmi::Search::Found(mut cert) => {
            // Again on a sweep four times as dense, from the matrices.
            let (margin, reset_ok, p_min) = lmi::check(cl, reset, a_r, &sweep(band, 4), &cert)?;
            if margin > 0.0 && reset_ok >= -lmi::RESET_TOLERANCE && p_min > 0.0 {
                let mut r = HBetaReport::new(
                    Verdict::Holds,
                    None,
                    None,
                    format!(
                        "{} resetting states: H_β is strictly positive real for the β and P_ρ found (an LMI, solved by search; checked on a sweep four times as dense)",
                        reset.len()
                    ),
                );
                // The margin that was checked, not the search's.
                cert.margin = margin;
                r.certificate = Some(cert);
                Ok(r)
            } else if margin.is_finite() && reset_ok.is_finite() && p_min.is_finite() {
                not_checked(format!(
                    "{} resetting states: the β and P_ρ found fail between the sweep's points (margin {margin:.3e}); H_β is an LMI there",
                    reset.len()
                ))
            } else {
                not_checked(format!(
                    "{} resetting states: the check of the β and P_ρ found met a value that is not finite",
                    reset.len()
                ))
            }
        }
        lmi::Search::NotFound {
            margin,
            binding,
            bound,
        } => {
            let at = binding.describe();
            let region = if bound < 0.0 {
                " No β with ‖β‖ up to 8.6·10³ times its scale and P_ρ ≻ 0 satisfies it on the sweep (a bound from the search, not a proof for every β)."
            } else {
                ""
            };
            let best = if margin.is_finite() {
                format!("best worst margin {margin:.3e}, bound by {at}")
            } else {
                format!("bound by {at}")
            };
            not_checked(format!(
                "{} resetting states: H_β is an LMI in β and P_ρ; the search found none ({best}).{region}",
                reset.len()
            ))
        }
    }
}

/// Outcome of Lemma 1: sup_{δ>0} ρ(A_ρ e^{Aδ}) < 1, evaluated on a log grid of δ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lemma1Report {
    /// max ρ < 1 on the whole grid.
    pub holds: bool,
    /// The largest spectral radius found on the grid.
    pub max_spectral_radius: f64,
    /// The δ (s) where it was found.
    pub argmax_delta_s: f64,
    /// ρ(A_ρ), the limit for δ → 0: it is 1 whenever some state does not reset, which the Lemma
    /// allows since δ = 0 itself is excluded.
    pub limit_delta_to_zero: f64,
    /// The δ grid (s) that was searched.
    pub delta_range_s: (f64, f64),
}

/// δ points of Lemma 1's coarse grid (16 per decade on 10 decades of δ).
pub const LEMMA1_GRID: usize = 160;
/// Local maxima of the coarse grid refined by golden-section search.
pub const LEMMA1_PEAKS: usize = 3;
/// Golden-section steps per peak: the bracket of two grid cells shrinks by 0.618²⁰ ≈ 7e-5.
pub const LEMMA1_REFINE: usize = 20;

fn spectral_radius(m: &DMatrix<f64>) -> Result<f64> {
    Ok(eigenvalues(m)?.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

/// Lemma 1: the supremum of ρ(A_ρ e^{Aδ}) over δ from 10⁻³/|λ|max to 10³/|λ|min of A (10⁻⁶ …
/// 10⁶ s for A = 0), found on [`LEMMA1_GRID`] log-spaced δ and refined by golden-section search
/// around the [`LEMMA1_PEAKS`] highest local maxima. Every point costs a matrix exponential and an
/// eigenvalue solve (O(n³)), which for a CRONE element of order 64 is milliseconds: a fine grid
/// everywhere would cost seconds, the refinement finds the peak more exactly for less.
pub fn lemma1(elem: &ResetElement) -> Result<Lemma1Report> {
    let a = &elem.sys.a;
    let mags: Vec<f64> = eigenvalues(a)?
        .iter()
        .map(|z| z.norm())
        .filter(|&m| m > 0.0)
        .collect();
    let (lo, hi) = if mags.is_empty() {
        (1e-6, 1e6)
    } else {
        let max = mags.iter().cloned().fold(0.0, f64::max);
        let min = mags.iter().cloned().fold(f64::INFINITY, f64::min);
        (1e-3 / max, 1e3 / min)
    };
    let rho_at = |log_delta: f64| -> Result<f64> {
        let m = &elem.a_rho * (a * log_delta.exp()).exp();
        // An unstable A overflows e^{Aδ} at large δ: then ρ is unbounded and the Lemma fails
        // (and an eigen-solver must never see a NaN matrix).
        if m.iter().all(|x| x.is_finite()) {
            spectral_radius(&m)
        } else {
            Ok(f64::INFINITY)
        }
    };
    let (l0, l1) = (lo.ln(), hi.ln());
    let at = |k: usize| l0 + (l1 - l0) * k as f64 / (LEMMA1_GRID - 1) as f64;
    let grid: Vec<f64> = (0..LEMMA1_GRID)
        .map(|k| rho_at(at(k)))
        .collect::<Result<_>>()?;
    let arg = |k: usize| (grid[k], at(k).exp());
    let mut best = (0..LEMMA1_GRID)
        .map(arg)
        .fold((0.0f64, lo), |b, p| if p.0 > b.0 { p } else { b });
    // Interior local maxima, highest first; an unbounded ρ needs no refinement.
    let mut peaks: Vec<usize> = (1..LEMMA1_GRID - 1)
        .filter(|&k| grid[k].is_finite() && grid[k] >= grid[k - 1] && grid[k] >= grid[k + 1])
        .collect();
    peaks.sort_by(|&i, &j| grid[j].total_cmp(&grid[i]));
    for &k in peaks.iter().take(LEMMA1_PEAKS) {
        let m = solve::golden(&rho_at, at(k - 1), at(k + 1), Goal::Max, 0.0, LEMMA1_REFINE)?;
        if m.fx > best.0 {
            best = (m.fx, m.x.exp());
        }
    }
    Ok(Lemma1Report {
        holds: best.0 < 1.0,
        max_spectral_radius: best.0,
        argmax_delta_s: best.1,
        limit_delta_to_zero: spectral_radius(&elem.a_rho)?,
        delta_range_s: (lo, hi),
    })
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod theta_sim_tests;
#[cfg(test)]
mod theta_tests;
