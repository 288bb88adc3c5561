//! The general loop of a version-2 design (docs/conventions.md, "The general loop"):
//!
//! e = r − y, v = C_pre e, the reset element R driven by v and reset when q = C_s v crosses zero,
//! u = C_pos (u_R + C_par v), y = G u.
//!
//! Each block is a [`Chain`] of its factors: a factor with a formula is evaluated by it (a delay
//! exactly, e^{−jωτ}) and realised for the time domain (a delay by its Padé approximation), a
//! state-space factor through its prepared resolvent, measured data by interpolation only (no
//! realisation: the time simulation and the state-space checks then need a fitted model). The
//! loop's first-harmonic open loop is L₁ = C_pre (H₁ + C_par) C_pos G, its n-th harmonic
//! L_n = C_pre(jω) H_n C_pos(jnω) G(jnω) (n ≥ 3), H_n the shaped HOSIDF (φ = −∠C_s(jω)).

use num_complex::Complex64;

use super::{Block, LoopSpec};
use crate::catalogue::FactorSpec;
use crate::element::ResetElement;
use crate::error::{Error, Result};
use crate::hosidf::{harmonics_at, harmonics_at_shaped};
use crate::lti::Chain;
use crate::lti::StateSpace;

/// Most states one block may realise, and the whole loop (element, blocks, plant); a hostile
/// design is refused before any matrix of that size is formed (docs/conventions.md, "Input limits").
pub const MAX_BLOCK_STATES: usize = 80;
pub const MAX_LOOP_STATES: usize = 160;

/// The linear paths of a loop, as the Lur'e form reads them (`hosisf`); an empty chain is the unit gain.
#[derive(Debug, Clone)]
pub struct LoopChains {
    /// C_pre: e → v.
    pub pre: Chain,
    /// C_s: v → the trigger q.
    pub trigger: Chain,
    /// C_par: v → the sum (None: no parallel path).
    pub parallel: Option<Chain>,
    /// C_post = C_pos G: the sum → y.
    pub post: Chain,
}

impl LoopChains {
    /// The paper's paths: C_pre = C_s = 1, no C_par, and `post` after the element.
    pub fn series(post: Chain) -> Self {
        Self {
            pre: Chain::unit(),
            trigger: Chain::unit(),
            parallel: None,
            post,
        }
    }
}

/// The general loop, realised (rad/s).
#[derive(Debug, Clone)]
pub struct GeneralLoop {
    pub pre: Chain,
    pub trigger: Chain,
    pub par: Option<Chain>,
    /// C_pos with the crossover rule's gain (1 without the rule).
    pub pos: Chain,
    pub plant: Chain,
    /// The gain the crossover rule put in C_pos (1 without the rule).
    pub gain: f64,
}

/// The chain of a block's factors; `what` names the block in messages.
pub(crate) fn chain_of(block: &Block, what: &str) -> Result<Chain> {
    let mut chain = Chain::unit();
    let mut states = 0;
    for f in &block.factors {
        if let FactorSpec::Frf(data) = f {
            let interp = crate::frf::FrfInterp::new(data).map_err(|e| in_block(what, e))?;
            let band = (interp.w_min(), interp.w_max());
            let nan = Complex64::new(f64::NAN, f64::NAN);
            chain.push_data(
                format!("the FRF '{}' in {what}", data.name),
                band,
                move |s| interp.eval(s.im).unwrap_or(nan),
            );
            continue;
        }
        let sys = f.state_space().map_err(|e| in_block(what, e))?;
        states += sys.order();
        if states > MAX_BLOCK_STATES {
            return Err(Error::Infeasible(format!(
                "{what} realises more than {MAX_BLOCK_STATES} states (docs/conventions.md, \"Input limits\")"
            )));
        }
        match f {
            // A polynomial ratio through its balanced realisation's Schur form (as the paper's
            // plant always was): Horner's rule loses digits near lightly damped roots.
            FactorSpec::Ss { .. } | FactorSpec::Tf { .. } => chain.push(sys)?,
            _ => match prepared(f) {
                Some(eval) => chain.push_formula(sys, eval),
                None => {
                    let f = f.clone();
                    chain.push_formula(sys, move |s| f.eval(s));
                }
            },
        }
    }
    Ok(chain)
}

