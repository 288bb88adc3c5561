//! FRF data as CSV text: what [`parse_csv`] reads and [`to_csv`] writes.

use num_complex::Complex64;

use super::layout::{header_layout, plain_layout, Layout, Pair, Quantity};
#[cfg(doc)]
use super::FRF_VARIATIONS_MAX;
use super::{
    frequency_problem, not_increasing, quote, too_many_rows, FrfData, FRF_ROWS_MAX, FRF_ROWS_MIN,
};
use crate::error::{data_error, DataPlace, Error, Num, Result};

/// Largest |magnitude| in dB a text gives (10^±300, inside f64 with room for products).
const DB_MAX: f64 = 6000.0;
/// Largest linear magnitude a text gives.
const MAG_MAX: f64 = 1e300;

/// How [`to_csv`] writes the values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CsvFormat {
    /// `freq_hz,mag_db,phase_deg`: what analysers write (the phase wrapped to (−180°, 180°]).
    DbDeg,
    /// `freq_hz,re,im`: the complex values exactly as stored.
    ReIm,
}

/// FRF data as CSV text with a header, every number in the shortest form that reads back to the
/// same f64 (`{:e}`): [`CsvFormat::ReIm`] reads back bit for bit, [`CsvFormat::DbDeg`] to the
/// rounding of the dB and degree conversions (≈ 1e-15 relative). Rows run to the shorter of the
/// two lists; a NaN or infinite number is written as such, and [`parse_csv`] refuses it.
pub fn to_csv(freq_hz: &[f64], values: &[Complex64], format: CsvFormat) -> String {
    let mut out = String::with_capacity(64 * freq_hz.len().min(values.len()) + 32);
    out.push_str(match format {
        CsvFormat::DbDeg => "freq_hz,mag_db,phase_deg\n",
        CsvFormat::ReIm => "freq_hz,re,im\n",
    });
    for (&f, v) in freq_hz.iter().zip(values) {
        let (a, b) = match format {
            CsvFormat::DbDeg => (crate::units::db(v.norm()), v.arg().to_degrees()),
            CsvFormat::ReIm => (v.re, v.im),
        };
        out.push_str(&format!("{f:e},{a:e},{b:e}\n"));
    }
    out
}

/// How cells are separated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sep {
    Char(char),
    Space,
}

impl Sep {
    fn of(line: &str) -> Self {
        if line.contains(';') {
            Self::Char(';')
        } else if line.contains(',') {
            Self::Char(',')
        } else {
            Self::Space
        }
    }

    fn cells(self, line: &str) -> Cells<'_> {
        match self {
            Self::Char(c) => Cells::Char(line.split(c)),
            Self::Space => Cells::Space(line.split_whitespace()),
        }
    }
}

/// The cells of a line, cleaned by [`clean_cell`] (no allocation per line).
enum Cells<'a> {
    Char(std::str::Split<'a, char>),
    Space(std::str::SplitWhitespace<'a>),
}

impl<'a> Iterator for Cells<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        match self {
            Self::Char(it) => it.next(),
            Self::Space(it) => it.next(),
        }
        .map(clean_cell)
    }
}

/// A cell without the spaces around it and one pair of double quotes.
fn clean_cell(cell: &str) -> &str {
    let t = cell.trim();
    t.strip_prefix('"')
        .and_then(|u| u.strip_suffix('"'))
        .map_or(t, str::trim)
}

