//! `resetlab closed-loop`: the closed-loop frequency analysis of docs/conventions.md over a frequency list —
//! the HOSISFs S_n of e for r = sin(ωt), the pseudo-sensitivity, the predicted crossings of the
//! reset input, σ₂, the DF and base-linear sensitivities — and, with `--simulate LAW`, the exact
//! steady state at each frequency beside them (RMS, max|e|, resets per period, harmonics of e);
//! θ_N per frequency, and with `--psi-sigma2-max X` the Ψ bound of nonlinearity shaping.
//!
//! A simulated run that stopped (chattering under the literal law, Zeno, an unstable loop) has no
//! steady state: its entries in the simulated arrays are `null` and `simulated.stopped` says why.
//! No other number is ever `null`, except θ_N where it does not apply and Ψ where it is ∞.

use clap::Args;
use serde::Serialize;

use resetlab_core::hosisf::{
    psi_bound, reliability, LureForm, SimulatedOptions, DEFAULT_MAX_RESETS_PER_PERIOD,
};
use resetlab_core::sim::{ResetLaw, MAX_HARMONICS};
use resetlab_core::units::checked_hz_list;
use resetlab_core::{Error, Work};

use super::hosidf::HarmonicOut;
use super::Doc;
use crate::args::{parse_list, parse_reset_law, DesignArgs, List};
use crate::fail::Fail;
use crate::variations::{run_varied, Varied};
use resetlab_core::design::Design;

#[derive(Args, Debug, Clone)]
pub struct ClosedLoopArgs {
    #[command(flatten)]
    pub design: DesignArgs,
    /// Frequencies (Hz), a LIST.
    #[arg(long = "freq-hz", value_name = "LIST", value_parser = parse_list, allow_hyphen_values = true)]
    pub freq_hz: List,
    /// Highest harmonic N of the prediction (odd n ≤ N; the simulated harmonics are n = 1 … min(N, 99)).
    #[arg(
        long = "max-harmonic",
        value_name = "N",
        default_value_t = 15,
        allow_hyphen_values = true
    )]
    pub max_harmonic: usize,
    /// Also simulate the exact steady state at each frequency under this reset law: exact | dwell:SECONDS | sampled:HZ | two-reset.
    #[arg(long, value_name = "LAW", value_parser = parse_reset_law)]
    pub simulate: Option<ResetLaw>,
    /// With --simulate: a run stops as chattering beyond this many resets per simulated period (on average).
    #[arg(long = "max-resets-per-period", value_name = "N", default_value_t = DEFAULT_MAX_RESETS_PER_PERIOD, allow_hyphen_values = true)]
    pub max_resets_per_period: usize,
    /// Also print Ψ(ω), the bound of nonlinearity shaping for this target σ₂,max (a ratio: 0.15 is 15 %): a complementary pair F (C_pre), F⁻¹ (C_pos) keeps the predicted σ₂ below it where |F(jω)| max_{odd 3≤n≤N} |F⁻¹(jnω)| ≤ Ψ(ω).
    #[arg(long = "psi-sigma2-max", value_name = "X", allow_hyphen_values = true)]
    pub psi_sigma2_max: Option<f64>,
}

/// One simulated harmonic over the frequency list; `null` where the run stopped.
#[derive(Serialize)]
pub struct SimulatedHarmonic {
    pub n: usize,
    pub re: Vec<Option<f64>>,
    pub im: Vec<Option<f64>>,
}

#[derive(Serialize)]
pub struct SimulatedOut {
    pub reset_law: String,
    pub rms: Vec<Option<f64>>,
    pub max_abs: Vec<Option<f64>>,
    pub resets_per_period: Vec<Option<f64>>,
    pub periodic: Vec<Option<bool>>,
    pub harmonics: Vec<SimulatedHarmonic>,
    pub stopped: Vec<Option<String>>,
    pub t_end_s: Vec<f64>,
}

