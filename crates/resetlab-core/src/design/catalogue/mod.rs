//! The catalogue: every element kind, design parameter and block factor with its parameters —
//! machine name, label, unit, range, default, scale and tooltip — so that the app's sliders, the
//! CLI's override flags, a map's axes and `docs/catalogue.md` all read one list. A new element is
//! its constructor (`element`), its schema variant, its [`ElementEntry`] here and its tests.
//!
//! - [`ELEMENTS`]: the element kinds, with their parameters, whether they form a CgLp (have a
//!   lead), their default spec and their realisation ([`ElementSpec::build`] goes through them);
//!   get/set of a parameter by name on an [`ElementSpec`] ([`ElementSpec::param`],
//!   [`ElementSpec::set_param`]);
//! - [`DESIGN_PARAMS`]: the controller's parameters and α, with get/set by name on a [`Design`]
//!   ([`Design::param`], [`Design::set_param`], [`Design::clear_param`]), which also reach the
//!   element's; the CLI's overrides ([`Design::apply`]) are these calls under their flag names;
//! - [`FACTORS`]: the block factors of the coming loop editor ([`FactorSpec`]) with their
//!   frequency responses. The design does not use them yet (a later issue wires the loop from
//!   factors; today the loop is the fixed chain of `design`'s module doc);
//! - [`param`]: any parameter settable on a design, by name.
//!
//! A range is where a slider starts, not a validity limit: a design may carry a value outside it
//! (from a file or a link), the setters store it as given, and the build checks it (the core's
//! limits, docs/conventions.md).
//!
//! A parameter by name, as a map axis sets it, and a factor against its formula (a notch's gain
//! at its centre is ζ_z/ζ_p):
//!
//! ```
//! use resetlab_core::catalogue::{self, FactorSpec};
//! use resetlab_core::presets::preset;
//! # fn main() -> resetlab_core::Result<()> {
//! let mut d = preset("set1-fosre")?;
//! d.set_param("gamma", -0.3)?;
//! assert_eq!(d.param("gamma")?, Some(-0.3));
//! assert!(d.set_param("lambda", -0.2).is_ok() && preset("set1-sosre")?.param("lambda").is_err());
//! assert_eq!(catalogue::param("w_ra_hz").map(|p| p.slider_text()), Some("ω_rα (Hz)".into()));
//! let notch = FactorSpec::Notch { w_n_hz: 50.0, zeta_z: 0.1, zeta_p: 0.4 };
//! assert!((notch.response(2.0 * std::f64::consts::PI * 50.0).norm() - 0.25).abs() < 1e-12);
//! # Ok(())
//! # }
//! ```

#[cfg(doc)]
use crate::design::{Design, ElementSpec};

mod elements;
#[cfg(test)]
mod factor_tests;
mod factors;
mod loop_params;
mod markdown;
#[cfg(test)]
mod tests;

pub use elements::{ElementEntry, ELEMENTS};
pub use factors::{
    FactorEntry, FactorSpec, FractionalSpec, Root, DEFAULT_PADE_ORDER, FACTORS, MAX_FACTOR_ORDER,
    MAX_PADE_ORDER,
};
pub use loop_params::{flag, DESIGN_PARAMS};
pub use markdown::markdown;

use crate::error::{Error, Result};

/// How a slider moves along a parameter's range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// Equal steps per decade; the range is positive.
    Log,
}

/// A value that may be left to a rule of docs/conventions.md instead of being given (α, k_p):
/// what the app's checkbox says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RuleSpec {
    pub label: &'static str,
    pub tooltip: &'static str,
}

/// One parameter: its machine name (the schema's field, the CLI's flag with `-` for `_`, a map
/// axis), what a person reads (label, unit, tooltip) and where a slider puts it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// The schema's field name, e.g. `w_ra_hz`.
    pub name: &'static str,
    /// The symbol, e.g. `ω_rα`.
    pub label: &'static str,
    /// `Hz` or empty.
    pub unit: &'static str,
    /// The slider's usual range (lo, hi); values outside it remain representable.
    pub range: (f64, f64),
    pub default: f64,
    pub scale: Scale,
    /// A whole number (the CRONE order).
    pub integer: bool,
    pub tooltip: &'static str,
    /// `Some` where the value may be left to a rule that needs the built design.
    pub rule: Option<RuleSpec>,
}

impl ParamSpec {
    /// The slider's text: the label with its unit, e.g. `ω_rα (Hz)`, `γ`.
    pub fn slider_text(&self) -> String {
        if self.unit.is_empty() {
            self.label.to_string()
        } else {
            format!("{} ({})", self.label, self.unit)
        }
    }
}

