//! Real periodic signals given by their harmonics, v(θ) = Σ_k |c_k| sin(n_k θ + ∠c_k) with θ = ωt
//! (the HOSIDF convention), and the two questions the closed-loop analysis asks of them: the
//! maximum of |v| over a period and the number of zero crossings per period.
//!
//! Both are answered exactly (to rounding), not by dense sampling: a modest phase grid is refined
//! cell by cell with rigorous derivative bounds B_j = Σ n_k^j |c_k| ≥ max|v^(j)|. A cell is
//! dropped when a Taylor bound shows it cannot beat the best value found, or cannot hold an
//! extremum (resp. a crossing); a cell with exactly one extremum is finished by safeguarded Newton
//! on v′; anything else is bisected.

use std::f64::consts::PI;

use num_complex::Complex64;

/// Relative tolerance of the maximum: a cell whose bound exceeds the best value by less is dropped.
const MAX_TOL: f64 = 1e-14;
/// Bisection depth limit: cells of 2π/M·2⁻⁴⁰ are far below any meaningful phase.
const MAX_DEPTH: u32 = 40;

/// Uniform phase grids θ_i = 2πi/M (a few sizes M) with sin(n_k θ_i), cos(n_k θ_i) tabulated,
/// shared by every frequency of a sweep: the grid lives in θ = ωt, so it does not depend on ω.
/// Each signal uses the coarsest grid on which the bounds settle nearly every cell at once.
#[derive(Debug, Clone)]
pub(crate) struct PhaseGrid {
    orders: Vec<usize>,
    levels: Vec<Level>,
    /// The level of the last `fill`.
    cur: usize,
    /// v on the current grid.
    v: Vec<f64>,
}

#[derive(Debug, Clone)]
struct Level {
    m: usize,
    /// sin and cos, harmonic-major: [k·M + i], so that filling runs along contiguous points.
    sin: Vec<f64>,
    cos: Vec<f64>,
    /// θ_i for i = 0 … M (θ_M = 2π closes the period).
    theta: Vec<f64>,
}

impl Level {
    fn new(orders: &[usize], m: usize) -> Self {
        let mut sin = Vec::with_capacity(m * orders.len());
        let mut cos = Vec::with_capacity(m * orders.len());
        for &n in orders {
            for i in 0..m {
                // Exact reduction: n θ_i = 2π (n·i mod M)/M.
                let (s, c) = (2.0 * PI * ((n * i) % m) as f64 / m as f64).sin_cos();
                sin.push(s);
                cos.push(c);
            }
        }
        Self {
            m,
            sin,
            cos,
            theta: (0..=m).map(|i| 2.0 * PI * i as f64 / m as f64).collect(),
        }
    }
}

impl PhaseGrid {
    pub(crate) fn new(orders: &[usize]) -> Self {
        let top = orders.iter().copied().max().unwrap_or(1);
        // 16, 24, 32, 48, … up to four points per period of the highest harmonic.
        let mut sizes = vec![16usize, 24];
        while sizes[sizes.len() - 2] < 4 * top + 4 {
            let next = 2 * sizes[sizes.len() - 2];
            sizes.push(next);
        }
        let levels: Vec<Level> = sizes.iter().map(|&m| Level::new(orders, m)).collect();
        let most = levels.last().map_or(16, |l| l.m);
        Self {
            orders: orders.to_vec(),
            levels,
            cur: 0,
            v: vec![0.0; most],
        }
    }

    fn level(&self) -> &Level {
        &self.levels[self.cur]
    }

    /// Choose the grid for `coeffs` and tabulate v on it. The first cell tests use v alone, with
    /// slack min(B₁h/2, B₂h²/8) (see `interp_bound`); the grid is the coarsest on which that slack
    /// is about 1 % of A = √(Σ|c_k|²/2) ≤ max|v|, the RMS.
    fn fill(&mut self, coeffs: &[Complex64], b: [f64; 3]) {
        let a = (coeffs.iter().map(|c| c.norm_sqr()).sum::<f64>() / 2.0).sqrt();
        let h = (0.02 * a / b[0]).max((0.08 * a / b[1]).sqrt());
        let want = if h > 0.0 { 2.0 * PI / h } else { 0.0 };
        self.cur = self
            .levels
            .iter()
            .position(|l| l.m as f64 >= want)
            .unwrap_or(self.levels.len() - 1);
        let lv = &self.levels[self.cur];
        let m = lv.m;
        let v = &mut self.v[..m];
        v.iter_mut().for_each(|x| *x = 0.0);
        for (k, c) in coeffs.iter().enumerate() {
            let (a, b) = (c.re, c.im);
            let (sn, cs) = (&lv.sin[k * m..(k + 1) * m], &lv.cos[k * m..(k + 1) * m]);
            for i in 0..m {
                v[i] += a * sn[i] + b * cs[i];
            }
        }
    }

