//! Property test over random designs and options, extreme magnitudes included (see
//! `fuzz_cases`): no panic, no NaN or infinity in any result, only clear errors. CI runs
//! `RESETLAB_FUZZ_CASES` cases (default 400; CI runs the example with more); the `fuzz` example runs 10⁵ and more.

#[path = "fuzz_cases/mod.rs"]
mod fuzz_cases;

use std::panic::{catch_unwind, AssertUnwindSafe};

#[test]
fn random_designs_and_options_never_panic_or_leak_nan() {
    let cases: u64 = std::env::var("RESETLAB_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400);
    let mut failures = Vec::new();
    for case in 0..cases {
        let mut rng = fuzz_cases::Rng::new(0xF05E_0000 + case);
        match catch_unwind(AssertUnwindSafe(|| fuzz_cases::run_case(&mut rng))) {
            Ok(Ok(())) => {}
            Ok(Err(f)) => failures.push(format!("case {case}: {}", f.0)),
            Err(_) => failures.push(format!("case {case}: panicked")),
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
