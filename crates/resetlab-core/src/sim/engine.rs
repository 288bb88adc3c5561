//! The piecewise-exact integrator.
//!
//! One step of Δ is one product of the state with a stack of precomputed rows (`Kit`): the state
//! after the step, e and ė at its end, and (inside the metrics window) the rows of the exact
//! integrals. A sign change of e at the step end, or a grazing touch found by the cubic Hermite
//! test and dyadic subdivision, brackets a crossing; it is located on e's Chebyshev series on the
//! step, the state is advanced there once (radix-16 exponentials) and the instant is polished by a
//! Newton step on the exact e and ė (with the matching first-order move of the state). Where that
//! does not settle, the bracket is bisected on the exact flow to Δ·2⁻⁴⁵ as before.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;

use super::flow::{dot, refine, Cheb, Flow, Stack, CHEB};
use super::integrals::{peak_between, Ends, Integrals, Scratch, Window, GL8, LEVELS};
use super::{Reference, ResetLaw, SimOptions, SimResult, SteadyState, TwoResetReport};
use crate::closed_loop::ClosedLoop;
use crate::element::ResetElement;
use crate::error::{Error, Result};
use crate::lti::resolvent_apply;

/// Most flow steps one run may take (each is one matrix-vector product and a crossing test),
/// for a loop of up to [`STEP_BUDGET_ORDER`] states; a larger loop gets proportionally fewer
/// (a product costs n²). With the reset and sample caps this bounds every run to seconds.
pub const MAX_STEPS: f64 = 1e7;
/// What locating one crossing costs in steps (a bisection applies the 45 dyadic exponentials).
pub const LOCATE_COST: f64 = 48.0;
/// The loop order the step budget is stated for (the paper's FOSRE loops have 18 states).
pub const STEP_BUDGET_ORDER: f64 = 20.0;
/// A state that grows beyond this multiple of its initial size means an unstable loop.
pub const GROWTH_LIMIT: f64 = 1e9;
/// Grazing subdivision depth (steps of Δ/256 at the finest).
const GRAZE_DEPTH: usize = 8;
/// Sub-intervals of a bracket scanned for the first sign change of the series.
const ROOT_SCAN: usize = 8;

/// A hybrid system ż = M z between resets; z = [x; ξ] with the reset element's states first in x.
#[derive(Debug, Clone, PartialEq)]
pub struct Hybrid {
    pub m: DMatrix<f64>,
    /// e = q_e z
    pub q_e: RowDVector<f64>,
    pub r_row: RowDVector<f64>,
    pub u_row: RowDVector<f64>,
    pub y_row: RowDVector<f64>,
    pub x_reset_row: Option<RowDVector<f64>>,
    /// The reset element's output u_R = C_R x_R + D_R e (None without an element).
    pub u_r_row: Option<RowDVector<f64>>,
    /// A_ρ acting on z[0..n_elem].
    pub a_rho: DMatrix<f64>,
    pub z0: DVector<f64>,
    /// Number of loop states x (the rest of z is the reference generator).
    pub n_x: usize,
}

fn augment(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    reference: &Reference,
) -> (DMatrix<f64>, RowDVector<f64>, DVector<f64>) {
    let (f, h, xi) = reference.generator();
    let (n, nr) = (a.nrows(), f.nrows());
    let mut m = DMatrix::zeros(n + nr, n + nr);
    m.view_mut((0, 0), (n, n)).copy_from(a);
    m.view_mut((0, n), (n, nr)).copy_from(&(b * &h));
    m.view_mut((n, n), (nr, nr)).copy_from(&f);
    (m, h, xi)
}

fn row(x: &RowDVector<f64>, dx: f64, h: &RowDVector<f64>) -> RowDVector<f64> {
    let (n, nr) = (x.len(), h.len());
    let mut r = RowDVector::zeros(n + nr);
    r.columns_mut(0, n).copy_from(x);
    r.columns_mut(n, nr).copy_from(&(h * dx));
    r
}

/// x(0) on the base-linear steady state of the sines; a step starts from rest.
fn initial_state(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    reference: &Reference,
) -> Result<DVector<f64>> {
    let mut x = DVector::zeros(a.nrows());
    for &(amp, w, phase) in &reference.sines {
        let g = resolvent_apply(a, Complex64::new(0.0, w), b).ok_or_else(|| {
            Error::Infeasible("pole on the imaginary axis at the reference frequency".into())
        })?;
        let ph = Complex64::from_polar(amp, phase);
        for i in 0..x.len() {
            x[i] += (g[i] * ph).im;
        }
    }
    Ok(x)
}

