//! The Map view's settings (part of the shared state, so a link carries them): the two axes,
//! the metric with its frequency or band, the contour levels. Plain serde data; every field has
//! a default so links and saved states made before the map existed still read. The axes are
//! resolved against the design on use: a parameter the design has no place for is replaced by
//! the design's own default axis ([`MapSettings::resolved`]).

use resetlab_core::catalogue::Scale;
use resetlab_core::design::Design;
use resetlab_core::map::{
    get_param, param_names, param_spec, Axis, MapSpec, Metric, MetricKind, Needs, Place,
};
use resetlab_core::sim::ResetLaw;
use serde::{Deserialize, Serialize};

/// The resolutions the menu offers (cells per axis).
pub const RESOLUTIONS: [usize; 5] = [1, 8, 16, 32, 64];
/// The prediction's highest harmonic for the metrics of the closed loop (the CLI's default).
pub const MAX_HARMONIC: usize = 15;

/// One axis: a parameter by its map name over lo … hi in `n` values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MapAxisSettings {
    /// Empty: the design's default.
    pub param: String,
    pub lo: f64,
    pub hi: f64,
    pub n: usize,
    pub log: bool,
}

impl Default for MapAxisSettings {
    fn default() -> Self {
        Self {
            param: String::new(),
            lo: 0.0,
            hi: 1.0,
            n: 32,
            log: false,
        }
    }
}

/// What the Map view maps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MapSettings {
    pub x: MapAxisSettings,
    pub y: MapAxisSettings,
    /// A metric's machine name (`MetricKind::name`).
    pub metric: String,
    /// Where a metric of frequency is read (Hz).
    pub freq_hz: f64,
    /// The peak over a band instead (for the metrics that allow one).
    pub band: bool,
    pub band_lo_hz: f64,
    pub band_hi_hz: f64,
    pub band_points: usize,
    /// Contour lines at these values (the metric's unit).
    pub levels: Vec<f64>,
}

impl Default for MapSettings {
    fn default() -> Self {
        Self {
            x: MapAxisSettings::default(),
            y: MapAxisSettings::default(),
            metric: MetricKind::PhaseMarginDeg.name().into(),
            freq_hz: 10.0,
            band: false,
            band_lo_hz: 1.0,
            band_hi_hz: 1000.0,
            band_points: 50,
            levels: vec![30.0, 45.0, 60.0],
        }
    }
}

/// The value of a map parameter on `design` where it is given (not left to a rule).
pub fn current_value(design: &Design, name: &str) -> Option<f64> {
    get_param(design, name)
        .ok()
        .flatten()
        .filter(|v| v.is_finite())
}

/// The default axis of `name` on `design`: the catalogue's range and scale, widened to hold
/// the current value; without a spec a decade either side of it.
pub fn default_axis(design: &Design, name: &str, n: usize) -> MapAxisSettings {
    let now = current_value(design, name);
    let (mut lo, mut hi, mut log) = match param_spec(design, name) {
        Some(p) => (p.range.0, p.range.1, p.scale == Scale::Log),
        None => match now {
            Some(v) if v > 0.0 => (v / 10.0, v * 10.0, true),
            Some(v) => (v - 1.0, v + 1.0, false),
            None => (10.0, 1000.0, true),
        },
    };
    if let Some(v) = now {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo >= hi {
        hi = lo + 1.0;
    }
    if lo <= 0.0 {
        log = false;
    }
    MapAxisSettings {
        param: name.into(),
        lo,
        hi,
        n,
        log,
    }
}

impl MapSettings {
    /// These settings with axes the design has: a parameter it has no place for (or one the
    /// other axis took) becomes the first of its parameters not taken, with its default range;
    /// parameters with a value on the design come first (one left to a rule, as a general
    /// loop's unset `crossover_rule_hz`, would change the design at every cell and leave the
    /// marker nowhere).
    pub fn resolved(&self, design: &Design) -> MapSettings {
        let names = param_names(design);
        let valued = |n: &&String| current_value(design, n).is_some();
        let order: Vec<&String> = (names.iter().filter(valued))
            .chain(names.iter().filter(|n| !valued(n)))
            .collect();
        let mut s = self.clone();
        if !names.contains(&s.x.param) {
            let y_ok = names.contains(&s.y.param);
            let name = order.iter().find(|n| !y_ok || ***n != s.y.param);
            if let Some(name) = name {
                s.x = default_axis(design, name, s.x.n);
            }
        }
        if !names.contains(&s.y.param) || s.y.param == s.x.param {
            if let Some(name) = order.iter().find(|n| ***n != s.x.param) {
                s.y = default_axis(design, name, s.y.n);
            }
        }
        s
    }

    /// The metric chosen (phase margin for a name not known).
    pub fn kind(&self) -> MetricKind {
        MetricKind::from_name(&self.metric).unwrap_or(MetricKind::PhaseMarginDeg)
    }

    /// The core's map of these settings on `design` (resolved). An axis of one value is the
    /// design's current value (a 1 × 1 map is the design itself); `law` is the simulated
    /// metric's.
    pub fn spec(&self, design: &Design, law: ResetLaw) -> Result<MapSpec, String> {
        let s = self.resolved(design);
        let axis = |a: &MapAxisSettings| {
            let (lo, hi) = match (a.n, current_value(design, &a.param)) {
                (1, Some(v)) => (v, v),
                (1, None) => (a.lo, a.lo),
                _ => (a.lo, a.hi),
            };
            Axis::new(&a.param, lo, hi, a.n, a.log && lo > 0.0).map_err(|e| e.to_string())
        };
        let kind = s.kind();
        let place = match kind.needs() {
            Needs::Nothing => None,
            Needs::FrequencyOrBand if s.band => Some(Place::Peak {
                lo_hz: s.band_lo_hz,
                hi_hz: s.band_hi_hz,
                points: s.band_points,
            }),
            _ => Some(Place::At { hz: s.freq_hz }),
        };
        let metric = Metric::new(kind, place, MAX_HARMONIC, law).map_err(|e| e.to_string())?;
        Ok(MapSpec {
            x: axis(&s.x)?,
            y: axis(&s.y)?,
            metric,
        })
    }
}
