//! The Lur'e form of a reset control loop (docs/conventions.md, "Closed-loop frequency analysis"): the reset
//! element R between four linear transfer functions,
//!
//! z = G_wz w + G_uz u_R,   y_R = G_wy w + G_uy u_R,   u_R = R(y_R),
//!
//! with w = r (exogenous), z = e (performance), y_R the reset input, u_R the reset output.
//!
//! The loop is held as paths, not as four finished transfer functions: the general loop of
//! docs/conventions.md ("The general loop"),
//!
//! e → C_pre → v ┬→ R ────┬→ (+) → C_post → y,   e = r − y,   R resets when q = C_s v crosses 0,
//!               └→ C_par ┘
//!
//! (C_post = C_pos G) gives, with L_par = C_post C_par C_pre (the purely linear loop through the
//! parallel path), G_wz = 1/(1 + L_par), G_uz = −C_post G_wz, G_wy = C_pre G_wz,
//! G_uy = C_pre G_uz. The trigger filter C_s is in no signal path: it moves the resets, which the
//! element's shaped HOSIDF carries (φ = −∠C_s(jω)), and it filters the predicted trigger whose
//! zero crossings are counted. The paper's loop has C_pre = C_s = 1, no C_par, and
//! C_post = L_lin (lead, PID, plant): G_wz = G_wy = 1, G_uz = G_uy = −L_lin.
//!
//! The blocks of the paths are [`Chain`]s (`lti`: series chains, each block evaluated by a
//! formula, through a [`Resolvent`] — a state space prepared for sweeps — or from data), held
//! together as the design's [`LoopChains`].

pub use crate::design::LoopChains;
pub use crate::lti::{Chain, Resolvent};

use num_complex::Complex64;

use crate::design::BuiltDesign;
use crate::element::ResetElement;
use crate::error::Result;
use crate::hosidf::{harmonics_at, Modal};

/// G_wz, G_uz, G_wy, G_uy at one complex frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LureAt {
    pub wz: Complex64,
    pub uz: Complex64,
    pub wy: Complex64,
    pub uy: Complex64,
}

/// G_wz, G_uz, G_wy, G_uy from C_pre, C_post and C_par at one s. Without a parallel path
/// G_wz = 1 exactly, so the paper's loop keeps G_uz = G_uy = −L_lin to the last bit.
fn lure_at(pre: Complex64, post: Complex64, par: Option<Complex64>) -> LureAt {
    let wz = match par {
        None => Complex64::new(1.0, 0.0),
        Some(p) => 1.0 / (1.0 + post * p * pre),
    };
    let uz = -post * wz;
    LureAt {
        wz,
        uz,
        wy: pre * wz,
        uy: pre * uz,
    }
}

/// How the reset element's describing functions are evaluated over a sweep.
#[derive(Debug, Clone)]
enum ElementPath {
    /// The modal HOSIDF (one eigen-decomposition per design).
    Modal(std::sync::Arc<Modal>),
    /// The direct formulas, for an A that is not safely diagonalisable.
    Direct,
    /// No reset element (a linear loop): R = 1.
    Linear,
}

/// A reset control loop in Lur'e form, prepared for frequency sweeps.
#[derive(Debug, Clone)]
pub struct LureForm {
    /// The reset element R; `None` for a linear loop (R = 1: H₁ = R_bl = 1, no harmonics).
    pub element: Option<ResetElement>,
    pre: Chain,
    trigger: Chain,
    parallel: Option<Chain>,
    post: Chain,
    base_linear: Option<Resolvent>,
    path: ElementPath,
}

impl LureForm {
    /// The loop of the module docs around `element`.
    pub fn new(element: Option<ResetElement>, chains: LoopChains) -> Result<Self> {
        let LoopChains {
            pre,
            trigger,
            parallel,
            post,
        } = chains;
        let base_linear = element
            .as_ref()
            .map(|e| Resolvent::new(&e.sys))
            .transpose()?;
        let path = match &element {
            None => ElementPath::Linear,
            Some(e) => Modal::of(e).map_or(ElementPath::Direct, ElementPath::Modal),
        };
        Ok(Self {
            element,
            pre,
            trigger,
            parallel,
            post,
            base_linear,
            path,
        })
    }

    /// The loop of a built design: its general loop's blocks, or the paper's loop (Fig.
    /// closed-loop: C_s = 1, no parallel path, C_post = lead · PI · tamed derivative · plant), as
    /// [`BuiltDesign::loop_chains`] gives them. For a PID design the loop is linear.
    pub fn from_design(design: &BuiltDesign) -> Result<Self> {
        Self::new(design.element.clone(), design.loop_chains()?)
    }

