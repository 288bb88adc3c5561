//! Designs: the serde schema shared by the app and the CLI (frequencies in Hz, named `*_hz`), and
//! their realisation in rad/s as the loop of Fig. closed-loop:
//! r → e → [reset element R → lead D(s) → 2nd-order low-pass] (the CgLp) → k_p(1 + ω_i/s)
//!   → tamed derivative (s/ω_d+1)/(s/ω_t+1) → plant G(s) → y.
//! A PID is the same chain without R and D.
//!
//! The paper leaves k_p and α open; MATH.md fixes them: k_p gives |L₁(jω_c)| = 1 and α gives the
//! CgLp unit first-harmonic gain at ω_c. Both can be overridden.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::crone::Crone;
use crate::element::ResetElement;
use crate::error::{finite, positive, Error, Result};
use crate::hosidf::{harmonics_at, hosidf, HosidfResponse};
use crate::lti::StateSpace;

const HZ: f64 = 2.0 * PI;

/// The reset element of a design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ElementSpec {
    Clegg,
    Gci {
        gamma: f64,
    },
    Fore {
        w_ra_hz: f64,
        gamma: f64,
    },
    Sore {
        w_ra_hz: f64,
        beta: f64,
        gamma: f64,
    },
    Sosre {
        w_ra_hz: f64,
        beta: f64,
        gamma: f64,
    },
    Fosre {
        w_ra_hz: f64,
        beta: f64,
        gamma: f64,
        lambda: f64,
        w_l_hz: f64,
        /// CRONE upper corner; default 10⁴ ω_l.
        #[serde(default)]
        w_h_hz: Option<f64>,
        /// CRONE pairs; default ⌈log₁₀(ω_h/ω_l)⌉ + 1.
        #[serde(default)]
        crone_n: Option<usize>,
    },
    /// A user element (A, B, C, D, A_ρ); A and A_ρ as rows.
    General {
        a: Vec<Vec<f64>>,
        b: Vec<f64>,
        c: Vec<f64>,
        d: f64,
        a_rho: Vec<Vec<f64>>,
    },
}

/// The CgLp's linear lead D(s) (its low-pass corner is the controller's ω_f).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct CglpSpec {
    /// ω_r = α ω_rα; `None` applies the α rule (unit CgLp first-harmonic gain at ω_c).
    #[serde(default)]
    pub alpha: Option<f64>,
}

/// PI, tamed derivative, low-pass and the crossover target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerSpec {
    /// `None` applies the crossover rule |L₁(jω_c)| = 1.
    #[serde(default)]
    pub kp: Option<f64>,
    pub w_i_hz: f64,
    pub w_d_hz: f64,
    pub w_t_hz: f64,
    pub w_f_hz: f64,
    pub w_c_hz: f64,
}

/// Plant num(s)/den(s), descending powers of s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantSpec {
    pub num: Vec<f64>,
    pub den: Vec<f64>,
}

impl PlantSpec {
    /// The paper's precision stage, eq:plant: 3.038e4/(s² + 0.7413 s + 243.3).
    pub fn stage() -> Self {
        Self {
            num: vec![3.038e4],
            den: vec![1.0, 0.7413, 243.3],
        }
    }
}

/// A complete design: element, CgLp lead, controller and plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// `None`: a linear controller (PID).
    #[serde(default)]
    pub element: Option<ElementSpec>,
    /// `None`: no lead after the element.
    #[serde(default)]
    pub cglp: Option<CglpSpec>,
    pub controller: ControllerSpec,
    pub plant: PlantSpec,
}

/// One parameter override (CLI flags, app sliders), applied to a design in order.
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

