//! The precomputed rows of one step length (`Kit`): one product with them gives the state after
//! the step, the trigger q and q̇ at its end (and e, ė when e is not the trigger) and the metrics'
//! rows; the Chebyshev series of q and of e on the step, e's checked against the exact
//! Gauss–Legendre values; the uniform output rows; and `integrate`, which adds one event-free
//! piece of a step to the metrics of e.
//!
//! Without a shaping filter the trigger is e: then there is one row pair and one series, and the
//! run is the one that watched e before the trigger existed, bit for bit.

use super::Hybrid;
use crate::sim::flow::{dot, Cheb, Flow, Stack, CHEB};
use crate::sim::integrals::{peak_between, Ends, Integrals, Scratch, GL8};
use crate::sim::SimResult;

/// The rows of the signal e where it is not the trigger.
#[derive(Debug, Clone)]
struct Signal {
    q: Vec<f64>,
    qm: Vec<f64>,
    cheb: Stack,
}

/// The precomputed rows of one step length and the scratch to use them without allocating.
#[derive(Debug, Clone)]
pub(crate) struct Kit {
    pub flow: Flow,
    pub n: usize,
    /// The trigger's rows q and q M: what the crossing search watches.
    pub q: Vec<f64>,
    pub qm: Vec<f64>,
    /// |row| of e, for the rounding scale of e's series check.
    e_abs: Vec<f64>,
    /// Chebyshev coefficients of the trigger on a step from z.
    cheb: Stack,
    /// e's rows, `None` when e is the trigger.
    signal: Option<Signal>,
    /// Where the metrics' full-step rows start in `out`: after the state, q and q̇ (and e, ė).
    pub off: usize,
    /// [e^{MΔ}; q e^{MΔ}; qM e^{MΔ} (; e, ė rows)] and the same with the full-step integral rows
    /// below.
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
        let q: Vec<f64> = h.trigger.iter().copied().collect();
        let qm: Vec<f64> = (&h.trigger * &h.m).iter().copied().collect();
        let cheb = crate::sim::flow::chebyshev_rows(&flow, &q);
        let signal = (h.q_e != h.trigger).then(|| {
            let q: Vec<f64> = h.q_e.iter().copied().collect();
            Signal {
                qm: (&h.q_e * &h.m).iter().copied().collect(),
                cheb: crate::sim::flow::chebyshev_rows(&flow, &q),
                q,
            }
        });
        let p_rows: Vec<Vec<f64>> = (0..n).map(|i| flow.p0.row(i)).collect();
        let mut ends = vec![flow.p0.left(&q), flow.p0.left(&qm)];
        if let Some(sig) = &signal {
            ends.push(flow.p0.left(&sig.q));
            ends.push(flow.p0.left(&sig.qm));
        }
        let mut rows: Vec<&[f64]> = p_rows.iter().map(|r| r.as_slice()).collect();
        rows.extend(ends.iter().map(|r| r.as_slice()));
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
            e_abs: h.q_e.iter().map(|v| v.abs()).collect(),
            off: n + ends.len(),
            q,
            qm,
            cheb,
            signal,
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
            coef: vec![0.0; crate::sim::flow::padded(CHEB)],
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

    /// One step from z into `out`: the state after Δ in out[..n], q and q̇ at Δ in out[n], out[n+1]
    /// (e and ė next when e is not the trigger: [`Kit::e_end`]), and with `integrals` the
    /// full-step rows' values from out[`off`].
    pub fn step(&mut self, z: &[f64], integrals: bool) {
        let s = match (&self.inner, integrals) {
            (Some(s), true) => s,
            _ => &self.outer,
        };
        s.apply(z, &mut self.out);
    }

    /// The trigger's Chebyshev series on the step from z.
    pub fn poly(&mut self, z: &[f64]) -> Cheb {
        self.cheb.apply(z, &mut self.coef);
        Cheb::new(&self.coef, self.flow.step)
    }

