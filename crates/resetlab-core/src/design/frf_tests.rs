//! A measured plant against its model: the paper's stage written as an FRF (dB, degrees, the
//! import format) and read back gives the loop's harmonics, margins, pseudo-sensitivity and σ₂
//! within the interpolation's own error (log grid), and to rounding where every nω is a data
//! point (the toolbox's linear grid).

use num_complex::Complex64;

use super::{Block, BuiltDesign, HosidfOf};
use crate::catalogue::FactorSpec;
use crate::frf::{parse_csv, to_csv, CsvFormat, FrfInterp};
use crate::lti::StateSpace;
use crate::presets::preset;
use crate::units::hz_to_rad_s;

fn stage() -> StateSpace {
    StateSpace::from_num_den(&[3.038e4], &[1.0, 0.7413, 243.3]).unwrap()
}

/// The preset with its plant replaced by the stage sampled at `freq_hz`, through the CSV text.
fn measured(name: &str, freq_hz: &[f64]) -> (BuiltDesign, FrfInterp) {
    let g = stage();
    let values: Vec<Complex64> = freq_hz
        .iter()
        .map(|&f| g.freq_response(hz_to_rad_s(f)))
        .collect();
    let text = to_csv(freq_hz, &values, CsvFormat::DbDeg);
    let data = parse_csv(&text, "stage").unwrap().remove(0);
    let interp = FrfInterp::new(&data).unwrap();
    let d = preset(name)
        .unwrap()
        .with_plant(Block::of(FactorSpec::Frf(data)))
        .unwrap();
    (d.build().unwrap(), interp)
}

fn rel(a: Complex64, b: Complex64) -> f64 {
    if a == b {
        // Both exactly 0 too (a SOSRE's harmonics at its ω_lb).
        return 0.0;
    }
    (a - b).norm() / b.norm()
}

#[test]
fn a_log_spaced_measured_plant_is_the_model_within_the_interpolation_error() {
    let n = 2000;
    let f: Vec<f64> = (0..n)
        .map(|k| 0.01 * 1e7f64.powf(k as f64 / (n - 1) as f64))
        .collect();
    let (frf, interp) = measured("set1-sosre", &f);
    let model = preset("set1-sosre").unwrap().build().unwrap();
    let freqs: Vec<f64> = [0.5, 2.0, 2.48, 9.0, 150.0].map(hz_to_rad_s).to_vec();
    let ns = [1, 3, 5, 7, 9, 11, 13, 15];
    // The interpolation's own error at every nω the analyses use.
    let g = stage();
    let eps = freqs
        .iter()
        .flat_map(|&w| ns.iter().map(move |&n| n as f64 * w))
        .map(|w| rel(interp.eval(w).unwrap(), g.freq_response(w)))
        .fold(0.0, f64::max);
    assert!(eps < 3.5e-4 && eps > 1e-9, "{eps:e}");
    let (a, b) = (
        model.hosidf(HosidfOf::OpenLoop, &freqs, &ns).unwrap(),
        frf.hosidf(HosidfOf::OpenLoop, &freqs, &ns).unwrap(),
    );
    for (x, y) in a.harmonics.iter().zip(&b.harmonics) {
        for (p, q) in x.values.iter().zip(&y.values) {
            assert!(
                rel(*q, *p) <= eps * 1.0001 + 1e-12,
                "L_{}: {:e} {p} {q}",
                x.n,
                rel(*q, *p)
            );
        }
    }
    let (ma, mb) = (model.margins().unwrap(), frf.margins().unwrap());
    assert!((ma.kp / mb.kp - 1.0).abs() < eps, "k_p");
    assert!((ma.phase_margin_deg - mb.phase_margin_deg).abs() < eps.to_degrees());
    let (ca, cb) = (
        model.closed_loop_hosisf(&freqs, 15).unwrap(),
        frf.closed_loop_hosisf(&freqs, 15).unwrap(),
    );
    for k in 0..freqs.len() {
        let ps = |r: &crate::hosisf::HosisfResponse| r.pseudo_sensitivity[k];
        // 1/(1 + L): a relative error ε of L moves S by at most |T| ε (|T| < 2 here).
        assert!((ps(&cb) / ps(&ca) - 1.0).abs() < 4.0 * eps, "S_∞ at {k}");
        assert!((cb.sigma2_percent[k] - ca.sigma2_percent[k]).abs() < 4.0 * eps * 100.0);
        assert_eq!(
            ca.predicted_crossings_per_period[k],
            cb.predicted_crossings_per_period[k]
        );
    }
    // Nothing is extrapolated: a harmonic above 100 kHz is left out and said to be.
    let high = frf.closed_loop_hosisf(&[hz_to_rad_s(19e3)], 15).unwrap();
    assert_eq!(high.truncated_from, vec![Some(7)]);
    assert!(frf
        .hosidf(HosidfOf::OpenLoop, &[hz_to_rad_s(19e3)], &[1, 7])
        .unwrap_err()
        .to_string()
        .contains("harmonic 7"));
    assert!(frf.closed_loop_hosisf(&[hz_to_rad_s(0.001)], 5).is_err());
}

#[test]
fn on_the_toolboxs_linear_grid_every_harmonic_is_a_data_point() {
    let f: Vec<f64> = (1..=20_000).map(|k| 0.1 * k as f64).collect();
    let (frf, _) = measured("set1-fosre", &f);
    let model = preset("set1-fosre").unwrap().build().unwrap();
    let freqs: Vec<f64> = [0.5, 2.0, 10.0, 100.0].map(hz_to_rad_s).to_vec();
    let ns: Vec<usize> = (1..=15).step_by(2).collect();
    let (a, b) = (
        model.hosidf(HosidfOf::OpenLoop, &freqs, &ns).unwrap(),
        frf.hosidf(HosidfOf::OpenLoop, &freqs, &ns).unwrap(),
    );
    for (x, y) in a.harmonics.iter().zip(&b.harmonics) {
        for (p, q) in x.values.iter().zip(&y.values) {
            assert!(rel(*q, *p) < 1e-9, "L_{}: {:e}", x.n, rel(*q, *p));
        }
    }
    let (ca, cb) = (
        model.closed_loop_hosisf(&freqs, 15).unwrap(),
        frf.closed_loop_hosisf(&freqs, 15).unwrap(),
    );
    for k in 0..freqs.len() {
        assert!((cb.pseudo_sensitivity[k] / ca.pseudo_sensitivity[k] - 1.0).abs() < 1e-9);
        assert!((cb.sigma2_percent[k] - ca.sigma2_percent[k]).abs() < 1e-7);
    }
    let (ma, mb) = (model.margins().unwrap(), frf.margins().unwrap());
    // The crossover lies between grid points: the spline's error there, not rounding.
    assert!((ma.phase_margin_deg - mb.phase_margin_deg).abs() < 1e-6);
}
