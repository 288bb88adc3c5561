//! The design's own parameters (the controller's corners, k_p and the CgLp's α) and get/set by
//! name on a [`Design`], which also reaches its element's. The CLI's overrides are these setters
//! under their flag names. α, ω_f and ω_c are the app's sliders (their ranges and tooltips were
//! written there first); ω_i, ω_d, ω_t and k_p are not in the side panel, and their ranges are
//! around the paper's Table tab:params.

use super::{element, param, unknown_param, Given, ParamSpec, RuleSpec, Scale, Slot};
use crate::design::{CglpSpec, ControllerSpec, Design, ElementSpec, Override};
use crate::error::{Error, Result};

pub(super) const W_I: ParamSpec = ParamSpec {
    name: "w_i_hz",
    label: "ω_i",
    unit: "Hz",
    range: (0.1, 1000.0),
    default: 15.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω_i: corner of the PI k_p(1 + ω_i/s); below it the integrator raises the loop gain",
    rule: None,
};

pub(super) const W_D: ParamSpec = ParamSpec {
    name: "w_d_hz",
    label: "ω_d",
    unit: "Hz",
    range: (1.0, 1e4),
    default: 32.0,
    scale: Scale::Log,
    integer: false,
    tooltip:
        "ω_d: zero of the tamed derivative (s/ω_d + 1)/(s/ω_t + 1), where its phase lead starts",
    rule: None,
};

pub(super) const W_T: ParamSpec = ParamSpec {
    name: "w_t_hz",
    label: "ω_t",
    unit: "Hz",
    range: (10.0, 1e5),
    default: 705.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω_t: pole of the tamed derivative (s/ω_d + 1)/(s/ω_t + 1), where its phase lead ends",
    rule: None,
};

const W_F: ParamSpec = ParamSpec {
    name: "w_f_hz",
    label: "ω_f",
    unit: "Hz",
    range: (10.0, 1e5),
    default: 1500.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω_f: corner of the 2nd-order low-pass of D(s) (and of the PID)",
    rule: None,
};

const W_C: ParamSpec = ParamSpec {
    name: "w_c_hz",
    label: "ω_c",
    unit: "Hz",
    range: (1.0, 1e4),
    default: 150.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "ω_c: target crossover; k_p gives |L1(jω_c)| = 1",
    rule: None,
};

/// The range holds the rule's k_p of every preset (6 … 3650); the default is about that of the
/// CgLp presets.
const KP: ParamSpec = ParamSpec {
    name: "kp",
    label: "k_p",
    unit: "",
    range: (0.01, 1e4),
    default: 20.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "k_p: gain of the PI k_p(1 + ω_i/s), the loop's gain",
    rule: Some(RuleSpec {
        label: "k_p from rule",
        tooltip: "k_p gives |L1(jω_c)| = 1 (docs/conventions.md)",
    }),
};

const ALPHA: ParamSpec = ParamSpec {
    name: "alpha",
    label: "α",
    unit: "",
    range: (0.1, 10.0),
    default: 1.0,
    scale: Scale::Log,
    integer: false,
    tooltip: "α: ω_r = α ω_rα, the corner of the lead D(s)",
    rule: Some(RuleSpec {
        label: "α from rule",
        tooltip: "α gives the CgLp unit first-harmonic gain at ω_c (docs/conventions.md)",
    }),
};

/// The design's own parameters: the controller's (in the loop's order) and the CgLp's α.
pub const DESIGN_PARAMS: &[ParamSpec] = &[W_I, W_D, W_T, W_F, W_C, KP, ALPHA];

/// The slots of [`DESIGN_PARAMS`] in their order; `Err` says why one does not apply.
fn slots<'a>(
    c: &'a mut ControllerSpec,
    cglp: &'a mut Option<CglpSpec>,
) -> Vec<std::result::Result<Slot<'a>, &'static str>> {
    vec![
        Ok(Slot::Real(&mut c.w_i_hz)),
        Ok(Slot::Real(&mut c.w_d_hz)),
        Ok(Slot::Real(&mut c.w_t_hz)),
        Ok(Slot::Real(&mut c.w_f_hz)),
        Ok(Slot::Real(&mut c.w_c_hz)),
        Ok(Slot::Optional(&mut c.kp, None)),
        match cglp {
            Some(l) => Ok(Slot::Optional(&mut l.alpha, None)),
            None => Err("no CgLp lead"),
        },
    ]
}

/// "λ (--lambda) does not apply: the design has a sosre element": `shown` is how the caller
/// names the parameter (its flag, or its name).
/// Why a controller parameter has no place in a version-2 design.
const GENERAL: &str = "a general loop (version 2), whose controller is the factors of its blocks";

fn no_param(p: &ParamSpec, shown: &str, why: &str) -> Error {
    Error::Infeasible(format!(
        "{} ({shown}) does not apply: the design has {why}",
        p.label
    ))
}

