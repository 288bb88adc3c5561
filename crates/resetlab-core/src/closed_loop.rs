//! The closed loop of Fig. closed-loop as one state space, r → y, with the reset element's states
//! first: x = [x_R; x_T], e = r − y. Used by the stability checks and the time simulation.

use nalgebra::{DMatrix, DVector, RowDVector};

use crate::design::{BuiltDesign, GeneralLoop};
use crate::error::{Error, Result};
use crate::lti::StateSpace;

/// ẋ = A x + B r, with the outputs e, u_R (element output) and y as affine maps of (x, r).
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoop {
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    /// e = c_e x + d_e r
    pub c_e: RowDVector<f64>,
    pub d_e: f64,
    /// y = c_y x + d_y r
    pub c_y: RowDVector<f64>,
    pub d_y: f64,
    /// u_R = c_u x + d_u r (the reset element's output; e itself when there is no element)
    pub c_u: RowDVector<f64>,
    pub d_u: f64,
    /// The plant input (the control input of the paper's figures) = c_p x + d_p r.
    pub c_p: RowDVector<f64>,
    pub d_p: f64,
    /// The reset trigger q = c_q x + d_q r: the element resets when it crosses zero (e itself
    /// in the paper's loop; C_s C_pre e in a general loop).
    pub c_q: RowDVector<f64>,
    pub d_q: f64,
    /// True when the trigger is e itself (the paper's loop).
    pub trigger_is_error: bool,
    /// Number of reset-element states (they come first in x).
    pub n_element: usize,
}

/// Close the loop around `element` (None: a linear controller) followed by the linear controller
/// parts `pre` and the plant.
pub fn close_loop(
    element: Option<&StateSpace>,
    pre: &StateSpace,
    plant: &StateSpace,
) -> Result<ClosedLoop> {
    let tail = &pre.then(plant);
    let el = element.cloned().unwrap_or_else(|| StateSpace::gain(1.0));
    let (nr, nt) = (el.order(), tail.order());
    let n = nr + nt;
    // e = r − y, y = C_T x_T + D_T (C_R x_R + D_R e) ⇒ e (1 + D_T D_R) = r − C_T x_T − D_T C_R x_R.
    let den = 1.0 + tail.d * el.d;
    if den.abs() < 1e-12 {
        return Err(Error::Infeasible(
            "the loop has an ill-posed algebraic loop (1 + D_T D_R = 0)".into(),
        ));
    }
    let mut k_x = RowDVector::zeros(n);
    k_x.columns_mut(0, nr).copy_from(&(&el.c * (-tail.d / den)));
    k_x.columns_mut(nr, nt).copy_from(&(&tail.c * (-1.0 / den)));
    let k_r = 1.0 / den;
    // Open dynamics with e as an input, then substitute e = k_r r + K_x x.
    let mut a = DMatrix::zeros(n, n);
    a.view_mut((0, 0), (nr, nr)).copy_from(&el.a);
    a.view_mut((nr, nr), (nt, nt)).copy_from(&tail.a);
    a.view_mut((nr, 0), (nt, nr)).copy_from(&(&tail.b * &el.c));
    let mut b_e = DVector::zeros(n);
    b_e.rows_mut(0, nr).copy_from(&el.b);
    b_e.rows_mut(nr, nt).copy_from(&(&tail.b * el.d));
    let a = a + &b_e * &k_x;
    let b = &b_e * k_r;
    // u_R = C_R x_R + D_R e
    let mut c_u = RowDVector::zeros(n);
    c_u.columns_mut(0, nr).copy_from(&el.c);
    let c_u = c_u + &k_x * el.d;
    let d_u = el.d * k_r;
    // y = C_T x_T + D_T u_R
    let mut c_y = RowDVector::zeros(n);
    c_y.columns_mut(nr, nt).copy_from(&tail.c);
    let c_y = c_y + &c_u * tail.d;
    let d_y = tail.d * d_u;
    // Plant input: the output of `pre`, whose states come first among the tail's.
    let mut c_p = RowDVector::zeros(n);
    c_p.columns_mut(nr, pre.order()).copy_from(&pre.c);
    let c_p = c_p + &c_u * pre.d;
    let d_p = pre.d * d_u;
    Ok(ClosedLoop {
        a,
        b,
        c_q: k_x.clone(),
        d_q: k_r,
        trigger_is_error: true,
        c_e: k_x,
        d_e: k_r,
        c_y,
        d_y,
        c_u,
        d_u,
        c_p,
        d_p,
        n_element: if element.is_some() { nr } else { 0 },
    })
}

