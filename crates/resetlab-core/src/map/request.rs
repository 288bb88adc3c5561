//! A map in plain data: what a link, a file or a browser's web worker carries ([`MapRequest`]),
//! and the messages that hand a worker a batch of cells and bring their values back
//! ([`CellBatch`], [`CellResults`]). A worker that rebuilds the plan from the same request and
//! design computes every cell exactly as the page's own plan would (`MapPlan::cells`), and a
//! JSON round trip of a finite f64 is exact, so a map is the same whichever computed its cells.

use serde::{Deserialize, Serialize};

use super::{Axis, Cell, MapPlan, MapSpec, Metric, MetricKind, Place};
use crate::design::Design;
use crate::error::Result;
use crate::sim::ResetLaw;

/// One axis in plain data (checked by [`Axis::new`] when the plan is made).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisRequest {
    pub param: String,
    pub lo: f64,
    pub hi: f64,
    pub n: usize,
    #[serde(default)]
    pub log: bool,
}

/// A map in plain data: the axes, the metric by its name, where it is read (a frequency or a
/// band's peak), the prediction's N and the simulated law (the CLI's forms).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapRequest {
    pub x: AxisRequest,
    pub y: AxisRequest,
    pub metric: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_hz: Option<f64>,
    /// [lo, hi] (Hz): the peak over `points` log-spaced frequencies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_hz: Option<[f64; 2]>,
    #[serde(default = "default_points")]
    pub points: usize,
    #[serde(default = "default_max_harmonic")]
    pub max_harmonic: usize,
    /// `exact`, `dwell:S`, `sampled:HZ` or `two-reset` (for `simulated_rms`).
    #[serde(default = "default_law")]
    pub law: String,
}

fn default_points() -> usize {
    200
}

fn default_max_harmonic() -> usize {
    crate::hosisf::DEFAULT_MAX_HARMONIC
}

fn default_law() -> String {
    "exact".into()
}

impl MapRequest {
    /// The plain form of a checked map (its [`spec`](Self::spec) is that map again).
    pub fn of(spec: &MapSpec) -> Self {
        let axis = |a: &Axis| AxisRequest {
            param: a.param.clone(),
            lo: a.lo,
            hi: a.hi,
            n: a.n,
            log: a.log,
        };
        let m = &spec.metric;
        let (at_hz, band_hz, points) = match m.place {
            Some(Place::At { hz }) => (Some(hz), None, default_points()),
            Some(Place::Peak {
                lo_hz,
                hi_hz,
                points,
            }) => (None, Some([lo_hz, hi_hz]), points),
            None => (None, None, default_points()),
        };
        Self {
            x: axis(&spec.x),
            y: axis(&spec.y),
            metric: m.kind.name().to_string(),
            at_hz,
            band_hz,
            points,
            max_harmonic: m.max_harmonic,
            law: m.law.label(),
        }
    }

    /// The checked axes and metric.
    pub fn spec(&self) -> Result<MapSpec> {
        let axis = |a: &AxisRequest| Axis::new(&a.param, a.lo, a.hi, a.n, a.log);
        let place = match (self.at_hz, self.band_hz) {
            (Some(hz), _) => Some(Place::At { hz }),
            (None, Some([lo_hz, hi_hz])) => Some(Place::Peak {
                lo_hz,
                hi_hz,
                points: self.points,
            }),
            (None, None) => None,
        };
        Ok(MapSpec {
            x: axis(&self.x)?,
            y: axis(&self.y)?,
            metric: Metric::new(
                MetricKind::from_name(&self.metric)?,
                place,
                self.max_harmonic,
                ResetLaw::parse(&self.law)?,
            )?,
        })
    }

    /// The plan of this map over `design`.
    pub fn plan(&self, design: &Design) -> Result<MapPlan> {
        MapPlan::new(design, self.spec()?)
    }
}

/// Cells `cells` (indices k = j·n_x + i) of the map `map` over `design`, for a worker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellBatch {
    /// The request this batch belongs to (a reply to an older one is dropped).
    pub id: u64,
    pub design: Design,
    pub map: MapRequest,
    pub cells: Vec<usize>,
}

/// A batch's cells: (k, value) or (k, reason); or why the plan could not be made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellResults {
    pub id: u64,
    pub cells: Vec<CellResult>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellResult {
    pub k: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl CellResult {
    pub fn cell(&self) -> Cell {
        match (self.value, &self.reason) {
            (Some(v), _) => Ok(v),
            (None, Some(r)) => Err(r.clone()),
            (None, None) => Err("no value".into()),
        }
    }
}

impl CellBatch {
    /// What a worker does with a batch: the plan from the request, then every cell of it.
    pub fn compute(&self) -> CellResults {
        match self.map.plan(&self.design) {
            Err(e) => CellResults {
                id: self.id,
                cells: Vec::new(),
                error: Some(e.to_string()),
            },
            Ok(plan) => CellResults {
                id: self.id,
                cells: self
                    .cells
                    .iter()
                    .zip(plan.cells(&self.cells))
                    .map(|(&k, c)| match c {
                        Ok(v) => CellResult {
                            k,
                            value: Some(v),
                            reason: None,
                        },
                        Err(r) => CellResult {
                            k,
                            value: None,
                            reason: Some(r),
                        },
                    })
                    .collect(),
                error: None,
            },
        }
    }
}
