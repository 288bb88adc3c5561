//! θ_N and Ψ through the CLI (docs/cli.md: `check`'s `theta_n`, `closed-loop`'s `theta_n_deg` and
//! `--psi-sigma2-max`): three-valued verdicts, null numbers where the test does not apply, a
//! measured plant sampled on its data only, and a bad target refused naming its flag.

use serde_json::Value;

mod common;

use common::{nums, run};

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../resetlab-core/tests/data/frf"
);

#[test]
fn check_reports_theta_n_three_valued() {
    for (preset, verdict) in [
        ("toolbox-cglp", "holds"),
        ("toolbox-aggressive", "holds"),
        ("toolbox-aggressive-cs", "holds"),
        ("pci-stage", "not_proven"),
        ("set1-sosre", "not_applicable"),
        ("toolbox-pid", "not_applicable"),
    ] {
        let (code, v, e) = run(&["check", "--preset", preset]);
        assert_eq!(code, 0, "{preset}: {e}");
        let t = &v["theta_n"];
        assert_eq!(t["verdict"], verdict, "{preset}: {t}");
        assert!(!t["reason"].as_str().unwrap().is_empty());
        let keys = [
            "min_deg",
            "max_deg",
            "spread_deg",
            "arc_deg",
            "freq_hz_of_worst",
        ];
        if verdict == "not_applicable" {
            for k in keys.iter().chain(&["toolbox_test", "band_hz"]) {
                assert!(t[k].is_null(), "{preset}: {k}");
            }
            continue;
        }
        let x: Vec<f64> = keys.iter().map(|k| t[k].as_f64().unwrap()).collect();
        assert!((-90.0..270.0).contains(&x[0]) && (-90.0..270.0).contains(&x[1]));
        assert!((x[2] - (x[1] - x[0])).abs() < 1e-9);
        // The branch-free arc decides; it is never longer than the toolbox's spread.
        assert!(x[3] <= x[2] + 1e-9);
        assert_eq!(verdict == "holds", x[3] < 180.0, "{preset}");
        assert!(t["toolbox_test"].is_boolean());
        assert_eq!(nums(&t["band_hz"]), [1e-6, 1e9]);
        assert_eq!(t["limits"], serde_json::json!([true, true]));
    }
}

#[test]
fn a_measured_plant_is_sampled_on_its_data_only() {
    let a = format!("{DATA}/stage_pos_a.csv");
    let (code, v, e) = run(&["check", "--preset", "pci-stage", "--plant-frf", &a]);
    assert_eq!(code, 0, "{e}");
    let t = &v["theta_n"];
    assert_ne!(t["verdict"], "not_applicable", "{t}");
    assert_eq!(t["limits"], serde_json::json!([false, false]));
    let band = nums(&t["band_hz"]);
    assert!(band[0] > 1e-6 && band[1] < 1e9, "{band:?}");
    assert!(t["reason"].as_str().unwrap().contains("data's band"), "{t}");
}

#[test]
fn closed_loop_gives_theta_per_frequency_and_psi_on_request() {
    let args = [
        "closed-loop",
        "--preset",
        "toolbox-aggressive",
        "--freq-hz",
        "1,27.5,100",
    ];
    let (code, v, e) = run(&args);
    assert_eq!(code, 0, "{e}");
    let theta = nums(&v["theta_n_deg"]);
    assert_eq!(theta.len(), 3);
    // Within the band `check` reports.
    let (_, c, _) = run(&["check", "--preset", "toolbox-aggressive"]);
    let (lo, hi) = (
        c["theta_n"]["min_deg"].as_f64().unwrap(),
        c["theta_n"]["max_deg"].as_f64().unwrap(),
    );
    assert!(theta.iter().all(|t| (lo..=hi).contains(t)), "{theta:?}");
    assert!(v.get("psi").is_none());
    let mut with = args.to_vec();
    with.extend(["--psi-sigma2-max", "0.15"]);
    let (code, v, e) = run(&with);
    assert_eq!(code, 0, "{e}");
    let psi = nums(&v["psi"]);
    assert!(psi.iter().all(|p| p.is_finite() && *p > 0.0), "{psi:?}");
    // A linear loop has no harmonics: Ψ is ∞ (null), θ_N does not apply (null).
    let (_, pid, _) = run(&[
        "closed-loop",
        "--preset",
        "toolbox-pid",
        "--freq-hz",
        "1,10",
        "--psi-sigma2-max",
        "0.15",
    ]);
    assert_eq!(pid["psi"], serde_json::json!([null, null]));
    assert_eq!(pid["theta_n_deg"], serde_json::json!([null, null]));
    for bad in ["0", "-1", "nan", "abc"] {
        let mut argv = args.to_vec();
        argv.extend(["--psi-sigma2-max", bad]);
        let (code, out, e) = run(&argv);
        assert_eq!(code, 2, "{bad}");
        assert_eq!(out, Value::Null);
        assert!(
            e.contains("--psi-sigma2-max") && e.trim().lines().count() == 1,
            "{e}"
        );
    }
}
