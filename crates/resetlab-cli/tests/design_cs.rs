//! `resetlab design-cs` through the binary: its numbers against an evaluation of the printed
//! coefficients here (the toolbox's Eq_m, k_∞, the phase and its slope at ω_pk, the block in s),
//! the design it returns read back by `frf --of cs`, the toolbox's infeasible example, and bad
//! input exiting 2 with one line.

use std::io::Write;

use serde_json::Value;

mod common;

use common::{nums, run};

const TAU: f64 = std::f64::consts::TAU;

/// (re, im) of a polynomial with ascending coefficients at j·y.
fn at_jy(c: &[f64], y: f64) -> (f64, f64) {
    c.iter().rev().fold((0.0, 0.0), |(re, im), &ck| {
        // (re + j im)(j y) + ck
        (-im * y + ck, re * y)
    })
}

fn div(n: (f64, f64), d: (f64, f64)) -> (f64, f64) {
    let m = d.0 * d.0 + d.1 * d.1;
    ((n.0 * d.0 + n.1 * d.1) / m, (n.1 * d.0 - n.0 * d.1) / m)
}

/// C_s(j 2π f) from A, B in x = s/ω_r.
fn cs(a: &[f64], b: &[f64], corner_hz: f64, f: f64) -> (f64, f64) {
    div(at_jy(a, f / corner_hz), at_jy(b, f / corner_hz))
}

fn arg(z: (f64, f64)) -> f64 {
    z.1.atan2(z.0)
}

