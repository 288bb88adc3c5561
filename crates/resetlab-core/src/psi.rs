//! ψ(ω) := ∠X₂(jω)/E(jω) of the base-linear element (Remark 1), and its roots ω_lb (eq:w_lb),
//! where the reset has no effect on the steady state and the harmonics n ≥ 3 vanish (Remark 2).
//!
//! Two evaluations are offered (docs/conventions.md): `Exact` uses the fractional operator (s/ω_l+1)^λ itself
//! (X₂/E = 1/(s + 2βω_rα + ω_rα² (s/ω_l+1)^λ) for a FOSRE), `Crone` the state space that the element
//! really simulates. They differ by a few percent in ω_lb. For integer-order elements both are the
//! same state-space expression.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::crone::fractional;
use crate::element::{ElementKind, ResetElement};
use crate::error::{frequencies, frequency, lambda as check_lambda, Error, Result};
use crate::hosidf::Modal;
use crate::lti::resolvent_apply;
use crate::solve::{self, Split};

/// Which realisation of the fractional operator ψ is evaluated with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum PsiMethod {
    #[default]
    Exact,
    Crone,
}

/// The default search range for ω_lb: 10⁻³ … 10⁵ Hz (docs/cli.md), in rad/s.
pub const ROOT_RANGE: (f64, f64) = (
    crate::units::RAD_PER_HZ * 1e-3,
    crate::units::RAD_PER_HZ * 1e5,
);

/// ψ over a frequency grid with every root found in [`ROOT_RANGE`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PsiResponse {
    /// rad/s
    pub freq: Vec<f64>,
    /// radians, in (−π, π]
    pub psi: Vec<f64>,
    /// every ω_lb (rad/s) in the root range, ascending
    pub w_lb: Vec<f64>,
    pub method: PsiMethod,
}

/// X₂(jω)/E(jω) with A_ρ = I.
pub fn transfer_to_reset_state(
    elem: &ResetElement,
    w: f64,
    method: PsiMethod,
) -> Result<Complex64> {
    let r = elem.reset_state.ok_or_else(|| {
        Error::Infeasible(format!(
            "ψ is defined for elements with a single resetting state; this {:?} element has none",
            elem.kind
        ))
    })?;
    if method == PsiMethod::Exact && elem.kind == ElementKind::Fosre {
        if let (Some(c), Some(w_ra), Some(beta)) = (&elem.crone, elem.w_ra, elem.beta) {
            let den =
                Complex64::new(2.0 * beta * w_ra, w) + w_ra * w_ra * fractional(c.lambda, c.w_l, w);
            return Ok(1.0 / den);
        }
    }
    let x = resolvent_apply(&elem.sys.a, Complex64::new(0.0, w), &elem.sys.b)
        .ok_or_else(|| Error::Infeasible(format!("pole on the imaginary axis at {w} rad/s")))?;
    Ok(x[r])
}

/// X₂/E at many frequencies: the fractional formula where `Exact` asks for it, otherwise the
/// element's modal form (O(n) per frequency: ψ's grid and its root scan evaluate it thousands of
/// times per design, a dense complex LU each before), or the resolvent when A is not safely
/// diagonalisable.
struct Transfer<'a> {
    elem: &'a ResetElement,
    method: PsiMethod,
    modal: Option<std::sync::Arc<Modal>>,
}

impl<'a> Transfer<'a> {
    fn new(elem: &'a ResetElement, method: PsiMethod) -> Self {
        let fractional = method == PsiMethod::Exact && elem.kind == ElementKind::Fosre;
        let modal = if fractional || elem.reset_state.is_none() {
            None
        } else {
            Modal::of(elem)
        };
        Self {
            elem,
            method,
            modal,
        }
    }

    fn at(&self, w: f64) -> Result<Complex64> {
        match self.modal.as_ref().and_then(|m| m.reset_state_transfer(w)) {
            Some(h) => Ok(h),
            None => transfer_to_reset_state(self.elem, w, self.method),
        }
    }
}

/// ψ(ω) in radians.
pub fn psi(elem: &ResetElement, w: f64, method: PsiMethod) -> Result<f64> {
    frequency("ω", w)?;
    psi_of(transfer_to_reset_state(elem, w, method)?, w)
}

