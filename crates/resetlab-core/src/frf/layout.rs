//! The columns of a CSV text: which quantity each header cell names, with its label, and how
//! the columns make the variations (the rules are in the doc of [`super::parse_csv`]).

use super::{quote, FRF_VARIATIONS_MAX};
use crate::error::{data_error, DataPlace, Result};

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Quantity {
    Freq,
    MagDb,
    Mag,
    PhaseDeg,
    PhaseRad,
    Re,
    Im,
    Ignored,
    /// `phase` with no unit: refused with its own message.
    PhaseNoUnit,
}

/// The word sequences that name a quantity (lower case).
const NAMES: &[(&[&str], Quantity)] = &[
    (&["freq", "hz"], Quantity::Freq),
    (&["frequency", "hz"], Quantity::Freq),
    (&["f", "hz"], Quantity::Freq),
    (&["freq"], Quantity::Freq),
    (&["frequency"], Quantity::Freq),
    (&["f"], Quantity::Freq),
    (&["hz"], Quantity::Freq),
    (&["mag", "db"], Quantity::MagDb),
    (&["magnitude", "db"], Quantity::MagDb),
    (&["gain", "db"], Quantity::MagDb),
    (&["db"], Quantity::MagDb),
    (&["mag"], Quantity::Mag),
    (&["magnitude"], Quantity::Mag),
    (&["abs"], Quantity::Mag),
    (&["phase", "deg"], Quantity::PhaseDeg),
    (&["phase", "degrees"], Quantity::PhaseDeg),
    (&["phase", "rad"], Quantity::PhaseRad),
    (&["phase", "radians"], Quantity::PhaseRad),
    (&["phase"], Quantity::PhaseNoUnit),
    (&["re"], Quantity::Re),
    (&["real"], Quantity::Re),
    (&["im"], Quantity::Im),
    (&["imag"], Quantity::Im),
    (&["imaginary"], Quantity::Im),
    (&["coherence"], Quantity::Ignored),
    (&["coh"], Quantity::Ignored),
];

const KNOWN: &str = "freq_hz (f, freq, frequency, hz), mag_db or mag with phase_deg or phase_rad, \
                     re with im, coherence (skipped); a label may come before or after, as in mag_db_a";

/// How a variation's two columns make a complex value.
#[derive(Debug, Clone, Copy)]
pub(super) enum Pair {
    /// Magnitude (in dB when `db`) and phase (in degrees when `deg`).
    Polar {
        mag: usize,
        db: bool,
        phase: usize,
        deg: bool,
    },
    /// Real and imaginary parts.
    Rect { re: usize, im: usize },
}

/// The columns of a text: where the frequency is, the variations, what each column is called.
pub(super) struct Layout {
    pub freq: usize,
    pub pairs: Vec<(String, Pair)>,
    pub kinds: Vec<Quantity>,
    pub titles: Vec<String>,
}

/// The quantity a header cell names and its label (the words before or after the name).
fn classify(cell: &str) -> Option<(Quantity, String)> {
    let cell = cell.replace('°', " deg ");
    let words: Vec<&str> = cell
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect();
    let lower: Vec<String> = words.iter().map(|w| w.to_lowercase()).collect();
    let matches = |at: &[String], pattern: &[&str]| at.iter().zip(pattern).all(|(a, p)| a == p);
    let mut best: Option<(usize, Quantity, String)> = None;
    for &(pattern, quantity) in NAMES {
        let p = pattern.len();
        if p > lower.len() || best.as_ref().is_some_and(|b| b.0 >= p) {
            continue;
        }
        let label = if matches(&lower[..p], pattern) {
            words[p..].join("_")
        } else if matches(&lower[lower.len() - p..], pattern) {
            words[..lower.len() - p].join("_")
        } else {
            continue;
        };
        best = Some((p, quantity, label));
    }
    best.map(|(_, q, label)| (q, label))
}

