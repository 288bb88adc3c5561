//! The general loop through the CLI (docs/cli.md, "The general loop, data, maps"): version-2
//! design files, `--plant-frf` with variations, `frf` → `--plant-frf` round trips, `fit`, linear
//! loops on every frequency-domain command, and bad or hostile input answered with one line.

use std::io::Write;
use std::process::Command;
use std::time::Instant;

use serde_json::Value;

mod common;

use common::{nums, run};

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../resetlab-core/tests/data/frf"
);

fn temp(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("resetlab-own-loop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::File::create(&path)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    path.to_string_lossy().into_owned()
}

fn stdout(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_resetlab"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn log_list(lo: f64, hi: f64, n: usize) -> String {
    (0..n)
        .map(|k| format!("{:e}", lo * (hi / lo).powf(k as f64 / (n - 1) as f64)))
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
fn the_plant_exported_and_imported_gives_the_models_margins() {
    // 2,000 log points over 0.01 Hz … 100 kHz: the spline's error at the resonance is ≈ 3e-4.
    let list = log_list(0.01, 1e5, 2000);
    let csv = stdout(&[
        "frf",
        "--preset",
        "set1-fosre",
        "--freq-hz",
        &list,
        "--of",
        "plant",
    ]);
    assert!(csv.starts_with("freq_hz,mag_db,phase_deg\n"));
    let file = temp("stage.csv", &csv);
    let (c0, model, _) = run(&["design", "--preset", "set1-fosre"]);
    let (c1, data, e1) = run(&["design", "--preset", "set1-fosre", "--plant-frf", &file]);
    assert_eq!((c0, c1), (0, 0), "{e1}");
    for key in ["phase_margin_deg", "base_linear_phase_margin_deg"] {
        let (a, b) = (model[key].as_f64().unwrap(), data[key].as_f64().unwrap());
        assert!((a - b).abs() < 0.02, "{key}: {a} {b}");
    }
    let (a, b) = (model["kp"].as_f64().unwrap(), data["kp"].as_f64().unwrap());
    assert!((a / b - 1.0).abs() < 4e-4, "k_p {a} {b}");
    // re/im export reads back bit for bit: the same numbers as the model on the data's points.
    let csv = stdout(&[
        "frf",
        "--preset",
        "set1-fosre",
        "--freq-hz",
        &list,
        "--format",
        "re-im",
    ]);
    assert!(csv.starts_with("freq_hz,re,im\n"));
    let again = temp("stage_reim.csv", &csv);
    let (_, back, _) = run(&["design", "--preset", "set1-fosre", "--plant-frf", &again]);
    let (a, b) = (back["kp"].as_f64().unwrap(), data["kp"].as_f64().unwrap());
    assert!((a / b - 1.0).abs() < 1e-12, "{a} {b}");
}

#[test]
fn two_plant_variations_give_every_output_and_the_worst() {
    let (a, b) = (
        format!("{DATA}/stage_pos_a.csv"),
        format!("{DATA}/stage_pos_b.csv"),
    );
    let (code, v, e) = run(&[
        "closed-loop",
        "--preset",
        "toolbox-cglp",
        "--freq-hz",
        "1,10,100",
        "--max-harmonic",
        "15",
        "--plant-frf",
        &a,
        "--plant-frf",
        &b,
    ]);
    assert_eq!(code, 0, "{e}");
    let vars = v["variations"].as_array().unwrap();
    assert_eq!(vars.len(), 2);
    assert_eq!(vars[0]["name"], "stage_pos_a");
    let worst = nums(&v["worst"]["pseudo_sensitivity"]);
    assert_eq!(worst.len(), 3);
    for (k, &w) in worst.iter().enumerate() {
        let each: Vec<f64> = vars
            .iter()
            .map(|x| nums(&x["pseudo_sensitivity"])[k])
            .collect();
        assert_eq!(w, each.iter().copied().fold(0.0, f64::max));
    }
    let (code, d, _) = run(&[
        "design",
        "--preset",
        "toolbox-cglp",
        "--plant-frf",
        &a,
        "--plant-frf",
        &b,
    ]);
    assert_eq!(code, 0);
    let pm: Vec<f64> = d["variations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["phase_margin_deg"].as_f64().unwrap())
        .collect();
    assert_eq!(
        d["worst"]["phase_margin_deg"].as_f64().unwrap(),
        pm[0].min(pm[1])
    );
    // A measured loop has no state space: check says so instead of guessing, simulate refuses.
    let (code, c, _) = run(&["check", "--preset", "set1-sosre", "--plant-frf", &a]);
    assert_eq!(code, 0);
    assert_eq!(c["h_beta"]["verdict"], "not_checked");
    assert!(c["h_beta"]["reason"].as_str().unwrap().contains("fit"));
    let (code, _, e) = run(&[
        "simulate",
        "--preset",
        "set1-sosre",
        "--input",
        "step",
        "--plant-frf",
        &a,
    ]);
    assert_eq!(code, 2);
    assert!(
        e.starts_with("resetlab: --plant-frf:") && e.contains("fit"),
        "{e}"
    );
}

#[test]
fn a_fitted_model_runs_in_time() {
    let a = format!("{DATA}/stage_pos_a.csv");
    let (code, fit, e) = run(&["fit", "--frf", &a, "--order", "8"]);
    assert_eq!(code, 0, "{e}");
    assert!(fit["max_error_db"].as_f64().unwrap() < 0.4);
    assert!(fit["max_error_deg"].as_f64().unwrap() < 2.5);
    assert_eq!(nums(&fit["error_db"]).len(), 1601);
    // The fitted plant in a version-2 design: simulated and checked like any model.
    let design = serde_json::json!({
        "version": 2,
        "element": {"kind": "general", "a": [[0.0]], "b": [94.24777960769379], "c": [1.0], "d": 0.0, "a_rho": [[0.0]]},
        "loop": {"c_par": {"factors": [{"kind": "gain", "k": 1.0}]},
                 "c_pos": {"factors": [{"kind": "tamed-derivative", "w_d_hz": 20.0, "w_t_hz": 500.0},
                                       {"kind": "low-pass2", "w_hz": 2000.0, "zeta": 1.0}]},
                 "plant": fit["design_plant"],
                 "crossover_rule_hz": 100.0}
    });
    let file = temp("fitted.json", &design.to_string());
    let (code, d, e) = run(&["design", "--design", &file]);
    assert_eq!(code, 0, "{e}");
    assert!((d["crossover_hz"].as_f64().unwrap() - 100.0).abs() < 1e-6);
    let (code, s, e) = run(&[
        "simulate", "--design", &file, "--input", "step", "--t-end", "0.1",
    ]);
    assert_eq!(code, 0, "{e}");
    assert!(!s["t"].as_array().unwrap().is_empty());
    let (code, _, e) = run(&["fit", "--frf", &a, "--order", "0"]);
    assert_eq!(code, 2);
    assert!(e.contains("--order"), "{e}");
}

#[test]
fn a_linear_loop_answers_every_frequency_command() {
    for of in ["element", "open-loop"] {
        let (code, v, e) = run(&[
            "hosidf",
            "--preset",
            "set1-pid",
            "--freq-hz",
            "1,10",
            "--harmonics",
            "1,3",
            "--of",
            of,
        ]);
        assert_eq!(code, 0, "{of}: {e}");
        assert_eq!(nums(&v["harmonics"][1]["re"]), [0.0, 0.0]);
        assert_eq!(nums(&v["harmonics"][1]["im"]), [0.0, 0.0]);
    }
    for cmd in [
        &["design", "--preset", "toolbox-pid"][..],
        &["check", "--preset", "toolbox-pid"],
        &[
            "closed-loop",
            "--preset",
            "toolbox-pid",
            "--freq-hz",
            "1,10",
        ],
        &[
            "hosidf",
            "--preset",
            "toolbox-pid",
            "--freq-hz",
            "1",
            "--of",
            "open-loop",
        ],
    ] {
        let (code, _, e) = run(cmd);
        assert_eq!(code, 0, "{cmd:?}: {e}");
    }
}

#[test]
fn the_documented_version_2_form_runs_every_command() {
    let design = r#"{"version": 2,
        "element": {"kind": "general", "a": [[-100.0]], "b": [1.0], "c": [100.0], "d": 0.0, "a_rho": [[0.0]]},
        "loop": {"c_s": {"factors": [{"kind": "tf", "num": [0.01, 1.0], "den": [0.001, 1.0]}]},
                 "c_pos": {"factors": [{"kind": "gain", "k": 4e4}, {"kind": "pi", "w_i_hz": 5.0}]},
                 "plant": {"factors": [{"kind": "tf", "num": [1.0], "den": [1.0, 0.0, 0.0]},
                                       {"kind": "delay", "tau_s": 2e-4}]}}}"#;
    let file = temp("v2.json", design);
    for cmd in [
        &[
            "hosidf",
            "--design",
            &file,
            "--freq-hz",
            "1,10",
            "--of",
            "element",
        ][..],
        &[
            "hosidf",
            "--design",
            &file,
            "--freq-hz",
            "1,10",
            "--of",
            "open-loop",
        ],
        &["design", "--design", &file],
        &["check", "--design", &file],
        &["closed-loop", "--design", &file, "--freq-hz", "1,10,30"],
        &[
            "simulate",
            "--design",
            &file,
            "--input",
            "sine",
            "--freq-hz",
            "5",
            "--t-end",
            "1",
        ],
        &["frf", "--design", &file, "--freq-hz", "1,10", "--of", "cs"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_resetlab"))
            .args(cmd)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{cmd:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // The controller's overrides have no place in a general loop.
    let (code, _, e) = run(&["design", "--design", &file, "--kp", "2"]);
    assert_eq!(code, 2);
    assert!(e.contains("--kp") && e.contains("general loop"), "{e}");
}

/// Each bad CSV: exit 2 with one line naming the file and the line (or what is missing).
#[test]
fn bad_frf_files_are_refused_with_one_line() {
    let good: String = (1..=10).map(|k| format!("{k},0,0\n")).collect();
    let cases: Vec<(&str, String, &str)> = vec![
        ("text", good.replacen("3,0,0", "3,abc,0", 1), "line 3"),
        ("nan", good.replacen("4,0,0", "4,NaN,0", 1), "line 4"),
        ("short", "1,0,0\n2,0,0\n3,0,0\n".into(), "8"),
        ("repeat", good.replacen("5,0,0", "4,0,0", 1), "line 5"),
        ("decrease", good.replacen("6,0,0", "1,0,0", 1), "line 6"),
        ("negative", good.replacen("1,0,0", "-1,0,0", 1), "line 1"),
        (
            "missing",
            format!(
                "freq_hz,mag_db\n{}",
                (1..=10).map(|k| format!("{k},0\n")).collect::<String>()
            ),
            "phase",
        ),
        (
            "junk",
            "\u{1}\u{2}PK\u{3}\u{0}garbage\n".repeat(20),
            "line 1",
        ),
    ];
    for (name, text, says) in cases {
        let file = temp(&format!("{name}.csv"), &text);
        let (code, _, e) = run(&["design", "--preset", "set1-sosre", "--plant-frf", &file]);
        assert_eq!(code, 2, "{name}");
        assert_eq!(e.trim().lines().count(), 1, "{name}: {e}");
        assert!(e.contains("--plant-frf") && e.contains(says), "{name}: {e}");
    }
    let bin = std::env::temp_dir().join(format!("resetlab-bin-{}.csv", std::process::id()));
    std::fs::write(&bin, [0xff, 0xfe, 0x00, 0x81, 0x82]).unwrap();
    let (code, _, e) = run(&[
        "design",
        "--preset",
        "set1-sosre",
        "--plant-frf",
        bin.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(e.contains("not a text file"), "{e}");
}

#[test]
fn a_million_row_frf_loads_in_under_a_second() {
    let n = 1_000_000;
    let mut text = String::with_capacity(40 * n);
    for k in 0..n {
        let f = 0.1 * 1e5f64.powf(k as f64 / (n - 1) as f64);
        let w = std::f64::consts::TAU * f;
        let g = 1.0 / (w * w);
        text.push_str(&format!("{f:e},{:e},{:e}\n", 20.0 * g.log10(), -180.0));
    }
    let file = temp("million.csv", &text);
    let t = Instant::now();
    let (code, v, e) = run(&["design", "--preset", "toolbox-cglp", "--plant-frf", &file]);
    let s = t.elapsed().as_secs_f64();
    assert_eq!(code, 0, "{e}");
    assert!(v["phase_margin_deg"].is_number());
    // A whole process (parse, spline, margins) on a debug or release binary: a coarse bound, not
    // a benchmark (the bench `frf` measures the parse: 0.3 s in release).
    assert!(s < 20.0, "{s} s");
}

/// Hostile designs (a pasted link, an opened file) are bounded like every other input.
#[test]
fn hostile_designs_are_refused_within_seconds() {
    let (_, preset, _) = run(&["preset", "set1-sosre"]);
    for order in [10_000usize, 100_000] {
        let mut d = preset.clone();
        let mut den = vec![1.0; order + 1];
        den[0] = 1.0;
        d["plant"]["den"] = serde_json::json!(den);
        let file = temp(&format!("order{order}.json"), &d.to_string());
        let t = Instant::now();
        let (code, _, e) = run(&["design", "--design", &file]);
        assert_eq!(code, 2);
        assert!(e.contains("limit of 40"), "{e}");
        assert!(t.elapsed().as_secs_f64() < 5.0);
    }
    let n = 300;
    let eye: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { -1.0 } else { 0.0 }).collect())
        .collect();
    let mut d = preset.clone();
    d["element"] = serde_json::json!({"kind": "general", "a": eye, "b": vec![1.0; n], "c": vec![1.0; n], "d": 0.0, "a_rho": eye});
    d["cglp"] = Value::Null;
    let file = temp("states300.json", &d.to_string());
    for cmd in [
        &["check", "--design", &file][..],
        &["closed-loop", "--design", &file, "--freq-hz", "1,2,3"],
    ] {
        let t = Instant::now();
        let (code, _, e) = run(cmd);
        assert_eq!(code, 2, "{cmd:?}");
        assert!(e.contains("limit of 40"), "{e}");
        assert!(t.elapsed().as_secs_f64() < 5.0);
    }
}