    /// The lowest frequency (rad/s) at which every path is defined (0 without data).
    pub fn w_min(&self) -> f64 {
        let par = self.parallel.as_ref().map_or(0.0, Chain::w_min);
        self.pre
            .w_min()
            .max(self.trigger.w_min())
            .max(self.post.w_min())
            .max(par)
    }

    /// C_pre, between e and the reset element's input v.
    pub fn pre(&self) -> &Chain {
        &self.pre
    }

    /// The shaping filter C_s in the trigger path.
    pub fn trigger(&self) -> &Chain {
        &self.trigger
    }

    /// The highest frequency (rad/s) at which every path is defined (∞ without data).
    pub fn w_max(&self) -> f64 {
        let par = self.parallel.as_ref().map_or(f64::INFINITY, Chain::w_max);
        self.pre
            .w_max()
            .min(self.trigger.w_max())
            .min(self.post.w_max())
            .min(par)
    }

    /// The parallel linear path C_par, if any.
    pub fn parallel(&self) -> Option<&Chain> {
        self.parallel.as_ref()
    }

    /// Everything after the sum (for the paper's loop, L_lin).
    pub fn post(&self) -> &Chain {
        &self.post
    }

    /// The four transfer functions at s.
    pub fn eval(&self, s: Complex64) -> LureAt {
        let pre = self.pre.eval(s);
        let post = self.post.eval(s);
        let par = self.parallel.as_ref().map(|p| p.eval(s));
        lure_at(pre, post, par)
    }

    /// The four transfer functions at every s\[k\] into out\[k\]; `work` is scratch space.
    pub fn eval_many(&self, s: &[Complex64], work: &mut Vec<Complex64>, out: &mut [LureAt]) {
        let k = s.len();
        work.resize(3 * k, Complex64::ZERO);
        let (pre, rest) = work.split_at_mut(k);
        let (post, par) = rest.split_at_mut(k);
        self.pre.eval_many(s, pre);
        self.post.eval_many(s, post);
        if let Some(p) = &self.parallel {
            p.eval_many(s, par);
        }
        for i in 0..k {
            let p = self.parallel.as_ref().map(|_| par[i]);
            out[i] = lure_at(pre[i], post[i], p);
        }
    }

    /// C_s at every s\[k\] into out\[k\].
    pub fn trigger_many(&self, s: &[Complex64], out: &mut [Complex64]) {
        self.trigger.eval_many(s, out);
    }

    /// R_bl at every s\[k\] into out\[k\] (1 for a linear loop).
    pub fn base_linear_element_many(&self, s: &[Complex64], out: &mut [Complex64]) {
        out.iter_mut().for_each(|o| *o = Complex64::new(1.0, 0.0));
        if let Some(r) = &self.base_linear {
            r.mul_many(s, out);
        }
    }

    /// G_wz at s.
    pub fn g_wz(&self, s: Complex64) -> Complex64 {
        self.eval(s).wz
    }

    /// G_uz at s.
    pub fn g_uz(&self, s: Complex64) -> Complex64 {
        self.eval(s).uz
    }

    /// G_wy at s.
    pub fn g_wy(&self, s: Complex64) -> Complex64 {
        self.eval(s).wy
    }

    /// G_uy at s.
    pub fn g_uy(&self, s: Complex64) -> Complex64 {
        self.eval(s).uy
    }

    /// The reset element's base-linear transfer function R_bl at s (1 for a linear loop).
    pub fn base_linear_element(&self, s: Complex64) -> Complex64 {
        self.base_linear
            .as_ref()
            .map_or(Complex64::new(1.0, 0.0), |r| r.eval(s))
    }

    /// The element's HOSIDF H_n(ω) for the listed orders into `out` (D included in H₁), with
    /// its resets moved by φ = −∠C_s(jω) (the shaped HOSIDF; φ = 0 is the paper's).
    pub(crate) fn element_hosidf(
        &self,
        w: f64,
        phi: f64,
        ns: &[usize],
        out: &mut [Complex64],
    ) -> Result<()> {
        match (&self.path, &self.element) {
            (ElementPath::Modal(m), _) if phi != 0.0 => m.harmonics_shaped(w, phi, ns, out),
            (ElementPath::Direct, Some(e)) if phi != 0.0 => {
                let h = crate::hosidf::harmonics_at_shaped(e, w, phi, ns)?;
                out.copy_from_slice(&h);
                Ok(())
            }
            (ElementPath::Modal(m), _) => m.harmonics(w, ns, out),
            (ElementPath::Direct, Some(e)) => {
                let h = harmonics_at(e, w, ns)?;
                out.copy_from_slice(&h);
                Ok(())
            }
            _ => {
                for (slot, &n) in out.iter_mut().zip(ns) {
                    *slot = if n == 1 {
                        Complex64::new(1.0, 0.0)
                    } else {
                        Complex64::ZERO
                    };
                }
                Ok(())
            }
        }
    }
}
