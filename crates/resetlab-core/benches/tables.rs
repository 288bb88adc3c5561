//! Both RMS/IAE tables, every row, under the default law (two-reset) and the exact law.
//! Run: `cargo bench -p resetlab-core --bench tables`.

use std::time::Instant;

use resetlab_core::paper::reproduce_table;
use resetlab_core::sim::ResetLaw;

fn main() {
    for law in [ResetLaw::TwoReset, ResetLaw::Exact] {
        let t0 = Instant::now();
        let mut rows = 0;
        for set in [1, 2] {
            rows += reproduce_table(set, law).expect("table").len();
        }
        println!(
            "tables set 1 + set 2 ({rows} rows), law {}: {:.3} s",
            law.label(),
            t0.elapsed().as_secs_f64()
        );
    }
}
