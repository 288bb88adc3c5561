//! The Loop view (egui_kittest): a version-1 preset shown as the paper's loop, "Edit as a general
//! loop" replacing the design by the same loop written as blocks (the Bode view's open loop and
//! the DF phase margin unchanged to 1e-9), a factor added to the trigger C_s through the diagram
//! and the "Add factor" menu, and a factor that cannot be realised shown with the core's message
//! (the view stays, so that it can be removed there).

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::state::Tab;
use resetlab_core::catalogue::FactorSpec;
use resetlab_core::design::{Block, HosidfOf};

mod common;

use common::harness;

fn has(h: &Harness<'static, ResetLabApp>, text: &str) -> bool {
    h.query_all_by_label_contains(text).next().is_some()
}

/// The Bode view's curves of the current design: (n, dB, degrees) per harmonic.
fn bode(h: &Harness<'static, ResetLabApp>) -> Vec<(usize, Vec<f64>, Vec<f64>)> {
    match h.state().store.freq() {
        Some(Ok(a)) => {
            assert_eq!(a.of_used, HosidfOf::OpenLoop);
            assert!(a.harmonics_error.is_none(), "{:?}", a.harmonics_error);
            a.harmonics.clone()
        }
        other => panic!("no analysis: {:?}", other.map(|r| r.as_ref().err())),
    }
}

/// The Results view's DF phase margin (degrees).
fn phase_margin(h: &Harness<'static, ResetLabApp>) -> f64 {
    let checks = h
        .state()
        .store
        .checks()
        .expect("the checks of the Results view");
    checks.margins.as_ref().expect("margins").phase_margin_deg
}

fn largest_difference(a: &[(usize, Vec<f64>, Vec<f64>)], b: &[(usize, Vec<f64>, Vec<f64>)]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0_f64;
    for ((na, ma, pa), (nb, mb, pb)) in a.iter().zip(b) {
        assert_eq!(na, nb);
        for (x, y) in ma.iter().zip(mb).chain(pa.iter().zip(pb)) {
            worst = worst.max((x - y).abs());
        }
    }
    worst
}

fn open_tab(h: &mut Harness<'static, ResetLabApp>, title: &str) {
    h.get_by_label(title).click();
    h.run();
}

#[test]
fn the_paper_loop_as_a_general_loop_gives_the_same_numbers_and_its_blocks_edit() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-fosre");
    app.state.shared.tab = Tab::Results;
    app.state.shared.of = HosidfOf::OpenLoop;
    let mut h = harness(app);
    let v1_bode = bode(&h);
    let v1_pm = phase_margin(&h);

    open_tab(&mut h, "Loop");
    assert!(has(&h, "The α rule is then fixed at its value"));
    assert!(has(&h, "k_p stays a rule"));
    assert!(has(&h, "C_pos block") && has(&h, "C_s block") && has(&h, "G block"));
    h.get_by_label("Edit as a general loop").click();
    h.run();
    let d = h.state().state.shared.design.clone();
    let l = d.loop_.as_ref().expect("the design is now a general loop");
    assert_eq!(l.crossover_rule_hz, Some(d.controller.w_c_hz));
    assert!(d.cglp.is_none());
    assert!(!has(&h, "Error:"), "the general loop builds");
    let v2_bode = bode(&h);
    let worst = largest_difference(&v1_bode, &v2_bode);
    assert!(worst < 1e-9, "the Bode view moved by {worst:e}");

    open_tab(&mut h, "Results");
    let v2_pm = phase_margin(&h);
    assert!((v1_pm - v2_pm).abs() < 1e-9, "PM {v1_pm} → {v2_pm}");

    // A lead/lag in the trigger: the resets move, the loop's harmonics with them.
    open_tab(&mut h, "Loop");
    h.get_by_label("C_s block").click();
    h.run();
    assert!(has(&h, "the trigger (shaping filter)"));
    h.get_by_label("Add factor").click();
    h.run();
    h.get_by_label("Lead/lag").click();
    h.run();
    let after = h.state().state.shared.design.clone();
    let lead_lag = FactorSpec::LeadLag {
        w_z_hz: 50.0,
        w_p_hz: 500.0,
    };
    let c_s = after.loop_.as_ref().and_then(|l| l.c_s.clone());
    assert_eq!(c_s, Some(Block::of(lead_lag)));
    assert_ne!(after, d);
    assert!(
        has(&h, "1. Lead/lag"),
        "the trigger's editor lists the new factor"
    );
    // The shaped HOSIDF (C_s ≠ 1) is being merged into the core: until then the build says why
    // it cannot be computed, and the view shows that message; after, the harmonics move.
    match h.state().store.freq() {
        Some(Ok(a)) if a.build_error.is_none() => {
            let shaped = bode(&h);
            let moved = largest_difference(&v2_bode, &shaped);
            assert!(moved > 1e-3, "C_s changed nothing");
        }
        Some(Ok(a)) => {
            let e = a.build_error.clone().unwrap_or_default();
            assert!(has(&h, &format!("Error: {e}")), "the view shows '{e}'");
        }
        other => panic!("no analysis: {:?}", other.map(|r| r.as_ref().err())),
    }
}