/// One signal of the loop as an affine function of the states and of e: `x·row + e·on_e`.
#[derive(Clone)]
struct Signal {
    row: RowDVector<f64>,
    on_e: f64,
}

impl Signal {
    /// self + k·other.
    fn plus_scaled(&self, k: f64, other: &Signal) -> Signal {
        Signal {
            row: &self.row + &other.row * k,
            on_e: self.on_e + other.on_e * k,
        }
    }
}

/// Close the general loop of docs/conventions.md ("The general loop"): e = r − y, v = C_pre e,
/// the element driven by v, the trigger q = C_s v, u = C_pos (u_R + C_par v), y = G u. States
/// [x_R; x_pre; x_s; x_par; x_pos; x_G], the element's first. Every signal is affine in (x, e);
/// the feedthroughs around the loop give e (1 + y_e) = r − y_x x, solved once.
pub fn close_general_loop(element: Option<&StateSpace>, g: &GeneralLoop) -> Result<ClosedLoop> {
    let el = element.cloned().unwrap_or_else(|| StateSpace::gain(1.0));
    let par = match &g.par {
        Some(p) => p.state_space()?,
        None => StateSpace::gain(0.0),
    };
    let blocks = [
        el,
        g.pre.state_space()?,
        g.trigger.state_space()?,
        par,
        g.pos.state_space()?,
        g.plant.state_space()?,
    ];
    let (r_, pre, trig, cpar, pos, plant) = (0, 1, 2, 3, 4, 5);
    let offsets: Vec<usize> = blocks
        .iter()
        .scan(0, |acc, b| {
            let o = *acc;
            *acc += b.order();
            Some(o)
        })
        .collect();
    let n: usize = blocks.iter().map(StateSpace::order).sum();
    // Block i's output C_i x_i + D_i (its input).
    let out = |i: usize, input: &Signal| -> Signal {
        let mut own = RowDVector::zeros(n);
        own.columns_mut(offsets[i], blocks[i].order())
            .copy_from(&blocks[i].c);
        Signal {
            row: own,
            on_e: 0.0,
        }
        .plus_scaled(blocks[i].d, input)
    };
    let e = Signal {
        row: RowDVector::zeros(n),
        on_e: 1.0,
    };
    let v = out(pre, &e);
    let q = out(trig, &v);
    let u_r = out(r_, &v);
    let p = out(cpar, &v);
    let sum = u_r.plus_scaled(1.0, &p);
    let u = out(pos, &sum);
    let y = out(plant, &u);
    // e = r − y ⇒ e (1 + y_e) = r − y_x x.
    let den = 1.0 + y.on_e;
    if den.abs() < 1e-12 {
        return Err(Error::Infeasible(
            "the loop has an ill-posed algebraic loop (1 + the feedthrough around it = 0)".into(),
        ));
    }
    let k_x = &y.row * (-1.0 / den);
    let k_r = 1.0 / den;
    let inputs = [&v, &e, &v, &v, &sum, &u];
    let mut a = DMatrix::zeros(n, n);
    let mut b_e = DVector::zeros(n);
    for (i, blk) in blocks.iter().enumerate() {
        let (o, m) = (offsets[i], blk.order());
        if m == 0 {
            continue;
        }
        a.view_mut((o, o), (m, m)).copy_from(&blk.a);
        let inp = inputs[i];
        let mut rows = a.view_mut((o, 0), (m, n));
        rows += &blk.b * &inp.row;
        b_e.rows_mut(o, m).axpy(inp.on_e, &blk.b, 1.0);
    }
    let a = a + &b_e * &k_x;
    let b = &b_e * k_r;
    let close = |sig: &Signal| (&sig.row + &k_x * sig.on_e, sig.on_e * k_r);
    let (c_e, d_e) = close(&e);
    let (c_y, d_y) = close(&y);
    let (c_u, d_u) = close(&u_r);
    let (c_p, d_p) = close(&u);
    let (c_q, d_q) = close(&q);
    Ok(ClosedLoop {
        a,
        b,
        c_e,
        d_e,
        c_y,
        d_y,
        c_u,
        d_u,
        c_p,
        d_p,
        c_q,
        d_q,
        trigger_is_error: g.pre.is_unit() && g.trigger.is_unit(),
        n_element: if element.is_some() {
            blocks[r_].order()
        } else {
            0
        },
    })
}

