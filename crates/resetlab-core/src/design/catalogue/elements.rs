//! The element kinds: their parameters, their default spec, get/set by name and their
//! realisation in rad/s. The ranges, defaults and tooltips are the app's sliders' (they were
//! written there first, and the app now reads them from here).

use nalgebra::{DMatrix, DVector, RowDVector};

use super::{find, Given, ParamSpec, Scale, Slot};
use crate::crone::Crone;
use crate::design::build::rad_s;
use crate::design::ElementSpec;
use crate::element::ResetElement;
use crate::error::{Error, Result};

const W_RA: ParamSpec = ParamSpec {
    name: "w_ra_hz",
    label: "ω_rα",
    unit: "Hz",
    range: (0.01, 1000.0),
    default: 2.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω_rα: corner of the reset lag (ω_r = α ω_rα); for a SOSRE ω_lb = ω_rα, for a FOSRE it sets ω_lb through eq:w_lb",
    rule: None,
};

const BETA: ParamSpec = ParamSpec {
    name: "beta",
    label: "β",
    unit: "",
    range: (0.0, 2.0),
    default: 1.0,
    scale: Scale::Linear,
    integer: false,
    tooltip: "β: damping of the base-linear element; lowering it brings ψ(ω_c) towards -90° (tuning step 5)",
    rule: None,
};

const GAMMA: ParamSpec = ParamSpec {
    name: "gamma",
    label: "γ",
    unit: "",
    range: (-1.0, 1.0),
    default: 0.2,
    scale: Scale::Linear,
    integer: false,
    tooltip: "γ: reset coefficient of the resetting state; γ -> -1 gives more phase lead and larger jumps (harmonics)",
    rule: None,
};

const W_RI: ParamSpec = ParamSpec {
    name: "w_ri_hz",
    label: "ω_ri",
    unit: "Hz",
    range: (0.01, 1000.0),
    default: 10.0,
    scale: Scale::Log,
    integer: false,
    tooltip:
        "ω_ri: corner of the PCI, where its resetting integral path equals its proportional path",
    rule: None,
};

const LAMBDA: ParamSpec = ParamSpec {
    name: "lambda",
    label: "λ",
    unit: "",
    range: (-0.99, 0.0),
    default: -0.4,
    scale: Scale::Linear,
    integer: false,
    tooltip: "λ -> -1: more phase lead, larger harmonics at low frequencies; λ = 0 removes ω_lb",
    rule: None,
};

const W_L: ParamSpec = ParamSpec {
    name: "w_l_hz",
    label: "ω_l",
    unit: "Hz",
    range: (0.001, 100.0),
    default: 2.5,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω_l: lower corner of the fractional operator (s/ω_l+1)^λ; raising it brings ψ closer to 0 below ω_lb without losing phase at crossover",
    rule: None,
};

/// Left out, ω_h = 10⁴ ω_l: the default here is that of the default ω_l.
const W_H: ParamSpec = ParamSpec {
    name: "w_h_hz",
    label: "ω_h",
    unit: "Hz",
    range: (1.0, 1e7),
    default: 2.5e4,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω_h: upper corner of the CRONE band (default 10^4 ω_l)",
    rule: None,
};

/// Left out, ⌈log₁₀(ω_h/ω_l)⌉ + 1: the default here is that of the default band.
const CRONE_N: ParamSpec = ParamSpec {
    name: "crone_n",
    label: "CRONE N",
    unit: "",
    range: (1.0, 12.0),
    default: 5.0,
    scale: Scale::Linear,
    integer: true,
    tooltip: "Number of CRONE zero/pole pairs (default: decades + 1)",
    rule: None,
};

/// One kind of reset element.
pub struct ElementEntry {
    /// The schema's `kind` (`ElementSpec::kind_name`).
    pub kind: &'static str,
    /// What it is, for the docs.
    pub title: &'static str,
    /// Its base-linear transfer function (A_ρ = I) and its reset, for the docs.
    pub law: &'static str,
    /// Its parameters, in the side panel's order.
    pub params: &'static [ParamSpec],
    /// It forms a CgLp: a lead D(s) matched to its lag exists (`design::LeadKind`).
    pub cglp: bool,
    /// What the side panel says in place of sliders, for a kind without any.
    pub note: Option<&'static str>,
    /// The spec with every parameter at its default; `None` for a kind not made from parameters
    /// (the general element is its matrices).
    template: Option<fn() -> ElementSpec>,
    /// The slots of `params`, in their order, if the spec is of this kind (else none).
    slots: fn(&mut ElementSpec) -> Vec<Slot<'_>>,
    /// The element in rad/s, if the spec is of this kind.
    build: fn(&ElementSpec) -> Result<ResetElement>,
}

