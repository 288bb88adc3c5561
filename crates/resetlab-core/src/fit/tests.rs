//! Vector fitting against models with known poles and zeros, and on the noisy stage data.

use super::*;
use crate::frf::parse_csv;
use crate::units::log_space;

/// The paper's plant 3.038e4/(s² + 0.7413 s + 243.3) and its poles.
fn plant(w: f64) -> Complex64 {
    let s = Complex64::new(0.0, w);
    3.038e4 / (s * s + 0.7413 * s + 243.3)
}

fn plant_poles() -> [Complex64; 2] {
    let (b, c): (f64, f64) = (0.7413, 243.3);
    let im = (c - b * b / 4.0).sqrt();
    [Complex64::new(-b / 2.0, im), Complex64::new(-b / 2.0, -im)]
}

fn data_of(g: impl Fn(f64) -> Complex64, f_hz: Vec<f64>) -> FrfData {
    let values = f_hz.iter().map(|&f| g(hz_to_rad_s(f))).collect();
    FrfData::new("model", f_hz, values).unwrap()
}

fn stage(file: &str) -> FrfData {
    let text = match file {
        "a" => include_str!("../../tests/data/frf/stage_pos_a.csv"),
        _ => include_str!("../../tests/data/frf/stage_pos_b.csv"),
    };
    parse_csv(text, file).unwrap().remove(0)
}

