//! Curves thinned to a plot's pixel columns: a run of 10⁵ samples or a chattering loop's
//! thousands of resets drawn with the shapes a screen can show, within a pixel of the whole.

/// At most four points per column of equal x width (`columns` of them across the curve): the
/// first, the smallest, the largest and the last point of each keep their order, so peaks and
/// resets survive the thinning. Shorter curves are returned whole. Non-finite values are dropped.
pub fn thin(x: &[f64], y: &[f64], columns: usize) -> Vec<[f64; 2]> {
    let n = x.len().min(y.len());
    if n <= 2 * columns.max(1) {
        return whole(n, |i| [x[i], y[i]]);
    }
    thin_by(n, |i| [x[i], y[i]], (x[n - 1] - x[0]) / columns as f64)
}

/// [`thin`] of (x, y) points with columns `width` wide in x (one pixel of the plot: then the
/// thinned polyline is within a pixel of the whole curve).
pub fn thin_points(points: &[[f64; 2]], width: f64) -> Vec<[f64; 2]> {
    let n = points.len();
    let span = match (points.first(), points.last()) {
        (Some(a), Some(b)) => b[0] - a[0],
        _ => 0.0,
    };
    if !(width > 0.0 && span.is_finite()) || n as f64 <= 2.0 * span / width {
        return whole(n, |i| points[i]);
    }
    thin_by(n, |i| points[i], width)
}

/// Instants marked on one horizontal line (the resets under e(t)), at most one per column of
/// `columns` across [t0, t1]: markers closer than a column overlap exactly, so the plot looks the
/// same with a fraction of the shapes (a chattering run has thousands of resets, each marker a
/// tessellated circle). Instants outside [t0, t1] or non-finite are dropped.
pub fn thin_instants(ts: &[f64], t0: f64, t1: f64, columns: usize) -> Vec<f64> {
    let width = (t1 - t0) / columns.max(1) as f64;
    let mut out = Vec::new();
    let mut last = None;
    for &t in ts {
        if !(t.is_finite() && t >= t0 && t <= t1) {
            continue;
        }
        let col = if width > 0.0 {
            ((t - t0) / width).floor() as i64
        } else {
            0
        };
        if last != Some(col) {
            out.push(t);
            last = Some(col);
        }
    }
    out
}

fn whole(n: usize, at: impl Fn(usize) -> [f64; 2]) -> Vec<[f64; 2]> {
    (0..n)
        .map(at)
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect()
}

