//! The tuner against the guideline it automates: the tuned design has ψ(ω_lb) = 0, ψ(ω_c) below
//! the limit and the asked phase margin (measured again on the rebuilt design); the third-harmonic
//! peak is a local maximum of |L₃|; unreachable or invalid requests are refused, naming the limit.

use super::*;
use crate::presets::preset;

#[test]
fn tuned_design_meets_the_guideline() {
    let req = TuneRequest {
        w_lb_hz: 2.0,
        w_c_hz: 150.0,
        pm_deg: 45.0,
    };
    let (d, r) = tune(preset("set1-fosre").unwrap(), req).unwrap();
    assert!(
        r.psi_at_w_lb_rad.abs() <= 1e-9,
        "ψ(ω_lb) = {}",
        r.psi_at_w_lb_rad
    );
    assert!(r.psi_c_deg < PSI_C_LIMIT_DEG, "ψ(ω_c) = {}", r.psi_c_deg);
    assert!(
        (r.phase_margin_deg - 45.0).abs() < 0.5,
        "PM {}",
        r.phase_margin_deg
    );
    // The reported PM is the design's: rebuild and measure independently.
    let m = d.build().unwrap().margins().unwrap();
    assert!((m.phase_margin_deg - r.phase_margin_deg).abs() < 1e-9);
    assert!(r.trace.len() >= 2);
}

#[test]
fn third_harmonic_peak_is_a_maximum_of_l3() {
    // The paper (Sec. 6): with the stage's 2.5 Hz resonance the 3rd harmonic peaks near 0.8 Hz.
    let d = preset("set1-sosre").unwrap();
    let f = third_harmonic_peak_hz(&d).unwrap();
    assert!((0.6..1.0).contains(&f), "peak at {f} Hz");
    let b = d.build().unwrap();
    let el = b.element.as_ref().unwrap();
    let tail = b.tail_state_space().unwrap();
    let l3 = |fz: f64| {
        let w = hz_to_rad_s(fz);
        (harmonics_at(el, w, &[3]).unwrap()[0] * tail.freq_response(3.0 * w)).norm()
    };
    assert!(l3(f) >= l3(f * 1.01) && l3(f) >= l3(f / 1.01));
    assert!(third_harmonic_peak_hz(&preset("set1-pid").unwrap()).is_err());
}

#[test]
fn unreachable_requests_name_the_limit() {
    let base = preset("set1-fosre").unwrap();
    let e = tune(
        base.clone(),
        TuneRequest {
            w_lb_hz: 2.0,
            w_c_hz: 150.0,
            pm_deg: 89.0,
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("γ = −1"), "{e}");
    let e = tune(
        base.clone(),
        TuneRequest {
            w_lb_hz: 200.0,
            w_c_hz: 150.0,
            pm_deg: 45.0,
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("below the crossover"), "{e}");
    assert!(tune(
        base,
        TuneRequest {
            w_lb_hz: f64::NAN,
            w_c_hz: 150.0,
            pm_deg: 45.0
        }
    )
    .is_err());
}