#[derive(Serialize)]
pub struct ClosedLoopOutput {
    pub freq_hz: Vec<f64>,
    pub hosisf: Vec<HarmonicOut>,
    pub df_sensitivity_abs: Vec<f64>,
    pub pseudo_sensitivity: Vec<f64>,
    pub predicted_rms: Vec<f64>,
    pub predicted_crossings_per_period: Vec<usize>,
    pub sigma2_percent: Vec<f64>,
    pub base_linear_sensitivity_abs: Vec<f64>,
    /// Per frequency, the lowest harmonic left out above the last frequency of the loop's data
    /// (`null`: all in); absent when nothing was left out.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub truncated_from: Vec<Option<usize>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simulated: Option<SimulatedOut>,
    /// θ_N per frequency on [−90°, 270°); `null` where the test does not apply.
    pub theta_n_deg: Vec<Option<f64>>,
    /// With `--psi-sigma2-max`: Ψ per frequency (`null` where it is ∞: no harmonics).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub psi: Option<Vec<Option<f64>>>,
    /// σ_t per frequency (%), `null` where it is absent (see `sigma_absent`).
    pub sigma_t: Vec<Option<f64>>,
    /// σ_d per frequency (%), `null` where it is absent.
    pub sigma_d: Vec<Option<f64>>,
    /// Why σ_t or σ_d is `null` at a frequency (`null`: both are there).
    pub sigma_absent: Vec<Option<String>>,
}

/// Errors that come from the harmonic order or the reset cap are those flags'.
fn attribute(e: Error) -> Fail {
    match &e {
        Error::Parameter { name, .. } if name.is_harmonic() => Fail::flag("--max-harmonic", e),
        Error::Parameter { name, .. } if name.is_reset_cap() => {
            Fail::flag("--max-resets-per-period", e)
        }
        Error::Budget {
            what: Work::SimulatedSweep,
            ..
        } => Fail::flag("--simulate", e),
        Error::Budget { .. } => Fail::flag("--freq-hz", e),
        _ => e.into(),
    }
}

/// The worst variation of the plant at each frequency: the largest pseudo-sensitivity.
#[derive(Serialize)]
pub struct WorstPseudo {
    pub pseudo_sensitivity: Vec<f64>,
    /// The variation it comes from, per frequency.
    pub variation: Vec<String>,
}

pub fn run(a: ClosedLoopArgs) -> Result<Varied<ClosedLoopOutput, WorstPseudo>, Fail> {
    run_varied(
        &a.design,
        |d| run_one(&a, d),
        |vs| {
            let first = vs.first()?;
            let m = first.output.pseudo_sensitivity.len();
            let (mut best, mut name) = (vec![f64::NEG_INFINITY; m], vec![String::new(); m]);
            for v in vs {
                for (k, &p) in v.output.pseudo_sensitivity.iter().enumerate() {
                    if p > best[k] {
                        best[k] = p;
                        name[k].clone_from(&v.name);
                    }
                }
            }
            Some(WorstPseudo {
                pseudo_sensitivity: best,
                variation: name,
            })
        },
    )
}

