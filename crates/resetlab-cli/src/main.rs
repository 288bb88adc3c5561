//! `resetlab`: the command-line face of resetlab-core (the contract: docs/cli.md).
//! JSON goes to stdout as one document, messages to stderr; bad input exits with status 2 and a
//! one-line message naming the offending flag or value, a failure of the program itself with 1.

mod args;
mod closed_loop_figure;
mod commands;
mod docs;
mod fail;
mod figure_style;
mod map_figure;
mod output;
mod paper_figures;
mod variations;

use std::process::ExitCode;

use clap::Parser;
use serde::Serialize;

use commands::{dispatch, Cli, Sink};
use fail::Fail;

/// The binary's sink: one JSON document on stdout.
struct Stdout;

impl Sink for Stdout {
    fn emit<T: Serialize>(&mut self, value: &T) -> Result<(), Fail> {
        output::write_json(value)
    }
}

/// clap's error as one line: its first line, with the names of missing arguments that clap puts
/// on the next.
fn clap_line(e: &clap::Error) -> String {
    let text = e.to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let mut line = lines.next().unwrap_or("invalid arguments").to_string();
    if line.ends_with(':') {
        if let Some(next) = lines.next() {
            line = format!("{line} {next}");
        }
    }
    line.trim_start_matches("error: ").to_string()
}

fn main() -> ExitCode {
    // A panic is a bug, never bad input: one line and status 1, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!(
            "resetlab: internal error{at}: {}",
            Fail::Internal(msg).line()
        );
        std::process::exit(1);
    }));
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
            eprintln!("resetlab: {}", clap_line(&e));
            return ExitCode::from(2);
        }
    };
    match dispatch(cli.command, &mut Stdout) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("resetlab: {}", f.line());
            f.exit_code()
        }
    }
}