/// The layout a header gives.
pub(super) fn header_layout(name: &str, line: usize, cells: &[&str]) -> Result<Layout> {
    let cell_err = |column: usize, message: String| {
        data_error(
            name,
            DataPlace::Cell {
                line,
                column: column + 1,
            },
            message,
        )
    };
    let mut freq = None;
    let mut kinds = Vec::with_capacity(cells.len());
    // Per label (lower case): the label as written and the columns of its quantities.
    let mut groups: Vec<(String, String, [Option<usize>; 4])> = Vec::new();
    for (j, &cell) in cells.iter().enumerate() {
        let Some((q, label)) = classify(cell) else {
            return Err(cell_err(
                j,
                format!("{} is not a known column: {KNOWN}", quote(cell)),
            ));
        };
        kinds.push(q);
        let slot = match q {
            Quantity::Freq => {
                if let Some(first) = freq {
                    return Err(cell_err(
                        j,
                        format!("a second frequency column (column {} is one)", first + 1),
                    ));
                }
                freq = Some(j);
                continue;
            }
            Quantity::Ignored => continue,
            Quantity::PhaseNoUnit => {
                return Err(cell_err(
                    j,
                    format!(
                        "{} does not say its unit: name it phase_deg or phase_rad",
                        quote(cell)
                    ),
                ))
            }
            Quantity::MagDb | Quantity::Mag => 0,
            Quantity::PhaseDeg | Quantity::PhaseRad => 1,
            Quantity::Re => 2,
            Quantity::Im => 3,
        };
        let key = label.to_lowercase();
        let k = match groups.iter().position(|g| g.1 == key) {
            Some(k) => k,
            None => {
                groups.push((label, key, [None; 4]));
                groups.len() - 1
            }
        };
        if let Some(other) = groups[k].2[slot] {
            return Err(cell_err(
                j,
                format!(
                    "{} repeats the quantity of column {} ({})",
                    quote(cell),
                    other + 1,
                    quote(cells[other])
                ),
            ));
        }
        groups[k].2[slot] = Some(j);
    }
    let Some(freq) = freq else {
        return Err(data_error(
            name,
            DataPlace::Line { line },
            "the header has no frequency column (freq_hz, f, freq, frequency or hz)",
        ));
    };
    if groups.is_empty() {
        return Err(data_error(
            name,
            DataPlace::Line { line },
            "the header has no FRF columns (mag_db or mag with phase_deg or phase_rad, or re with im)",
        ));
    }
    if groups.len() > FRF_VARIATIONS_MAX {
        return Err(data_error(
            name,
            DataPlace::Line { line },
            format!(
                "{} variations, at most {FRF_VARIATIONS_MAX} are read",
                groups.len()
            ),
        ));
    }
    let mut pairs = Vec::with_capacity(groups.len());
    for (label, _, slots) in groups {
        let pair = match slots {
            [Some(mag), Some(phase), None, None] => Pair::Polar {
                mag,
                db: kinds[mag] == Quantity::MagDb,
                phase,
                deg: kinds[phase] == Quantity::PhaseDeg,
            },
            [None, None, Some(re), Some(im)] => Pair::Rect { re, im },
            _ => {
                let j = slots.iter().flatten().copied().min().unwrap_or(0);
                let named = |s: &str| {
                    if label.is_empty() {
                        s.to_string()
                    } else {
                        format!("{s}_{label}")
                    }
                };
                let needs = match slots {
                    [Some(_), None, None, None] => {
                        format!(
                            "a phase column ({} or {})",
                            named("phase_deg"),
                            named("phase_rad")
                        )
                    }
                    [None, Some(_), None, None] => {
                        format!(
                            "a magnitude column ({} or {})",
                            named("mag_db"),
                            named("mag")
                        )
                    }
                    [None, None, Some(_), None] => format!("an imaginary part ({})", named("im")),
                    [None, None, None, Some(_)] => format!("a real part ({})", named("re")),
                    _ => "magnitude and phase or real and imaginary parts, not both".into(),
                };
                return Err(cell_err(j, format!("{} needs {needs}", quote(cells[j]))));
            }
        };
        pairs.push((label, pair));
    }
    let titles = cells.iter().map(|c| quote(c)).collect();
    Ok(Layout {
        freq,
        pairs,
        kinds,
        titles,
    })
}

/// The layout of a text without a header: Hz, then (dB, degrees) per variation.
pub(super) fn plain_layout(name: &str, line: usize, columns: usize) -> Result<Layout> {
    if columns < 3 || columns.is_multiple_of(2) {
        return Err(data_error(
            name,
            DataPlace::Line { line },
            format!(
                "{columns} columns; without a header a line has 1 + 2k: the frequency (Hz), then \
                 the magnitude (dB) and the phase (degrees) of each variation"
            ),
        ));
    }
    let k = (columns - 1) / 2;
    if k > FRF_VARIATIONS_MAX {
        return Err(data_error(
            name,
            DataPlace::Line { line },
            format!("{k} variations, at most {FRF_VARIATIONS_MAX} are read"),
        ));
    }
    let of = |v: usize| {
        if k > 1 {
            format!(" of variation {}", v + 1)
        } else {
            String::new()
        }
    };
    let mut titles = vec!["the frequency (Hz)".to_string()];
    let mut kinds = vec![Quantity::Freq];
    let mut pairs = Vec::with_capacity(k);
    for v in 0..k {
        titles.push(format!("the magnitude (dB){}", of(v)));
        titles.push(format!("the phase (degrees){}", of(v)));
        kinds.extend([Quantity::MagDb, Quantity::PhaseDeg]);
        let label = if k > 1 {
            format!("{}", v + 1)
        } else {
            String::new()
        };
        let pair = Pair::Polar {
            mag: 1 + 2 * v,
            db: true,
            phase: 2 + 2 * v,
            deg: true,
        };
        pairs.push((label, pair));
    }
    Ok(Layout {
        freq: 0,
        pairs,
        kinds,
        titles,
    })
}
