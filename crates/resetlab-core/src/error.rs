//! One error type for the core's public boundary: every message names the offending value and says
//! what would be accepted, so the UI and the CLI can show it verbatim.

use thiserror::Error;

/// Errors returned by the numerical core. Nothing in the core panics on user input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter is outside its admissible range (or not finite).
    #[error("{name} {requirement}, got {}", Num(*.value))]
    Parameter {
        name: Param,
        requirement: &'static str,
        value: f64,
    },
    /// Matrix dimensions do not fit together.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A frequency list or range is empty.
    #[error("{0} is empty")]
    Empty(Param),
    /// The computation is impossible for this design (singular matrix, no root, unstable loop …).
    #[error("{0}")]
    Infeasible(String),
    /// A frequency outside the range the core accepts (`value` in rad/s; the message is in Hz,
    /// the unit users give).
    #[error("{name} must lie between {FREQ_MIN_HZ:e} Hz and {FREQ_MAX_HZ:e} Hz, got {} Hz", Num(.value / std::f64::consts::TAU))]
    Frequency { name: &'static str, value: f64 },
    /// A computation would exceed one of the work budgets that keep every answer within seconds.
    #[error("{what} would need {value:.3e} {unit}, more than the limit of {limit:.2e}; {hint}")]
    Budget {
        what: Work,
        value: f64,
        unit: &'static str,
        limit: f64,
        hint: &'static str,
    },
    /// A result came out NaN or infinite (an overflowing exponential, a pole at the frequency …).
    #[error("{what} is not finite{context}")]
    NotFinite { what: &'static str, context: String },
    /// A scalar solve ([`crate::solve`]) cannot start or did not converge: what the method needs,
    /// and what it was given.
    #[error("{method} {requirement}, got {got}")]
    Solve {
        method: &'static str,
        requirement: &'static str,
        got: String,
    },
    /// A named preset does not exist.
    #[error("unknown preset '{0}' (run `resetlab presets` for the list)")]
    UnknownPreset(String),
    /// Text that does not read as what was asked for ([`crate::lti::parse_tf`]): the 1-based
    /// character where it fails and what was expected there.
    #[error("at character {at}: {what}")]
    Parse { at: usize, what: String },
    /// Measured frequency-response data (a CSV text, or [`crate::frf::FrfData`] from a design
    /// file) is malformed: the data's name, where in it and what is wrong, on one line.
    #[error("FRF data '{name}'{at}: {message}")]
    Data {
        name: String,
        at: DataPlace,
        message: String,
    },
}

/// Where in measured data an [`Error::Data`] is: lines, columns and rows count from 1, as a text
/// editor and a spreadsheet count them. `Display` is the place as the message gives it (with a
/// leading comma; nothing for the whole data).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataPlace {
    /// The data as a whole (too few rows, no data at all).
    Whole,
    /// A line of the text.
    Line { line: usize },
    /// A cell: a line of the text and a column (separated fields).
    Cell { line: usize, column: usize },
    /// A character of a line of the text (a control byte, which has no column).
    Char { line: usize, character: usize },
    /// A row of data that came as numbers (from a design file, not a text).
    Row { row: usize },
}

impl std::fmt::Display for DataPlace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Self::Whole => Ok(()),
            Self::Line { line } => write!(f, ", line {line}"),
            Self::Cell { line, column } => write!(f, ", line {line}, column {column}"),
            Self::Char { line, character } => write!(f, ", line {line}, character {character}"),
            Self::Row { row } => write!(f, ", row {row}"),
        }
    }
}

/// Longest data name an [`Error::Data`] repeats (longer names are cut, with an ellipsis).
const DATA_NAME_MAX: usize = 80;

/// An [`Error::Data`]: the name is kept to one short line (control characters become '?', a long
/// name is cut), so that a file name from anywhere cannot break the message.
pub(crate) fn data_error(name: &str, at: DataPlace, message: impl Into<String>) -> Error {
    let mut clean: String = name
        .chars()
        .take(DATA_NAME_MAX)
        .map(|c| if c.is_control() { '?' } else { c })
        .collect();
    if name.chars().nth(DATA_NAME_MAX).is_some() {
        clean.push('…');
    }
    Error::Data {
        name: clean,
        at,
        message: message.into(),
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// The quantity an [`Error::Parameter`] or [`Error::Empty`] is about. The options a caller
/// carries in one place of its own (the CLI's flags) have a case, so it can name that place by
/// the case, not by the message's words; every other quantity is [`Param::Named`]. `Display` is
/// the name the message gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// A simulation's length t_end (s).
    TEnd,
    /// A simulation's number of uniform output samples.
    Samples,
    /// A simulation's reset cap.
    ResetCap,
    /// The number of harmonics of e a simulation reports with its steady state.
    Harmonics,
    /// The number of harmonics of e a simulated sweep reports.
    SimulatedHarmonics,
    /// A simulated sweep's reset cap per period.
    ResetCapPerPeriod,
    /// The closed-loop prediction's highest harmonic N.
    MaxHarmonic,
    /// One order of a list of harmonics.
    HarmonicOrder,
    /// A list of harmonic orders.
    HarmonicList,
    /// Any other quantity, by its name.
    Named(&'static str),
}

impl Param {
    /// A harmonic order or number of harmonics (the orders of a sweep, the highest one, how many
    /// are reported); the list of orders itself is [`Param::HarmonicList`].
    pub fn is_harmonic(self) -> bool {
        matches!(
            self,
            Self::Harmonics | Self::SimulatedHarmonics | Self::MaxHarmonic | Self::HarmonicOrder
        )
    }

    /// A reset cap, of a run or per period of a sweep.
    pub fn is_reset_cap(self) -> bool {
        matches!(self, Self::ResetCap | Self::ResetCapPerPeriod)
    }

    /// The name the messages give.
    pub fn name(self) -> &'static str {
        match self {
            Self::TEnd => "t_end (s)",
            Self::Samples => "output sample count",
            Self::ResetCap => "reset cap",
            Self::Harmonics => "number of harmonics of e",
            Self::SimulatedHarmonics => "number of simulated harmonics of e",
            Self::ResetCapPerPeriod => "reset cap per period",
            Self::MaxHarmonic => "highest harmonic N (--max-harmonic)",
            Self::HarmonicOrder => "harmonic order",
            Self::HarmonicList => "harmonic list",
            Self::Named(name) => name,
        }
    }
}

impl std::fmt::Display for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A quantity without a case of its own.
impl From<&'static str> for Param {
    fn from(name: &'static str) -> Self {
        Self::Named(name)
    }
}

