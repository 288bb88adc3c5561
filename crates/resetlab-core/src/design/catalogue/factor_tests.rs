//! The block factors against their textbook formulas and their realisations.

use std::f64::consts::PI;

use num_complex::Complex64;

use super::tests::transfer;
use super::*;
use crate::lti::StateSpace;

fn hz(f: f64) -> f64 {
    2.0 * PI * f
}

#[test]
fn notch_depth_at_its_centre_is_the_damping_ratio() {
    for (w_n, zz, zp) in [(100.0, 0.05, 0.5), (7.0, 0.0, 0.2), (3e3, 0.3, 0.3)] {
        let n = FactorSpec::Notch {
            w_n_hz: w_n,
            zeta_z: zz,
            zeta_p: zp,
        };
        let g = n.response(hz(w_n));
        assert!((g.norm() - zz / zp).abs() < 1e-12, "{g}");
        assert!(g.im.abs() < 1e-12);
        // Far from ω_n it passes: 1 at DC, 1 at high frequency.
        assert!((n.response(hz(w_n) * 1e-4).norm() - 1.0).abs() < 1e-6);
        assert!((n.response(hz(w_n) * 1e4).norm() - 1.0).abs() < 1e-6);
    }
}

#[test]
fn lead_phase_peaks_at_the_geometric_mean_of_its_corners() {
    for (z, p) in [(50.0, 500.0), (1.0, 3.0), (10.0, 1e4)] {
        let f = FactorSpec::LeadLag {
            w_z_hz: z,
            w_p_hz: p,
        };
        let w_m = hz((z * p).sqrt());
        let phi = f.response(w_m).arg();
        assert!((phi - ((p - z) / (p + z)).asin()).abs() < 1e-12, "{z} {p}");
        assert!(f.response(w_m * 1.01).arg() < phi && f.response(w_m / 1.01).arg() < phi);
        // The gain climbs from 1 to ω_p/ω_z.
        assert!((f.response(hz(z) * 1e-6).norm() - 1.0).abs() < 1e-9);
        assert!((f.response(hz(p) * 1e6).norm() - p / z).abs() < 1e-5 * p / z);
        // The same factor reversed is the lag: the reciprocal.
        let lag = FactorSpec::LeadLag {
            w_z_hz: p,
            w_p_hz: z,
        };
        assert!((lag.response(w_m) * f.response(w_m) - 1.0).norm() < 1e-12);
    }
}

#[test]
fn the_other_factors_have_their_textbook_values() {
    let w_i = 15.0;
    let pi = FactorSpec::Pi { w_i_hz: w_i }.response(hz(w_i));
    assert!((pi.norm() - 2f64.sqrt()).abs() < 1e-12);
    assert!((pi.arg() + PI / 4.0).abs() < 1e-12);
    let i = FactorSpec::Integrator.response(4.0);
    assert!((i - Complex64::new(0.0, -0.25)).norm() < 1e-15);
    let k = FactorSpec::Gain { k: -3.0 }.response(10.0);
    assert_eq!(k, Complex64::new(-3.0, 0.0));
    let lp1 = FactorSpec::LowPass1 { w_hz: 40.0 }.response(hz(40.0));
    assert!((lp1.norm() - 0.5f64.sqrt()).abs() < 1e-12 && (lp1.arg() + PI / 4.0).abs() < 1e-12);
    for zeta in [0.1, 0.5f64.sqrt(), 1.0, 2.0] {
        let lp2 = FactorSpec::LowPass2 { w_hz: 40.0, zeta }.response(hz(40.0));
        assert!((lp2.norm() - 1.0 / (2.0 * zeta)).abs() < 1e-12);
        assert!((lp2.arg() + PI / 2.0).abs() < 1e-12);
    }
    // ζ = 1 is the design's critically damped low-pass.
    let lp2 = FactorSpec::LowPass2 {
        w_hz: 1500.0,
        zeta: 1.0,
    };
    let fixed = StateSpace::low_pass2(hz(1500.0)).unwrap();
    for w in [10.0, 9424.8, 1e5] {
        assert!((lp2.response(w) - fixed.freq_response(w)).norm() < 1e-12);
    }
    // The tamed derivative: √(ω_t/ω_d) at the geometric mean of its corners.
    let (d, t) = (32.0, 705.0);
    let td = FactorSpec::TamedDerivative {
        w_d_hz: d,
        w_t_hz: t,
    };
    let g = td.response(hz((d * t).sqrt()));
    assert!((g.norm() - (t / d).sqrt()).abs() < 1e-12);
}

#[test]
fn factor_realisations_are_their_responses() {
    for f in FACTORS {
        let spec = f.default_spec();
        if f.kind == "frf" {
            // Measured data has no realisation: the error says to fit a model.
            assert!(spec.state_space().unwrap_err().to_string().contains("fit"));
            continue;
        }
        assert_eq!(spec.entry().kind, f.kind);
        let ss = spec.state_space().unwrap();
        // The delay is exact in frequency and its Padé approximation in time: they agree where
        // ωτ is small ([6/6]: to 1e-9 up to ωτ = 1).
        let (ws, tol): (&[f64], f64) = if f.kind == "delay" {
            (&[0.7, 30.0, 628.3, 2000.0], 1e-9)
        } else {
            (&[0.7, 30.0, 628.3, 9e3, 2e5], 1e-12)
        };
        for &w in ws {
            let (a, b) = (ss.freq_response(w), spec.response(w));
            assert!(
                (a - b).norm() <= tol * b.norm(),
                "{} ω = {w}: {a} vs {b}",
                f.kind
            );
            if ss.order() > 0 {
                assert!(
                    (transfer(&ss, w) - b).norm() <= tol * b.norm(),
                    "{}",
                    f.kind
                );
            }
        }
    }
}

#[test]
fn factor_entries_match_their_variants_in_json() {
    for f in FACTORS {
        let spec = f.default_spec();
        let json = serde_json::to_value(&spec).unwrap();
        assert_eq!(json["kind"], f.kind);
        for p in f.params {
            // An optional count left to its default is absent (the Padé order).
            if !(p.integer && json[p.name].is_null()) {
                assert_eq!(json[p.name], p.default, "{} {}", f.kind, p.name);
            }
        }
        let back: FactorSpec = serde_json::from_value(json).unwrap();
        assert_eq!(back, spec);
        assert!(factor(f.kind).is_some());
    }
    let notch: FactorSpec =
        serde_json::from_str(r#"{"kind":"notch","w_n_hz":50,"zeta_z":0.1,"zeta_p":0.4}"#).unwrap();
    assert_eq!(notch.param("zeta_p"), Some(0.4));
}

#[test]
fn factors_out_of_range_are_rejected_when_realised() {
    let bad = [
        FactorSpec::Gain { k: f64::NAN },
        FactorSpec::Gain { k: 1e13 },
        FactorSpec::Pi { w_i_hz: 0.0 },
        FactorSpec::LowPass2 {
            w_hz: 10.0,
            zeta: 0.0,
        },
        FactorSpec::Notch {
            w_n_hz: 10.0,
            zeta_z: 0.1,
            zeta_p: 0.0,
        },
        FactorSpec::Notch {
            w_n_hz: 10.0,
            zeta_z: -0.1,
            zeta_p: 0.5,
        },
        FactorSpec::LeadLag {
            w_z_hz: f64::INFINITY,
            w_p_hz: 1.0,
        },
    ];
    for f in bad {
        assert!(f.state_space().is_err(), "{f:?}");
    }
}
