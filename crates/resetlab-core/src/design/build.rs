//! Realising a design in rad/s: the element, the lead with its α, and the linear tail after the
//! element — its blocks realised once, with k_p = 1, and shared by the k_p rule, the margins, the
//! open-loop HOSIDF and the tuning guideline. The tail's frequency response is the product of the
//! blocks' responses (a series connection): each block is a small solve, and the PI's
//! integrator keeps its exact zero pole, which one dense solve of the chained realisation blurs
//! at low frequencies.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::lead::{Lead, LeadKind};
use super::rules::{alpha_rule, kp_rule};
use super::{Design, ElementSpec};
use crate::element::ResetElement;
use crate::error::{frequency, positive, Error, Result};
use crate::hosidf::{harmonics_at, hosidf, HosidfResponse};
use crate::lti::{StateSpace, KP_MAX};
use crate::units::hz_to_rad_s;

/// A frequency of the schema (Hz) in rad/s, inside the core's frequency range.
pub(in crate::design) fn rad_s(name: &'static str, f_hz: f64) -> Result<f64> {
    frequency(name, hz_to_rad_s(f_hz))
}

/// α ∈ [1e-3, 1e3]: ω_r = α ω_rα sets the lead's zeros, whose realisation carries (ω_f/ω_r)²;
/// α = 1e-77 made it overflow to NaN (found by the fuzz).
fn alpha_in_range(alpha: f64) -> Result<f64> {
    if (1e-3..=1e3).contains(&alpha) {
        Ok(alpha)
    } else {
        Err(Error::Parameter {
            name: "α (ω_r = α ω_rα)".into(),
            requirement: "must lie in [0.001, 1000]",
            value: alpha,
        })
    }
}

/// k_p, given or from the rule, must keep every loop gain and state inside f64.
fn kp_in_range(kp: f64) -> Result<f64> {
    if kp.is_finite() && kp.abs() <= KP_MAX {
        Ok(kp)
    } else {
        Err(Error::Parameter {
            name: "k_p".into(),
            requirement: "must be a finite number with |k_p| ≤ 1e12",
            value: kp,
        })
    }
}

fn no_element() -> Error {
    Error::Infeasible(
        "the design has no reset element (a PID): its HOSIDF is its linear frequency response with no higher harmonics".into(),
    )
}

impl Design {
    /// Realise only the reset element: all that the element's own analyses need (its HOSIDF, ψ,
    /// Lemma 1, the open-loop simulation). Neither the controller nor the plant is realised and
    /// neither rule runs, so this stays cheap; a design without an element is an error.
    pub fn build_element_only(&self) -> Result<ResetElement> {
        self.element.as_ref().ok_or_else(no_element)?.build()
    }