/// What an [`Error::Budget`] limits: the work a caller sets in one place of its own (a run's
/// length, a sweep's frequency list) has a case, as [`Param`] has; `Display` is the message's
/// words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Work {
    /// One simulation (its reference periods or flow steps).
    Run,
    /// A simulation's uniform output samples.
    Output,
    /// A simulated sweep's frequencies (each a whole simulation).
    SimulatedSweep,
    /// Any other work, by its name.
    Named(&'static str),
}

impl std::fmt::Display for Work {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Run => "the run",
            Self::Output => "the output",
            Self::SimulatedSweep => "the simulated sweep",
            Self::Named(what) => what,
        })
    }
}

/// Work without a case of its own.
impl From<&'static str> for Work {
    fn from(what: &'static str) -> Self {
        Self::Named(what)
    }
}

/// A number as a user reads it in a message: plain in 1e-4 … 1e6, else in exponent form
/// (`1e-80`, not eighty zeros).
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-4..1e6).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// Lowest frequency the core accepts (Hz). Below it e^{(π/ω)A} of a realistic element (poles up to
/// 10⁵ rad/s) needs more than 10¹¹ seconds of flow and every periodic quantity loses its meaning.
pub const FREQ_MIN_HZ: f64 = 1e-6;
/// Highest frequency the core accepts (Hz).
pub const FREQ_MAX_HZ: f64 = 1e9;
/// Widest CRONE band ω_h/ω_l (12 decades; N = 13 pairs by default).
pub const CRONE_SPAN_MAX: f64 = 1e12;

/// `w` (rad/s) must be finite and within [FREQ_MIN_HZ, FREQ_MAX_HZ].
pub(crate) fn frequency(name: &'static str, w: f64) -> Result<f64> {
    let tau = std::f64::consts::TAU;
    if w.is_finite()
        && w >= FREQ_MIN_HZ * tau * (1.0 - 1e-12)
        && w <= FREQ_MAX_HZ * tau * (1.0 + 1e-12)
    {
        Ok(w)
    } else {
        Err(Error::Frequency { name, value: w })
    }
}

/// `value` must be finite and strictly positive.
pub(crate) fn positive(name: impl Into<Param>, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::Parameter {
            name: name.into(),
            requirement: "must be a finite number > 0",
            value,
        })
    }
}

/// `value` must be finite.
pub(crate) fn finite(name: impl Into<Param>, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::Parameter {
            name: name.into(),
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
            name: Param::Named("λ (lambda)"),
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
            name: Param::Named("γ (gamma)"),
            requirement: "must lie in [−1, 1]",
            value,
        })
    }
}

/// Damping 0 ≤ β ≤ 1000 (β = 0 is a pure oscillator, still a valid base-linear system; beyond
/// 1000 the element is two real poles decades apart and 2βω_rα leaves the frequency range).
pub(crate) fn beta(value: f64) -> Result<f64> {
    if value.is_finite() && (0.0..=1000.0).contains(&value) {
        Ok(value)
    } else {
        Err(Error::Parameter {
            name: Param::Named("β (beta)"),
            requirement: "must lie in [0, 1000]",
            value,
        })
    }
}

/// Every frequency of a list must be within the accepted range, and the list non-empty and of at
/// most `FREQ_LIST_MAX` points.
pub(crate) fn frequencies(name: &'static str, w: &[f64]) -> Result<()> {
    if w.is_empty() {
        return Err(Error::Empty(Param::Named(name)));
    }
    if w.len() > FREQ_LIST_MAX {
        return Err(Error::Budget {
            what: Work::Named("the frequency list"),
            value: w.len() as f64,
            unit: "points",
            limit: FREQ_LIST_MAX as f64,
            hint: "use a coarser grid",
        });
    }
    for &x in w {
        frequency(name, x)?;
    }
    Ok(())
}

/// Longest frequency list an analysis takes.
pub const FREQ_LIST_MAX: usize = 1_000_000;
