//! `resetlab frf`: a block's or the loop's frequency response as CSV in the import format of
//! `--plant-frf` (so that export → import round-trips): the plant, C_s, C_pre, C_par, C_pos,
//! the controller's first harmonic C_pre (H₁ + C_par) C_pos (R = 1 without a reset element), or
//! the open loop L₁. A version-1 design is its general loop (`Design::to_general`).

use clap::{Args, ValueEnum};
use resetlab_core::Complex64;

use resetlab_core::design::GeneralLoop;
use resetlab_core::frf::{to_csv, CsvFormat};
use resetlab_core::lti::Chain;
use resetlab_core::units::checked_hz_list;

use super::Doc;
use crate::args::{parse_list, DesignArgs, List};
use crate::fail::Fail;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum FrfOf {
    Plant,
    Cs,
    Cpre,
    Cpar,
    Cpos,
    Controller,
    OpenLoop,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    DbDeg,
    ReIm,
}

#[derive(Args, Debug, Clone)]
pub struct FrfArgs {
    #[command(flatten)]
    pub design: DesignArgs,
    /// Frequencies (Hz), a LIST, increasing.
    #[arg(long = "freq-hz", value_name = "LIST", value_parser = parse_list, allow_hyphen_values = true)]
    pub freq_hz: List,
    /// Which response.
    #[arg(long, value_enum, default_value = "plant")]
    pub of: FrfOf,
    /// Columns: freq_hz,mag_db,phase_deg or freq_hz,re,im.
    #[arg(long, value_enum, default_value = "db-deg")]
    pub format: Format,
}

/// The CSV text.
pub fn run(a: FrfArgs) -> Result<String, Fail> {
    let design = a.design.load_design()?;
    let design = if a.design.plant_frf.is_empty() {
        design
    } else {
        // The first variation: an export of one response.
        let data = crate::variations::plant_frfs(&a.design.plant_frf)?;
        let first = data
            .into_iter()
            .next()
            .ok_or_else(|| Fail::input("--plant-frf: no data"))?;
        design
            .with_plant(resetlab_core::design::Block::of(
                resetlab_core::catalogue::FactorSpec::Frf(first),
            ))
            .map_err(|e| Fail::flag("--plant-frf", e))?
    };
    let w = checked_hz_list("frequency", &a.freq_hz).map_err(|e| Fail::flag("--freq-hz", e))?;
    if w.windows(2).any(|p| p[1] <= p[0]) {
        return Err(Fail::flag(
            "--freq-hz",
            "frequencies must increase (an FRF file's rule)",
        ));
    }
    let built = design.to_general()?.build()?;
    let g: &GeneralLoop = built
        .general()
        .ok_or_else(|| Fail::input("the design has no general loop"))?;
    let at = |c: &Chain, w: f64| c.eval(Complex64::new(0.0, w));
    let mut values = Vec::with_capacity(w.len());
    for &wk in &w {
        let v = match a.of {
            FrfOf::Plant => at(&g.plant, wk),
            FrfOf::Cs => at(&g.trigger, wk),
            FrfOf::Cpre => at(&g.pre, wk),
            FrfOf::Cpar => g.par.as_ref().map_or(Complex64::ZERO, |c| at(c, wk)),
            FrfOf::Cpos => at(&g.pos, wk),
            FrfOf::Controller | FrfOf::OpenLoop => {
                let l = built.l1(wk, false)?;
                match a.of {
                    FrfOf::OpenLoop => l,
                    _ => l / at(&g.plant, wk),
                }
            }
        };
        if !(v.re.is_finite() && v.im.is_finite()) || v == Complex64::ZERO {
            return Err(Fail::input(format!(
                "the response is {v} at {} Hz (outside the data, a pole, or zero): no FRF row can say it",
                resetlab_core::units::rad_s_to_hz(wk)
            )));
        }
        values.push(v);
    }
    let format = match a.format {
        Format::DbDeg => CsvFormat::DbDeg,
        Format::ReIm => CsvFormat::ReIm,
    };
    Ok(to_csv(&a.freq_hz, &values, format))
}

pub const DOC: Doc = Doc {
    example: "frf --preset set1-sosre --freq-hz 1,10,100 --of plant",
    keys: &[
        (
            "(CSV)",
            "a header `freq_hz,mag_db,phase_deg` (or `freq_hz,re,im`), then one row per frequency: what `--plant-frf` reads",
        ),
    ],
};
