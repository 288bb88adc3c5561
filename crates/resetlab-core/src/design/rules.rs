//! The two rules docs/conventions.md adds to the paper (which leaves k_p and α open), both on the first
//! harmonic (describing function) at the crossover target ω_c:
//!
//! - α rule: the CgLp has unit first-harmonic gain at ω_c, |G₁ᴿ(ω_c) D_noLPF(jω_c)| = 1 (D without
//!   its low-pass), solved for α by bisection in log α over [10⁻⁴, 10⁴];
//! - k_p rule: |L₁(jω_c)| = 1, where L₁ = G₁ᴿ · (the linear tail); the tail is linear in k_p, so
//!   k_p = 1 / |G₁ᴿ(ω_c) T(jω_c)| with T the tail realised with k_p = 1.
//!
//! Either is skipped when the design gives the value.

use num_complex::Complex64;

use super::lead::LeadKind;
use crate::error::{Error, Result};
use crate::solve::{self, Split};
use crate::units::rad_s_to_hz;

/// The α rule for an element whose first harmonic at ω_c has magnitude `g1`.
pub(super) fn alpha_rule(g1: f64, kind: &LeadKind, w_c: f64) -> Result<f64> {
    let s = Complex64::new(0.0, w_c);
    let f = |a: f64| (g1 * kind.numerator(a, s).norm()).ln();
    let (lo, hi) = (1e-4f64, 1e4f64);
    let (f_lo, f_hi) = (f(lo), f(hi));
    if !(f_lo.is_finite() && f_hi.is_finite()) || f_lo.signum() == f_hi.signum() {
        return Err(Error::Infeasible(format!(
            "the α rule has no solution in [1e-4, 1e4]: |G₁ᴿ·D| at ω_c = {:.4} Hz stays {} 1; set α explicitly",
            rad_s_to_hz(w_c),
            if f_lo > 0.0 { "above" } else { "below" }
        )));
    }
    // In log α to the last bit; a value of exactly 0 counts with the positive side.
    let side = |a: f64| {
        let v = f(a);
        if v.is_nan() {
            Err(Error::NotFinite {
                what: "the α rule's |G₁ᴿ·D|",
                context: format!(" at α = {a}"),
            })
        } else {
            Ok(v.signum() == f_lo.signum())
        }
    };
    Ok(solve::bisect_by(side, lo, hi, Split::Log, 0.0, 200)?.mid())
}

/// The k_p rule, from the element's first harmonic at ω_c (1 without an element) and the tail's
/// response at ω_c for k_p = 1.
pub(super) fn kp_rule(r1_at_wc: Complex64, tail_unit_kp_at_wc: Complex64) -> Result<f64> {
    let g = (r1_at_wc * tail_unit_kp_at_wc).norm();
    if !(g.is_finite() && g > 0.0) {
        return Err(Error::Infeasible(
            "the k_p rule fails: the open loop has no finite non-zero gain at ω_c".into(),
        ));
    }
    Ok(1.0 / g)
}

#[cfg(test)]
mod tests {
    use num_complex::Complex64;

    use crate::design::{BuiltDesign, LeadKind, PlantSpec};
    use crate::hosidf::harmonics_at;
    use crate::presets::preset;

    /// The tail after the element for k_p = 1, multiplied out block by block from the formulas of
    /// the paper's loop (the evaluation the rules used before the tail was realised once), with
    /// the plant num(s)/den(s) of the schema by Horner.
    fn tail_from_blocks(b: &BuiltDesign, plant: &PlantSpec, s: Complex64) -> Complex64 {
        let lpf2 = 1.0 / ((s / b.w_f) * (s / b.w_f) + 2.0 * s / b.w_f + 1.0);
        let lead = match &b.lead {
            None => lpf2,
            Some(l) => match &l.kind {
                LeadKind::Fore { w_ra } => (s / (l.alpha * w_ra) + 1.0) / (s / b.w_f + 1.0),
                LeadKind::Second { w_ra, beta } => {
                    let x = s / (l.alpha * w_ra);
                    (x * x + 2.0 * beta * x + 1.0) * lpf2
                }
                LeadKind::Fosre { w_ra, beta, crone } => {
                    let wr = l.alpha * w_ra;
                    ((s / (wr * wr) + 2.0 * beta / wr) / crone.eval(s) + 1.0) * lpf2
                }
            },
        };
        let pi = 1.0 + b.w_i / s;
        let td = (s / b.w_d + 1.0) / (s / b.w_t + 1.0);
        let horner = |p: &[f64]| {
            p.iter()
                .fold(Complex64::new(0.0, 0.0), |acc, &c| acc * s + c)
        };
        lead * pi * td * horner(&plant.num) / horner(&plant.den)
    }

