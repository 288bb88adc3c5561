//! `resetlab`: the command-line face of resetlab-core (contract: shared/spec/CLI.md).
//! JSON goes to stdout as one document, messages to stderr; bad input exits with status 2 and a
//! one-line message naming the offending flag or value.

mod figures;

use std::f64::consts::PI;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use serde_json::{json, Value};

use resetlab_core::crone::Crone;
use resetlab_core::design::{Design, HosidfOf, Override};
use resetlab_core::presets::{preset, PRESETS};
use resetlab_core::psi::{psi_response, PsiMethod};
use resetlab_core::sim::{
    simulate_closed_loop, simulate_open_loop, Reference, ResetLaw, SimOptions,
};
use resetlab_core::stability::lemma1;

const HZ: f64 = 2.0 * PI;

#[derive(Parser)]
#[command(
    name = "resetlab",
    version,
    about = "Reset control laboratory (FOSRE, SOSRE, CgLp): analysis as JSON"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the presets with a description.
    Presets,
    /// Print a preset's design JSON.
    Preset { name: String },
    /// Zeros, poles and gain of the CRONE approximation of (s/ω_l+1)^λ.
    Crone {
        #[arg(long, allow_hyphen_values = true)]
        lambda: f64,
        #[arg(long = "w-l-hz", allow_hyphen_values = true)]
        w_l_hz: f64,
        #[arg(long = "w-h-hz", allow_hyphen_values = true)]
        w_h_hz: Option<f64>,
        #[arg(long = "crone-n")]
        crone_n: Option<usize>,
    },
    /// HOSIDF of the element, the CgLp or the open loop.
    Hosidf {
        #[command(flatten)]
        design: DesignArgs,
        #[arg(long = "freq-hz", value_parser = parse_list, allow_hyphen_values = true)]
        freq_hz: List,
        #[arg(long, value_parser = parse_orders, default_value = "1,3,5")]
        harmonics: Orders,
        #[arg(long, value_enum, default_value_t = Of::Element)]
        of: Of,
    },
    /// ψ(ω) = ∠X₂/E of the base-linear element and every ω_lb in 1e-3 … 1e5 Hz.
    Psi {
        #[command(flatten)]
        design: DesignArgs,
        #[arg(long = "freq-hz", value_parser = parse_list, allow_hyphen_values = true)]
        freq_hz: List,
        /// Use the CRONE realisation instead of the exact fractional operator.
        #[arg(long)]
        crone: bool,
    },
    /// k_p, α, DF and base-linear phase margins, crossover.
    Design {
        #[command(flatten)]
        design: DesignArgs,
    },
    /// Lemma 1, H_β, base-linear closed-loop stability.
    Check {
        #[command(flatten)]
        design: DesignArgs,
    },
    /// Exact hybrid time simulation of the closed loop (or of the element alone).
    Simulate(SimulateArgs),
    /// Regenerate every paper figure with data: SVG plus CSV into DIR.
    Figures {
        #[arg(long)]
        out: String,
        /// Law for the closed-loop time responses (exact | dwell:S | sampled:HZ | two-reset).
        #[arg(long = "reset-law", default_value = "two-reset")]
        reset_law: String,
    },
    /// The paper's tuning guideline (Sec. 5), automated: a FOSRE CgLp for ω_lb, ω_c and a margin.
    Tune {
        /// Base design whose controller and plant are kept (default set1-fosre).
        #[arg(long, default_value = "set1-fosre")]
        preset: String,
        /// Target ω_lb (Hz); or use --l3-peak.
        #[arg(
            long = "w-lb-hz",
            allow_hyphen_values = true,
            required_unless_present = "l3_peak"
        )]
        w_lb_hz: Option<f64>,
        /// Put ω_lb on the peak of the base design's open-loop 3rd harmonic (the paper's set 2).
        #[arg(long = "l3-peak", conflicts_with = "w_lb_hz")]
        l3_peak: bool,
        #[arg(long = "w-c-hz", default_value_t = 150.0, allow_hyphen_values = true)]
        w_c_hz: f64,
        #[arg(long = "pm-deg", default_value_t = 45.0, allow_hyphen_values = true)]
        pm_deg: f64,
    },
    /// The paper's RMS/IAE table (set 1: tab:rms_iae_2, set 2: tab:rms_iae_08), reproduced.
    Table {
        #[arg(long, value_enum)]
        set: TableSet,
        /// exact | dwell:SECONDS | sampled:HZ | two-reset
        #[arg(long = "reset-law", default_value = "two-reset")]
        reset_law: String,
    },
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    design: DesignArgs,
    #[arg(long, value_enum)]
    input: Input,
    /// Reference frequency (Hz), for --input sine.
    #[arg(long = "freq-hz", allow_hyphen_values = true)]
    freq_hz: Option<f64>,
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    amplitude: f64,
    /// Simulated time (s); default 10 periods of a sine, 0.2 s for a step.
    #[arg(long = "t-end", allow_hyphen_values = true)]
    t_end: Option<f64>,
    /// Simulate the element alone driven by r (e = r, u = element output).
    #[arg(long = "open-loop")]
    open_loop: bool,
    /// exact | dwell:SECONDS | sampled:HZ | two-reset
    #[arg(long = "reset-law", default_value = "exact")]
    reset_law: String,
    /// Number of uniform output samples.
    #[arg(long, default_value_t = 4000)]
    samples: usize,
}