impl Hybrid {
    /// The closed loop with its reference.
    pub fn closed_loop(
        cl: &ClosedLoop,
        element: Option<&ResetElement>,
        reference: &Reference,
    ) -> Result<Self> {
        let (m, h, xi) = augment(&cl.a, &cl.b, reference);
        let x0 = initial_state(&cl.a, &cl.b, reference)?;
        let n = cl.a.nrows();
        let mut z0 = DVector::zeros(m.nrows());
        z0.rows_mut(0, n).copy_from(&x0);
        z0.rows_mut(n, xi.len()).copy_from(&xi);
        let (a_rho, x_reset_row) = match element {
            Some(el) => (
                el.a_rho.clone(),
                el.reset_state.map(|r| {
                    let mut v = RowDVector::zeros(m.nrows());
                    v[r] = 1.0;
                    v
                }),
            ),
            None => (DMatrix::zeros(0, 0), None),
        };
        // c_u is e itself without an element: no u_R row then.
        let u_r_row = element.map(|_| row(&cl.c_u, cl.d_u, &h));
        Ok(Self {
            q_e: row(&cl.c_e, cl.d_e, &h),
            r_row: row(&RowDVector::zeros(n), 1.0, &h),
            u_row: row(&cl.c_p, cl.d_p, &h),
            y_row: row(&cl.c_y, cl.d_y, &h),
            x_reset_row,
            u_r_row,
            a_rho,
            z0,
            n_x: n,
            m,
        })
    }

    /// The element alone, driven by r (e = r).
    pub fn open_loop(el: &ResetElement, reference: &Reference) -> Result<Self> {
        let (m, h, xi) = augment(&el.sys.a, &el.sys.b, reference);
        let n = el.order();
        let x0 = initial_state(&el.sys.a, &el.sys.b, reference)?;
        let mut z0 = DVector::zeros(m.nrows());
        z0.rows_mut(0, n).copy_from(&x0);
        z0.rows_mut(n, xi.len()).copy_from(&xi);
        let u_row = row(&el.sys.c, el.sys.d, &h);
        Ok(Self {
            q_e: row(&RowDVector::zeros(n), 1.0, &h),
            r_row: row(&RowDVector::zeros(n), 1.0, &h),
            y_row: u_row.clone(),
            u_r_row: Some(u_row.clone()),
            u_row,
            x_reset_row: el.reset_state.map(|r| {
                let mut v = RowDVector::zeros(m.nrows());
                v[r] = 1.0;
                v
            }),
            a_rho: el.a_rho.clone(),
            z0,
            n_x: n,
            m,
        })
    }

    pub(crate) fn e(&self, z: &DVector<f64>) -> f64 {
        self.q_e.dot(&z.transpose())
    }
}

/// Raw run: uniform samples and reset instants.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HybridRun {
    pub t: Vec<f64>,
    pub r: Vec<f64>,
    pub e: Vec<f64>,
    pub u: Vec<f64>,
    pub y: Vec<f64>,
    pub x_reset: Vec<f64>,
    pub u_r: Vec<f64>,
    pub resets: Vec<f64>,
    pub stopped: Option<String>,
    pub two_reset: Option<TwoResetReport>,
    /// Exact steady-state metrics (periodic reference, at least one whole period, not stopped).
    pub steady: Option<SteadyState>,
    pub dt_out: f64,
}

