//! Block factors: the linear blocks a general loop (docs/conventions.md, "The general loop") is
//! multiplied from, as serde data in Hz ([`FactorSpec`]) with their frequency responses and
//! state-space realisations. `entries` holds their catalogue entries, `rational` the general
//! transfer functions (num/den, zeros/poles/gain, state space) and the delay's Padé realisation.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

mod entries;
mod rational;

pub use entries::FACTORS;
pub use rational::{Root, DEFAULT_PADE_ORDER, MAX_FACTOR_ORDER, MAX_PADE_ORDER};

use super::{find, Given, ParamSpec, Slot};
use crate::crone::Crone;
use crate::design::build::rad_s;
use crate::design::{Lead, LeadKind};
use crate::error::{finite, Error, Result};
use crate::lti::{StateSpace, KP_MAX};
use nalgebra::{DMatrix, DVector, RowDVector};

/// One linear factor of a loop; frequencies in Hz (`*_hz`), as in the design's schema.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FactorSpec {
    /// k.
    Gain { k: f64 },
    /// 1/s.
    Integrator,
    /// 1 + ω_i/s (its gain is a separate factor).
    Pi { w_i_hz: f64 },
    /// (s/ω_d + 1)/(s/ω_t + 1).
    TamedDerivative { w_d_hz: f64, w_t_hz: f64 },
    /// (s/ω_z + 1)/(s/ω_p + 1): a lead for ω_z < ω_p, a lag otherwise.
    LeadLag { w_z_hz: f64, w_p_hz: f64 },
    /// 1/(s/ω + 1).
    LowPass1 { w_hz: f64 },
    /// 1/((s/ω)² + 2ζ s/ω + 1).
    LowPass2 { w_hz: f64, zeta: f64 },
    /// ((s/ω_n)² + 2ζ_z s/ω_n + 1)/((s/ω_n)² + 2ζ_p s/ω_n + 1): |·| = ζ_z/ζ_p at ω_n.
    Notch {
        w_n_hz: f64,
        zeta_z: f64,
        zeta_p: f64,
    },
    /// num(s)/den(s), descending powers of s (s in rad/s), proper.
    Tf { num: Vec<f64>, den: Vec<f64> },
    /// k ∏(s − 2π z_i)/∏(s − 2π p_i): zeros and poles in Hz (s in rad/s), a complex root as
    /// [re, im] with its conjugate listed too; proper.
    Zpk {
        zeros_hz: Vec<Root>,
        poles_hz: Vec<Root>,
        k: f64,
    },
    /// C (sI − A)⁻¹ B + D, s in rad/s (a fitted model is one); A as rows.
    Ss {
        a: Vec<Vec<f64>>,
        b: Vec<f64>,
        c: Vec<f64>,
        d: f64,
    },
    /// The CgLp lead D(s) of docs/conventions.md with its low-pass (corner ω_f): FORE's
    /// (s/ω_r + 1)/(s/ω_f + 1) without β; ((s/ω_r)² + 2βs/ω_r + 1)/LPF₂ with β;
    /// ((s/ω_l + 1)^(−λ)(s/ω_r² + 2β/ω_r) + 1)/LPF₂ (the reciprocal CRONE factor) with β and
    /// `fractional`. A version-1 design's lead, written as a factor (`Design::to_general`).
    CglpLead {
        w_r_hz: f64,
        w_f_hz: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        beta: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        fractional: Option<FractionalSpec>,
    },
    /// Measured frequency-response data (a plant's FRF): interpolated in frequency, never
    /// extrapolated, no realisation (the time domain needs a fitted model, `resetlab fit`).
    Frf(crate::frf::FrfData),
    /// e^{−sτ}: exact in frequency; in time its [N/N] Padé approximation, N = `pade_order`
    /// (default [`DEFAULT_PADE_ORDER`]).
    Delay {
        tau_s: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pade_order: Option<usize>,
    },
}