/// FRF data from CSV text, as a signal analyser or a script exports it: one [`FrfData`] per
/// variation, named after `name`.
///
/// # What is read
///
/// - **Lines**: `\n` or `\r\n` endings; blank lines and comment lines (first non-blank character
///   `#` or `%`) are skipped anywhere; a UTF-8 byte-order mark at the start is ignored. A control
///   character (a NUL, a lone carriage return, anything below U+0020 but the tab) or U+FFFD (what
///   a lossy decoding of binary data leaves) anywhere is an error naming its line and character:
///   such a text is not a CSV export.
/// - **Separator**, from the first line that is neither blank nor a comment: `;` if it has one
///   (a decimal comma is then refused with a hint, never guessed), else `,` if it has one, else
///   runs of spaces and tabs. Spaces around a cell and one pair of double quotes are dropped.
/// - **Header** (optional): that first line is a header when none of its cells is a number. Each
///   cell names a quantity, matched case-insensitively on its words (any character other than a
///   letter or a digit separates words, so `Frequency (Hz)` is `frequency hz`, and `°` is `deg`):
///   the frequency `freq_hz` (also `f`, `freq` or `frequency`, with or without `hz`, or `hz`
///   alone), once; per variation a magnitude `mag_db` (also `magnitude_db`, `gain_db`, `db`) or `mag` (linear,
///   also `magnitude`, `abs`) with a phase `phase_deg` or `phase_rad` (a bare `phase` says no unit
///   and is refused), or `re` (`real`) with `im` (`imag`, `imaginary`); `coherence` (`coh`) is
///   read past. A **label** may stand before or after the quantity's words (`mag_db_a`,
///   `A Phase (deg)`): the columns with the same label (case-insensitive) form one variation,
///   named `<name> <label>` (just `<name>` for the one variation without a label). Variations
///   come in the order of their first column.
/// - **No header**: 1 + 2k columns, the frequency (Hz) then k variations of magnitude (dB) and
///   phase (degrees); with k > 1 they are named `<name> 1` … `<name> k`.
/// - **Values**: frequencies finite, > 0, inside 1e-6 … 1e9 Hz and strictly increasing;
///   magnitudes within ±6000 dB or, linear, in [0, 1e300]; phases and real and imaginary parts
///   finite. Every row has the first line's number of cells. Between [`FRF_ROWS_MIN`] and
///   [`FRF_ROWS_MAX`] rows, at most [`FRF_VARIATIONS_MAX`] variations.
///
/// Every error is one line naming the line (from 1) and, where one is at fault, the column
/// (from 1) and its header.
pub fn parse_csv(text: &str, name: &str) -> Result<Vec<FrfData>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, line)| (k + 1, line))
        .filter_map(|(n, line)| match control_char(line) {
            Some(character) => Some(Err((n, character, line))),
            None => {
                let t = line.trim();
                (!t.is_empty() && !t.starts_with('#') && !t.starts_with('%')).then_some(Ok((n, t)))
            }
        });
    let first = match lines.next() {
        None => return Err(data_error(name, DataPlace::Whole, "no rows of data")),
        Some(Err(bad)) => return Err(control_error(name, bad)),
        Some(Ok(first)) => first,
    };
    let sep = Sep::of(first.1);
    let header: Vec<&str> = sep.cells(first.1).collect();
    let is_header = header.iter().all(|c| c.parse::<f64>().is_err());
    let layout = if is_header {
        header_layout(name, first.0, &header)?
    } else {
        plain_layout(name, first.0, header.len())?
    };
    let mut table = Table::new(&layout);
    let mut first_data = None;
    let data_lines = (!is_header).then_some(Ok(first)).into_iter().chain(lines);
    for item in data_lines {
        let (n, line) = item.map_err(|bad| control_error(name, bad))?;
        if table.rows == FRF_ROWS_MAX {
            return Err(too_many_rows(name, DataPlace::Line { line: n }));
        }
        first_data.get_or_insert(n);
        table.row(name, &layout, sep, n, first.0, line)?;
    }
    if table.rows < FRF_ROWS_MIN {
        let lines = match (first_data, table.last_line) {
            (Some(a), b) if b > a => format!(" (lines {a} … {b})"),
            (Some(a), _) => format!(" (line {a})"),
            _ => String::new(),
        };
        return Err(data_error(
            name,
            DataPlace::Whole,
            format!(
                "{} rows of data{lines}, at least {} are needed",
                table.rows, FRF_ROWS_MIN
            ),
        ));
    }
    let Table { freq, re, im, .. } = table;
    let out: Vec<FrfData> = layout
        .pairs
        .iter()
        .zip(re.into_iter().zip(im))
        .map(|((label, _), (re, im))| FrfData {
            name: variation_name(name, label),
            freq_hz: freq.clone(),
            re,
            im,
        })
        .collect();
    for d in &out {
        d.validate()?;
    }
    Ok(out)
}

/// `<name> <label>`, or either alone when the other is empty.
fn variation_name(name: &str, label: &str) -> String {
    match (name.is_empty(), label.is_empty()) {
        (_, true) => name.to_string(),
        (true, false) => label.to_string(),
        (false, false) => format!("{name} {label}"),
    }
}

/// The 1-based position of the first control character (or U+FFFD) of a line.
fn control_char(line: &str) -> Option<usize> {
    let bad = |c: char| (c.is_control() && c != '\t') || c == '\u{fffd}';
    let pos = if line.is_ascii() {
        line.bytes().position(|b| bad(b as char))?
    } else {
        line.char_indices().find(|&(_, c)| bad(c))?.0
    };
    Some(line[..pos].chars().count() + 1)
}

