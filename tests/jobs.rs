//! Long work through the job path, as the running app does it: on a worker thread (native) and
//! in time slices (the browser's way, run natively here), and a newer request cancelling the
//! older. Driven through the UI with egui_kittest.

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::jobs::Exec;
use resetlab::state::Tab;
use resetlab::tasks::TuneState;
use resetlab_core::paper::{PAPER_SET1, TABLE_ROWS};

/// One piece per frame: the smallest slice the browser can get.
const ONE_PIECE: Exec = Exec::Sliced { budget_s: 0.0 };

fn harness(preset: &str, tab: Tab, exec: Exec) -> Harness<'static, ResetLabApp> {
    let mut app = ResetLabApp::default();
    app.load_preset(preset);
    app.state.shared.tab = tab;
    app.jobs.exec = exec;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.step();
    h
}

/// Frames until `busy` is false (sleeping a little between frames for a worker); how many.
fn frames_until_idle(
    h: &mut Harness<'static, ResetLabApp>,
    busy: impl Fn(&ResetLabApp) -> bool,
) -> usize {
    for n in 1..=20_000 {
        h.step();
        if !busy(h.state()) {
            return n;
        }
        if h.state().jobs.exec == Exec::Worker {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
    }
    panic!("the job did not finish");
}

/// The SOSRE set-1 row at 2 Hz, its ω_lb: in steady state the loop is linear there, so every
/// law agrees with the paper's printed value (1.53e-5, Table tab:rms_iae_2).
fn check_set1_table(h: &Harness<'static, ResetLabApp>) {
    let rows = match &h.state().jobs.table_rows {
        Some(Ok(rows)) => rows,
        Some(Err(e)) => panic!("table failed: {e}"),
        None => panic!("no table"),
    };
    assert_eq!(rows.len(), TABLE_ROWS);
    let paper = PAPER_SET1[1].1[2].0;
    let r = rows
        .iter()
        .find(|r| r.controller == "SOSRE CgLp" && r.freq_hz == 2.0)
        .expect("SOSRE 2 Hz row");
    assert!((r.rms / paper - 1.0).abs() < 0.05, "{} vs {paper}", r.rms);
    assert_eq!(r.resets_per_period, 2.0);
    assert!(rows
        .iter()
        .all(|r| r.rms.is_finite() && r.preset.starts_with("set1-")));
}

#[test]
fn paper_table_on_a_worker_thread() {
    let mut h = harness("set1-sosre", Tab::Results, Exec::Worker);
    h.get_by_label("Set 1").click();
    h.step();
    assert!(h.state().jobs.table.running(), "not started");
    frames_until_idle(&mut h, |a| a.jobs.table.running());
    check_set1_table(&h);
    // The finished table is what the Results view shows.
    h.step();
    assert!(h.query_all_by_label_contains("SOSRE CgLp").next().is_some());
}

#[test]
fn paper_table_in_slices_one_row_per_frame() {
    let mut h = harness("set1-sosre", Tab::Results, ONE_PIECE);
    h.get_by_label("Set 1").click();
    h.step();
    // Each frame computes one row and the view shows the rows so far.
    for done in 1..TABLE_ROWS {
        h.step();
        let shown = h.state().jobs.table.progress().map_or(0, Vec::len);
        assert_eq!(shown, done, "rows after {done} frames");
        let label = format!("{done} of {TABLE_ROWS} rows");
        assert!(h.query_by_label_contains(&label).is_some(), "{label}");
    }
    h.step();
    assert!(!h.state().jobs.table.running());
    check_set1_table(&h);
}

#[test]
fn a_newer_table_request_cancels_the_older() {
    for exec in [ONE_PIECE, Exec::Worker] {
        let mut h = harness("set1-sosre", Tab::Results, exec);
        h.get_by_label("Set 1").click();
        for _ in 0..3 {
            h.step();
        }
        assert!(h.state().jobs.table.running());
        h.get_by_label("Set 2").click();
        frames_until_idle(&mut h, |a| a.jobs.table.running());
        // The set-1 run stops at its next row (a worker finishes the row it is on first).
        frames_until_idle(&mut h, |a| a.jobs.table.cancelled() == 0);
        assert_eq!(h.state().jobs.table.cancelled(), 1, "{exec:?}");
        let Some(Ok(rows)) = &h.state().jobs.table_rows else {
            panic!("no table ({exec:?})");
        };
        assert_eq!(rows.len(), TABLE_ROWS);
        assert!(
            rows.iter().all(|r| r.preset.starts_with("set2-")),
            "{exec:?}: the superseded set-1 rows were delivered"
        );
    }
}

#[test]
fn tuning_on_a_worker_and_in_slices() {
    for exec in [Exec::Worker, ONE_PIECE] {
        let mut h = harness("set1-fosre", Tab::Tune, exec);
        h.get_by_label("Run tuning").click();
        h.step();
        assert!(h.state().jobs.tune.running(), "{exec:?}: not started");
        let frames = frames_until_idle(&mut h, |a| a.jobs.tune.running());
        if exec == ONE_PIECE {
            // One tuner step per frame: the guideline takes tens of them.
            assert!(frames > 10, "{frames} frames");
        }
        // The request's phase margin (45°) is what the tuned design has.
        let pm = match &h.state().jobs.tune_state {
            TuneState::Done(b) => b.1.phase_margin_deg,
            TuneState::Failed(e) => panic!("{exec:?}: tuning failed: {e}"),
            TuneState::Idle => panic!("{exec:?}: no outcome"),
        };
        assert!((pm - 45.0).abs() < 0.5, "{exec:?}: {pm}");
        h.step();
        assert!(h.query_by_label_contains("Apply").is_some());
    }
}

#[test]
fn third_harmonic_peak_on_a_worker_and_in_slices() {
    for exec in [Exec::Worker, ONE_PIECE] {
        let mut h = harness("set1-sosre", Tab::Tune, exec);
        h.get_by_label("Locate 3rd-harmonic peak").click();
        h.step();
        frames_until_idle(&mut h, |a| a.jobs.peak.running());
        // The paper (Sec. 6): with the stage's 2.5 Hz resonance |L3| peaks near 0.8 Hz.
        let f = h.state().state.tune_inputs.w_lb_hz;
        assert!((0.6..1.0).contains(&f), "{exec:?}: peak at {f} Hz");
    }
}

#[test]
fn a_newer_simulation_cancels_the_older() {
    // A long run (10 periods at 0.5 Hz, exact law) on its worker, then a new amplitude.
    let mut app = ResetLabApp::default();
    app.load_preset("set1-fosre");
    app.state.shared.tab = Tab::Time;
    app.state.shared.sim.freq_hz = 0.5;
    app.state.shared.sim.periods = 10.0;
    app.jobs.exec = Exec::Worker;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.step();
    assert!(h.state().store.sim.running());
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "amplitude");
    slider.focus();
    h.step();
    h.key_press(egui::Key::ArrowRight);
    h.step();
    let amplitude = h.state().state.shared.sim.amplitude;
    assert!(amplitude > 1.0);
    frames_until_idle(&mut h, |a| a.store.sim.running());
    frames_until_idle(&mut h, |a| a.store.sim.cancelled() == 0);
    assert_eq!(h.state().store.sim.cancelled(), 1);
    // The run shown is the newer request's: its reference has the new amplitude.
    let Some(Ok(t)) = h.state().store.time() else {
        panic!("no run");
    };
    let peak = t
        .closed
        .signals
        .r
        .iter()
        .fold(0.0f64, |m, r| m.max(r.abs()));
    assert!(
        (peak / amplitude - 1.0).abs() < 1e-3,
        "{peak} vs {amplitude}"
    );
}

