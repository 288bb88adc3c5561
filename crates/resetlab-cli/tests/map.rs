//! `resetlab map` through the binary: a cell is the single-design command's number for the same
//! parameters (`design`, `closed-loop`), the CSV holds the JSON's cells, and bad input exits 2
//! with one line.

use std::process::Command;

use serde_json::Value;

mod common;

use common::{nums, run};

const AXES: [&str; 4] = ["--x", "gamma:-0.4..0.6:3", "--y", "w_ra_hz:1..4:3:log"];

fn map(metric: &[&str]) -> Value {
    let mut args = vec!["map", "--preset", "set1-fosre"];
    args.extend(AXES);
    args.extend(metric);
    let (code, v, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    v
}

/// The axis values as the JSON prints them (shortest round trip): the flags parse them back to
/// the same bits.
fn at(v: &Value, i: usize, j: usize) -> (String, String) {
    (
        v["x"]["values"][i].to_string(),
        v["y"]["values"][j].to_string(),
    )
}

#[test]
fn a_cell_is_the_single_design_result() {
    let v = map(&["--metric", "phase_margin_deg"]);
    assert_eq!(v["metric"], "phase_margin_deg");
    assert_eq!(v["unit"], "deg");
    assert_eq!(nums(&v["x"]["values"]), [-0.4, 0.09999999999999998, 0.6]);
    assert_eq!(v["failed"].as_array().unwrap().len(), 0);
    for (i, j) in [(2, 1), (0, 2)] {
        let (x, y) = at(&v, i, j);
        let (code, d, err) = run(&[
            "design",
            "--preset",
            "set1-fosre",
            "--gamma",
            &x,
            "--w-ra-hz",
            &y,
        ]);
        assert_eq!(code, 0, "{err}");
        assert_eq!(
            v["values"][j][i].as_f64().unwrap().to_bits(),
            d["phase_margin_deg"].as_f64().unwrap().to_bits()
        );
    }
    let v = map(&["--metric", "pseudo_sensitivity", "--at-hz", "10"]);
    let (x, y) = at(&v, 1, 2);
    let (code, c, err) = run(&[
        "closed-loop",
        "--preset",
        "set1-fosre",
        "--gamma",
        &x,
        "--w-ra-hz",
        &y,
        "--freq-hz",
        "10",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        v["values"][2][1].as_f64().unwrap().to_bits(),
        c["pseudo_sensitivity"][0].as_f64().unwrap().to_bits()
    );
    assert_eq!(v["at_hz"], 10.0);
}

#[test]
fn csv_holds_the_cells_of_the_json() {
    let v = map(&["--metric", "crossover_hz"]);
    let mut args = vec!["map", "--preset", "set1-fosre"];
    args.extend(AXES);
    args.extend(["--metric", "crossover_hz", "--csv"]);
    let out = Command::new(env!("CARGO_BIN_EXE_resetlab"))
        .args(&args)
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "gamma,w_ra_hz,crossover_hz,reason");
    assert_eq!(lines.len(), 10);
    // Row by row along y: line 1 + j·3 + i.
    let f: Vec<&str> = lines[1 + 3 + 2].split(',').collect();
    assert_eq!(f[0].parse::<f64>().unwrap(), 0.6);
    assert_eq!(
        f[1].parse::<f64>().unwrap(),
        v["y"]["values"][1].as_f64().unwrap()
    );
    assert_eq!(
        f[2].parse::<f64>().unwrap(),
        v["values"][1][2].as_f64().unwrap()
    );
}

#[test]
fn a_failed_cell_is_null_with_its_reason() {
    let (code, v, err) = run(&[
        "map",
        "--preset",
        "set1-sosre",
        "--x",
        "gamma:0.5..1.5:3",
        "--y",
        "beta:0.5..1:2",
        "--metric",
        "phase_margin_deg",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(v["values"][0][2].is_null() && v["values"][0][0].is_number());
    let failed = v["failed"].as_array().unwrap();
    assert!(failed
        .iter()
        .any(|f| f["i"] == 2 && f["j"] == 0 && f["reason"].as_str().unwrap().contains('γ')));
}

#[test]
fn bad_input_exits_2_with_one_line() {
    for (args, says) in [
        (
            vec![
                "--x",
                "zeta_q:0..1:3",
                "--y",
                "gamma:0..1:2",
                "--metric",
                "phase_margin_deg",
            ],
            "unknown map parameter",
        ),
        (
            vec![
                "--x",
                "gamma:0..1",
                "--y",
                "beta:0..1:2",
                "--metric",
                "phase_margin_deg",
            ],
            "NAME:LO..HI:N",
        ),
        (
            vec![
                "--x",
                "w_ra_hz:0..1:3:log",
                "--y",
                "beta:0..1:2",
                "--metric",
                "phase_margin_deg",
            ],
            "lo > 0",
        ),
        (
            vec![
                "--x",
                "gamma:0..1:0",
                "--y",
                "beta:0..1:2",
                "--metric",
                "phase_margin_deg",
            ],
            "N must be",
        ),
        (
            vec![
                "--x",
                "gamma:NaN..1:3",
                "--y",
                "beta:0..1:2",
                "--metric",
                "phase_margin_deg",
            ],
            "finite",
        ),
        (
            vec![
                "--x",
                "gamma:0..1:3",
                "--y",
                "beta:0..1:2",
                "--metric",
                "pm",
            ],
            "--metric",
        ),
        (
            vec![
                "--x",
                "gamma:0..1:3",
                "--y",
                "beta:0..1:2",
                "--metric",
                "pseudo_sensitivity",
            ],
            "needs a frequency",
        ),
        (
            vec![
                "--x",
                "gamma:0..1:3",
                "--y",
                "gamma:0..1:2",
                "--metric",
                "phase_margin_deg",
            ],
            "different",
        ),
    ] {
        let mut a = vec!["map", "--preset", "set1-fosre"];
        a.extend(args);
        let (code, _, err) = run(&a);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert!(err.contains(says), "{a:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}
