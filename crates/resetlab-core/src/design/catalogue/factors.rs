//! Block factors for the loop editor to come: the linear blocks a loop is multiplied from, as
//! serde data in Hz ([`FactorSpec`]) with their frequency responses and state-space realisations.
//! Not used by the design yet: today's loop is the fixed chain of `design`'s module doc, and a
//! later issue builds it from these.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::{find, Given, ParamSpec, Scale, Slot};
use crate::design::build::rad_s;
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
}

/// 2π: the response takes rad/s, the spec is in Hz.
const TAU: f64 = std::f64::consts::TAU;

impl FactorSpec {
    /// The factor's frequency response at ω (rad/s), from its formula (no validation: a spec
    /// out of range gives what the formula gives; [`FactorSpec::state_space`] checks).
    pub fn response(&self, w: f64) -> Complex64 {
        let s = Complex64::new(0.0, w);
        let one = Complex64::new(1.0, 0.0);
        let quad = |w_n: f64, zeta: f64| (s / w_n) * (s / w_n) + 2.0 * zeta * s / w_n + 1.0;
        match *self {
            FactorSpec::Gain { k } => Complex64::new(k, 0.0),
            FactorSpec::Integrator => one / s,
            FactorSpec::Pi { w_i_hz } => one + TAU * w_i_hz / s,
            FactorSpec::TamedDerivative { w_d_hz, w_t_hz } => {
                (s / (TAU * w_d_hz) + 1.0) / (s / (TAU * w_t_hz) + 1.0)
            }
            FactorSpec::LeadLag { w_z_hz, w_p_hz } => {
                (s / (TAU * w_z_hz) + 1.0) / (s / (TAU * w_p_hz) + 1.0)
            }
            FactorSpec::LowPass1 { w_hz } => one / (s / (TAU * w_hz) + 1.0),
            FactorSpec::LowPass2 { w_hz, zeta } => one / quad(TAU * w_hz, zeta),
            FactorSpec::Notch {
                w_n_hz,
                zeta_z,
                zeta_p,
            } => quad(TAU * w_n_hz, zeta_z) / quad(TAU * w_n_hz, zeta_p),
        }
    }

