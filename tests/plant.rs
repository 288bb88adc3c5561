//! The plant's sources (egui_kittest): a transfer function typed into the Loop view's "G(s) ="
//! field (the paper's plant typed again changes no number; a bad text names its character and
//! changes nothing), measured FRF data from a CSV (through the function a dialog and a drop use:
//! the plant becomes the data, the Bode view draws it; a bad CSV names its line), a model fitted
//! to it and used (the time view then simulates), links that refuse measured data, and the
//! preset menu listing the general-loop presets.

use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::state::Tab;
use resetlab_core::catalogue::FactorSpec;
use resetlab_core::design::{Design, HosidfOf};

mod common;

use common::harness;

fn has(h: &Harness<'static, ResetLabApp>, text: &str) -> bool {
    h.query_all_by_label_contains(text).next().is_some()
}

fn open_tab(h: &mut Harness<'static, ResetLabApp>, title: &str) {
    h.get_by_label(title).click();
    h.run();
}

fn design(h: &Harness<'static, ResetLabApp>) -> Design {
    h.state().state.shared.design.clone()
}

/// The Bode view's curves: (n, dB, degrees) per harmonic.
fn bode(h: &Harness<'static, ResetLabApp>) -> Vec<(usize, Vec<f64>, Vec<f64>)> {
    match h.state().store.freq() {
        Some(Ok(a)) => {
            assert!(a.harmonics_error.is_none(), "{:?}", a.harmonics_error);
            assert!(a.all_finite());
            a.harmonics.clone()
        }
        other => panic!("no analysis: {:?}", other.map(|r| r.as_ref().err())),
    }
}

/// The Results view's k_p, DF and base-linear phase margins, crossover.
fn margins(h: &Harness<'static, ResetLabApp>) -> [f64; 4] {
    let c = h
        .state()
        .store
        .checks()
        .expect("the checks of the Results view");
    let m = c.margins.as_ref().expect("margins");
    [
        m.kp,
        m.phase_margin_deg,
        m.base_linear_phase_margin_deg,
        m.crossover_hz,
    ]
}

/// Type `text` into the plant's "G(s) =" field (replacing what it holds).
fn type_plant(h: &mut Harness<'static, ResetLabApp>, text: &str) {
    h.get_by_role_and_label(Role::TextInput, "G(s) =").focus();
    h.run();
    (h.get_by_role_and_label(Role::TextInput, "G(s) =")).set_text_value_accesskit(text);
    h.run();
}

fn stage_csv() -> String {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/resetlab-core/tests/data/frf/stage_pos_a.csv"
    );
    std::fs::read_to_string(path).expect("the test FRF")
}

#[test]
fn the_paper_plant_typed_again_changes_no_number_and_a_bad_one_names_its_character() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.of = HosidfOf::OpenLoop;
    app.state.shared.tab = Tab::Results;
    let mut h = harness(app);
    let (before, bode_before, margins_before) = (design(&h), bode(&h), margins(&h));
    open_tab(&mut h, "Loop");
    h.get_by_label("G block").click();
    h.run();
    let field = h.get_by_role_and_label(Role::TextInput, "G(s) =");
    assert_eq!(
        field.value().as_deref(),
        Some("30380/(s^2 + 0.7413 s + 243.3)")
    );
    type_plant(&mut h, "3.038e4/(s^2 + 0.7413 s + 243.3)");
    h.key_press(egui::Key::Enter);
    h.run();
    let after = design(&h);
    assert!(after.loop_.is_none(), "a version-1 design stays one");
    assert_eq!(after.plant.num, [3.038e4]);
    assert_eq!(after.plant.den, [1.0, 0.7413, 243.3]);
    assert_eq!(after, before);
    open_tab(&mut h, "Results");
    assert_eq!(bode(&h), bode_before);
    assert_eq!(margins(&h), margins_before);

    // A text that stops making sense: the core's message with its character, nothing changed.
    open_tab(&mut h, "Loop");
    type_plant(&mut h, "1/(s^2 +");
    h.get_by_label("Apply").click();
    h.run();
    assert!(has(&h, "at character 9"), "the parse error is shown");
    assert_eq!(design(&h), before);
    // A different plant applies (and keeps the paper's loop).
    type_plant(&mut h, "2e4/(s^2 + s + 300)");
    h.get_by_label("Apply").click();
    h.run();
    assert!(!has(&h, "at character"));
    assert_eq!(design(&h).plant.den, [1.0, 1.0, 300.0]);
    assert!(design(&h).loop_.is_none());
}

