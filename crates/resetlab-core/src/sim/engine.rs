//! The piecewise-exact integrator.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;

use super::integrals::{Integrals, Window};
use super::{Reference, ResetLaw, SimOptions, SteadyState, TwoResetReport};
use crate::closed_loop::ClosedLoop;
use crate::element::ResetElement;
use crate::error::{Error, Result};
use crate::lti::resolvent_apply;

/// Bisection depth: crossings are located to Δ·2⁻⁴⁵.
pub(crate) const LEVELS: usize = 45;
/// Most flow steps one run may take (each is one matrix-vector product and a crossing test):
/// with the reset and sample caps this bounds every run to seconds.
pub const MAX_STEPS: f64 = 1e7;
/// A state that grows beyond this multiple of its initial size means an unstable loop.
pub const GROWTH_LIMIT: f64 = 1e9;
/// Grazing subdivision depth (steps of Δ/256 at the finest).
const GRAZE_DEPTH: usize = 8;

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
        Ok(Self {
            q_e: row(&cl.c_e, cl.d_e, &h),
            r_row: row(&RowDVector::zeros(n), 1.0, &h),
            u_row: row(&cl.c_p, cl.d_p, &h),
            y_row: row(&cl.c_y, cl.d_y, &h),
            x_reset_row,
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

    pub(crate) fn apply_reset(&self, z: &mut DVector<f64>) {
        let k = self.a_rho.nrows();
        if k == 0 {
            return;
        }
        let xr = &self.a_rho * z.rows(0, k);
        z.rows_mut(0, k).copy_from(&xr);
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
    pub resets: Vec<f64>,
    pub stopped: Option<String>,
    pub two_reset: Option<TwoResetReport>,
    /// Exact steady-state metrics (periodic reference, at least one whole period, not stopped).
    pub steady: Option<SteadyState>,
    pub dt_out: f64,
}

impl HybridRun {
    pub(crate) fn push(&mut self, h: &Hybrid, t: f64, z: &DVector<f64>) {
        let zt = z.transpose();
        self.t.push(t);
        self.r.push(h.r_row.dot(&zt));
        self.e.push(h.q_e.dot(&zt));
        self.u.push(h.u_row.dot(&zt));
        self.y.push(h.y_row.dot(&zt));
        if let Some(xr) = &h.x_reset_row {
            self.x_reset.push(xr.dot(&zt));
        }
    }
}

/// e^{MΔ/2^k}, k = 0..=LEVELS: every sub-step needed for bisection and output sampling.
pub(crate) struct Powers {
    pub step: f64,
    pub p: Vec<DMatrix<f64>>,
}

impl Powers {
    pub fn new(m: &DMatrix<f64>, step: f64) -> Self {
        let p = (0..=LEVELS)
            .map(|k| crate::lti::expm_balanced(m, step / 2f64.powi(k as i32)))
            .collect();
        Self { step, p }
    }

    /// z(τ) from z(0) for 0 ≤ τ ≤ Δ, by the binary expansion of τ/Δ.
    pub fn advance(&self, z: &DVector<f64>, tau: f64) -> DVector<f64> {
        if tau >= self.step {
            return &self.p[0] * z;
        }
        let mut frac = (tau / self.step).max(0.0);
        let mut out = z.clone();
        for k in 1..=LEVELS {
            let w = 0.5f64.powi(k as i32);
            if frac >= w {
                out = &self.p[k] * &out;
                frac -= w;
            }
        }
        out
    }
}

fn sgn(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

struct Crossing {
    /// offset from the step start (s)
    tau: f64,
    /// state just after the crossing (before any reset)
    z: DVector<f64>,
}

struct Finder<'a> {
    h: &'a Hybrid,
    pw: &'a Powers,
    qm: RowDVector<f64>,
}

impl Finder<'_> {
    /// First sign change of e relative to `s_prev` in [0, Δ/2^level] from z_a, with z_b at the end.
    fn find(
        &self,
        z_a: &DVector<f64>,
        z_b: &DVector<f64>,
        s_prev: i8,
        level: usize,
    ) -> Option<Crossing> {
        let e_b = self.h.e(z_b);
        if sgn(e_b) != 0 && sgn(e_b) != s_prev {
            return Some(self.bisect(z_a, s_prev, level));
        }
        if level >= GRAZE_DEPTH || !self.suspicious(z_a, z_b, s_prev, level) {
            return None;
        }
        let z_m = &self.pw.p[level + 1] * z_a;
        let half = self.pw.step / 2f64.powi(level as i32 + 1);
        if let Some(c) = self.find(z_a, &z_m, s_prev, level + 1) {
            return Some(c);
        }
        self.find(&z_m, z_b, s_prev, level + 1).map(|c| Crossing {
            tau: c.tau + half,
            z: c.z,
        })
    }

    /// Does the cubic Hermite interpolant of e (values and slopes at both ends) touch zero?
    fn suspicious(&self, z_a: &DVector<f64>, z_b: &DVector<f64>, s_prev: i8, level: usize) -> bool {
        let len = self.pw.step / 2f64.powi(level as i32);
        let (ea, eb) = (self.h.e(z_a), self.h.e(z_b));
        let da = self.qm.dot(&z_a.transpose()) * len;
        let db = self.qm.dot(&z_b.transpose()) * len;
        let s = f64::from(s_prev);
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

    /// Bisection on [0, Δ/2^level] with the precomputed exponentials: one product per halving.
    fn bisect(&self, z_a: &DVector<f64>, s_prev: i8, level: usize) -> Crossing {
        let mut lo = 0.0;
        let mut z_lo = z_a.clone();
        for k in level + 1..=LEVELS {
            let z_mid = &self.pw.p[k] * &z_lo;
            let em = self.h.e(&z_mid);
            if sgn(em) == s_prev || em == 0.0 {
                lo += self.pw.step / 2f64.powi(k as i32);
                z_lo = z_mid;
            }
        }
        Crossing {
            tau: lo + self.pw.step / 2f64.powi(LEVELS as i32),
            z: &self.pw.p[LEVELS] * &z_lo,
        }
    }
}

/// Simulate under `exact`, `dwell` or `sampled` from t = 0 to t_end with crossing checks every
/// `step` seconds (the sampling period itself for `sampled`).
pub fn simulate_hybrid(h: &Hybrid, opts: &SimOptions, step: f64) -> Result<HybridRun> {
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
    if n_steps > MAX_STEPS {
        return Err(Error::Budget {
            what: "the run",
            value: n_steps,
            unit: "steps",
            limit: MAX_STEPS,
            hint: "shorten t_end, raise the reference frequency or lower the sampling rate",
        });
    }
    let pw = Powers::new(&h.m, step);
    let finder = Finder {
        h,
        pw: &pw,
        qm: &h.q_e * &h.m,
    };
    let mut run = HybridRun {
        dt_out: output_dt(opts),
        ..Default::default()
    };
    let mut acc = opts
        .reference
        .period()
        .and_then(|t| Window::second_half(t_end, t))
        .map(|w| Integrals::new(h, &pw, w, opts.harmonics));
    // Where crossings are not events (sampled law, no reset element) a piece may hold one.
    let sampled = matches!(opts.law, ResetLaw::Sampled { .. }) || h.a_rho.nrows() == 0;
    let mut z = h.z0.clone();
    let growth_limit = GROWTH_LIMIT * z.amax().max(f64::MIN_POSITIVE);
    let mut s_prev = sgn(h.e(&z));
    if s_prev == 0 {
        s_prev = match sgn(finder.qm.dot(&z.transpose())) {
            0 => 1,
            s => s,
        };
    }
    let (mut anchor, mut k) = (0.0f64, 0u64);
    let mut next_j = 0usize;
    let mut last_reset = f64::NEG_INFINITY;
    let mut close_resets = 0usize;
    let mut crossings = 0usize;
    let n_out = (t_end / run.dt_out).floor() as usize + 1;
    let emit = |run: &mut HybridRun, z: &DVector<f64>, a: f64, b: f64, next_j: &mut usize| {
        while *next_j < n_out {
            let tj = *next_j as f64 * run.dt_out;
            if tj >= b {
                break;
            }
            let zj = pw.advance(z, tj - a);
            run.push(h, tj, &zj);
            *next_j += 1;
        }
    };
    loop {
        let t0 = anchor + k as f64 * step;
        if t0 > t_end {
            break;
        }
        let z1 = &pw.p[0] * &z;
        // `!(≤)` also catches NaN.
        if !(z1.amax() <= growth_limit) {
            emit(&mut run, &z, t0, t0 + step, &mut next_j);
            run.stopped = Some(format!(
                "unstable: the loop state grew beyond {GROWTH_LIMIT:.0e} times its initial size by t = {:.6} s",
                t0 + step
            ));
            break;
        }
        let crossing = match opts.law {
            // A linear controller has nothing to reset: no crossing search at all.
            _ if h.a_rho.nrows() == 0 => None,
            ResetLaw::Sampled { .. } => {
                let s1 = sgn(h.e(&z1));
                (s1 != 0 && s1 != s_prev).then(|| Crossing {
                    tau: step,
                    z: z1.clone(),
                })
            }
            _ => finder.find(&z, &z1, s_prev, 0),
        };
        match crossing {
            None => {
                if let Some(acc) = acc.as_mut() {
                    if sampled {
                        acc.piece_unsigned(&pw, &z, t0, step);
                    } else {
                        acc.piece(&pw, &z, Some(&z1), t0, step, f64::from(s_prev));
                    }
                }
                emit(&mut run, &z, t0, t0 + step, &mut next_j);
                let s1 = sgn(h.e(&z1));
                if s1 != 0 {
                    s_prev = s1;
                }
                z = z1;
                k += 1;
            }
            Some(c) => {
                let tc = t0 + c.tau;
                if let Some(acc) = acc.as_mut() {
                    if sampled {
                        acc.piece_unsigned(&pw, &z, t0, c.tau);
                    } else {
                        acc.piece(&pw, &z, None, t0, c.tau, f64::from(s_prev));
                    }
                }
                emit(&mut run, &z, t0, tc, &mut next_j);
                if tc > t_end {
                    break;
                }
                let mut zc = c.z;
                let new_sign = -s_prev;
                let allowed = match opts.law {
                    ResetLaw::Dwell { tau_s } => tc - last_reset >= tau_s,
                    _ => true,
                };
                if allowed {
                    h.apply_reset(&mut zc);
                    run.resets.push(tc);
                    close_resets = if tc - last_reset < 1e-9 {
                        close_resets + 1
                    } else {
                        0
                    };
                    last_reset = tc;
                    if close_resets >= 1000 {
                        run.stopped = Some(format!(
                            "Zeno behaviour: 1000 consecutive resets less than 1 ns apart at t = {tc:.9} s; run stopped"
                        ));
                        break;
                    }
                    if run.resets.len() >= opts.max_resets {
                        run.stopped = Some(format!(
                            "chattering: {} resets by t = {tc:.6} s (limit {}); run stopped",
                            run.resets.len(),
                            opts.max_resets
                        ));
                        break;
                    }
                }
                // Keep the post-crossing sign (MATH.md): e evaluated right at the crossing is
                // rounding noise, and trusting it would make one crossing reset many times.
                s_prev = new_sign;
                crossings += 1;
                if crossings >= 20 * opts.max_resets {
                    run.stopped = Some(format!(
                        "{crossings} zero crossings by t = {tc:.6} s; run stopped"
                    ));
                    break;
                }
                z = zc;
                anchor = tc;
                k = 0;
            }
        }
    }
    if run.stopped.is_none() {
        run.steady = acc.map(|a| a.finish(&run.resets));
    }
    Ok(run)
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
