//! `resetlab closed-loop` (docs/cli.md): the prediction and, with `--simulate`, the exact steady state,
//! checked against truths from outside the command: the PID loop's sensitivity written out from
//! its blocks, the SOSRE's ω_lb where the resets do nothing, the order of the prediction's error,
//! and the paper's printed RMS.

use std::f64::consts::PI;

use serde_json::Value;

mod common;

use common::{nums, run};

#[derive(Clone, Copy, Debug)]
struct C(f64, f64);

impl C {
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
}

/// Harmonic `n` at index `k` of a `[{"n", "re", "im"}]` list (None where the entry is null).
fn harmonic(list: &Value, n: u64, k: usize) -> Option<C> {
    let h = list
        .as_array()
        .unwrap()
        .iter()
        .find(|h| h["n"].as_u64() == Some(n))?;
    Some(C(h["re"][k].as_f64()?, h["im"][k].as_f64()?))
}

/// Complex arithmetic for the PID loop's sensitivity, written out block by block.
fn pid_sensitivity(design: &Value, kp: f64, f_hz: f64) -> (f64, f64) {
    use std::ops::{Add, Div, Mul};
    #[derive(Clone, Copy)]
    struct Z(f64, f64);
    impl Add for Z {
        type Output = Z;
        fn add(self, o: Z) -> Z {
            Z(self.0 + o.0, self.1 + o.1)
        }
    }
    impl Mul for Z {
        type Output = Z;
        fn mul(self, o: Z) -> Z {
            Z(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
        }
    }
    impl Div for Z {
        type Output = Z;
        fn div(self, o: Z) -> Z {
            let d = o.0 * o.0 + o.1 * o.1;
            Z(
                (self.0 * o.0 + self.1 * o.1) / d,
                (self.1 * o.0 - self.0 * o.1) / d,
            )
        }
    }
    let r = |x: f64| Z(x, 0.0);
    let c = &design["controller"];
    let hz = |k: &str| 2.0 * PI * c[k].as_f64().unwrap();
    let (wi, wd, wt, wf) = (hz("w_i_hz"), hz("w_d_hz"), hz("w_t_hz"), hz("w_f_hz"));
    let s = Z(0.0, 2.0 * PI * f_hz);
    let poly = |coef: &[f64]| coef.iter().fold(r(0.0), |acc, &a| acc * s + r(a));
    let plant = poly(&nums(&design["plant"]["num"])) / poly(&nums(&design["plant"]["den"]));
    let pid = r(kp) * (r(1.0) + r(wi) / s) * (s / r(wd) + r(1.0)) / (s / r(wt) + r(1.0));
    let lpf = r(1.0) / ((s / r(wf)) * (s / r(wf)) + r(2.0) * s / r(wf) + r(1.0));
    let l = pid * lpf * plant;
    let sens = r(1.0) / (r(1.0) + l);
    (sens.0, sens.1)
}

#[test]
fn pid_loop_prediction_and_simulation_are_the_linear_sensitivity() {
    let (_, design, _) = run(&["preset", "set1-pid"]);
    let (_, d, _) = run(&["design", "--preset", "set1-pid"]);
    let kp = d["kp"].as_f64().unwrap();
    let f = [0.5, 4.0, 40.0, 150.0, 600.0];
    let list = f.map(|x| x.to_string()).join(",");
    let (code, v, err) = run(&[
        "closed-loop",
        "--preset",
        "set1-pid",
        "--freq-hz",
        &list,
        "--simulate",
        "two-reset",
    ]);
    assert_eq!(code, 0, "{err}");
    let pseudo = nums(&v["pseudo_sensitivity"]);
    let sim = &v["simulated"];
    // No reset element: every law is the linear loop, simulated and reported as `exact`.
    assert_eq!(sim["reset_law"], "exact");
    let (rms, max_abs) = (nums(&sim["rms"]), nums(&sim["max_abs"]));
    for (k, &fk) in f.iter().enumerate() {
        let (re, im) = pid_sensitivity(&design, kp, fk);
        let s = re.hypot(im);
        assert!(
            (pseudo[k] - s).abs() < 1e-9 * s,
            "{fk} Hz: {} vs {s}",
            pseudo[k]
        );
        assert!((rms[k] - s / 2f64.sqrt()).abs() < 1e-9 * s, "{fk} Hz rms");
        assert!((max_abs[k] - s).abs() < 1e-9 * s, "{fk} Hz max");
        let e1 = harmonic(&sim["harmonics"], 1, k).unwrap();
        assert!(e1.sub(C(re, im)).abs() < 1e-9 * s, "{fk} Hz E_1");
        assert!(harmonic(&sim["harmonics"], 3, k).unwrap().abs() < 1e-9 * s);
        assert!(harmonic(&v["hosisf"], 3, k).unwrap().abs() < 1e-12 * s);
        assert_eq!(v["predicted_crossings_per_period"][k], 2);
        assert_eq!(sim["resets_per_period"][k], 0.0);
        assert!(sim["stopped"][k].is_null());
    }
}

/// set1-sosre at its ω_lb = 2 Hz under the literal law settles to exactly two resets per period
/// and the resets do nothing (the resetting state is zero at them): the prediction is exact there,
/// so predicted and simulated harmonics agree to the simulation's accuracy (measured 1.4e-10 |S₁|;
/// asserted 1e-9). With weakened resets (γ 0.95) at 300 Hz, also two resets per period, they differ
/// by the prediction's second-order error, C ρ²|S₁| with C < 10 (ρ = max |S_n|/|S₁|, n ≥ 3;
/// measured C ≈ 8.7): see the core's test of that order.
#[test]
fn two_reset_steady_states_match_the_prediction() {
    for (gamma, f, c_max) in [("0.2", "2", 0.0), ("0.95", "300", 10.0)] {
        let (code, v, err) = run(&[
            "closed-loop",
            "--preset",
            "set1-sosre",
            "--gamma",
            gamma,
            "--freq-hz",
            f,
            "--simulate",
            "exact",
        ]);
        assert_eq!(code, 0, "{err}");
        let sim = &v["simulated"];
        assert_eq!(sim["resets_per_period"][0], 2.0, "γ {gamma}");
        assert_eq!(sim["periodic"][0], true);
        assert!(sim["stopped"][0].is_null());
        assert_eq!(v["predicted_crossings_per_period"][0], 2);
        let s1 = nums(&v["df_sensitivity_abs"])[0];
        let rho = (3..=15)
            .step_by(2)
            .map(|n| harmonic(&v["hosisf"], n, 0).unwrap().abs())
            .fold(0.0, f64::max)
            / s1;
        let tol = (c_max * rho * rho).max(1e-9) * s1;
        for n in (1..=15).step_by(2) {
            let d = harmonic(&sim["harmonics"], n, 0)
                .unwrap()
                .sub(harmonic(&v["hosisf"], n, 0).unwrap())
                .abs();
            assert!(d <= tol, "γ {gamma}, {f} Hz, n = {n}: {d:e} > {tol:e}");
        }
        // Even harmonics: zero in the prediction, and in the half-wave antisymmetric orbit.
        for n in (2..=14).step_by(2) {
            assert!(harmonic(&sim["harmonics"], n, 0).unwrap().abs() < 1e-9 * s1);
        }
        let (pr, sr) = (nums(&v["predicted_rms"])[0], nums(&sim["rms"])[0]);
        assert!((pr - sr).abs() <= tol, "rms {pr} vs {sr}");
    }
}

/// set1-fosre at 0.5 Hz: the literal law chatters (no numbers, the reason given), the two-reset
/// orbit gives the paper's printed RMS 9.36e-6 (tab:rms_iae_2) within 1 %, and so does the
/// prediction (docs/conventions.md).
#[test]
fn chattering_has_no_numbers_and_the_two_reset_orbit_is_the_papers() {
    let args = |law: &'static str| {
        [
            "closed-loop",
            "--preset",
            "set1-fosre",
            "--freq-hz",
            "0.5,100",
            "--max-harmonic",
            "15",
            "--simulate",
            law,
        ]
    };
    let (code, v, err) = run(&args("exact"));
    assert_eq!(code, 0, "{err}");
    let sim = &v["simulated"];
    let why = sim["stopped"][0].as_str().unwrap();
    assert!(why.contains("chattering"), "{why}");
    assert!(err.contains("1 of 2 simulated frequencies"), "{err}");
    for key in ["rms", "max_abs", "resets_per_period", "periodic"] {
        assert!(sim[key][0].is_null(), "{key}");
    }
    assert!(sim["harmonics"][0]["re"][0].is_null());
    assert!(sim["rms"][1].as_f64().unwrap() > 0.0 && sim["stopped"][1].is_null());
    let (code, v, err) = run(&args("two-reset"));
    assert_eq!(code, 0, "{err}");
    let rms = v["simulated"]["rms"][0].as_f64().unwrap();
    assert!((rms / 9.36e-6 - 1.0).abs() < 0.01, "{rms}");
    assert_eq!(v["simulated"]["resets_per_period"][0], 2.0);
    assert_eq!(v["simulated"]["reset_law"], "two-reset");
    let pred = nums(&v["predicted_rms"])[0];
    assert!((pred / 9.36e-6 - 1.0).abs() < 0.01, "{pred}");
}

