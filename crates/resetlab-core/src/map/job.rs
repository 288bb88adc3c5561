//! The resumable map. Cells come in levels: level 0 is the lattice of every S-th index along
//! both axes (S the largest power of two below the longer axis' length), each next level halves
//! the stride and adds the cells of the finer lattice not yet computed, down to stride 1; inside
//! a level row by row. After level 0 the whole map can be drawn as blocks: cell (i, j) shown
//! with the value of the computed cell (i − i mod s, j − j mod s), s the finest complete stride
//! ([`Map::shown`]). A cell is computed once and never changes, so everything a partial map
//! holds is in the final map at the same cell.

use super::{Cell, MapPlan};
use crate::sim::Budget;

/// Where a map job stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapProgress {
    pub done: bool,
    pub cells_done: usize,
    pub cells_total: usize,
    /// cells_done / cells_total.
    pub fraction: f64,
    /// The finest stride whose lattice is complete (`None`: not even the coarsest yet).
    pub stride: Option<usize>,
    /// Cells computed by this call.
    pub steps: u64,
}

/// A map's cells, known or not yet, with the grids.
#[derive(Debug, Clone, PartialEq)]
pub struct Map {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// Row by row (`j · xs.len() + i`); `None`: not computed yet.
    pub cells: Vec<Option<Cell>>,
    /// The finest complete stride (1 when the map is complete).
    pub stride: Option<usize>,
}

impl Map {
    /// Cell (i, j) if computed.
    pub fn get(&self, i: usize, j: usize) -> Option<&Cell> {
        if i >= self.xs.len() {
            return None;
        }
        self.cells.get(j * self.xs.len() + i)?.as_ref()
    }

    /// The value of cell (i, j), if computed and it has one.
    pub fn value(&self, i: usize, j: usize) -> Option<f64> {
        self.get(i, j).and_then(|c| c.as_ref().ok().copied())
    }

    /// What to draw at (i, j) now: the cell itself if computed, else the computed corner of its
    /// block at the finest complete stride, with that corner's indices.
    pub fn shown(&self, i: usize, j: usize) -> Option<((usize, usize), &Cell)> {
        if let Some(c) = self.get(i, j) {
            return Some(((i, j), c));
        }
        let s = self.stride?;
        let (i0, j0) = (i - i % s, j - j % s);
        self.get(i0, j0).map(|c| ((i0, j0), c))
    }

    /// Every cell is computed.
    pub fn is_complete(&self) -> bool {
        self.cells.iter().all(Option::is_some)
    }
}

/// The coarsest stride of an axis pair: the largest power of two ≤ max(n_x, n_y) − 1 (1 for 1×1).
fn top_stride(nx: usize, ny: usize) -> usize {
    let m = nx.max(ny).saturating_sub(1).max(1);
    1 << (usize::BITS - 1 - m.leading_zeros())
}

/// The cells in refinement order, and where each level ends in it (with its stride).
pub fn refinement_order(nx: usize, ny: usize) -> (Vec<usize>, Vec<(usize, usize)>) {
    let mut order = Vec::with_capacity(nx * ny);
    let mut levels = Vec::new();
    let top = top_stride(nx, ny);
    let mut s = top;
    loop {
        for j in (0..ny).step_by(s) {
            for i in (0..nx).step_by(s) {
                let coarser = s < top && i % (2 * s) == 0 && j % (2 * s) == 0;
                if !coarser {
                    order.push(j * nx + i);
                }
            }
        }
        levels.push((s, order.len()));
        if s == 1 {
            break;
        }
        s /= 2;
    }
    (order, levels)
}

/// A map computed in slices: `advance` it within a budget (a unit of work is one cell), read
/// `partial()`, `finish()` it; dropping it cancels. A caller that spreads the cells over
/// workers claims them ([`MapJob::claim`]), has each worker compute [`MapPlan::cell`] and
/// stores the results ([`MapJob::insert`]).
#[derive(Debug, Clone)]
pub struct MapJob {
    plan: MapPlan,
    order: Vec<usize>,
    levels: Vec<(usize, usize)>,
    /// Cells of `order` handed out so far.
    claimed: usize,
    /// Cells of `order` known from the start without a gap.
    known: usize,
    map: Map,
}

