//! The reset laws a user is offered, and each law's one parameter described as the catalogue
//! describes parameters (name, label, unit, range, scale, tooltip), so that the app's law choice
//! and its slider, the lessons' slider and docs read one list. A new law: its `ResetLaw` variant,
//! its place in [`ResetLaw::OFFERED`] and, if it has a parameter, its arms below.

use super::ResetLaw;
use crate::catalogue::{ParamSpec, Scale};

/// τ: from far below the loop's ringing period to a tenth of a 0.2 Hz period (s).
const DWELL: ParamSpec = ParamSpec {
    name: "tau_s",
    label: "dwell time τ",
    unit: "s",
    range: (1e-5, 0.5),
    default: 1e-3,
    scale: Scale::Log,
    integer: false,
    tooltip: "Zero crossings of e within τ of the last reset are ignored",
    rule: None,
};

/// f_s: from a slow digital controller to far above the loop's bandwidth (Hz).
const SAMPLING: ParamSpec = ParamSpec {
    name: "f_s_hz",
    label: "sampling rate f_s",
    unit: "Hz",
    range: (50.0, 1e6),
    default: 1e4,
    scale: Scale::Log,
    integer: false,
    tooltip: "A digital controller: reset when sign e[k] ≠ sign e[k−1], at rate f_s",
    rule: None,
};

impl ResetLaw {
    /// The laws offered for choice, each with its parameter at its default.
    pub const OFFERED: [ResetLaw; 4] = [
        ResetLaw::Exact,
        ResetLaw::TwoReset,
        ResetLaw::Dwell {
            tau_s: DWELL.default,
        },
        ResetLaw::Sampled {
            f_s_hz: SAMPLING.default,
        },
    ];

    /// The law's parameter and its value, if it has one.
    pub fn param(&self) -> Option<(&'static ParamSpec, f64)> {
        match *self {
            ResetLaw::Dwell { tau_s } => Some((&DWELL, tau_s)),
            ResetLaw::Sampled { f_s_hz } => Some((&SAMPLING, f_s_hz)),
            ResetLaw::Exact | ResetLaw::TwoReset => None,
        }
    }

    /// The same law with its parameter set to `v` (a law without one is returned unchanged).
    #[must_use]
    pub fn with_param(self, v: f64) -> Self {
        match self {
            ResetLaw::Dwell { .. } => ResetLaw::Dwell { tau_s: v },
            ResetLaw::Sampled { .. } => ResetLaw::Sampled { f_s_hz: v },
            other => other,
        }
    }

    /// Whether `other` is the same law, whatever its parameter.
    pub fn same_kind(&self, other: &ResetLaw) -> bool {
        std::mem::discriminant(self) == std::mem::discriminant(other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_offered_law_parses_back_from_its_label_and_its_parameter_round_trips() {
        for law in ResetLaw::OFFERED {
            assert_eq!(ResetLaw::parse(&law.label()).ok(), Some(law));
            assert!(law.validated().is_ok(), "{law:?}");
            if let Some((spec, v)) = law.param() {
                assert_eq!(v, spec.default);
                assert!(spec.range.0 < v && v < spec.range.1);
                let moved = law.with_param(2.0 * v);
                assert!(moved.same_kind(&law));
                assert_eq!(moved.param().map(|(_, x)| x), Some(2.0 * v));
            } else {
                assert_eq!(law.with_param(3.0), law);
            }
        }
        let kinds: Vec<_> = ResetLaw::OFFERED
            .iter()
            .map(std::mem::discriminant)
            .collect();
        assert!((1..kinds.len()).all(|i| !kinds[..i].contains(&kinds[i])));
    }
}