/// A factor's formula with its constants in rad/s worked out once (a sweep evaluates every
/// block at 20,000 × 16 points): the same transfer function as [`FactorSpec::eval`], whose
/// test `prepared_factors_are_their_formulas` compares them.
pub(super) fn prepared(
    f: &FactorSpec,
) -> Option<Box<dyn Fn(Complex64) -> Complex64 + Send + Sync>> {
    use std::f64::consts::TAU;
    let one = Complex64::new(1.0, 0.0);
    let inv = |f_hz: f64| 1.0 / (TAU * f_hz);
    Some(match *f {
        FactorSpec::Gain { k } => Box::new(move |_| Complex64::new(k, 0.0)),
        FactorSpec::Integrator => Box::new(move |s| one / s),
        FactorSpec::Pi { w_i_hz } => {
            let w = TAU * w_i_hz;
            Box::new(move |s| one + w / s)
        }
        FactorSpec::TamedDerivative { w_d_hz, w_t_hz } => {
            let (a, b) = (inv(w_d_hz), inv(w_t_hz));
            Box::new(move |s| (s * a + 1.0) / (s * b + 1.0))
        }
        FactorSpec::LeadLag { w_z_hz, w_p_hz } => {
            let (a, b) = (inv(w_z_hz), inv(w_p_hz));
            Box::new(move |s| (s * a + 1.0) / (s * b + 1.0))
        }
        FactorSpec::LowPass1 { w_hz } => {
            let a = inv(w_hz);
            Box::new(move |s| one / (s * a + 1.0))
        }
        FactorSpec::LowPass2 { w_hz, zeta } => {
            let a = inv(w_hz);
            Box::new(move |s| one / ((s * a) * (s * a) + s * (2.0 * zeta * a) + 1.0))
        }
        FactorSpec::Notch {
            w_n_hz,
            zeta_z,
            zeta_p,
        } => {
            let a = inv(w_n_hz);
            Box::new(move |s| {
                let x = s * a;
                let x2 = x * x + 1.0;
                (x2 + x * (2.0 * zeta_z)) / (x2 + x * (2.0 * zeta_p))
            })
        }
        FactorSpec::Delay { tau_s, .. } => Box::new(move |s| (-s * tau_s).exp()),
        _ => return None,
    })
}

fn in_block(what: &str, e: Error) -> Error {
    Error::Infeasible(format!("{what}: {e}"))
}

impl GeneralLoop {
    /// Realise the loop's blocks; the crossover rule (if asked) scales C_pos so that
    /// |L₁(jω_c)| = 1 with the element's first harmonic.
    pub fn build(spec: &LoopSpec, element: Option<&ResetElement>) -> Result<Self> {
        let opt = |b: &Option<Block>, what: &str| match b {
            Some(b) => chain_of(b, what),
            None => Ok(Chain::unit()),
        };
        let mut lp = Self {
            pre: opt(&spec.c_pre, "C_pre")?,
            trigger: opt(&spec.c_s, "C_s")?,
            par: spec
                .c_par
                .as_ref()
                .map(|b| chain_of(b, "C_par"))
                .transpose()?,
            pos: opt(&spec.c_pos, "C_pos")?,
            plant: chain_of(&spec.plant, "the plant G")?,
            gain: 1.0,
        };
        if spec.plant.factors.is_empty() {
            return Err(Error::Infeasible(
                "the general loop needs a plant G (at least one factor)".into(),
            ));
        }
        let states = element.map_or(0, ResetElement::order)
            + [&lp.pre, &lp.trigger, &lp.pos, &lp.plant]
                .iter()
                .map(|c| c.blocks().iter().map(StateSpace::order).sum::<usize>())
                .sum::<usize>();
        if states > MAX_LOOP_STATES {
            return Err(Error::Infeasible(format!(
                "the loop has {states} states, beyond the limit of {MAX_LOOP_STATES} (docs/conventions.md, \"Input limits\")"
            )));
        }
        if let Some(f_hz) = spec.crossover_rule_hz {
            let w_c = super::build::rad_s("the crossover rule's frequency", f_hz)?;
            let l = lp.l1(element, w_c, false)?.norm();
            if !(l.is_finite() && l > 0.0) {
                return Err(Error::Infeasible(format!(
                    "the crossover rule cannot scale C_pos: |L₁| = {l:e} at {f_hz} Hz"
                )));
            }
            lp.gain = 1.0 / l;
            lp.pos.push_formula(StateSpace::gain(lp.gain), {
                let g = lp.gain;
                move |_| Complex64::new(g, 0.0)
            });
        }
        Ok(lp)
    }

