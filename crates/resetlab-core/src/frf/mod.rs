//! Measured frequency-response (FRF) data of a plant: one [`FrfData`] per plant variation (a
//! position of a stage, a load), read from the CSV a signal analyser or a script writes
//! ([`parse_csv`], written back by [`to_csv`]), and interpolated between its frequencies
//! ([`FrfInterp`]) so that an analysis can ask for G(jnω) at any harmonic inside the data.
//!
//! Frequencies are in Hz in the data (the unit of every analyser and file, named `freq_hz`) and in
//! rad/s everywhere else, as in the rest of the core. Nothing outside the measured band is ever
//! extrapolated: [`FrfInterp::eval`] says `None` there, and [`FrfInterp::harmonic_limit`] gives
//! the highest harmonic an analysis at ω can still predict (the others are truncated, and the
//! analysis says from which n).
//!
//! The rules a data set must follow ([`FrfData::validate`]): at least [`FRF_ROWS_MIN`] and at most
//! [`FRF_ROWS_MAX`] rows, frequencies finite, strictly increasing and inside the core's range
//! (1e-6 … 1e9 Hz), values finite. A CSV text follows them too, and every complaint names its
//! line and column ([`crate::error::DataPlace`]).

mod csv;
mod interp;
mod layout;

pub use csv::{parse_csv, to_csv, CsvFormat};
pub use interp::FrfInterp;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{data_error, DataPlace, Num, Result, FREQ_MAX_HZ, FREQ_MIN_HZ};

/// Most variations (magnitude/phase or real/imaginary column pairs) one text holds.
pub const FRF_VARIATIONS_MAX: usize = 64;
/// Fewest rows a data set has: a cubic spline with not-a-knot ends needs four, and a
/// measurement with fewer than eight points describes no plant worth an analysis.
pub const FRF_ROWS_MIN: usize = 8;
/// Most rows a data set has (the core's longest frequency list, [`crate::error::FREQ_LIST_MAX`]):
/// 10⁶ rows parse in a fraction of a second and take 24 MB.
pub const FRF_ROWS_MAX: usize = 1_000_000;

/// Measured frequency response of one plant variation: G(j2πf) = re + j·im at each frequency
/// f (Hz). Build it with [`FrfData::new`] (or [`parse_csv`]); a deserialised one (a design file
/// is untrusted) must pass [`FrfData::validate`] before use, which [`FrfInterp::new`] calls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct FrfData {
    pub name: String,
    pub freq_hz: Vec<f64>,
    pub re: Vec<f64>,
    pub im: Vec<f64>,
}

impl FrfData {
    /// Data from frequencies (Hz) and complex values, checked by [`FrfData::validate`]'s rules.
    pub fn new(name: impl Into<String>, freq_hz: Vec<f64>, values: Vec<Complex64>) -> Result<Self> {
        let (re, im) = values.iter().map(|v| (v.re, v.im)).unzip();
        let data = Self {
            name: name.into(),
            freq_hz,
            re,
            im,
        };
        data.validate()?;
        Ok(data)
    }

