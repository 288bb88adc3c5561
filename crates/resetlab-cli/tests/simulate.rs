//! `resetlab simulate` and `resetlab table` (docs/cli.md): the JSON keys, the steady state (null
//! for a step), the two-reset choice, the paper table's rows, and bad input with exit 2.

use serde_json::Value;

mod common;

use common::{nums, run};

#[test]
fn simulate_and_table_follow_the_contract() {
    let (code, v, _) = run(&[
        "simulate",
        "--preset",
        "set1-sosre",
        "--input",
        "sine",
        "--freq-hz",
        "2",
        "--t-end",
        "2",
        "--samples",
        "200",
    ]);
    assert_eq!(code, 0);
    for key in ["t", "r", "e", "u", "y", "resets_s"] {
        assert!(v[key].is_array(), "{key}");
    }
    assert_eq!(v["steady_state"]["resets_per_period"].as_f64(), Some(2.0));
    assert_eq!(v["steady_state"]["periodic"], Value::Bool(true));
    let (code, v, _) = run(&[
        "simulate",
        "--preset",
        "set1-pid",
        "--input",
        "step",
        "--samples",
        "500",
    ]);
    assert_eq!(code, 0);
    assert!(v["step"]["overshoot_percent"].as_f64().unwrap() > 0.0);
    let (code, v, _) = run(&[
        "simulate",
        "--preset",
        "fosre",
        "--input",
        "sine",
        "--freq-hz",
        "1",
        "--open-loop",
        "--samples",
        "100",
    ]);
    assert_eq!(code, 0);
    // Open loop: e is the reference itself.
    assert_eq!(nums(&v["e"]), nums(&v["r"]));
    for bad in [
        &["simulate", "--preset", "set1-pid", "--input", "sine"][..],
        &[
            "simulate",
            "--preset",
            "set1-pid",
            "--input",
            "sine",
            "--freq-hz",
            "1",
            "--t-end",
            "-1",
        ],
        &[
            "simulate",
            "--preset",
            "set1-fosre",
            "--input",
            "sine",
            "--freq-hz",
            "1",
            "--reset-law",
            "dwell:-2",
        ],
        &["table", "--set", "3"],
    ] {
        let (code, _, err) = run(bad);
        assert_eq!(code, 2, "{bad:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{bad:?}: {err}");
    }
    let (code, v, _) = run(&["table", "--set", "1"]);
    assert_eq!(code, 0);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 12);
    for r in rows {
        for key in [
            "controller",
            "freq_hz",
            "rms",
            "iae",
            "resets_per_period",
            "paper_rms",
            "paper_iae",
        ] {
            assert!(!r[key].is_null(), "{key}");
        }
        // Under the default two-reset law every reset row carries the orbit's report.
        if r["controller"] != "PID" {
            assert_eq!(r["two_reset"]["valid"], r["valid"], "{r}");
            assert!(r["two_reset"]["roots"].as_u64().unwrap() >= 1, "{r}");
        }
    }
}

#[test]
fn simulate_reports_steady_state_null_and_the_two_reset_choice() {
    let (code, v, _) = run(&[
        "simulate",
        "--preset",
        "set1-pid",
        "--input",
        "step",
        "--samples",
        "100",
    ]);
    assert_eq!(code, 0);
    assert!(v["steady_state"].is_null());
    assert!(v.get("two_reset").is_none());
    let (code, v, err) = run(&[
        "simulate",
        "--preset",
        "set1-sosre",
        "--input",
        "sine",
        "--freq-hz",
        "2",
        "--reset-law",
        "two-reset",
        "--samples",
        "200",
    ]);
    assert_eq!(code, 0, "{err}");
    let tr = &v["two_reset"];
    let roots = tr["roots"].as_u64().unwrap();
    assert!(roots >= 1);
    assert_eq!(tr["roots_s"].as_array().unwrap().len() as u64, roots);
    // The chosen t₁ is one of the roots, and validity agrees with the older key.
    let t1 = tr["chosen_t1_s"].as_f64().unwrap();
    assert!(nums(&tr["roots_s"]).iter().any(|r| (r - t1).abs() < 1e-12));
    assert_eq!(tr["valid"], v["two_reset_valid"]);
    // Two resets per period, the first at t₁ (mod the half period).
    let resets = nums(&v["resets_s"]);
    let half = 0.25;
    assert!(resets
        .iter()
        .any(|r| ((r - t1) / half - ((r - t1) / half).round()).abs() < 1e-9));
}