    /// φ(ω) = −∠C_s(jω): how far the trigger moves the resets (0 for C_s = 1).
    pub fn phi(&self, w: f64) -> f64 {
        if self.trigger.is_unit() {
            0.0
        } else {
            -self.trigger.eval(Complex64::new(0.0, w)).arg()
        }
    }

    /// The element's HOSIDF with the loop's trigger (shaped when C_s ≠ 1).
    pub fn element_harmonics(
        &self,
        element: &ResetElement,
        w: f64,
        ns: &[usize],
    ) -> Result<Vec<Complex64>> {
        let phi = self.phi(w);
        if phi == 0.0 {
            harmonics_at(element, w, ns)
        } else {
            harmonics_at_shaped(element, w, phi, ns)
        }
    }

    /// C_pos G at s (with the rule's gain).
    pub fn post(&self, s: Complex64) -> Complex64 {
        self.pos.eval(s) * self.plant.eval(s)
    }

    /// The highest frequency (rad/s) where every block is defined (data end there).
    pub fn w_max(&self) -> f64 {
        let par = self.par.as_ref().map_or(f64::INFINITY, Chain::w_max);
        self.pre
            .w_max()
            .min(self.trigger.w_max())
            .min(self.pos.w_max())
            .min(self.plant.w_max())
            .min(par)
    }

    /// The lowest frequency (rad/s) where every block is defined (0 without data).
    pub fn w_min(&self) -> f64 {
        let par = self.par.as_ref().map_or(0.0, Chain::w_min);
        self.pre
            .w_min()
            .max(self.trigger.w_min())
            .max(self.pos.w_min())
            .max(self.plant.w_min())
            .max(par)
    }

    /// The first-harmonic open loop L₁ = C_pre (H₁ + C_par) C_pos G, or with the element's
    /// base-linear system in place of H₁; without an element R = 1.
    pub fn l1(
        &self,
        element: Option<&ResetElement>,
        w: f64,
        base_linear: bool,
    ) -> Result<Complex64> {
        let r = match element {
            None => Complex64::new(1.0, 0.0),
            Some(el) if base_linear => el.sys.freq_response(w),
            Some(el) => self.element_harmonics(el, w, &[1])?[0],
        };
        Ok(self.l1_from(r, w))
    }

    /// L₁ from the element's first harmonic r at ω.
    pub fn l1_from(&self, r: Complex64, w: f64) -> Complex64 {
        let s = Complex64::new(0.0, w);
        let par = self.par.as_ref().map_or(Complex64::ZERO, |p| p.eval(s));
        self.pre.eval(s) * (r + par) * self.post(s)
    }

    /// L_n for n ≥ 2 from the element's n-th harmonic h at ω: C_pre(jω) h C_pos(jnω) G(jnω).
    pub fn ln_from(&self, h: Complex64, n: usize, w: f64) -> Complex64 {
        let s = Complex64::new(0.0, w);
        self.pre.eval(s) * h * self.post(Complex64::new(0.0, n as f64 * w))
    }

    /// The loop's paths for the closed-loop prediction.
    pub fn chains(&self) -> LoopChains {
        let mut post = self.pos.clone();
        post.append(&self.plant);
        LoopChains {
            pre: self.pre.clone(),
            trigger: self.trigger.clone(),
            parallel: self.par.clone(),
            post,
        }
    }
}

