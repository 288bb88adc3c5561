//! `resetlab tune`: the paper's tuning guideline (Sec. 5), automated — a FOSRE CgLp for ω_lb,
//! ω_c and a phase margin; the design can be saved and passed back with `--design FILE`.

use clap::Args;
use serde::Serialize;

use resetlab_core::design::Design;
use resetlab_core::presets::preset;
use resetlab_core::tune::{third_harmonic_peak_hz, tune, TuneReport, TuneRequest};

use super::Doc;
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct TuneArgs {
    /// Base design whose controller and plant are kept.
    #[arg(long, value_name = "NAME", default_value = "set1-fosre")]
    pub preset: String,
    /// Target ω_lb (Hz); or use --l3-peak.
    #[arg(
        long = "w-lb-hz",
        value_name = "HZ",
        allow_hyphen_values = true,
        required_unless_present = "l3_peak"
    )]
    pub w_lb_hz: Option<f64>,
    /// Put ω_lb on the peak of the base design's open-loop 3rd harmonic (the paper's set 2).
    #[arg(long = "l3-peak", conflicts_with = "w_lb_hz")]
    pub l3_peak: bool,
    /// Crossover ω_c (Hz).
    #[arg(
        long = "w-c-hz",
        value_name = "HZ",
        default_value_t = 150.0,
        allow_hyphen_values = true
    )]
    pub w_c_hz: f64,
    /// Required DF phase margin (degrees).
    #[arg(
        long = "pm-deg",
        value_name = "DEG",
        default_value_t = 45.0,
        allow_hyphen_values = true
    )]
    pub pm_deg: f64,
}

#[derive(Serialize)]
pub struct TuneOutput {
    pub design: Design,
    pub report: TuneReport,
}

pub fn run(a: TuneArgs) -> Result<TuneOutput, Fail> {
    let base = preset(&a.preset).map_err(|e| Fail::flag("--preset", e))?;
    let w_lb_hz = match a.w_lb_hz {
        Some(f) => f,
        None => third_harmonic_peak_hz(&base).map_err(|e| Fail::flag("--l3-peak", e))?,
    };
    let req = TuneRequest {
        w_lb_hz,
        w_c_hz: a.w_c_hz,
        pm_deg: a.pm_deg,
    };
    let (design, report) = tune(base, req)?;
    Ok(TuneOutput { design, report })
}

pub const DOC: Doc = Doc {
    example: "tune --w-lb-hz 2 --w-c-hz 150 --pm-deg 45",
    keys: &[
        ("design", "the tuned design JSON (the schema of `preset`)"),
        ("design.*", "(see `preset`)"),
        ("report", "every step taken and the final metrics"),
        ("report.request", "what was asked"),
        (
            "report.request.w_lb_hz",
            "ω_lb (Hz), given or located by --l3-peak",
        ),
        ("report.request.w_c_hz", "crossover ω_c (Hz)"),
        (
            "report.request.pm_deg",
            "the phase margin asked for (degrees)",
        ),
        ("report.trace", "one entry per step of the guideline"),
        (
            "report.trace[].*",
            "step, λ, β, ω_l, ω_rα, γ, ψ cost, ψ(ω_c), phase margin",
        ),
        ("report.psi_at_w_lb_rad", "ψ(ω_lb) of the result (rad), ≈ 0"),
        (
            "report.psi_cost_deg",
            "RMS of ψ over ω_lb/100 … ω_lb (degrees)",
        ),
        ("report.psi_c_deg", "ψ(ω_c) (degrees), below −85"),
        (
            "report.phase_margin_deg",
            "DF phase margin of the result (degrees)",
        ),
        (
            "report.low_freq_harmonic_db",
            "max over ω_lb/10 … ω_lb of |L₃|/|L₁| (dB)",
        ),
        ("report.kp", "k_p of the result"),
        ("report.alpha", "α of the result"),
    ],
};