fn control_error(name: &str, (line, character, text): (usize, usize, &str)) -> Error {
    let c = text.chars().nth(character - 1).unwrap_or('\0');
    let what = match c {
        '\r' => "a carriage return inside a line (old Mac line endings? use \\n or \\r\\n)".into(),
        '\u{fffd}' => "U+FFFD, the mark of undecodable bytes: this is not a text file".into(),
        c => format!(
            "the control character U+{:04X}: this is not a text file",
            c as u32
        ),
    };
    data_error(name, DataPlace::Char { line, character }, what)
}

/// The columns read so far.
struct Table {
    freq: Vec<f64>,
    re: Vec<Vec<f64>>,
    im: Vec<Vec<f64>>,
    rows: usize,
    last_line: usize,
    cells: Vec<f64>,
}

impl Table {
    fn new(layout: &Layout) -> Self {
        Self {
            freq: Vec::new(),
            re: vec![Vec::new(); layout.pairs.len()],
            im: vec![Vec::new(); layout.pairs.len()],
            rows: 0,
            last_line: 0,
            cells: vec![0.0; layout.kinds.len()],
        }
    }

    /// Reads one data line (`n`; the first line, whose cells set the count, is `first`).
    fn row(
        &mut self,
        name: &str,
        layout: &Layout,
        sep: Sep,
        n: usize,
        first: usize,
        line: &str,
    ) -> Result<()> {
        let expected = layout.kinds.len();
        let cell_err = |column: usize, message: String| {
            data_error(
                name,
                DataPlace::Cell {
                    line: n,
                    column: column + 1,
                },
                message,
            )
        };
        let mut count = 0;
        for (j, cell) in sep.cells(line).enumerate() {
            count = j + 1;
            if j >= expected {
                let total = sep.cells(line).count();
                return Err(cell_err(
                    j,
                    format!("{total} cells where line {first} has {expected}"),
                ));
            }
            if layout.kinds[j] == Quantity::Ignored {
                continue;
            }
            self.cells[j] = number(cell, sep, &layout.titles[j]).map_err(|m| cell_err(j, m))?;
        }
        if count < expected {
            return Err(cell_err(
                count,
                format!(
                    "missing ({}): {count} cells where line {first} has {expected}",
                    layout.titles[count]
                ),
            ));
        }
        let f = self.cells[layout.freq];
        if let Some(problem) = frequency_problem(f) {
            return Err(cell_err(layout.freq, problem));
        }
        if let Some(&previous) = self.freq.last() {
            if f <= previous {
                let before = format!("line {}", self.last_line);
                return Err(cell_err(layout.freq, not_increasing(f, previous, &before)));
            }
        }
        self.freq.push(f);
        for (k, (_, pair)) in layout.pairs.iter().enumerate() {
            let v = match *pair {
                Pair::Polar {
                    mag,
                    db,
                    phase,
                    deg,
                } => {
                    let m = self.cells[mag];
                    let gain = if db {
                        if m.abs() > DB_MAX {
                            return Err(cell_err(
                                mag,
                                format!("the magnitude {} dB is outside ±{DB_MAX} dB", Num(m)),
                            ));
                        }
                        crate::units::db_to_gain(m)
                    } else {
                        if !(0.0..=MAG_MAX).contains(&m) {
                            return Err(cell_err(
                                mag,
                                format!("the magnitude {} is outside [0, {MAG_MAX:e}]", Num(m)),
                            ));
                        }
                        m
                    };
                    let p = self.cells[phase];
                    Complex64::from_polar(gain, if deg { p.to_radians() } else { p })
                }
                Pair::Rect { re, im } => {
                    let v = Complex64::new(self.cells[re], self.cells[im]);
                    if !v.norm().is_finite() {
                        return Err(cell_err(re, "|re + j·im| overflows".into()));
                    }
                    v
                }
            };
            self.re[k].push(v.re);
            self.im[k].push(v.im);
        }
        self.rows += 1;
        self.last_line = n;
        Ok(())
    }
}

/// A cell as a finite number, or why not (the column's title in the message).
fn number(cell: &str, sep: Sep, title: &str) -> std::result::Result<f64, String> {
    if cell.is_empty() {
        return Err(format!("an empty cell in {title}"));
    }
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("{} in {title} is not a finite number", quote(cell))),
        Err(_) => {
            let hint = if sep == Sep::Char(';') && cell.contains(',') {
                " (a decimal comma? write 0.5, not 0,5)"
            } else if cell.contains(char::is_whitespace) {
                " (mixed separators?)"
            } else {
                ""
            };
            Err(format!("{} in {title} is not a number{hint}", quote(cell)))
        }
    }
}