impl ClosedLoop {
    /// r → y as a state space.
    pub fn reference_to_output(&self) -> StateSpace {
        StateSpace {
            a: self.a.clone(),
            b: self.b.clone(),
            c: self.c_y.clone(),
            d: self.d_y,
        }
    }

    /// C_p of the H_β condition: the row whose zero crossings reset the element, with the sign
    /// of y (e = r − y): y's row in the paper's loop, −q's in a general loop with a C_pre or a
    /// trigger filter (the Theorem needs only that resets happen on C_p x = 0).
    pub fn reset_surface(&self) -> RowDVector<f64> {
        if self.trigger_is_error {
            self.c_y.clone()
        } else {
            -&self.c_q
        }
    }

    /// r → e (the sensitivity S for the base-linear loop).
    pub fn reference_to_error(&self) -> StateSpace {
        StateSpace {
            a: self.a.clone(),
            b: self.b.clone(),
            c: self.c_e.clone(),
            d: self.d_e,
        }
    }
}

impl BuiltDesign {
    /// The loop with the element's base-linear system (A_ρ = I) or, for a PID, the linear loop.
    pub fn base_linear_closed_loop(&self) -> Result<StateSpace> {
        Ok(self.closed_loop()?.reference_to_output())
    }

    /// The closed loop, element states first.
    pub fn closed_loop(&self) -> Result<ClosedLoop> {
        if let Some(g) = self.general() {
            return close_general_loop(self.element.as_ref().map(|e| &e.sys), g);
        }
        let pre = self
            .lead_state_space()?
            .then(&self.controller_state_space()?);
        close_loop(self.element.as_ref().map(|e| &e.sys), &pre, &self.plant)
    }
}

#[cfg(test)]
mod tests {
    use crate::presets::preset;
    use num_complex::Complex64;

    #[test]
    fn closed_loop_is_l_over_one_plus_l() {
        for name in ["set1-pid", "set1-fosre", "set2-sosre"] {
            let b = preset(name).unwrap().build().unwrap();
            let cl = b.closed_loop().unwrap();
            let t = cl.reference_to_output();
            let s_ = cl.reference_to_error();
            for &w in &[1.0, 10.0, 300.0, 3000.0] {
                let l = b.l1(w, true).unwrap();
                let expect_t = l / (1.0 + l);
                let expect_s = 1.0 / (1.0 + l);
                let s = Complex64::new(0.0, w);
                assert!(
                    (t.eval(s) - expect_t).norm() < 1e-9 * expect_t.norm(),
                    "{name} w={w}"
                );
                assert!(
                    (s_.eval(s) - expect_s).norm() < 1e-9 * expect_s.norm(),
                    "{name} w={w}"
                );
            }
            assert!(t.is_hurwitz().unwrap(), "{name} base-linear loop unstable");
        }
    }
}