pub(crate) fn sgn(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// The precomputed rows of one step length and the scratch to use them without allocating.
#[derive(Debug, Clone)]
pub(crate) struct Kit {
    pub flow: Flow,
    pub n: usize,
    pub q: Vec<f64>,
    pub qm: Vec<f64>,
    q_abs: Vec<f64>,
    /// Chebyshev coefficients of e on a step from z.
    cheb: Stack,
    /// [e^{MΔ}; q e^{MΔ}; qM e^{MΔ}] and the same with the full-step integral rows below.
    outer: Stack,
    inner: Option<Stack>,
    /// Uniform output rows r, e, u, y (then x_reset and u_R where there are).
    outputs: Stack,
    has_x_reset: bool,
    has_u_r: bool,
    /// The u_R row alone (for its values on both sides of a reset).
    u_r_row: Option<Vec<f64>>,
    /// √(wᵢΔ) of the Gauss–Legendre rows (to read e from them).
    gl_scale: [f64; 8],
    pub out: Vec<f64>,
    pub b1: Vec<f64>,
    pub b2: Vec<f64>,
    pub b3: Vec<f64>,
    coef: Vec<f64>,
    outv: Vec<f64>,
    pub sc: Scratch,
}

impl Kit {
    /// Rows for steps of `step` seconds; `full_rows` are the metrics' rows of a full step.
    pub fn new(h: &Hybrid, step: f64) -> Self {
        let flow = Flow::new(&h.m, step);
        let n = flow.n;
        let q: Vec<f64> = h.q_e.iter().copied().collect();
        let qm: Vec<f64> = (&h.q_e * &h.m).iter().copied().collect();
        let cheb = super::flow::chebyshev_rows(&flow, &q);
        let p_rows: Vec<Vec<f64>> = (0..n).map(|i| flow.p0.row(i)).collect();
        let e_row = flow.p0.left(&q);
        let d_row = flow.p0.left(&qm);
        let mut rows: Vec<&[f64]> = p_rows.iter().map(|r| r.as_slice()).collect();
        rows.push(&e_row);
        rows.push(&d_row);
        let outer = Stack::from_rows(n, rows);
        let mut out_rows: Vec<Vec<f64>> = [&h.r_row, &h.q_e, &h.u_row, &h.y_row]
            .iter()
            .map(|r| r.iter().copied().collect())
            .collect();
        if let Some(x) = &h.x_reset_row {
            out_rows.push(x.iter().copied().collect());
        }
        // Rows below the others: each row of the stack is its own sum, so r, e, u, y and x_reset
        // are unchanged by it.
        if let Some(x) = &h.u_r_row {
            out_rows.push(x.iter().copied().collect());
        }
        let outputs = Stack::from_rows(n, out_rows.iter().map(|r| r.as_slice()));
        let mut gl_scale = [0.0; 8];
        for (s, &(_, w)) in gl_scale.iter_mut().zip(&GL8) {
            *s = (w * step).sqrt();
        }
        let sc = Scratch::new(&flow);
        Self {
            n,
            q_abs: q.iter().map(|v| v.abs()).collect(),
            q,
            qm,
            cheb,
            out: vec![0.0; outer.ld],
            outer,
            inner: None,
            has_x_reset: h.x_reset_row.is_some(),
            has_u_r: h.u_r_row.is_some(),
            u_r_row: h.u_r_row.as_ref().map(|r| r.iter().copied().collect()),
            outv: vec![0.0; outputs.ld],
            outputs,
            gl_scale,
            b1: flow.buffer(),
            b2: flow.buffer(),
            b3: flow.buffer(),
            coef: vec![0.0; super::flow::padded(CHEB)],
            sc,
            flow,
        }
    }

    /// Stack the metrics' full-step rows under the step rows.
    pub fn with_integrals(mut self, acc: &Integrals) -> Self {
        let n = self.n;
        let mut rows: Vec<Vec<f64>> = (0..self.outer.rows).map(|i| self.outer.row(i)).collect();
        rows.extend(acc.full_rows().into_iter().map(|r| r.to_vec()));
        let inner = Stack::from_rows(n, rows.iter().map(|r| r.as_slice()));
        self.out = vec![0.0; inner.ld];
        self.inner = Some(inner);
        self
    }

    /// One step from z into `out`: the state after Δ in out[..n], e and ė at Δ in out[n], out[n+1],
    /// and with `integrals` the full-step rows' values from out[n+2].
    pub fn step(&mut self, z: &[f64], integrals: bool) {
        let s = match (&self.inner, integrals) {
            (Some(s), true) => s,
            _ => &self.outer,
        };
        s.apply(z, &mut self.out);
    }

    /// e's Chebyshev series on the step from z.
    pub fn poly(&mut self, z: &[f64]) -> Cheb {
        self.cheb.apply(z, &mut self.coef);
        Cheb::new(&self.coef, self.flow.step)
    }

    /// The series agrees with the exact e at the eight Gauss–Legendre points of the step (the
    /// values `gl` of the rows gᵢ), to 10⁻¹¹ of |e| there or 10⁻¹³ of the rounding scale Σ|qᵢzᵢ|.
    pub fn trusted(&self, p: &Cheb, gl: &[f64], z: &[f64]) -> bool {
        let scale: f64 = self.q_abs.iter().zip(z).map(|(a, b)| (a * b).abs()).sum();
        let mut exact = [0.0; 8];
        let mut vmax = 0.0f64;
        for i in 0..8 {
            exact[i] = gl[i] / self.gl_scale[i];
            vmax = vmax.max(exact[i].abs());
        }
        let tol = 1e-11 * vmax + 1e-13 * scale;
        GL8.iter()
            .zip(&exact)
            .all(|(&(x, _), &v)| (p.eval(x * self.flow.step) - v).abs() <= tol)
    }

    /// Append the outputs at time t in state z.
    pub fn push(&mut self, res: &mut SimResult, t: f64, z: &[f64]) {
        self.outputs.apply(z, &mut self.outv);
        res.t.push(t);
        res.r.push(self.outv[0]);
        res.e.push(self.outv[1]);
        res.u.push(self.outv[2]);
        res.y.push(self.outv[3]);
        if self.has_x_reset {
            res.x_reset.push(self.outv[4]);
        }
        if self.has_u_r {
            res.u_r.push(self.outv[4 + usize::from(self.has_x_reset)]);
        }
    }

    pub fn e(&self, z: &[f64]) -> f64 {
        dot(&self.q, &z[..self.n])
    }

    /// u_R in state z (None without a reset element).
    pub fn u_r(&self, z: &[f64]) -> Option<f64> {
        self.u_r_row.as_ref().map(|r| dot(r, &z[..self.n]))
    }

    pub fn de(&self, z: &[f64]) -> f64 {
        dot(&self.qm, &z[..self.n])
    }
}

/// Add the piece [t, t + len] of the step from z (len ≤ Δ, no event inside) to the metrics: a
/// whole step inside the window from the stacked rows in `kit.out`, otherwise from the series
/// (checked against the exact Gauss–Legendre values `gl`) or, failing that, exactly. e keeps
/// `sign`, or may change sign (`None`). `poly` caches the step's series.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate(
    kit: &mut Kit,
    acc: &mut Integrals,
    poly: &mut Option<Cheb>,
    z: &[f64],
    t: f64,
    len: f64,
    ends: Ends,
    sign: Option<f64>,
    gl: &[f64; 8],
) {
    let n = kit.n;
    let whole = len >= kit.flow.step && acc.inside(t, len);
    let whole_sign = match sign {
        Some(s) => Some(s),
        None if ends.e_a * ends.e_b >= 0.0 => Some(if ends.e_a != 0.0 {
            ends.e_a.signum()
        } else {
            ends.e_b.signum()
        }),
        None => None,
    };
    if let (true, Some(s)) = (whole, whole_sign) {
        let peak = if ends.d_a * ends.d_b < 0.0 {
            let p = *poly.get_or_insert_with(|| kit.poly(z));
            Some(if kit.trusted(&p, gl, z) {
                peak_between(&p, 0.0, len)
            } else {
                acc.extremum_exact(&kit.flow, &mut kit.sc, z, 0, ends.d_a)
            })
        } else {
            None
        };
        acc.full(t, &kit.out[n + 2..], s, ends, peak);
        return;
    }
    let p = *poly.get_or_insert_with(|| kit.poly(z));
    if kit.trusted(&p, gl, z) {
        acc.part(t, &p, 0.0, len, sign);
    } else {
        acc.part_exact(&kit.flow, &mut kit.sc, z, t, 0.0, len, sign);
    }
}

