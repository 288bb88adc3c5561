//! The animation cursor of the time views (the element alone, the closed loop): play, pause and
//! scrub a cursor through a simulated run, slow motion in a window around one chosen reset, and
//! each reset flashing for a short wall time after the cursor passes it. The timing is pure
//! (`Motion`, `passed`, `flashing`) and tested without egui; `draw` (`controls`, `marks`,
//! `portrait`) puts it on screen.
//!
//! The flashes are decided on the run's own reset instants (`resets_s` of the simulation), never
//! on the plotted samples, so the cursor and the flashes agree with the simulated resets exactly.

use std::ops::Range;

mod draw;

pub use draw::{controls, marks, portrait, Frame};

/// How long a reset flashes after the cursor passes it, in wall seconds (whatever the speed).
pub const FLASH_WALL_S: f64 = 0.4;
/// Half the slow-motion window around the chosen reset, in periods of the reference.
pub const SLOW_HALF_WIDTH_PERIODS: f64 = 0.05;
/// The slow-motion factor's range and default: the cursor is this many times slower inside.
pub const SLOW_FACTORS: std::ops::RangeInclusive<f64> = 10.0..=50.0;
pub const SLOW_FACTOR: f64 = 20.0;

/// The cursor of one view (kept in egui's memory between frames).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cursor {
    /// Simulated time (s).
    pub t: f64,
    pub playing: bool,
    /// Periods of the reference per wall second, outside the slow-motion window.
    pub speed: f64,
    /// Slow motion around reset k (1-based, in the run's order); 0: off.
    pub slow_reset: usize,
    pub slow_factor: f64,
}

impl Default for Cursor {
    fn default() -> Self {
        Self {
            t: 0.0,
            playing: false,
            speed: 0.25,
            slow_reset: 0,
            slow_factor: SLOW_FACTOR,
        }
    }
}

/// How simulated time maps to wall time: `speed` simulated seconds per wall second, `factor`
/// times slower inside `window`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    pub speed: f64,
    pub window: Option<(f64, f64)>,
    pub factor: f64,
}

impl Motion {
    /// The motion of `cursor` through a run of reference period `period_s` with these resets.
    pub fn new(cursor: &Cursor, period_s: f64, resets_s: &[f64]) -> Self {
        Self {
            speed: (cursor.speed * period_s).max(f64::MIN_POSITIVE),
            window: slow_window(
                resets_s,
                cursor.slow_reset,
                SLOW_HALF_WIDTH_PERIODS * period_s,
            ),
            factor: cursor.slow_factor.max(1.0),
        }
    }

    /// Simulated seconds per wall second at t (the window is half-open, [a, b)).
    pub fn speed_at(&self, t: f64) -> f64 {
        match self.window {
            Some((a, b)) if t >= a && t < b => self.speed / self.factor,
            _ => self.speed,
        }
    }

    /// Where the cursor is after `wall_s` wall seconds from t: exact across the window's edges.
    pub fn advance(&self, mut t: f64, wall_s: f64) -> f64 {
        let mut left = wall_s.max(0.0);
        // At most three pieces: before, inside and after the window.
        for _ in 0..3 {
            let v = self.speed_at(t);
            let edge = match self.window {
                Some((a, _)) if t < a => a,
                Some((_, b)) if t < b => b,
                _ => f64::INFINITY,
            };
            let need = (edge - t) / v;
            if need >= left {
                return t + left * v;
            }
            t = edge;
            left -= need;
        }
        t + left * self.speed
    }

    /// The wall seconds the cursor takes from t0 to t1 ≥ t0.
    pub fn wall_between(&self, t0: f64, t1: f64) -> f64 {
        let span = (t1 - t0).max(0.0);
        let inside = match self.window {
            Some((a, b)) => (t1.min(b) - t0.max(a)).max(0.0),
            None => 0.0,
        };
        (span - inside) / self.speed + inside * self.factor / self.speed
    }
}

/// The slow-motion window around reset k (1-based; 0 or beyond the run: none).
pub fn slow_window(resets_s: &[f64], k: usize, half_width_s: f64) -> Option<(f64, f64)> {
    let r = *resets_s.get(k.checked_sub(1)?)?;
    Some((r - half_width_s, r + half_width_s))
}

/// How many resets the cursor has passed at t (those at or before t).
pub fn passed(resets_s: &[f64], t: f64) -> usize {
    resets_s.partition_point(|&r| r <= t)
}

/// The indices of the resets flashing at t: passed less than [`FLASH_WALL_S`] wall seconds ago.
pub fn flashing(resets_s: &[f64], t: f64, motion: &Motion) -> Range<usize> {
    let end = passed(resets_s, t);
    let start = resets_s[..end].partition_point(|&r| motion.wall_between(r, t) >= FLASH_WALL_S);
    start..end
}

/// Linear interpolation of a sampled series at t (the ends held).
pub fn sample_at(t_s: &[f64], y: &[f64], t: f64) -> f64 {
    let n = t_s.len().min(y.len());
    if n < 2 {
        return y.first().copied().unwrap_or(0.0);
    }
    let k = t_s[..n].partition_point(|&x| x <= t).clamp(1, n - 1);
    let (t0, t1, y0, y1) = (t_s[k - 1], t_s[k], y[k - 1], y[k]);
    if t1 > t0 {
        y0 + (y1 - y0) * ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
    } else {
        y0
    }
}

/// `y` at `t0`: the sample at or after it (at a reset, the value after the jump).
pub fn value_after(t: &[f64], y: &[f64], t0: f64) -> f64 {
    let i = t
        .partition_point(|&ti| ti < t0)
        .min(y.len().saturating_sub(1));
    y.get(i).copied().unwrap_or(0.0)
}

