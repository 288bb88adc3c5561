//! Maps of the tuning landscape (docs/conventions.md, "Maps of the tuning landscape"): the
//! set-1 FOSRE loop over γ (−0.5 … 0.8) × ω_rα (0.5 … 8 Hz, log), 64 × 64 cells, of the DF phase
//! margin and of the peak pseudo-sensitivity over 200 log-spaced frequencies (1 … 1000 Hz) with
//! odd harmonics up to 15. Each map on a rayon pool of one thread and on every core; prints the
//! times and the speed-up, and checks that both give the same cells.
//! Run: `cargo bench -p resetlab-core --bench map`.

use std::time::Instant;

use resetlab_core::map::{
    compute_parallel, Axis, Map, MapPlan, MapSpec, Metric, MetricKind, Place,
};
use resetlab_core::presets::preset;
use resetlab_core::sim::ResetLaw;

const N: usize = 64;

fn run(plan: &MapPlan, threads: usize) -> (f64, Map) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool");
    let t = Instant::now();
    let map = pool.install(|| compute_parallel(plan.clone()));
    (t.elapsed().as_secs_f64(), map)
}

fn bench(what: &str, metric: Metric) {
    let design = preset("set1-fosre").expect("preset");
    let spec = MapSpec {
        x: Axis::new("gamma", -0.5, 0.8, N, false).expect("axis"),
        y: Axis::new("w_ra_hz", 0.5, 8.0, N, true).expect("axis"),
        metric,
    };
    let plan = MapPlan::new(&design, spec).expect("plan");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (t1, m1) = run(&plan, 1);
    let (tn, mn) = run(&plan, cores);
    let failed = m1
        .cells
        .iter()
        .filter(|c| matches!(c, Some(Err(_))))
        .count();
    assert_eq!(m1, mn, "one thread and {cores} threads differ");
    println!(
        "map {what} {N}x{N} set1-fosre gamma x w_ra_hz: 1 thread {t1:.3} s ({:.3} ms per cell), \
         {cores} threads {tn:.3} s, speed-up {:.2}x; {failed} cells without a value",
        t1 * 1e3 / (N * N) as f64,
        t1 / tn
    );
}

/// Where a cell's time goes (one thread): the build, the margins, the 200-frequency prediction.
fn breakdown() {
    let d = preset("set1-fosre").expect("preset");
    let w: Vec<f64> = (0..200)
        .map(|k| 2.0 * std::f64::consts::PI * resetlab_core::units::log_point(1.0, 1000.0, k, 200))
        .collect();
    let reps = 200;
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(d.build().expect("build"));
    }
    let build = t.elapsed().as_secs_f64() / reps as f64;
    let b = d.build().expect("build");
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(b.margins().expect("margins"));
    }
    let margins = t.elapsed().as_secs_f64() / reps as f64;
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(b.closed_loop_hosisf(&w, 15).expect("prediction"));
    }
    let pred = t.elapsed().as_secs_f64() / reps as f64;
    println!(
        "per cell, 1 thread: build {:.3} ms, margins {:.3} ms, prediction (200 freqs, N = 15) {:.3} ms",
        build * 1e3,
        margins * 1e3,
        pred * 1e3
    );
}

fn main() {
    breakdown();
    let law = ResetLaw::Exact;
    bench(
        "DF phase margin",
        Metric::new(MetricKind::PhaseMarginDeg, None, 15, law).expect("metric"),
    );
    let band = Place::Peak {
        lo_hz: 1.0,
        hi_hz: 1000.0,
        points: 200,
    };
    bench(
        "peak pseudo-sensitivity (200 freqs, N = 15)",
        Metric::new(MetricKind::PseudoSensitivity, Some(band), 15, law).expect("metric"),
    );
}
