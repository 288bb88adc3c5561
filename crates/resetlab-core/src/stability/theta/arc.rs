//! The geometry of θ_N's test: angles on the toolbox's branch, the smallest arc of the circle
//! holding a set of angles (the branch-free test), the summary of a sample, and the refinement of
//! the arc's ends between the grid's points.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::solve::{self, Goal};

/// The angles of a sample, summarised (degrees; frequencies in rad/s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThetaSummary {
    /// min and max θ_N on the branch [−90°, 270°), and max − min (the toolbox's spread).
    pub min_deg: f64,
    pub max_deg: f64,
    pub spread_deg: f64,
    /// The toolbox's test: spread < 180° and every angle in (−90°, 180°) or every one in (0°, 270°).
    pub toolbox_test: bool,
    /// The smallest arc of the circle that holds every angle (branch-free), and where it starts
    /// (on the branch; it runs counter-clockwise for `arc_deg`).
    pub arc_deg: f64,
    pub arc_start_deg: f64,
    /// The frequency whose N points farthest from the mean direction of all N/|N| (when the test
    /// holds, an end of the smallest arc): where the condition is closest to failing, or fails.
    pub worst_freq: f64,
}

/// An angle (radians) in degrees on the toolbox's branch [−90°, 270°).
pub fn on_branch(rad: f64) -> f64 {
    let d = rad.to_degrees();
    if d < -90.0 {
        d + 360.0
    } else if d >= 270.0 {
        d - 360.0
    } else {
        d
    }
}

/// The smallest arc of the circle holding every angle (degrees, any branch): (its length, where
/// it starts in [0°, 360°)). It is 360° minus the largest gap between the sorted angles.
pub fn smallest_arc(deg: &[f64]) -> (f64, f64) {
    let mut a: Vec<f64> = deg.iter().map(|d| d.rem_euclid(360.0)).collect();
    a.sort_by(f64::total_cmp);
    let Some(&first) = a.first() else {
        return (0.0, 0.0);
    };
    // The gap that wraps from the last angle to the first, then the others.
    let (mut gap, mut start) = (first + 360.0 - a[a.len() - 1], first);
    for w in a.windows(2) {
        if w[1] - w[0] > gap {
            gap = w[1] - w[0];
            start = w[1];
        }
    }
    (360.0 - gap, start)
}

/// The summary of finite angles `deg` (on the branch) at `freq`.
pub(super) fn summarise(freq: &[f64], deg: &[f64]) -> ThetaSummary {
    let (min, max) = deg
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    let spread = max - min;
    let within = |lo: f64, hi: f64| deg.iter().all(|&d| d > lo && d < hi);
    let toolbox_test = spread < 180.0 && (within(-90.0, 180.0) || within(0.0, 270.0));
    let (arc, start) = smallest_arc(deg);
    let (mx, my) = deg.iter().fold((0.0, 0.0), |(x, y), d| {
        let r = d.to_radians();
        (x + r.cos(), y + r.sin())
    });
    let worst = if mx.hypot(my) > 1e-9 * deg.len() as f64 {
        let mean = my.atan2(mx).to_degrees();
        let off = |d: f64| (d - mean + 180.0).rem_euclid(360.0) - 180.0;
        (0..deg.len()).max_by(|&i, &j| off(deg[i]).abs().total_cmp(&off(deg[j]).abs()))
    } else {
        (0..deg.len()).find(|&i| deg[i].rem_euclid(360.0) == start)
    };
    ThetaSummary {
        min_deg: min,
        max_deg: max,
        spread_deg: spread,
        toolbox_test,
        arc_deg: arc,
        arc_start_deg: on_branch(start.to_radians()),
        worst_freq: worst.map_or(f64::NAN, |i| freq[i]),
    }
}

/// Golden-section steps refining an end of the arc: the bracket of two grid cells shrinks by
/// 0.618⁴⁰ ≈ 4·10⁻⁹.
pub const THETA_REFINE: usize = 40;

/// The arc's ends between the grid's points: where the sample `deg` (finite, on the branch, at
/// the increasing `freq`, rad/s) is most off the arc's centre to either side at an interior point,
/// golden-section search on ln ω over its two neighbouring cells finds the extreme of `theta`
/// there. Returns the points found (ω, θ_N); an end at the grid's first or last point is kept
/// as it is, and a search that meets a non-finite N adds nothing.
pub(super) fn refine_ends(
    freq: &[f64],
    deg: &[f64],
    theta: impl Fn(f64) -> Option<f64>,
) -> Vec<(f64, f64)> {
    let (arc, start) = smallest_arc(deg);
    let centre = start + arc / 2.0;
    let off = |d: f64| (d - centre + 180.0).rem_euclid(360.0) - 180.0;
    let by_off = |i: &usize, j: &usize| off(deg[*i]).total_cmp(&off(deg[*j]));
    let n = deg.len();
    let ends = [
        ((0..n).min_by(by_off), Goal::Min),
        ((0..n).max_by(by_off), Goal::Max),
    ];
    let mut found = Vec::new();
    for (i, goal) in ends {
        let Some(i) = i.filter(|&i| i > 0 && i + 1 < n) else {
            continue;
        };
        let f = |x: f64| -> Result<f64> {
            theta(x.exp()).map(off).ok_or_else(|| {
                crate::Error::Infeasible("N is not finite inside the bracket".into())
            })
        };
        let (lo, hi) = (freq[i - 1].ln(), freq[i + 1].ln());
        if let Ok(m) = solve::golden(f, lo, hi, goal, 0.0, THETA_REFINE) {
            let w = m.x.exp();
            if let Some(t) = theta(w) {
                found.push((w, t));
            }
        }
    }
    found
}