    /// Checks the rules of the module doc: as many values as frequencies, [`FRF_ROWS_MIN`] …
    /// [`FRF_ROWS_MAX`] rows, every number finite (and |G| too), frequencies strictly
    /// increasing and inside 1e-6 … 1e9 Hz. An error names the first bad row (from 1).
    pub fn validate(&self) -> Result<()> {
        let n = self.freq_hz.len();
        let whole = |message: String| data_error(&self.name, DataPlace::Whole, message);
        if self.re.len() != n || self.im.len() != n {
            return Err(whole(format!(
                "{n} frequencies but {} real and {} imaginary parts",
                self.re.len(),
                self.im.len()
            )));
        }
        check_row_count(&self.name, n, DataPlace::Whole)?;
        for k in 0..n {
            let at = DataPlace::Row { row: k + 1 };
            let f = self.freq_hz[k];
            if let Some(problem) = frequency_problem(f) {
                return Err(data_error(&self.name, at, problem));
            }
            if k > 0 && f <= self.freq_hz[k - 1] {
                return Err(data_error(
                    &self.name,
                    at,
                    not_increasing(f, self.freq_hz[k - 1], "the previous row"),
                ));
            }
            let (re, im) = (self.re[k], self.im[k]);
            if !re.is_finite() || !im.is_finite() || !re.hypot(im).is_finite() {
                return Err(data_error(
                    &self.name,
                    at,
                    format!(
                        "the value {} + {}j at {} Hz is not a finite number",
                        Num(re),
                        Num(im),
                        Num(f)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.freq_hz.len()
    }

    /// No rows (never true of validated data).
    pub fn is_empty(&self) -> bool {
        self.freq_hz.is_empty()
    }

    /// The value of row k (0-based) as a complex number; 0 past the end.
    pub fn value(&self, k: usize) -> Complex64 {
        match (self.re.get(k), self.im.get(k)) {
            (Some(&re), Some(&im)) => Complex64::new(re, im),
            _ => Complex64::new(0.0, 0.0),
        }
    }

    /// The values as complex numbers.
    pub fn values(&self) -> Vec<Complex64> {
        self.re
            .iter()
            .zip(&self.im)
            .map(|(&re, &im)| Complex64::new(re, im))
            .collect()
    }

    /// The frequencies in rad/s.
    pub fn w_rad_s(&self) -> Vec<f64> {
        crate::units::hz_list_to_rad_s(&self.freq_hz)
    }

    /// The data as CSV text that [`parse_csv`] reads back.
    pub fn to_csv(&self, format: CsvFormat) -> String {
        to_csv(&self.freq_hz, &self.values(), format)
    }
}

/// Longest piece of a cell a message quotes.
const QUOTE_MAX: usize = 32;

/// A cell as a message quotes it: at most [`QUOTE_MAX`] characters, a tab shown as a space.
fn quote(cell: &str) -> String {
    let mut q: String = cell
        .chars()
        .take(QUOTE_MAX)
        .map(|c| if c == '\t' { ' ' } else { c })
        .collect();
    if cell.chars().nth(QUOTE_MAX).is_some() {
        q.push('…');
    }
    format!("'{q}'")
}

/// Row counts outside [`FRF_ROWS_MIN`] … [`FRF_ROWS_MAX`] are an error at `at`.
fn check_row_count(name: &str, n: usize, at: DataPlace) -> Result<()> {
    if n < FRF_ROWS_MIN {
        Err(data_error(
            name,
            at,
            format!("{n} rows of data, at least {FRF_ROWS_MIN} are needed"),
        ))
    } else if n > FRF_ROWS_MAX {
        Err(too_many_rows(name, at))
    } else {
        Ok(())
    }
}

/// More than [`FRF_ROWS_MAX`] rows, at `at`.
fn too_many_rows(name: &str, at: DataPlace) -> crate::Error {
    data_error(
        name,
        at,
        format!("more than {FRF_ROWS_MAX} rows of data (thin the measurement)"),
    )
}

/// Why a frequency (Hz) is refused, if it is.
fn frequency_problem(f: f64) -> Option<String> {
    if !f.is_finite() {
        Some(format!("the frequency {} is not a finite number", Num(f)))
    } else if f <= 0.0 {
        Some(format!("the frequency {} Hz is not > 0", Num(f)))
    } else if !(FREQ_MIN_HZ..=FREQ_MAX_HZ).contains(&f) {
        Some(format!(
            "the frequency {} Hz is outside {FREQ_MIN_HZ:e} … {FREQ_MAX_HZ:e} Hz",
            Num(f)
        ))
    } else {
        None
    }
}

/// The message for a frequency that does not increase on `previous`, the frequency of `before`
/// ("the previous row", "line 11").
fn not_increasing(f: f64, previous: f64, before: &str) -> String {
    let what = if f == previous { "repeats" } else { "is below" };
    format!(
        "the frequency {} Hz {what} {} Hz of {before} (frequencies must increase strictly)",
        Num(f),
        Num(previous)
    )
}

#[cfg(test)]
mod csv_tests;
#[cfg(test)]
mod tests;
