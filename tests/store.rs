//! The store serves what the view on screen needs, once per edit: one build and one analysis per
//! slider change whatever the tab, a job only for the view that shows its result, the live run
//! restarted exactly once per edit, and nothing redone while nothing changes.

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::state::Tab;
use resetlab::store::Counts;

mod common;

use common::harness;

/// Everything the store and its jobs did so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Done {
    counts: Counts,
    live: usize,
    points: usize,
    predictions: usize,
}

fn done(h: &Harness<'_, ResetLabApp>) -> Done {
    let s = &h.state().store;
    Done {
        counts: s.counts(),
        live: s.live.live_starts,
        points: s.live.points_starts,
        predictions: s.live.predictions,
    }
}

/// What one edit did: the differences of every count.
fn delta(a: Done, b: Done) -> [usize; 7] {
    [
        b.counts.builds - a.counts.builds,
        b.counts.analyses - a.counts.analyses,
        b.counts.checks - a.counts.checks,
        b.counts.time_starts - a.counts.time_starts,
        b.live - a.live,
        b.points - a.points,
        b.predictions - a.predictions,
    ]
}

/// Move the ω_rα slider one step by the keyboard, as a user would, and let the frames run.
fn nudge_w_ra(h: &mut Harness<'_, ResetLabApp>) {
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "ω_rα (Hz)");
    slider.focus();
    h.run();
    h.key_press(egui::Key::ArrowRight);
    h.run();
}

#[test]
fn one_build_and_one_analysis_per_edit_and_jobs_only_for_the_view_on_screen() {
    // [builds, analyses, checks, time runs, live runs, simulated-points runs, predictions]
    let cases = [
        (Tab::Dashboard, [1, 1, 0, 0, 1, 0, 0]),
        (Tab::ClosedLoop, [1, 1, 0, 0, 0, 1, 1]),
        (Tab::Psi, [1, 1, 0, 0, 0, 0, 0]),
        (Tab::Bode, [1, 1, 0, 0, 0, 0, 0]),
        (Tab::Normalised, [1, 1, 0, 0, 0, 0, 0]),
        (Tab::Time, [1, 1, 0, 1, 0, 0, 0]),
        (Tab::Results, [1, 1, 1, 1, 0, 0, 0]),
        (Tab::Tune, [1, 1, 0, 0, 0, 0, 0]),
        (Tab::Element, [1, 1, 0, 0, 0, 0, 0]),
        (Tab::Loop, [1, 1, 0, 0, 0, 0, 0]),
    ];
    for (tab, want) in cases {
        let mut app = ResetLabApp::default();
        app.load_preset("set1-sosre");
        app.state.shared.tab = tab;
        let mut h = harness(app);
        let first = done(&h);
        assert_eq!(first.counts.builds, 1, "{tab:?}: first frame");
        let before = done(&h);
        nudge_w_ra(&mut h);
        let after = done(&h);
        assert_eq!(delta(before, after), want, "{tab:?}: one edit");
        // Frames without an edit redo nothing.
        for _ in 0..5 {
            h.step();
        }
        assert_eq!(done(&h), after, "{tab:?}: idle frames did work");
    }
}

#[test]
fn the_dashboard_predicts_only_while_its_last_row_shows_the_closed_loop() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-fosre");
    app.state.shared.tab = Tab::Dashboard;
    let mut h = harness(app);
    assert_eq!(done(&h).predictions, 0, "normalised row: no prediction");
    h.get_by_label("closed loop").click();
    h.run();
    assert_eq!(done(&h).predictions, 1, "closed-loop row: one prediction");
    let before = done(&h);
    nudge_w_ra(&mut h);
    assert_eq!(
        delta(before, done(&h)),
        [1, 1, 0, 0, 1, 0, 1],
        "one edit on the dashboard with the closed-loop row"
    );
}

#[test]
fn a_view_setting_redoes_the_sweeps_but_not_the_build_and_a_sim_setting_only_the_run() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Time;
    let mut h = harness(app);
    let before = done(&h);
    // The simulation settings: a new run of the same build.
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "amplitude");
    slider.focus();
    h.run();
    h.key_press(egui::Key::ArrowRight);
    h.run();
    assert_eq!(delta(before, done(&h)), [0, 0, 0, 1, 0, 0, 0]);
    // Which part of the loop the HOSIDF is of: new sweeps of the same build, no new run.
    let before = done(&h);
    h.state_mut().state.shared.of = resetlab_core::design::HosidfOf::Element;
    h.run();
    assert_eq!(delta(before, done(&h)), [0, 1, 0, 0, 0, 0, 0]);
    // The run shown is of the current inputs.
    assert!(!h.state().store.time_stale());
}