#[test]
fn a_factor_that_cannot_be_realised_shows_why_and_the_loop_stays_editable() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    let general = app.state.shared.design.to_general().expect("converts");
    app.state.shared.design = general;
    app.state.shared.of = HosidfOf::OpenLoop;
    app.state.shared.tab = Tab::Loop;
    let mut h = harness(app);
    assert!(!has(&h, "Error:"));
    // ζ = 0 in a low-pass's denominator: the core refuses it, the view says so.
    if let Some(l) = h.state_mut().state.shared.design.loop_.as_mut() {
        l.c_pos = Some(Block::of(FactorSpec::LowPass2 {
            w_hz: 1500.0,
            zeta: 0.0,
        }));
    }
    h.run();
    assert!(has(&h, "cannot be realised"));
    assert!(has(&h, "Error:"), "the build error is shown");
    // The editor is still there: the bad factor can be removed where it was made.
    h.get_by_label("Remove").click();
    h.run();
    let l = h
        .state()
        .state
        .shared
        .design
        .loop_
        .clone()
        .expect("general");
    assert_eq!(l.c_pos, None);
    assert!(!has(&h, "cannot be realised"));
    // Without a reset element nothing of the design can be analysed: the view is drawn still.
    h.state_mut().state.shared.design.element = None;
    if let Some(l) = h.state_mut().state.shared.design.loop_.as_mut() {
        l.plant = Block::of(FactorSpec::LowPass2 {
            w_hz: 10.0,
            zeta: -1.0,
        });
    }
    h.run();
    assert!(h.state().store.freq().is_some_and(|r| r.is_err()));
    assert!(has(&h, "Error:"));
    h.get_by_label("G block").click();
    h.run();
    assert!(has(&h, "the plant: y = G u") && has(&h, "cannot be realised"));
}

/// A set-1 SOSRE written as a general loop, on the Loop tab.
fn general_sosre() -> Harness<'static, ResetLabApp> {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    let general = app.state.shared.design.to_general().expect("converts");
    app.state.shared.design = general;
    app.state.shared.of = HosidfOf::OpenLoop;
    app.state.shared.tab = Tab::Loop;
    harness(app)
}

#[test]
fn a_block_slider_edits_the_design_as_live_as_the_side_panel_one_build_per_step() {
    let mut h = general_sosre();
    let before = h.state().store.counts();
    // C_pos is the block selected at first; its PI's ω_i, one step by the keyboard.
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "ω_i (Hz)");
    slider.focus();
    h.run();
    h.key_press(egui::Key::ArrowRight);
    h.run();
    let after = h.state().store.counts();
    assert_eq!(after.builds - before.builds, 1, "one build per step");
    assert_eq!(after.analyses - before.analyses, 1, "one analysis per step");
    let pos = (h.state().state.shared.design.loop_.clone()).and_then(|l| l.c_pos);
    let w_i = pos.and_then(|b| b.factors.iter().find_map(|f| f.param("w_i_hz")));
    assert!(w_i.is_some_and(|w| w != 15.0), "ω_i = {w_i:?}");
    assert!(!has(&h, "Error:"));
}

#[test]
fn the_side_panel_switches_a_general_loops_element_without_a_cglp_beside_it() {
    let mut h = general_sosre();
    assert!(has(&h, "edited in the Loop view"));
    h.get_by_label("element type").click();
    h.run();
    h.get_by_label("fore").click();
    h.run();
    let d = h.state().state.shared.design.clone();
    assert_eq!(d.element.as_ref().map(|e| e.kind_name()), Some("fore"));
    assert!(d.loop_.is_some() && d.cglp.is_none());
    assert!(!has(&h, "Error:"));
}
