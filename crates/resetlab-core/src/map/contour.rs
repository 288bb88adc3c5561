//! Contour lines of a map by marching squares: the level set z = `level` of a field sampled on a
//! grid, as straight segments, each crossing of a grid edge placed by linear interpolation
//! between the edge's two samples. A square with a corner that has no value draws nothing (a
//! failed cell is not guessed at). Pure numerics: the app draws the segments.

/// Segments of the level set `level` of `z` on the grid `xs` × `ys` (z row by row,
/// `z[j · xs.len() + i]` at (`xs[i]`, `ys[j]`), `None` where there is no value). A corner counts as
/// above when z ≥ level. A saddle (two opposite corners above) is split by the square's mean.
pub fn contour(xs: &[f64], ys: &[f64], z: &[Option<f64>], level: f64) -> Vec<[[f64; 2]; 2]> {
    let (nx, ny) = (xs.len(), ys.len());
    let mut out = Vec::new();
    if nx < 2 || ny < 2 || z.len() != nx * ny || !level.is_finite() {
        return out;
    }
    let at = |i: usize, j: usize| z[j * nx + i].filter(|v| v.is_finite());
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            // Corners counter-clockwise from the lower left: (i, j), (i+1, j), (i+1, j+1), (i, j+1).
            let (Some(a), Some(b), Some(c), Some(d)) =
                (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1))
            else {
                continue;
            };
            let p = [
                [xs[i], ys[j]],
                [xs[i + 1], ys[j]],
                [xs[i + 1], ys[j + 1]],
                [xs[i], ys[j + 1]],
            ];
            let v = [a, b, c, d];
            let above = v.map(|x| x >= level);
            // The crossing on edge e (from corner e to corner e + 1), when its ends differ.
            let cross = |e: usize| -> Option<[f64; 2]> {
                let (k, l) = (e, (e + 1) % 4);
                if above[k] == above[l] {
                    return None;
                }
                let t = (level - v[k]) / (v[l] - v[k]);
                Some([
                    p[k][0] + t * (p[l][0] - p[k][0]),
                    p[k][1] + t * (p[l][1] - p[k][1]),
                ])
            };
            let edges: Vec<(usize, [f64; 2])> =
                (0..4).filter_map(|e| cross(e).map(|q| (e, q))).collect();
            match edges.as_slice() {
                [(_, q0), (_, q1)] => out.push([*q0, *q1]),
                [(_, q0), (_, q1), (_, q2), (_, q3)] => {
                    // A saddle: corners 0 and 2 above (or 1 and 3). Where the mean is on the
                    // side of corner 0, corner 0's region joins across the centre.
                    let centre_above = (a + b + c + d) / 4.0 >= level;
                    if centre_above == above[0] {
                        // Corner 1 and corner 3 are cut off: edges (0,1) with (1,2), (2,3) with (3,0).
                        out.push([*q0, *q1]);
                        out.push([*q2, *q3]);
                    } else {
                        // Corner 0 and corner 2 are cut off: edges (3,0) with (0,1), (1,2) with (2,3).
                        out.push([*q3, *q0]);
                        out.push([*q1, *q2]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::contour;

    fn grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    }

    fn field(xs: &[f64], ys: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<Option<f64>> {
        ys.iter()
            .flat_map(|&y| xs.iter().map(move |&x| (x, y)))
            .map(|(x, y)| Some(f(x, y)))
            .collect()
    }

    #[test]
    fn a_circles_level_set_lies_on_the_circle_and_has_its_length() {
        // z = x² + y², level r²: the circle of radius r. Each crossing interpolates z linearly
        // along an edge of length h, so it is off the circle by at most about h²/(8r).
        let (n, r) = (81, 0.7);
        let xs = grid(n, -1.0, 1.0);
        let ys = grid(n, -1.2, 1.0);
        let z = field(&xs, &ys, |x, y| x * x + y * y);
        let segs = contour(&xs, &ys, &z, r * r);
        assert!(!segs.is_empty());
        let h = 2.2 / (n - 1) as f64;
        let mut length = 0.0;
        for [a, b] in &segs {
            for q in [a, b] {
                let d = q[0].hypot(q[1]);
                assert!((d - r).abs() < h * h / r, "point at distance {d}, not {r}");
            }
            length += (a[0] - b[0]).hypot(a[1] - b[1]);
        }
        let circumference = 2.0 * std::f64::consts::PI * r;
        assert!(
            (length - circumference).abs() < 0.005 * circumference,
            "length {length} vs {circumference}"
        );
    }

    #[test]
    fn a_plane_gives_a_straight_line_exactly_where_it_crosses() {
        // z = x: level 0.25 crosses every row at x = 0.25 (linear interpolation is exact).
        let xs = grid(5, 0.0, 1.0);
        let ys = grid(4, 0.0, 3.0);
        let z = field(&xs, &ys, |x, _| x);
        let segs = contour(&xs, &ys, &z, 0.25);
        assert_eq!(segs.len(), 3);
        for [a, b] in segs {
            assert_eq!(a[0], 0.25);
            assert_eq!(b[0], 0.25);
            assert_eq!((a[1] - b[1]).abs(), 1.0);
        }
    }

    #[test]
    fn missing_corners_flat_fields_and_levels_outside_draw_nothing() {
        let xs = grid(3, 0.0, 1.0);
        let ys = grid(3, 0.0, 1.0);
        let flat = vec![Some(1.0); 9];
        assert!(contour(&xs, &ys, &flat, 0.5).is_empty());
        assert!(contour(&xs, &ys, &flat, 2.0).is_empty());
        let mut z = field(&xs, &ys, |x, _| x);
        assert_eq!(contour(&xs, &ys, &z, 0.25).len(), 2);
        z[0] = None; // the lower-left square has no value at a corner
        assert_eq!(contour(&xs, &ys, &z, 0.25).len(), 1);
        assert!(contour(&xs[..1], &ys, &z[..3], 0.25).is_empty());
        assert!(contour(&xs, &ys, &z, f64::NAN).is_empty());
    }

    #[test]
    fn a_saddle_is_split_by_the_mean() {
        let xs = [0.0, 1.0];
        let ys = [0.0, 1.0];
        // Corners 0 and 2 high: mean 0.5 above 0.4, so they join and 1 and 3 are cut off.
        let z = [Some(1.0), Some(0.0), Some(1.0), Some(0.0)];
        let z = [z[0], z[1], z[3], z[2]]; // row by row: (0,0), (1,0), (0,1), (1,1)
        let segs = contour(&xs, &ys, &z, 0.4);
        assert_eq!(segs.len(), 2);
        // Each segment cuts one of the low corners (1,0) and (0,1) off.
        for [a, b] in segs {
            let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
            assert!((mid[0] - 0.5).abs() > 0.2 && (mid[1] - 0.5).abs() > 0.2);
        }
    }
}