fn run_one(a: &ClosedLoopArgs, design: Design) -> Result<ClosedLoopOutput, Fail> {
    let w = checked_hz_list("frequency", &a.freq_hz).map_err(|e| Fail::flag("--freq-hz", e))?;
    let built = design.build()?;
    let pred = built
        .closed_loop_hosisf(&w, a.max_harmonic)
        .map_err(attribute)?;
    let theta_n_deg = built.theta_n_deg(&w)?;
    let rel = reliability(&LureForm::from_design(&built)?, &pred);
    let sigma_absent = rel
        .iter()
        .map(|r| {
            r.sigma_t_percent
                .and(r.sigma_d_percent)
                .err()
                .map(|why| why.to_string())
        })
        .collect();
    let psi = a
        .psi_sigma2_max
        .map(|x| psi_bound(&pred, x).map_err(|e| Fail::flag("--psi-sigma2-max", e)))
        .transpose()?
        .map(|p| p.into_iter().map(|x| x.is_finite().then_some(x)).collect());
    let simulated = match a.simulate {
        None => None,
        Some(law) => {
            let mut opts = SimulatedOptions::new(law, a.max_harmonic.min(MAX_HARMONICS));
            opts.max_resets_per_period = a.max_resets_per_period;
            let sim = built.closed_loop_simulated(&w, &opts).map_err(attribute)?;
            let stopped = sim.points.iter().filter(|p| p.stopped.is_some()).count();
            if stopped > 0 {
                eprintln!(
                    "resetlab: {stopped} of {} simulated frequencies have no steady state (see simulated.stopped)",
                    sim.points.len()
                );
            }
            let of = |f: &dyn Fn(&resetlab_core::sim::SteadyState) -> f64| -> Vec<Option<f64>> {
                sim.points
                    .iter()
                    .map(|p| p.steady.as_ref().map(f))
                    .collect()
            };
            let harmonics = (1..=sim.harmonics)
                .map(|n| {
                    let e: Vec<_> = sim.points.iter().map(|p| p.harmonic(n)).collect();
                    SimulatedHarmonic {
                        n,
                        re: e.iter().map(|z| z.map(|z| z.re)).collect(),
                        im: e.iter().map(|z| z.map(|z| z.im)).collect(),
                    }
                })
                .collect();
            Some(SimulatedOut {
                reset_law: sim.law.label(),
                rms: of(&|s| s.rms),
                max_abs: of(&|s| s.max_abs),
                resets_per_period: of(&|s| s.resets_per_period),
                periodic: sim
                    .points
                    .iter()
                    .map(|p| p.steady.as_ref().map(|s| s.periodic))
                    .collect(),
                harmonics,
                stopped: sim
                    .points
                    .iter()
                    .map(|p| p.stopped.as_ref().map(ToString::to_string))
                    .collect(),
                t_end_s: sim.points.iter().map(|p| p.t_end_s).collect(),
            })
        }
    };
    Ok(ClosedLoopOutput {
        freq_hz: a.freq_hz.clone(),
        hosisf: pred
            .hosisf
            .into_iter()
            .map(|h| HarmonicOut {
                n: h.n,
                values: h.values,
            })
            .collect(),
        df_sensitivity_abs: pred.df_sensitivity_abs,
        pseudo_sensitivity: pred.pseudo_sensitivity,
        predicted_rms: pred.predicted_rms,
        predicted_crossings_per_period: pred.predicted_crossings_per_period,
        sigma2_percent: pred.sigma2_percent,
        base_linear_sensitivity_abs: pred.base_linear_sensitivity_abs,
        truncated_from: pred.truncated_from,
        simulated,
        theta_n_deg,
        psi,
        sigma_t: rel.iter().map(|r| r.sigma_t_percent.ok()).collect(),
        sigma_d: rel.iter().map(|r| r.sigma_d_percent.ok()).collect(),
        sigma_absent,
    })
}

