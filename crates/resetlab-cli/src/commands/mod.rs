//! The subcommands, one file each: its arguments (clap), its output (a `Serialize` struct, so
//! the JSON keys of docs/cli.md are checked by the compiler), its `run`, and its documentation entry
//! (an example and the meaning of every output key, rendered into docs/cli.md).

pub mod check;
pub mod closed_loop;
pub mod crone;
pub mod design;
pub mod design_cs;
pub mod figures;
pub mod fit;
pub mod frf;
pub mod hosidf;
pub mod map;
pub mod preset;
pub mod presets;
pub mod psi;
pub mod simulate;
pub mod table;
pub mod tune;

use clap::{CommandFactory, Parser, Subcommand};
use serde::Serialize;

pub use crate::docs::Doc;
use crate::fail::Fail;

#[derive(Parser, Debug)]
#[command(
    name = "resetlab",
    version,
    about = "Reset control laboratory (FOSRE, SOSRE, CgLp): analysis as JSON"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Each subcommand's arguments are built only when it is the one invoked (`defer`): a script
/// calling `resetlab hosidf` does not pay for the definitions of the other eleven.
#[derive(Subcommand, Debug)]
#[command(defer = true)]
pub enum Command {
    /// List the presets with a description.
    Presets(presets::PresetsArgs),
    /// Print a preset's design JSON.
    Preset(preset::PresetArgs),
    /// Zeros, poles and gain of the CRONE approximation of (s/ω_l+1)^λ.
    Crone(crone::CroneArgs),
    /// HOSIDF of the element, the CgLp or the open loop.
    Hosidf(hosidf::HosidfArgs),
    /// ψ(ω) = ∠X₂/E of the base-linear element and every ω_lb in 1e-3 … 1e5 Hz.
    Psi(psi::PsiArgs),
    /// k_p, α, DF and base-linear phase margins, crossover.
    Design(design::DesignCmdArgs),
    /// Lemma 1, H_β, base-linear closed-loop stability.
    Check(check::CheckArgs),
    /// Exact hybrid time simulation of the closed loop (or of the element alone).
    Simulate(simulate::SimulateArgs),
    /// The paper's RMS/IAE table (set 1: tab:rms_iae_2, set 2: tab:rms_iae_08), reproduced.
    Table(table::TableArgs),
    /// Closed-loop frequency analysis: HOSISFs, pseudo-sensitivity, and with --simulate the exact steady state beside them.
    ClosedLoop(closed_loop::ClosedLoopArgs),
    /// The paper's tuning guideline (Sec. 5), automated: a FOSRE CgLp for ω_lb, ω_c and a margin.
    Tune(tune::TuneArgs),
    /// Regenerate every paper figure with data: SVG plus CSV into DIR.
    Figures(figures::FiguresArgs),
    /// A block's or the loop's frequency response as CSV, in the format --plant-frf reads.
    Frf(frf::FrfArgs),
    /// A rational model (vector fitting) of measured FRF data, with its error over frequency.
    Fit(fit::FitArgs),
    /// Any scalar result of the design over two of its parameters, a map (JSON or CSV).
    Map(map::MapArgs),
    /// The trigger's shaping filter C_s with its phase maximum at a frequency (the toolbox's design_Cs_maxPhase problem), as a loop block.
    DesignCs(design_cs::DesignCsArgs),
    /// Print the command reference as markdown (docs/cli.md is this output).
    #[command(hide = true)]
    HelpMarkdown,
    /// Print the catalogue of element kinds, parameters and factors as markdown (docs/catalogue.md is this output).
    #[command(hide = true)]
    CatalogueMarkdown,
}

/// Every documented command in the order of the reference.
pub const DOCS: &[(&str, Doc)] = &[
    ("presets", presets::DOC),
    ("preset", preset::DOC),
    ("crone", crone::DOC),
    ("hosidf", hosidf::DOC),
    ("psi", psi::DOC),
    ("design", design::DOC),
    ("check", check::DOC),
    ("simulate", simulate::DOC),
    ("table", table::DOC),
    ("closed-loop", closed_loop::DOC),
    ("tune", tune::DOC),
    ("figures", figures::DOC),
    ("frf", frf::DOC),
    ("fit", fit::DOC),
    ("map", map::DOC),
    ("design-cs", design_cs::DOC),
];

/// Where a command's output goes: stdout in the binary, a value in tests.
pub trait Sink {
    fn emit<T: Serialize>(&mut self, value: &T) -> Result<(), Fail>;
}

/// Run one command and hand its output to `sink`.
pub fn dispatch(command: Command, sink: &mut impl Sink) -> Result<(), Fail> {
    match command {
        Command::Presets(a) => sink.emit(&presets::run(a)?),
        Command::Preset(a) => sink.emit(&preset::run(a)?),
        Command::Crone(a) => sink.emit(&crone::run(a)?),
        Command::Hosidf(a) => sink.emit(&hosidf::run(a)?),
        Command::Psi(a) => sink.emit(&psi::run(a)?),
        Command::Design(a) => sink.emit(&design::run(a)?),
        Command::Check(a) => sink.emit(&check::run(a)?),
        Command::Simulate(a) => sink.emit(&simulate::run(a)?),
        Command::Table(a) => sink.emit(&table::run(a)?),
        Command::ClosedLoop(a) => sink.emit(&closed_loop::run(a)?),
        Command::Tune(a) => sink.emit(&tune::run(a)?),
        Command::Figures(a) => sink.emit(&figures::run(a)?),
        Command::Frf(a) => {
            print!("{}", frf::run(a)?);
            Ok(())
        }
        Command::Fit(a) => sink.emit(&fit::run(a)?),
        Command::Map(a) => {
            let csv = a.csv;
            let out = map::run(a)?;
            if csv {
                print!("{}", map::csv(&out));
                Ok(())
            } else {
                sink.emit(&out)
            }
        }
        Command::DesignCs(a) => sink.emit(&design_cs::run(a)?),
        Command::HelpMarkdown => {
            print!("{}", crate::docs::markdown(Cli::command(), DOCS));
            Ok(())
        }
        Command::CatalogueMarkdown => {
            print!("{}", resetlab_core::catalogue::markdown());
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests;
