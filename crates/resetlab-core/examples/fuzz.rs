//! The core's fuzz run at scale: `cargo run --release -p resetlab-core --example fuzz -- [CASES]
//! [SEED]` (default 100 000 cases). Prints failures, the number of cases that ended in an error
//! message, and the time per case (median, p99, max): a case that takes long is a budget that
//! does not hold. A case still running after `RESETLAB_FUZZ_BUDGET_S` seconds (default 10) is a
//! hang: the run stops at once with its seed and exit code 1.

#[path = "../tests/fuzz_cases/mod.rs"]
mod fuzz_cases;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Watches the running case from a second thread: a case cannot be interrupted in its own thread,
/// and a hang that is not named by its seed cannot be reproduced.
#[allow(clippy::disallowed_methods)] // a native example; no browser path reaches it
fn watchdog(budget_s: f64, start: Instant) -> Arc<(AtomicU64, AtomicU64)> {
    // (seed of the running case, its start in ms since `start`; u64::MAX = between cases)
    let running = Arc::new((AtomicU64::new(0), AtomicU64::new(u64::MAX)));
    let watched = Arc::clone(&running);
    std::thread::spawn(move || loop {
        std::thread::sleep(Duration::from_millis(200));
        let since = watched.1.load(Ordering::Acquire);
        let now = start.elapsed().as_millis() as u64;
        if since != u64::MAX && now.saturating_sub(since) as f64 > budget_s * 1e3 {
            println!(
                "HANG seed {}: still running after {budget_s} s (RESETLAB_FUZZ_TRACE=1 fuzz 1 SEED prints it)",
                watched.0.load(Ordering::Acquire)
            );
            std::process::exit(1);
        }
    });
    running
}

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
    let budget_s: f64 = std::env::var("RESETLAB_FUZZ_BUDGET_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    let start = Instant::now();
    let running = watchdog(budget_s, start);
    for case in 0..cases {
        let mut rng = fuzz_cases::Rng::new(seed + case);
        let t = Instant::now();
        running.0.store(seed + case, Ordering::Release);
        running
            .1
            .store(start.elapsed().as_millis() as u64, Ordering::Release);
        let out = catch_unwind(AssertUnwindSafe(|| fuzz_cases::run_case(&mut rng)));
        running.1.store(u64::MAX, Ordering::Release);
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