/// Does the cubic Hermite interpolant of e (values and slopes·length at both ends) touch zero on
/// the 16 test points? `da`, `db` are the slopes times the piece length.
#[inline]
fn suspicious(ea: f64, eb: f64, da: f64, db: f64, s_prev: i8) -> bool {
    let s = f64::from(s_prev);
    // e ≡ 0 on the piece (a zero reference into a zero gain): there is no crossing to locate, and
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
/// end leaves the sign `s`, by the grazing subdivision (e and ė at both ends given; the states of
/// the midpoints are computed as needed).
#[allow(clippy::too_many_arguments)]
fn graze(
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
    let mid = (kit.e(zm), kit.de(zm));
    if let Some(r) = graze(kit, za, (ea, da), mid, s, level + 1, tail) {
        return Some(r);
    }
    graze(kit, zm, mid, (eb, db), s, level + 1, tail).map(|(o, l)| (o + len / 2.0, l))
}

/// Counters of the paths taken (for tests: the fast paths must be the common ones).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Stats {
    pub steps: u64,
    pub grazing: u64,
    pub located: u64,
    pub bisected: u64,
}

/// The `exact`, `dwell` and `sampled` laws as a resumable loop: one `step` at a time.
#[derive(Debug, Clone)]
pub(crate) struct FlowRun {
    kit: Kit,
    acc: Option<Integrals>,
    a_rho: Stack,
    k_el: usize,
    law: ResetLaw,
    t_end: f64,
    step: f64,
    max_resets: usize,
    /// Crossings are not events (sampled law, no reset element): a piece may hold one.
    unsigned: bool,
    linear: bool,
    z: Vec<f64>,
    zc: Vec<f64>,
    rho: Vec<f64>,
    graze_bufs: Vec<Vec<f64>>,
    e_a: f64,
    d_a: f64,
    s_prev: i8,
    anchor: f64,
    k: u64,
    next_j: usize,
    n_out: usize,
    dt_out: f64,
    last_reset: f64,
    close_resets: usize,
    crossings: usize,
    /// Work done in step-equivalents (a located crossing costs [`LOCATE_COST`]) and its limit,
    /// the step budget: crossings ignored by the dwell law are located too, and a chattering
    /// loop of many states could otherwise spend minutes within the step count.
    work: f64,
    work_limit: f64,
    growth_limit: f64,
    pub stopped: Option<String>,
    pub done: bool,
    pub stats: Stats,
    /// Tests: locate every crossing by the bisection.
    #[cfg(test)]
    pub force_bisect: bool,
}