/// The samples of a signal with its jumps put in at their instants: each reset `resets_s[k]` adds
/// the points (t_k, before) and (t_k, after) of `sides[k]` between the samples that straddle it, so
/// the line jumps vertically at the reset instead of slanting across a sample interval.
pub fn with_jumps(t: &[f64], y: &[f64], resets_s: &[f64], sides: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let n = t.len().min(y.len());
    let mut out = Vec::with_capacity(n + 2 * sides.len());
    let mut k = 0;
    for i in 0..n {
        // A sample at or after a reset instant follows it (the simulation emits it after).
        while k < resets_s.len().min(sides.len()) && resets_s[k] <= t[i] {
            out.push([resets_s[k], sides[k][0]]);
            out.push([resets_s[k], sides[k][1]]);
            k += 1;
        }
        out.push([t[i], y[i]]);
    }
    out.retain(|p| p[1].is_finite());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion() -> Motion {
        // 1 s of simulated time per wall second, 20× slower in [1.9, 2.1).
        Motion {
            speed: 1.0,
            window: Some((1.9, 2.1)),
            factor: 20.0,
        }
    }

    #[test]
    fn the_cursor_is_slower_inside_the_window_by_its_factor() {
        let m = motion();
        // 0.05 wall seconds: 0.05 s outside, 0.0025 s inside.
        let out = m.advance(0.5, 0.05) - 0.5;
        let inside = m.advance(1.95, 0.05) - 1.95;
        assert!((out - 0.05).abs() < 1e-15);
        assert!((inside - 0.0025).abs() < 1e-15);
        assert!(out / inside >= 10.0);
        // Across the window: 1.8 → 1.9 takes 0.1 s, 1.9 → 2.1 takes 4 s, then 0.1 s more.
        assert!((m.advance(1.8, 4.2) - 2.2).abs() < 1e-12);
        assert!((m.wall_between(1.8, 2.2) - 4.2).abs() < 1e-12);
        // advance and wall_between are inverse of each other.
        for &(t0, w) in &[(0.0, 1.0), (1.85, 0.3), (2.0, 3.0), (2.05, 0.01)] {
            let t1 = m.advance(t0, w);
            assert!((m.wall_between(t0, t1) - w).abs() < 1e-12, "{t0} {w}");
        }
    }

    #[test]
    fn a_reset_flashes_from_its_instant_for_the_flash_wall_time() {
        // Resets at k/2 s; 1 s per wall second outside any window: each flashes for 0.4 s.
        let resets: Vec<f64> = (1..=6).map(|k| k as f64 / 2.0).collect();
        let m = Motion {
            speed: 1.0,
            window: None,
            factor: 20.0,
        };
        assert_eq!(flashing(&resets, 1.5 - 1e-9, &m), 2..2);
        assert_eq!(flashing(&resets, 1.5, &m), 2..3);
        assert_eq!(flashing(&resets, 1.5 + 0.399, &m), 2..3);
        assert_eq!(flashing(&resets, 1.5 + 0.401, &m), 3..3);
        assert_eq!(passed(&resets, 1.5 + 0.401), 3);
        // In slow motion the same wall time covers 20× less simulated time.
        let slow = Motion {
            window: Some((1.4, 1.6)),
            ..m
        };
        assert_eq!(flashing(&resets, 1.5 + 0.019, &slow), 2..3);
        assert_eq!(flashing(&resets, 1.5 + 0.021, &slow), 3..3);
        // A burst of resets closer than the flash: all flash together.
        let burst = [1.0, 1.0 + 1e-6, 1.0 + 2e-6];
        assert_eq!(flashing(&burst, 1.1, &m), 0..3);
    }

    #[test]
    fn the_slow_window_is_around_the_chosen_reset() {
        let resets = [0.25, 0.75];
        assert_eq!(slow_window(&resets, 0, 0.01), None);
        assert_eq!(slow_window(&resets, 3, 0.01), None);
        assert_eq!(slow_window(&resets, 2, 0.25), Some((0.5, 1.0)));
        let c = Cursor {
            speed: 0.5,
            slow_reset: 1,
            ..Cursor::default()
        };
        // Period 2 s: 1 s per wall second, the window ±0.1 s around 0.25 s.
        let m = Motion::new(&c, 2.0, &resets);
        assert_eq!(m.speed, 1.0);
        let (a, b) = m.window.unwrap();
        assert!((a - 0.15).abs() < 1e-15 && (b - 0.35).abs() < 1e-15);
    }

    #[test]
    fn jumps_go_in_at_their_instants_between_the_samples() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let y = [0.0, 1.0, 0.5, 1.5];
        let pts = with_jumps(&t, &y, &[1.5, 3.0], &[[1.2, 0.2], [1.4, 0.4]]);
        let want = [
            [0.0, 0.0],
            [1.0, 1.0],
            [1.5, 1.2],
            [1.5, 0.2],
            [2.0, 0.5],
            [3.0, 1.4],
            [3.0, 0.4],
            [3.0, 1.5],
        ];
        assert_eq!(pts, want);
        // Without recorded sides (no element) the samples alone.
        assert_eq!(with_jumps(&t, &y, &[1.5], &[]).len(), 4);
    }

    #[test]
    fn samples_are_interpolated_linearly() {
        let t = [0.0, 1.0, 2.0];
        let y = [0.0, 10.0, -10.0];
        assert_eq!(sample_at(&t, &y, 0.25), 2.5);
        assert_eq!(sample_at(&t, &y, 1.5), 0.0);
        assert_eq!(sample_at(&t, &y, 3.0), -10.0);
        assert_eq!(sample_at(&t, &y, -1.0), 0.0);
        assert_eq!(sample_at(&[], &[], 1.0), 0.0);
    }
}