/// The fractional part of a FOSRE lead: (s/ω_l + 1)^(−λ) by its CRONE approximation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FractionalSpec {
    pub lambda: f64,
    pub w_l_hz: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w_h_hz: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crone_n: Option<usize>,
}

/// 2π: the response takes rad/s, the spec is in Hz.
const TAU: f64 = std::f64::consts::TAU;

impl FactorSpec {
    /// The factor's frequency response at ω (rad/s), from its formula (no validation: a spec
    /// out of range gives what the formula gives; [`FactorSpec::state_space`] checks).
    pub fn response(&self, w: f64) -> Complex64 {
        self.eval(Complex64::new(0.0, w))
    }

    /// The factor's transfer function at a complex s (rad/s), from its formula.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        let one = Complex64::new(1.0, 0.0);
        let quad = |w_n: f64, zeta: f64| (s / w_n) * (s / w_n) + 2.0 * zeta * s / w_n + 1.0;
        match self {
            FactorSpec::Gain { k } => Complex64::new(*k, 0.0),
            FactorSpec::Integrator => one / s,
            FactorSpec::Pi { w_i_hz } => one + TAU * w_i_hz / s,
            FactorSpec::TamedDerivative { w_d_hz, w_t_hz } => {
                (s / (TAU * w_d_hz) + 1.0) / (s / (TAU * w_t_hz) + 1.0)
            }
            FactorSpec::LeadLag { w_z_hz, w_p_hz } => {
                (s / (TAU * w_z_hz) + 1.0) / (s / (TAU * w_p_hz) + 1.0)
            }
            FactorSpec::LowPass1 { w_hz } => one / (s / (TAU * w_hz) + 1.0),
            FactorSpec::LowPass2 { w_hz, zeta } => one / quad(TAU * w_hz, *zeta),
            FactorSpec::Notch {
                w_n_hz,
                zeta_z,
                zeta_p,
            } => quad(TAU * w_n_hz, *zeta_z) / quad(TAU * w_n_hz, *zeta_p),
            FactorSpec::Tf { num, den } => rational::horner(num, s) / rational::horner(den, s),
            FactorSpec::Zpk {
                zeros_hz,
                poles_hz,
                k,
            } => rational::zpk_eval(zeros_hz, poles_hz, *k, s),
            FactorSpec::Ss { a, b, c, d } => rational::ss_eval(a, b, c, *d, s),
            FactorSpec::Delay { tau_s, .. } => (-s * *tau_s).exp(),
            // One value: the interpolant is prepared per call (a loop's chain prepares it once).
            FactorSpec::Frf(data) => crate::frf::FrfInterp::new(data)
                .ok()
                .and_then(|i| i.eval(s.im))
                .unwrap_or(Complex64::new(f64::NAN, f64::NAN)),
            FactorSpec::CglpLead { w_f_hz, .. } => match self.lead() {
                Ok(l) => l.eval_no_lpf(s) * l.lpf_eval(TAU * w_f_hz, s),
                Err(_) => Complex64::new(f64::NAN, f64::NAN),
            },
        }
    }

    /// The factor as a validated state space (rad/s): frequencies in the core's range, ζ of a
    /// denominator in (0, 1000], of a numerator in [0, 1000], |k| ≤ 1e12.
    pub fn state_space(&self) -> Result<StateSpace> {
        match self {
            FactorSpec::Gain { k } => {
                let k = *k;
                if finite("k", k)?.abs() > KP_MAX {
                    return Err(Error::Parameter {
                        name: "k".into(),
                        requirement: "must be a finite number with |k| ≤ 1e12",
                        value: k,
                    });
                }
                Ok(StateSpace::gain(k))
            }
            FactorSpec::Integrator => Ok(StateSpace {
                a: DMatrix::zeros(1, 1),
                b: DVector::from_element(1, 1.0),
                c: RowDVector::from_element(1, 1.0),
                d: 0.0,
            }),
            FactorSpec::Pi { w_i_hz } => StateSpace::pi(1.0, rad_s("ω_i", *w_i_hz)?),
            FactorSpec::TamedDerivative { w_d_hz, w_t_hz } => {
                StateSpace::tamed_derivative(rad_s("ω_d", *w_d_hz)?, rad_s("ω_t", *w_t_hz)?)
            }
            FactorSpec::LeadLag { w_z_hz, w_p_hz } => {
                StateSpace::lead_lag(rad_s("ω_z", *w_z_hz)?, rad_s("ω_p", *w_p_hz)?)
            }
            FactorSpec::LowPass1 { w_hz } => StateSpace::low_pass1(rad_s("ω", *w_hz)?),
            FactorSpec::LowPass2 { w_hz, zeta } => Ok(second_order(
                rad_s("ω", *w_hz)?,
                damping("ζ", *zeta, false)?,
                [1.0, 0.0],
                0.0,
            )),
            FactorSpec::Notch {
                w_n_hz,
                zeta_z,
                zeta_p,
            } => {
                let w = rad_s("ω_n", *w_n_hz)?;
                let (zz, zp) = (
                    damping("ζ_z", *zeta_z, true)?,
                    damping("ζ_p", *zeta_p, false)?,
                );
                // N/D = 1 + 2(ζ_z − ζ_p)(s/ω)/D, and (s/ω)/D is the low-pass's second state.
                Ok(second_order(w, zp, [0.0, 2.0 * (zz - zp)], 1.0))
            }
            FactorSpec::Tf { num, den } => rational::tf_state_space(num, den),
            FactorSpec::Zpk {
                zeros_hz,
                poles_hz,
                k,
            } => rational::zpk_state_space(zeros_hz, poles_hz, *k),
            FactorSpec::Ss { a, b, c, d } => rational::ss_state_space(a, b, c, *d),
            FactorSpec::Delay { tau_s, pade_order } => {
                rational::pade(*tau_s, pade_order.unwrap_or(DEFAULT_PADE_ORDER))
            }
            FactorSpec::CglpLead { w_f_hz, .. } => self.lead()?.state_space(rad_s("ω_f", *w_f_hz)?),
            FactorSpec::Frf(data) => Err(Error::Infeasible(format!(
                "the FRF '{}' is measured data with no model: fit one (resetlab fit) for the time simulation and the state-space checks",
                data.name
            ))),
        }
    }

    /// A CgLp lead factor as the design's [`Lead`] (α = 1: ω_r is given), validated.
    pub fn lead(&self) -> Result<Lead> {
        let FactorSpec::CglpLead {
            w_r_hz,
            beta,
            fractional,
            ..
        } = self
        else {
            return Err(Error::Infeasible("not a CgLp lead factor".into()));
        };
        let w_ra = rad_s("ω_r", *w_r_hz)?;
        let kind = match (beta, fractional) {
            (None, None) => LeadKind::Fore { w_ra },
            (Some(beta), None) => LeadKind::Second {
                w_ra,
                beta: finite("β", *beta)?,
            },
            (Some(beta), Some(f)) => LeadKind::Fosre {
                w_ra,
                beta: finite("β", *beta)?,
                crone: Crone::new(
                    f.lambda,
                    rad_s("ω_l", f.w_l_hz)?,
                    f.w_h_hz.map(|w| rad_s("ω_h", w)).transpose()?,
                    f.crone_n,
                )?,
            },
            (None, Some(_)) => {
                return Err(Error::Infeasible(
                    "a fractional CgLp lead needs its β".into(),
                ))
            }
        };
        Ok(Lead { kind, alpha: 1.0 })
    }

    /// This kind's catalogue entry.
    pub fn entry(&self) -> &'static FactorEntry {
        let kind = match self {
            FactorSpec::Gain { .. } => 0,
            FactorSpec::Integrator => 1,
            FactorSpec::Pi { .. } => 2,
            FactorSpec::TamedDerivative { .. } => 3,
            FactorSpec::LeadLag { .. } => 4,
            FactorSpec::LowPass1 { .. } => 5,
            FactorSpec::LowPass2 { .. } => 6,
            FactorSpec::Notch { .. } => 7,
            FactorSpec::Tf { .. } => 8,
            FactorSpec::Zpk { .. } => 9,
            FactorSpec::Ss { .. } => 10,
            FactorSpec::CglpLead { .. } => 11,
            FactorSpec::Delay { .. } => 12,
            FactorSpec::Frf(_) => 13,
        };
        &FACTORS[kind]
    }

    /// Parameter `name`'s value; `None` if this kind has no such parameter.
    pub fn param(&self, name: &str) -> Option<f64> {
        let e = self.entry();
        let mut s = self.clone();
        find(e.params, (e.slots)(&mut s), name).and_then(|(_, slot)| slot.get())
    }

    /// Store `v` as parameter `name` (no range check: [`FactorSpec::state_space`] does it).
    pub fn set_param(&mut self, name: &str, v: f64) -> Result<()> {
        let e = self.entry();
        match find(e.params, (e.slots)(self), name) {
            Some((p, slot)) => slot.set(p, Given::Real(v)),
            None => Err(Error::Infeasible(format!(
                "a {} factor has no parameter '{name}'",
                e.kind
            ))),
        }
    }
}

