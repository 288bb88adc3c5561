//! FRF data benchmark: parsing 10⁶ rows of CSV (the paper's plant over 0.01 Hz … 100 kHz as
//! `freq_hz,mag_db,phase_deg`, every number in its shortest round-trip form), preparing the
//! interpolation, evaluating it (a sorted sweep and scattered points), and a vector fit of the
//! stage test data. Prints the best of several runs.
//! Run: `cargo bench -p resetlab-core --bench frf`.

use std::hint::black_box;
use std::time::Instant;

use resetlab_core::fit::{fit_frf, FitOptions};
use resetlab_core::frf::{parse_csv, to_csv, CsvFormat, FrfInterp};
use resetlab_core::units::{hz_to_rad_s, log_space};
use resetlab_core::Complex64;

/// Best wall time of `reps` calls (s), and the last result.
fn best<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut out = f();
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        out = black_box(f());
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, out)
}

fn main() {
    const ROWS: usize = 1_000_000;
    let f = log_space(0.01, 1e5, ROWS);
    let values: Vec<Complex64> = f
        .iter()
        .map(|&f| {
            let s = Complex64::new(0.0, hz_to_rad_s(f));
            3.038e4 / (s * s + 0.7413 * s + 243.3)
        })
        .collect();
    let text = to_csv(&f, &values, CsvFormat::DbDeg);
    let (t, data) = best(5, || parse_csv(black_box(&text), "plant").expect("parse"));
    println!(
        "parse_csv {ROWS} rows ({:.1} MB, freq_hz,mag_db,phase_deg): {:.1} ms ({:.0} MB/s, {:.0} ns per row)",
        text.len() as f64 / 1e6,
        t * 1e3,
        text.len() as f64 / 1e6 / t,
        t * 1e9 / ROWS as f64
    );
    let text_reim = to_csv(&f, &values, CsvFormat::ReIm);
    let (t, _) = best(5, || {
        parse_csv(black_box(&text_reim), "plant").expect("parse")
    });
    println!(
        "parse_csv {ROWS} rows ({:.1} MB, freq_hz,re,im): {:.1} ms ({:.0} ns per row)",
        text_reim.len() as f64 / 1e6,
        t * 1e3,
        t * 1e9 / ROWS as f64
    );
    let data = &data[0];
    let (t, interp) = best(5, || FrfInterp::new(black_box(data)).expect("interp"));
    println!("FrfInterp::new on {ROWS} rows: {:.1} ms", t * 1e3);

    // A sorted sweep between the data points, and the same points scattered (a fixed LCG).
    let sweep: Vec<f64> = log_space(0.0101, 99_000.0, ROWS)
        .into_iter()
        .map(hz_to_rad_s)
        .collect();
    let mut scattered = sweep.clone();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    for k in (1..scattered.len()).rev() {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        scattered.swap(k, (state >> 33) as usize % (k + 1));
    }
    let (t, g) = best(5, || interp.eval_many(black_box(&sweep)));
    assert!(g.iter().all(Option::is_some));
    println!(
        "eval_many, {ROWS} sorted points: {:.1} ms, {:.1} ns per point",
        t * 1e3,
        t * 1e9 / ROWS as f64
    );
    let (t, _) = best(5, || {
        scattered
            .iter()
            .map(|&w| interp.eval(black_box(w)).map_or(0.0, |g| g.re))
            .sum::<f64>()
    });
    println!(
        "eval, {ROWS} scattered points (bucket lookup each): {:.1} ms, {:.1} ns per point",
        t * 1e3,
        t * 1e9 / ROWS as f64
    );

    let stage = include_str!("../tests/data/frf/stage_pos_a.csv");
    let stage = &parse_csv(stage, "stage_pos_a").expect("stage data")[0];
    let small = FrfInterp::new(stage).expect("interp");
    let (t, _) = best(5, || {
        scattered
            .iter()
            .map(|&w| small.eval(black_box(w)).map_or(0.0, |g| g.re))
            .sum::<f64>()
    });
    println!(
        "eval on the stage data (1601 rows), the same {ROWS} scattered points: {:.1} ns per point",
        t * 1e9 / ROWS as f64
    );
    for order in [8, 12, 40] {
        let (t, fit) = best(5, || {
            fit_frf(black_box(stage), &FitOptions::new(order)).expect("fit")
        });
        println!(
            "fit_frf stage_pos_a (1601 rows), order {order}: {:.1} ms ({} relocations), max error {:.2} dB {:.2}°",
            t * 1e3,
            fit.iterations,
            fit.max_error_db,
            fit.max_error_deg
        );
    }
}
