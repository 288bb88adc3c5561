//! The colours and line styles every view of resetlab uses (the app's plots, the CLI's figures),
//! as plain numbers: one colour per harmonic, one line style per design, and the colours of the
//! curves that are neither. The views convert them to their own colour types; keeping the table
//! here (the one crate both views use) is what keeps a figure and the app's plot alike.

/// A colour: red, green, blue.
pub type Rgb = [u8; 3];

/// Harmonics n = 1, 3, 5, 7 in the paper's order of colours (blue, red, yellow, purple).
pub const HARMONICS: [Rgb; 4] = [[0, 114, 189], [217, 83, 25], [237, 177, 32], [126, 47, 142]];
/// Harmonics n ≥ 9 (and even n): grey.
pub const HARMONIC_OTHER: Rgb = [140, 140, 140];

/// Colour of harmonic `n` (odd n; n ≥ 9 grey).
pub const fn harmonic(n: usize) -> Rgb {
    match n {
        1 => HARMONICS[0],
        3 => HARMONICS[1],
        5 => HARMONICS[2],
        7 => HARMONICS[3],
        _ => HARMONIC_OTHER,
    }
}

/// The base-linear curves (A_ρ = I).
pub const LINEAR: Rgb = [119, 172, 48];
/// The PID loop beside a reset design.
pub const PID: Rgb = [110, 110, 110];
/// Simulated points beside a prediction.
pub const SIM: Rgb = [200, 30, 30];
/// The paper's table values.
pub const PAPER: Rgb = [0, 150, 150];
/// ψ of the realised CRONE cascade beside the exact ψ.
pub const REALISED: Rgb = [77, 190, 238];

/// How a line is drawn, in pixels at the plot's line width: a dash of `length` followed by a gap
/// of `length`·(φ − 1) (φ the golden ratio, as egui_plot draws it), or dots every `spacing`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dash {
    Solid,
    Dashed { length: f32 },
    Dotted { spacing: f32 },
}

impl Dash {
    /// The gap after each dash of a dashed line (0 for the others).
    pub fn gap(self) -> f32 {
        match self {
            Dash::Dashed { length } => length * (std::f32::consts::GOLDEN_RATIO - 1.0),
            _ => 0.0,
        }
    }
}

/// Line style of design `k`: 0 the current one (solid), then the pinned ones (loose dashes,
/// dense dots, dense dashes; the last repeats).
pub const DESIGNS: [Dash; 4] = [
    Dash::Solid,
    Dash::Dashed { length: 10.0 },
    Dash::Dotted { spacing: 5.0 },
    Dash::Dashed { length: 5.0 },
];

/// Line style of design `k`.
pub const fn design(k: usize) -> Dash {
    DESIGNS[if k < DESIGNS.len() {
        k
    } else {
        DESIGNS.len() - 1
    }]
}

/// The sequential scale of a map's values, low to high (viridis at nine stops: dark blue to
/// yellow, ordered in lightness, readable in grey and by the colour-blind).
pub const SEQUENTIAL: [Rgb; 9] = [
    [68, 1, 84],
    [71, 45, 123],
    [59, 82, 139],
    [44, 114, 142],
    [33, 145, 140],
    [40, 174, 128],
    [94, 201, 98],
    [173, 220, 48],
    [253, 231, 37],
];
/// A map's cell without a value.
pub const NO_VALUE: Rgb = [215, 215, 215];

/// The colour of `t` ∈ [0, 1] on [`SEQUENTIAL`], linear between the stops (clamped; NaN low).
pub fn sequential(t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (SEQUENTIAL.len() - 1) as f64;
    let k = (x.floor() as usize).min(SEQUENTIAL.len() - 2);
    let f = x - k as f64;
    let (a, b) = (SEQUENTIAL[k], SEQUENTIAL[k + 1]);
    let mix = |i: usize| (a[i] as f64 + (b[i] as f64 - a[i] as f64) * f).round() as u8;
    [mix(0), mix(1), mix(2)]
}