#[derive(Clone, Copy, ValueEnum)]
enum TableSet {
    #[value(name = "1")]
    One,
    #[value(name = "2")]
    Two,
}

#[derive(Clone, Copy, ValueEnum)]
enum Input {
    Sine,
    Step,
}

#[derive(Clone, Copy, ValueEnum)]
enum Of {
    Element,
    Cglp,
    OpenLoop,
}

#[derive(Args)]
struct DesignArgs {
    /// A named preset (see `resetlab presets`).
    #[arg(long, conflicts_with = "design")]
    preset: Option<String>,
    /// A design JSON file (the schema of `resetlab preset NAME`).
    #[arg(long)]
    design: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    lambda: Option<f64>,
    #[arg(long = "w-l-hz", allow_hyphen_values = true)]
    w_l_hz: Option<f64>,
    #[arg(long = "w-h-hz", allow_hyphen_values = true)]
    w_h_hz: Option<f64>,
    #[arg(long = "crone-n")]
    crone_n: Option<usize>,
    #[arg(long = "w-ra-hz", allow_hyphen_values = true)]
    w_ra_hz: Option<f64>,
    #[arg(long)]
    beta: Option<f64>,
    #[arg(long, allow_hyphen_values = true)]
    gamma: Option<f64>,
    #[arg(long)]
    alpha: Option<f64>,
    #[arg(long, allow_hyphen_values = true)]
    kp: Option<f64>,
}

type List = Vec<f64>;
type Orders = Vec<usize>;

/// The comma-separated items of a LIST argument (CLI.md), never empty.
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

fn parse_list(s: &str) -> Result<List, String> {
    list_items(s)?
        .iter()
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| format!("'{t}' is not a number"))
        })
        .collect()
}

fn parse_orders(s: &str) -> Result<Orders, String> {
    list_items(s)?
        .iter()
        .map(|t| match t.parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n),
            _ => Err(format!("'{t}' is not a harmonic order (an integer ≥ 1)")),
        })
        .collect()
}

/// A failure to report: the one-line message.
struct Fail(String);

impl<E: std::fmt::Display> From<E> for Fail {
    fn from(e: E) -> Self {
        Fail(e.to_string())
    }
}

impl DesignArgs {
    fn load(&self) -> Result<Design, Fail> {
        let mut d = match (&self.preset, &self.design) {
            (Some(p), _) => preset(p)?,
            (None, Some(path)) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|e| Fail(format!("--design {path}: {e}")))?;
                serde_json::from_str(&text).map_err(|e| Fail(format!("--design {path}: {e}")))?
            }
            (None, None) => return Err(Fail("give --preset NAME or --design FILE.json".into())),
        };
        let overrides = [
            (self.lambda.map(Override::Lambda), "--lambda"),
            (self.w_l_hz.map(Override::WlHz), "--w-l-hz"),
            (self.w_h_hz.map(Override::WhHz), "--w-h-hz"),
            (self.crone_n.map(Override::CroneN), "--crone-n"),
            (self.w_ra_hz.map(Override::WraHz), "--w-ra-hz"),
            (self.beta.map(Override::Beta), "--beta"),
            (self.gamma.map(Override::Gamma), "--gamma"),
            (self.alpha.map(Override::Alpha), "--alpha"),
            (self.kp.map(Override::Kp), "--kp"),
        ];
        for (o, flag) in overrides {
            if let Some(o) = o {
                d.apply(o).map_err(|e| Fail(format!("{flag}: {e}")))?;
            }
        }
        Ok(d)
    }
}

fn hz_to_rad(list: &[f64]) -> Result<Vec<f64>, Fail> {
    for &f in list {
        if !(f.is_finite() && f > 0.0) {
            return Err(Fail(format!(
                "--freq-hz: every frequency must be a finite number > 0 Hz, got {f}"
            )));
        }
    }
    Ok(list.iter().map(|f| HZ * f).collect())
}