pub const DOC: Doc = Doc {
    example: "closed-loop --preset set1-sosre --freq-hz 1,2,100 --max-harmonic 5 --simulate exact --psi-sigma2-max 0.15",
    keys: &[
        ("freq_hz", "the frequencies asked for (Hz)"),
        (
            "hosisf",
            "the predicted harmonics of e, one entry per odd order n ≤ N",
        ),
        ("hosisf[].n", "the order n"),
        (
            "hosisf[].re",
            "Re S_n at each frequency: r = sin(ωt) gives e ≈ Σ |S_n| sin(nωt + ∠S_n)",
        ),
        ("hosisf[].im", "Im S_n at each frequency"),
        (
            "df_sensitivity_abs",
            "|S_1|, the describing-function sensitivity 1/(1 + L H_1)",
        ),
        (
            "pseudo_sensitivity",
            "|S_∞| = max_t |e(t)| of the predicted e, per unit amplitude",
        ),
        (
            "predicted_rms",
            "RMS of the predicted e, √(Σ|S_n|²/2), per unit amplitude",
        ),
        (
            "predicted_crossings_per_period",
            "zero crossings of the predicted reset input per period: 2 = self-consistent; more = the prediction is not to be trusted there",
        ),
        (
            "sigma2_percent",
            "σ₂ = (√(Σ|S_n|²) − |S_1|)/|S_1| in %: how much of e is harmonics",
        ),
        (
            "base_linear_sensitivity_abs",
            "|1/(1 + L_bl)|, the loop without resets",
        ),
        (
            "simulated",
            "with --simulate only: the exact steady state at each frequency; every array is aligned with freq_hz, and an entry is null where that run stopped (see stopped)",
        ),
        (
            "simulated.reset_law",
            "the law simulated, in the CLI form (exact for a design without a reset element)",
        ),
        (
            "simulated.rms",
            "RMS of e over whole periods of the steady state (null: stopped)",
        ),
        ("simulated.max_abs", "max |e| (null: stopped)"),
        ("simulated.resets_per_period", "resets per period (null: stopped)"),
        (
            "simulated.periodic",
            "the state repeats from period to period to 1e-6 of its size (null: stopped)",
        ),
        (
            "simulated.harmonics",
            "harmonics E_n of the simulated e, n = 1 … min(N, 99), even orders included",
        ),
        ("simulated.harmonics[].n", "the order n"),
        (
            "simulated.harmonics[].re",
            "Re E_n: e ≈ Σ |E_n| sin(nωt + ∠E_n), as hosisf (null: stopped)",
        ),
        ("simulated.harmonics[].im", "Im E_n (null: stopped)"),
        (
            "simulated.stopped",
            "null, or why that frequency has no steady state (chattering beyond --max-resets-per-period, Zeno, unstable loop, no two-reset orbit)",
        ),
        (
            "simulated.t_end_s",
            "length of each run (s); the steady state is its second half",
        ),
        (
            "variations.*",
            "with several `--plant-frf` variations: `[{\"name\": …, …the keys above…}]`, one per variation",
        ),
        ("worst.*", "per frequency, the largest pseudo-sensitivity over the variations and which variation (`variation`)"),
        (
            "truncated_from",
            "per frequency, the lowest harmonic left out above the last frequency of the loop's data (null: all in); absent when none is",
        ),
        (
            "theta_n_deg",
            "θ_N = atan2(N_y, N_x) per frequency on [−90°, 270°) (`check`'s `theta_n` gives the test over a band); null where it does not apply (no reset element, more than one state, |A_ρ| > 1) or N vanishes",
        ),
        (
            "psi",
            "with --psi-sigma2-max X only: Ψ = |S_1| √((X² + 2X)/Σ_{n≥3}|S_n|²) per frequency, null where it is ∞ (no harmonics); where a complementary pair F, F⁻¹ has |F(jω)| max_{odd 3≤n≤N} |F⁻¹(jnω)| ≤ Ψ, the shaped loop's predicted σ₂ ≤ X (docs/conventions.md)",
        ),
        (
            "sigma_t",
            "σ_t per frequency (%): in the half period from the maximum to the minimum of the trigger's first harmonic q₁, the width of the smallest interval holding q₁'s zero and every zero of the predicted trigger q = Σ C_s(jnω) S_n^y sin(…), over half a period; 0: the resets happen where the first harmonic says; found by root-finding, not sampled (null: see sigma_absent)",
        ),
        (
            "sigma_d",
            "σ_d per frequency (%): with one zero per half period 100 (1 − d/q_∞), d the smallest |q| at an extremum bending back towards zero (0 without one); with extra zeros 100 (1 + d/q_∞), d the largest |q| at an extremum moving against q₁'s slope. Below 100: one clean crossing (larger = closer to an extra one); above: extra crossings, the prediction is not to be trusted there (null: see sigma_absent)",
        ),
        (
            "sigma_absent",
            "per frequency, why sigma_t or sigma_d is null (the trigger's first harmonic vanishes; extra crossings with no extremum against q₁'s slope), null where both are given",
        ),
    ],
};
