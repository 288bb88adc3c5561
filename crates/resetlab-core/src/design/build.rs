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
use super::{Design, ElementSpec, GeneralLoop};
use crate::element::ResetElement;
use crate::error::{frequency, positive, Error, Result};
use crate::hosidf::{harmonics_at, hosidf, HosidfResponse};
use crate::lti::{StateSpace, KP_MAX};
use crate::units::hz_to_rad_s;
use std::sync::Arc;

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

    /// Realise the whole design in rad/s, applying the α and k_p rules where not overridden; a
    /// version-2 design realises its general loop as written (no rule unless its
    /// `crossover_rule_hz` asks for one).
    pub fn build(&self) -> Result<BuiltDesign> {
        if let Some(spec) = &self.loop_ {
            return self.build_general(spec);
        }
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
            general: None,
        })
    }

    fn build_general(&self, spec: &super::LoopSpec) -> Result<BuiltDesign> {
        if self.cglp.is_some() {
            return Err(Error::Infeasible(
                "a general loop (version 2) carries its lead in C_pos: remove \"cglp\"".into(),
            ));
        }
        let element = self.element.as_ref().map(ElementSpec::build).transpose()?;
        let general = GeneralLoop::build(spec, element.as_ref())?;
        let w_c = match spec.crossover_rule_hz {
            Some(f) => rad_s("the crossover rule's frequency", f)?,
            None => rad_s("ω_c", self.controller.w_c_hz)?,
        };
        // The paper's controller fields describe no block of a general loop: NaN, so that a
        // v1-only path that reads them fails loudly instead of computing with stale numbers.
        let nan = f64::NAN;
        let plant = general
            .plant
            .state_space()
            .unwrap_or_else(|_| StateSpace::gain(nan));
        Ok(BuiltDesign {
            element,
            lead: None,
            w_f: nan,
            w_c,
            w_i: nan,
            w_d: nan,
            w_t: nan,
            kp: general.gain,
            kp_from_rule: spec.crossover_rule_hz.is_some(),
            plant,
            lead_ss: StateSpace::gain(nan),
            tail_blocks: Vec::new(),
            tail_unit_kp: StateSpace::gain(nan),
            general: Some(Arc::new(general)),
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
    /// The general loop of a version-2 design (then the fields above that describe the paper's
    /// controller are NaN and every analysis goes through it).
    general: Option<Arc<GeneralLoop>>,
}

/// The frequency response of blocks in series at ω (rad/s).
fn series_response(blocks: &[StateSpace], w: f64) -> Complex64 {
    blocks.iter().map(|b| b.freq_response(w)).product()
}

/// The "HOSIDF" of R = 1 (a linear loop): 1 at n = 1, 0 above.
fn unit_hosidf(freqs: &[f64], ns: &[usize]) -> Result<HosidfResponse> {
    crate::error::frequencies("frequency list", freqs)?;
    crate::hosidf::check_orders(ns)?;
    Ok(HosidfResponse {
        freq: freqs.to_vec(),
        harmonics: ns
            .iter()
            .map(|&n| crate::hosidf::Harmonic {
                n,
                values: vec![Complex64::new(if n == 1 { 1.0 } else { 0.0 }, 0.0); freqs.len()],
            })
            .collect(),
    })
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

impl PartialEq for GeneralLoop {
    /// Loops are compared by identity (they hold prepared evaluators, not data).
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self, other)
    }
}

impl BuiltDesign {
    /// The general loop of a version-2 design.
    pub fn general(&self) -> Option<&GeneralLoop> {
        self.general.as_deref()
    }

    /// The same loop with its gain multiplied by `factor` (k_p of a paper loop, a gain after a
    /// general loop's plant; no rule is applied again): a perturbation, e.g. to watch the reset
    /// instants move where σ_t is large.
    pub fn with_loop_gain(&self, factor: f64) -> Result<BuiltDesign> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(crate::Error::Infeasible(format!(
                "a loop gain factor must be a positive number, got {factor}"
            )));
        }
        let mut b = self.clone();
        match &self.general {
            Some(g) => {
                let mut g = GeneralLoop::clone(g);
                g.plant.push(StateSpace::gain(factor))?;
                b.general = Some(Arc::new(g));
            }
            None => b.kp *= factor,
        }
        Ok(b)
    }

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

    /// The linear part after the element at ω (rad/s), with the design's k_p (for a general
    /// loop C_pos G: what follows the element when C_pre = 1 and there is no C_par).
    pub fn tail_freq_response(&self, w: f64) -> Complex64 {
        if let Some(g) = &self.general {
            return g.post(Complex64::new(0.0, w));
        }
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
        if let Some(g) = &self.general {
            return self.general_hosidf(g, of, freqs, ns);
        }
        let base = match &self.element {
            Some(el) => hosidf(el, freqs, ns)?,
            // A linear loop answers with R = 1: H₁ = 1 and no higher harmonics.
            None if of != HosidfOf::Cglp => unit_hosidf(freqs, ns)?,
            None => return Err(no_element()),
        };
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

impl BuiltDesign {
    /// The HOSIDF of a general loop's element (shaped by its C_s) or of its open loop
    /// (L₁ = C_pre (H₁ + C_par) C_pos G, L_n = C_pre H_n C_pos(jnω) G(jnω)). A linear loop (no
    /// element) answers with R = 1: its higher harmonics are zero. Harmonics above the data's
    /// last frequency are an error naming the first one (never extrapolated).
    fn general_hosidf(
        &self,
        g: &GeneralLoop,
        of: HosidfOf,
        freqs: &[f64],
        ns: &[usize],
    ) -> Result<HosidfResponse> {
        crate::error::frequencies("frequency list", freqs)?;
        crate::hosidf::check_orders(ns)?;
        if of == HosidfOf::Cglp {
            return Err(Error::Infeasible(
                "a general loop has no CgLp lead of its own (its lead is a factor of C_pos): ask for the element or the open loop".into(),
            ));
        }
        let el = self.element.as_ref();
        if el.is_none() && of == HosidfOf::Element {
            return unit_hosidf(freqs, ns);
        }
        let w_max = g.w_max();
        // Without a trigger filter the element's sweep is the paper's (its modal form).
        let unshaped = match el {
            Some(e) if g.trigger.is_unit() => Some(hosidf(e, freqs, ns)?),
            _ => None,
        };
        let mut values = vec![Vec::with_capacity(freqs.len()); ns.len()];
        for (i, &w) in freqs.iter().enumerate() {
            let h = match (el, &unshaped) {
                (Some(_), Some(base)) => base.harmonics.iter().map(|h| h.values[i]).collect(),
                (Some(e), None) => g.element_harmonics(e, w, ns)?,
                (None, _) => ns
                    .iter()
                    .map(|&n| Complex64::new(if n == 1 { 1.0 } else { 0.0 }, 0.0))
                    .collect(),
            };
            for (k, (&n, hn)) in ns.iter().zip(h).enumerate() {
                let v = match of {
                    HosidfOf::Element => hn,
                    _ => {
                        if n as f64 * w > w_max {
                            return Err(Error::Infeasible(format!(
                                "harmonic {n} at {:.6e} Hz lies above the last frequency of the loop's data ({:.6e} Hz): nothing is extrapolated; ask for fewer harmonics or lower frequencies",
                                crate::units::rad_s_to_hz(w),
                                crate::units::rad_s_to_hz(w_max)
                            )));
                        }
                        if n == 1 {
                            g.l1_from(hn, w)
                        } else {
                            g.ln_from(hn, n, w)
                        }
                    }
                };
                values[k].push(v);
            }
        }
        Ok(HosidfResponse {
            freq: freqs.to_vec(),
            harmonics: ns
                .iter()
                .zip(values)
                .map(|(&n, values)| crate::hosidf::Harmonic { n, values })
                .collect(),
        })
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
        // A linear loop answers with R = 1: its open loop is the linear one, no harmonics.
        let pid = preset("set1-pid").unwrap().build().unwrap();
        let ol = pid.hosidf(HosidfOf::OpenLoop, &w, &[1, 3]).unwrap();
        for (k, &wk) in w.iter().enumerate() {
            let l = pid.l1(wk, false).unwrap();
            assert!((ol.harmonics[0].values[k] - l).norm() <= 1e-15 * l.norm());
            assert_eq!(ol.harmonics[1].values[k], Complex64::ZERO);
        }
        assert!(pid.hosidf(HosidfOf::Cglp, &w, &[1]).is_err());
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
