//! `resetlab check`: Lemma 1 for the element, H_β for the loop, base-linear stability.

use clap::Args;
use serde::Serialize;

use resetlab_core::stability::{lemma1, HBetaCertificate, HBetaReport, Verdict};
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

#[derive(Serialize)]
pub struct CheckOutput {
    pub lemma1: Lemma1Out,
    pub h_beta: HBetaOut,
    /// `null` for a loop with measured data (no state space), `base_linear_note` says why.
    pub base_linear_stable: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_linear_note: Option<String>,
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
    // A measured plant has no state space: the loop's checks need a fitted model.
    if let Some(why) = unrealised(&built) {
        return Ok(CheckOutput {
            lemma1: lemma,
            h_beta: HBetaReport::not_checked(why.clone()).into(),
            base_linear_stable: None,
            base_linear_note: Some(why),
        });
    }
    let base_linear_stable = built.base_linear_closed_loop()?.is_hurwitz()?;
    Ok(CheckOutput {
        lemma1: lemma,
        h_beta: built.h_beta()?.into(),
        base_linear_stable: Some(base_linear_stable),
        base_linear_note: None,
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
    ],
};
