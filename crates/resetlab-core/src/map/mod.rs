//! Maps of the tuning landscape: one scalar result of a design ([`Metric`]) over two of its
//! parameters ([`Axis`]), cell by cell. Each cell is the design with the two parameters set,
//! built once and evaluated by the single-design calls, so a cell equals the CLI's
//! single-design command for the same parameters to the last bit. A cell that has no value
//! carries its reason ([`Cell`]); nothing is NaN.
//!
//! - [`MapPlan`]: the checked design, axes and metric; computes any cell by its index (what a
//!   browser's web worker would call for its slice, [`MapPlan::cells`]);
//! - [`MapJob`]: the resumable map, coarse lattice first, then finer ([`job`]'s order); a cell is
//!   computed once and never changes, so a partial map only holds final values;
//! - [`MapRequest`], [`CellBatch`], [`CellResults`]: the same in plain data, for links, files
//!   and the browser's web workers;
//! - [`contour`]: contour lines of a map at a level (marching squares);
//! - `parallel` (native only): the same cells on every core with rayon, in the same order and
//!   with the same numbers.
//!
//! A 1×1 map is the design itself at the axes' lo (docs/conventions.md, "Maps of the tuning
//! landscape"):
//!
//! ```
//! use resetlab_core::map::{Axis, MapJob, MapPlan, Metric, MetricKind, MapSpec};
//! use resetlab_core::presets::preset;
//! use resetlab_core::sim::{Budget, ResetLaw};
//! # fn main() -> resetlab_core::Result<()> {
//! let d = preset("set1-fosre")?;
//! let metric = Metric::new(MetricKind::PhaseMarginDeg, None, 15, ResetLaw::Exact)?;
//! let spec = MapSpec {
//!     x: Axis::new("gamma", 0.2, 0.2, 1, false)?,
//!     y: Axis::new("w_ra_hz", 2.0, 2.0, 1, true)?,
//!     metric,
//! };
//! let map = MapJob::new(MapPlan::new(&d, spec)?).finish();
//! let pm = d.build()?.margins()?.phase_margin_deg;
//! assert_eq!(map.value(0, 0), Some(pm));
//! # Ok(())
//! # }
//! ```

mod axis;
pub mod contour;
pub mod job;
mod metric;
#[cfg(not(target_arch = "wasm32"))]
mod parallel;
mod params;
mod request;
#[cfg(test)]
mod request_tests;
#[cfg(test)]
mod tests;

pub use axis::{Axis, AXIS_MAX};
pub use job::{Map, MapJob, MapProgress};
pub use metric::{Metric, MetricKind, Needs, Place, BAND_MAX_POINTS, METRICS};
#[cfg(not(target_arch = "wasm32"))]
pub use parallel::compute_parallel;
pub use params::{get_param, param_names, param_spec, set_param};
pub use request::{AxisRequest, CellBatch, CellResult, CellResults, MapRequest};

use crate::design::Design;
use crate::error::{Error, Result};

/// Most cells of a map (1024 × 1024).
pub const CELLS_MAX: usize = 1 << 20;

/// One cell: the metric's value, or why there is none (the design does not build, the metric
/// is not defined there, the result is not finite …).
pub type Cell = std::result::Result<f64, String>;

/// What to map: x and y (different parameters) and the metric.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSpec {
    pub x: Axis,
    pub y: Axis,
    pub metric: Metric,
}

/// A checked map: the design, the axes' grids and the metric. Cells are numbered row by row,
/// `k = j · x.n + i` (i along x, j along y).
#[derive(Debug, Clone)]
pub struct MapPlan {
    design: Design,
    spec: MapSpec,
    xs: Vec<f64>,
    ys: Vec<f64>,
}

impl MapPlan {
    /// Check that the design has both parameters (an unknown name is an error listing those it
    /// has), that they differ, and that the map has at most [`CELLS_MAX`] cells.
    pub fn new(design: &Design, spec: MapSpec) -> Result<Self> {
        if spec.x.param == spec.y.param {
            return Err(Error::Infeasible(format!(
                "the map's axes must be two different parameters, got '{}' twice",
                spec.x.param
            )));
        }
        let cells = spec.x.n.saturating_mul(spec.y.n);
        if cells > CELLS_MAX {
            return Err(Error::Infeasible(format!(
                "a map has at most {CELLS_MAX} cells, got {} × {}",
                spec.x.n, spec.y.n
            )));
        }
        for axis in [&spec.x, &spec.y] {
            set_param(&mut design.clone(), &axis.param, axis.lo).map_err(|e| {
                Error::Infeasible(format!(
                    "map axis '{}': {e} (this design's map parameters: {})",
                    axis.param,
                    param_names(design).join(", ")
                ))
            })?;
        }
        Ok(Self {
            design: design.clone(),
            xs: spec.x.values(),
            ys: spec.y.values(),
            spec,
        })
    }

    pub fn spec(&self) -> &MapSpec {
        &self.spec
    }

    pub fn design(&self) -> &Design {
        &self.design
    }

    /// The x values, index i.
    pub fn xs(&self) -> &[f64] {
        &self.xs
    }

    /// The y values, index j.
    pub fn ys(&self) -> &[f64] {
        &self.ys
    }

    /// The number of cells, x.n · y.n.
    pub fn len(&self) -> usize {
        self.xs.len() * self.ys.len()
    }

    /// Never: an axis has at least one value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// (i, j) of cell `k`.
    pub fn coords(&self, k: usize) -> (usize, usize) {
        (k % self.xs.len(), k / self.xs.len())
    }

    /// The design of cell (i, j): the plan's with x = `xs[i]` and y = `ys[j]`.
    pub fn design_at(&self, i: usize, j: usize) -> Result<Design> {
        let (Some(&x), Some(&y)) = (self.xs.get(i), self.ys.get(j)) else {
            return Err(Error::Infeasible(format!(
                "cell ({i}, {j}) is outside the {} × {} map",
                self.xs.len(),
                self.ys.len()
            )));
        };
        let mut d = self.design.clone();
        set_param(&mut d, &self.spec.x.param, x)?;
        set_param(&mut d, &self.spec.y.param, y)?;
        Ok(d)
    }

    /// Cell `k`: its own design, built once, the metric on it. Depends on nothing but `k`, so
    /// any worker may compute any slice of the cells, in any order.
    pub fn cell(&self, k: usize) -> Cell {
        let (i, j) = self.coords(k);
        self.design_at(i, j)
            .and_then(|d| self.spec.metric.eval(&d))
            .map_err(|e| e.to_string())
    }

    /// The cells `ks`, one after the other (the serial path; the browser's).
    pub fn cells(&self, ks: &[usize]) -> Vec<Cell> {
        ks.iter().map(|&k| self.cell(k)).collect()
    }
}
