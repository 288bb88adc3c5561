//! One error type for the core's public boundary: every message names the offending value and says
//! what would be accepted, so the UI and the CLI can show it verbatim.

use thiserror::Error;

/// Errors returned by the numerical core. Nothing in the core panics on user input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter is outside its admissible range (or not finite).
    #[error("{name} {requirement}, got {value}")]
    Parameter {
        name: &'static str,
        requirement: &'static str,
        value: f64,
    },
    /// Matrix dimensions do not fit together.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A frequency list or range is empty.
    #[error("{0} is empty")]
    Empty(&'static str),
    /// The computation is impossible for this design (singular matrix, no root, unstable loop …).
    #[error("{0}")]
    Infeasible(String),
    /// A named preset does not exist.
    #[error("unknown preset '{0}' (run `resetlab presets` for the list)")]
    UnknownPreset(String),
}

pub type Result<T> = std::result::Result<T, Error>;

/// `value` must be finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::Parameter {
            name,
            requirement: "must be a finite number > 0",
            value,
        })
    }
}

/// `value` must be finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::Parameter {
            name,
            requirement: "must be a finite number",
            value,
        })
    }
}

/// Fractional order λ ∈ (−1, 0].
pub(crate) fn lambda(value: f64) -> Result<f64> {
    if value.is_finite() && value > -1.0 && value <= 0.0 {
        Ok(value)
    } else {
        Err(Error::Parameter {
            name: "λ (lambda)",
            requirement: "must lie in (−1, 0]",
            value,
        })
    }
}

/// Reset coefficient γ ∈ [−1, 1].
pub(crate) fn gamma(value: f64) -> Result<f64> {
    if value.is_finite() && (-1.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(Error::Parameter {
            name: "γ (gamma)",
            requirement: "must lie in [−1, 1]",
            value,
        })
    }
}

/// Damping β ≥ 0 (β = 0 is a pure oscillator, still a valid base-linear system).
pub(crate) fn beta(value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::Parameter {
            name: "β (beta)",
            requirement: "must be a finite number ≥ 0",
            value,
        })
    }
}

/// Every frequency of a list must be finite and > 0, and the list non-empty.
pub(crate) fn frequencies(name: &'static str, w: &[f64]) -> Result<()> {
    if w.is_empty() {
        return Err(Error::Empty(name));
    }
    for &x in w {
        positive(name, x)?;
    }
    Ok(())
}