fn run(cmd: Command) -> Result<Value, Fail> {
    match cmd {
        Command::Presets => Ok(Value::Array(
            PRESETS
                .iter()
                .map(|(n, d)| json!({"name": n, "description": d}))
                .collect(),
        )),
        Command::Preset { name } => Ok(serde_json::to_value(preset(&name)?)?),
        Command::Crone {
            lambda,
            w_l_hz,
            w_h_hz,
            crone_n,
        } => {
            let c = Crone::new(lambda, HZ * w_l_hz, w_h_hz.map(|f| HZ * f), crone_n)?;
            let hz = |v: Vec<f64>| v.into_iter().map(|w| w / HZ).collect::<Vec<_>>();
            Ok(json!({
                "zeros_hz": hz(c.zeros()),
                "poles_hz": hz(c.poles()),
                "gain": c.gain(),
                "w_h_hz": c.w_h / HZ,
                "crone_n": c.n,
            }))
        }
        Command::Hosidf {
            design,
            freq_hz,
            harmonics,
            of,
        } => {
            let built = design.load()?.build()?;
            let w = hz_to_rad(&freq_hz)?;
            let of = match of {
                Of::Element => HosidfOf::Element,
                Of::Cglp => HosidfOf::Cglp,
                Of::OpenLoop => HosidfOf::OpenLoop,
            };
            let r = built.hosidf(of, &w, &harmonics)?;
            let hs: Vec<Value> = r
                .harmonics
                .iter()
                .map(|h| {
                    json!({
                        "n": h.n,
                        "re": h.values.iter().map(|z| z.re).collect::<Vec<_>>(),
                        "im": h.values.iter().map(|z| z.im).collect::<Vec<_>>(),
                    })
                })
                .collect();
            Ok(json!({"freq_hz": freq_hz, "harmonics": hs}))
        }
        Command::Psi {
            design,
            freq_hz,
            crone,
        } => {
            let d = design.load()?;
            let el = d
                .element
                .as_ref()
                .ok_or_else(|| Fail("the design has no reset element: ψ is undefined".into()))?
                .build()?;
            let method = if crone {
                PsiMethod::Crone
            } else {
                PsiMethod::Exact
            };
            let r = psi_response(&el, &hz_to_rad(&freq_hz)?, method)?;
            Ok(json!({
                "freq_hz": freq_hz,
                "psi_deg": r.psi.iter().map(|p| p.to_degrees()).collect::<Vec<_>>(),
                "w_lb_hz": r.w_lb.iter().map(|w| w / HZ).collect::<Vec<_>>(),
                "method": r.method,
            }))
        }
        Command::Design { design } => {
            let built = design.load()?.build()?;
            let m = built.margins()?;
            Ok(json!({
                "kp": m.kp,
                "alpha": m.alpha,
                "phase_margin_deg": m.phase_margin_deg,
                "base_linear_phase_margin_deg": m.base_linear_phase_margin_deg,
                "crossover_hz": m.crossover_hz,
                "kp_from_rule": built.kp_from_rule,
            }))
        }
        Command::Check { design } => {
            let built = design.load()?.build()?;
            let lemma = match &built.element {
                Some(el) => {
                    let r = lemma1(el)?;
                    json!({"holds": r.holds, "max_spectral_radius": r.max_spectral_radius,
                           "argmax_delta_s": r.argmax_delta_s,
                           "limit_delta_to_zero": r.limit_delta_to_zero,
                           "delta_range_s": [r.delta_range_s.0, r.delta_range_s.1]})
                }
                None => json!({"holds": true, "max_spectral_radius": 0.0,
                               "note": "no reset element"}),
            };
            let base_linear_stable = built.base_linear_closed_loop()?.is_hurwitz()?;
            let hb = built.h_beta()?;
            Ok(json!({
                "lemma1": lemma,
                "h_beta": {
                    "holds": hb.holds,
                    "beta_interval": hb.beta_interval.map(|(a, b)| vec![a, b]),
                    "certificate_freq_hz": hb.certificate_freq.map(|w| w / HZ),
                    "note": hb.note,
                },
                "base_linear_stable": base_linear_stable,
            }))
        }
        Command::Table { set, reset_law } => {
            let law = ResetLaw::parse(&reset_law).map_err(|e| Fail(format!("--reset-law: {e}")))?;
            let set = match set {
                TableSet::One => 1,
                TableSet::Two => 2,
            };
            let rows = resetlab_core::paper::reproduce_table(set, law)?;
            let rows: Vec<Value> = rows
                .iter()
                .map(|r| {
                    let mut v = serde_json::to_value(r).unwrap_or(Value::Null);
                    v["rms_deviation"] = json!(r.rms / r.paper_rms - 1.0);
                    v["iae_deviation"] = json!(r.iae / r.paper_iae - 1.0);
                    v
                })
                .collect();
            Ok(json!({"set": set, "reset_law": reset_law, "rows": rows,
                      "note": "IAE over the windows 2, 2, 1.5, 0.5 s (0.5, 0.8, 2, 4 Hz) fitted to the paper's PID row; the paper's PID RMS is about 1.15x below the exact linear value (MATH.md)"}))
        }
        Command::Simulate(args) => simulate(args),
        Command::Tune {
            preset: name,
            w_lb_hz,
            l3_peak,
            w_c_hz,
            pm_deg,
        } => {
            let base = preset(&name)?;
            let w_lb_hz = match (w_lb_hz, l3_peak) {
                (Some(f), _) => f,
                (None, _) => resetlab_core::tune::third_harmonic_peak_hz(&base)
                    .map_err(|e| Fail(format!("--l3-peak: {e}")))?,
            };
            let req = resetlab_core::tune::TuneRequest {
                w_lb_hz,
                w_c_hz,
                pm_deg,
            };
            let (design, report) = resetlab_core::tune::tune(base, req)?;
            Ok(json!({"design": design, "report": report}))
        }
        Command::Figures { out, reset_law } => {
            let law = ResetLaw::parse(&reset_law).map_err(|e| Fail(format!("--reset-law: {e}")))?;
            let dir = std::path::Path::new(&out);
            std::fs::create_dir_all(dir).map_err(|e| Fail(format!("--out {out}: {e}")))?;
            let figs = figures::all_figures(law).map_err(Fail)?;
            let mut files = Vec::new();
            for f in &figs {
                f.write(dir).map_err(Fail)?;
                files.push(format!("{}.svg", f.file));
            }
            Ok(json!({"out": out, "figures": files}))
        }
    }
}

