//! FRF data and its interpolation against the paper's plant in closed form, and the stage data.

use super::*;
use crate::units::{hz_to_rad_s, log_space};
use crate::Error;

/// The paper's plant G(s) = 3.038e4/(s² + 0.7413 s + 243.3): a resonance at 2.48 Hz, ζ = 0.024.
pub(super) fn plant(w: f64) -> Complex64 {
    let s = Complex64::new(0.0, w);
    3.038e4 / (s * s + 0.7413 * s + 243.3)
}

/// The plant as data at the frequencies `f_hz`.
pub(super) fn plant_data(f_hz: Vec<f64>) -> FrfData {
    let values = f_hz.iter().map(|&f| plant(hz_to_rad_s(f))).collect();
    FrfData::new("plant", f_hz, values).unwrap()
}

/// Largest relative error of the interpolated plant on a dense set of frequencies around the
/// resonance (1.5 … 4 Hz, 5001 points, nearly all between data points).
fn resonance_error(n: usize) -> f64 {
    let interp = FrfInterp::new(&plant_data(log_space(0.01, 1e5, n))).unwrap();
    log_space(1.5, 4.0, 5001)
        .into_iter()
        .map(|f| {
            let w = hz_to_rad_s(f);
            let g = interp.eval(w).unwrap();
            (g - plant(w)).norm() / plant(w).norm()
        })
        .fold(0.0, f64::max)
}

pub(super) fn data_message(r: Result<impl std::fmt::Debug>) -> String {
    match r {
        Err(e @ Error::Data { .. }) => {
            let m = e.to_string();
            assert!(!m.contains('\n'), "one line: {m}");
            m
        }
        other => panic!("expected Error::Data, got {other:?}"),
    }
}

#[test]
fn interpolation_error_at_the_resonance_for_2000_and_5000_points_over_seven_decades() {
    // 0.01 Hz … 100 kHz: 2000 points put ≈ 3 points in the resonance's half-power band.
    let e2000 = resonance_error(2000);
    let e5000 = resonance_error(5000);
    println!(
        "max relative error near the resonance: 2000 points {e2000:.3e}, 5000 points {e5000:.3e}"
    );
    // Measured: 3.35e-4 and 5.78e-6.
    assert!(e2000 < 3.5e-4, "{e2000}");
    assert!(e5000 < 6e-6, "{e5000}");
}

#[test]
fn halving_the_spacing_divides_the_error_by_sixteen() {
    // 8000 and 15999 points over the same band: the second grid is the first plus midpoints.
    // (Coarser grids are not yet asymptotic at this resonance: 1000 → 1999 points divide the
    // error by 22, 2000 → 3999 by 23, 4000 → 7999 by 18.)
    let (coarse, fine) = (resonance_error(8000), resonance_error(15_999));
    let ratio = coarse / fine;
    println!("errors {coarse:.3e} and {fine:.3e}: ratio {ratio:.2}");
    // Measured: 16.6.
    assert!((15.0..18.0).contains(&ratio), "{ratio}");
}

#[test]
fn linear_grid_is_exact_at_its_points_and_close_between_them() {
    let f: Vec<f64> = (1..=1000).map(|k| 0.1 * k as f64).collect();
    let data = plant_data(f.clone());
    let interp = FrfInterp::new(&data).unwrap();
    for (k, &fk) in f.iter().enumerate() {
        let g = interp.eval(hz_to_rad_s(fk)).unwrap();
        let want = data.value(k);
        assert!(
            (g - want).norm() <= 1e-12 * want.norm(),
            "{fk} Hz: {g} vs {want}"
        );
    }
    // Between the points above the resonance, where 0.1 Hz is a small step in log f.
    for f in [10.05, 33.333, 77.77] {
        let w = hz_to_rad_s(f);
        let g = interp.eval(w).unwrap();
        assert!((g - plant(w)).norm() < 1e-7 * plant(w).norm(), "{f} Hz");
    }
}

#[test]
fn nothing_outside_the_band_and_the_data_values_at_its_ends() {
    let data = plant_data(log_space(0.5, 5000.0, 100));
    let interp = FrfInterp::new(&data).unwrap();
    assert_eq!(interp.w_min(), hz_to_rad_s(0.5));
    assert_eq!(interp.w_max(), hz_to_rad_s(5000.0));
    for w in [
        interp.w_min() * (1.0 - 1e-15),
        interp.w_max() * (1.0 + 1e-15),
        0.0,
        -1.0,
        f64::NAN,
        f64::INFINITY,
    ] {
        assert_eq!(interp.eval(w), None, "{w}");
    }
    for (w, k) in [(interp.w_min(), 0), (interp.w_max(), 99)] {
        let g = interp.eval(w).unwrap();
        assert!((g - data.value(k)).norm() < 1e-13 * g.norm(), "{w}");
    }
}