impl std::fmt::Debug for ElementEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ElementEntry")
            .field("kind", &self.kind)
            .field("params", &self.params)
            .field("cglp", &self.cglp)
            .finish_non_exhaustive()
    }
}

fn not_this_kind(kind: &str, spec: &ElementSpec) -> Error {
    Error::Infeasible(format!(
        "the catalogue's {kind} entry was given a {} element",
        spec.kind_name()
    ))
}

impl ElementEntry {
    /// Whether a spec of this kind is made from its parameters (all but the general element).
    pub fn from_params(&self) -> bool {
        self.template.is_some()
    }

    /// The spec with every parameter at its default (optional ones left to their fallback).
    pub fn default_spec(&self) -> Option<ElementSpec> {
        self.template.map(|t| t())
    }

    /// The spec with the given values, the others at their defaults.
    pub fn spec(&self, values: &[(&str, f64)]) -> Result<ElementSpec> {
        let mut s = self.default_spec().ok_or_else(|| {
            Error::Infeasible(format!(
                "a {} element is given by its matrices, not by parameters",
                self.kind
            ))
        })?;
        for (name, v) in values {
            s.set_param(name, *v)?;
        }
        Ok(s)
    }

    /// This kind's default spec keeping what `old` gives of the same parameters (switching
    /// kind keeps ω_rα, β, γ where both kinds have them).
    pub fn switched_from(&self, old: Option<&ElementSpec>) -> Option<ElementSpec> {
        let mut s = self.default_spec()?;
        if let Some(old) = old {
            let mut old = old.clone();
            let old_slots = old.entry().ok().map(|e| (e.params, (e.slots)(&mut old)));
            if let Some((old_params, old_slots)) = old_slots {
                for (p, slot) in old_params.iter().zip(old_slots) {
                    if let Some(v) = slot.given() {
                        // A parameter the new kind lacks is simply not carried over.
                        let _ = s.set_param(p.name, v);
                    }
                }
            }
        }
        Some(s)
    }
}

impl ElementSpec {
    /// This kind's catalogue entry.
    pub fn entry(&self) -> Result<&'static ElementEntry> {
        super::element(self.kind_name()).ok_or_else(|| {
            Error::Infeasible(format!(
                "the element kind {} has no catalogue entry",
                self.kind_name()
            ))
        })
    }

    /// Parameter `name`'s value used by this element (a left-out ω_h or CRONE order: its
    /// default from the other parameters); `None` if this kind has no such parameter.
    pub fn param(&self, name: &str) -> Option<f64> {
        let e = self.entry().ok()?;
        if !e.params.iter().any(|p| p.name == name) {
            return None;
        }
        let mut s = self.clone();
        find(e.params, (e.slots)(&mut s), name).and_then(|(_, slot)| slot.get())
    }

    /// Store `v` as parameter `name` (no range check: the build does it); an error if this kind
    /// has no such parameter.
    pub fn set_param(&mut self, name: &str, v: f64) -> Result<()> {
        self.set_given(name, Given::Real(v))
    }

    pub(crate) fn set_given(&mut self, name: &str, v: Given) -> Result<()> {
        let kind = self.kind_name();
        let e = self.entry()?;
        match find(e.params, (e.slots)(self), name) {
            Some((p, slot)) => slot.set(p, v),
            None => Err(Error::Infeasible(format!(
                "a {kind} element has no parameter '{name}'"
            ))),
        }
    }

    /// Leave an optional parameter (ω_h, the CRONE order) to its default; false if this kind has
    /// no such parameter or it must be given.
    pub fn clear_param(&mut self, name: &str) -> bool {
        let Ok(e) = self.entry() else {
            return false;
        };
        find(e.params, (e.slots)(self), name).is_some_and(|(_, slot)| slot.clear())
    }

    /// Realise the element in rad/s.
    pub fn build(&self) -> Result<ResetElement> {
        (self.entry()?.build)(self)
    }
}