#[test]
fn the_result_meets_its_constraints_and_its_block_is_the_filter() {
    let (corner, peak, k) = (10.0, 95.0, 0.3);
    let (code, v, err) = run(&[
        "design-cs",
        "--order",
        "2",
        "--corner-hz",
        "10",
        "--peak-hz",
        "95",
        "--k-inf",
        "0.3",
        "--phase-cap-deg",
        "15",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["feasible"], Value::Bool(true));
    assert!(v["note"].is_null());
    let (a, b) = (nums(&v["a"]), nums(&v["b"]));
    assert_eq!((a.len(), b.len(), a[0], b[0]), (3, 3, 1.0, 1.0));
    // Eq_m as the toolbox writes them: Σ_{k+l=2m−2} + Σ_{k+l=2m−1} a_k b_l (−1)^l.
    for m in 1..=2 {
        let mut e = 0.0;
        for (kk, ak) in a.iter().enumerate() {
            for (l, bl) in b.iter().enumerate() {
                if kk + l == 2 * m - 2 || kk + l == 2 * m - 1 {
                    e += ak * bl * if l.is_multiple_of(2) { 1.0 } else { -1.0 };
                }
            }
        }
        assert!(e.abs() < 1e-12, "Eq_{m} = {e}");
    }
    assert!((a[2] / b[2] / k - 1.0).abs() < 1e-12);
    let phi = arg(cs(&a, &b, corner, peak));
    assert!((phi.to_degrees() - v["phase_at_peak_deg"].as_f64().unwrap()).abs() < 1e-9);
    assert!(phi.to_degrees() <= 15.0);
    let d = 1e-4f64;
    let up = arg(cs(&a, &b, corner, peak * d.exp())) - phi;
    let down = phi - arg(cs(&a, &b, corner, peak * (-d).exp()));
    assert!(
        ((up + down) / (2.0 * d)).abs() < 1e-6 && up < down,
        "{up} {down}"
    );
    assert!((v["phase_peak_hz"].as_f64().unwrap() / peak - 1.0).abs() < 1e-6);
    let r = &v["residuals"];
    assert!(r["max_violation"].as_f64().unwrap() <= 1e-6);
    assert!(r["curvature"].as_f64().unwrap() < 0.0);
    assert!(r["min_damping"].as_f64().unwrap() >= 0.02);
    // The block: one tf factor, descending in s (rad/s).
    let f = &v["c_s"]["factors"][0];
    assert_eq!(f["kind"], "tf");
    let (num, den) = (nums(&f["num"]), nums(&f["den"]));
    for hz in [0.1, 1.0, 10.0, 95.0, 1e3, 1e5] {
        let w = TAU * hz;
        let rev = |c: &[f64]| c.iter().rev().copied().collect::<Vec<f64>>();
        let got = div(at_jy(&rev(&num), w), at_jy(&rev(&den), w));
        let want = cs(&a, &b, corner, hz);
        let e = ((got.0 - want.0).powi(2) + (got.1 - want.1).powi(2)).sqrt();
        assert!(e < 1e-12, "{hz} Hz: {got:?} vs {want:?}");
    }
}

#[test]
fn the_design_returned_carries_the_result_as_its_c_s() {
    let (code, v, err) = run(&[
        "design-cs",
        "--order",
        "2",
        "--corner-hz",
        "10",
        "--peak-hz",
        "95",
        "--k-inf",
        "0.3",
        "--preset",
        "set1-fosre",
    ]);
    assert_eq!(code, 0, "{err}");
    let note = v["design_note"].as_str().unwrap();
    assert!(note.contains("converted to its general loop"), "{note}");
    assert_eq!(v["design"]["loop"]["c_s"], v["c_s"]);
    let dir = std::env::temp_dir().join(format!("resetlab-design-cs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("design.json");
    std::fs::File::create(&path)
        .unwrap()
        .write_all(v["design"].to_string().as_bytes())
        .unwrap();
    let path = path.to_string_lossy().into_owned();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_resetlab"))
        .args([
            "frf",
            "--design",
            &path,
            "--of",
            "cs",
            "--freq-hz",
            "1,95,1000",
            "--format",
            "re-im",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (a, b) = (nums(&v["a"]), nums(&v["b"]));
    for line in String::from_utf8(out.stdout).unwrap().lines().skip(1) {
        let x: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        let want = cs(&a, &b, 10.0, x[0]);
        assert!(
            (x[1] - want.0).abs() < 1e-12 && (x[2] - want.1).abs() < 1e-12,
            "{line}"
        );
    }
    // A general design's C_s is replaced, and says so.
    let (code, w, _) = run(&[
        "design-cs",
        "--order",
        "2",
        "--corner-hz",
        "10",
        "--peak-hz",
        "95",
        "--k-inf",
        "0.3",
        "--design",
        &path,
    ]);
    assert_eq!(code, 0);
    assert!(w["design_note"].as_str().unwrap().contains("replaced"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn the_toolbox_example_is_reported_infeasible() {
    // p = 2, k_∞ = 0.3, ω_pk = 3.24 ω_r, φ_max = 15°.
    let (code, v, err) = run(&[
        "design-cs",
        "--order",
        "2",
        "--corner-hz",
        "10",
        "--peak-hz",
        "32.4",
        "--k-inf",
        "0.3",
        "--phase-cap-deg",
        "15",
        "--preset",
        "set1-fosre",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["feasible"], Value::Bool(false));
    assert!(
        v["note"].as_str().unwrap().contains("0.588"),
        "{}",
        v["note"]
    );
    assert!(v["c_s"].is_null() && v["design"].is_null());
    assert!(v["design_note"].as_str().unwrap().contains("no solution"));
    // The least-infeasible point misses k_∞ by what `residuals.k_inf` says.
    let (a, b) = (nums(&v["a"]), nums(&v["b"]));
    let miss = a[2] / b[2] / 0.3 - 1.0;
    assert!((miss - v["residuals"]["k_inf"].as_f64().unwrap()).abs() < 1e-12 && miss > 0.9);
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let base = ["design-cs", "--corner-hz", "10", "--peak-hz", "95"];
    for extra in [
        &["--order", "0", "--k-inf", "0.3"][..],
        &["--order", "5", "--k-inf", "0.3"],
        &["--order", "2", "--k-inf", "0"],
        &["--order", "2", "--k-inf", "-1"],
        &["--order", "2", "--k-inf", "nan"],
        &["--order", "2", "--k-inf", "0.3", "--phase-cap-deg", "nan"],
        &[
            "--order",
            "2",
            "--k-inf",
            "0.3",
            "--design",
            "/nonexistent/design.json",
        ],
        &[
            "--order",
            "2",
            "--k-inf",
            "0.3",
            "--preset",
            "no-such-preset",
        ],
        &["--order", "2"],
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let (code, v, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(v.is_null());
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
    for (flag, value) in [("--corner-hz", "0"), ("--peak-hz", "-3")] {
        let mut args = vec!["design-cs", "--order", "2", "--k-inf", "0.3"];
        args.extend(["--corner-hz", "10", "--peak-hz", "95"]);
        let i = args.iter().position(|a| *a == flag).unwrap();
        args[i + 1] = value;
        let (code, _, err) = run(&args);
        assert_eq!(code, 2);
        assert!(err.contains(flag), "{err}");
    }
}
