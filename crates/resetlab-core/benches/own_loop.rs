//! The general loop on the toolbox's worked example (docs/conventions.md, "The general loop"):
//! the aggressive PI + CgLp loop with the notch pair and its C_s, on the toolbox's own grid
//! (0.1 … 2000 Hz in 0.1 Hz steps: 20,000 frequencies × the odd harmonics up to 31), the
//! closed-loop prediction with the pseudo-sensitivity, once with the plant as its model and once
//! with the plant as a 2,000-point log-spaced measured FRF (0.01 Hz … 100 kHz, spline
//! interpolation at every nω). Prints the best and mean time per sweep; the preparation of the
//! loop (realising every block, the modal element) is inside each sweep, as on a slider move.
//! Run: `cargo bench -p resetlab-core --bench own_loop`.

use std::hint::black_box;
use std::time::Instant;

use resetlab_core::catalogue::FactorSpec;
use resetlab_core::design::{Block, Design};
use resetlab_core::frf::FrfData;
use resetlab_core::hosisf::{hosisf, reliability, LureForm};
use resetlab_core::presets::preset;
use resetlab_core::stability::theta_n_on;
use resetlab_core::Complex64;

const N_MAX: usize = 31;

fn time(what: &str, design: &Design, freqs: &[f64], reps: usize) {
    let built = design.build().expect("design");
    let sweep = || {
        let lure = LureForm::from_design(black_box(&built)).expect("Lur'e form");
        hosisf(&lure, black_box(freqs), N_MAX).expect("sweep")
    };
    let res = sweep();
    let mut best = f64::INFINITY;
    let t0 = Instant::now();
    for _ in 0..reps {
        let t = Instant::now();
        black_box(sweep());
        best = best.min(t.elapsed().as_secs_f64());
    }
    let mean = t0.elapsed().as_secs_f64() / reps as f64;
    let peak = res.pseudo_sensitivity.iter().copied().fold(0.0, f64::max);
    let two = res
        .predicted_crossings_per_period
        .iter()
        .filter(|&&c| c == 2)
        .count();
    println!(
        "{what}: {} frequencies × odd n ≤ {N_MAX}: best {:.1} ms, mean {:.1} ms per sweep (max |S_∞| {peak:.3}, {two} frequencies with 2 crossings)",
        freqs.len(),
        best * 1e3,
        mean * 1e3
    );
}

/// The data analyses of the same sweep: θ_N on the 20,000 frequencies (its half-plane test
/// included), σ_t and σ_d of the predicted trigger (the prediction itself is timed above).
fn time_analyses(design: &Design, freqs: &[f64], reps: usize) {
    let built = design.build().expect("design");
    let lure = LureForm::from_design(&built).expect("Lur'e form");
    let pred = hosisf(&lure, freqs, N_MAX).expect("sweep");
    let chains = built.loop_chains().expect("chains");
    let (mut best_theta, mut best_sigma) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..reps {
        let t = Instant::now();
        black_box(theta_n_on(built.element.as_ref(), &chains, black_box(freqs)).expect("θ_N"));
        best_theta = best_theta.min(t.elapsed().as_secs_f64());
        let t = Instant::now();
        black_box(reliability(&lure, black_box(&pred)));
        best_sigma = best_sigma.min(t.elapsed().as_secs_f64());
    }
    let rel = reliability(&lure, &pred);
    let extra = rel
        .iter()
        .filter(|r| r.crossings_per_half_period > 1)
        .count();
    println!(
        "θ_N + σ_t + σ_d: {} frequencies × odd n ≤ {N_MAX}: θ_N best {:.1} ms, σ_t + σ_d best {:.1} ms, together {:.1} ms, one core ({extra} frequencies with extra crossings)",
        freqs.len(),
        best_theta * 1e3,
        best_sigma * 1e3,
        (best_theta + best_sigma) * 1e3
    );
}

fn main() {
    let design = preset("toolbox-aggressive-cs").expect("preset");
    let freqs: Vec<f64> = (1..=20_000)
        .map(|k| std::f64::consts::TAU * 0.1 * k as f64)
        .collect();
    time("model plant", &design, &freqs, 10);
    time_analyses(&design, &freqs, 5);
    // The same plant measured: e^{−sτ}/s² at 2,000 log-spaced points.
    let n = 2000;
    let f_hz: Vec<f64> = (0..n)
        .map(|k| 0.01 * 1e7f64.powf(k as f64 / (n - 1) as f64))
        .collect();
    let values: Vec<Complex64> = f_hz
        .iter()
        .map(|&f| {
            let s = Complex64::new(0.0, std::f64::consts::TAU * f);
            (-s * 0.5e-3).exp() / (s * s)
        })
        .collect();
    let data = FrfData::new("mass+delay", f_hz, values).expect("data");
    let measured = design
        .with_plant(Block::of(FactorSpec::Frf(data)))
        .expect("measured plant");
    time("measured plant (2,000-point FRF)", &measured, &freqs, 10);
}
