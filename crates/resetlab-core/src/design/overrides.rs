//! Parameter overrides (CLI flags, app sliders), applied to a design in order. An override only
//! edits the schema; range checks happen when the design is built, so every entry point reports
//! out-of-range values the same way.

use super::{Design, ElementSpec};
use crate::error::{Error, Result};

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

fn no_param(param: &str, spec: &Option<ElementSpec>) -> Error {
    let kind = match spec {
        None => "no reset element".to_string(),
        Some(e) => format!("a {} element", e.kind_name()),
    };
    Error::Infeasible(format!("{param} does not apply: the design has {kind}"))
}

impl Design {
    /// Apply one override; an override the design has no place for is an error naming it.
    pub fn apply(&mut self, o: Override) -> Result<()> {
        use ElementSpec as E;
        let el = &mut self.element;
        match o {
            Override::Lambda(x) => match el {
                Some(E::Fosre { lambda, .. }) => *lambda = x,
                _ => return Err(no_param("λ (--lambda)", el)),
            },
            Override::WlHz(x) => match el {
                Some(E::Fosre { w_l_hz, .. }) => *w_l_hz = x,
                _ => return Err(no_param("ω_l (--w-l-hz)", el)),
            },
            Override::WhHz(x) => match el {
                Some(E::Fosre { w_h_hz, .. }) => *w_h_hz = Some(x),
                _ => return Err(no_param("ω_h (--w-h-hz)", el)),
            },
            Override::CroneN(x) => match el {
                Some(E::Fosre { crone_n, .. }) => *crone_n = Some(x),
                _ => return Err(no_param("CRONE N (--crone-n)", el)),
            },
            Override::WraHz(x) => match el {
                Some(E::Fore { w_ra_hz, .. })
                | Some(E::Sore { w_ra_hz, .. })
                | Some(E::Sosre { w_ra_hz, .. })
                | Some(E::Fosre { w_ra_hz, .. }) => *w_ra_hz = x,
                _ => return Err(no_param("ω_rα (--w-ra-hz)", el)),
            },
            Override::Beta(x) => match el {
                Some(E::Sore { beta, .. })
                | Some(E::Sosre { beta, .. })
                | Some(E::Fosre { beta, .. }) => *beta = x,
                _ => return Err(no_param("β (--beta)", el)),
            },
            Override::Gamma(x) => match el {
                Some(E::Gci { gamma })
                | Some(E::Fore { gamma, .. })
                | Some(E::Sore { gamma, .. })
                | Some(E::Sosre { gamma, .. })
                | Some(E::Fosre { gamma, .. }) => *gamma = x,
                _ => return Err(no_param("γ (--gamma)", el)),
            },
            Override::Alpha(x) => match &mut self.cglp {
                Some(c) => c.alpha = Some(x),
                None => {
                    return Err(Error::Infeasible(
                        "α (--alpha) does not apply: the design has no CgLp lead".into(),
                    ))
                }
            },
            Override::Kp(x) => self.controller.kp = Some(x),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
