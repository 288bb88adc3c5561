//! The hybrid system of a run: the loop (or the element alone) and the reference generator as one
//! linear system ż = M z between resets, with the rows that read e, the trigger, r, u, y and the
//! resetting state off z, and z(0) on the base-linear steady state of the sines.
//!
//! The trigger is what must cross zero to reset (docs/conventions.md, "The general loop":
//! q = C_s v). Without a shaping filter it is e itself, and the engine then runs exactly as when
//! it watched e.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;

use crate::closed_loop::ClosedLoop;
use crate::element::ResetElement;
use crate::error::{Error, Result};
use crate::lti::{resolvent_apply, StateSpace};
use crate::sim::Reference;

/// A hybrid system ż = M z between resets; z = [x; ξ] with the reset element's states first in x.
#[derive(Debug, Clone, PartialEq)]
pub struct Hybrid {
    pub m: DMatrix<f64>,
    /// The signal e = q_e z: what the run records as `e` and its metrics integrate.
    pub q_e: RowDVector<f64>,
    /// The trigger q = trigger·z: the element resets when it crosses zero. Equal to `q_e` for
    /// every loop without a shaping filter in the trigger path.
    pub trigger: RowDVector<f64>,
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
        let q_e = row(&cl.c_e, cl.d_e, &h);
        // The paper's loop resets on e itself; a general loop on q = C_s C_pre e.
        let trigger = if cl.trigger_is_error {
            q_e.clone()
        } else {
            row(&cl.c_q, cl.d_q, &h)
        };
        Ok(Self {
            trigger,
            q_e,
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

    /// The element alone, driven by r (e = r), resetting on the zero crossings of r.
    pub fn open_loop(el: &ResetElement, reference: &Reference) -> Result<Self> {
        // C_s = 1 adds no state and gives trigger = e: the same system as before the trigger row.
        Self::open_loop_shaped(el, &StateSpace::gain(1.0), reference)
    }

    /// The element alone driven by v = r, resetting on the zero crossings of q = C_s v
    /// (docs/conventions.md, "HOSIDF with a shaping filter"). C_s's states follow the element's in
    /// z and are never reset; like the element's they start on their sinusoidal steady state, so
    /// q is periodic from t = 0.
    pub fn open_loop_shaped(
        el: &ResetElement,
        cs: &StateSpace,
        reference: &Reference,
    ) -> Result<Self> {
        // The fields are public: check the filter's dimensions and values as a new one would be.
        StateSpace::new(cs.a.clone(), cs.b.clone(), cs.c.clone(), cs.d)?;
        let (n, ns) = (el.order(), cs.order());
        let nx = n + ns;
        let mut a = DMatrix::zeros(nx, nx);
        a.view_mut((0, 0), (n, n)).copy_from(&el.sys.a);
        a.view_mut((n, n), (ns, ns)).copy_from(&cs.a);
        let mut b = DVector::zeros(nx);
        b.rows_mut(0, n).copy_from(&el.sys.b);
        b.rows_mut(n, ns).copy_from(&cs.b);
        let (m, h, xi) = augment(&a, &b, reference);
        let x0 = initial_state(&a, &b, reference)?;
        let mut z0 = DVector::zeros(m.nrows());
        z0.rows_mut(0, nx).copy_from(&x0);
        z0.rows_mut(nx, xi.len()).copy_from(&xi);
        let mut c_el = RowDVector::zeros(nx);
        c_el.columns_mut(0, n).copy_from(&el.sys.c);
        let mut c_s = RowDVector::zeros(nx);
        c_s.columns_mut(n, ns).copy_from(&cs.c);
        let u_row = row(&c_el, el.sys.d, &h);
        Ok(Self {
            q_e: row(&RowDVector::zeros(nx), 1.0, &h),
            trigger: row(&c_s, cs.d, &h),
            r_row: row(&RowDVector::zeros(nx), 1.0, &h),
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
            n_x: nx,
            m,
        })
    }

    /// e's value in state z.
    #[cfg(test)]
    pub(crate) fn e(&self, z: &DVector<f64>) -> f64 {
        self.q_e.dot(&z.transpose())
    }

    /// The trigger's value in state z.
    pub(crate) fn q(&self, z: &DVector<f64>) -> f64 {
        self.trigger.dot(&z.transpose())
    }
}
