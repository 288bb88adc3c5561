//! A run as a resumable `SimJob`: slices of any size and a time budget give the one-shot result
//! bit for bit, and a job moves to another thread and cancels by drop.

use super::*;

#[test]
fn a_job_in_slices_equals_the_one_shot_run_and_grows_monotonically() {
    // Exact law (chattering), dwell, sampled, two-reset and a step: slices of 1, 7 and 1000 units
    // and a time budget on a fake clock give the same result bit for bit as simulate_closed_loop.
    let b = preset("set1-fosre").unwrap().build().unwrap();
    let sine = Reference::sine(1.0, HZ * 2.0).unwrap();
    let mut all = vec![
        SimOptions::new(sine.clone(), 0.6, ResetLaw::Exact),
        SimOptions::new(sine.clone(), 0.6, ResetLaw::Dwell { tau_s: 2e-3 }),
        SimOptions::new(sine.clone(), 0.6, ResetLaw::Sampled { f_s_hz: 5e3 }),
        SimOptions::new(sine, 1.0, ResetLaw::TwoReset),
        SimOptions::new(Reference::step(1.0).unwrap(), 0.05, ResetLaw::Exact),
    ];
    all[0].harmonics = 3;
    for opts in &all {
        let once = simulate_closed_loop(&b, opts).unwrap();
        assert!(!once.signals.resets_s.is_empty() || opts.reference.period().is_none());
        for slice in [1u64, 7, 1000] {
            let mut job = SimJob::closed_loop(&b, opts).unwrap();
            let (mut len, mut resets, mut calls) = (0usize, 0usize, 0usize);
            let mut last = job.progress();
            while !job.is_done() {
                let p = job.advance(Budget::Steps(slice)).unwrap();
                assert!(p.steps <= slice && p.fraction >= last.fraction && p.t_s >= last.t_s);
                let part = job.partial();
                // Only growth: earlier samples and resets never change.
                assert!(part.signals.t.len() >= len && part.signals.resets_s.len() >= resets);
                assert_eq!(part.signals.e[..len], once.signals.e[..len]);
                assert_eq!(
                    part.signals.resets_s[..resets],
                    once.signals.resets_s[..resets]
                );
                assert_eq!(
                    part.steady_state.is_some(),
                    p.done && once.steady_state.is_some()
                );
                (len, resets, last) = (part.signals.t.len(), part.signals.resets_s.len(), p);
                calls += 1;
            }
            assert!(last.done && last.fraction == 1.0);
            if slice == 1 {
                assert!(calls > 100, "{calls} calls");
            }
            assert_eq!(
                job.finish().unwrap(),
                once,
                "{} in slices of {slice}",
                opts.law.label()
            );
        }
        // A time budget: the fake clock advances 1/1024 s per read, the slice is 10/1024 s.
        let mut job = SimJob::closed_loop(&b, opts).unwrap();
        let mut now = 0.0;
        let mut clock = || {
            now += 1.0 / 1024.0;
            now
        };
        let mut slices = 0;
        while !job.is_done() {
            let p = job
                .advance(Budget::Time {
                    clock: &mut clock,
                    seconds: 10.0 / 1024.0,
                })
                .unwrap();
            assert!(p.done || p.steps == 10 * 64, "{p:?}");
            slices += 1;
        }
        assert!(slices > 1);
        assert_eq!(job.finish().unwrap(), once);
    }
}

#[test]
#[allow(clippy::disallowed_methods)] // a native worker thread, as the app runs jobs natively
fn a_job_moves_to_a_thread_and_cancels_by_drop() {
    fn send<T: Send + 'static>(_: &T) {}
    let b = preset("set1-fosre").unwrap().build().unwrap();
    let opts = SimOptions::new(
        Reference::sine(1.0, HZ * 0.5).unwrap(),
        4.0,
        ResetLaw::Exact,
    );
    let mut job = SimJob::closed_loop(&b, &opts).unwrap();
    send(&job);
    let p = job.advance(Budget::Steps(500)).unwrap();
    assert!(!p.done && p.steps == 500 && p.t_s > 0.0 && p.t_s < 4.0);
    let partial = job.partial().clone();
    assert!(partial.steady_state.is_none() && partial.stopped.is_none());
    let done = std::thread::spawn(move || job.finish().unwrap())
        .join()
        .unwrap();
    assert_eq!(
        done.signals.t[..partial.signals.t.len()],
        partial.signals.t[..]
    );
    assert_eq!(done, simulate_closed_loop(&b, &opts).unwrap());
    // A job dropped half way leaves nothing behind; a new one starts from scratch.
    let mut job = SimJob::closed_loop(&b, &opts).unwrap();
    job.advance(Budget::Steps(100)).unwrap();
    drop(job);
    // An error found while running (no two-reset orbit at all for a step reference is refused
    // up front; here the element-less PID loop) ends the job with the error.
    let pid = preset("set1-pid").unwrap().build().unwrap();
    let two = SimOptions::new(Reference::sine(1.0, HZ).unwrap(), 1.0, ResetLaw::TwoReset);
    assert!(SimJob::closed_loop(&pid, &two).is_err());
}
