//! `resetlab crone`: the CRONE approximation of (s/ω_l + 1)^λ, its corners in Hz.

use clap::Args;
use serde::Serialize;

use resetlab_core::crone::Crone;
use resetlab_core::units::{hz_to_rad_s, rad_s_list_to_hz, rad_s_to_hz};

use super::Doc;
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct CroneArgs {
    /// Fractional order λ ∈ (−1, 0].
    #[arg(long, allow_hyphen_values = true)]
    pub lambda: f64,
    /// ω_l (Hz).
    #[arg(long = "w-l-hz", value_name = "HZ", allow_hyphen_values = true)]
    pub w_l_hz: f64,
    /// Upper corner ω_h (Hz); default 10⁴ ω_l.
    #[arg(long = "w-h-hz", value_name = "HZ", allow_hyphen_values = true)]
    pub w_h_hz: Option<f64>,
    /// Number of zero/pole pairs; default ⌈log₁₀(ω_h/ω_l)⌉ + 1.
    #[arg(long = "crone-n", value_name = "N")]
    pub crone_n: Option<usize>,
}

#[derive(Serialize)]
pub struct CroneOutput {
    pub zeros_hz: Vec<f64>,
    pub poles_hz: Vec<f64>,
    pub gain: f64,
    pub w_h_hz: f64,
    pub crone_n: usize,
}

pub fn run(a: CroneArgs) -> Result<CroneOutput, Fail> {
    let c = Crone::new(
        a.lambda,
        hz_to_rad_s(a.w_l_hz),
        a.w_h_hz.map(hz_to_rad_s),
        a.crone_n,
    )?;
    Ok(CroneOutput {
        zeros_hz: rad_s_list_to_hz(&c.zeros()),
        poles_hz: rad_s_list_to_hz(&c.poles()),
        gain: c.gain(),
        w_h_hz: rad_s_to_hz(c.w_h),
        crone_n: c.n,
    })
}

pub const DOC: Doc = Doc {
    example: "crone --lambda -0.4 --w-l-hz 2.5",
    keys: &[
        ("zeros_hz", "the zeros (Hz), ascending"),
        ("poles_hz", "the poles (Hz), ascending"),
        ("gain", "the static gain C"),
        ("w_h_hz", "the upper corner used (Hz)"),
        ("crone_n", "the number of zero/pole pairs used"),
    ],
};
