//! The closed loop over frequency, as the views show it: the prediction's curves of one build (the
//! HOSISFs |S_n|, the pseudo-sensitivity |S_∞|, the base-linear sensitivity, the bands of
//! predicted chattering), the paper's table points of a preset, and the exact simulation's
//! steady state at a few frequencies (`points`, a background job).

mod points;
mod probe;

use resetlab_core::hosisf::HosisfResponse;
use resetlab_core::paper::{PAPER_SET1, PAPER_SET2, TABLE_FREQS_HZ};
use resetlab_core::units::{db, hz_list_to_rad_s, log_space, rad_s_list_to_hz, rad_s_to_hz};

pub use points::{SimPoint, SimPointsWork, SIMULATED_HZ};
pub use probe::{ProbeResult, ProbeWork, PERTURBATION};

/// Prediction grid (Hz): 300 points cost a few ms per edit, fewer than the plot's pixels.
pub const PREDICTION_HZ: (f64, f64, usize) = (0.1, 1000.0, 300);
/// Highest harmonic of the prediction (the CLI's default).
pub const MAX_HARMONIC: usize = 15;
/// The harmonics drawn.
pub const DRAWN: [usize; 3] = [1, 3, 5];

/// The prediction's curves (dB against Hz) of one build.
pub struct Prediction {
    pub f_hz: Vec<f64>,
    /// (n, |S_n| dB) for n in [`DRAWN`].
    pub s_db: Vec<(usize, Vec<f64>)>,
    pub pseudo_db: Vec<f64>,
    pub base_linear_db: Vec<f64>,
    /// Frequency intervals (Hz) with more than two predicted crossings per period, and the
    /// largest count in each.
    pub bands: Vec<(f64, f64, usize)>,
    pub w_c_hz: f64,
}

/// The grid of the prediction, in rad/s.
pub fn grid_rad_s() -> Vec<f64> {
    hz_list_to_rad_s(&log_space(
        PREDICTION_HZ.0,
        PREDICTION_HZ.1,
        PREDICTION_HZ.2,
    ))
}

/// The grid of the prediction of `built`, in rad/s: [`grid_rad_s`], or for a loop holding
/// measured data the part of it inside the data (the harmonics above the data are left out by
/// the core, frequency by frequency).
pub fn grid_for(built: &resetlab_core::design::BuiltDesign) -> Vec<f64> {
    let band = built.general().map(|g| (g.w_min(), g.w_max()));
    match band.filter(|(_, hi)| hi.is_finite()) {
        None => grid_rad_s(),
        Some((lo, hi)) => {
            let a = (rad_s_to_hz(lo) * (1.0 + 1e-9)).max(PREDICTION_HZ.0);
            let b = (rad_s_to_hz(hi) * (1.0 - 1e-9)).min(PREDICTION_HZ.1);
            hz_list_to_rad_s(&log_space(a, b.max(a), PREDICTION_HZ.2))
        }
    }
}

/// The curves of a computed prediction.
pub fn curves(r: &HosisfResponse, w_c: f64) -> Prediction {
    let f_hz = rad_s_list_to_hz(&r.freq);
    let to_db = |v: &[f64]| v.iter().map(|&x| db(x)).collect::<Vec<_>>();
    let s_db = DRAWN
        .iter()
        .filter_map(|&n| {
            r.harmonic(n)
                .map(|h| (n, h.values.iter().map(|g| db(g.norm())).collect()))
        })
        .collect();
    let c = &r.predicted_crossings_per_period;
    let flag: Vec<bool> = c.iter().map(|&k| k > 2).collect();
    let bands = super::reliability::runs(&f_hz, &flag, c);
    Prediction {
        s_db,
        pseudo_db: to_db(&r.pseudo_sensitivity),
        base_linear_db: to_db(&r.base_linear_sensitivity_abs),
        bands,
        w_c_hz: rad_s_to_hz(w_c),
        f_hz,
    }
}

/// The paper's table RMS·√2 (dB) of the chosen set's controller, if the preset is a table loop.
pub fn paper_points(preset_name: &str) -> Vec<[f64; 2]> {
    let Some((set, kind)) = preset_name.split_once('-') else {
        return Vec::new();
    };
    let table = match set {
        "set1" => &PAPER_SET1,
        "set2" => &PAPER_SET2,
        _ => return Vec::new(),
    };
    let controller = match kind {
        "pid" => "PID".to_string(),
        k => format!("{} CgLp", k.to_uppercase()),
    };
    table
        .iter()
        .find(|(c, _)| *c == controller)
        .map(|(_, rows)| {
            TABLE_FREQS_HZ
                .iter()
                .zip(rows)
                .map(|(&f, &(rms, _))| [f.log10(), db(rms * std::f64::consts::SQRT_2)])
                .collect()
        })
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_papers_table_row_of_the_preset() {
        // Set 1's FOSRE (tab:rms_iae_2): RMS 9.36e-6 at 0.5 Hz, 1.31e-4 at 4 Hz.
        let p = super::paper_points("set1-fosre");
        assert_eq!(p.len(), 4);
        assert!((p[0][0] - 0.5f64.log10()).abs() < 1e-12);
        assert!((p[0][1] - 20.0 * (9.36e-6 * 2f64.sqrt()).log10()).abs() < 1e-9);
        assert!((p[3][1] - 20.0 * (1.31e-4 * 2f64.sqrt()).log10()).abs() < 1e-9);
        assert!(super::paper_points("fig-fosre").is_empty());
        assert_eq!(super::paper_points("set2-pid").len(), 4);
    }
}
