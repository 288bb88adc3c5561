//! Parameter overrides (the CLI's flags), applied to a design in order by [`Design::apply`]
//! (in `catalogue`: an override is its catalogue parameter set by name). An override only edits
//! the schema; range checks happen when the design is built, so every entry point reports
//! out-of-range values the same way.

#[cfg(doc)]
use super::Design;

/// One parameter override.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Override {
    Lambda(f64),
    WlHz(f64),
    WhHz(f64),
    CroneN(usize),
    WraHz(f64),
    Beta(f64),
    Gamma(f64),
    Alpha(f64),
    Kp(f64),
}

/// The catalogue names of the overrides, in the order the CLI applies them (docs/cli.md); the
/// flag is `--` and the name with `-` for `_`.
pub const OVERRIDE_PARAMS: &[&str] = &[
    "lambda", "w_l_hz", "w_h_hz", "crone_n", "w_ra_hz", "beta", "gamma", "alpha", "kp",
];

impl Override {
    /// The catalogue parameter it sets (`catalogue::param`); [`Design::apply`] sets it.
    pub fn param(&self) -> &'static str {
        match self {
            Override::Lambda(_) => "lambda",
            Override::WlHz(_) => "w_l_hz",
            Override::WhHz(_) => "w_h_hz",
            Override::CroneN(_) => "crone_n",
            Override::WraHz(_) => "w_ra_hz",
            Override::Beta(_) => "beta",
            Override::Gamma(_) => "gamma",
            Override::Alpha(_) => "alpha",
            Override::Kp(_) => "kp",
        }
    }

    /// The value it carries.
    pub fn value(&self) -> f64 {
        match *self {
            Override::CroneN(n) => n as f64,
            Override::Lambda(x)
            | Override::WlHz(x)
            | Override::WhHz(x)
            | Override::WraHz(x)
            | Override::Beta(x)
            | Override::Gamma(x)
            | Override::Alpha(x)
            | Override::Kp(x) => x,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::ElementSpec;
    use crate::presets::preset;

    #[test]
    fn overrides_apply_or_explain() {
        let mut d = preset("set1-fosre").unwrap();
        d.apply(Override::Lambda(-0.2)).unwrap();
        d.apply(Override::WraHz(3.0)).unwrap();
        assert!(
            matches!(d.element, Some(ElementSpec::Fosre { lambda, w_ra_hz, .. }) if lambda == -0.2 && w_ra_hz == 3.0)
        );
        let mut s = preset("set1-sosre").unwrap();
        let e = s.apply(Override::Lambda(-0.2)).unwrap_err();
        assert!(e.to_string().contains("sosre"), "{e}");
        let mut p = preset("set1-pid").unwrap();
        assert!(p.apply(Override::Gamma(0.1)).is_err());
        assert!(p.apply(Override::Alpha(1.0)).is_err());
        // Out-of-range values are caught when the design is built.
        let mut d = preset("set1-fosre").unwrap();
        d.apply(Override::Gamma(2.0)).unwrap();
        assert!(d.build().is_err());
        let mut d = preset("set1-fosre").unwrap();
        d.apply(Override::Lambda(0.5)).unwrap();
        assert!(d.build().is_err());
        let mut d = preset("set1-fosre").unwrap();
        d.apply(Override::CroneN(0)).unwrap();
        assert!(d.build().is_err());
        let mut d = preset("set1-pid").unwrap();
        d.controller.w_c_hz = f64::NAN;
        assert!(d.build().is_err());
    }
}
