//! The lessons' live checks: every number comes from the core, on the current design.

use resetlab_core::design::{Design, ElementSpec, HosidfOf};
use resetlab_core::hosidf::harmonics_at;
use resetlab_core::psi::{psi, w_lb_roots, PsiMethod, ROOT_RANGE};
use resetlab_core::sim::SimResult;
use resetlab_core::units::{db, hz_to_rad_s, rad_s_to_hz};

use crate::state::SharedState;

/// Whether the learner got there, and the numbers that say so.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    pub passed: bool,
    pub readout: String,
}

impl Verdict {
    pub fn waiting(why: &str) -> Self {
        Self {
            passed: false,
            readout: why.into(),
        }
    }

    fn of(passed: bool, readout: String) -> Self {
        Self { passed, readout }
    }
}

fn failed(e: impl std::fmt::Display) -> Verdict {
    Verdict::waiting(&format!("the design does not build: {e}"))
}

/// The element's ω_rα (Hz), where it has one.
pub fn w_ra_hz(d: &Design) -> Option<f64> {
    match d.element.as_ref()? {
        ElementSpec::Fore { w_ra_hz, .. }
        | ElementSpec::Sore { w_ra_hz, .. }
        | ElementSpec::Sosre { w_ra_hz, .. }
        | ElementSpec::Fosre { w_ra_hz, .. } => Some(*w_ra_hz),
        _ => None,
    }
}

/// The first harmonic of the element alone at f (Hz): (|G₁|, ∠G₁ in degrees).
fn element_df(d: &Design, f_hz: f64) -> resetlab_core::Result<(f64, f64)> {
    let el = d.build_element_only()?;
    let g = harmonics_at(&el, hz_to_rad_s(f_hz), &[1])?;
    let g1 = g.first().copied().unwrap_or_default();
    Ok((g1.norm(), g1.arg().to_degrees()))
}

/// Every ω_lb (Hz) of the element's exact ψ over the plotted range.
pub fn w_lb_hz(d: &Design) -> resetlab_core::Result<Vec<f64>> {
    let el = d.build_element_only()?;
    let roots = w_lb_roots(&el, PsiMethod::Exact, ROOT_RANGE.0, ROOT_RANGE.1)?;
    Ok(roots.into_iter().map(rad_s_to_hz).collect())
}

fn list_hz(v: &[f64]) -> String {
    if v.is_empty() {
        return "none".into();
    }
    let parts: Vec<String> = v.iter().map(|f| format!("{f:.3} Hz")).collect();
    parts.join(", ")
}

/// Lesson 1: the Clegg integrator's DF gain 1.619/ω reaches 1 (its phase stays −38.1°).
pub fn clegg_unit_gain(s: &SharedState, _: Option<&SimResult>) -> Verdict {
    match element_df(&s.design, s.sim.freq_hz) {
        Ok((mag, ph)) => Verdict::of(
            (mag - 1.0).abs() <= 0.02,
            format!(
                "at f = {:.4} Hz: |G₁| = {mag:.3}, ∠G₁ = {ph:.1}° — goal |G₁| = 1 (± 2 %)",
                s.sim.freq_hz
            ),
        ),
        Err(e) => failed(e),
    }
}

/// Lesson 2: a partial reset (γ) gives the FORE its phase lead: ∠G₁(ω_rα) above −20°.
pub fn fore_lead(s: &SharedState, _: Option<&SimResult>) -> Verdict {
    let Some(f) = w_ra_hz(&s.design) else {
        return Verdict::waiting("this lesson needs a FORE (its ω_rα)");
    };
    match element_df(&s.design, f) {
        Ok((_, ph)) => Verdict::of(
            ph >= -20.0,
            format!("∠G₁ at ω_rα = {f:.3} Hz: {ph:.1}° (linear: −45°) — goal ≥ −20°"),
        ),
        Err(e) => failed(e),
    }
}

/// The first `ns` harmonics of part `of` of the design at f (Hz).
fn design_harmonics(
    d: &Design,
    of: HosidfOf,
    f_hz: f64,
    ns: &[usize],
) -> resetlab_core::Result<Vec<resetlab_core::Complex64>> {
    let built = d.build()?;
    let h = built.hosidf(of, &[hz_to_rad_s(f_hz)], ns)?;
    Ok(ns
        .iter()
        .map(|&n| {
            h.harmonic(n)
                .and_then(|x| x.values.first().copied())
                .unwrap_or_default()
        })
        .collect())
}