    /// The factor as a validated state space (rad/s): frequencies in the core's range, ζ of a
    /// denominator in (0, 1000], of a numerator in [0, 1000], |k| ≤ 1e12.
    pub fn state_space(&self) -> Result<StateSpace> {
        match *self {
            FactorSpec::Gain { k } => {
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
            FactorSpec::Pi { w_i_hz } => StateSpace::pi(1.0, rad_s("ω_i", w_i_hz)?),
            FactorSpec::TamedDerivative { w_d_hz, w_t_hz } => {
                StateSpace::tamed_derivative(rad_s("ω_d", w_d_hz)?, rad_s("ω_t", w_t_hz)?)
            }
            FactorSpec::LeadLag { w_z_hz, w_p_hz } => {
                StateSpace::lead_lag(rad_s("ω_z", w_z_hz)?, rad_s("ω_p", w_p_hz)?)
            }
            FactorSpec::LowPass1 { w_hz } => StateSpace::low_pass1(rad_s("ω", w_hz)?),
            FactorSpec::LowPass2 { w_hz, zeta } => Ok(second_order(
                rad_s("ω", w_hz)?,
                damping("ζ", zeta, false)?,
                [1.0, 0.0],
                0.0,
            )),
            FactorSpec::Notch {
                w_n_hz,
                zeta_z,
                zeta_p,
            } => {
                let w = rad_s("ω_n", w_n_hz)?;
                let (zz, zp) = (
                    damping("ζ_z", zeta_z, true)?,
                    damping("ζ_p", zeta_p, false)?,
                );
                // N/D = 1 + 2(ζ_z − ζ_p)(s/ω)/D, and (s/ω)/D is the low-pass's second state.
                Ok(second_order(w, zp, [0.0, 2.0 * (zz - zp)], 1.0))
            }
        }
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
fn damping(name: &'static str, zeta: f64, zero_ok: bool) -> Result<f64> {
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

const K: ParamSpec = ParamSpec {
    name: "k",
    label: "k",
    unit: "",
    range: (0.01, 100.0),
    default: 1.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "k: a static gain",
    rule: None,
};

/// The PI's and the tamed derivative's corners are the design's (one spec per name).
const W_I: ParamSpec = super::loop_params::W_I;
const W_D: ParamSpec = super::loop_params::W_D;
const W_T: ParamSpec = super::loop_params::W_T;

const W_Z: ParamSpec = ParamSpec {
    name: "w_z_hz",
    label: "ω_z",
    unit: "Hz",
    range: (0.1, 1e4),
    default: 50.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω_z: zero of (s/ω_z + 1)/(s/ω_p + 1); below ω_p a lead, above it a lag, with the most phase at √(ω_z ω_p)",
    rule: None,
};

const W_P: ParamSpec = ParamSpec {
    name: "w_p_hz",
    label: "ω_p",
    unit: "Hz",
    range: (0.1, 1e4),
    default: 500.0,
    scale: Scale::Log,
    integer: false,
    tooltip:
        "ω_p: pole of (s/ω_z + 1)/(s/ω_p + 1); the gain changes by ω_p/ω_z between the corners",
    rule: None,
};

const W: ParamSpec = ParamSpec {
    name: "w_hz",
    label: "ω",
    unit: "Hz",
    range: (1.0, 1e5),
    default: 1500.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω: corner of the low-pass; above it the gain falls by 20 dB per decade per order",
    rule: None,
};

const ZETA: ParamSpec = ParamSpec {
    name: "zeta",
    label: "ζ",
    unit: "",
    range: (0.05, 2.0),
    default: 1.0,
    scale: Scale::Linear,
    integer: false,
    tooltip: "ζ: damping of the low-pass; 1 is the critically damped low-pass of D(s); below 1/√2 the gain peaks near ω (1/(2ζ) at ω)",
    rule: None,
};

const W_N: ParamSpec = ParamSpec {
    name: "w_n_hz",
    label: "ω_n",
    unit: "Hz",
    range: (1.0, 1e4),
    default: 100.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω_n: centre of the notch, where its gain is ζ_z/ζ_p",
    rule: None,
};

const ZETA_Z: ParamSpec = ParamSpec {
    name: "zeta_z",
    label: "ζ_z",
    unit: "",
    range: (0.0, 1.0),
    default: 0.05,
    scale: Scale::Linear,
    integer: false,
    tooltip:
        "ζ_z: damping of the notch's zeros; the depth at ω_n is ζ_z/ζ_p (0: a zero on the axis)",
    rule: None,
};

const ZETA_P: ParamSpec = ParamSpec {
    name: "zeta_p",
    label: "ζ_p",
    unit: "",
    range: (0.01, 2.0),
    default: 0.5,
    scale: Scale::Linear,
    integer: false,
    tooltip: "ζ_p: damping of the notch's poles; larger is a wider notch",
    rule: None,
};

/// Every block factor, in the order of [`FactorSpec`]'s variants (`FactorSpec::entry` indexes
/// it; test `factor_entries_match_their_variants`).
pub const FACTORS: &[FactorEntry] = &[
    FactorEntry {
        kind: "gain",
        title: "Gain",
        formula: "k",
        params: &[K],
        template: || FactorSpec::Gain { k: K.default },
        slots: |s| match s {
            FactorSpec::Gain { k } => vec![Slot::Real(k)],
            _ => Vec::new(),
        },
    },
    FactorEntry {
        kind: "integrator",
        title: "Integrator",
        formula: "1/s",
        params: &[],
        template: || FactorSpec::Integrator,
        slots: |_| Vec::new(),
    },
    FactorEntry {
        kind: "pi",
        title: "PI (without its gain)",
        formula: "1 + ω_i/s",
        params: &[W_I],
        template: || FactorSpec::Pi {
            w_i_hz: W_I.default,
        },
        slots: |s| match s {
            FactorSpec::Pi { w_i_hz } => vec![Slot::Real(w_i_hz)],
            _ => Vec::new(),
        },
    },
    FactorEntry {
        kind: "tamed-derivative",
        title: "Tamed derivative",
        formula: "(s/ω_d + 1)/(s/ω_t + 1)",
        params: &[W_D, W_T],
        template: || FactorSpec::TamedDerivative {
            w_d_hz: W_D.default,
            w_t_hz: W_T.default,
        },
        slots: |s| match s {
            FactorSpec::TamedDerivative { w_d_hz, w_t_hz } => {
                vec![Slot::Real(w_d_hz), Slot::Real(w_t_hz)]
            }
            _ => Vec::new(),
        },
    },
    FactorEntry {
        kind: "lead-lag",
        title: "Lead/lag",
        formula: "(s/ω_z + 1)/(s/ω_p + 1)",
        params: &[W_Z, W_P],
        template: || FactorSpec::LeadLag {
            w_z_hz: W_Z.default,
            w_p_hz: W_P.default,
        },
        slots: |s| match s {
            FactorSpec::LeadLag { w_z_hz, w_p_hz } => vec![Slot::Real(w_z_hz), Slot::Real(w_p_hz)],
            _ => Vec::new(),
        },
    },
    FactorEntry {
        kind: "low-pass1",
        title: "First-order low-pass",
        formula: "1/(s/ω + 1)",
        params: &[W],
        template: || FactorSpec::LowPass1 { w_hz: W.default },
        slots: |s| match s {
            FactorSpec::LowPass1 { w_hz } => vec![Slot::Real(w_hz)],
            _ => Vec::new(),
        },
    },
    FactorEntry {
        kind: "low-pass2",
        title: "Second-order low-pass",
        formula: "1/((s/ω)² + 2ζ s/ω + 1)",
        params: &[W, ZETA],
        template: || FactorSpec::LowPass2 {
            w_hz: W.default,
            zeta: ZETA.default,
        },
        slots: |s| match s {
            FactorSpec::LowPass2 { w_hz, zeta } => vec![Slot::Real(w_hz), Slot::Real(zeta)],
            _ => Vec::new(),
        },
    },
    FactorEntry {
        kind: "notch",
        title: "Notch",
        formula: "((s/ω_n)² + 2ζ_z s/ω_n + 1)/((s/ω_n)² + 2ζ_p s/ω_n + 1)",
        params: &[W_N, ZETA_Z, ZETA_P],
        template: || FactorSpec::Notch {
            w_n_hz: W_N.default,
            zeta_z: ZETA_Z.default,
            zeta_p: ZETA_P.default,
        },
        slots: |s| match s {
            FactorSpec::Notch {
                w_n_hz,
                zeta_z,
                zeta_p,
            } => vec![Slot::Real(w_n_hz), Slot::Real(zeta_z), Slot::Real(zeta_p)],
            _ => Vec::new(),
        },
    },
];