#[test]
fn a_general_loops_typed_plant_is_one_tf_factor() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    let general = app.state.shared.design.to_general().expect("converts");
    app.state.shared.design = general;
    app.state.shared.of = HosidfOf::OpenLoop;
    app.state.shared.tab = Tab::Loop;
    let mut h = harness(app);
    let bode_before = bode(&h);
    h.get_by_label("G block").click();
    h.run();
    type_plant(&mut h, "3.038e4/(s^2 + 0.7413 s + 243.3)");
    h.get_by_label("Apply").click();
    h.run();
    let l = design(&h).loop_.expect("general");
    assert_eq!(
        l.plant.factors,
        [FactorSpec::Tf {
            num: vec![3.038e4],
            den: vec![1.0, 0.7413, 243.3]
        }]
    );
    let worst = (bode_before.iter().zip(bode(&h)))
        .flat_map(|((_, m, p), (_, m2, p2))| {
            let d: Vec<f64> = (m.iter().zip(&m2))
                .chain(p.iter().zip(&p2))
                .map(|(a, b)| (a - b).abs())
                .collect();
            d
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn a_measured_plant_is_drawn_on_the_bode_view_and_a_bad_csv_names_its_line() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Bode;
    let mut h = harness(app);
    let before = design(&h);
    // Text in a number: the core's one line with the line and column; nothing changed.
    let bad = stage_csv().replacen("0.502887,-61.409990", "0.502887,abc", 1);
    assert!(!h.state_mut().load_frf("stage_pos_a.csv", &bad));
    h.run();
    let notice = h.state().notice.clone().unwrap_or_default();
    assert!(notice.starts_with("Error: stage_pos_a.csv"), "{notice}");
    assert!(notice.contains("line 3, column 2"), "{notice}");
    assert!(has(&h, "line 3, column 2"), "the notice is shown");
    assert_eq!(design(&h), before);
    assert!(h.state().state.plant_variations.is_empty());

    assert!(h.state_mut().load_frf("stage_pos_a.csv", &stage_csv()));
    h.run();
    let d = design(&h);
    let data = resetlab::analysis::measured_plant(&d).expect("the plant is measured");
    assert_eq!((data.name.as_str(), data.len()), ("stage_pos_a", 1601));
    assert_eq!(h.state().state.plant_variations.len(), 1);
    assert_eq!(h.state().state.shared.of, HosidfOf::OpenLoop);
    let curves = h.state().store.plant_curves().expect("the plant's data");
    assert_eq!(curves.data.len(), 1);
    assert_eq!(curves.data[0].f_hz.len(), 1601);
    assert!(curves.model.is_none(), "a measured plant is its data");
    assert!(has(
        &h,
        "plant data |G|, ∠G as points: stage_pos_a (1601 points"
    ));
    assert!(has(&h, "The loop holds measured data"));
    let harmonics = bode(&h);
    assert_eq!(harmonics.len(), 4);
    // The sweeps stay inside the data: 0.5 Hz … 5 kHz / 7.
    let a = h
        .state()
        .store
        .freq()
        .and_then(|r| r.as_ref().ok())
        .expect("analysis");
    assert!(
        a.f_hz[0] >= 0.5 && a.f_hz[399] * 7.0 <= 5000.0,
        "{} {}",
        a.f_hz[0],
        a.f_hz[399]
    );
    assert!(!has(&h, "Error:"));
    // The closed-loop prediction spans the data too (harmonics above it left out).
    open_tab(&mut h, "Closed loop");
    match h.state().store.live.prediction() {
        Some(Ok(p)) => assert!(p.f_hz[0] >= 0.5 && p.pseudo_db.iter().all(|v| v.is_finite())),
        other => panic!("no prediction: {:?}", other.map(|r| r.as_ref().err())),
    }
    open_tab(&mut h, "HOSIDF Bode");
    // "plant data" off: nothing of the plant is drawn.
    h.get_by_label("plant data").click();
    h.run();
    assert!(!has(&h, "plant data |G|"));
}

#[test]
fn a_dropped_csv_becomes_the_plant() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Loop;
    let mut h = harness(app);
    let path = std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/resetlab-core/tests/data/frf/stage_pos_a.csv"
    ));
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(TestFile(path)));
    h.run();
    let d = design(&h);
    assert!(resetlab::analysis::measured_plant(&d).is_some());
    assert!(d.loop_.is_some(), "data makes the design a general loop");
}