/// ψ from X₂/E at ω, or why it has none.
fn psi_of(h: Complex64, w: f64) -> Result<f64> {
    if h.re.is_finite() && h.im.is_finite() && h.norm() > 0.0 {
        Ok(h.arg())
    } else {
        Err(Error::NotFinite {
            what: "ψ",
            context: format!(" at {:.6e} Hz (X₂/E is {h})", crate::units::rad_s_to_hz(w)),
        })
    }
}

/// ψ over `freqs` (rad/s) and all roots in [`ROOT_RANGE`].
pub fn psi_response(elem: &ResetElement, freqs: &[f64], method: PsiMethod) -> Result<PsiResponse> {
    frequencies("frequency list", freqs)?;
    let f = Transfer::new(elem, method);
    let psi = freqs
        .iter()
        .map(|&w| psi_of(f.at(w)?, w))
        .collect::<Result<Vec<_>>>()?;
    let w_lb = roots(&f, ROOT_RANGE.0, ROOT_RANGE.1)?;
    Ok(PsiResponse {
        freq: freqs.to_vec(),
        psi,
        w_lb,
        method,
    })
}

/// ψ at one ω (rad/s) exactly as [`psi_response`] gives it there (the same prepared transfer,
/// without the root search): what a map's cell reads.
pub(crate) fn psi_as_in_response(elem: &ResetElement, w: f64, method: PsiMethod) -> Result<f64> {
    frequencies("frequency list", &[w])?;
    psi_of(Transfer::new(elem, method).at(w)?, w)
}

/// Every ω ∈ [w_min, w_max] with ψ(ω) = 0 (a sign change of Im X₂/E where Re X₂/E > 0, so that
/// ±180° wraps are not taken for roots). Scans 200 points per decade, then bisects to full precision.
pub fn w_lb_roots(
    elem: &ResetElement,
    method: PsiMethod,
    w_min: f64,
    w_max: f64,
) -> Result<Vec<f64>> {
    frequency("lower end of the ω_lb search range", w_min)?;
    frequency("upper end of the ω_lb search range", w_max)?;
    if w_max <= w_min {
        return Err(Error::Empty("ω_lb search range".into()));
    }
    roots(&Transfer::new(elem, method), w_min, w_max)
}

fn roots(t: &Transfer<'_>, w_min: f64, w_max: f64) -> Result<Vec<f64>> {
    let f = |w: f64| t.at(w);
    let decades = (w_max / w_min).log10();
    let steps = ((decades * 200.0).ceil() as usize).max(2);
    let mut roots = Vec::new();
    let mut w0 = w_min;
    let mut h0 = f(w0)?;
    // The scan's points by one ratio (no power per point: this runs for every edit of a design);
    // the drift over the scan is a few hundred ulps, and the last point is w_max itself.
    let ratio = (w_max / w_min).powf(1.0 / steps as f64);
    for k in 1..=steps {
        let w1 = if k == steps { w_max } else { w0 * ratio };
        let h1 = f(w1)?;
        if h0.im == 0.0 && h0.re > 0.0 {
            roots.push(w0);
        } else if h0.im * h1.im < 0.0 && h0.re > 0.0 && h1.re > 0.0 {
            // Bisection in log ω to the last bit (the scan cell is 1/200 decade).
            roots.push(solve::bisect(
                |w| f(w).map(|h| h.im),
                w0,
                w1,
                Split::Log,
                0.0,
                200,
            )?);
        }
        w0 = w1;
        h0 = h1;
    }
    Ok(roots)
}