impl MapJob {
    pub fn new(plan: MapPlan) -> Self {
        let (nx, ny) = (plan.xs().len(), plan.ys().len());
        let (order, levels) = refinement_order(nx, ny);
        let map = Map {
            xs: plan.xs().to_vec(),
            ys: plan.ys().to_vec(),
            cells: vec![None; nx * ny],
            stride: None,
        };
        Self {
            plan,
            order,
            levels,
            claimed: 0,
            known: 0,
            map,
        }
    }

    pub fn plan(&self) -> &MapPlan {
        &self.plan
    }

    /// Up to `max` cells not handed out yet, in refinement order; they are this caller's to
    /// compute and [`insert`](Self::insert).
    pub fn claim(&mut self, max: usize) -> Vec<usize> {
        let end = self.claimed.saturating_add(max).min(self.order.len());
        let ks = self.order[self.claimed..end].to_vec();
        self.claimed = end;
        ks
    }

    /// Hand out again every claimed cell not stored yet (a worker was dropped).
    pub fn unclaim(&mut self) {
        self.claimed = self.known;
    }

    /// Store cell `k` (computed by [`MapPlan::cell`]); a cell already known or out of range is
    /// left as it is.
    pub fn insert(&mut self, k: usize, cell: Cell) {
        if let Some(slot @ None) = self.map.cells.get_mut(k) {
            *slot = Some(cell);
        }
        while self.known < self.order.len() && self.map.cells[self.order[self.known]].is_some() {
            self.known += 1;
        }
        self.map.stride = self
            .levels
            .iter()
            .take_while(|(_, end)| *end <= self.known)
            .last()
            .map(|(s, _)| *s);
        self.claimed = self.claimed.max(self.known);
    }

    /// Compute cells in order until `budget` is spent ([`Budget::Steps`] counts cells; a
    /// [`Budget::Time`] is read after every cell).
    pub fn advance(&mut self, budget: Budget<'_>) -> MapProgress {
        let (limit, mut clock, seconds) = match budget {
            Budget::Steps(n) => (n, None, 0.0),
            Budget::Time { clock, seconds } => (u64::MAX, Some(clock), seconds),
            Budget::Unlimited => (u64::MAX, None, 0.0),
        };
        let start = clock.as_mut().map(|c| c());
        let mut steps = 0u64;
        while steps < limit {
            let Some(&k) = self.claim(1).first() else {
                break;
            };
            let cell = self.plan.cell(k);
            self.insert(k, cell);
            steps += 1;
            if let (Some(c), Some(t0)) = (clock.as_mut(), start) {
                if c() - t0 >= seconds {
                    break;
                }
            }
        }
        MapProgress {
            steps,
            ..self.progress()
        }
    }

    /// Compute the next `batch` cells in order on every core (rayon), the same numbers as
    /// [`advance`](Self::advance) gives them.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn advance_parallel(&mut self, batch: usize) -> MapProgress {
        let ks = self.claim(batch.max(1));
        let cells = super::parallel::cells(&self.plan, &ks);
        for (k, c) in ks.iter().zip(cells) {
            self.insert(*k, c);
        }
        MapProgress {
            steps: ks.len() as u64,
            ..self.progress()
        }
    }

    /// Where the job stands (`steps` is 0).
    pub fn progress(&self) -> MapProgress {
        let total = self.order.len();
        MapProgress {
            done: self.known == total,
            cells_done: self.map.cells.iter().filter(|c| c.is_some()).count(),
            cells_total: total,
            fraction: self.known as f64 / total.max(1) as f64,
            stride: self.map.stride,
            steps: 0,
        }
    }

    pub fn is_done(&self) -> bool {
        self.known == self.order.len()
    }

    /// The map so far (the final one once done).
    pub fn partial(&self) -> &Map {
        &self.map
    }

    /// Compute what is left (serially) and return the map.
    pub fn finish(mut self) -> Map {
        self.unclaim();
        self.advance(Budget::Unlimited);
        self.map
    }
}
