//! The sample of θ_N between a grid's points. N(ω) is continuous, so the angles it takes on a cell
//! of the grid form one arc — but two samples alone do not say which way round the circle it
//! runs: where N passes close to the origin θ_N turns by up to 180° within a small fraction of a
//! cell. A cell whose two angles differ by more than [`THETA_MAX_STEP_DEG`] is bisected in ln ω
//! until every step is below it; a step that stays wider after [`THETA_MAX_DEPTH`] bisections
//! (N passes through the origin, or within rounding of it) is reported, as is a sample where N is
//! not finite.

/// Widest step of θ_N between neighbouring samples (degrees) that is taken to be the short way.
pub const THETA_MAX_STEP_DEG: f64 = 5.0;
/// Most bisections of one grid cell (it shrinks by 2⁻³⁰).
pub const THETA_MAX_DEPTH: usize = 30;
/// Most points the bisections may add to one grid.
pub const THETA_MAX_ADDED: usize = 100_000;

/// The signed difference b − a of two angles (degrees), in (−180°, 180°].
pub(super) fn step(a: f64, b: f64) -> f64 {
    let d = (b - a).rem_euclid(360.0);
    if d > 180.0 {
        d - 360.0
    } else {
        d
    }
}

/// What the bisections found that the test cannot pass: where (rad/s), and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Unresolved {
    /// θ_N still turns by more than the step between two samples this close (ω, step in °).
    Turn(f64, f64),
    /// The bisections met their budget at ω.
    Budget(f64),
}

/// The grid `freq` (rad/s, increasing) with θ_N `theta` there, and the points bisection adds
/// (`theta_at` evaluates θ_N; `None` where N is zero or not finite), in order; and the first thing
/// unresolved, if any. A cell with a `None` end is not bisected.
pub(super) fn resolve(
    freq: &[f64],
    theta: &[Option<f64>],
    theta_at: impl Fn(f64) -> Option<f64>,
) -> (Vec<f64>, Vec<Option<f64>>, Option<Unresolved>) {
    let (mut ws, mut ts) = (
        Vec::with_capacity(freq.len()),
        Vec::with_capacity(freq.len()),
    );
    let mut unresolved = None;
    let mut added = 0;
    for (k, (&w0, &t0)) in freq.iter().zip(theta).enumerate() {
        ws.push(w0);
        ts.push(t0);
        let (Some(&w1), Some(&Some(t1))) = (freq.get(k + 1), theta.get(k + 1)) else {
            continue;
        };
        let Some(t0) = t0 else {
            continue;
        };
        let mut stack = vec![(w0, t0, w1, t1, 0usize)];
        while let Some((a, ta, b, tb, depth)) = stack.pop() {
            let d = step(ta, tb);
            if d.abs() <= THETA_MAX_STEP_DEG {
                continue;
            }
            let mid = (a * b).sqrt();
            if depth >= THETA_MAX_DEPTH || added >= THETA_MAX_ADDED {
                unresolved.get_or_insert(if depth >= THETA_MAX_DEPTH {
                    Unresolved::Turn(mid, d)
                } else {
                    Unresolved::Budget(mid)
                });
                continue;
            }
            added += 1;
            let Some(tm) = theta_at(mid) else {
                // N vanishes or is not finite inside the cell: record it, bisect no further.
                ws.push(mid);
                ts.push(None);
                continue;
            };
            ws.push(mid);
            ts.push(Some(tm));
            stack.push((mid, tm, b, tb, depth + 1));
            stack.push((a, ta, mid, tm, depth + 1));
        }
    }
    // The bisections add each cell's points out of order: sort by frequency.
    let mut order: Vec<usize> = (0..ws.len()).collect();
    order.sort_by(|&i, &j| ws[i].total_cmp(&ws[j]));
    let ws_sorted = order.iter().map(|&i| ws[i]).collect();
    let ts_sorted = order.iter().map(|&i| ts[i]).collect();
    (ws_sorted, ts_sorted, unresolved)
}