#[test]
fn eval_many_is_eval_in_any_order() {
    let interp = FrfInterp::new(&plant_data(log_space(0.5, 5000.0, 300))).unwrap();
    let mut w: Vec<f64> = log_space(0.1, 1e4, 777)
        .iter()
        .map(|&f| hz_to_rad_s(f))
        .collect();
    let sorted = interp.eval_many(&w);
    w.reverse();
    w.swap(3, 400);
    let shuffled = interp.eval_many(&w);
    for (k, &wk) in w.iter().enumerate() {
        assert_eq!(shuffled[k], interp.eval(wk));
    }
    assert_eq!(
        sorted.iter().filter(|v| v.is_none()).count(),
        shuffled.iter().filter(|v| v.is_none()).count()
    );
}

#[test]
fn the_phase_is_unwrapped_through_many_turns_of_a_delay() {
    // e^{−jωτ}/(1 + s/ω₀): τ = 1 ms turns the phase 100 times over 0.1 … 100 kHz; 400 points per
    // turn keep the unwrapping unambiguous.
    let tau = 1e-3;
    let g = |w: f64| Complex64::from_polar(1.0, -w * tau) / Complex64::new(1.0, w / 3000.0);
    let f: Vec<f64> = (1..=40_000).map(|k| 2.5 * k as f64).collect();
    let values = f.iter().map(|&f| g(hz_to_rad_s(f))).collect();
    let interp = FrfInterp::new(&FrfData::new("delay", f, values).unwrap()).unwrap();
    for f in [123.4, 1234.5, 55_555.5, 99_998.7] {
        let w = hz_to_rad_s(f);
        let e = (interp.eval(w).unwrap() - g(w)).norm() / g(w).norm();
        assert!(e < 1e-9, "{f} Hz: {e}");
    }
}

#[test]
fn harmonic_limit_is_the_last_harmonic_inside_the_data() {
    let interp = FrfInterp::new(&plant_data(log_space(1.0, 100.0, 50))).unwrap();
    let w_max = interp.w_max();
    assert_eq!(interp.harmonic_limit(w_max / 8.0), 8);
    assert_eq!(interp.harmonic_limit(w_max / 7.5), 7);
    assert_eq!(interp.harmonic_limit(w_max), 1);
    assert_eq!(interp.harmonic_limit(w_max * 1.001), 0);
    assert_eq!(interp.harmonic_limit(hz_to_rad_s(1.0)), 100);
    for k in 1..200 {
        let w = w_max / (k as f64 + 0.37);
        let n = interp.harmonic_limit(w);
        assert!(n as f64 * w <= w_max && (n + 1) as f64 * w > w_max, "{k}");
    }
    for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(interp.harmonic_limit(w), 0);
    }
    assert_eq!(interp.harmonic_limit(1e-300), usize::MAX);
}

#[test]
fn zero_magnitude_names_its_row() {
    let mut data = plant_data(log_space(1.0, 100.0, 20));
    data.re[11] = 0.0;
    data.im[11] = 0.0;
    let m = data_message(FrfInterp::new(&data));
    assert!(m.contains("row 12") && m.contains("|G| = 0"), "{m}");
}

#[test]
fn data_rules_name_the_row() {
    let f = log_space(1.0, 100.0, 10);
    let ok = plant_data(f.clone());
    let values = ok.values();
    let m = data_message(FrfData::new("p", f[..7].to_vec(), values[..7].to_vec()));
    assert!(m.contains("7 rows") && m.contains("at least 8"), "{m}");
    let bad = |k: usize, fk: f64, vk: Complex64| {
        let (mut f, mut v) = (f.clone(), values.clone());
        f[k] = fk;
        v[k] = vk;
        data_message(FrfData::new("p", f, v))
    };
    let m = bad(4, f[3], values[4]);
    assert!(m.contains("row 5") && m.contains("repeats"), "{m}");
    let m = bad(4, f[2], values[4]);
    assert!(m.contains("row 5") && m.contains("is below"), "{m}");
    let m = bad(0, 0.0, values[0]);
    assert!(m.contains("row 1") && m.contains("not > 0"), "{m}");
    let m = bad(0, -1.0, values[0]);
    assert!(m.contains("row 1") && m.contains("not > 0"), "{m}");
    let m = bad(9, 2e9, values[9]);
    assert!(m.contains("row 10") && m.contains("outside"), "{m}");
    let m = bad(2, f[2], Complex64::new(f64::NAN, 0.0));
    assert!(
        m.contains("row 3") && m.contains("not a finite number"),
        "{m}"
    );
    let m = bad(2, f64::INFINITY, values[2]);
    assert!(m.contains("row 3"), "{m}");
    // Deserialised data with lists of different lengths.
    let mut d = ok.clone();
    d.im.pop();
    let m = data_message(d.validate());
    assert!(
        m.contains("10 frequencies but 10 real and 9 imaginary"),
        "{m}"
    );
    let mut d = ok;
    d.freq_hz = vec![1.0; FRF_ROWS_MAX + 1];
    d.re = vec![1.0; FRF_ROWS_MAX + 1];
    d.im = vec![1.0; FRF_ROWS_MAX + 1];
    assert!(data_message(d.validate()).contains("more than 1000000 rows"));
}

