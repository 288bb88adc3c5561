//! The CLI contract (docs/cli.md): JSON on stdout, exit 2 and a one-line message on bad input.
//! Here: presets, design files and overrides, crone and check, tune, figures, and bad input and
//! failed writes; `hosidf` and `simulate`/`table` have their own files.

use serde_json::Value;

mod common;

use common::{nums, run};
use std::process::Command;

#[test]
fn presets_lists_every_contract_name() {
    let (code, v, _) = run(&["presets"]);
    assert_eq!(code, 0);
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    for n in [
        "clegg",
        "gci",
        "fore",
        "sore",
        "sosre",
        "fosre",
        "fig-fosre",
        "fig-sosre",
        "set1-pid",
        "set1-sosre",
        "set1-fosre",
        "set2-pid",
        "set2-sosre",
        "set2-fosre",
    ] {
        assert!(names.contains(&n), "missing preset {n}");
        let (code, d, _) = run(&["preset", n]);
        assert_eq!(code, 0);
        assert!(d["controller"]["w_c_hz"].as_f64().is_some());
    }
}

#[test]
fn design_file_round_trip_and_overrides() {
    let (_, d, _) = run(&["preset", "set1-fosre"]);
    let path = std::env::temp_dir().join(format!("resetlab-cli-test-{}.json", std::process::id()));
    std::fs::write(&path, d.to_string()).unwrap();
    let p = path.to_str().unwrap();
    let (c1, a, _) = run(&["design", "--design", p]);
    let (c2, b, _) = run(&["design", "--preset", "set1-fosre"]);
    assert_eq!((c1, c2), (0, 0));
    assert_eq!(a, b);
    // SOSRE: ω_lb = ω_rα exactly; overriding ω_rα moves it.
    let (code, v, _) = run(&[
        "psi",
        "--preset",
        "set1-sosre",
        "--freq-hz",
        "1",
        "--w-ra-hz",
        "3.5",
    ]);
    assert_eq!(code, 0);
    let r = nums(&v["w_lb_hz"]);
    assert_eq!(r.len(), 1);
    assert!((r[0] - 3.5).abs() < 1e-10);
    std::fs::remove_file(path).ok();
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let cases: &[&[&str]] = &[
        &["hosidf", "--preset", "clegg", "--freq-hz", "1,abc"],
        &["hosidf", "--preset", "clegg", "--freq-hz", "-1"],
        &["hosidf", "--preset", "clegg", "--freq-hz", "0"],
        &["hosidf", "--preset", "clegg", "--freq-hz", ","],
        &["hosidf", "--preset", "clegg", "--freq-hz", "nan"],
        &[
            "hosidf",
            "--preset",
            "clegg",
            "--freq-hz",
            "1",
            "--harmonics",
            "0",
        ],
        &["hosidf", "--preset", "nope", "--freq-hz", "1"],
        &[
            "psi",
            "--preset",
            "set1-fosre",
            "--freq-hz",
            "1",
            "--lambda",
            "0.3",
        ],
        &[
            "psi",
            "--preset",
            "set1-fosre",
            "--freq-hz",
            "1",
            "--lambda",
            "-1",
        ],
        &[
            "psi",
            "--preset",
            "set1-fosre",
            "--freq-hz",
            "1",
            "--w-l-hz",
            "-2",
        ],
        &["design", "--preset", "set1-fosre", "--gamma", "1.5"],
        &["design", "--preset", "set1-sosre", "--lambda", "-0.2"],
        &[
            "crone",
            "--lambda",
            "-0.4",
            "--w-l-hz",
            "1",
            "--crone-n",
            "0",
        ],
        &["crone", "--lambda", "-0.4", "--w-l-hz", "0"],
        &["design", "--design", "/nonexistent/file.json"],
        &["check"],
    ];
    for args in cases {
        let (code, _, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn crone_corners_and_check_keys() {
    let (code, v, _) = run(&["crone", "--lambda", "-0.4", "--w-l-hz", "2.5"]);
    assert_eq!(code, 0);
    let (z, p) = (nums(&v["zeros_hz"]), nums(&v["poles_hz"]));
    assert_eq!((z.len(), p.len()), (5, 5));
    let expect_z1 = 2.5 * 1e4f64.powf((1.0 + 0.4) / 10.0);
    assert!((z[0] / expect_z1 - 1.0).abs() < 1e-12);
    let (code, c, _) = run(&["check", "--preset", "set1-fosre"]);
    assert_eq!(code, 0);
    assert!(c["lemma1"]["holds"].is_boolean());
    assert!(c["h_beta"]["holds"].is_boolean());
    assert_eq!(c["base_linear_stable"], Value::Bool(true));
    // H_β is three-valued: two resetting states (SORE) are not checked, and say why; `holds`
    // is true only for the verdict "holds".
    let (_, sore, _) = run(&["check", "--preset", "sore"]);
    assert_eq!(sore["h_beta"]["verdict"], "not_checked");
    assert_eq!(sore["h_beta"]["holds"], Value::Bool(false));
    assert!(sore["h_beta"]["reason"]
        .as_str()
        .unwrap()
        .contains("resetting state"));
    let (_, pid, _) = run(&["check", "--preset", "set1-pid"]);
    assert_eq!(pid["h_beta"]["verdict"], "holds");
    assert_eq!(pid["h_beta"]["holds"], Value::Bool(true));
    for v in [&c, &sore, &pid] {
        let verdict = v["h_beta"]["verdict"].as_str().unwrap();
        assert!(["holds", "fails", "not_checked"].contains(&verdict));
        assert_eq!(v["h_beta"]["holds"], Value::Bool(verdict == "holds"));
    }
}

#[test]
fn figures_writes_svg_and_csv_for_every_paper_figure() {
    let dir = std::env::temp_dir().join(format!("resetlab-figs-{}", std::process::id()));
    let (code, v, err) = run(&["figures", "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let figs = v["figures"].as_array().unwrap();
    for stem in [
        "fig_lambda",
        "fig_w_l",
        "fig_FOSRE_HOSIDF_bpp",
        "fig_open_loop_set1",
        "fig_open_loop_norm_set2",
        "fig_FOSRE_time_compare",
        "fig_simulation_error_set1_4hz",
        "fig_c_4_hz",
        "fig_step",
    ] {
        assert!(
            figs.iter()
                .any(|f| f.as_str() == Some(&format!("{stem}.svg"))),
            "{stem}"
        );
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<polyline"), "{stem} has no curve");
        let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).unwrap();
        assert!(csv.lines().count() > 100, "{stem} csv");
        assert!(
            !csv.contains("NaN") && !csv.contains("inf"),
            "{stem} csv has non-finite values"
        );
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn tune_returns_a_design_that_round_trips() {
    let (code, v, err) = run(&[
        "tune",
        "--w-lb-hz",
        "2",
        "--w-c-hz",
        "150",
        "--pm-deg",
        "45",
    ]);
    assert_eq!(code, 0, "{err}");
    let r = &v["report"];
    assert!(r["psi_at_w_lb_rad"].as_f64().unwrap().abs() <= 1e-9);
    assert!(r["psi_c_deg"].as_f64().unwrap() < -85.0);
    assert!((r["phase_margin_deg"].as_f64().unwrap() - 45.0).abs() < 0.5);
    let path = std::env::temp_dir().join(format!("resetlab-tuned-{}.json", std::process::id()));
    std::fs::write(&path, v["design"].to_string()).unwrap();
    let (code, d, _) = run(&["design", "--design", path.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(
        (d["phase_margin_deg"].as_f64().unwrap() - r["phase_margin_deg"].as_f64().unwrap()).abs()
            < 1e-9
    );
    std::fs::remove_file(path).ok();
    let (code, _, err) = run(&["tune", "--w-lb-hz", "2", "--pm-deg", "80"]);
    assert_eq!(code, 2);
    assert!(err.contains("unreachable"), "{err}");
}

#[test]
fn flags_are_named_in_the_core_messages() {
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "hosidf",
                "--preset",
                "clegg",
                "--freq-hz",
                "1",
                "--harmonics",
                "1000",
            ],
            "--harmonics",
        ),
        (
            &["hosidf", "--preset", "clegg", "--freq-hz", "1e-80"],
            "--freq-hz",
        ),
        (
            &["hosidf", "--preset", "nope", "--freq-hz", "1"],
            "--preset",
        ),
        (
            &[
                "simulate",
                "--preset",
                "set1-pid",
                "--input",
                "sine",
                "--freq-hz",
                "1",
                "--samples",
                "1",
            ],
            "--samples",
        ),
        (
            &[
                "simulate",
                "--preset",
                "set1-pid",
                "--input",
                "sine",
                "--freq-hz",
                "1",
                "--t-end",
                "1e9",
            ],
            "--t-end",
        ),
        (
            &[
                "simulate",
                "--preset",
                "fore",
                "--open-loop",
                "--input",
                "step",
                "--t-end",
                "5e132",
            ],
            "--t-end",
        ),
        (
            &[
                "simulate",
                "--preset",
                "set1-pid",
                "--input",
                "sine",
                "--freq-hz",
                "1",
                "--amplitude",
                "inf",
            ],
            "--amplitude",
        ),
        (
            &[
                "simulate",
                "--preset",
                "set1-pid",
                "--input",
                "sine",
                "--freq-hz",
                "0",
            ],
            "--freq-hz",
        ),
        (
            &[
                "simulate",
                "--preset",
                "set1-pid",
                "--input",
                "step",
                "--reset-law",
                "sampled:0",
            ],
            "--reset-law",
        ),
        (&["figures", "--out", "/dev/null/figures"], "--out"),
    ];
    for (args, flag) in cases {
        let (code, _, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?} should name {flag}: {err}");
    }
}

#[test]
fn a_failed_write_is_an_internal_failure() {
    // Output larger than a pipe's buffer, with the reading end closed: writing fails (EPIPE).
    let freqs: Vec<String> = (1..=3000).map(|k| format!("{}", k as f64 * 0.01)).collect();
    let mut child = Command::new(env!("CARGO_BIN_EXE_resetlab"))
        .args(["hosidf", "--preset", "clegg", "--freq-hz", &freqs.join(",")])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run resetlab");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("writing the output"), "{err}");
}
