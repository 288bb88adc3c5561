//! `resetlab hosidf` (docs/cli.md): the Clegg integrator's closed form, the element's HOSIDF
//! without the rest of the design, and a long sweep equal to its halves.

use std::f64::consts::PI;

mod common;

use common::{nums, run};

#[test]
fn clegg_hosidf_through_the_cli() {
    let (code, v, _) = run(&[
        "hosidf",
        "--preset",
        "clegg",
        "--freq-hz",
        "0.5,2",
        "--harmonics",
        "1,3,5",
    ]);
    assert_eq!(code, 0);
    let f = nums(&v["freq_hz"]);
    for h in v["harmonics"].as_array().unwrap() {
        let n = h["n"].as_u64().unwrap() as f64;
        let (re, im) = (nums(&h["re"]), nums(&h["im"]));
        for k in 0..f.len() {
            let w = 2.0 * PI * f[k];
            if n == 1.0 {
                assert!((re[k] - 4.0 / (PI * w)).abs() < 1e-12 && (im[k] + 1.0 / w).abs() < 1e-12);
            } else {
                assert!((re[k] - 4.0 / (n * PI * w)).abs() < 1e-12 && im[k].abs() < 1e-12);
            }
        }
    }
}

#[test]
fn element_hosidf_needs_only_the_element() {
    // A controller the core refuses does not stop the element's own HOSIDF (nothing else is
    // built), but it does stop the open loop's.
    let (_, mut d, _) = run(&["preset", "fig-fosre"]);
    d["controller"]["w_c_hz"] = serde_json::json!(-1.0);
    let path = std::env::temp_dir().join(format!("resetlab-broken-{}.json", std::process::id()));
    std::fs::write(&path, d.to_string()).unwrap();
    let p = path.to_str().unwrap();
    let (code, el, err) = run(&["hosidf", "--design", p, "--freq-hz", "1,10"]);
    assert_eq!(code, 0, "{err}");
    let (_, good, _) = run(&["hosidf", "--preset", "fig-fosre", "--freq-hz", "1,10"]);
    assert_eq!(el, good);
    let (code, _, err) = run(&[
        "hosidf",
        "--design",
        p,
        "--freq-hz",
        "1,10",
        "--of",
        "open-loop",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("ω_c"), "{err}");
    std::fs::remove_file(path).ok();
}

#[test]
fn a_long_sweep_equals_its_halves() {
    // Very long lists are swept on two threads; the result must be the one-pass result, bit for
    // bit: two other pieces of the list (each short enough for one thread) joined.
    let f: Vec<String> = (0..5000)
        .map(|k| format!("{:.6e}", 0.05 * 10f64.powf(k as f64 / 1000.0)))
        .collect();
    let sweep = |list: &[String]| {
        let (code, v, err) = run(&[
            "hosidf",
            "--preset",
            "set1-fosre",
            "--freq-hz",
            &list.join(","),
            "--harmonics",
            "1,3,5",
        ]);
        assert_eq!(code, 0, "{err}");
        v
    };
    let whole = sweep(&f);
    let (a, b) = (sweep(&f[..1500]), sweep(&f[1500..]));
    for (k, h) in whole["harmonics"].as_array().unwrap().iter().enumerate() {
        for part in ["re", "im"] {
            let mut joined = nums(&a["harmonics"][k][part]);
            joined.extend(nums(&b["harmonics"][k][part]));
            assert_eq!(nums(&h[part]), joined, "harmonic {k} {part}");
        }
    }
}
