//! The catalogue's entries for the block factors: each kind's parameters with their ranges,
//! defaults and tooltips, in the order of [`FactorSpec`]'s variants.

use super::{FactorEntry, FactorSpec, DEFAULT_PADE_ORDER, MAX_PADE_ORDER};
use crate::design::catalogue::{ParamSpec, Scale, Slot};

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
const W_I: ParamSpec = crate::design::catalogue::loop_params::W_I;
const W_D: ParamSpec = crate::design::catalogue::loop_params::W_D;
const W_T: ParamSpec = crate::design::catalogue::loop_params::W_T;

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

const TAU_S: ParamSpec = ParamSpec {
    name: "tau_s",
    label: "τ",
    unit: "s",
    range: (1e-5, 1e-2),
    default: 5e-4,
    scale: Scale::Log,
    integer: false,
    tooltip: "τ: the delay e^{−sτ}; its phase falls by 360° τ f, exact in frequency, a Padé approximation in time",
    rule: None,
};

const PADE_ORDER: ParamSpec = ParamSpec {
    name: "pade_order",
    label: "Padé N",
    unit: "",
    range: (1.0, MAX_PADE_ORDER as f64),
    default: DEFAULT_PADE_ORDER as f64,
    scale: Scale::Linear,
    integer: true,
    tooltip: "N: the order of the [N/N] Padé approximation the time simulation uses for the delay",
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
    FactorEntry {
        kind: "tf",
        title: "Transfer function",
        formula: "num(s)/den(s)",
        params: &[],
        template: || FactorSpec::Tf {
            num: vec![1.0],
            den: vec![1.0],
        },
        slots: |_| Vec::new(),
    },
    FactorEntry {
        kind: "zpk",
        title: "Zeros, poles, gain",
        formula: "k ∏(s − 2π z_i)/∏(s − 2π p_i), roots in Hz",
        params: &[],
        template: || FactorSpec::Zpk {
            zeros_hz: Vec::new(),
            poles_hz: Vec::new(),
            k: 1.0,
        },
        slots: |_| Vec::new(),
    },
    FactorEntry {
        kind: "ss",
        title: "State space",
        formula: "C (sI − A)⁻¹ B + D",
        params: &[],
        template: || FactorSpec::Ss {
            a: Vec::new(),
            b: Vec::new(),
            c: Vec::new(),
            d: 1.0,
        },
        slots: |_| Vec::new(),
    },
    FactorEntry {
        kind: "cglp-lead",
        title: "CgLp lead D(s)",
        formula: "D(s) of the CgLp with its low-pass (FORE, second-order or fractional)",
        params: &[],
        template: || FactorSpec::CglpLead {
            w_r_hz: 10.0,
            w_f_hz: 1500.0,
            beta: None,
            fractional: None,
        },
        slots: |_| Vec::new(),
    },
    FactorEntry {
        kind: "delay",
        title: "Delay",
        formula: "e^{−sτ} (time: [N/N] Padé)",
        params: &[TAU_S, PADE_ORDER],
        template: || FactorSpec::Delay {
            tau_s: TAU_S.default,
            pade_order: None,
        },
        slots: |s| match s {
            FactorSpec::Delay { tau_s, pade_order } => {
                vec![
                    Slot::Real(tau_s),
                    Slot::Count(pade_order, DEFAULT_PADE_ORDER),
                ]
            }
            _ => Vec::new(),
        },
    },
    FactorEntry {
        kind: "frf",
        title: "Measured FRF",
        formula: "G(jω) interpolated from data (log f; log|G| and unwrapped phase, cubic)",
        params: &[],
        template: || FactorSpec::Frf(crate::frf::FrfData::default()),
        slots: |_| Vec::new(),
    },
];