impl FlowRun {
    /// Set up a run from t = 0 with crossing checks every `step` seconds (the sampling period
    /// itself for `sampled`).
    pub fn new(h: &Hybrid, opts: &SimOptions, step: f64) -> Result<Self> {
        let step = match opts.law {
            ResetLaw::Sampled { f_s_hz } => 1.0 / f_s_hz,
            _ => step,
        };
        let t_end = opts.t_end;
        let n_steps = t_end / step;
        if !(step.is_finite() && step > 0.0) {
            return Err(Error::Infeasible(format!(
                "the integration step {step:e} s is not a positive number"
            )));
        }
        let order = h.m.nrows() as f64;
        let limit = MAX_STEPS * (STEP_BUDGET_ORDER / order.max(STEP_BUDGET_ORDER)).powi(2);
        if n_steps > limit {
            return Err(Error::Budget {
                what: "the run",
                value: n_steps,
                unit: "steps",
                limit,
                hint: "shorten t_end, raise the reference frequency, lower the sampling rate or the CRONE order",
            });
        }
        let mut kit = Kit::new(h, step);
        let acc = opts
            .reference
            .period()
            .and_then(|t| Window::second_half(t_end, t))
            .map(|w| Integrals::new(&kit.flow, &kit.q, &kit.qm, w, opts.harmonics));
        if let Some(acc) = &acc {
            kit = kit.with_integrals(acc);
        }
        let linear = h.a_rho.nrows() == 0;
        let n = kit.n;
        let z: Vec<f64> = h.z0.iter().copied().collect();
        let growth_limit = GROWTH_LIMIT
            * z.iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(f64::MIN_POSITIVE);
        let e_a = kit.e(&z);
        let d_a = kit.de(&z);
        let mut s_prev = sgn(e_a);
        if s_prev == 0 {
            s_prev = match sgn(d_a) {
                0 => 1,
                s => s,
            };
        }
        let dt_out = output_dt(opts);
        // z, zc and kit.out are swapped, not copied: one length for all three.
        let mut zc = vec![0.0; kit.out.len()];
        zc[..n].copy_from_slice(&z);
        Ok(Self {
            a_rho: Stack::from_matrix(&h.a_rho),
            k_el: h.a_rho.nrows(),
            rho: vec![0.0; super::flow::padded(h.a_rho.nrows().max(1))],
            graze_bufs: (0..GRAZE_DEPTH).map(|_| kit.flow.buffer()).collect(),
            acc,
            law: opts.law,
            t_end,
            step,
            max_resets: opts.max_resets,
            unsigned: matches!(opts.law, ResetLaw::Sampled { .. }) || linear,
            linear,
            z: zc.clone(),
            zc,
            e_a,
            d_a,
            s_prev,
            anchor: 0.0,
            k: 0,
            next_j: 0,
            n_out: (t_end / dt_out).floor() as usize + 1,
            dt_out,
            last_reset: f64::NEG_INFINITY,
            close_resets: 0,
            crossings: 0,
            work: 0.0,
            work_limit: limit,
            growth_limit,
            stopped: None,
            done: false,
            stats: Stats::default(),
            #[cfg(test)]
            force_bisect: false,
            kit,
        })
    }