    /// Grid point i ≤ M (M is point 0 one period on), with v′ and v″ computed here: most cells
    /// are settled by v alone.
    fn end(&self, coeffs: &[Complex64], i: usize) -> End {
        let lv = self.level();
        let m = lv.m;
        let j = if i == m { 0 } else { i };
        let (mut d, mut dd) = (0.0, 0.0);
        for (k, (&n, c)) in self.orders.iter().zip(coeffs).enumerate() {
            let n = n as f64;
            let (sn, cs) = (lv.sin[k * m + j], lv.cos[k * m + j]);
            d += n * (c.re * cs - c.im * sn);
            dd -= n * n * (c.re * sn + c.im * cs);
        }
        End {
            th: lv.theta[i],
            v: [self.v[j], d, dd],
        }
    }
}

/// v, v′, v″ at phase θ: powers of e^{jθ} by multiplication (one sin_cos per call).
pub(super) fn eval3(orders: &[usize], coeffs: &[Complex64], theta: f64) -> (f64, f64, f64) {
    let (s1, c1) = theta.sin_cos();
    let z = Complex64::new(c1, s1);
    // Odd harmonics step by z² (one complex product per harmonic).
    let z2 = z * z;
    let mut p = 0usize;
    let mut zp = Complex64::new(1.0, 0.0);
    let (mut v, mut d, mut dd) = (0.0, 0.0, 0.0);
    for (&n, c) in orders.iter().zip(coeffs) {
        zp *= match n - p {
            1 => z,
            2 => z2,
            gap => z.powu(gap as u32),
        };
        p = n;
        let nf = n as f64;
        // |c| sin(nθ + ∠c) = Re c · sin nθ + Im c · cos nθ.
        let term = c.re * zp.im + c.im * zp.re;
        v += term;
        d += nf * (c.re * zp.re - c.im * zp.im);
        dd -= nf * nf * term;
    }
    (v, d, dd)
}

/// B_j = Σ n_k^j |c_k| for j = 1, 2, 3: bounds on |v′|, |v″|, |v‴|.
fn bounds(orders: &[usize], coeffs: &[Complex64]) -> [f64; 3] {
    let mut b = [0.0; 3];
    for (&n, c) in orders.iter().zip(coeffs) {
        // |c| without hypot's care: these magnitudes are far from overflow.
        let (n, a) = (n as f64, c.norm_sqr().sqrt());
        b[0] += n * a;
        b[1] += n * n * a;
        b[2] += n * n * n * a;
    }
    b
}

/// Slack of v on a cell of width h from its end values alone: |v| exceeds max(|v_a|, |v_b|) by
/// at most B₂h²/8 (the linear interpolant's error), and (|v_a| + |v_b|)/2 by at most B₁h/2.
fn interp_slack(b: [f64; 3], h: f64) -> (f64, f64) {
    (0.125 * b[1] * h * h, 0.5 * b[0] * h)
}

/// Whether |v| on a cell can exceed `best`, judged from the end values alone.
fn may_exceed(va: f64, vb: f64, slack: (f64, f64), best: f64) -> bool {
    let (va, vb) = (va.abs(), vb.abs());
    let bound = (va.max(vb) + slack.0).min(0.5 * (va + vb) + slack.1);
    bound > best * (1.0 + MAX_TOL)
}