/// The thinning itself: points `at(0..n)` in increasing x, columns `width` wide from the first.
fn thin_by(n: usize, at: impl Fn(usize) -> [f64; 2], width: f64) -> Vec<[f64; 2]> {
    if n == 0 || width.is_nan() || width <= 0.0 {
        return whole(n, at);
    }
    let x0 = at(0)[0];
    let column = |i: usize| ((at(i)[0] - x0) / width).floor();
    let finite = |p: &[f64; 2]| p[0].is_finite() && p[1].is_finite();
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        let col = column(i);
        let (mut lo, mut hi, mut j) = (i, i, i);
        while j < n && column(j) == col {
            if at(j)[1] < at(lo)[1] {
                lo = j;
            }
            if at(j)[1] > at(hi)[1] {
                hi = j;
            }
            j += 1;
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        for k in [i, a, b, j.max(i + 1) - 1] {
            let p = at(k);
            if finite(&p) && out.last() != Some(&p) {
                out.push(p);
            }
        }
        i = j.max(i + 1);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curves::log_points;

    #[test]
    fn thinned_instants_cover_the_same_columns() {
        // 5000 resets over 1 s (chattering), 300 columns: every column that had a reset keeps
        // exactly one, the first of its own; empty columns stay empty.
        let ts: Vec<f64> = (0..5000).map(|k| (k as f64 / 5000.0).powf(1.7)).collect();
        let thin = thin_instants(&ts, 0.0, 1.0, 300);
        let col = |t: f64| ((t / (1.0 / 300.0)).floor()) as i64;
        let mut all: Vec<i64> = ts.iter().map(|&t| col(t)).collect();
        all.dedup();
        let kept: Vec<i64> = thin.iter().map(|&t| col(t)).collect();
        assert_eq!(kept, all);
        assert!(
            thin.len() <= 301 && thin.len() < ts.len() / 10,
            "{}",
            thin.len()
        );
        for t in &thin {
            let first = ts.iter().find(|&&x| col(x) == col(*t));
            assert_eq!(first, Some(t));
        }
    }

    #[test]
    fn thinning_keeps_the_extremes_and_the_ends() {
        // A sine of 10⁴ samples with one spike: thinned to 100 columns it keeps ±1 and the spike.
        let x: Vec<f64> = (0..10_000).map(|i| i as f64 * 1e-4).collect();
        let mut y: Vec<f64> = x
            .iter()
            .map(|t| (std::f64::consts::TAU * 3.0 * t).sin())
            .collect();
        y[5_432] = 7.0;
        let p = thin(&x, &y, 100);
        assert!(p.len() <= 400, "{}", p.len());
        let max = p.iter().map(|q| q[1]).fold(f64::MIN, f64::max);
        let min = p.iter().map(|q| q[1]).fold(f64::MAX, f64::min);
        assert_eq!(max, 7.0);
        assert!((min + 1.0).abs() < 1e-6, "{min}");
        assert_eq!(p[0], [0.0, 0.0]);
        assert_eq!(p.last().copied(), Some([x[9_999], y[9_999]]));
        assert!(p.windows(2).all(|w| w[0][0] <= w[1][0]));
    }

    /// Distance (px) from `q` to the segment a–b.
    fn to_segment(q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (q[0] - a[0] - t * dx).hypot(q[1] - a[1] - t * dy)
    }

    /// The largest distance, in pixels of a `w` × `h` plot showing the curve's full range,
    /// from a point of the whole curve to the thinned polyline.
    fn max_deviation_px(full: &[[f64; 2]], thinned: &[[f64; 2]], w: f64, h: f64) -> f64 {
        let (x0, x1) = (full[0][0], full[full.len() - 1][0]);
        let y0 = full.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
        let y1 = full.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        let px = |p: &[f64; 2]| [(p[0] - x0) / (x1 - x0) * w, (p[1] - y0) / (y1 - y0) * h];
        let t: Vec<[f64; 2]> = thinned.iter().map(px).collect();
        full.iter()
            .map(|p| {
                let q = px(p);
                // Segments that reach within 2 px of q in x (the polyline is ordered in x).
                let k = t.partition_point(|s| s[0] < q[0] - 2.0).saturating_sub(1);
                t[k..]
                    .windows(2)
                    .take_while(|s| s[0][0] <= q[0] + 2.0)
                    .map(|s| to_segment(q, s[0], s[1]))
                    .fold(f64::MAX, f64::min)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_thinned_frequency_curve_stays_within_a_pixel_of_the_whole_one() {
        // |G| in dB of a lightly damped resonance (ζ = 0.002 at 30 Hz: a 48 dB peak a few
        // samples wide), 0.1…1000 Hz on 20 000 log-spaced points, in a 300 × 200 px plot.
        let n = 20_000;
        let f: Vec<f64> = (0..n)
            .map(|i| 10f64.powf(-1.0 + 4.0 * i as f64 / (n - 1) as f64))
            .collect();
        let y: Vec<f64> = f
            .iter()
            .map(|f| {
                let r = f / 30.0;
                -10.0 * ((1.0 - r * r).powi(2) + (2.0 * 0.002 * r).powi(2)).log10()
            })
            .collect();
        let full = log_points(&f, &y);
        for (w, h) in [(300.0, 200.0), (1200.0, 400.0)] {
            let thinned = thin_points(&full, 4.0 / w);
            assert!(thinned.len() <= 4 * w as usize, "{}", thinned.len());
            let dev = max_deviation_px(&full, &thinned, w, h);
            assert!(dev < 1.0, "{w} px wide: {dev} px");
        }
        // The peak's height survives.
        let thinned = thin_points(&full, 4.0 / 300.0);
        let peak = thinned.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        let truth = y.iter().copied().fold(f64::MIN, f64::max);
        assert_eq!(peak, truth);
        // Nothing to thin: fewer than two points per column come back whole.
        let few: Vec<[f64; 2]> = full.iter().step_by(100).copied().collect();
        assert_eq!(thin_points(&few, 4.0 / 1000.0), few);
    }

    #[test]
    fn a_thinned_sawtooth_with_resets_stays_within_a_pixel() {
        // e(t)-like: a sine whose value jumps to 0 at every reset (k/7 s), 50 000 samples.
        let n = 50_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
        let e: Vec<f64> = t
            .iter()
            .map(|t| {
                let since = t - (t * 7.0).floor() / 7.0;
                (std::f64::consts::TAU * 3.0 * t).sin() * (1.0 - (-40.0 * since).exp())
            })
            .collect();
        let full: Vec<[f64; 2]> = t.iter().zip(&e).map(|(t, e)| [*t, *e]).collect();
        let thinned = thin(&t, &e, 500);
        assert!(thinned.len() <= 2000, "{}", thinned.len());
        let dev = max_deviation_px(&full, &thinned, 500.0, 300.0);
        assert!(dev < 1.0, "{dev} px");
    }
}