    /// Simulated time reached.
    pub fn time(&self) -> f64 {
        (self.anchor + self.k as f64 * self.step).min(self.t_end)
    }

    /// Samples in [a, b) from the state `self.z` at a.
    fn emit(&mut self, res: &mut SimResult, a: f64, b: f64) {
        while self.next_j < self.n_out {
            let tj = self.next_j as f64 * self.dt_out;
            if tj >= b {
                break;
            }
            let kit = &mut self.kit;
            kit.flow.advance(&self.z, tj - a, &mut kit.b1, &mut kit.b2);
            let zj = std::mem::take(&mut kit.b1);
            kit.push(res, tj, &zj);
            kit.b1 = zj;
            self.next_j += 1;
        }
    }

    /// The crossing in [a, a + Δ/2^level] of the step from `self.z` (e leaves `s_prev` there):
    /// its offset, with the state there in `self.zc`.
    fn locate(&mut self, poly: &mut Option<Cheb>, a: f64, level: usize) -> f64 {
        self.stats.located += 1;
        self.work += LOCATE_COST;
        let b = a + self.step / 2f64.powi(level as i32);
        let p = *poly.get_or_insert_with(|| self.kit.poly(&self.z));
        let s = f64::from(self.s_prev);
        #[cfg(test)]
        let skip = self.force_bisect;
        #[cfg(not(test))]
        let skip = false;
        if let Some(guess) = first_crossing(&p, a, b, s).filter(|_| !skip) {
            if let Some(tau) = self.polish(guess, a, b) {
                return tau;
            }
        }
        self.stats.bisected += 1;
        self.bisect(a, level)
    }

    /// Advance to `guess` and correct by Newton steps on the exact e and ė; `None` when they do not
    /// settle inside [a, b].
    fn polish(&mut self, guess: f64, a: f64, b: f64) -> Option<f64> {
        let n = self.kit.n;
        let slack = 1e-12 * self.step;
        let mut target = guess;
        for _ in 0..3 {
            let kit = &mut self.kit;
            let reached = kit.flow.advance(&self.z, target, &mut self.zc, &mut kit.b2);
            let (e, d) = (kit.e(&self.zc), kit.de(&self.zc));
            let delta = -e / d;
            let tau = reached + delta;
            if !delta.is_finite() || tau < a - slack || tau > b + slack {
                return None;
            }
            let x = delta.abs() * kit.flow.m_norm;
            if x <= 1e-5 {
                // z(τ + δ) = z + δ M z (+ δ²/2 M² z): the remainder is below 10⁻¹⁶ relative.
                kit.flow.m.apply(&self.zc, &mut kit.b3);
                if x > 1e-8 {
                    kit.flow.m.apply(&kit.b3, &mut kit.b2);
                    for i in 0..n {
                        self.zc[i] += delta * kit.b3[i] + 0.5 * delta * delta * kit.b2[i];
                    }
                } else {
                    for i in 0..n {
                        self.zc[i] += delta * kit.b3[i];
                    }
                }
                return Some(tau);
            }
            target = tau;
        }
        None
    }

    /// Bisection on [a, a + Δ/2^level] with the dyadic exponentials to Δ·2⁻⁴⁵ (the state just
    /// after the sign change in `self.zc`).
    fn bisect(&mut self, a: f64, level: usize) -> f64 {
        let n = self.kit.n;
        let kit = &mut self.kit;
        let mut z_lo = std::mem::take(&mut kit.b1);
        kit.flow.advance(&self.z, a, &mut z_lo, &mut kit.b2);
        let mut lo = a;
        for k in level + 1..=LEVELS {
            kit.flow.dyadic(k).apply(&z_lo, &mut kit.b3);
            let em = kit.e(&kit.b3);
            if sgn(em) == self.s_prev || em == 0.0 {
                lo += self.step / 2f64.powi(k as i32);
                z_lo[..n].copy_from_slice(&kit.b3[..n]);
            }
        }
        kit.flow.dyadic(LEVELS).apply(&z_lo, &mut self.zc);
        kit.b1 = z_lo;
        lo + self.step / 2f64.powi(LEVELS as i32)
    }

