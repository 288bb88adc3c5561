//! Why a command failed, and the exit status that says so (docs/cli.md): bad input — a flag, a value,
//! a design the core refuses, a result that is not finite — exits 2; a failure of the program
//! itself (writing the output, a panic) exits 1. Either way one line goes to stderr.

use std::process::ExitCode;

/// A failed command: the one-line message and its class.
#[derive(Debug, Clone, PartialEq)]
pub enum Fail {
    /// The input cannot be used (exit 2).
    Input(String),
    /// The program failed (exit 1).
    Internal(String),
}

impl Fail {
    /// A core error attributed to the flag whose value caused it.
    pub fn flag(flag: &str, e: impl std::fmt::Display) -> Fail {
        Fail::Input(format!("{flag}: {e}"))
    }

    /// Bad input, in words.
    pub fn input(msg: impl Into<String>) -> Fail {
        Fail::Input(msg.into())
    }

    /// The exit status of this failure.
    pub fn exit_code(&self) -> ExitCode {
        match self {
            Fail::Input(_) => ExitCode::from(2),
            Fail::Internal(_) => ExitCode::from(1),
        }
    }

    /// The message on one line.
    pub fn line(&self) -> String {
        let (Fail::Input(m) | Fail::Internal(m)) = self;
        m.split_whitespace().collect::<Vec<_>>().join(" ")
    }
}

impl From<resetlab_core::Error> for Fail {
    fn from(e: resetlab_core::Error) -> Self {
        Fail::Input(e.to_string())
    }
}
