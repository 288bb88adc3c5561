//! The general loop against the paper's loop it generalises, and its own identities.

use num_complex::Complex64;

use super::{Block, Design, HosidfOf};
use crate::catalogue::FactorSpec;
use crate::presets::{paper_names, preset};
use crate::units::hz_to_rad_s;

fn rel(a: Complex64, b: Complex64) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

#[test]
fn every_preset_as_a_general_loop_gives_the_paper_loop_to_rounding() {
    // Two evaluations of the same loop (the general chain's and the paper path's block
    // evaluators, which round differently): measured ≤ 1.7e-13 relative over these points.
    let tol = 3e-13;
    let mut worst: f64 = 0.0;
    let freqs: Vec<f64> = [0.5, 2.0, 9.0, 150.0, 700.0].map(hz_to_rad_s).to_vec();
    let ns = [1, 3, 5, 7];
    for name in paper_names() {
        let v1 = preset(name).unwrap();
        let v2 = v1.to_general().unwrap();
        // It survives JSON (a link, a file) unchanged.
        let json = serde_json::to_string(&v2).unwrap();
        assert_eq!(serde_json::from_str::<Design>(&json).unwrap(), v2, "{name}");
        let (a, b) = (v1.build().unwrap(), v2.build().unwrap());
        assert!(
            (a.kp / b.kp - 1.0).abs() < 1e-13,
            "{name}: k_p {} {}",
            a.kp,
            b.kp
        );
        let of = HosidfOf::OpenLoop;
        let (ha, hb) = match (a.hosidf(of, &freqs, &ns), b.hosidf(of, &freqs, &ns)) {
            (Ok(x), Ok(y)) => (x, y),
            (Err(_), Ok(y)) => {
                // A PID: the paper path refuses, the general one answers R = 1 (no harmonics).
                for (w, &f) in freqs.iter().enumerate() {
                    let l = a.l1(f, false).unwrap();
                    assert!(rel(y.harmonics[0].values[w], l) < 1e-13, "{name}");
                    assert!(y.harmonics[1..]
                        .iter()
                        .all(|h| h.values[w] == Complex64::ZERO));
                }
                continue;
            }
            (x, y) => panic!("{name}: {x:?} {y:?}"),
        };
        for (x, y) in ha.harmonics.iter().zip(&hb.harmonics) {
            for (p, q) in x.values.iter().zip(&y.values) {
                worst = worst.max(rel(*q, *p));
                assert!(rel(*q, *p) < tol, "{name} n={}: {p} {q}", x.n);
            }
        }
        let (ma, mb) = (a.margins().unwrap(), b.margins().unwrap());
        assert!(
            (ma.phase_margin_deg - mb.phase_margin_deg).abs() < 1e-10,
            "{name}"
        );
        assert!(
            (ma.base_linear_phase_margin_deg - mb.base_linear_phase_margin_deg).abs() < 1e-10,
            "{name}"
        );
        assert!(
            (ma.crossover_hz / mb.crossover_hz - 1.0).abs() < 1e-12,
            "{name}"
        );
        let (ca, cb) = (
            a.closed_loop_hosisf(&freqs, 15).unwrap(),
            b.closed_loop_hosisf(&freqs, 15).unwrap(),
        );
        for (x, y) in ca.hosisf.iter().zip(&cb.hosisf) {
            for (p, q) in x.values.iter().zip(&y.values) {
                worst = worst.max(rel(*q, *p));
                assert!(rel(*q, *p) < tol, "{name} S_{}: {p} {q}", x.n);
            }
        }
        assert_eq!(
            ca.predicted_crossings_per_period, cb.predicted_crossings_per_period,
            "{name}"
        );
        // The closed loops in time: r → e and r → u_R at a few frequencies (two realisations).
        let (la, lb) = (a.closed_loop().unwrap(), b.closed_loop().unwrap());
        assert_eq!(la.n_element, lb.n_element);
        assert!(lb.trigger_is_error);
        for &w in &freqs {
            let s = Complex64::new(0.0, w);
            let (ea, eb) = (
                la.reference_to_error().eval(s),
                lb.reference_to_error().eval(s),
            );
            assert!(rel(eb, ea) < 1e-9, "{name} e at {w}");
        }
    }
    eprintln!("general vs paper loop: worst relative difference {worst:e}");
}

