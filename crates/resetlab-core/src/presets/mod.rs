//! Named designs (docs/cli.md): the elements of Sec. 2–3, the examples of fig:FOSRE_HOSIDF_bpp, and the
//! two controller sets of Table tab:params *as printed* (frequencies in Hz).

mod loops;

pub use loops::LOOP_PRESETS;

use crate::design::{CglpSpec, ControllerSpec, Design, ElementSpec, PlantSpec};
use crate::error::{Error, Result};
use crate::psi::w_ra_for_w_lb;
use crate::units::{hz_to_rad_s, rad_s_to_hz};

/// Name and one-line description of every preset, in menu order.
pub const PRESETS: &[(&str, &str)] = &[
    ("fig-fosre", "FOSRE CgLp of fig:FOSRE_HOSIDF_bpp: ω_rα 3.18 Hz, β 1, α 0.94, ω_l 0.8 Hz, λ −0.1, γ 0.2"),
    ("fig-sosre", "SOSRE CgLp of fig:FOSRE_HOSIDF_bpp: ω_rα 6.5 Hz, β 1, α 1.12, γ 0.2"),
    ("set1-pid", "Set 1 PID (tab:params): ω_i 15, ω_d 32, ω_t 705, ω_f 1500 Hz"),
    ("set1-sosre", "Set 1 SOSRE CgLp (tab:params): ω_rα 2 Hz, β 1, γ 0.2"),
    ("set1-fosre", "Set 1 FOSRE CgLp as printed (tab:params): ω_rα 2 Hz, λ −0.4, ω_l 2.5 Hz — gives ω_lb ≈ 7.6 Hz, not 2 Hz"),
    ("set2-pid", "Set 2 PID (tab:params, same as set 1)"),
    ("set2-sosre", "Set 2 SOSRE CgLp (tab:params): ω_rα 0.8 Hz, β 1, γ 0.2"),
    ("set2-fosre", "Set 2 FOSRE CgLp as printed (tab:params): ω_rα 1.2 Hz, λ −0.4, ω_l 1.3 Hz — gives ω_lb ≈ 2.8 Hz, not 0.8 Hz"),
    ("clegg", "Clegg integrator (A=0, B=C=1, A_ρ=0) ahead of the set-1 PID controller"),
    ("gci", "Generalised Clegg integrator, γ 0.5, ahead of the set-1 PID controller"),
    ("fore", "GFORE CgLp: ω_rα 10 Hz, γ 0.2, set-1 controller"),
    ("sore", "SORE CgLp: ω_rα 10 Hz, β 1, γ 0.2 (both states reset), set-1 controller"),
    ("sosre", "SOSRE CgLp: ω_rα 2 Hz (= its ω_lb), β 1, γ 0.2, set-1 controller"),
    ("fosre", "FOSRE CgLp with λ −0.4, ω_l 2.5 Hz and ω_rα solved for ω_lb = 2 Hz (the text's claim for set 1)"),
];

/// Every preset name: the paper's loops, then the general loops.
pub fn names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().chain(LOOP_PRESETS).map(|(n, _)| *n)
}

/// The paper's presets only (version 1: the loop of Fig. closed-loop).
pub fn paper_names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().map(|(n, _)| *n)
}

/// Name and description of every preset (the paper's loops, then the general loops).
pub fn all() -> impl Iterator<Item = &'static (&'static str, &'static str)> {
    PRESETS.iter().chain(LOOP_PRESETS)
}

fn cglp_controller() -> ControllerSpec {
    ControllerSpec::paper()
}

fn pid_controller() -> ControllerSpec {
    ControllerSpec {
        kp: None,
        w_i_hz: 15.0,
        w_d_hz: 32.0,
        w_t_hz: 705.0,
        w_f_hz: 1500.0,
        w_c_hz: 150.0,
    }
}

fn fosre(w_ra_hz: f64, lambda: f64, w_l_hz: f64) -> ElementSpec {
    ElementSpec::Fosre {
        w_ra_hz,
        beta: 1.0,
        gamma: 0.2,
        lambda,
        w_l_hz,
        w_h_hz: None,
        crone_n: None,
    }
}

fn sosre(w_ra_hz: f64) -> ElementSpec {
    ElementSpec::Sosre {
        w_ra_hz,
        beta: 1.0,
        gamma: 0.2,
    }
}

/// The design of a named preset.
pub fn preset(name: &str) -> Result<Design> {
    if let Some(d) = loops::loop_preset(name) {
        return d;
    }
    let description = PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, d)| d.to_string())
        .ok_or_else(|| Error::UnknownPreset(name.to_string()))?;
    let (element, alpha, controller) = match name {
        "fig-fosre" => (
            Some(fosre(3.18, -0.1, 0.8)),
            Some(Some(0.94)),
            cglp_controller(),
        ),
        "fig-sosre" => (Some(sosre(6.5)), Some(Some(1.12)), cglp_controller()),
        "set1-pid" | "set2-pid" => (None, None, pid_controller()),
        "set1-sosre" => (Some(sosre(2.0)), Some(None), cglp_controller()),
        "set2-sosre" => (Some(sosre(0.8)), Some(None), cglp_controller()),
        "set1-fosre" => (Some(fosre(2.0, -0.4, 2.5)), Some(None), cglp_controller()),
        "set2-fosre" => (Some(fosre(1.2, -0.4, 1.3)), Some(None), cglp_controller()),
        "clegg" => (Some(ElementSpec::Clegg), None, pid_controller()),
        "gci" => (
            Some(ElementSpec::Gci { gamma: 0.5 }),
            None,
            pid_controller(),
        ),
        "fore" => (
            Some(ElementSpec::Fore {
                w_ra_hz: 10.0,
                gamma: 0.2,
            }),
            Some(None),
            cglp_controller(),
        ),
        "sore" => (
            Some(ElementSpec::Sore {
                w_ra_hz: 10.0,
                beta: 1.0,
                gamma: 0.2,
            }),
            Some(None),
            cglp_controller(),
        ),
        "sosre" => (Some(sosre(2.0)), Some(None), cglp_controller()),
        "fosre" => {
            let w_ra = rad_s_to_hz(w_ra_for_w_lb(hz_to_rad_s(2.0), -0.4, hz_to_rad_s(2.5))?);
            (Some(fosre(w_ra, -0.4, 2.5)), Some(None), cglp_controller())
        }
        _ => return Err(Error::UnknownPreset(name.to_string())),
    };
    Ok(Design {
        version: None,
        name: name.to_string(),
        description,
        element,
        cglp: alpha.map(|alpha| CglpSpec { alpha }),
        controller,
        plant: PlantSpec::stage(),
        loop_: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_builds_and_round_trips_through_json() {
        for name in names() {
            let d = preset(name).unwrap();
            let json = serde_json::to_string(&d).unwrap();
            let back: Design = serde_json::from_str(&json).unwrap();
            assert_eq!(back, d);
            d.build().unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert!(matches!(preset("nope"), Err(Error::UnknownPreset(_))));
    }
}
