//! Arguments shared by several commands: the design (a preset or a file, then overrides in
//! order), LIST values and the reset law. Parsing here is syntax only; every range check is the
//! core's, and its message is prefixed with the flag that carried the value.

use clap::Args;

use resetlab_core::catalogue::flag;
use resetlab_core::design::{Design, Override};
use resetlab_core::presets::preset;
use resetlab_core::sim::ResetLaw;

use crate::fail::Fail;

// Choosing a design (docs/cli.md): `--preset NAME` or `--design FILE.json`, then overrides.
// A plain comment, not a doc comment: the subcommands' arguments are built deferred, after their
// own about text, which clap would replace with this struct's doc.
#[derive(Args, Debug, Clone)]
pub struct DesignArgs {
    /// A named preset (see `resetlab presets`).
    #[arg(long, value_name = "NAME", conflicts_with = "design")]
    pub preset: Option<String>,
    /// A design JSON file (the schema of `resetlab preset NAME`).
    #[arg(long, value_name = "FILE")]
    pub design: Option<String>,
    /// Fractional order λ ∈ (−1, 0].
    #[arg(long, allow_hyphen_values = true)]
    pub lambda: Option<f64>,
    /// ω_l (Hz).
    #[arg(long = "w-l-hz", value_name = "HZ", allow_hyphen_values = true)]
    pub w_l_hz: Option<f64>,
    /// CRONE upper corner ω_h (Hz).
    #[arg(long = "w-h-hz", value_name = "HZ", allow_hyphen_values = true)]
    pub w_h_hz: Option<f64>,
    /// Number of CRONE zero/pole pairs.
    #[arg(long = "crone-n", value_name = "N")]
    pub crone_n: Option<usize>,
    /// ω_rα (Hz).
    #[arg(long = "w-ra-hz", value_name = "HZ", allow_hyphen_values = true)]
    pub w_ra_hz: Option<f64>,
    /// β.
    #[arg(long, allow_hyphen_values = true)]
    pub beta: Option<f64>,
    /// γ ∈ [−1, 1].
    #[arg(long, allow_hyphen_values = true)]
    pub gamma: Option<f64>,
    /// α (ω_r = α ω_rα); without it, the α rule.
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: Option<f64>,
    /// k_p; without it, the crossover rule |L₁(jω_c)| = 1.
    #[arg(long, allow_hyphen_values = true)]
    pub kp: Option<f64>,
    /// The plant as measured FRF data (CSV: freq_hz with mag_db|mag and phase_deg|phase_rad, or re and im; no header: Hz, dB, degrees); repeatable, each file or FRF column group one variation of the plant (frequency-domain commands).
    #[arg(long = "plant-frf", value_name = "FILE")]
    pub plant_frf: Vec<String>,
}

impl DesignArgs {
    /// The design with the overrides applied in the order of docs/cli.md; `--plant-frf` is
    /// refused here (the commands that take it go through `variations::run_varied`).
    pub fn load(&self) -> Result<Design, Fail> {
        if !self.plant_frf.is_empty() {
            return Err(Fail::flag(
                "--plant-frf",
                "this command needs a model of the plant, not measured data: fit one (resetlab fit) and pass it with --design",
            ));
        }
        self.load_design()
    }

    /// [`load`](Self::load) whatever `--plant-frf` says.
    pub fn load_design(&self) -> Result<Design, Fail> {
        let mut d = match (&self.preset, &self.design) {
            (Some(p), _) => preset(p).map_err(|e| Fail::flag("--preset", e))?,
            (None, Some(path)) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|e| Fail::flag(&format!("--design {path}"), e))?;
                serde_json::from_str(&text)
                    .map_err(|e| Fail::flag(&format!("--design {path}"), e))?
            }
            (None, None) => return Err(Fail::input("give --preset NAME or --design FILE.json")),
        };
        // In the order of docs/cli.md; each flag is its catalogue parameter's.
        let overrides = [
            self.lambda.map(Override::Lambda),
            self.w_l_hz.map(Override::WlHz),
            self.w_h_hz.map(Override::WhHz),
            self.crone_n.map(Override::CroneN),
            self.w_ra_hz.map(Override::WraHz),
            self.beta.map(Override::Beta),
            self.gamma.map(Override::Gamma),
            self.alpha.map(Override::Alpha),
            self.kp.map(Override::Kp),
        ];
        for o in overrides.into_iter().flatten() {
            d.apply(o).map_err(|e| Fail::flag(&flag(o.param()), e))?;
        }
        Ok(d)
    }
}

/// The comma-separated items of a LIST argument (docs/cli.md), never empty.
fn list_items(s: &str) -> Result<Vec<&str>, String> {
    let items: Vec<&str> = s
        .split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .collect();
    if items.is_empty() {
        return Err("the list is empty".into());
    }
    Ok(items)
}

/// A LIST of numbers. (An alias, so clap takes the whole LIST as one required value.)
pub type List = Vec<f64>;
/// A LIST of harmonic orders.
pub type Orders = Vec<usize>;

/// A LIST of numbers.
pub fn parse_list(s: &str) -> Result<List, String> {
    list_items(s)?
        .iter()
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| format!("'{t}' is not a number"))
        })
        .collect()
}

/// A LIST of harmonic orders (whole numbers; which orders are allowed is the core's rule).
pub fn parse_orders(s: &str) -> Result<Orders, String> {
    list_items(s)?
        .iter()
        .map(|t| {
            t.parse::<usize>()
                .map_err(|_| format!("'{t}' is not a harmonic order (a whole number)"))
        })
        .collect()
}

/// A reset law in the CLI form: the core's parser (`exact`, `dwell:SECONDS`, `sampled:HZ`,
/// `two-reset`).
pub fn parse_reset_law(s: &str) -> Result<ResetLaw, String> {
    ResetLaw::parse(s).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_and_laws() {
        assert_eq!(parse_list(" 0.1, 1 ,10,").unwrap(), [0.1, 1.0, 10.0]);
        assert!(parse_list(",").is_err());
        assert!(parse_list("1,abc").unwrap_err().contains("'abc'"));
        assert_eq!(parse_orders("1,3").unwrap(), [1, 3]);
        assert!(parse_orders("1.5").is_err());
        assert_eq!(
            parse_reset_law("dwell:0.002").unwrap(),
            ResetLaw::Dwell { tau_s: 0.002 }
        );
        assert!(parse_reset_law("dwell:-2").is_err());
        assert!(parse_reset_law("sometimes").is_err());
    }
}