/// The slots of ω_rα, β, γ of a SORE or a SOSRE (the same fields; only the reset differs).
fn second_order_slots(s: &mut ElementSpec) -> Vec<Slot<'_>> {
    match s {
        ElementSpec::Sore {
            w_ra_hz,
            beta,
            gamma,
        }
        | ElementSpec::Sosre {
            w_ra_hz,
            beta,
            gamma,
        } => vec![Slot::Real(w_ra_hz), Slot::Real(beta), Slot::Real(gamma)],
        _ => Vec::new(),
    }
}

/// Every element kind, in the side panel's order.
pub const ELEMENTS: &[ElementEntry] = &[
    ElementEntry {
        kind: "clegg",
        title: "Clegg integrator",
        law: "1/s; the state resets to 0",
        params: &[],
        cglp: false,
        note: Some("Clegg integrator: no parameters"),
        template: Some(|| ElementSpec::Clegg),
        slots: |_| Vec::new(),
        build: |s| match s {
            ElementSpec::Clegg => Ok(ResetElement::clegg()),
            _ => Err(not_this_kind("clegg", s)),
        },
    },
    ElementEntry {
        kind: "gci",
        title: "Generalised Clegg integrator (GCI)",
        law: "1/s; x⁺ = γ x",
        params: &[GAMMA],
        cglp: false,
        note: None,
        template: Some(|| ElementSpec::Gci {
            gamma: GAMMA.default,
        }),
        slots: |s| match s {
            ElementSpec::Gci { gamma } => vec![Slot::Real(gamma)],
            _ => Vec::new(),
        },
        build: |s| match s {
            ElementSpec::Gci { gamma } => ResetElement::gci(*gamma),
            _ => Err(not_this_kind("gci", s)),
        },
    },
    ElementEntry {
        kind: "pci",
        title: "Proportional-Clegg integrator (PCI)",
        law: "1 + ω_ri/s; the integrator's state x⁺ = γ x",
        params: &[W_RI, GAMMA],
        cglp: false,
        note: None,
        template: Some(|| ElementSpec::Pci {
            w_ri_hz: W_RI.default,
            gamma: GAMMA.default,
        }),
        slots: |s| match s {
            ElementSpec::Pci { w_ri_hz, gamma } => vec![Slot::Real(w_ri_hz), Slot::Real(gamma)],
            _ => Vec::new(),
        },
        build: |s| match s {
            ElementSpec::Pci { w_ri_hz, gamma } => {
                ResetElement::pci(rad_s("ω_ri", *w_ri_hz)?, *gamma)
            }
            _ => Err(not_this_kind("pci", s)),
        },
    },
    ElementEntry {
        kind: "fore",
        title: "First-order reset element (GFORE, eq:fore)",
        law: "1/(s/ω_rα + 1); x⁺ = γ x",
        params: &[W_RA, GAMMA],
        cglp: true,
        note: None,
        template: Some(|| ElementSpec::Fore {
            w_ra_hz: W_RA.default,
            gamma: GAMMA.default,
        }),
        slots: |s| match s {
            ElementSpec::Fore { w_ra_hz, gamma } => vec![Slot::Real(w_ra_hz), Slot::Real(gamma)],
            _ => Vec::new(),
        },
        build: |s| match s {
            ElementSpec::Fore { w_ra_hz, gamma } => {
                ResetElement::fore(rad_s("ω_rα", *w_ra_hz)?, *gamma)
            }
            _ => Err(not_this_kind("fore", s)),
        },
    },
    ElementEntry {
        kind: "sore",
        title: "Second-order reset element (SORE, eq:sore)",
        law: "1/((s/ω_rα)² + 2βs/ω_rα + 1); both states reset by γ",
        params: &[W_RA, BETA, GAMMA],
        cglp: true,
        note: None,
        template: Some(|| ElementSpec::Sore {
            w_ra_hz: W_RA.default,
            beta: BETA.default,
            gamma: GAMMA.default,
        }),
        slots: second_order_slots,
        build: |s| match s {
            ElementSpec::Sore {
                w_ra_hz,
                beta,
                gamma,
            } => ResetElement::sore(rad_s("ω_rα", *w_ra_hz)?, *beta, *gamma),
            _ => Err(not_this_kind("sore", s)),
        },
    },
    ElementEntry {
        kind: "sosre",
        title: "Second-order single-state reset element (SOSRE)",
        law: "1/((s/ω_rα)² + 2βs/ω_rα + 1); only x₂ resets, by γ",
        params: &[W_RA, BETA, GAMMA],
        cglp: true,
        note: None,
        template: Some(|| ElementSpec::Sosre {
            w_ra_hz: W_RA.default,
            beta: BETA.default,
            gamma: GAMMA.default,
        }),
        slots: second_order_slots,
        build: |s| match s {
            ElementSpec::Sosre {
                w_ra_hz,
                beta,
                gamma,
            } => ResetElement::sosre(rad_s("ω_rα", *w_ra_hz)?, *beta, *gamma),
            _ => Err(not_this_kind("sosre", s)),
        },
    },
    ElementEntry {
        kind: "fosre",
        title: "Fractional-order single-state reset element (FOSRE, eq:fosre)",
        law: "1/((s/ω_l + 1)^(−λ)(s/ω_rα² + 2β/ω_rα) + 1), the fractional factor by CRONE on [ω_l, ω_h] with N pairs; only x₂ resets, by γ",
        params: &[LAMBDA, W_L, W_RA, BETA, GAMMA, W_H, CRONE_N],
        cglp: true,
        note: None,
        template: Some(|| ElementSpec::Fosre {
            w_ra_hz: W_RA.default,
            beta: BETA.default,
            gamma: GAMMA.default,
            lambda: LAMBDA.default,
            w_l_hz: W_L.default,
            w_h_hz: None,
            crone_n: None,
        }),
        slots: |s| match s {
            ElementSpec::Fosre {
                w_ra_hz,
                beta,
                gamma,
                lambda,
                w_l_hz,
                w_h_hz,
                crone_n,
            } => {
                // The fallbacks read ω_l before it is lent out.
                let w_h = w_h_hz.unwrap_or(1e4 * *w_l_hz);
                let n = Crone::default_order(*w_l_hz, w_h);
                vec![
                    Slot::Real(lambda),
                    Slot::Real(w_l_hz),
                    Slot::Real(w_ra_hz),
                    Slot::Real(beta),
                    Slot::Real(gamma),
                    Slot::Optional(w_h_hz, Some(w_h)),
                    Slot::Count(crone_n, n),
                ]
            }
            _ => Vec::new(),
        },
        build: |s| match s {
            ElementSpec::Fosre {
                w_ra_hz,
                beta,
                gamma,
                lambda,
                w_l_hz,
                w_h_hz,
                crone_n,
            } => {
                let w_h = w_h_hz.map(|f| rad_s("ω_h", f)).transpose()?;
                let crone = Crone::new(*lambda, rad_s("ω_l", *w_l_hz)?, w_h, *crone_n)?;
                ResetElement::fosre(rad_s("ω_rα", *w_ra_hz)?, *beta, *gamma, crone)
            }
            _ => Err(not_this_kind("fosre", s)),
        },
    },
    ElementEntry {
        kind: "general",
        title: "General reset element",
        law: "C(sI − A)⁻¹B + D; x⁺ = A_ρ x (given as matrices in the design JSON: a, b, c, d, a_rho)",
        params: &[],
        cglp: false,
        note: Some("User element (edit its JSON)"),
        template: None,
        slots: |_| Vec::new(),
        build: |s| match s {
            ElementSpec::General { a, b, c, d, a_rho } => {
                let n = b.len();
                // Refused before any n×n matrix is formed (a hostile file may carry any n).
                if n > crate::element::MAX_ELEMENT_STATES {
                    return Err(Error::Infeasible(format!(
                        "a general reset element of {n} states is beyond the limit of {} (docs/conventions.md, \"Input limits\")",
                        crate::element::MAX_ELEMENT_STATES
                    )));
                }
                let rows = |m: &Vec<Vec<f64>>, what: &str| -> Result<DMatrix<f64>> {
                    if m.len() != n || m.iter().any(|r| r.len() != n) {
                        return Err(Error::Dimension(format!(
                            "{what} must be {n}×{n} (B has {n} rows)"
                        )));
                    }
                    Ok(DMatrix::from_fn(n, n, |i, j| m[i][j]))
                };
                ResetElement::general(
                    rows(a, "A")?,
                    DVector::from_column_slice(b),
                    RowDVector::from_row_slice(c),
                    *d,
                    rows(a_rho, "A_ρ")?,
                )
            }
            _ => Err(not_this_kind("general", s)),
        },
    },
];
