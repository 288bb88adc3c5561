//! Presets of the general loop (version-2 designs): the worked example of the 2026 reset-control
//! toolbox of the TU Delft group (a 1 kg mass with a 0.5 ms delay; a PID at 100 Hz with 30° phase
//! margin; PI + CgLp add-ons, mild and aggressive, the latter with the complementary notch pair
//! F, F⁻¹ and with a shaping filter C_s), and two loops on the paper's stage that use the parts
//! the paper's loop has not: a PCI (a Clegg integrator beside a proportional path C_par) and a
//! shaped Clegg integrator (a lead C_s in the reset trigger).
//!
//! The toolbox's design steps are recomputed here, not copied: the PID's lead from the plant's
//! phase at the crossover, the CgLp's low-pass corner ω_f by root-finding on the CgLp's phase at
//! the crossover (the toolbox solves a quadratic for the same condition).

use num_complex::Complex64;

use crate::catalogue::FactorSpec;
use crate::design::{Block, ControllerSpec, Design, ElementSpec, LoopSpec, PlantSpec};
use crate::element::ResetElement;
use crate::error::{Error, Result};
use crate::hosidf::harmonics_at;
use crate::solve::{self, Split};
use crate::units::{hz_to_rad_s, rad_s_to_hz};

/// Name and description of the general-loop presets, in menu order.
pub const LOOP_PRESETS: &[(&str, &str)] = &[
    ("toolbox-pid", "Toolbox example: 1 kg mass with a 0.5 ms delay, PID at 100 Hz with 30° phase margin (PI at 10 Hz, lead centred at 100 Hz)"),
    ("toolbox-cglp", "Toolbox example: the PID with a PI (15 Hz) + CgLp add-on (FORE, full reset, ω_l 70 Hz, ω_f for the PI's lag at 100 Hz, D_r in C_par), C_s = 1"),
    ("toolbox-aggressive", "Toolbox example, aggressive: PI 30 Hz + CgLp (ω_l 50 Hz) with the notch pair F (C_pre) and F⁻¹ (C_pos), Q 3/2 at 27.5 Hz, C_s = 1"),
    ("toolbox-aggressive-cs", "The aggressive toolbox loop with a shaping filter in the reset trigger: a lead C_s with 15° at 100 Hz (a stand-in for the toolbox's designed C_s)"),
    ("pci-stage", "PCI on the paper's stage: a Clegg integrator (15 Hz) beside a proportional path C_par = 1, tamed derivative 32/705 Hz, low-pass 1500 Hz, k_p for 150 Hz"),
    ("shaped-ci-stage", "The PCI stage loop with a lead C_s (50 → 500 Hz) in the reset trigger: resets move ahead of the error's zero crossings"),
];

const W_BW_HZ: f64 = 100.0;
const DELAY_S: f64 = 0.5e-3;

fn gain(k: f64) -> FactorSpec {
    FactorSpec::Gain { k }
}

fn lead_lag(w_z_hz: f64, w_p_hz: f64) -> FactorSpec {
    FactorSpec::LeadLag { w_z_hz, w_p_hz }
}

fn pi(w_i_hz: f64) -> FactorSpec {
    FactorSpec::Pi { w_i_hz }
}

fn mass_with_delay() -> Block {
    Block {
        factors: vec![
            FactorSpec::Tf {
                num: vec![1.0],
                den: vec![1.0, 0.0, 0.0],
            },
            FactorSpec::Delay {
                tau_s: DELAY_S,
                pade_order: None,
            },
        ],
    }
}

/// The toolbox's PID: PI at w_BW/10, a lead centred at w_BW giving the phase for 30° margin,
/// and K with |P C(j w_BW)| = 1. Returns (K, ω_i, ω_z, ω_p) in Hz (K plain).
fn toolbox_pid() -> (f64, f64, f64, f64) {
    let w = hz_to_rad_s(W_BW_HZ);
    let w_i = w / 10.0;
    // The plant's phase at w: −180° − ωτ.
    let phi_p = -180.0 - (w * DELAY_S).to_degrees();
    let phi_pi = -(w_i / w).atan().to_degrees();
    let phi_lead = (-180.0 + 30.0 - phi_p - phi_pi).to_radians();
    let a = (1.0 - phi_lead.sin()) / (1.0 + phi_lead.sin());
    let (w_z, w_p) = (w * a.sqrt(), w / a.sqrt());
    let s = Complex64::new(0.0, w);
    let c0 = (1.0 + w_i / s) * (1.0 + s / w_z) / (1.0 + s / w_p);
    let p = (-s * DELAY_S).exp() / (s * s);
    (
        1.0 / (p * c0).norm(),
        rad_s_to_hz(w_i),
        rad_s_to_hz(w_z),
        rad_s_to_hz(w_p),
    )
}