impl ElementSpec {
    /// Lower-case kind name as in the JSON.
    pub fn kind_name(&self) -> &'static str {
        match self {
            ElementSpec::Clegg => "clegg",
            ElementSpec::Gci { .. } => "gci",
            ElementSpec::Fore { .. } => "fore",
            ElementSpec::Sore { .. } => "sore",
            ElementSpec::Sosre { .. } => "sosre",
            ElementSpec::Fosre { .. } => "fosre",
            ElementSpec::General { .. } => "general",
        }
    }

    /// Realise the element in rad/s.
    pub fn build(&self) -> Result<ResetElement> {
        match self {
            ElementSpec::Clegg => Ok(ResetElement::clegg()),
            ElementSpec::Gci { gamma } => ResetElement::gci(*gamma),
            ElementSpec::Fore { w_ra_hz, gamma } => {
                ResetElement::fore(HZ * positive("ω_rα (Hz)", *w_ra_hz)?, *gamma)
            }
            ElementSpec::Sore {
                w_ra_hz,
                beta,
                gamma,
            } => ResetElement::sore(HZ * positive("ω_rα (Hz)", *w_ra_hz)?, *beta, *gamma),
            ElementSpec::Sosre {
                w_ra_hz,
                beta,
                gamma,
            } => ResetElement::sosre(HZ * positive("ω_rα (Hz)", *w_ra_hz)?, *beta, *gamma),
            ElementSpec::Fosre {
                w_ra_hz,
                beta,
                gamma,
                lambda,
                w_l_hz,
                w_h_hz,
                crone_n,
            } => {
                let w_h = match w_h_hz {
                    Some(f) => Some(HZ * positive("ω_h (Hz)", *f)?),
                    None => None,
                };
                let crone =
                    Crone::new(*lambda, HZ * positive("ω_l (Hz)", *w_l_hz)?, w_h, *crone_n)?;
                ResetElement::fosre(HZ * positive("ω_rα (Hz)", *w_ra_hz)?, *beta, *gamma, crone)
            }
            ElementSpec::General { a, b, c, d, a_rho } => {
                let n = b.len();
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
        }
    }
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

    /// Realise the whole design in rad/s, applying the α and k_p rules where not overridden.
    pub fn build(&self) -> Result<BuiltDesign> {
        let c = &self.controller;
        let w_f = HZ * positive("ω_f (Hz)", c.w_f_hz)?;
        let w_c = HZ * positive("ω_c (Hz)", c.w_c_hz)?;
        let w_i = HZ * positive("ω_i (Hz)", c.w_i_hz)?;
        let w_d = HZ * positive("ω_d (Hz)", c.w_d_hz)?;
        let w_t = HZ * positive("ω_t (Hz)", c.w_t_hz)?;
        let plant = StateSpace::from_num_den(&self.plant.num, &self.plant.den)?;
        let element = self.element.as_ref().map(|e| e.build()).transpose()?;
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
                    Some(a) => positive("α", a)?,
                    None => alpha_rule(el, &kind, w_c)?,
                };
                Some(Lead { kind, alpha })
            }
        };
        let mut built = BuiltDesign {
            element,
            lead,
            w_f,
            w_c,
            w_i,
            w_d,
            w_t,
            kp: 1.0,
            kp_from_rule: c.kp.is_none(),
            plant,
        };
        built.kp = match c.kp {
            Some(k) => finite("k_p", k)?,
            None => built.kp_rule()?,
        };
        Ok(built)
    }
}

