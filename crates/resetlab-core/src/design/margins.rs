//! First-harmonic (describing-function) loop analysis, kept apart from the design as
//! python-control keeps `margins`: L₁(jω) = G₁ᴿ(ω) · k_p T(jω) with T the realised tail, its gain
//! crossover and phase margin, and the same for the base-linear loop (A_ρ = I, G₁ᴿ → the
//! element's linear frequency response).

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::BuiltDesign;
use crate::element::ResetElement;
use crate::error::{Error, Result};
use crate::hosidf::{harmonics_at, Modal};
use crate::solve::{self, Split};
use crate::units::{hz_to_rad_s, log_point, points_for_decades, rad_s_to_hz};

/// Phase margins and crossover of a loop (first-harmonic / DF based).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    pub kp: f64,
    pub alpha: Option<f64>,
    pub phase_margin_deg: f64,
    pub base_linear_phase_margin_deg: f64,
    pub crossover_hz: f64,
}

/// The band the crossover is searched in (Hz), and the scan density that finds every band where
/// |L₁| falls through 1 before bisection refines it.
const CROSSOVER_BAND_HZ: (f64, f64) = (1e-2, 1e5);
const CROSSOVER_SCAN_PER_DECADE: usize = 50;

impl BuiltDesign {
    /// First-harmonic open loop L₁(jω) (DF), or its base-linear version (A_ρ = I).
    pub fn l1(&self, w: f64, base_linear: bool) -> Result<Complex64> {
        if let Some(g) = self.general() {
            return g.l1(self.element.as_ref(), w, base_linear);
        }
        let r = match &self.element {
            None => Complex64::new(1.0, 0.0),
            Some(el) if base_linear => el.sys.freq_response(w),
            Some(el) => harmonics_at(el, w, &[1])?[0],
        };
        Ok(r * self.tail_freq_response(w))
    }

    /// Linear open loop over a frequency grid (for a PID, or the base-linear loop).
    pub fn linear_open_loop(&self, freqs: &[f64]) -> Result<Vec<Complex64>> {
        freqs.iter().map(|&w| self.l1(w, true)).collect()
    }

    /// DF and base-linear phase margins, DF crossover. The crossover is the highest frequency in
    /// 10⁻² … 10⁵ Hz where |L₁| falls through 1. The element is prepared once for the ~900
    /// evaluations of each scan (its modal form, its Hessenberg form).
    pub fn margins(&self) -> Result<Margins> {
        if let Some(g) = self.general() {
            let el = self.element.as_ref();
            // Inside the data's band only (never extrapolated).
            let band = (
                hz_to_rad_s(CROSSOVER_BAND_HZ.0).max(g.w_min()),
                hz_to_rad_s(CROSSOVER_BAND_HZ.1).min(g.w_max()),
            );
            let df = crossover_and_margin_in(band, |w| g.l1(el, w, false))?;
            let bl = crossover_and_margin_in(band, |w| g.l1(el, w, true))?;
            return Ok(Margins {
                kp: self.kp,
                alpha: None,
                phase_margin_deg: df.1,
                base_linear_phase_margin_deg: bl.1,
                crossover_hz: rad_s_to_hz(df.0),
            });
        }
        let element = self.element.as_ref().map(ElementScan::new);
        let df = crossover_and_margin(|w| {
            let r = match &element {
                None => Complex64::new(1.0, 0.0),
                Some(e) => e.first_harmonic(w)?,
            };
            Ok(r * self.tail_freq_response(w))
        })?;
        let bl = crossover_and_margin(|w| {
            let r = match &element {
                None => Complex64::new(1.0, 0.0),
                Some(e) => e.base_linear(w),
            };
            Ok(r * self.tail_freq_response(w))
        })?;
        Ok(Margins {
            kp: self.kp,
            alpha: self.lead.as_ref().map(|l| l.alpha),
            phase_margin_deg: df.1,
            base_linear_phase_margin_deg: bl.1,
            crossover_hz: rad_s_to_hz(df.0),
        })
    }
}

/// The element, ready for many frequencies: its first harmonic from the modal form when that is
/// safe (no matrix exponential per frequency; the HOSIDF sweep's own test bounds the difference
/// from the direct formulas by 10⁻¹⁰), else from the direct formulas.
struct ElementScan<'a> {
    el: &'a ResetElement,
    modal: Option<std::sync::Arc<Modal>>,
}

impl<'a> ElementScan<'a> {
    fn new(el: &'a ResetElement) -> Self {
        Self {
            el,
            modal: Modal::of(el),
        }
    }

    fn first_harmonic(&self, w: f64) -> Result<Complex64> {
        match &self.modal {
            Some(m) => {
                let mut g = [Complex64::new(0.0, 0.0)];
                m.harmonics(w, &[1], &mut g)?;
                Ok(g[0])
            }
            None => Ok(harmonics_at(self.el, w, &[1])?[0]),
        }
    }

    fn base_linear(&self, w: f64) -> Complex64 {
        self.el.sys.freq_response(w)
    }
}

/// (crossover ω, phase margin in degrees) of a first-harmonic loop.
fn crossover_and_margin(l: impl Fn(f64) -> Result<Complex64>) -> Result<(f64, f64)> {
    let band = (
        hz_to_rad_s(CROSSOVER_BAND_HZ.0),
        hz_to_rad_s(CROSSOVER_BAND_HZ.1),
    );
    crossover_and_margin_in(band, l)
}

