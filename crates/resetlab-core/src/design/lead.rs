//! The CgLp's linear lead D(s) (docs/conventions.md "CgLp"): a numerator matched to the element's lag, with
//! corner ω_r = α ω_rα, over the low-pass whose corner is the controller's ω_f.

use num_complex::Complex64;

use crate::crone::Crone;
use crate::element::{ElementKind, ResetElement};
use crate::error::{Error, Result};
use crate::lti::StateSpace;

/// The shape of D(s) numerator, per lag type; ω_r = α ω_rα.
#[derive(Debug, Clone, PartialEq)]
pub enum LeadKind {
    /// s/ω_r + 1 over a first-order low-pass (eq:fore).
    Fore { w_ra: f64 },
    /// (s/ω_r)² + 2βs/ω_r + 1 over the 2nd-order low-pass (eq:sore, also SOSRE).
    Second { w_ra: f64, beta: f64 },
    /// (s/ω_l+1)^(−λ)(s/ω_r² + 2β/ω_r) + 1 over the 2nd-order low-pass (eq:fosre), the fractional
    /// factor being the reciprocal CRONE approximation.
    Fosre { w_ra: f64, beta: f64, crone: Crone },
}

impl LeadKind {
    /// The lead that matches an element's lag; an element without one (Clegg, GCI, general) has
    /// no CgLp lead.
    pub fn for_element(el: &ResetElement) -> Result<Self> {
        match (el.kind, el.w_ra, el.beta, &el.crone) {
            (ElementKind::Fore, Some(w_ra), _, _) => Ok(LeadKind::Fore { w_ra }),
            (ElementKind::Sore | ElementKind::Sosre, Some(w_ra), Some(beta), _) => {
                Ok(LeadKind::Second { w_ra, beta })
            }
            (ElementKind::Fosre, Some(w_ra), Some(beta), Some(c)) => Ok(LeadKind::Fosre {
                w_ra,
                beta,
                crone: c.clone(),
            }),
            _ => Err(Error::Infeasible(format!(
                "no CgLp lead is defined for a {:?} element (FORE, SORE, SOSRE, FOSRE only)",
                el.kind
            ))),
        }
    }

    /// D's numerator at s (without its low-pass) for a given α.
    pub fn numerator(&self, alpha: f64, s: Complex64) -> Complex64 {
        match self {
            LeadKind::Fore { w_ra } => s / (alpha * w_ra) + 1.0,
            LeadKind::Second { w_ra, beta } => {
                let wr = alpha * w_ra;
                (s / wr) * (s / wr) + 2.0 * beta * s / wr + 1.0
            }
            LeadKind::Fosre { w_ra, beta, crone } => {
                let wr = alpha * w_ra;
                (s / (wr * wr) + 2.0 * beta / wr) / crone.eval(s) + 1.0
            }
        }
    }
}

/// The CgLp lead with its α.
#[derive(Debug, Clone, PartialEq)]
pub struct Lead {
    pub kind: LeadKind,
    pub alpha: f64,
}

impl Lead {
    /// D(s) including its low-pass with corner ω_f, as a proper state space.
    pub fn state_space(&self, w_f: f64) -> Result<StateSpace> {
        let lpf_den = [1.0 / (w_f * w_f), 2.0 / w_f, 1.0];
        match &self.kind {
            LeadKind::Fore { w_ra } => StateSpace::lead_lag(self.alpha * w_ra, w_f),
            LeadKind::Second { w_ra, beta } => {
                let wr = self.alpha * w_ra;
                StateSpace::from_num_den(&[1.0 / (wr * wr), 2.0 * beta / wr, 1.0], &lpf_den)
            }
            LeadKind::Fosre { w_ra, beta, crone } => {
                // D·LPF = (1/CRONE)·(s/ω_r² + 2β/ω_r)/LPF + 1/LPF: both parts proper.
                let wr = self.alpha * w_ra;
                let part = StateSpace::from_num_den(&[1.0 / (wr * wr), 2.0 * beta / wr], &lpf_den)?;
                Ok(part
                    .then(&crone.reciprocal_state_space())
                    .plus(&StateSpace::low_pass2(w_f)?))
            }
        }
    }

    /// D(s) without its low-pass.
    pub fn eval_no_lpf(&self, s: Complex64) -> Complex64 {
        self.kind.numerator(self.alpha, s)
    }

    /// The low-pass D uses: first order for FORE (eq:fore), second order otherwise.
    pub fn lpf_eval(&self, w_f: f64, s: Complex64) -> Complex64 {
        match self.kind {
            LeadKind::Fore { .. } => 1.0 / (s / w_f + 1.0),
            _ => 1.0 / ((s / w_f) * (s / w_f) + 2.0 * s / w_f + 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use num_complex::Complex64;

    use crate::presets::preset;

    #[test]
    fn lead_state_space_matches_its_formula() {
        for name in ["fore", "sore", "set1-sosre", "set1-fosre"] {
            let b = preset(name).unwrap().build().unwrap();
            let lead = b.lead.as_ref().unwrap();
            let ss = lead.state_space(b.w_f).unwrap();
            for &w in &[1.0, 30.0, 900.0, 1e4, 1e5] {
                let s = Complex64::new(0.0, w);
                let f = lead.eval_no_lpf(s) * lead.lpf_eval(b.w_f, s);
                assert!((ss.eval(s) - f).norm() < 1e-9 * f.norm(), "{name} w={w}");
            }
        }
    }
}
