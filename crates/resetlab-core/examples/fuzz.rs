//! The core's fuzz run at scale: `cargo run --release -p resetlab-core --example fuzz -- [CASES]
//! [SEED]` (default 100 000 cases). Prints failures, the number of cases that ended in an error
//! message, and the time per case (median, p99, max): a case that takes long is a budget that
//! does not hold.

#[path = "../tests/fuzz_cases/mod.rs"]
mod fuzz_cases;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let cases: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let seed: u64 = args
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5EED_0000);
    // Panics are counted, not printed 10⁵ times (a short run, for one seed, prints them).
    if cases > 10 {
        std::panic::set_hook(Box::new(|_| {}));
    }
    let (mut failed, mut panicked) = (0usize, 0usize);
    let mut times = Vec::with_capacity(cases as usize);
    let mut slowest = (0.0f64, 0u64);
    let start = Instant::now();
    for case in 0..cases {
        let mut rng = fuzz_cases::Rng::new(seed + case);
        let t = Instant::now();
        let out = catch_unwind(AssertUnwindSafe(|| fuzz_cases::run_case(&mut rng)));
        let dt = t.elapsed().as_secs_f64();
        times.push(dt);
        if dt > slowest.0 {
            slowest = (dt, seed + case);
        }
        match out {
            Ok(Ok(())) => {}
            Ok(Err(f)) => {
                failed += 1;
                if failed <= 20 {
                    println!("FAIL seed {}: {}", seed + case, f.0);
                }
            }
            Err(_) => {
                panicked += 1;
                if panicked <= 20 {
                    println!("PANIC seed {}", seed + case);
                }
            }
        }
    }
    times.sort_by(f64::total_cmp);
    let q = |p: f64| times[((times.len() - 1) as f64 * p) as usize] * 1e3;
    println!(
        "fuzz: {cases} cases in {:.1} s: {failed} failed, {panicked} panicked; per case median {:.2} ms, p99 {:.2} ms, max {:.1} ms (seed {})",
        start.elapsed().as_secs_f64(),
        q(0.5),
        q(0.99),
        slowest.0 * 1e3,
        slowest.1
    );
    if failed + panicked > 0 {
        std::process::exit(1);
    }
}