/// Inverse design of a FOSRE (closed form from eq:w_lb): the ω_rα giving ψ(ω_lb) = 0 for the exact
/// fractional ψ, ω_rα² = −ω_lb / ((ω_lb²/ω_l² + 1)^(λ/2) sin(λ atan(ω_lb/ω_l))). β drops out.
pub fn w_ra_for_w_lb(w_lb: f64, lambda: f64, w_l: f64) -> Result<f64> {
    frequency("ω_lb", w_lb)?;
    frequency("ω_l", w_l)?;
    check_lambda(lambda)?;
    if lambda == 0.0 {
        return Err(Error::Infeasible(
            "with λ = 0 the FOSRE has no ω_lb (ψ never crosses zero); choose λ < 0".into(),
        ));
    }
    let x = w_lb / w_l;
    let s = (x * x + 1.0).powf(lambda / 2.0) * (lambda * x.atan()).sin();
    Ok((-w_lb / s).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::crone::Crone;
    use crate::hosidf::harmonics_at;

    const HZ: f64 = crate::units::RAD_PER_HZ;

    fn fosre(w_ra_hz: f64, lambda: f64, w_l_hz: f64) -> ResetElement {
        let c = Crone::new(lambda, HZ * w_l_hz, None, None).unwrap();
        ResetElement::fosre(HZ * w_ra_hz, 1.0, 0.2, c).unwrap()
    }

    #[test]
    fn sosre_w_lb_is_w_ra() {
        for &w_ra in &[0.5, 5.0, 12.566, 400.0] {
            let e = ResetElement::sosre(w_ra, 1.0, 0.2).unwrap();
            let r = w_lb_roots(&e, PsiMethod::Exact, ROOT_RANGE.0, ROOT_RANGE.1).unwrap();
            assert_eq!(r.len(), 1);
            assert!((r[0] / w_ra - 1.0).abs() < 1e-12, "{r:?} vs {w_ra}");
        }
    }

    #[test]
    fn fosre_roots_solve_eq_w_lb() {
        let e = fosre(2.0, -0.4, 2.5);
        let r = w_lb_roots(&e, PsiMethod::Exact, ROOT_RANGE.0, ROOT_RANGE.1).unwrap();
        assert_eq!(r.len(), 1);
        let (w, w_ra, w_l, l) = (r[0], HZ * 2.0, HZ * 2.5, -0.4f64);
        let rhs = -w_ra
            * w_ra
            * ((w * w) / (w_l * w_l) + 1.0).powf(l / 2.0)
            * (l * (w / w_l).atan()).sin();
        assert!((w - rhs).abs() < 1e-10 * w);
    }

    #[test]
    fn table_fosre_rows_are_inconsistent_with_the_text() {
        // docs/conventions.md: the printed parameters give ≈ 7.6 Hz and ≈ 2.8 Hz, not the 2 and 0.8 Hz of the text;
        // the caption example gives ≈ 7.4 Hz ("between 6 and 7 Hz" in the text).
        let cases = [
            ((2.0, -0.4, 2.5), 7.6),
            ((1.2, -0.4, 1.3), 2.8),
            ((3.18, -0.1, 0.8), 7.4),
        ];
        for ((w_ra, l, w_l), hz) in cases {
            let r = w_lb_roots(
                &fosre(w_ra, l, w_l),
                PsiMethod::Exact,
                ROOT_RANGE.0,
                ROOT_RANGE.1,
            )
            .unwrap();
            assert_eq!(r.len(), 1);
            assert!(
                (r[0] / HZ - hz).abs() < 0.05 * hz,
                "{} Hz vs {hz}",
                r[0] / HZ
            );
        }
    }

    #[test]
    fn modal_sweep_equals_the_resolvent_and_finds_the_same_roots() {
        // The modal form must give X₂/E of the state space itself: against a dense LU per
        // frequency (the resolvent), for every preset's element, over the whole root range.
        use crate::presets::preset;
        let mut compared = 0;
        for name in crate::presets::paper_names() {
            let Some(el) = preset(name).unwrap().build().unwrap().element else {
                continue;
            };
            if el.reset_state.is_none() {
                continue;
            }
            let fast = Transfer::new(&el, PsiMethod::Crone);
            if fast.modal.is_none() {
                continue;
            }
            compared += 1;
            let lu = Transfer {
                modal: None,
                ..Transfer::new(&el, PsiMethod::Crone)
            };
            for k in 0..=400 {
                let w = ROOT_RANGE.0 * (ROOT_RANGE.1 / ROOT_RANGE.0).powf(k as f64 / 400.0);
                let (a, b) = (fast.at(w).unwrap(), lu.at(w).unwrap());
                assert!(
                    (a - b).norm() <= 1e-11 * b.norm(),
                    "{name} ω={w}: {a} vs {b}"
                );
            }
            let (ra, rb) = (
                roots(&fast, ROOT_RANGE.0, ROOT_RANGE.1).unwrap(),
                roots(&lu, ROOT_RANGE.0, ROOT_RANGE.1).unwrap(),
            );
            assert_eq!(ra.len(), rb.len(), "{name}");
            for (a, b) in ra.iter().zip(&rb) {
                assert!((a - b).abs() <= 1e-9 * b, "{name}: ω_lb {a} vs {b}");
            }
        }
        assert!(compared >= 5, "modal ψ compared on {compared} presets");
    }

    #[test]
    fn crone_and_exact_roots_differ_by_a_few_percent() {
        let e = fosre(3.18, -0.1, 0.8);
        let ex = w_lb_roots(&e, PsiMethod::Exact, ROOT_RANGE.0, ROOT_RANGE.1).unwrap();
        let cr = w_lb_roots(&e, PsiMethod::Crone, ROOT_RANGE.0, ROOT_RANGE.1).unwrap();
        assert_eq!((ex.len(), cr.len()), (1, 1));
        let rel = (ex[0] - cr[0]).abs() / ex[0];
        assert!(rel > 1e-6 && rel < 0.1, "relative difference {rel}");
    }

    #[test]
    fn harmonics_vanish_at_w_lb() {
        // Remark 2, on the realisation that is actually simulated (CRONE ψ of the state space).
        let elems = [
            fosre(2.0, -0.4, 2.5),
            fosre(3.18, -0.1, 0.8),
            fosre(1.2, -0.4, 1.3),
        ];
        for e in elems
            .iter()
            .chain([ResetElement::sosre(HZ * 2.0, 1.0, 0.2).unwrap()].iter())
        {
            let r = w_lb_roots(e, PsiMethod::Crone, ROOT_RANGE.0, ROOT_RANGE.1).unwrap();
            assert!(!r.is_empty());
            let g = harmonics_at(e, r[0], &[1, 3, 5, 7, 9]).unwrap();
            for gn in &g[1..] {
                assert!(
                    gn.norm() <= 1e-9 * g[0].norm(),
                    "{:?}: {}",
                    e.kind,
                    gn.norm() / g[0].norm()
                );
            }
            // … and G₁ is the base-linear response there.
            let lin = e.sys.freq_response(r[0]);
            assert!((g[0] - lin).norm() <= 1e-9 * lin.norm());
        }
    }

    #[test]
    fn inverse_design_round_trips() {
        for &(w_lb_hz, l, w_l_hz) in &[(2.0, -0.4, 2.5), (0.8, -0.4, 1.3), (5.0, -0.1, 0.8)] {
            let w_ra = w_ra_for_w_lb(HZ * w_lb_hz, l, HZ * w_l_hz).unwrap();
            let e = fosre(w_ra / HZ, l, w_l_hz);
            let r = w_lb_roots(&e, PsiMethod::Exact, ROOT_RANGE.0, ROOT_RANGE.1).unwrap();
            assert!(
                r.iter().any(|&w| (w / (HZ * w_lb_hz) - 1.0).abs() < 1e-10),
                "{r:?}"
            );
        }
        assert!(w_ra_for_w_lb(1.0, 0.0, 1.0).is_err());
        assert!(w_ra_for_w_lb(-1.0, -0.2, 1.0).is_err());
    }

    #[test]
    fn lambda_zero_has_no_root_and_sore_has_no_psi() {
        let e = fosre(2.0, 0.0, 2.5);
        assert!(w_lb_roots(&e, PsiMethod::Exact, ROOT_RANGE.0, ROOT_RANGE.1)
            .unwrap()
            .is_empty());
        let s = ResetElement::sore(3.0, 1.0, 0.2).unwrap();
        assert!(psi(&s, 1.0, PsiMethod::Exact).is_err());
        assert!(psi_response(&e, &[], PsiMethod::Exact).is_err());
    }
}
