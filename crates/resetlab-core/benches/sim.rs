//! Closed-loop simulation benchmark (issue: simulation): FOSRE set 1 at 2 Hz, 10 s of simulated
//! time, exact reset law. Prints wall time per run and per reset, and the same run as a job
//! advanced in 4 ms time slices (as the browser does per frame).
//! `cargo bench -p resetlab-core --bench sim -- --dump FILE` also writes the hybrid system
//! (M, q_e, A_ρ, z0) as JSON for `bench/sim_scipy.py`.

use std::time::Instant;

use resetlab_core::presets::preset;
use resetlab_core::sim::{
    simulate_closed_loop, Budget, Hybrid, Reference, ResetLaw, SimJob, SimOptions,
};

/// CPU time of this thread (s), where the kernel reports it (Linux): wall time on a busy machine
/// also counts other processes.
fn cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

fn main() {
    let design = preset("set1-fosre")
        .expect("preset")
        .build()
        .expect("design");
    let reference = Reference::sine(1.0, 2.0 * std::f64::consts::PI * 2.0).expect("reference");
    let opts = SimOptions::new(reference.clone(), 10.0, ResetLaw::Exact);
    let _ = simulate_closed_loop(&design, &opts).expect("warm-up");
    let reps = 5;
    let c0 = cpu_s();
    let t0 = Instant::now();
    let mut reset_times = Vec::new();
    for _ in 0..reps {
        reset_times = simulate_closed_loop(&design, &opts)
            .expect("sim")
            .signals
            .resets_s;
    }
    let resets = reset_times.len();
    let per = t0.elapsed().as_secs_f64() / reps as f64;
    let cpu = c0.zip(cpu_s()).map(|(a, b)| (b - a) / reps as f64);
    println!(
        "closed-loop sim set1-fosre, 2 Hz sine, 10 s, exact law: {:.1} ms wall per run, {:.2} µs per reset, {resets} resets ({:.0} per period)",
        per * 1e3,
        per / resets as f64 * 1e6,
        resets as f64 / 20.0
    );
    if let Some(cpu) = cpu {
        println!(
            "  CPU time of the run: {:.1} ms, {:.2} µs per reset",
            cpu * 1e3,
            cpu / resets as f64 * 1e6
        );
    }
    // Setting a job up (the exponentials, the radix tables, the metrics' rows) before any step.
    let ts = Instant::now();
    for _ in 0..reps {
        let job = SimJob::closed_loop(&design, &opts).expect("job");
        std::hint::black_box(&job);
    }
    println!(
        "  of which setting the job up: {:.2} ms",
        ts.elapsed().as_secs_f64() / reps as f64 * 1e3
    );
    // The same run in time slices: the job reads this clock every few dozen steps.
    let origin = Instant::now();
    let mut clock = || origin.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut job = SimJob::closed_loop(&design, &opts).expect("job");
    let mut slices = 0;
    while !job.is_done() {
        job.advance(Budget::Time {
            clock: &mut clock,
            seconds: 4e-3,
        })
        .expect("slice");
        slices += 1;
    }
    let sliced = t1.elapsed().as_secs_f64();
    assert_eq!(
        job.partial().signals.resets_s,
        reset_times,
        "slices change nothing"
    );
    println!(
        "the same as a job in 4 ms slices: {:.1} ms wall in {slices} slices",
        sliced * 1e3
    );
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--dump") {
        let path = args.get(i + 1).expect("--dump FILE");
        let cl = design.closed_loop().expect("loop");
        let h = Hybrid::closed_loop(&cl, design.element.as_ref(), &reference).expect("hybrid");
        let rows = |m: &nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
            (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
                .collect()
        };
        let json = format!(
            "{{\"m\": {:?}, \"q_e\": {:?}, \"a_rho\": {:?}, \"z0\": {:?}, \"t_end\": 10.0, \"resets\": {resets}, \"reset_times\": {:?}}}",
            rows(&h.m),
            h.q_e.iter().collect::<Vec<_>>(),
            rows(&h.a_rho),
            h.z0.iter().collect::<Vec<_>>(),
            reset_times
        );
        std::fs::write(path, json).expect("write dump");
        println!("wrote {path}");
    }
}