/// [`crossover_and_margin`] searched in `band` (rad/s).
fn crossover_and_margin_in(
    (lo, hi): (f64, f64),
    l: impl Fn(f64) -> Result<Complex64>,
) -> Result<(f64, f64)> {
    if lo.is_nan() || hi.is_nan() || lo >= hi {
        return Err(Error::Infeasible(
            "the loop's data leave no band in which to look for a crossover".into(),
        ));
    }
    let n = points_for_decades(lo, hi, CROSSOVER_SCAN_PER_DECADE);
    let grid = |k: usize| log_point(lo, hi, k, n);
    let mut found = None;
    let mut prev = l(grid(0))?.norm().ln();
    for k in 1..n {
        let cur = l(grid(k))?.norm().ln();
        if prev >= 0.0 && cur < 0.0 {
            found = Some((grid(k - 1), grid(k)));
        }
        prev = cur;
    }
    let (a, b) = found.ok_or_else(|| {
        let default = (hz_to_rad_s(CROSSOVER_BAND_HZ.0), hz_to_rad_s(CROSSOVER_BAND_HZ.1));
        Error::Infeasible(if (lo, hi) == default {
            "the open loop has no gain crossover between 0.01 Hz and 100 kHz".into()
        } else {
            format!(
                "the open loop has no gain crossover between {:.4} Hz and {:.4} Hz (the loop's data)",
                rad_s_to_hz(lo),
                rad_s_to_hz(hi)
            )
        })
    })?;
    // In log ω to the last bit: |L₁| ≥ 1 below the crossover.
    let wc = solve::bisect_by(|w| Ok(l(w)?.norm() >= 1.0), a, b, Split::Log, 0.0, 100)?.mid();
    let pm = 180.0 + l(wc)?.arg().to_degrees();
    let pm = if pm > 180.0 { pm - 360.0 } else { pm };
    Ok((wc, pm))
}

#[cfg(test)]
mod tests {
    use num_complex::Complex64;

    use crate::design::BuiltDesign;
    use crate::hosidf::harmonics_at;
    use crate::lti::StateSpace;
    use crate::presets::preset;

    /// L₁ from a second realisation of the tail: the lead, then PI with k_p inside it, tamed
    /// derivative and plant, chained here (the design's own tail has k_p scaling its output).
    fn l1_independent(b: &BuiltDesign, w: f64, base_linear: bool) -> Complex64 {
        let tail = StateSpace::chain(&[
            b.lead_state_space().unwrap(),
            b.controller_state_space().unwrap(),
            b.plant.clone(),
        ]);
        let r = match &b.element {
            None => Complex64::new(1.0, 0.0),
            Some(el) if base_linear => el.sys.freq_response(w),
            Some(el) => harmonics_at(el, w, &[1]).unwrap()[0],
        };
        r * tail.freq_response(w)
    }

    fn pm_independent(b: &BuiltDesign, base_linear: bool) -> f64 {
        // Plain bisection on |L₁| − 1 around ω_c's decade.
        let above = |w: f64| Ok(l1_independent(b, w, base_linear).norm() > 1.0);
        let (lo, hi, split) = (b.w_c / 20.0, b.w_c * 20.0, crate::solve::Split::Linear);
        let lo = crate::solve::bisect_by(above, lo, hi, split, 0.0, 200)
            .unwrap()
            .lo();
        180.0 + l1_independent(b, lo, base_linear).arg().to_degrees()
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
                (l1_independent(&b, b.w_c, false).norm() - 1.0).abs() < 1e-9,
                "{name}"
            );
            assert!(
                (m.crossover_hz - 150.0).abs() < 1e-6,
                "{name}: {}",
                m.crossover_hz
            );
            assert!(
                (m.phase_margin_deg - pm_independent(&b, false)).abs() < 0.01,
                "{name}"
            );
            assert!(
                (m.base_linear_phase_margin_deg - pm_independent(&b, true)).abs() < 0.01,
                "{name}"
            );
            if let (Some(lead), Some(el)) = (&b.lead, &b.element) {
                if name != "fig-fosre" {
                    // α rule: |G₁ᴿ D_noLPF| = 1 at ω_c, D from its state space divided by its low-pass.
                    let s = Complex64::new(0.0, b.w_c);
                    let d = lead.state_space(b.w_f).unwrap().eval(s) / lead.lpf_eval(b.w_f, s);
                    let g1 = harmonics_at(el, b.w_c, &[1]).unwrap()[0];
                    assert!(((g1 * d).norm() - 1.0).abs() < 1e-9, "{name}");
                    // docs/conventions.md: ≈ 45° DF margin and ≈ 5–6° base-linear margin.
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
    fn linear_open_loop_of_a_pid_is_its_blocks() {
        let b = preset("set1-pid").unwrap().build().unwrap();
        let w = [3.0, 300.0, 3000.0];
        let l = b.linear_open_loop(&w).unwrap();
        for (k, &wk) in w.iter().enumerate() {
            let expect = l1_independent(&b, wk, true);
            assert!((l[k] - expect).norm() < 1e-12 * expect.norm());
        }
    }
}