/// The CgLp of the toolbox (FORE, full reset): its reset element, C_c's ω_f (Hz), k_c and D_r,
/// for a lead corner `w_l_hz` that must give `theta_deg` of phase at w_BW.
fn toolbox_cglp(w_l_hz: f64, theta_deg: f64) -> Result<(ElementSpec, f64, f64, f64)> {
    let a_rho = 0.0_f64;
    let w_l = hz_to_rad_s(w_l_hz);
    let w = hz_to_rad_s(W_BW_HZ);
    // ω_r so that the FORE's DF corner sits at ω_l (the toolbox's rule).
    let g = (1.0 + (4.0 * (1.0 - a_rho) / (std::f64::consts::PI * (1.0 + a_rho))).powi(2)).sqrt();
    let w_r = w_l / g;
    let fore = ResetElement::general(
        nalgebra::DMatrix::from_element(1, 1, -w_r),
        nalgebra::DVector::from_element(1, 1.0),
        nalgebra::RowDVector::from_element(1, w_r),
        0.0,
        nalgebra::DMatrix::from_element(1, 1, a_rho),
    )?;
    let h1 = harmonics_at(&fore, w, &[1])?[0];
    let s = Complex64::new(0.0, w);
    // ∠[C_c(jω)(H₁ + D_r)] − Θ as a function of ω_f (k_c > 0 adds no phase).
    let excess = |w_f: f64| {
        let d_r = w_l / (w_f - w_l);
        let cc = (1.0 + s / w_l) / (1.0 + s / w_f);
        (cc * (h1 + d_r)).arg().to_degrees() - theta_deg
    };
    // The highest ω_f where the phase crosses Θ (the toolbox keeps the larger root).
    let (lo, hi) = (w_l * (1.0 + 1e-6), w_l * 1e4);
    let n = 2000;
    let grid = |k: usize| lo * (hi / lo).powf(k as f64 / n as f64);
    let bracket = (1..=n)
        .rev()
        .find(|&k| excess(grid(k - 1)).signum() != excess(grid(k)).signum())
        .ok_or_else(|| {
            Error::Infeasible(format!(
                "the CgLp cannot give {theta_deg:.2}° at {W_BW_HZ} Hz with ω_l = {w_l_hz} Hz"
            ))
        })?;
    let (a, b) = (grid(bracket - 1), grid(bracket));
    let sign_a = excess(a) > 0.0;
    let w_f = solve::bisect_by(
        |x| Ok((excess(x) > 0.0) == sign_a),
        a,
        b,
        Split::Log,
        0.0,
        200,
    )?
    .mid();
    let d_r = w_l / (w_f - w_l);
    let k_c = (w_f - w_l) / w_f;
    let spec = ElementSpec::General {
        a: vec![vec![-w_r]],
        b: vec![1.0],
        c: vec![w_r],
        d: 0.0,
        a_rho: vec![vec![a_rho]],
    };
    Ok((spec, rad_s_to_hz(w_f), k_c, d_r))
}

fn general(name: &str, description: &str, element: Option<ElementSpec>, lp: LoopSpec) -> Design {
    Design {
        version: Some(crate::design::GENERAL_VERSION),
        name: name.to_string(),
        description: description.to_string(),
        element,
        cglp: None,
        controller: ControllerSpec::paper(),
        plant: PlantSpec::stage(),
        loop_: Some(lp),
    }
}

/// The notch pair of the toolbox's nonlinearity shaping: F = (s²/ω_n² + s/(Q₁ω_n) + 1)/
/// (s²/ω_n² + s/(Q₂ω_n) + 1), ζ = 1/(2Q), and F⁻¹.
fn notch_pair() -> (FactorSpec, FactorSpec) {
    let (z1, z2) = (1.0 / (2.0 * 3.0), 1.0 / (2.0 * 2.0));
    let f = FactorSpec::Notch {
        w_n_hz: 27.5,
        zeta_z: z1,
        zeta_p: z2,
    };
    let f_inv = FactorSpec::Notch {
        w_n_hz: 27.5,
        zeta_z: z2,
        zeta_p: z1,
    };
    (f, f_inv)
}

/// The general-loop preset `name`, if it is one.
pub(super) fn loop_preset(name: &str) -> Option<Result<Design>> {
    let description = LOOP_PRESETS.iter().find(|(n, _)| *n == name)?.1;
    Some(build(name, description))
}

