//! `resetlab check`: Lemma 1 for the element, H_β for the loop, base-linear stability, and θ_N
//! (the toolbox's frequency-domain test for first-order reset elements).

use clap::Args;
use serde::Serialize;

use resetlab_core::stability::{
    lemma1, HBetaCertificate, HBetaReport, ThetaReport, ThetaVerdict, Verdict,
};
use resetlab_core::units::rad_s_to_hz;

use super::Doc;
use crate::args::DesignArgs;
use crate::fail::Fail;
use crate::variations::{run_varied, Varied};
use resetlab_core::design::Design;

#[derive(Args, Debug, Clone)]
pub struct CheckArgs {
    #[command(flatten)]
    pub design: DesignArgs,
}

/// Lemma 1: sup over δ > 0 of ρ(A_ρ e^{Aδ}) < 1.
#[derive(Serialize)]
pub struct Lemma1Out {
    pub holds: bool,
    pub max_spectral_radius: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub argmax_delta_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit_delta_to_zero: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta_range_s: Option<[f64; 2]>,
    /// Present for a design without a reset element.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<&'static str>,
}

/// H_β (docs/cli.md): three-valued (`holds` only for the verdict "holds"; "not_checked" says why in
/// `reason`); the β interval has an unbounded end as `null`; a certificate at the high-frequency
/// limit is `certificate_freq_hz: null` with `certificate_at_high_frequency_limit`.
#[derive(Serialize)]
pub struct HBetaOut {
    pub holds: bool,
    pub verdict: Verdict,
    pub reason: String,
    pub beta_interval: Option<[Option<f64>; 2]>,
    pub certificate_freq_hz: Option<f64>,
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub certificate_at_high_frequency_limit: bool,
    /// More than one resetting state: the β and P_ρ that satisfy it (present only then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lmi_certificate: Option<HBetaCertificate>,
    pub note: String,
}

impl From<HBetaReport> for HBetaOut {
    fn from(r: HBetaReport) -> Self {
        let bound = |x: f64| x.is_finite().then_some(x);
        let at_limit = r.certificate_freq.is_some_and(|w| w.is_infinite());
        HBetaOut {
            holds: r.holds,
            verdict: r.verdict,
            reason: r.note.clone(),
            beta_interval: r.beta_interval.map(|(a, b)| [bound(a), bound(b)]),
            certificate_freq_hz: r
                .certificate_freq
                .filter(|w| w.is_finite())
                .map(rad_s_to_hz),
            certificate_at_high_frequency_limit: at_limit,
            lmi_certificate: r.certificate,
            note: r.note,
        }
    }
}

/// θ_N (docs/cli.md): the verdict from the branch-free test, the toolbox's numbers on its branch
/// [−90°, 270°) beside it; every number is `null` when the test does not apply.
#[derive(Serialize)]
pub struct ThetaOut {
    pub verdict: ThetaVerdict,
    pub reason: String,
    pub min_deg: Option<f64>,
    pub max_deg: Option<f64>,
    pub spread_deg: Option<f64>,
    pub arc_deg: Option<f64>,
    pub freq_hz_of_worst: Option<f64>,
    pub toolbox_test: Option<bool>,
    pub band_hz: Option<[f64; 2]>,
    pub limits: [bool; 2],
}

impl From<ThetaReport> for ThetaOut {
    fn from(r: ThetaReport) -> Self {
        let s = r.summary.as_ref();
        ThetaOut {
            verdict: r.verdict,
            min_deg: s.map(|s| s.min_deg),
            max_deg: s.map(|s| s.max_deg),
            spread_deg: s.map(|s| s.spread_deg),
            arc_deg: s.map(|s| s.arc_deg),
            freq_hz_of_worst: s.map(|s| rad_s_to_hz(s.worst_freq)),
            toolbox_test: s.map(|s| s.toolbox_test),
            band_hz: match (r.freq.first(), r.freq.last()) {
                (Some(&lo), Some(&hi)) => Some([rad_s_to_hz(lo), rad_s_to_hz(hi)]),
                _ => None,
            },
            limits: r.limits,
            reason: r.reason,
        }
    }
}

