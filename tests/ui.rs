//! UI tests with egui_kittest: sliders are driven by their labels, readouts are read back.
//! Here: sliders and readouts, every preset loading, the time and tune tabs, the element type
//! switch, background runs and one build per edit; `links_and_files.rs` and `views.rs` hold the
//! rest.

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::jobs::Exec;
use resetlab::state::Tab;
use resetlab::tasks::TuneState;

mod common;

use common::harness;

#[test]
fn omega_lb_readout_follows_the_w_ra_slider() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Results;
    let mut h = harness(app);
    // SOSRE: ω_lb = ω_rα = 2 Hz.
    assert!(h.query_all_by_label_contains("2.0000 Hz").next().is_some());
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "ω_rα (Hz)");
    slider.focus();
    h.run();
    for _ in 0..5 {
        h.key_press(egui::Key::ArrowRight);
        h.run();
    }
    assert!(
        h.query_all_by_label_contains("2.0000 Hz").next().is_none(),
        "ω_lb did not move"
    );
    // The readout equals the slider value (ω_lb = ω_rα for a SOSRE).
    let w_ra = match &h.state().state.shared.design.element {
        Some(resetlab_core::design::ElementSpec::Sosre { w_ra_hz, .. }) => *w_ra_hz,
        _ => panic!("not a SOSRE"),
    };
    assert!((w_ra - 2.0).abs() > 1e-6);
    let expect = format!("{w_ra:.4} Hz");
    assert!(h.query_all_by_label_contains(&expect).next().is_some());
}

#[test]
fn every_preset_loads_without_error() {
    for (name, _) in resetlab_core::presets::all() {
        let mut app = ResetLabApp::default();
        app.load_preset(name);
        for tab in [Tab::Psi, Tab::Bode, Tab::Normalised, Tab::Results] {
            app.state.shared.tab = tab;
            let h = harness(std::mem::take(&mut app));
            assert!(
                h.query_by_label_contains("Error:").is_none(),
                "{name} {tab:?}"
            );
            app = h.into_state();
        }
        assert!(app.analysis().is_ok(), "{name}");
    }
}

#[test]
fn extreme_values_give_a_message_not_a_panic() {
    let mut app = ResetLabApp::default();
    if let Some(resetlab_core::design::ElementSpec::Fosre { gamma, w_l_hz, .. }) =
        &mut app.state.shared.design.element
    {
        *gamma = 3.0;
        *w_l_hz = f64::NAN;
    }
    app.state.shared.tab = Tab::Bode;
    let h = harness(app);
    assert!(
        h.query_by_label_contains("Error:").is_some(),
        "no error message shown"
    );
}

#[test]
fn time_tab_simulates_and_reports_resets() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Time;
    let h = harness(app);
    assert!(h.query_by_label_contains("law exact").is_some());
    let t = h
        .state()
        .store
        .time()
        .expect("computed")
        .as_ref()
        .expect("ok");
    let ss = t.closed.steady_state.as_ref().expect("steady state");
    assert_eq!(ss.resets_per_period, 2.0);
}

#[test]
fn tuning_result_applied_reproduces_its_metrics_in_results() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-fosre");
    app.state.shared.tab = Tab::Tune;
    let mut h = harness(app);
    h.get_by_label("Run tuning").click();
    for _ in 0..2000 {
        h.step();
        if !h.state().jobs.tune.running() {
            break;
        }
    }
    h.run();
    let pm = match &h.state().jobs.tune_state {
        TuneState::Done(b) => b.1.phase_margin_deg,
        TuneState::Failed(e) => panic!("tuning failed: {e}"),
        TuneState::Idle => panic!("tuning did not finish"),
    };
    assert!((pm - 45.0).abs() < 0.5);
    h.get_by_label("Apply").click();
    h.run();
    h.state_mut().state.shared.tab = Tab::Results;
    h.run();
    let shown = format!("{pm:.2}°");
    assert!(
        h.query_all_by_label_contains(&shown).next().is_some(),
        "results panel does not show the tuned margin {shown}"
    );
    assert_eq!(h.state().state.shared.preset_name, "tuned");
}

