//! The native path on every core: rayon's work stealing over a batch of cells. Each cell is
//! [`MapPlan::cell`], independent of the others, and `collect` keeps the batch's order, so the
//! numbers are those of the serial path. Not built for wasm32 (no threads in the browser).

use rayon::prelude::*;

use super::{Map, MapJob, MapPlan};

/// Cells `ks` on the current rayon pool, in the order of `ks`.
pub(super) fn cells(plan: &MapPlan, ks: &[usize]) -> Vec<super::Cell> {
    ks.par_iter().map(|&k| plan.cell(k)).collect()
}

/// The whole map on the current rayon pool (all cores by default; install a pool of one
/// thread for one core).
pub fn compute_parallel(plan: MapPlan) -> Map {
    let mut job = MapJob::new(plan);
    let n = job.plan().len();
    job.advance_parallel(n);
    job.finish()
}