/// Every pole of `want` has one in `got` within `tol` relative.
fn assert_poles(got: &[Complex64], want: &[Complex64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{got:?}");
    for w in want {
        let e = got
            .iter()
            .map(|g| (g - w).norm())
            .fold(f64::INFINITY, f64::min)
            / w.norm();
        assert!(e < tol, "pole {w}: nearest at relative {e:.2e} in {got:?}");
    }
}

#[test]
fn the_paper_plant_is_recovered_from_exact_data() {
    let data = data_of(plant, log_space(0.01, 1e5, 2000));
    for proper in [true, false] {
        let fit = fit_frf(
            &data,
            &FitOptions {
                proper,
                ..FitOptions::new(2)
            },
        )
        .unwrap();
        println!(
            "proper {proper}: {} iterations, max errors {:.2e} dB {:.2e}°, d = {:e}",
            fit.iterations, fit.max_error_db, fit.max_error_deg, fit.d
        );
        assert_poles(&fit.poles, &plant_poles(), 1e-6);
        assert!(
            fit.max_error_db < 1e-6 && fit.max_error_deg < 1e-6,
            "{fit:?}"
        );
        assert_eq!(fit.error_db.len(), 2000);
        if !proper {
            assert_eq!(fit.d, 0.0);
            let zpk = fit.zpk().unwrap();
            assert!(zpk.zeros_hz.is_empty(), "{:?}", zpk.zeros_hz);
            assert!((zpk.k / 3.038e4 - 1.0).abs() < 1e-6, "{}", zpk.k);
            let p = plant_poles()[0] / crate::units::RAD_PER_HZ;
            assert!((zpk.poles_hz[0][0] - p.re).abs() < 1e-6 * p.norm());
            assert!((zpk.poles_hz[0][1] - p.im).abs() < 1e-6 * p.norm());
        }
    }
}

#[test]
fn an_odd_order_with_a_real_pole_and_a_zero() {
    // (s + 50)/((s + 10)(s² + 20 s + 10⁴)) · 10⁴: relative degree 2, one zero at −50 rad/s.
    let g = |w: f64| {
        let s = Complex64::new(0.0, w);
        1e4 * (s + 50.0) / ((s + 10.0) * (s * s + 20.0 * s + 1e4))
    };
    let data = data_of(g, log_space(0.1, 1000.0, 400));
    let fit = fit_frf(
        &data,
        &FitOptions {
            proper: false,
            ..FitOptions::new(3)
        },
    )
    .unwrap();
    let pair = Complex64::new(-10.0, (1e4f64 - 100.0).sqrt());
    assert_poles(
        &fit.poles,
        &[Complex64::new(-10.0, 0.0), pair, pair.conj()],
        1e-9,
    );
    let zpk = fit.zpk().unwrap();
    assert_eq!(zpk.zeros_hz.len(), 1, "{:?}", zpk.zeros_hz);
    let z = Complex64::new(zpk.zeros_hz[0][0], zpk.zeros_hz[0][1]) * crate::units::RAD_PER_HZ;
    assert!((z + 50.0).norm() < 1e-8 * 50.0, "{z}");
    assert!((zpk.k / 1e4 - 1.0).abs() < 1e-9, "{}", zpk.k);
    // Fitted with d: the zeros are eig(A − BC/d), and d ≈ 0 counts as none.
    let fit = fit_frf(&data, &FitOptions::new(3)).unwrap();
    assert!(fit.d.abs() < 1e-12, "{}", fit.d);
    assert_eq!(fit.zpk().unwrap().zeros_hz.len(), 1);
}

#[test]
fn a_biproper_model_has_its_zeros_from_a_minus_bc_over_d() {
    // 0.5 (s² + 2 s + 400)/(s² + 30 s + 900) · (s + 3)/(s + 60): d = 0.5, three finite zeros.
    let g = |w: f64| {
        let s = Complex64::new(0.0, w);
        0.5 * (s * s + 2.0 * s + 400.0) / (s * s + 30.0 * s + 900.0) * (s + 3.0) / (s + 60.0)
    };
    let data = data_of(g, log_space(0.01, 300.0, 500));
    let fit = fit_frf(&data, &FitOptions::new(3)).unwrap();
    assert!((fit.d - 0.5).abs() < 1e-9, "{}", fit.d);
    let zpk = fit.zpk().unwrap();
    let zeros: Vec<Complex64> = zpk
        .zeros_hz
        .iter()
        .map(|z| Complex64::new(z[0], z[1]) * crate::units::RAD_PER_HZ)
        .collect();
    let im = 399f64.sqrt();
    let want = [
        Complex64::new(-1.0, im),
        Complex64::new(-1.0, -im),
        Complex64::new(-3.0, 0.0),
    ];
    assert_poles(&zeros, &want, 1e-8);
    assert!((zpk.k - 0.5).abs() < 1e-9);
}

#[test]
fn the_stage_data_is_fitted_to_the_order_of_its_noise() {
    // The data has 1 % noise on each of re and im: 0.087 dB and 0.57° rms, and 1601 points reach
    // ≈ 3.5 σ. A fit that models the stage (suspension, parasitic resonance and antiresonance, a
    // pole pair and right-half-plane zeros standing for the 0.12 ms delay: order 6 and up)
    // leaves just that noise; order 4 cannot.
    let rms = |e: &[f64]| (e.iter().map(|e| e * e).sum::<f64>() / e.len() as f64).sqrt();
    let mut report = Vec::new();
    for file in ["a", "b"] {
        let data = stage(file);
        for order in [4, 8, 10, 12] {
            let fit = fit_frf(&data, &FitOptions::new(order)).unwrap();
            let (rms_db, rms_deg) = (rms(&fit.error_db), rms(&fit.error_deg));
            report.push(format!(
                "{file} N={order}: max {:.3} dB {:.2}°, rms {rms_db:.3} dB {rms_deg:.3}°, {} iterations",
                fit.max_error_db, fit.max_error_deg, fit.iterations
            ));
            assert!(fit.poles.iter().all(|p| p.re < 0.0));
            let at_noise = fit.max_error_db < 0.4
                && fit.max_error_deg < 2.5
                && rms_db < 0.095
                && rms_deg < 0.63;
            // Measured: N = 8 … 12 max 0.31 … 0.34 dB and 1.79 … 1.98°, rms 0.087 … 0.088 dB and
            // 0.57 … 0.58°; N = 4 max 7.1 dB and 60°.
            assert_eq!(at_noise, order >= 8, "{}", report.join("\n"));
        }
    }
    println!("{}", report.join("\n"));
}

#[test]
fn state_space_and_zpk_are_the_fit() {
    let fit = fit_frf(&stage("a"), &FitOptions::new(12)).unwrap();
    let ss = fit.state_space().unwrap();
    assert_eq!(ss.order(), 12);
    let zpk = fit.zpk().unwrap();
    for f in log_space(0.5, 5000.0, 97) {
        let w = hz_to_rad_s(f);
        let g = fit.eval(w);
        assert!(
            (ss.freq_response(w) - g).norm() < 1e-10 * g.norm(),
            "{f} Hz"
        );
        assert!(
            (zpk.eval(w) - g).norm() < 1e-7 * g.norm(),
            "{f} Hz: {} vs {g}",
            zpk.eval(w)
        );
    }
    // The delay is approximated by right-half-plane zeros.
    assert!(
        zpk.zeros_hz.iter().any(|z| z[0] > 0.0),
        "{:?}",
        zpk.zeros_hz
    );
    // The poles of the state space are the fit's.
    assert_poles(&ss.poles().unwrap(), &fit.poles, 1e-12);
}

#[test]
fn bad_orders_and_data_are_clear_errors() {
    let data = data_of(plant, log_space(0.1, 100.0, 50));
    for order in [0, 41] {
        let m = fit_frf(&data, &FitOptions::new(order))
            .unwrap_err()
            .to_string();
        assert!(m.contains("fit order") && m.contains("1 … 40"), "{m}");
    }
    let small = data_of(plant, log_space(0.1, 100.0, 10));
    let m = fit_frf(&small, &FitOptions::new(9))
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("10 rows are too few for a fit of order 9"),
        "{m}"
    );
    let mut nan = data.clone();
    nan.re[7] = f64::NAN;
    let m = fit_frf(&nan, &FitOptions::new(2)).unwrap_err().to_string();
    assert!(
        m.contains("row 8") && m.contains("not a finite number"),
        "{m}"
    );
    let mut zero = data.clone();
    zero.re[3] = 0.0;
    zero.im[3] = 0.0;
    let m = fit_frf(&zero, &FitOptions::new(2)).unwrap_err().to_string();
    assert!(m.contains("row 4") && m.contains("|G| = 0"), "{m}");
    let big = data_of(plant, log_space(0.01, 1e5, 200_000));
    let m = fit_frf(&big, &FitOptions::new(20)).unwrap_err().to_string();
    assert!(
        m.contains("the fit would need") && m.contains("every k-th row"),
        "{m}"
    );
    // A hand-made result whose pairs are not conjugate has no state space.
    let mut fit = fit_frf(&data, &FitOptions::new(2)).unwrap();
    fit.poles[1] = fit.poles[0];
    assert!(fit.state_space().is_err());
}