fn element_kind(el: &Option<ElementSpec>) -> String {
    match el {
        None => "no reset element".to_string(),
        Some(e) => format!("a {} element", e.kind_name()),
    }
}

/// The flag of an override: `--` and the name with `-` for `_` (`w_ra_hz` → `--w-ra-hz`).
pub fn flag(name: &str) -> String {
    format!("--{}", name.replace('_', "-"))
}

impl Design {
    /// Parameter `name`'s value: `Ok(Some(v))` the value used (given, or a left-out ω_h or CRONE
    /// order's default), `Ok(None)` left to a rule that needs the built design (α, k_p: the
    /// values used are `BuiltDesign::lead`'s α and `BuiltDesign::kp`), an error if the design
    /// has no such parameter (a λ without a FOSRE, an α without a lead) or the name is unknown.
    pub fn param(&self, name: &str) -> Result<Option<f64>> {
        if let Some(i) = DESIGN_PARAMS.iter().position(|p| p.name == name) {
            if self.loop_.is_some() {
                return Err(no_param(&DESIGN_PARAMS[i], name, GENERAL));
            }
            let (mut c, mut cglp) = (self.controller.clone(), self.cglp.clone());
            return match slots(&mut c, &mut cglp).swap_remove(i) {
                Ok(slot) => Ok(slot.get()),
                Err(why) => Err(no_param(&DESIGN_PARAMS[i], name, why)),
            };
        }
        let p = param(name).ok_or_else(|| unknown_param(name))?;
        match self.element.as_ref().and_then(|e| e.param(name)) {
            Some(v) => Ok(Some(v)),
            None => Err(no_param(p, name, &element_kind(&self.element))),
        }
    }

    /// Store `v` as parameter `name` (no range check: the build does it, as for every entry
    /// point); an error if the design has no such parameter.
    pub fn set_param(&mut self, name: &str, v: f64) -> Result<()> {
        self.set_named(name, Given::Real(v), name)
    }

    /// Leave parameter `name` to its rule (α, k_p) or its default (ω_h, the CRONE order); an
    /// error if it has neither or the design has no such parameter.
    pub fn clear_param(&mut self, name: &str) -> Result<()> {
        let p = param(name).ok_or_else(|| unknown_param(name))?;
        let cleared = match DESIGN_PARAMS.iter().position(|q| q.name == name) {
            Some(_) if self.loop_.is_some() => return Err(no_param(p, name, GENERAL)),
            Some(i) => match slots(&mut self.controller, &mut self.cglp).swap_remove(i) {
                Ok(slot) => slot.clear(),
                Err(why) => return Err(no_param(p, name, why)),
            },
            None => match &mut self.element {
                Some(e) if e.param(name).is_some() => e.clear_param(name),
                _ => return Err(no_param(p, name, &element_kind(&self.element))),
            },
        };
        if cleared {
            Ok(())
        } else {
            Err(Error::Infeasible(format!(
                "{} ({name}) has no rule or default: it must be given",
                p.label
            )))
        }
    }

    /// Apply one CLI override: its catalogue parameter set, an override the design has no place
    /// for an error naming its flag.
    pub fn apply(&mut self, o: Override) -> Result<()> {
        let name = o.param();
        let v = match o {
            Override::CroneN(n) => Given::Count(n),
            _ => Given::Real(o.value()),
        };
        self.set_named(name, v, &flag(name))
    }

    fn set_named(&mut self, name: &str, v: Given, shown: &str) -> Result<()> {
        if let Some(i) = DESIGN_PARAMS.iter().position(|p| p.name == name) {
            let p = &DESIGN_PARAMS[i];
            if self.loop_.is_some() {
                return Err(no_param(p, shown, GENERAL));
            }
            return match slots(&mut self.controller, &mut self.cglp).swap_remove(i) {
                Ok(slot) => slot.set(p, v),
                Err(why) => Err(no_param(p, shown, why)),
            };
        }
        let p = param(name).ok_or_else(|| unknown_param(name))?;
        match &mut self.element {
            Some(e)
                if e.entry()
                    .is_ok_and(|x| x.params.iter().any(|q| q.name == name)) =>
            {
                e.set_given(name, v)
            }
            _ => Err(no_param(p, shown, &element_kind(&self.element))),
        }
    }

    /// Switch the element to `kind` (a catalogue kind made from parameters), keeping the
    /// parameters both kinds have, and the CgLp lead if the new kind forms one (a new lead
    /// applies the α rule).
    pub fn set_element_kind(&mut self, kind: &str) -> Result<()> {
        let entry = element(kind).filter(|e| e.from_params()).ok_or_else(|| {
            Error::Infeasible(format!(
                "unknown element kind '{kind}' (one made from parameters: {})",
                super::ELEMENTS
                    .iter()
                    .filter(|e| e.from_params())
                    .map(|e| e.kind)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        self.element = entry.switched_from(self.element.as_ref());
        self.cglp = entry.cglp.then(|| self.cglp.clone().unwrap_or_default());
        Ok(())
    }
}