#[test]
fn a_data_name_cannot_break_the_message() {
    let long = format!("a\nb{}", "x".repeat(200));
    let m = data_message(FrfData::new(
        long,
        vec![1.0],
        vec![Complex64::new(1.0, 0.0)],
    ));
    assert!(m.starts_with("FRF data 'a?bxx") && m.contains("…'"), "{m}");
}

#[test]
fn data_round_trips_through_json() {
    let data = plant_data(log_space(1.0, 100.0, 12));
    let json = serde_json::to_string(&data).unwrap();
    let back: FrfData = serde_json::from_str(&json).unwrap();
    assert_eq!(back, data);
}

#[test]
fn the_stage_measurements_parse_and_interpolate() {
    for (file, text) in [
        (
            "stage_pos_a",
            include_str!("../../tests/data/frf/stage_pos_a.csv"),
        ),
        (
            "stage_pos_b",
            include_str!("../../tests/data/frf/stage_pos_b.csv"),
        ),
    ] {
        let data = parse_csv(text, file).unwrap();
        assert_eq!(data.len(), 1, "{file}");
        let d = &data[0];
        assert_eq!(d.name, file);
        assert_eq!(d.len(), 1601);
        assert_eq!((d.freq_hz[0], d.freq_hz[1600]), (0.5, 5000.0));
        let interp = FrfInterp::new(d).unwrap();
        // Between the suspension (≈ 3.7 Hz) and the parasitic resonance the stage is a mass:
        // −40 dB per decade.
        let at = |f: f64| interp.eval(hz_to_rad_s(f)).unwrap().norm();
        let slope = 20.0 * (at(200.0) / at(20.0)).log10();
        assert!((slope + 40.0).abs() < 1.0, "{file}: {slope} dB/decade");
    }
}

#[test]
fn uneven_spacing_finds_the_right_interval_for_scattered_points() {
    // 300 points over four decades and 3000 more packed around the resonance: most buckets hold
    // no knot, a few hold hundreds.
    let mut f = log_space(0.5, 5000.0, 300);
    f.extend(log_space(2.3, 2.7, 3000));
    f.sort_by(f64::total_cmp);
    f.dedup();
    let interp = FrfInterp::new(&plant_data(f)).unwrap();
    let mut w: Vec<f64> = log_space(0.5, 5000.0, 20_000)
        .into_iter()
        .map(hz_to_rad_s)
        .collect();
    w.extend(log_space(2.3, 2.7, 20_000).into_iter().map(hz_to_rad_s));
    let mut state = 12345u64;
    for k in (1..w.len()).rev() {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        w.swap(k, (state >> 33) as usize % (k + 1));
    }
    // The same values as a sweep finds them by its hint, and as accurate as the spacing allows:
    // outside the cluster (h = 0.031 in ln ω) the resonance's flank leaves 1.5e-4; inside it
    // (h = 5.3e-5) 2.7e-10 at most, next to its edges, where the coarse intervals' error fades
    // by ≈ 3.7 per interval.
    let mut sorted = w.clone();
    sorted.sort_by(f64::total_cmp);
    let swept = interp.eval_many(&sorted);
    let mut worst = [0.0f64; 2];
    for &wk in &w {
        let k = sorted.partition_point(|&v| v < wk);
        let g = interp.eval(wk).unwrap();
        assert_eq!(Some(g), swept[k]);
        let in_cluster = (hz_to_rad_s(2.3)..=hz_to_rad_s(2.7)).contains(&wk);
        let e = (g - plant(wk)).norm() / plant(wk).norm();
        worst[usize::from(in_cluster)] = worst[usize::from(in_cluster)].max(e);
    }
    assert!(worst[0] < 2e-4 && worst[1] < 5e-10, "{worst:?}");
}