/// The shape of D(s) numerator, per lag type (MATH.md "CgLp"); ω_r = α ω_rα.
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
    fn for_element(el: &ResetElement) -> Result<Self> {
        use crate::element::ElementKind as K;
        match (el.kind, el.w_ra, el.beta, &el.crone) {
            (K::Fore, Some(w_ra), _, _) => Ok(LeadKind::Fore { w_ra }),
            (K::Sore | K::Sosre, Some(w_ra), Some(beta), _) => Ok(LeadKind::Second { w_ra, beta }),
            (K::Fosre, Some(w_ra), Some(beta), Some(c)) => Ok(LeadKind::Fosre {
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
    fn numerator(&self, alpha: f64, s: Complex64) -> Complex64 {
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

/// α rule: |G₁ᴿ(ω_c) D_noLPF(jω_c)| = 1, solved by bisection in log α over [10⁻⁴, 10⁴].
fn alpha_rule(el: &ResetElement, kind: &LeadKind, w_c: f64) -> Result<f64> {
    let g1 = harmonics_at(el, w_c, &[1])?[0].norm();
    let s = Complex64::new(0.0, w_c);
    let f = |a: f64| (g1 * kind.numerator(a, s).norm()).ln();
    let (mut lo, mut hi) = (1e-4f64, 1e4f64);
    let (f_lo, f_hi) = (f(lo), f(hi));
    if !(f_lo.is_finite() && f_hi.is_finite()) || f_lo.signum() == f_hi.signum() {
        return Err(Error::Infeasible(format!(
            "the α rule has no solution in [1e-4, 1e4]: |G₁ᴿ·D| at ω_c = {:.4} Hz stays {} 1; set α explicitly",
            w_c / HZ,
            if f_lo > 0.0 { "above" } else { "below" }
        )));
    }
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if f(mid).signum() == f_lo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((lo * hi).sqrt())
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

/// Phase margins and crossover of a loop (first-harmonic / DF based).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    pub kp: f64,
    pub alpha: Option<f64>,
    pub phase_margin_deg: f64,
    pub base_linear_phase_margin_deg: f64,
    pub crossover_hz: f64,
}

impl BuiltDesign {
    /// The CgLp part after the element: D(s) with its low-pass, or the 2nd-order low-pass alone.
    pub fn lead_state_space(&self) -> Result<StateSpace> {
        match &self.lead {
            Some(l) => l.state_space(self.w_f),
            None => StateSpace::low_pass2(self.w_f),
        }
    }

    /// PI with the design's k_p, then the tamed derivative.
    pub fn controller_state_space(&self) -> Result<StateSpace> {
        Ok(StateSpace::pi(self.kp, self.w_i)?
            .then(&StateSpace::tamed_derivative(self.w_d, self.w_t)?))
    }

    /// Everything after the reset element: lead (with low-pass), PI, tamed derivative, plant.
    pub fn tail_state_space(&self) -> Result<StateSpace> {
        Ok(StateSpace::chain(&[
            self.lead_state_space()?,
            self.controller_state_space()?,
            self.plant.clone(),
        ]))
    }

    /// The linear part after the element at s, for k_p = 1 (evaluated block by block).
    fn tail_unit_kp(&self, s: Complex64) -> Complex64 {
        let lead = match &self.lead {
            Some(l) => l.eval_no_lpf(s) * l.lpf_eval(self.w_f, s),
            None => 1.0 / ((s / self.w_f) * (s / self.w_f) + 2.0 * s / self.w_f + 1.0),
        };
        let pi = 1.0 + self.w_i / s;
        let td = (s / self.w_d + 1.0) / (s / self.w_t + 1.0);
        lead * pi * td * self.plant.eval(s)
    }

    /// First-harmonic open loop L₁(jω) (DF), or its base-linear version (A_ρ = I).
    pub fn l1(&self, w: f64, base_linear: bool) -> Result<Complex64> {
        let s = Complex64::new(0.0, w);
        let r = match &self.element {
            None => Complex64::new(1.0, 0.0),
            Some(el) if base_linear => el.sys.freq_response(w),
            Some(el) => harmonics_at(el, w, &[1])?[0],
        };
        Ok(self.kp * r * self.tail_unit_kp(s))
    }

    /// k_p rule: |L₁(jω_c)| = 1 (L is linear in k_p).
    fn kp_rule(&self) -> Result<f64> {
        let s = Complex64::new(0.0, self.w_c);
        let r = match &self.element {
            None => Complex64::new(1.0, 0.0),
            Some(el) => harmonics_at(el, self.w_c, &[1])?[0],
        };
        let g = (r * self.tail_unit_kp(s)).norm();
        if !(g.is_finite() && g > 0.0) {
            return Err(Error::Infeasible(
                "the k_p rule fails: the open loop has no finite non-zero gain at ω_c".into(),
            ));
        }
        Ok(1.0 / g)
    }

    /// HOSIDF of the element, the CgLp, or the open loop, over `freqs` (rad/s).
    pub fn hosidf(&self, of: HosidfOf, freqs: &[f64], ns: &[usize]) -> Result<HosidfResponse> {
        let el = self
            .element
            .as_ref()
            .ok_or_else(|| Error::Infeasible("the design has no reset element (a PID): its HOSIDF is its linear frequency response with no higher harmonics".into()))?;
        let base = hosidf(el, freqs, ns)?;
        match of {
            HosidfOf::Element => Ok(base),
            HosidfOf::Cglp => {
                if self.lead.is_none() {
                    return Err(Error::Infeasible("the design has no CgLp lead D(s)".into()));
                }
                Ok(base.then(&self.lead_state_space()?))
            }
            HosidfOf::OpenLoop => Ok(base.then(&self.tail_state_space()?)),
        }
    }

    /// Linear open loop over a frequency grid (for a PID, or the base-linear loop).
    pub fn linear_open_loop(&self, freqs: &[f64]) -> Result<Vec<Complex64>> {
        freqs.iter().map(|&w| self.l1(w, true)).collect()
    }

    /// DF and base-linear phase margins, DF crossover. The crossover is the highest frequency in
    /// 10⁻² … 10⁵ Hz where |L₁| falls through 1.
    pub fn margins(&self) -> Result<Margins> {
        let df = crossover_and_margin(|w| self.l1(w, false))?;
        let bl = crossover_and_margin(|w| self.l1(w, true))?;
        Ok(Margins {
            kp: self.kp,
            alpha: self.lead.as_ref().map(|l| l.alpha),
            phase_margin_deg: df.1,
            base_linear_phase_margin_deg: bl.1,
            crossover_hz: df.0 / HZ,
        })
    }
}

/// (crossover ω, phase margin in degrees) of a first-harmonic loop.
pub(crate) fn crossover_and_margin(l: impl Fn(f64) -> Result<Complex64>) -> Result<(f64, f64)> {
    let (lo, hi) = (HZ * 1e-2, HZ * 1e5);
    // 50 points per decade find every crossing band; bisection then gives full precision.
    let steps = 350;
    let grid = |k: usize| lo * (hi / lo).powf(k as f64 / steps as f64);
    let mut found = None;
    let mut prev = l(grid(0))?.norm().ln();
    for k in 1..=steps {
        let cur = l(grid(k))?.norm().ln();
        if prev >= 0.0 && cur < 0.0 {
            found = Some((grid(k - 1), grid(k)));
        }
        prev = cur;
    }
    let (mut a, mut b) = found.ok_or_else(|| {
        Error::Infeasible("the open loop has no gain crossover between 0.01 Hz and 100 kHz".into())
    })?;
    for _ in 0..100 {
        let m = (a * b).sqrt();
        if l(m)?.norm() >= 1.0 {
            a = m;
        } else {
            b = m;
        }
    }
    let wc = (a * b).sqrt();
    let pm = 180.0 + l(wc)?.arg().to_degrees();
    let pm = if pm > 180.0 { pm - 360.0 } else { pm };
    Ok((wc, pm))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::preset;

    /// L₁ from the full state-space realisation of the tail (independent of the block-by-block
    /// evaluation the rules use).
    fn l1_state_space(b: &BuiltDesign, w: f64, base_linear: bool) -> Complex64 {
        let tail = b.tail_state_space().unwrap();
        let r = match &b.element {
            None => Complex64::new(1.0, 0.0),
            Some(el) if base_linear => el.sys.freq_response(w),
            Some(el) => harmonics_at(el, w, &[1]).unwrap()[0],
        };
        r * tail.freq_response(w)
    }

    fn pm_state_space(b: &BuiltDesign, base_linear: bool) -> f64 {
        // Independent crossover search: plain bisection on |L₁| − 1 around ω_c's decade.
        let (mut lo, mut hi) = (b.w_c / 20.0, b.w_c * 20.0);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if l1_state_space(b, m, base_linear).norm() > 1.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        180.0 + l1_state_space(b, lo, base_linear).arg().to_degrees()
    }

    #[test]
    fn rules_and_margins_of_the_table_designs() {
        for name in [
            "set1-pid",
            "set1-sosre",
            "set1-fosre",
            "set2-sosre",
            "set2-fosre",
            "fig-fosre",
        ] {
            let b = preset(name).unwrap().build().unwrap();
            let m = b.margins().unwrap();
            // k_p rule: |L₁(jω_c)| = 1 on the independent realisation.
            assert!(
                (l1_state_space(&b, b.w_c, false).norm() - 1.0).abs() < 1e-9,
                "{name}"
            );
            assert!(
                (m.crossover_hz - 150.0).abs() < 1e-6,
                "{name}: {}",
                m.crossover_hz
            );
            assert!(
                (m.phase_margin_deg - pm_state_space(&b, false)).abs() < 0.01,
                "{name}"
            );
            assert!(
                (m.base_linear_phase_margin_deg - pm_state_space(&b, true)).abs() < 0.01,
                "{name}"
            );
            if let (Some(lead), Some(el)) = (&b.lead, &b.element) {
                if name != "fig-fosre" {
                    // α rule: |G₁ᴿ D_noLPF| = 1 at ω_c, D from its state space divided by its low-pass.
                    let s = Complex64::new(0.0, b.w_c);
                    let d = lead.state_space(b.w_f).unwrap().eval(s) / lead.lpf_eval(b.w_f, s);
                    let g1 = harmonics_at(el, b.w_c, &[1]).unwrap()[0];
                    assert!(((g1 * d).norm() - 1.0).abs() < 1e-9, "{name}");
                    // MATH.md: ≈ 45° DF margin and ≈ 5–6° base-linear margin.
                    assert!(
                        (m.phase_margin_deg - 45.0).abs() < 1.5,
                        "{name}: {}",
                        m.phase_margin_deg
                    );
                    assert!(
                        (4.5..6.5).contains(&m.base_linear_phase_margin_deg),
                        "{name}: {}",
                        m.base_linear_phase_margin_deg
                    );
                }
            } else {
                assert!(
                    (m.phase_margin_deg - 49.0).abs() < 1.0,
                    "PID: {}",
                    m.phase_margin_deg
                );
            }
        }
    }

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

    #[test]
    fn open_loop_hosidf_is_element_times_tail() {
        let b = preset("set1-fosre").unwrap().build().unwrap();
        let w = [2.0, 20.0, 200.0];
        let el = b.hosidf(HosidfOf::Element, &w, &[1, 3]).unwrap();
        let ol = b.hosidf(HosidfOf::OpenLoop, &w, &[1, 3]).unwrap();
        let tail = b.tail_state_space().unwrap();
        for (k, &wk) in w.iter().enumerate() {
            let e3 = el.harmonic(3).unwrap().values[k];
            let o3 = ol.harmonic(3).unwrap().values[k];
            assert!((o3 - e3 * tail.freq_response(3.0 * wk)).norm() < 1e-12 * o3.norm());
        }
        let pid = preset("set1-pid").unwrap().build().unwrap();
        assert!(pid.hosidf(HosidfOf::Element, &w, &[1]).is_err());
    }
}
