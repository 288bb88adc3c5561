//! Closed-loop frequency analysis benchmark (HOSISFs and pseudo-sensitivity): the paper's set-1
//! FOSRE loop, 1000 log-spaced frequencies (0.1 … 1000 Hz) × odd harmonics up to 15, with the
//! pseudo-sensitivity (root-finding), predicted crossings and σ₂. Prints time per sweep, then runs
//! the independent numpy implementation `bench/hosisf_numpy.py` on the same matrices and
//! frequencies and prints its time, the ratio and how far the two results agree.
//! Run: `cargo bench -p resetlab-core --bench hosisf` (the numpy part needs python3 with numpy).

use std::hint::black_box;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use nalgebra::DMatrix;
use resetlab_core::hosisf::{hosisf, LureForm};
use resetlab_core::presets::preset;
use serde_json::{json, Value};

const N_MAX: usize = 15;

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn main() {
    let design = preset("set1-fosre")
        .expect("preset")
        .build()
        .expect("design");
    let freqs: Vec<f64> = (0..1000)
        .map(|k| 2.0 * std::f64::consts::PI * 0.1 * 1e4f64.powf(k as f64 / 999.0))
        .collect();
    // Preparing the loop (Schur forms, modal element) is part of every sweep: a slider move
    // changes the design.
    let sweep = || {
        let lure = LureForm::from_design(black_box(&design)).expect("Lur'e form");
        hosisf(&lure, black_box(&freqs), N_MAX).expect("sweep")
    };
    let res = sweep();
    let reps = 50;
    let mut best = f64::INFINITY;
    let t0 = Instant::now();
    for _ in 0..reps {
        let t = Instant::now();
        black_box(sweep());
        best = best.min(t.elapsed().as_secs_f64());
    }
    let per = t0.elapsed().as_secs_f64() / reps as f64;
    let el = design.element.as_ref().expect("element");
    let lure = LureForm::from_design(&design).expect("Lur'e form");
    let tail = lure.post().state_space().unwrap();
    println!(
        "hosisf sweep set1-fosre ({} element + {} loop states): 1000 freqs x harmonics 1..{N_MAX} + pseudo-sensitivity: \
         {:.3} ms per sweep (best {:.3} ms), {:.2} us per frequency",
        el.order(),
        tail.order(),
        per * 1e3,
        best * 1e3,
        per * 1e6 / 1000.0
    );
    let over2 = res
        .predicted_crossings_per_period
        .iter()
        .filter(|&&c| c > 2)
        .count();
    println!("  frequencies with more than two predicted crossings per period: {over2} of 1000");

    if std::env::args().any(|a| a == "--rust-only") {
        return;
    }
    // The same loop for the numpy implementation.
    let input = json!({
        "element": {
            "a": rows(&el.sys.a), "b": el.sys.b.iter().collect::<Vec<_>>(),
            "c": el.sys.c.iter().collect::<Vec<_>>(), "d": el.sys.d, "a_rho": rows(&el.a_rho),
        },
        "tail": {
            "a": rows(&tail.a), "b": tail.b.iter().collect::<Vec<_>>(),
            "c": tail.c.iter().collect::<Vec<_>>(), "d": tail.d,
        },
        "freq": freqs,
        "max_harmonic": N_MAX,
    });
    let path = std::env::temp_dir().join(format!("resetlab-hosisf-{}.json", std::process::id()));
    std::fs::write(&path, input.to_string()).expect("write the numpy input");
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../bench/hosisf_numpy.py");
    // OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE, where a machine sets them to work around old
    // OpenBLAS builds, slow a current numpy down: unset both for this timing run only. One BLAS
    // thread, like the Rust sweep (and faster for these small matrices than a contended pool).
    let out = Command::new("python3")
        .arg(&script)
        .arg(&path)
        .env_remove("OPENBLAS_CORETYPE")
        .env_remove("OPENBLAS_L2_SIZE")
        .env("OPENBLAS_NUM_THREADS", "1")
        .env("OMP_NUM_THREADS", "1")
        .output();
    let _ = std::fs::remove_file(&path);
    let out = match out {
        Ok(o) => o,
        Err(e) => {
            println!("  numpy comparison skipped: cannot run python3 ({e}); Rust figures only");
            return;
        }
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    let Some(line) = stdout.lines().find_map(|l| l.strip_prefix("RESULT ")) else {
        let err = String::from_utf8_lossy(&out.stderr);
        let why = err.lines().last().unwrap_or("no output");
        println!(
            "  numpy comparison skipped: {} ({why}); Rust figures only",
            script.display()
        );
        return;
    };
    let v: Value = serde_json::from_str(line).expect("numpy result JSON");
    let np_per = v["seconds_per_sweep"].as_f64().expect("seconds_per_sweep");
    let np_loop = v["loop_seconds_per_sweep"].as_f64().unwrap_or(f64::NAN);
    println!(
        "numpy {} ({}): {:.1} ms per sweep; Rust is {:.0}x faster (best vs best: {:.0}x)",
        v["numpy"].as_str().unwrap_or("?"),
        v["method"].as_str().unwrap_or("?"),
        np_per * 1e3,
        np_per / per,
        v["best_seconds_per_sweep"].as_f64().unwrap_or(f64::NAN) / best
    );
    println!(
        "numpy frequency by frequency (as the reference code is organised): {:.0} ms per sweep; Rust is {:.0}x faster",
        np_loop * 1e3,
        np_loop / per
    );
    // Agreement: HOSISFs relative to |S₁| at the same frequency, pseudo-sensitivity relative.
    let mut d_s = 0.0f64;
    for (k, h) in res.hosisf.iter().enumerate() {
        let (re, im) = (&v["s_re"][k], &v["s_im"][k]);
        for (i, z) in h.values.iter().enumerate() {
            let np = num_complex::Complex64::new(
                re[i].as_f64().unwrap_or(f64::NAN),
                im[i].as_f64().unwrap_or(f64::NAN),
            );
            d_s = d_s.max((np - z).norm() / res.df_sensitivity_abs[i]);
        }
    }
    // Rust's maximum is exact; numpy's, sampled, can only be lower: the signed difference
    // (Rust − numpy)/Rust must lie in [0, small].
    let (mut lo_p, mut hi_p) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut d_c = 0;
    for i in 0..freqs.len() {
        let p = v["pseudo_sensitivity"][i].as_f64().unwrap_or(f64::NAN);
        let rel = (res.pseudo_sensitivity[i] - p) / res.pseudo_sensitivity[i];
        lo_p = lo_p.min(rel);
        hi_p = hi_p.max(rel);
        if v["crossings"][i].as_u64() != Some(res.predicted_crossings_per_period[i] as u64) {
            d_c += 1;
        }
    }
    println!(
        "  agreement: max |ΔS_n|/|S_1| = {d_s:.1e} (numpy loop vs vectorised: {:.1e}); \
         pseudo-sensitivity (Rust − numpy)/Rust in [{lo_p:.1e}, {hi_p:.1e}] \
         (numpy samples 1500 points per period, so it can only be lower); \
         crossing counts differ at {d_c} of 1000 frequencies",
        v["loop_vs_vectorised_max_rel_diff"]
            .as_f64()
            .unwrap_or(f64::NAN)
    );
}