    /// α from |G₁ᴿ D_noLPF| = 1 solved independently: in closed form where the numerator allows
    /// (FORE: |1 + jx| = 1/g₁; SORE/SOSRE: |1 − x² + 2jβx| = 1/g₁, a quadratic in x²), by
    /// secant iteration on the numerator formula otherwise (FOSRE).
    fn alpha_independent(kind: &LeadKind, g1: f64, w_c: f64) -> f64 {
        match kind {
            LeadKind::Fore { w_ra } => w_c / (w_ra * (1.0 / (g1 * g1) - 1.0).sqrt()),
            LeadKind::Second { w_ra, beta } => {
                // (x²)² + (4β² − 2) x² + 1 − 1/g₁² = 0, the positive root.
                let p = 4.0 * beta * beta - 2.0;
                let q = 1.0 - 1.0 / (g1 * g1);
                let x2 = (-p + (p * p - 4.0 * q).sqrt()) / 2.0;
                w_c / (w_ra * x2.sqrt())
            }
            LeadKind::Fosre { .. } => {
                let s = Complex64::new(0.0, w_c);
                let f = |la: f64| Ok((g1 * kind.numerator(la.exp(), s).norm()).ln());
                crate::solve::secant(f, 0.0, 0.5, 1e-15, 100).unwrap().exp()
            }
        }
    }

    #[test]
    fn rules_from_the_realised_tail_equal_the_block_formulas() {
        let mut checked_alpha = 0;
        for name in crate::presets::paper_names() {
            let d = preset(name).unwrap();
            let b = d.build().unwrap();
            let r1 = match &b.element {
                None => Complex64::new(1.0, 0.0),
                Some(el) => harmonics_at(el, b.w_c, &[1]).unwrap()[0],
            };
            if let (Some(lead), Some(spec)) = (&b.lead, &d.cglp) {
                if spec.alpha.is_none() {
                    let alpha = alpha_independent(&lead.kind, r1.norm(), b.w_c);
                    assert!(
                        (lead.alpha / alpha - 1.0).abs() < 1e-9,
                        "{name}: α {} vs {alpha}",
                        lead.alpha
                    );
                    checked_alpha += 1;
                }
            }
            let s = Complex64::new(0.0, b.w_c);
            let kp = 1.0 / (r1 * tail_from_blocks(&b, &d.plant, s)).norm();
            assert!(
                (b.kp / kp - 1.0).abs() < 1e-9,
                "{name}: k_p {} vs {kp}",
                b.kp
            );
            // And the tail itself: as evaluated (the product of its realised blocks) and chained
            // into one state space. The lead's realisation carries a feedthrough (ω_f/ω_r)² of
            // 10⁴–10⁶ that its dynamics cancel towards DC, which costs digits below 1 Hz.
            for f in [1e-3, 0.01, 1.0, 150.0, 1e4, 1e5] {
                let w = crate::units::hz_to_rad_s(f);
                let s = Complex64::new(0.0, w);
                let blocks = tail_from_blocks(&b, &d.plant, s);
                let used = b.tail_freq_response(w) / b.kp;
                let tol = if f <= 1.0 { 1e-8 } else { 1e-12 };
                assert!(
                    (used - blocks).norm() < tol * blocks.norm(),
                    "{name} {f} Hz: {used} vs {blocks}"
                );
                let chained = b.tail_unit_kp().eval(s);
                assert!(
                    (chained - blocks).norm() < 10.0 * tol * blocks.norm(),
                    "{name} {f} Hz"
                );
            }
        }
        // Every kind of lead had its α checked (FORE, SORE/SOSRE, FOSRE).
        assert!(checked_alpha >= 6, "{checked_alpha}");
    }

    #[test]
    fn explicit_values_skip_the_rules() {
        let mut d = preset("set1-fosre").unwrap();
        d.cglp.as_mut().unwrap().alpha = Some(0.7);
        d.controller.kp = Some(2.5);
        let b = d.build().unwrap();
        assert_eq!(
            (b.lead.unwrap().alpha, b.kp, b.kp_from_rule),
            (0.7, 2.5, false)
        );
        // |1 − x² + 2jx| = 1 + x² ≥ 1 for β = 1: with g₁ = 2 the CgLp gain never falls to 1, and
        // the rule says so.
        let kind = LeadKind::Second {
            w_ra: 10.0,
            beta: 1.0,
        };
        let e = super::alpha_rule(2.0, &kind, 900.0).unwrap_err();
        assert!(e.to_string().contains("set α explicitly"), "{e}");
    }
}