#[test]
fn element_type_switch_and_paper_table_in_results() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Results;
    let mut h = harness(app);
    h.get_by_label("Set 1").click();
    h.run();
    // The SOSRE row at its ω_lb: two resets per period, like the paper.
    assert!(h.query_all_by_label_contains("SOSRE CgLp").next().is_some());
    assert!(h.query_all_by_label_contains("1.523e-5").next().is_some());
    // Switch the element type from the combo box: the design becomes a FOSRE and still builds.
    h.get_by_label("element type").click();
    h.run();
    h.get_by_label("fosre").click();
    h.run();
    assert_eq!(
        h.state()
            .state
            .shared
            .design
            .element
            .as_ref()
            .map(|e| e.kind_name()),
        Some("fosre")
    );
    assert!(h.query_all_by_label_contains("Error:").next().is_none());
}

#[test]
fn background_simulation_gives_the_same_result_as_in_the_frame() {
    let run = |background: bool| {
        let mut app = ResetLabApp::default();
        app.load_preset("set1-sosre");
        app.state.shared.tab = Tab::Time;
        app.jobs.exec = if background {
            Exec::Worker
        } else {
            Exec::Inline
        };
        let mut h = Harness::builder()
            .with_size(egui::vec2(1280.0, 900.0))
            .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
        // The first frame starts the run; frames keep drawing while it is on its thread. (Whether
        // it is still running after one frame is a race with the worker: a 6-period SOSRE run
        // takes tens of milliseconds now, so only the result is compared.)
        h.step();
        for _ in 0..3000 {
            if !h.state().store.sim.running() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
            h.step();
        }
        h.run_ok();
        assert!(
            !h.state().store.sim.running(),
            "the background run did not finish"
        );
        let t = h.state().store.time().expect("computed");
        let t = t.as_ref().expect("ok");
        (t.closed.clone(), t.step.clone())
    };
    let (fg, bg) = (run(false), run(true));
    // Same computation, another thread: bit-identical.
    assert_eq!(bg, fg);
    let ss = bg.0.steady_state.expect("steady state");
    assert_eq!(ss.resets_per_period, 2.0);
}

/// The steady-state RMS of the last closed-loop run.
fn shown_rms(h: &Harness<'static, ResetLabApp>) -> f64 {
    match h.state().store.time() {
        Some(Ok(t)) => t.closed.steady_state.as_ref().map_or(f64::NAN, |s| s.rms),
        _ => f64::NAN,
    }
}

#[test]
fn one_design_build_per_slider_change() {
    // Results needs everything: the sweeps, the margins and checks, and the simulations.
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Results;
    let mut h = harness(app);
    assert_eq!(h.state().store.builds(), 1, "first frame");
    assert!(h.state().store.checks().is_some());
    let mut rms = shown_rms(&h);
    assert!(rms.is_finite());
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "ω_rα (Hz)");
    slider.focus();
    h.run();
    for k in 1..=3 {
        h.key_press(egui::Key::ArrowRight);
        h.run();
        assert_eq!(h.state().store.builds(), 1 + k, "slider change {k}");
        // Everything was recomputed from that one build: ω_lb (= ω_rα for a SOSRE), the
        // checks, and the run.
        let w_ra = match &h.state().state.shared.design.element {
            Some(resetlab_core::design::ElementSpec::Sosre { w_ra_hz, .. }) => *w_ra_hz,
            _ => panic!("not a SOSRE"),
        };
        assert!(h
            .query_all_by_label_contains(&format!("{w_ra:.4} Hz"))
            .next()
            .is_some());
        assert!(h.state().store.checks().is_some());
        assert!(!h.state().store.time_stale());
        let now = shown_rms(&h);
        assert!(
            now.is_finite() && now != rms,
            "run not redone: {now} vs {rms}"
        );
        rms = now;
    }
    // A simulation setting is not a design edit: the run is redone, the design not rebuilt.
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "amplitude");
    slider.focus();
    h.run();
    h.key_press(egui::Key::ArrowRight);
    h.run();
    assert_eq!(h.state().store.builds(), 4);
    assert!(shown_rms(&h) != rms);
}