#[test]
fn the_documented_minimal_version_2_form_loads_and_is_taken_as_written() {
    // docs/cli.md: a general element in a loop of tf, gain and delay factors.
    let json = r#"{"version": 2,
        "element": {"kind": "general", "a": [[-10.0]], "b": [10.0], "c": [1.0], "d": 0.0, "a_rho": [[0.0]]},
        "loop": {"c_pos": {"factors": [{"kind": "gain", "k": 300.0}, {"kind": "pi", "w_i_hz": 10.0}]},
                 "plant": {"factors": [{"kind": "tf", "num": [1.0], "den": [2.0, 0.0, 0.0]},
                                       {"kind": "delay", "tau_s": 5e-4}]}}}"#;
    let d: Design = serde_json::from_str(json).unwrap();
    let b = d.build().unwrap();
    assert_eq!(b.kp, 1.0);
    let w = hz_to_rad_s(40.0);
    let s = Complex64::new(0.0, w);
    let el = b.element.as_ref().unwrap();
    let h1 = crate::hosidf::harmonics_at(el, w, &[1]).unwrap()[0];
    let expect = h1 * 300.0 * (1.0 + hz_to_rad_s(10.0) / s) / (2.0 * s * s) * (-s * 5e-4).exp();
    assert!(rel(b.l1(w, false).unwrap(), expect) < 1e-13);
    // In time the delay is its Padé approximation: the closed loop exists and is realised.
    assert!(b.closed_loop().is_ok());
    // A missing plant is an error naming it.
    let bad = r#"{"version": 2, "loop": {"c_pos": {"factors": []}}}"#;
    assert!(serde_json::from_str::<Design>(bad)
        .unwrap_err()
        .to_string()
        .contains("plant"));
}

#[test]
fn the_parallel_path_and_pre_filter_enter_the_first_harmonic_as_the_block_diagram_says() {
    let mut d = preset("set1-pid").unwrap().to_general().unwrap();
    d.element = Some(crate::design::ElementSpec::Pci {
        w_ri_hz: 20.0,
        gamma: 0.0,
    });
    let lp = d.loop_.as_mut().unwrap();
    let lag = FactorSpec::LeadLag {
        w_z_hz: 300.0,
        w_p_hz: 30.0,
    };
    lp.c_pre = Some(Block::of(lag.clone()));
    lp.c_par = Some(Block::of(FactorSpec::Gain { k: 0.5 }));
    let b = d.build().unwrap();
    let g = b.general().unwrap();
    let w = hz_to_rad_s(120.0);
    let s = Complex64::new(0.0, w);
    let h = crate::hosidf::harmonics_at(b.element.as_ref().unwrap(), w, &[1, 3]).unwrap();
    let expect = lag.eval(s) * (h[0] + 0.5) * g.post(s);
    assert!(rel(b.l1(w, false).unwrap(), expect) < 1e-14);
    let ol = b.hosidf(HosidfOf::OpenLoop, &[w], &[1, 3]).unwrap();
    let l3 = lag.eval(s) * h[1] * g.post(Complex64::new(0.0, 3.0 * w));
    assert!(rel(ol.harmonics[1].values[0], l3) < 1e-14);
}

#[test]
fn prepared_factors_are_their_formulas() {
    use crate::catalogue::FACTORS;
    for entry in FACTORS {
        let f = entry.default_spec();
        let Some(eval) = super::general::prepared(&f) else {
            continue;
        };
        for w in [0.3, 7.0, 600.0, 2e4, 3e6] {
            let s = Complex64::new(0.0, w);
            assert!(rel(eval(s), f.eval(s)) < 1e-14, "{} at {w}", entry.kind);
        }
    }
}