#[test]
fn a_long_simulation_runs_in_slices_and_equals_one_run() {
    // 10 periods at 0.5 Hz under the exact law (thousands of resets), one piece per frame.
    let mut app = ResetLabApp::default();
    app.load_preset("set1-fosre");
    app.state.shared.tab = Tab::Time;
    app.state.shared.sim.freq_hz = 0.5;
    app.state.shared.sim.periods = 10.0;
    app.jobs.exec = ONE_PIECE;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    let frames = frames_until_idle(&mut h, |a| a.store.sim.running());
    assert!(frames > 20, "only {frames} frames");
    // The core's simulation run in one go with the options the time view states (sine of the
    // side panel, 3000 samples, the chattering guard at 50 000 resets): the same run.
    let built = resetlab_core::presets::preset("set1-fosre")
        .and_then(|d| d.build())
        .unwrap();
    let w = resetlab_core::units::hz_to_rad_s(0.5);
    let reference = resetlab_core::sim::Reference::sine(1.0, w).unwrap();
    let mut opts = resetlab_core::sim::SimOptions::new(
        reference,
        10.0 / 0.5,
        resetlab_core::sim::ResetLaw::Exact,
    );
    opts.samples = 3000;
    opts.max_resets = 50_000;
    let whole = resetlab_core::sim::simulate_closed_loop(&built, &opts).unwrap();
    let sliced = match h.state().store.time() {
        Some(Ok(t)) => &t.closed,
        _ => panic!("no run"),
    };
    assert!(
        whole.signals.resets_s.len() > 100,
        "{}",
        whole.signals.resets_s.len()
    );
    assert_eq!(*sliced, whole);
}