/// A value to store: a number, or a count as the CLI's `--crone-n` parses it (kept exact).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Given {
    Real(f64),
    Count(usize),
}

impl Given {
    fn real(self) -> f64 {
        match self {
            Given::Real(v) => v,
            Given::Count(n) => n as f64,
        }
    }
}

/// Where a parameter lives in a spec: what get and set by name go through.
pub(crate) enum Slot<'a> {
    /// A number always given.
    Real(&'a mut f64),
    /// A number that may be left out; `fallback` is what is used then, where it follows from the
    /// other parameters without building (ω_h = 10⁴ ω_l), `None` where a rule needs the built
    /// design (α, k_p).
    Optional(&'a mut Option<f64>, Option<f64>),
    /// A whole number that may be left out, with the count used then.
    Count(&'a mut Option<usize>, usize),
}

impl Slot<'_> {
    /// The value used, where known without building.
    fn get(&self) -> Option<f64> {
        match self {
            Slot::Real(x) => Some(**x),
            Slot::Optional(x, fallback) => x.or(*fallback),
            Slot::Count(n, fallback) => Some(n.unwrap_or(*fallback) as f64),
        }
    }

    /// The value given in the spec (not a fallback).
    fn given(&self) -> Option<f64> {
        match self {
            Slot::Real(x) => Some(**x),
            Slot::Optional(x, _) => **x,
            Slot::Count(n, _) => n.map(|n| n as f64),
        }
    }

    /// Store `v` as given; a count must be a whole number ≥ 0. No range check: the build does it.
    fn set(self, p: &ParamSpec, v: Given) -> Result<()> {
        match (self, v) {
            (Slot::Real(x), v) => *x = v.real(),
            (Slot::Optional(x, _), v) => *x = Some(v.real()),
            (Slot::Count(n, _), Given::Count(c)) => *n = Some(c),
            (Slot::Count(n, _), Given::Real(v)) => {
                if !(v.is_finite() && v >= 0.0 && v.fract() == 0.0) {
                    return Err(Error::Parameter {
                        name: p.label.into(),
                        requirement: "must be a whole number ≥ 0",
                        value: v,
                    });
                }
                // Saturates beyond usize::MAX, which no build accepts.
                *n = Some(v as usize);
            }
        }
        Ok(())
    }

    /// Leave the value to its rule or fallback; false for a value that must be given.
    fn clear(self) -> bool {
        match self {
            Slot::Real(_) => false,
            Slot::Optional(x, _) => {
                *x = None;
                true
            }
            Slot::Count(n, _) => {
                *n = None;
                true
            }
        }
    }
}

/// A parameter settable on a design (the element's or the loop's) by its name: what a map axis
/// or a script names. Names shared by several kinds (γ, β, ω_rα) have one spec (test
/// `shared_names_have_one_spec_and_defaults_lie_in_their_ranges`). Block factors' parameters
/// are per factor: see [`FactorEntry::params`].
pub fn param(name: &str) -> Option<&'static ParamSpec> {
    DESIGN_PARAMS
        .iter()
        .chain(ELEMENTS.iter().flat_map(|e| e.params.iter()))
        .find(|p| p.name == name)
}

/// Every name [`param`] knows, each once, loop parameters first.
pub fn param_names() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = Vec::new();
    for p in DESIGN_PARAMS
        .iter()
        .chain(ELEMENTS.iter().flat_map(|e| e.params.iter()))
    {
        if !names.contains(&p.name) {
            names.push(p.name);
        }
    }
    names
}

fn unknown_param(name: &str) -> Error {
    Error::Infeasible(format!(
        "unknown parameter '{name}' (the catalogue's parameters: {})",
        param_names().join(", ")
    ))
}

/// The entry of a kind of element by its schema name (`fosre`).
pub fn element(kind: &str) -> Option<&'static ElementEntry> {
    ELEMENTS.iter().find(|e| e.kind == kind)
}

/// The entry of a kind of factor by its schema name (`lead-lag`).
pub fn factor(kind: &str) -> Option<&'static FactorEntry> {
    FACTORS.iter().find(|e| e.kind == kind)
}

/// The slot of parameter `name` among `params` and their `slots` (in the same order).
fn find<'a>(
    params: &'static [ParamSpec],
    slots: Vec<Slot<'a>>,
    name: &str,
) -> Option<(&'static ParamSpec, Slot<'a>)> {
    params.iter().zip(slots).find(|(p, _)| p.name == name)
}