    /// Realise the whole design in rad/s, applying the α and k_p rules where not overridden.
    pub fn build(&self) -> Result<BuiltDesign> {
        let c = &self.controller;
        let w_f = rad_s("ω_f", c.w_f_hz)?;
        let w_c = rad_s("ω_c", c.w_c_hz)?;
        let w_i = rad_s("ω_i", c.w_i_hz)?;
        let w_d = rad_s("ω_d", c.w_d_hz)?;
        let w_t = rad_s("ω_t", c.w_t_hz)?;
        let plant = StateSpace::from_num_den(&self.plant.num, &self.plant.den)?;
        let element = self.element.as_ref().map(ElementSpec::build).transpose()?;
        // The element's first harmonic at ω_c enters both rules; computed once, and only if a
        // rule runs.
        let mut r1_at_wc = None;
        let mut r1 = |el: Option<&ResetElement>| -> Result<Complex64> {
            if let Some(r) = r1_at_wc {
                return Ok(r);
            }
            let r = match el {
                None => Complex64::new(1.0, 0.0),
                Some(el) => harmonics_at(el, w_c, &[1])?[0],
            };
            r1_at_wc = Some(r);
            Ok(r)
        };
        let lead = match (&self.cglp, &element) {
            (None, _) => None,
            (Some(_), None) => {
                return Err(Error::Infeasible(
                    "a CgLp lead needs a reset element before it".into(),
                ))
            }
            (Some(spec), Some(el)) => {
                let kind = LeadKind::for_element(el)?;
                let alpha = match spec.alpha {
                    Some(a) => alpha_in_range(positive("α", a)?)?,
                    None => alpha_in_range(alpha_rule(r1(Some(el))?.norm(), &kind, w_c)?)?,
                };
                Some(Lead { kind, alpha })
            }
        };
        let lead_ss = match &lead {
            Some(l) => l.state_space(w_f)?,
            None => StateSpace::low_pass2(w_f)?,
        };
        let tail_blocks = vec![
            lead_ss.clone(),
            StateSpace::pi(1.0, w_i)?,
            StateSpace::tamed_derivative(w_d, w_t)?,
            plant.clone(),
        ];
        let tail_unit_kp = StateSpace::chain(&tail_blocks);
        let kp = kp_in_range(match c.kp {
            Some(k) => k,
            None => kp_rule(r1(element.as_ref())?, series_response(&tail_blocks, w_c))?,
        })?;
        Ok(BuiltDesign {
            element,
            lead,
            w_f,
            w_c,
            w_i,
            w_d,
            w_t,
            kp,
            kp_from_rule: c.kp.is_none(),
            plant,
            lead_ss,
            tail_blocks,
            tail_unit_kp,
        })
    }
}

/// A design realised in rad/s.
#[derive(Debug, Clone, PartialEq)]
pub struct BuiltDesign {
    pub element: Option<ResetElement>,
    pub lead: Option<Lead>,
    pub w_f: f64,
    pub w_c: f64,
    pub w_i: f64,
    pub w_d: f64,
    pub w_t: f64,
    pub kp: f64,
    pub kp_from_rule: bool,
    pub plant: StateSpace,
    /// D(s) with its low-pass, or the low-pass alone.
    lead_ss: StateSpace,
    /// Lead → PI with k_p = 1 → tamed derivative → plant: the tail is linear in k_p.
    tail_blocks: Vec<StateSpace>,
    /// The same blocks chained into one state space.
    tail_unit_kp: StateSpace,
}

/// The frequency response of blocks in series at ω (rad/s).
fn series_response(blocks: &[StateSpace], w: f64) -> Complex64 {
    blocks.iter().map(|b| b.freq_response(w)).product()
}

/// Which part of the loop a HOSIDF is wanted of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum HosidfOf {
    #[default]
    Element,
    Cglp,
    OpenLoop,
}

impl BuiltDesign {
    /// The CgLp part after the element: D(s) with its low-pass, or the 2nd-order low-pass alone.
    pub fn lead_state_space(&self) -> Result<StateSpace> {
        Ok(self.lead_ss.clone())
    }

    /// PI with the design's k_p, then the tamed derivative.
    pub fn controller_state_space(&self) -> Result<StateSpace> {
        Ok(StateSpace::pi(self.kp, self.w_i)?
            .then(&StateSpace::tamed_derivative(self.w_d, self.w_t)?))
    }

    /// Everything after the reset element for k_p = 1 (lead with low-pass, PI, tamed derivative,
    /// plant), chained into one state space.
    pub fn tail_unit_kp(&self) -> &StateSpace {
        &self.tail_unit_kp
    }

    /// Everything after the reset element with the design's k_p (the k_p = 1 tail, its output
    /// scaled by k_p).
    pub fn tail_state_space(&self) -> Result<StateSpace> {
        let t = &self.tail_unit_kp;
        Ok(StateSpace {
            a: t.a.clone(),
            b: t.b.clone(),
            c: &t.c * self.kp,
            d: t.d * self.kp,
        })
    }