/// Lesson 3: the CgLp leads by 40° at ω_c while its first-harmonic gain stays 0 dB.
pub fn cglp_lead(s: &SharedState, _: Option<&SimResult>) -> Verdict {
    let f = s.design.controller.w_c_hz;
    match design_harmonics(&s.design, HosidfOf::Cglp, f, &[1]) {
        Ok(g) => {
            let g1 = g[0];
            let (gain, ph) = (db(g1.norm()), g1.arg().to_degrees());
            Verdict::of(
                ph >= 40.0 && gain.abs() <= 0.5,
                format!("CgLp at ω_c = {f:.0} Hz: {gain:+.2} dB, {ph:+.1}° — goal ≥ +40° at 0 dB"),
            )
        }
        Err(e) => failed(e),
    }
}

/// Lesson 4: the open loop's third harmonic is 40 dB under the first at 10 Hz.
pub fn minus_40_db(s: &SharedState, _: Option<&SimResult>) -> Verdict {
    const F: f64 = 10.0;
    match design_harmonics(&s.design, HosidfOf::OpenLoop, F, &[1, 3]) {
        Ok(g) => {
            let r = db(g[1].norm() / g[0].norm());
            Verdict::of(
                r <= -40.0,
                format!("|L₃|/|L₁| at {F} Hz = {r:.1} dB — goal ≤ −40 dB"),
            )
        }
        Err(e) => failed(e),
    }
}

fn w_lb_goal(d: &Design, goal_hz: f64, tol: f64) -> (bool, String) {
    match w_lb_hz(d) {
        Ok(v) => (
            v.iter().any(|f| (f / goal_hz - 1.0).abs() <= tol),
            format!(
                "ω_lb = {} — goal ω_lb = {goal_hz} Hz (± {:.0} %)",
                list_hz(&v),
                tol * 100.0
            ),
        ),
        Err(e) => (false, format!("the design does not build: {e}")),
    }
}

/// Lesson 5: a SOSRE's ω_lb (ψ = 0) is its ω_rα: bring it to 4 Hz.
pub fn sosre_w_lb(s: &SharedState, _: Option<&SimResult>) -> Verdict {
    let (ok, text) = w_lb_goal(&s.design, 4.0, 0.02);
    Verdict::of(ok, text)
}

/// Lesson 6: the FOSRE of Table 1 as printed has ω_lb ≈ 7.6 Hz; bring it to the text's 2 Hz.
pub fn fosre_w_lb(s: &SharedState, _: Option<&SimResult>) -> Verdict {
    let (ok, text) = w_lb_goal(&s.design, 2.0, 0.02);
    Verdict::of(ok, text)
}

/// Lesson 7: a dwell time long enough that the loop resets only twice per period.
pub fn two_resets(_: &SharedState, time: Option<&SimResult>) -> Verdict {
    let Some(run) = time else {
        return Verdict::waiting("simulating the closed loop…");
    };
    match (&run.steady_state, &run.stopped) {
        (_, Some(why)) => Verdict::waiting(&format!("the run stopped: {why}")),
        (Some(ss), None) => Verdict::of(
            ss.resets_per_period <= 2.0 + 1e-9,
            format!(
                "law {}: {:.1} resets per period, RMS e = {:.3e} — goal: 2 resets per period",
                run.law, ss.resets_per_period, ss.rms
            ),
        ),
        (None, None) => Verdict::waiting("the run is shorter than one period"),
    }
}

/// Lesson 8: the tuning guideline's steps 4–5: ψ(ω_lb = 2 Hz) = 0 and ψ(ω_c) < −85°.
pub fn guideline(s: &SharedState, _: Option<&SimResult>) -> Verdict {
    let (lb_ok, lb_text) = w_lb_goal(&s.design, 2.0, 0.03);
    let w_c = hz_to_rad_s(s.design.controller.w_c_hz);
    let psi_c = s
        .design
        .build_element_only()
        .and_then(|el| psi(&el, w_c, PsiMethod::Exact));
    match psi_c {
        Ok(p) => {
            let p = p.to_degrees();
            Verdict::of(
                lb_ok && p < -85.0,
                format!("{lb_text}; ψ(ω_c) = {p:.1}° — goal < −85°"),
            )
        }
        Err(e) => failed(e),
    }
}