#[derive(Serialize)]
pub struct CheckOutput {
    pub lemma1: Lemma1Out,
    pub h_beta: HBetaOut,
    /// `null` for a loop with measured data (no state space), `base_linear_note` says why.
    pub base_linear_stable: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_linear_note: Option<String>,
    pub theta_n: ThetaOut,
}

/// Why the loop has no state space (a block of measured data), if it has none.
fn unrealised(built: &resetlab_core::design::BuiltDesign) -> Option<String> {
    let g = built.general()?;
    let chains = [
        Some(&g.pre),
        Some(&g.trigger),
        g.par.as_ref(),
        Some(&g.pos),
        Some(&g.plant),
    ];
    chains
        .into_iter()
        .flatten()
        .find_map(|c| c.state_space().err())
        .map(|e| e.to_string())
}

pub fn run(a: CheckArgs) -> Result<Varied<CheckOutput, ()>, Fail> {
    run_varied(&a.design, run_one, |_| None)
}

fn run_one(design: Design) -> Result<CheckOutput, Fail> {
    let built = design.build()?;
    let lemma = match &built.element {
        Some(el) => {
            let r = lemma1(el)?;
            Lemma1Out {
                holds: r.holds,
                max_spectral_radius: r.max_spectral_radius,
                argmax_delta_s: Some(r.argmax_delta_s),
                limit_delta_to_zero: Some(r.limit_delta_to_zero),
                delta_range_s: Some([r.delta_range_s.0, r.delta_range_s.1]),
                note: None,
            }
        }
        None => Lemma1Out {
            holds: true,
            max_spectral_radius: 0.0,
            argmax_delta_s: None,
            limit_delta_to_zero: None,
            delta_range_s: None,
            note: Some("no reset element"),
        },
    };
    // θ_N needs frequency responses only (a measured plant too), and presumes a stable
    // base-linear loop.
    let theta = built.theta_n()?;
    // A measured plant has no state space: the loop's checks need a fitted model.
    if let Some(why) = unrealised(&built) {
        return Ok(CheckOutput {
            lemma1: lemma,
            h_beta: HBetaReport::not_checked(why.clone()).into(),
            base_linear_stable: None,
            base_linear_note: Some(why),
            theta_n: theta.with_base_linear(None).into(),
        });
    }
    let base_linear_stable = built.base_linear_closed_loop()?.is_hurwitz()?;
    Ok(CheckOutput {
        lemma1: lemma,
        h_beta: built.h_beta()?.into(),
        base_linear_stable: Some(base_linear_stable),
        base_linear_note: None,
        theta_n: theta.with_base_linear(Some(base_linear_stable)).into(),
    })
}