    /// The linear part after the element at ω (rad/s), with the design's k_p.
    pub fn tail_freq_response(&self, w: f64) -> Complex64 {
        // The lead (or the low-pass alone) by its formula, then the small blocks: the lead's
        // state space has the CRONE order plus two, too many for an LU per harmonic per ω.
        let s = Complex64::new(0.0, w);
        let lead = match &self.lead {
            Some(l) => l.eval_no_lpf(s) * l.lpf_eval(self.w_f, s),
            None => 1.0 / ((s / self.w_f) * (s / self.w_f) + 2.0 * s / self.w_f + 1.0),
        };
        self.kp * lead * series_response(&self.tail_blocks[1..], w)
    }

    /// The n-th harmonic of the element times the tail at nω (docs/conventions.md, "In series").
    fn times_tail(&self, r: HosidfResponse) -> HosidfResponse {
        r.then_response(|w| self.tail_freq_response(w))
    }

    /// HOSIDF of the element, the CgLp, or the open loop, over `freqs` (rad/s).
    pub fn hosidf(&self, of: HosidfOf, freqs: &[f64], ns: &[usize]) -> Result<HosidfResponse> {
        let el = self.element.as_ref().ok_or_else(no_element)?;
        let base = hosidf(el, freqs, ns)?;
        match of {
            HosidfOf::Element => Ok(base),
            HosidfOf::Cglp => {
                let Some(lead) = &self.lead else {
                    return Err(Error::Infeasible("the design has no CgLp lead D(s)".into()));
                };
                // D(s)·LPF(s) by its formula (the same function as `lead_ss`, checked in
                // lead.rs): for a FOSRE lead the state space has the CRONE order plus two.
                Ok(base.then_response(|w| {
                    let s = Complex64::new(0.0, w);
                    lead.eval_no_lpf(s) * lead.lpf_eval(self.w_f, s)
                }))
            }
            HosidfOf::OpenLoop => Ok(self.times_tail(base)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::preset;

    #[test]
    fn open_loop_hosidf_is_element_times_tail() {
        let b = preset("set1-fosre").unwrap().build().unwrap();
        let w = [2.0, 20.0, 200.0];
        let el = b.hosidf(HosidfOf::Element, &w, &[1, 3]).unwrap();
        let ol = b.hosidf(HosidfOf::OpenLoop, &w, &[1, 3]).unwrap();
        // The tail from its blocks: lead (own realisation) · PI · tamed derivative · plant.
        let tail = StateSpace::chain(&[
            b.lead.as_ref().unwrap().state_space(b.w_f).unwrap(),
            b.controller_state_space().unwrap(),
            b.plant.clone(),
        ]);
        for (k, &wk) in w.iter().enumerate() {
            let e3 = el.harmonic(3).unwrap().values[k];
            let o3 = ol.harmonic(3).unwrap().values[k];
            assert!((o3 - e3 * tail.freq_response(3.0 * wk)).norm() < 1e-12 * o3.norm());
        }
        let pid = preset("set1-pid").unwrap().build().unwrap();
        assert!(pid.hosidf(HosidfOf::Element, &w, &[1]).is_err());
    }

    #[test]
    fn element_only_build_is_the_element_of_the_full_build() {
        for name in ["clegg", "fore", "set1-sosre", "fig-fosre"] {
            let d = preset(name).unwrap();
            assert_eq!(
                Some(d.build_element_only().unwrap()),
                d.build().unwrap().element,
                "{name}"
            );
        }
        let e = preset("set1-pid")
            .unwrap()
            .build_element_only()
            .unwrap_err();
        assert!(e.to_string().contains("no reset element"), "{e}");
        // Only the element is realised: a broken controller does not stop its analyses.
        let mut d = preset("fig-fosre").unwrap();
        d.controller.w_c_hz = -1.0;
        assert!(d.build().is_err());
        d.controller.w_c_hz = 150.0;
        d.controller.kp = Some(2e12);
        assert!(d.build().is_err());
        assert!(d.build_element_only().is_ok());
    }
}