    fn apply_reset(&mut self) {
        let k = self.k_el;
        if k == 0 {
            return;
        }
        self.a_rho.apply(&self.zc[..k], &mut self.rho);
        self.zc[..k].copy_from_slice(&self.rho[..k]);
    }

    /// One step (up to Δ or to the next crossing); false once the run is over.
    pub fn step(&mut self, res: &mut SimResult) -> bool {
        if self.done {
            return false;
        }
        let n = self.kit.n;
        let step = self.step;
        let t0 = self.anchor + self.k as f64 * step;
        if t0 > self.t_end {
            self.done = true;
            return false;
        }
        self.stats.steps += 1;
        self.work += 1.0;
        if self.work > self.work_limit {
            self.stopped = Some(format!(
                "work budget: {} step-equivalents by t = {} s (a located crossing costs {LOCATE_COST}; limit {}); run stopped",
                crate::error::Num(self.work),
                crate::error::Num(t0),
                crate::error::Num(self.work_limit)
            ));
            self.done = true;
            return false;
        }
        let in_window = self.acc.as_ref().is_some_and(|a| a.overlaps(t0, t0 + step));
        self.kit.step(&self.z, in_window);
        let (e_b, d_b) = (self.kit.out[n], self.kit.out[n + 1]);
        let mut gl = [0.0; 8];
        if in_window {
            gl.copy_from_slice(&self.kit.out[n + 2..n + 10]);
        }
        // `!(≤)` also catches NaN.
        let limit = self.growth_limit;
        if !self.kit.out[..n].iter().all(|v| v.abs() <= limit) {
            self.emit(res, t0, t0 + step);
            self.stopped = Some(format!(
                "unstable: the loop state grew beyond {GROWTH_LIMIT:.0e} times its initial size by t = {} s",
                crate::error::Num(t0 + step)
            ));
            self.done = true;
            return false;
        }
        let ends = Ends {
            e_a: self.e_a,
            e_b,
            d_a: self.d_a,
            d_b,
        };
        let mut poly = None;
        let crossing = if self.linear {
            // A linear controller has nothing to reset: no crossing search at all.
            None
        } else if let ResetLaw::Sampled { .. } = self.law {
            let s1 = sgn(e_b);
            (s1 != 0 && s1 != self.s_prev).then(|| {
                self.zc[..n].copy_from_slice(&self.kit.out[..n]);
                step
            })
        } else {
            // The common case inline: a sign change at the step end, or a step far from zero.
            let s = self.s_prev;
            let hit = if sgn(e_b) != 0 && sgn(e_b) != s {
                Some((0.0, 0))
            } else if !suspicious(self.e_a, e_b, self.d_a * step, d_b * step, s) {
                None
            } else {
                graze(
                    &self.kit,
                    &self.z,
                    (self.e_a, self.d_a),
                    (e_b, d_b),
                    self.s_prev,
                    0,
                    &mut self.graze_bufs,
                )
            };
            if hit.is_some_and(|(_, l)| l > 0) {
                self.stats.grazing += 1;
            }
            hit.map(|(a, level)| self.locate(&mut poly, a, level))
        };
        let sign = (!self.unsigned).then_some(f64::from(self.s_prev));
        match crossing {
            None => {
                if let Some(acc) = self.acc.as_mut() {
                    if in_window {
                        integrate(
                            &mut self.kit,
                            acc,
                            &mut poly,
                            &self.z,
                            t0,
                            step,
                            ends,
                            sign,
                            &gl,
                        );
                    }
                    acc.boundaries(&self.kit.flow, &mut self.kit.sc, &self.z, t0, step);
                }
                self.emit(res, t0, t0 + step);
                let s1 = sgn(e_b);
                if s1 != 0 {
                    self.s_prev = s1;
                }
                std::mem::swap(&mut self.z, &mut self.kit.out);
                self.e_a = e_b;
                self.d_a = d_b;
                self.k += 1;
            }
            Some(tau) => {
                let tc = t0 + tau;
                if let Some(acc) = self.acc.as_mut() {
                    if in_window {
                        integrate(
                            &mut self.kit,
                            acc,
                            &mut poly,
                            &self.z,
                            t0,
                            tau,
                            ends,
                            sign,
                            &gl,
                        );
                    }
                    acc.boundaries(&self.kit.flow, &mut self.kit.sc, &self.z, t0, tau);
                }
                self.emit(res, t0, tc);
                if tc > self.t_end {
                    self.done = true;
                    return false;
                }
                let new_sign = -self.s_prev;
                let allowed = match self.law {
                    ResetLaw::Dwell { tau_s } => tc - self.last_reset >= tau_s,
                    _ => true,
                };
                if allowed {
                    let before = self.kit.u_r(&self.zc);
                    self.apply_reset();
                    res.resets_s.push(tc);
                    if let (Some(a), Some(b)) = (before, self.kit.u_r(&self.zc)) {
                        res.u_r_at_resets.push([a, b]);
                    }
                    self.close_resets = if tc - self.last_reset < 1e-9 {
                        self.close_resets + 1
                    } else {
                        0
                    };
                    self.last_reset = tc;
                    if self.close_resets >= 1000 {
                        self.stopped = Some(format!(
                            "Zeno behaviour: 1000 consecutive resets less than 1 ns apart at t = {tc:.9} s; run stopped"
                        ));
                        self.done = true;
                        return false;
                    }
                    if res.resets_s.len() >= self.max_resets {
                        self.stopped = Some(format!(
                            "chattering: {} resets by t = {tc:.6} s (limit {}); run stopped",
                            res.resets_s.len(),
                            self.max_resets
                        ));
                        self.done = true;
                        return false;
                    }
                }
                // Keep the post-crossing sign (docs/conventions.md): e evaluated right at the crossing is
                // rounding noise, and trusting it would make one crossing reset many times.
                self.s_prev = new_sign;
                self.crossings += 1;
                if self.crossings >= 20 * self.max_resets {
                    self.stopped = Some(format!(
                        "{} zero crossings by t = {tc:.6} s; run stopped",
                        self.crossings
                    ));
                    self.done = true;
                    return false;
                }
                std::mem::swap(&mut self.z, &mut self.zc);
                self.e_a = self.kit.e(&self.z);
                self.d_a = self.kit.de(&self.z);
                self.anchor = tc;
                self.k = 0;
            }
        }
        true
    }

