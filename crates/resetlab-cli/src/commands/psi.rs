//! `resetlab psi`: ψ(ω) = ∠X₂/E of the base-linear element, and every ω_lb (ψ = 0) found.

use clap::Args;
use serde::Serialize;

use resetlab_core::psi::{psi_response, PsiMethod};
use resetlab_core::units::{checked_hz_list, rad_s_list_to_hz};

use super::Doc;
use crate::args::{parse_list, DesignArgs, List};
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct PsiArgs {
    #[command(flatten)]
    pub design: DesignArgs,
    /// Frequencies (Hz), a LIST.
    #[arg(long = "freq-hz", value_name = "LIST", value_parser = parse_list, allow_hyphen_values = true)]
    pub freq_hz: List,
    /// Use the CRONE realisation instead of the exact fractional operator.
    #[arg(long)]
    pub crone: bool,
}

#[derive(Serialize)]
pub struct PsiOutput {
    pub freq_hz: Vec<f64>,
    pub psi_deg: Vec<f64>,
    pub w_lb_hz: Vec<f64>,
    pub method: PsiMethod,
}

pub fn run(a: PsiArgs) -> Result<PsiOutput, Fail> {
    let design = a.design.load()?;
    let el = design
        .element
        .as_ref()
        .ok_or_else(|| Fail::input("the design has no reset element: ψ is undefined"))?
        .build()?;
    let w = checked_hz_list("frequency", &a.freq_hz).map_err(|e| Fail::flag("--freq-hz", e))?;
    let method = if a.crone {
        PsiMethod::Crone
    } else {
        PsiMethod::Exact
    };
    let r = psi_response(&el, &w, method)?;
    Ok(PsiOutput {
        freq_hz: a.freq_hz,
        psi_deg: r.psi.iter().map(|p| p.to_degrees()).collect(),
        w_lb_hz: rad_s_list_to_hz(&r.w_lb),
        method: r.method,
    })
}

pub const DOC: Doc = Doc {
    example: "psi --preset set1-fosre --freq-hz 1,2,5 --crone",
    keys: &[
        ("freq_hz", "the frequencies asked for (Hz)"),
        ("psi_deg", "ψ at each frequency (degrees)"),
        (
            "w_lb_hz",
            "every ω_lb (ψ = 0) found in 1e-3 … 1e5 Hz, ascending (Hz)",
        ),
        ("method", "`exact` (fractional operator) or `crone`"),
    ],
};