pub const DOC: Doc = Doc {
    example: "check --preset set1-fosre",
    keys: &[
        ("lemma1", "Lemma 1 for the element alone"),
        (
            "lemma1.holds",
            "sup over δ > 0 of ρ(A_ρ e^{Aδ}) < 1 on the δ grid",
        ),
        ("lemma1.max_spectral_radius", "the largest ρ found"),
        ("lemma1.argmax_delta_s", "the δ where it was found (s)"),
        (
            "lemma1.limit_delta_to_zero",
            "ρ(A_ρ), the limit δ → 0 (excluded by the Lemma)",
        ),
        ("lemma1.delta_range_s", "the δ grid searched, [lo, hi] (s)"),
        ("lemma1.note", "only without a reset element"),
        ("h_beta", "the H_β condition for the closed loop"),
        ("h_beta.holds", "true only for the verdict `holds`"),
        (
            "h_beta.verdict",
            "`holds`, `fails` (with its certificate frequency, or a reason no frequency shows: a reset matrix of spectral radius above 1) or `not_checked` (e.g. two resetting states and no certificate found)",
        ),
        (
            "h_beta.reason",
            "why: the interval, the violated condition, or why not checked",
        ),
        (
            "h_beta.beta_interval",
            "the open β interval where it holds, [lo, hi] (an unbounded end is null), or null",
        ),
        (
            "h_beta.certificate_freq_hz",
            "a frequency that certifies failure (Hz), or null (none, or the failure is not at a frequency: see `reason`)",
        ),
        (
            "h_beta.certificate_at_high_frequency_limit",
            "present (true) when the failing condition is the limit ω → ∞",
        ),
        (
            "h_beta.lmi_certificate",
            "present when more than one state resets and a certificate was found",
        ),
        ("h_beta.lmi_certificate.beta", "β, one entry per resetting state"),
        (
            "h_beta.lmi_certificate.p_rho",
            "P_ρ by rows (symmetric, positive definite, trace 1)",
        ),
        (
            "h_beta.lmi_certificate.margin",
            "the worst relative margin λ_min/‖·‖_F of He H_β on the check's sweep, four times as dense as the search's (> 0)",
        ),
        (
            "h_beta.note",
            "the same as `reason` (kept for older scripts)",
        ),
        (
            "base_linear_stable",
            "the loop with A_ρ = I is Hurwitz (null for a loop of measured data)",
        ),
        (
            "variations.*",
            "with several `--plant-frf` variations: `[{\"name\": …, …the keys above…}]`, one per variation",
        ),
        (
            "base_linear_note",
            "why `base_linear_stable` is null: a block of the loop is measured data (no state space)",
        ),
        (
            "theta_n",
            "θ_N, the toolbox's frequency-domain test for first-order reset elements (N(ω) = (Re M̄₁M₂, Re M̄₁M₃), θ_N = atan2(N_y, N_x)): sufficient only, from frequency responses only (measured plants too), on the sampled grid (docs/conventions.md, \"Stability and reliability from data\")",
        ),
        (
            "theta_n.verdict",
            "`holds` (every sampled N(ω) in one open half-plane: the smallest arc holding the angles < 180°), `not_proven` (it is not, or N vanishes, or the base-linear loop is unstable: never \"unstable\") or `not_applicable` (no reset element, more than one state, |A_ρ| > 1)",
        ),
        (
            "theta_n.reason",
            "why: the arc, the grid and its limits, what failed, or why the test does not apply",
        ),
        (
            "theta_n.min_deg",
            "the smallest θ_N on the toolbox's branch [−90°, 270°) (null: not applicable)",
        ),
        (
            "theta_n.max_deg",
            "the largest θ_N on [−90°, 270°) (null: not applicable)",
        ),
        (
            "theta_n.spread_deg",
            "max − min on [−90°, 270°), the toolbox's spread (null: not applicable)",
        ),
        (
            "theta_n.arc_deg",
            "the smallest arc of the circle holding every θ_N, branch-free; the verdict is arc < 180° (null: not applicable)",
        ),
        (
            "theta_n.freq_hz_of_worst",
            "where N points farthest from the mean direction of all N/|N| (for a test that holds, an end of the arc): where the condition is closest to failing, or fails (Hz; null: not applicable)",
        ),
        (
            "theta_n.toolbox_test",
            "the toolbox's test: spread < 180° and every θ_N in (−90°, 180°) or in (0°, 270°) — conservative where the angles straddle −90° (null: not applicable)",
        ),
        (
            "theta_n.band_hz",
            "the band sampled, [lo, hi] (Hz): 10⁻⁶ … 10⁹ Hz for models, the data's band for a measured plant; 200 points per decade, bisected where θ_N turns by more than 5° between neighbours, the arc's ends refined (null: not applicable)",
        ),
        (
            "theta_n.limits",
            "[low, high]: whether the band's ends stand for ω → 0 and ω → ∞ (models, the direction settled within 0.5° over the last decade); [false, false] for data (nothing is extrapolated)",
        ),
    ],
};