impl super::BuiltDesign {
    /// The loop's paths, for the closed-loop prediction and θ_N: a version-2 design's blocks
    /// ([`GeneralLoop::chains`]), or the paper's loop of a version-1 design (Fig. closed-loop):
    /// C_pre = C_s = 1, no C_par, C_post = lead (with its low-pass) · PI · tamed derivative ·
    /// plant. For a PID design the reset element is absent and the loop is linear. The lead and the
    /// PID are evaluated by their formulas (the lead's realisation has a feedthrough of
    /// (ω_f/ω_r)², which costs a Schur form digits at low frequencies), the plant through its
    /// realisation.
    pub fn loop_chains(&self) -> Result<LoopChains> {
        if let Some(g) = self.general() {
            return Ok(g.chains());
        }
        let mut post = Chain::unit();
        let w_f = self.w_f;
        let lead = self.lead.clone();
        // The FOSRE numerator's CRONE factor with its corners computed once (`Crone::eval`
        // recomputes them per call): (s/ω_r² + 2β/ω_r)/CRONE(s) + 1 (docs/conventions.md "CgLp").
        let crone = match &lead {
            Some(super::Lead {
                kind: super::LeadKind::Fosre { w_ra, beta, crone },
                alpha,
            }) => Some((alpha * w_ra, *beta, crone.zeros(), crone.poles())),
            _ => None,
        };
        post.push_formula(self.lead_state_space()?, move |s| {
            let one = Complex64::new(1.0, 0.0);
            match (&lead, &crone) {
                (Some(l), Some((w_r, beta, zeros, poles))) => {
                    let c: Complex64 = zeros
                        .iter()
                        .zip(poles)
                        .map(|(z, p)| (one + s / z) / (one + s / p))
                        .product();
                    ((s / (w_r * w_r) + 2.0 * beta / w_r) / c + 1.0) * l.lpf_eval(w_f, s)
                }
                (Some(l), None) => l.eval_no_lpf(s) * l.lpf_eval(w_f, s),
                (None, _) => 1.0 / ((s / w_f) * (s / w_f) + 2.0 * s / w_f + 1.0),
            }
        });
        let (kp, w_i, w_d, w_t) = (self.kp, self.w_i, self.w_d, self.w_t);
        post.push_formula(self.controller_state_space()?, move |s| {
            kp * (1.0 + w_i / s) * (s / w_d + 1.0) / (s / w_t + 1.0)
        });
        post.push(self.plant.clone())?;
        Ok(LoopChains::series(post))
    }
}

impl super::Design {
    /// The paper's loop of a version-1 design as a version-2 general loop, exactly: C_pre = C_s = 1,
    /// no C_par, C_pos = k_p · D(s) (with its low-pass, or the low-pass alone for a PID) · PI ·
    /// tamed derivative, G = the plant. α (plant-independent) is fixed at the value its rule
    /// gives; k_p is kept as a rule (`crossover_rule_hz` = ω_c) when the design leaves it to the
    /// rule, so that a plant swapped in later (a measured FRF) gets its own k_p.
    pub fn to_general(&self) -> Result<super::Design> {
        if self.loop_.is_some() {
            return Ok(self.clone());
        }
        let built = self.build()?;
        let c = &self.controller;
        let mut pos = Vec::new();
        if let Some(k) = c.kp {
            pos.push(FactorSpec::Gain { k });
        }
        let hz = crate::units::rad_s_to_hz;
        pos.push(match &built.lead {
            Some(lead) => {
                let (w_ra, beta, fractional) = match &lead.kind {
                    super::LeadKind::Fore { w_ra } => (*w_ra, None, None),
                    super::LeadKind::Second { w_ra, beta } => (*w_ra, Some(*beta), None),
                    super::LeadKind::Fosre { w_ra, beta, crone } => (
                        *w_ra,
                        Some(*beta),
                        Some(crate::catalogue::FractionalSpec {
                            lambda: crone.lambda,
                            w_l_hz: hz(crone.w_l),
                            w_h_hz: Some(hz(crone.w_h)),
                            crone_n: Some(crone.n),
                        }),
                    ),
                };
                FactorSpec::CglpLead {
                    w_r_hz: hz(lead.alpha * w_ra),
                    w_f_hz: c.w_f_hz,
                    beta,
                    fractional,
                }
            }
            None => FactorSpec::LowPass2 {
                w_hz: c.w_f_hz,
                zeta: 1.0,
            },
        });
        pos.push(FactorSpec::Pi { w_i_hz: c.w_i_hz });
        pos.push(FactorSpec::TamedDerivative {
            w_d_hz: c.w_d_hz,
            w_t_hz: c.w_t_hz,
        });
        let mut d = self.clone();
        d.version = Some(super::GENERAL_VERSION);
        d.cglp = None;
        d.loop_ = Some(LoopSpec {
            c_pre: None,
            c_s: None,
            c_par: None,
            c_pos: Some(Block { factors: pos }),
            plant: Block::of(FactorSpec::Tf {
                num: self.plant.num.clone(),
                den: self.plant.den.clone(),
            }),
            crossover_rule_hz: c.kp.is_none().then_some(c.w_c_hz),
        });
        Ok(d)
    }

    /// The design with its plant replaced by `plant` (a version-1 design becomes its general
    /// loop first, [`to_general`](Self::to_general)).
    pub fn with_plant(&self, plant: Block) -> Result<super::Design> {
        let mut d = self.to_general()?;
        if let Some(l) = d.loop_.as_mut() {
            l.plant = plant;
        }
        Ok(d)
    }
}