fn simulate(args: SimulateArgs) -> Result<Value, Fail> {
    let SimulateArgs {
        design,
        input,
        freq_hz,
        amplitude,
        t_end,
        open_loop,
        reset_law,
        samples,
    } = args;
    let reset_law = reset_law.as_str();
    let law = ResetLaw::parse(reset_law).map_err(|e| Fail(format!("--reset-law: {e}")))?;
    if !amplitude.is_finite() {
        return Err(Fail(format!(
            "--amplitude must be a finite number, got {amplitude}"
        )));
    }
    if !(2..=1_000_000).contains(&samples) {
        return Err(Fail(format!(
            "--samples must be in 2 … 1000000, got {samples}"
        )));
    }
    let (reference, default_t) = match input {
        Input::Sine => {
            let f = freq_hz.ok_or_else(|| Fail("--input sine needs --freq-hz F".into()))?;
            if !(f.is_finite() && f > 0.0) {
                return Err(Fail(format!(
                    "--freq-hz must be a finite number > 0 Hz, got {f}"
                )));
            }
            (Reference::sine(amplitude, HZ * f)?, 10.0 / f)
        }
        Input::Step => (Reference::step(amplitude)?, 0.2),
    };
    let t_end = t_end.unwrap_or(default_t);
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(Fail(format!(
            "--t-end must be a finite number > 0 s, got {t_end}"
        )));
    }
    let mut opts = SimOptions::new(reference, t_end, law);
    opts.samples = samples;
    let d = design.load()?;
    let built = d.build()?;
    let res = if open_loop {
        let el = built
            .element
            .as_ref()
            .ok_or_else(|| Fail("--open-loop needs a design with a reset element".into()))?;
        simulate_open_loop(el, &opts)?
    } else {
        simulate_closed_loop(&built, &opts)?
    };
    if let Some(msg) = &res.stopped {
        eprintln!("resetlab: {msg}");
    }
    let mut out = json!({
        "t": res.t, "r": res.r, "e": res.e, "u": res.u, "y": res.y,
        "x_reset": res.x_reset,
        "resets_s": res.resets_s,
        "reset_law": res.law,
        "stopped": res.stopped,
        "two_reset_valid": res.two_reset_valid,
    });
    if let Some(ss) = &res.steady_state {
        out["steady_state"] = serde_json::to_value(ss)?;
    }
    if matches!(input, Input::Step) {
        out["step"] = serde_json::to_value(res.step_metrics())?;
    }
    Ok(out)
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            let text = e.to_string();
            let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
            let mut line = lines.next().unwrap_or("invalid arguments").to_string();
            // "the following required arguments were not provided:" names them on the next line.
            if line.ends_with(':') {
                if let Some(next) = lines.next() {
                    line = format!("{line} {next}");
                }
            }
            eprintln!("resetlab: {}", line.trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    match run(cli.command) {
        Ok(v) => match serde_json::to_string(&v) {
            Ok(s) => {
                println!("{s}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("resetlab: {e}");
                ExitCode::from(1)
            }
        },
        Err(Fail(msg)) => {
            eprintln!("resetlab: {}", msg.replace('\n', " "));
            ExitCode::from(2)
        }
    }
}