    /// e's Chebyshev series on the step from z (the trigger's when e is the trigger).
    pub fn e_poly(&mut self, z: &[f64]) -> Cheb {
        match &self.signal {
            Some(sig) => sig.cheb.apply(z, &mut self.coef),
            None => self.cheb.apply(z, &mut self.coef),
        }
        Cheb::new(&self.coef, self.flow.step)
    }

    /// e is the trigger: one series and one pair of end values serve both.
    pub fn e_is_trigger(&self) -> bool {
        self.signal.is_none()
    }

    /// e's rows e and ė = e M (for the metrics).
    pub fn e_rows(&self) -> (&[f64], &[f64]) {
        match &self.signal {
            Some(sig) => (&sig.q, &sig.qm),
            None => (&self.q, &self.qm),
        }
    }

    /// e and ė at the end of the last `step`.
    pub fn e_end(&self) -> (f64, f64) {
        let n = self.n;
        match self.signal {
            Some(_) => (self.out[n + 2], self.out[n + 3]),
            None => (self.out[n], self.out[n + 1]),
        }
    }

    /// e and ė in state z.
    pub fn e_at(&self, z: &[f64]) -> (f64, f64) {
        let (q, qm) = self.e_rows();
        (dot(q, &z[..self.n]), dot(qm, &z[..self.n]))
    }

    /// e's series agrees with the exact e at the eight Gauss–Legendre points of the step (the
    /// values `gl` of the rows gᵢ), to 10⁻¹¹ of |e| there or 10⁻¹³ of the rounding scale Σ|qᵢzᵢ|.
    pub fn trusted(&self, p: &Cheb, gl: &[f64], z: &[f64]) -> bool {
        let scale: f64 = self.e_abs.iter().zip(z).map(|(a, b)| (a * b).abs()).sum();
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
        res.signals.t.push(t);
        res.signals.r.push(self.outv[0]);
        res.signals.e.push(self.outv[1]);
        res.signals.u.push(self.outv[2]);
        res.signals.y.push(self.outv[3]);
        if self.has_x_reset {
            res.signals.x_reset.push(self.outv[4]);
        }
        if self.has_u_r {
            res.signals
                .u_r
                .push(self.outv[4 + usize::from(self.has_x_reset)]);
        }
    }

    /// The trigger q in state z.
    pub fn q_at(&self, z: &[f64]) -> f64 {
        dot(&self.q, &z[..self.n])
    }

    /// u_R in state z (None without a reset element).
    pub fn u_r(&self, z: &[f64]) -> Option<f64> {
        self.u_r_row.as_ref().map(|r| dot(r, &z[..self.n]))
    }

    /// q̇ in state z.
    pub fn dq_at(&self, z: &[f64]) -> f64 {
        dot(&self.qm, &z[..self.n])
    }
}

/// Add the piece [t, t + len] of the step from z (len ≤ Δ, no event inside) to the metrics: a
/// whole step inside the window from the stacked rows in `kit.out`, otherwise from e's series
/// (checked against the exact Gauss–Legendre values `gl`) or, failing that, exactly. e keeps
/// `sign` (it is the trigger, and the piece ends at its crossing), or may change sign (`None`).
/// `ends` are e's. `poly` caches e's series on the step.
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
            let p = *poly.get_or_insert_with(|| kit.e_poly(z));
            Some(if kit.trusted(&p, gl, z) {
                peak_between(&p, 0.0, len)
            } else {
                acc.extremum_exact(&kit.flow, &mut kit.sc, z, 0, ends.d_a)
            })
        } else {
            None
        };
        acc.full(t, &kit.out[kit.off..], s, ends, peak);
        return;
    }
    let p = *poly.get_or_insert_with(|| kit.e_poly(z));
    if kit.trusted(&p, gl, z) {
        acc.part(t, &p, 0.0, len, sign);
    } else {
        acc.part_exact(&kit.flow, &mut kit.sc, z, t, 0.0, len, sign);
    }
}