/// Whether v may vanish inside a cell, judged from the end values alone: not if both ends have
/// the same sign and either min(|v_a|, |v_b|) > B₂h²/8 (interpolation error) or
/// |v_a| + |v_b| > B₁h (|v′| ≤ B₁).
fn may_cross(va: f64, vb: f64, slack: (f64, f64)) -> bool {
    if (va > 0.0) != (vb > 0.0) {
        return true;
    }
    let (va, vb) = (va.abs(), vb.abs());
    va.min(vb) <= slack.0 && va + vb <= 2.0 * slack.1
}

/// max over t ∈ [0, h] of |f + d t + s t²/2|.
fn quad_max(f: f64, d: f64, s: f64, h: f64) -> f64 {
    let q = |t: f64| (f + d * t + 0.5 * s * t * t).abs();
    let mut m = q(0.0).max(q(h));
    if s != 0.0 {
        let t = -d / s;
        if t > 0.0 && t < h {
            m = m.max(q(t));
        }
    }
    m
}

#[derive(Clone, Copy)]
struct End {
    th: f64,
    v: [f64; 3],
}

struct MaxSearch<'a> {
    orders: &'a [usize],
    coeffs: &'a [Complex64],
    b: [f64; 3],
    best: f64,
}

impl MaxSearch<'_> {
    fn end(&mut self, th: f64) -> End {
        let (v, d, dd) = eval3(self.orders, self.coeffs, th);
        self.best = self.best.max(v.abs());
        End { th, v: [v, d, dd] }
    }

    fn cell(&mut self, a: End, b: End, depth: u32) {
        let h = b.th - a.th;
        let [_, b2, b3] = self.b;
        if !may_exceed(a.v[0], b.v[0], interp_slack(self.b, h), self.best) {
            return;
        }
        // Second-order Taylor bound from each end (the remainder is ≤ B₃h³/6).
        let rem = b3 * h * h * h / 6.0;
        let ua = quad_max(a.v[0], a.v[1], a.v[2], h) + rem;
        let ub = quad_max(b.v[0], -b.v[1], b.v[2], h) + rem;
        if ua.min(ub) <= self.best * (1.0 + MAX_TOL) {
            return;
        }
        let (da, db) = (a.v[1], b.v[1]);
        if da * db > 0.0 && da.abs() + db.abs() > b2 * h {
            // v′ cannot vanish inside (|v″| ≤ B₂): v is monotone, its ends are counted.
            return;
        }
        if da * db < 0.0 && a.v[2] * b.v[2] > 0.0 && a.v[2].abs() + b.v[2].abs() > b3 * h {
            // v″ keeps its sign: exactly one extremum, found by Newton.
            self.newton(a, b);
            return;
        }
        if depth >= MAX_DEPTH {
            return;
        }
        let mid = self.end(0.5 * (a.th + b.th));
        self.cell(a, mid, depth + 1);
        self.cell(mid, b, depth + 1);
    }

    /// Safeguarded Newton on v′ in a bracket where v′ changes sign once. Not
    /// `solve::newton_bracketed`: every evaluation is a candidate for the maximum (`self.end`
    /// records it), and it stops when v is flat to the maximum's tolerance, not on a root's.
    fn newton(&mut self, a: End, b: End) {
        let (mut lo, mut hi) = (a.th, b.th);
        let lo_sign = a.v[1] > 0.0;
        // Secant start.
        let mut x = a.th - a.v[1] * (b.th - a.th) / (b.v[1] - a.v[1]);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        for _ in 0..60 {
            let e = self.end(x);
            let [v, d, dd] = e.v;
            // v′ is zero to rounding, or the next Newton step δ would change v only by about
            // |v″|δ²/2 (v is flat at the extremum), far below the tolerance of the maximum.
            let step = d / dd;
            if d.abs() <= 8.0 * f64::EPSILON * self.b[0]
                || 0.5 * (dd * step * step).abs() <= 1e-3 * MAX_TOL * v.abs()
            {
                return;
            }
            if (d > 0.0) == lo_sign {
                lo = x;
            } else {
                hi = x;
            }
            let next = x - step;
            x = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo < 1e-15 {
                self.end(x);
                return;
            }
        }
    }
}

/// max_θ |v(θ)| (module docs).
pub(crate) fn max_abs(grid: &mut PhaseGrid, coeffs: &[Complex64]) -> f64 {
    let b = bounds(&grid.orders, coeffs);
    grid.fill(coeffs, b);
    max_abs_filled(grid, coeffs, b)
}

