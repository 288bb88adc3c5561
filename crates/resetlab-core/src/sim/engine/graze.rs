//! The grazing search: whether the trigger q may touch zero inside a step although its end values
//! keep their sign (a cubic Hermite test on q and q̇ at both ends), and the dyadic subdivision that
//! brackets the first such touch.

use super::{sgn, Kit};

/// Grazing subdivision depth (steps of Δ/256 at the finest).
pub(super) const GRAZE_DEPTH: usize = 8;

/// Does the cubic Hermite interpolant of q (values and slopes·length at both ends) touch zero on
/// the 16 test points? `da`, `db` are the slopes times the piece length.
#[inline]
pub(super) fn suspicious(ea: f64, eb: f64, da: f64, db: f64, s_prev: i8) -> bool {
    let s = f64::from(s_prev);
    // q ≡ 0 on the piece (a zero reference into a zero gain): there is no crossing to locate, and
    // the subdivision would otherwise descend to its full depth on every step.
    if ea == 0.0 && eb == 0.0 && da == 0.0 && db == 0.0 {
        return false;
    }
    // The interpolant is ≥ min(s·ea, s·eb) − 4/27 (|da| + |db|) (the value basis is a partition
    // of unity, the slope basis is bounded by 4/27); far above zero no test point can fail.
    let lower = (s * ea).min(s * eb) - 4.0 / 27.0 * (da.abs() + db.abs());
    if lower > 1e-12 * (ea.abs() + eb.abs() + da.abs() + db.abs()) {
        return false;
    }
    (1..=16).any(|i| {
        let t = i as f64 / 16.0;
        let (t2, t3) = (t * t, t * t * t);
        let p = (2.0 * t3 - 3.0 * t2 + 1.0) * ea
            + (t3 - 2.0 * t2 + t) * da
            + (-2.0 * t3 + 3.0 * t2) * eb
            + (t3 - t2) * db;
        s * p <= 0.0
    })
}

/// The first sub-bracket [offset, offset + Δ/2^level] of the piece from za (level `level`) whose
/// end leaves the sign `s`, by the grazing subdivision (q and q̇ at both ends given; the states of
/// the midpoints are computed as needed).
#[allow(clippy::too_many_arguments)]
pub(super) fn graze(
    kit: &Kit,
    za: &[f64],
    (ea, da): (f64, f64),
    (eb, db): (f64, f64),
    s: i8,
    level: usize,
    bufs: &mut [Vec<f64>],
) -> Option<(f64, usize)> {
    if sgn(eb) != 0 && sgn(eb) != s {
        return Some((0.0, level));
    }
    let len = kit.flow.step / 2f64.powi(level as i32);
    if level >= GRAZE_DEPTH || !suspicious(ea, eb, da * len, db * len, s) {
        return None;
    }
    let (head, tail) = bufs.split_first_mut()?;
    kit.flow.dyadic(level + 1).apply(za, head);
    let zm: &[f64] = head;
    let mid = (kit.q_at(zm), kit.dq_at(zm));
    if let Some(r) = graze(kit, za, (ea, da), mid, s, level + 1, tail) {
        return Some(r);
    }
    graze(kit, zm, mid, (eb, db), s, level + 1, tail).map(|(o, l)| (o + len / 2.0, l))
}