#[test]
fn a_fitted_model_replaces_the_data_and_the_time_view_simulates() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Time;
    let mut h = harness(app);
    assert!(h.state_mut().load_frf("stage_pos_a.csv", &stage_csv()));
    h.run();
    // Measured data has no state space: the time view says to fit a model.
    assert!(has(&h, "Fit a model"), "the time view's message");
    assert!(matches!(h.state().store.time(), Some(Err(_))));
    open_tab(&mut h, "Results");
    assert!(has(&h, "not checked:"), "H_β says why it was not checked");
    open_tab(&mut h, "Loop");
    h.get_by_label("G block").click();
    h.run();
    assert!(has(&h, "The plant is measured: 'stage_pos_a', 1601 points"));
    h.get_by_label("Fit the data").click();
    h.run();
    let fit = h.state().state.plant_fit.clone().expect("a fit");
    assert_eq!(fit.order, 8);
    let r = fit.result.expect("the fit succeeds");
    assert!(r.max_error_db < 1.0 && r.max_error_deg < 5.0);
    assert!(has(&h, "order 8: max error"));
    h.get_by_label("Use the model").click();
    h.run();
    let d = design(&h);
    let plant = d.loop_.as_ref().expect("general").plant.factors.clone();
    assert!(matches!(plant.as_slice(), [FactorSpec::Ss { a, .. }] if a.len() == 8));
    assert_eq!(h.state().state.plant_variations.len(), 1, "the data stays");
    open_tab(&mut h, "HOSIDF Bode");
    let curves = h
        .state()
        .store
        .plant_curves()
        .expect("data beside the model");
    assert!(curves.model.is_some() && curves.data.len() == 1);
    assert!(has(&h, "G (model): the plant's model"));
    open_tab(&mut h, "Time responses");
    h.run();
    match h.state().store.time() {
        Some(Ok(t)) => assert!(!t.closed.signals.t.is_empty()),
        other => panic!("no simulation: {:?}", other.map(|r| r.as_ref().err())),
    }
    assert!(!has(&h, "Fit a model"));
    assert!(!has(&h, "measured data with no model"));
}

#[test]
fn a_link_never_drops_the_measured_data() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    let mut h = harness(app);
    assert!(h.state_mut().load_frf("stage_pos_a.csv", &stage_csv()));
    h.run();
    let shared = h.state().state.shared.clone();
    let why = resetlab::share::refusal(&shared).expect("no link for data");
    assert!(why.contains("the measured FRF is not in the link: save the design JSON instead"));
    h.get_by_label("Copy link").click();
    h.run();
    let notice = h.state().notice.clone().unwrap_or_default();
    assert!(
        notice.contains("the measured FRF is not in the link"),
        "{notice}"
    );
    // Too large for a link: refused too, with its size.
    let mut big = resetlab::state::SharedState::default();
    big.design.description = "x".repeat(resetlab::share::LINK_MAX_CHARS);
    let why = resetlab::share::refusal(&big).expect("too large");
    assert!(why.contains("too large for a link"), "{why}");
    // A fitted model is a link again (the variations are not in it, and the notice says so),
    // and reads back to the same design.
    h.get_by_label("Loop").click();
    h.run();
    h.get_by_label("G block").click();
    h.run();
    h.get_by_label("Fit the data").click();
    h.run();
    h.get_by_label("Use the model").click();
    h.run();
    let shared = h.state().state.shared.clone();
    assert!(resetlab::share::refusal(&shared).is_none());
    h.get_by_label("Copy link").click();
    h.run();
    let notice = h.state().notice.clone().unwrap_or_default();
    assert!(
        notice.contains("is not in the link (open its CSV again)"),
        "{notice}"
    );
    let back = resetlab::share::decode(&resetlab::share::encode(&shared)).expect("decodes");
    assert_eq!(back, shared);
}

#[test]
fn the_preset_menu_lists_the_general_loop_presets() {
    let mut h = harness(ResetLabApp::default());
    h.get_by_label("Preset").click();
    h.run();
    for name in [
        "set1-sosre",
        "toolbox-pid",
        "toolbox-cglp",
        "pci-stage",
        "shaped-ci-stage",
    ] {
        assert!(has(&h, name), "{name}");
    }
}

/// A file as eframe hands it over after a drop (native: read from its path).
#[derive(Debug)]
struct TestFile(std::path::PathBuf);

impl egui::DroppedFile for TestFile {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}