fn build(name: &str, description: &str) -> Result<Design> {
    let (k_pid, w_i, w_z, w_p) = toolbox_pid();
    let pid = || vec![gain(k_pid), pi(w_i), lead_lag(w_z, w_p)];
    let stage = || {
        Block::of(FactorSpec::Tf {
            num: PlantSpec::stage().num,
            den: PlantSpec::stage().den,
        })
    };
    let lp = |c_pre, c_s, c_par, c_pos: Vec<FactorSpec>, plant, rule| LoopSpec {
        c_pre,
        c_s,
        c_par,
        c_pos: Some(Block { factors: c_pos }),
        plant,
        crossover_rule_hz: rule,
    };
    Ok(match name {
        "toolbox-pid" => general(
            name,
            description,
            None,
            lp(None, None, None, pid(), mass_with_delay(), None),
        ),
        "toolbox-cglp" | "toolbox-aggressive" | "toolbox-aggressive-cs" => {
            let (f_i, f_l) = if name == "toolbox-cglp" {
                (15.0, 70.0)
            } else {
                (30.0, 50.0)
            };
            let theta = (f_i / W_BW_HZ).atan().to_degrees();
            let (element, w_f, k_c, d_r) = toolbox_cglp(f_l, theta)?;
            let mut pos = vec![gain(k_c), lead_lag(f_l, w_f), pi(f_i)];
            pos.extend(pid());
            let mut c_pre = None;
            if name != "toolbox-cglp" {
                let (f, f_inv) = notch_pair();
                c_pre = Some(Block::of(f));
                pos.push(f_inv);
            }
            // A lead with 15° at 100 Hz: a = (1 + sin φ)/(1 − sin φ), corners 100/√a, 100·√a.
            let c_s = (name == "toolbox-aggressive-cs").then(|| {
                let sin = 15f64.to_radians().sin();
                let a = ((1.0 + sin) / (1.0 - sin)).sqrt();
                Block::of(lead_lag(W_BW_HZ / a, W_BW_HZ * a))
            });
            let par = Some(Block::of(gain(d_r)));
            general(
                name,
                description,
                Some(element),
                lp(c_pre, c_s, par, pos, mass_with_delay(), None),
            )
        }
        "pci-stage" | "shaped-ci-stage" => {
            let clegg = ElementSpec::General {
                a: vec![vec![0.0]],
                b: vec![hz_to_rad_s(15.0)],
                c: vec![1.0],
                d: 0.0,
                a_rho: vec![vec![0.0]],
            };
            let pos = vec![
                FactorSpec::TamedDerivative {
                    w_d_hz: 32.0,
                    w_t_hz: 705.0,
                },
                FactorSpec::LowPass2 {
                    w_hz: 1500.0,
                    zeta: 1.0,
                },
            ];
            let c_s = (name == "shaped-ci-stage").then(|| Block::of(lead_lag(50.0, 500.0)));
            let par = Some(Block::of(gain(1.0)));
            general(
                name,
                description,
                Some(clegg),
                lp(None, c_s, par, pos, stage(), Some(150.0)),
            )
        }
        _ => return Err(Error::UnknownPreset(name.to_string())),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_toolbox_pid_crosses_at_100_hz_with_30_degrees() {
        let b = build("toolbox-pid", "").unwrap().build().unwrap();
        let m = b.margins().unwrap();
        assert!((m.crossover_hz - 100.0).abs() < 1e-6, "{}", m.crossover_hz);
        assert!(
            (m.phase_margin_deg - 30.0).abs() < 1e-6,
            "{}",
            m.phase_margin_deg
        );
    }

    #[test]
    fn the_toolbox_cglp_gives_back_the_pi_lag_at_the_crossover() {
        // The add-on PI·CgLp has the phase of no add-on at 100 Hz: the DF margin stays 30°.
        for name in ["toolbox-cglp", "toolbox-aggressive"] {
            let d = build(name, "").unwrap();
            let b = d.build().unwrap();
            let w = hz_to_rad_s(W_BW_HZ);
            let pid = build("toolbox-pid", "").unwrap().build().unwrap();
            let (l, l0) = (b.l1(w, false).unwrap(), pid.l1(w, false).unwrap());
            // F·F⁻¹ = 1 and the CgLp's phase equals the PI's lag: only the gain differs.
            assert!((l / l0).arg().abs() < 1e-9, "{name}: {}", (l / l0).arg());
        }
    }
}