fn max_abs_filled(grid: &PhaseGrid, coeffs: &[Complex64], b: [f64; 3]) -> f64 {
    let m = grid.level().m;
    let v = &grid.v[..m];
    let mut search = MaxSearch {
        orders: &grid.orders,
        coeffs,
        b,
        best: v.iter().map(|x| x.abs()).fold(0.0, f64::max),
    };
    if b[0] == 0.0 {
        return 0.0;
    }
    // Start next to the largest grid value so that the best value is nearly final early and the
    // bounds drop almost every other cell at once.
    let top = (0..m)
        .max_by(|&i, &j| v[i].abs().total_cmp(&v[j].abs()))
        .unwrap_or(0);
    let slack = interp_slack(b, grid.level().theta[1]);
    let mut i = if top == 0 { m - 1 } else { top - 1 };
    for _ in 0..m {
        let j = if i + 1 == m { 0 } else { i + 1 };
        // The cheap first test of `cell`, before building the cell.
        if may_exceed(v[i], v[j], slack, search.best) {
            search.cell(grid.end(coeffs, i), grid.end(coeffs, i + 1), 0);
        }
        i = j;
    }
    search.best
}

struct CrossCount<'a> {
    orders: &'a [usize],
    coeffs: &'a [Complex64],
    b: [f64; 3],
}

impl CrossCount<'_> {
    fn end(&self, th: f64) -> End {
        let (v, d, dd) = eval3(self.orders, self.coeffs, th);
        End { th, v: [v, d, dd] }
    }

    /// Sign changes of v in (a, b], with "positive" meaning v > 0.
    fn cell(&self, a: End, b: End, depth: u32) -> usize {
        let h = b.th - a.th;
        let (pa, pb) = (a.v[0] > 0.0, b.v[0] > 0.0);
        let changed = usize::from(pa != pb);
        let (da, db) = (a.v[1], b.v[1]);
        if da * db > 0.0 && da.abs() + db.abs() > self.b[1] * h {
            // v′ keeps its sign: v is monotone, one crossing at most.
            return changed;
        }
        if !may_cross(a.v[0], b.v[0], interp_slack(self.b, h)) {
            return 0;
        }
        if depth >= MAX_DEPTH {
            return changed;
        }
        let mid = self.end(0.5 * (a.th + b.th));
        self.cell(a, mid, depth + 1) + self.cell(mid, b, depth + 1)
    }
}

/// Sign changes of v per period (module docs); a signal that never leaves zero has none.
pub(crate) fn zero_crossings(grid: &mut PhaseGrid, coeffs: &[Complex64]) -> usize {
    let b = bounds(&grid.orders, coeffs);
    grid.fill(coeffs, b);
    zero_crossings_filled(grid, coeffs, b)
}

fn zero_crossings_filled(grid: &PhaseGrid, coeffs: &[Complex64], b: [f64; 3]) -> usize {
    if b[0] == 0.0 {
        return 0;
    }
    let count = CrossCount {
        orders: &grid.orders,
        coeffs,
        b,
    };
    let m = grid.level().m;
    let v = &grid.v[..m];
    let slack = interp_slack(b, grid.level().theta[1]);
    let mut total = 0;
    for i in 0..m {
        let j = if i + 1 == m { 0 } else { i + 1 };
        // The cheap test of `cell` first: v cannot reach zero inside.
        if !may_cross(v[i], v[j], slack) {
            continue;
        }
        total += count.cell(grid.end(coeffs, i), grid.end(coeffs, i + 1), 0);
    }
    total
}

/// max|e| and the zero crossings of y_R; one grid pass when both have the same harmonics (as in
/// every loop whose reset input is e itself).
pub(crate) fn max_and_crossings(
    grid: &mut PhaseGrid,
    e: &[Complex64],
    y: &[Complex64],
) -> (f64, usize) {
    let be = bounds(&grid.orders, e);
    grid.fill(e, be);
    let max = max_abs_filled(grid, e, be);
    let by = if e == y {
        be
    } else {
        let by = bounds(&grid.orders, y);
        grid.fill(y, by);
        by
    };
    (max, zero_crossings_filled(grid, y, by))
}
