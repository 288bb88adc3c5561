//! HOSIDF sweep benchmark (issue: core). Prints time per sweep of the `fig-fosre` element:
//! 1000 log-spaced frequencies (0.1 … 1000 Hz) × harmonics 1..9, CRONE N = 5.
//! Run: `cargo bench -p resetlab-core --bench hosidf`.

use std::hint::black_box;
use std::time::Instant;

use resetlab_core::design::ElementSpec;
use resetlab_core::hosidf::hosidf;
use resetlab_core::presets::preset;

fn main() {
    let mut design = preset("fig-fosre").expect("preset");
    if let Some(ElementSpec::Fosre { crone_n, .. }) = &mut design.element {
        *crone_n = Some(5);
    }
    let el = design.build().expect("design").element.expect("element");
    let w: Vec<f64> = (0..1000)
        .map(|k| 2.0 * std::f64::consts::PI * 0.1 * 1e4f64.powf(k as f64 / 999.0))
        .collect();
    let ns: Vec<usize> = (1..=9).collect();
    // Warm up, then time whole sweeps.
    let _ = hosidf(&el, &w, &ns).expect("sweep");
    let reps = 20;
    let t0 = Instant::now();
    for _ in 0..reps {
        black_box(hosidf(black_box(&el), black_box(&w), black_box(&ns)).expect("sweep"));
    }
    let per = t0.elapsed().as_secs_f64() / reps as f64;
    println!(
        "hosidf sweep fig-fosre (N=5, {} states): 1000 freqs x 9 harmonics: {:.3} ms per sweep, {:.2} us per frequency",
        el.order(),
        per * 1e3,
        per * 1e6 / 1000.0
    );
}