    /// The exact steady-state metrics of a finished run that did not stop.
    pub fn steady(&self, resets: &[f64]) -> Option<SteadyState> {
        if self.stopped.is_some() {
            return None;
        }
        self.acc.as_ref().map(|a| a.finish(resets))
    }

    #[cfg(test)]
    pub fn fallbacks(&self) -> usize {
        self.acc.as_ref().map_or(0, |a| a.fallbacks)
    }
}

/// The first point in [a, b] where s·p goes from > 0 to ≤ 0 (a start at or below zero is the
/// previous crossing's rounding and is skipped), refined on the series.
fn first_crossing(p: &Cheb, a: f64, b: f64, s: f64) -> Option<f64> {
    let f = |t: f64| s * p.eval(t);
    let mut lo = a;
    let mut armed = f(a) > 0.0;
    for i in 1..=ROOT_SCAN {
        let hi = if i == ROOT_SCAN {
            b
        } else {
            a + (b - a) * i as f64 / ROOT_SCAN as f64
        };
        let fh = f(hi);
        if armed && fh <= 0.0 {
            let d = p.derivative();
            return Some(refine(|t| (f(t), s * d.eval(t)), lo, hi, 1e-15));
        }
        armed |= fh > 0.0;
        lo = hi;
    }
    None
}

/// Simulate under `exact`, `dwell` or `sampled` from t = 0 to t_end with crossing checks every
/// `step` seconds (the sampling period itself for `sampled`).
pub fn simulate_hybrid(h: &Hybrid, opts: &SimOptions, step: f64) -> Result<HybridRun> {
    let mut run = FlowRun::new(h, opts, step)?;
    let mut res = SimResult::empty(opts);
    while run.step(&mut res) {}
    Ok(HybridRun {
        steady: run.steady(&res.resets_s),
        t: res.t,
        r: res.r,
        e: res.e,
        u: res.u,
        y: res.y,
        x_reset: res.x_reset,
        u_r: res.u_r,
        resets: res.resets_s,
        stopped: run.stopped,
        two_reset: None,
        dt_out: run.dt_out,
    })
}

/// Output spacing: uniform, dividing the reference period when there is one.
pub(crate) fn output_dt(opts: &SimOptions) -> f64 {
    let n = (opts.samples.max(2) - 1) as f64;
    match opts.reference.period() {
        Some(t) => {
            let per_period = ((t / opts.t_end) * n).ceil().max(8.0);
            t / per_period
        }
        None => opts.t_end / n,
    }
}