#[test]
fn the_keys_are_the_contracts() {
    let (code, v, err) = run(&["closed-loop", "--preset", "set2-fosre", "--freq-hz", "1,10"]);
    assert_eq!(code, 0, "{err}");
    for key in [
        "freq_hz",
        "hosisf",
        "df_sensitivity_abs",
        "pseudo_sensitivity",
        "predicted_crossings_per_period",
        "sigma2_percent",
        "base_linear_sensitivity_abs",
    ] {
        assert!(!v[key].is_null(), "{key}");
    }
    assert!(v.get("simulated").is_none());
    let orders: Vec<u64> = v["hosisf"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| h["n"].as_u64().unwrap())
        .collect();
    assert_eq!(orders, [1, 3, 5, 7, 9, 11, 13, 15]);
    assert_eq!(nums(&v["freq_hz"]), [1.0, 10.0]);
}

#[test]
fn bad_input_exits_2_naming_the_flag() {
    let base = ["closed-loop", "--preset", "set1-sosre"];
    for (extra, flag) in [
        (&["--freq-hz", ""][..], "--freq-hz"),
        (&["--freq-hz", "1,abc"][..], "--freq-hz"),
        (&["--freq-hz", "1,2e10"][..], "--freq-hz"),
        (&["--freq-hz", "-1"][..], "--freq-hz"),
        (
            &["--freq-hz", "1", "--max-harmonic", "0"][..],
            "--max-harmonic",
        ),
        (
            &["--freq-hz", "1", "--max-harmonic", "1000"][..],
            "--max-harmonic",
        ),
        (
            &["--freq-hz", "1", "--max-harmonic", "-3"][..],
            "--max-harmonic",
        ),
        (&["--freq-hz", "1", "--simulate", "often"][..], "--simulate"),
        (
            &["--freq-hz", "1", "--simulate", "dwell:-1"][..],
            "--simulate",
        ),
        (
            &[
                "--freq-hz",
                "1",
                "--simulate",
                "exact",
                "--max-resets-per-period",
                "0",
            ][..],
            "--max-resets-per-period",
        ),
        (&["--freq-hz", "1", "--gamma", "3"][..], "gamma"),
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let (code, v, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(v.is_null(), "{args:?} printed JSON");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
    }
    let (code, _, err) = run(&["closed-loop", "--freq-hz", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--preset"), "{err}");
}

/// The closed-loop figure of each table loop: the curves, the bands, the simulated points, and two
/// facts from outside the prediction: far above crossover L → 0, so every sensitivity tends to
/// 0 dB; and there, where the loop resets exactly twice per period with weak harmonics, the
/// simulated max|e| is the predicted |S_∞| (measured within 0.15 dB from 150 Hz up; asserted 1 dB).
#[test]
fn figures_draw_the_closed_loop_of_the_four_table_loops() {
    let dir = std::env::temp_dir().join(format!("resetlab-cl-figs-{}", std::process::id()));
    let (code, v, err) = run(&["figures", "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for name in ["set1_sosre", "set1_fosre", "set2_sosre", "set2_fosre"] {
        let stem = format!("fig_closed_loop_{name}");
        assert!(v["figures"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f.as_str() == Some(&format!("{stem}.svg"))));
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<polyline") && svg.contains("<circle") && svg.contains("<rect"));
        let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).unwrap();
        assert!(!csv.contains("NaN") && !csv.contains("inf"), "{stem}");
        let rows: Vec<(String, f64, f64)> = csv
            .lines()
            .skip(1)
            .map(|l| {
                let (name, rest) = l.rsplit_once("\",").unwrap();
                let (x, y) = rest.split_once(',').unwrap();
                (
                    name.trim_start_matches('"').to_string(),
                    x.parse().unwrap(),
                    y.parse().unwrap(),
                )
            })
            .collect();
        let series = |s: &str| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(|r| r.0 == s)
                .map(|r| (r.1, r.2))
                .collect()
        };
        for (s, points) in [
            ("|S_1| (DF sensitivity) (dB)", 400),
            ("|S_∞| (pseudo-sensitivity, N = 15) (dB)", 400),
            ("|S_∞| (N = 999) (dB)", 160),
            ("base-linear |1/(1+L_bl)| (dB)", 400),
        ] {
            let pts = series(s);
            assert_eq!(pts.len(), points, "{stem} {s}");
            let (f, y) = pts[pts.len() - 1];
            assert!(f == 1000.0 && y.abs() < 1.0, "{stem} {s}: {y} dB at {f} Hz");
        }
        assert_eq!(series("predicted crossings per period (N = 15)").len(), 400);
        assert_eq!(
            series("predicted crossings per period (N = 999)").len(),
            160
        );
        // With 15 harmonics the paper's loops are not self-consistent in one band, from 1–10 Hz
        // up to about 65 Hz; with 999 (the post-reset transients resolved) from the bottom of
        // the grid, but for isolated points (a SOSRE's ω_lb, near the FOSRE's).
        let band = series("band > 2 crossings, N = 15 (from Hz, to Hz)");
        assert_eq!(band.len(), 1, "{stem}");
        assert!(
            band[0].0 > 1.0 && (60.0..70.0).contains(&band[0].1),
            "{stem}: {band:?}"
        );
        let wide = series("band > 2 crossings, N = 999 (from Hz, to Hz)");
        assert!(
            wide[0].0 < 0.2 && (60.0..70.0).contains(&wide[wide.len() - 1].1) && wide.len() <= 3,
            "{stem}: {wide:?}"
        );
        let pseudo = series("|S_∞| (pseudo-sensitivity, N = 15) (dB)");
        let sim = series("simulated max|e| (exact) (dB)");
        let high: Vec<_> = sim.iter().filter(|p| p.0 >= 150.0).collect();
        assert!(high.len() >= 3, "{stem}");
        for &&(f, y) in &high {
            let near = pseudo
                .iter()
                .min_by(|a, b| (a.0 / f).ln().abs().total_cmp(&(b.0 / f).ln().abs()))
                .unwrap();
            // The prediction grid is 400 points over 4 decades: the nearest is within 1.2 %.
            assert!((near.1 - y).abs() < 1.0, "{stem} {f} Hz: {y} vs {}", near.1);
        }
        assert_eq!(series("paper table RMS·√2 (dB)").len(), 4);
    }
    std::fs::remove_dir_all(dir).ok();
}

/// σ_t from N samples of the trigger (for the paper's loop the reset input is e itself, so
/// `hosisf` holds its harmonics): the width of the smallest interval holding q₁'s zero and q's
/// zeros between q₁'s maximum and minimum, over half a period.
fn sampled_sigma_t(coeffs: &[(f64, C)], n: usize) -> f64 {
    let q = |th: f64, all: bool| -> f64 {
        coeffs
            .iter()
            .take(if all { coeffs.len() } else { 1 })
            .map(|&(k, c)| c.abs() * (k * th + c.1.atan2(c.0)).sin())
            .sum()
    };
    let h = 2.0 * PI / n as f64;
    let q1: Vec<f64> = (0..n).map(|i| q(i as f64 * h, false)).collect();
    let qa: Vec<f64> = (0..n).map(|i| q(i as f64 * h, true)).collect();
    let imax = (0..n).max_by(|&a, &b| q1[a].total_cmp(&q1[b])).unwrap();
    let imin = (0..n).min_by(|&a, &b| q1[a].total_cmp(&q1[b])).unwrap();
    let (lo, hi) = (imax.min(imin), imax.max(imin));
    let zeros = |v: &[f64]| -> Vec<usize> {
        (lo + 1..hi)
            .filter(|&i| (v[i] > 0.0) != (v[i - 1] > 0.0))
            .collect()
    };
    let mut all = zeros(&qa);
    all.extend(zeros(&q1));
    let (a, b) = (all.iter().min().unwrap(), all.iter().max().unwrap());
    (b - a) as f64 / (n as f64 / 2.0) * 100.0
}

#[test]
fn sigma_t_and_sigma_d_follow_the_sampled_trigger_and_vanish_without_resets() {
    let freqs = [0.5, 2.0, 10.0, 40.0, 150.0];
    let list = freqs.map(|f| f.to_string()).join(",");
    let (code, out, _) = run(&[
        "closed-loop",
        "--preset",
        "set1-fosre",
        "--freq-hz",
        &list,
        "--max-harmonic",
        "31",
    ]);
    assert_eq!(code, 0);
    let (st, sd) = (nums(&out["sigma_t"]), nums(&out["sigma_d"]));
    assert_eq!((st.len(), sd.len()), (freqs.len(), freqs.len()));
    for k in 0..freqs.len() {
        let coeffs: Vec<(f64, C)> = (1..=31)
            .step_by(2)
            .map(|n| (n as f64, harmonic(&out["hosisf"], n, k).unwrap()))
            .collect();
        let n = 200_000;
        let s = sampled_sigma_t(&coeffs, n);
        assert!(
            (s - st[k]).abs() <= 400.0 / n as f64,
            "{} Hz: {s} vs {}",
            freqs[k],
            st[k]
        );
        // Extra crossings are what σ_d above 100 says.
        let extra = out["predicted_crossings_per_period"][k].as_u64().unwrap() > 2;
        assert_eq!(sd[k] > 100.0, extra, "{} Hz", freqs[k]);
    }
    // Without resets (γ = 1) the trigger is its first harmonic: σ_t = σ_d = 0.
    let (code, out, _) = run(&[
        "closed-loop",
        "--preset",
        "set1-fosre",
        "--gamma",
        "1",
        "--freq-hz",
        &list,
    ]);
    assert_eq!(code, 0);
    for k in 0..freqs.len() {
        assert!(nums(&out["sigma_t"])[k].abs() < 1e-9);
        assert_eq!(nums(&out["sigma_d"])[k], 0.0);
        assert!(out["sigma_absent"][k].is_null());
    }
}