/// ζ of a denominator (> 0: a finite response at ω) or of a numerator (≥ 0), at most 1000.
pub(super) fn damping(name: &'static str, zeta: f64, zero_ok: bool) -> Result<f64> {
    let low_ok = if zero_ok { zeta >= 0.0 } else { zeta > 0.0 };
    if zeta.is_finite() && low_ok && zeta <= 1000.0 {
        Ok(zeta)
    } else {
        Err(Error::Parameter {
            name: name.into(),
            requirement: if zero_ok {
                "must lie in [0, 1000]"
            } else {
                "must lie in (0, 1000]"
            },
            value: zeta,
        })
    }
}

/// x₁ = y_lp, x₂ = ẏ_lp/ω of the low-pass 1/((s/ω)² + 2ζ s/ω + 1) (both O(input), as in
/// `StateSpace::low_pass2`); output c x + d u: c = [1, 0], d = 0 is the low-pass and
/// c = [0, 2(ζ_z − ζ_p)], d = 1 the notch.
fn second_order(w: f64, zeta: f64, c: [f64; 2], d: f64) -> StateSpace {
    StateSpace {
        a: DMatrix::from_row_slice(2, 2, &[0.0, w, -w, -2.0 * zeta * w]),
        b: DVector::from_column_slice(&[0.0, w]),
        c: RowDVector::from_row_slice(&c),
        d,
    }
}

/// One kind of block factor.
pub struct FactorEntry {
    /// The schema's `kind`.
    pub kind: &'static str,
    pub title: &'static str,
    /// Its transfer function, for the docs.
    pub formula: &'static str,
    pub params: &'static [ParamSpec],
    template: fn() -> FactorSpec,
    slots: fn(&mut FactorSpec) -> Vec<Slot<'_>>,
}

impl std::fmt::Debug for FactorEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FactorEntry")
            .field("kind", &self.kind)
            .field("params", &self.params)
            .finish_non_exhaustive()
    }
}

impl FactorEntry {
    /// The factor with every parameter at its default.
    pub fn default_spec(&self) -> FactorSpec {
        (self.template)()
    }

    /// The factor with the given values, the others at their defaults.
    pub fn spec(&self, values: &[(&str, f64)]) -> Result<FactorSpec> {
        let mut s = self.default_spec();
        for (name, v) in values {
            s.set_param(name, *v)?;
        }
        Ok(s)
    }
}
