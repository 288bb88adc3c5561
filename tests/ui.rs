//! UI tests with egui_kittest: sliders are driven by their labels, readouts are read back.

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::jobs::Exec;
use resetlab::state::Tab;
use resetlab::tasks::TuneState;

fn harness(app: ResetLabApp) -> Harness<'static, ResetLabApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    h
}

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
    for (name, _) in resetlab_core::presets::PRESETS {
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
        .analysis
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
fn share_link_restores_the_state_exactly_and_bad_links_explain() {
    let mut app = ResetLabApp::default();
    app.load_preset("set2-fosre");
    if let Some(resetlab_core::design::ElementSpec::Fosre { lambda, .. }) =
        &mut app.state.shared.design.element
    {
        *lambda = -0.35;
    }
    app.state.shared.tab = Tab::Normalised;
    app.state.shared.sim.freq_hz = 0.8;
    let fragment = resetlab::share::encode(&app.state.shared);
    assert!(
        fragment.starts_with("v1=") && fragment.len() < 2000,
        "{}",
        fragment.len()
    );
    let mut other = ResetLabApp::default();
    other.apply_fragment(&format!("#{fragment}"));
    assert_eq!(other.state.shared, app.state.shared);
    assert!(other.notice.is_none());
    for bad in ["#v1=%%%garbage", "#v9=abc", "#v1=eyJub3QiOiJhIGRlc2lnbiJ9"] {
        let mut b = ResetLabApp::default();
        b.load_preset("set1-sosre");
        b.apply_fragment(bad);
        assert!(
            b.notice.as_deref().unwrap_or("").contains("default preset"),
            "{bad}"
        );
        assert_eq!(b.state.shared.preset_name, "fig-fosre", "{bad}");
    }
}

#[test]
fn csv_export_has_units_and_finite_values() {
    let mut app = ResetLabApp::default();
    let _ = app.analysis();
    for tab in [Tab::Psi, Tab::Bode, Tab::Normalised] {
        app.state.shared.tab = tab;
        let csv = app.current_csv();
        let header = csv.lines().next().unwrap_or("");
        assert!(header.contains("(Hz)"), "{tab:?}: {header}");
        assert!(csv.lines().count() > 300, "{tab:?}");
        assert!(!csv.contains("NaN") && !csv.contains("inf"), "{tab:?}");
    }
}

#[test]
fn png_encoding_round_trips_an_image() {
    // The export path: an egui image → PNG bytes with the PNG signature and the right size.
    let img = egui::ColorImage::new([7, 5], vec![egui::Color32::from_rgb(10, 200, 30); 35]);
    let bytes = resetlab::export::encode_png(&img).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), (7, 5));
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

fn drop_file(h: &mut Harness<'static, ResetLabApp>, path: std::path::PathBuf) {
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(TestFile(path)));
    h.run();
}

#[test]
fn dropped_design_file_loads_and_bad_files_explain() {
    let dir = std::env::temp_dir().join(format!("resetlab-ui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A design in the CLI's schema, as `resetlab design --preset set2-sosre` would read it.
    let wanted = resetlab_core::presets::preset("set2-sosre").unwrap();
    let good = dir.join("set2.json");
    std::fs::write(&good, serde_json::to_string_pretty(&wanted).unwrap()).unwrap();
    let mut app = ResetLabApp::default();
    app.state.shared.tab = Tab::Results;
    let mut h = harness(app);
    drop_file(&mut h, good);
    assert_eq!(h.state().state.shared.design, wanted);
    assert_eq!(h.state().state.shared.preset_name, "loaded");
    assert!(h
        .query_all_by_label_contains("design loaded from set2.json")
        .next()
        .is_some());
    // The loaded SOSRE's ω_lb (= its ω_rα) is what Results shows.
    let w_ra = match &wanted.element {
        Some(resetlab_core::design::ElementSpec::Sosre { w_ra_hz, .. }) => *w_ra_hz,
        _ => panic!("not a SOSRE"),
    };
    assert!(h
        .query_all_by_label_contains(&format!("{w_ra:.4} Hz"))
        .next()
        .is_some());

    // Not JSON, a JSON that is not a design, a design that does not build, a missing file:
    // each names the file and leaves the design alone.
    let mut broken = serde_json::to_value(&wanted).unwrap();
    broken["controller"]["w_c_hz"] = serde_json::json!(-5.0);
    for (name, text) in [
        ("notes.json", "this is not json".to_string()),
        ("other.json", r#"{"hello": 1}"#.to_string()),
        ("broken.json", broken.to_string()),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        drop_file(&mut h, p);
        let notice = h.state().notice.clone().unwrap_or_default();
        assert!(
            notice.starts_with("Error: ") && notice.contains(name),
            "{notice}"
        );
        assert_eq!(
            h.state().state.shared.design,
            wanted,
            "{name} changed the design"
        );
    }
    drop_file(&mut h, dir.join("missing.json"));
    let notice = h.state().notice.clone().unwrap_or_default();
    assert!(notice.contains("could not read missing.json"), "{notice}");
    assert_eq!(h.state().state.shared.design, wanted);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn pasted_link_restores_the_shared_state() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-fosre");
    app.state.shared.tab = Tab::Bode;
    app.state.shared.sim.freq_hz = 3.5;
    let link = format!(
        "http://127.0.0.1:8765/#{}",
        resetlab::share::encode(&app.state.shared)
    );
    let mut other = ResetLabApp::default();
    other.load_text("pasted text", &link);
    assert_eq!(other.state.shared, app.state.shared);
    assert_eq!(
        other.notice.as_deref(),
        Some("state restored from pasted text")
    );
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
            if !h.state().jobs.sim.running() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
            h.step();
        }
        h.run_ok();
        assert!(
            !h.state().jobs.sim.running(),
            "the background run did not finish"
        );
        let t = h.state().analysis.time().expect("computed");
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
    match h.state().analysis.time() {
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
    assert_eq!(h.state().analysis.builds(), 1, "first frame");
    assert!(h.state().analysis.checks().is_some());
    let mut rms = shown_rms(&h);
    assert!(rms.is_finite());
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "ω_rα (Hz)");
    slider.focus();
    h.run();
    for k in 1..=3 {
        h.key_press(egui::Key::ArrowRight);
        h.run();
        assert_eq!(h.state().analysis.builds(), 1 + k, "slider change {k}");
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
        assert!(h.state().analysis.checks().is_some());
        assert!(!h.state().analysis.time_stale());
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
    assert_eq!(h.state().analysis.builds(), 4);
    assert!(shown_rms(&h) != rms);
}

// ---- Issue 11 (honest verdicts, input domain) and issue 16 (every view says what it shows) ----

use resetlab::analysis::{part_name, step_window};
use resetlab_core::design::{ElementSpec, HosidfOf};
use resetlab_core::stability::Verdict;

/// Every tab of the app.
const TABS: [Tab; 6] = [
    Tab::Psi,
    Tab::Bode,
    Tab::Normalised,
    Tab::Time,
    Tab::Results,
    Tab::Tune,
];

fn has(h: &Harness<'static, ResetLabApp>, text: &str) -> bool {
    h.query_all_by_label_contains(text).next().is_some()
}

#[test]
fn every_preset_on_every_tab_draws_without_error() {
    for (name, _) in resetlab_core::presets::PRESETS {
        let mut app = ResetLabApp::default();
        app.load_preset(name);
        for tab in TABS {
            app.state.shared.tab = tab;
            let h = harness(std::mem::take(&mut app));
            assert!(!has(&h, "Error:"), "{name} {tab:?}");
            // Each tab's own content is there (not only the tab bar).
            let marker = match tab {
                Tab::Psi => "ψ(ω) = arg X2/E",
                Tab::Bode => "HOSIDF: ",
                Tab::Normalised => "normalised harmonics of",
                Tab::Time => "Closed loop (exact hybrid simulation)",
                Tab::Results => "ω_lb (exact ψ)",
                Tab::Tune => "Run tuning",
                // Views added by others have their own tests.
                _ => "",
            };
            assert!(has(&h, marker), "{name} {tab:?}: no '{marker}'");
            app = h.into_state();
        }
    }
}

#[test]
fn link_with_an_extreme_frequency_is_refused_and_nothing_changes() {
    let mut src = ResetLabApp::default();
    src.load_preset("set1-sosre");
    for bad in [1e-80, 500.0, f64::MAX] {
        src.state.shared.sim.freq_hz = bad;
        let link = format!("http://x/#{}", resetlab::share::encode(&src.state.shared));
        let mut app = ResetLabApp::default();
        app.load_preset("set2-fosre");
        app.state.shared.sim.freq_hz = 3.0;
        let before = app.state.shared.clone();
        assert!(!app.load_text("pasted text", &link), "{bad}");
        let notice = app.notice.clone().unwrap_or_default();
        assert!(
            notice.starts_with("Error") && notice.contains("reference frequency"),
            "{bad}: {notice}"
        );
        assert_eq!(app.state.shared, before, "{bad}");
        // Opened as the page's fragment: the message, and the default state.
        let mut page = ResetLabApp::default();
        page.apply_fragment(&format!("#{}", resetlab::share::encode(&src.state.shared)));
        assert_eq!(page.state.shared, resetlab::state::SharedState::default());
        assert!(page
            .notice
            .unwrap_or_default()
            .contains("reference frequency"));
    }
}

#[test]
fn a_slider_shows_the_value_that_is_used() {
    use egui_kittest::kittest::NodeT as _;
    // A design from a file with ω_rα beyond the slider's usual 1000 Hz.
    let mut d = resetlab_core::presets::preset("set1-sosre").unwrap();
    if let Some(ElementSpec::Sosre { w_ra_hz, .. }) = &mut d.element {
        *w_ra_hz = 3000.0;
    }
    let mut app = ResetLabApp::default();
    assert!(app.load_text("pasted text", &serde_json::to_string(&d).unwrap()));
    let h = harness(app);
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "ω_rα (Hz)");
    let shown = slider.accesskit_node().numeric_value().expect("a value");
    assert!((shown - 3000.0).abs() < 1e-9, "slider shows {shown}");
}

#[test]
fn h_beta_not_checked_is_not_shown_as_fails() {
    let mut found = 0;
    for (name, _) in resetlab_core::presets::PRESETS {
        let d = resetlab_core::presets::preset(name).unwrap();
        let Ok(hb) = d.build().unwrap().h_beta() else {
            continue;
        };
        let mut app = ResetLabApp::default();
        app.load_preset(name);
        app.state.shared.tab = Tab::Results;
        let h = harness(app);
        let want = format!("{}: ", hb.verdict.label());
        assert!(has(&h, &want), "{name}: no '{want}'");
        if hb.verdict == Verdict::NotChecked {
            found += 1;
            assert!(!has(&h, "fails: "), "{name}: not checked shown as fails");
            assert!(has(&h, &hb.note), "{name}: the reason is not shown");
        }
    }
    assert!(found > 0, "no preset with two resetting states to check");
}

#[test]
fn a_stopped_run_shows_why_and_no_numbers() {
    // An unstable loop (k_p 100 times the rule's on a PID): the core stops the run.
    let mut app = ResetLabApp::default();
    app.load_preset("set1-pid");
    app.state.shared.design.controller.kp = Some(100.0);
    let opts = resetlab::analysis::closed_options(&app.state.shared.sim, false).unwrap();
    let b = app.state.shared.design.build().unwrap();
    let core = resetlab_core::sim::simulate_closed_loop(&b, &opts).unwrap();
    let why = core.stopped.clone().expect("the core stops this run");
    assert!(core.steady_state.is_none());
    app.state.shared.tab = Tab::Results;
    let h = harness(app);
    assert!(has(&h, &why), "the reason is not shown");
    assert!(has(&h, "no steady-state metrics"));
    assert!(
        !has(&h, "steady-state RMS of e"),
        "a stopped run shows an RMS"
    );
}

#[test]
fn an_unstable_loop_is_a_message_not_a_blank_plot() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-pid");
    app.state.shared.design.controller.kp = Some(100.0);
    let b = app.state.shared.design.build().unwrap();
    // Independent truth: the base-linear loop has a right-half-plane pole.
    let poles = b.base_linear_closed_loop().unwrap().poles().unwrap();
    assert!(poles.iter().any(|p| p.re > 0.0));
    app.state.shared.tab = Tab::Time;
    let h = harness(app);
    assert!(has(&h, "Unstable loop"), "no message for the unstable loop");
    let t = h.state().analysis.time().unwrap().as_ref().unwrap();
    assert!(t.closed.steady_state.is_none());
    assert!(t.closed.unstable_pole.is_some());
}

#[test]
fn two_reset_verdict_is_shown_beside_the_numbers() {
    let mut app = ResetLabApp::default();
    app.load_preset("set2-sosre");
    app.state.shared.sim.freq_hz = 0.5;
    app.state.shared.sim.law = resetlab_core::sim::ResetLaw::TwoReset;
    app.state.shared.tab = Tab::Results;
    let h = harness(app);
    let t = h.state().analysis.time().unwrap().as_ref().unwrap();
    let tr = t.closed.two_reset.clone().expect("a two-reset report");
    let verdict = if tr.valid { "valid; " } else { "INVALID" };
    assert!(has(&h, verdict));
    assert!(has(&h, &format!("{} root(s)", tr.roots)));
    assert!(has(&h, &tr.rule));
    let ss = t.closed.steady_state.as_ref().unwrap();
    assert!(has(
        &h,
        if ss.periodic {
            "periodic ("
        } else {
            "NOT periodic"
        }
    ));
}

/// The normalised open loop from the element's HOSIDF and the tail, computed here.
fn open_loop_ratio_db(b: &resetlab_core::design::BuiltDesign, f_hz: f64, n: usize) -> f64 {
    let w = resetlab_core::units::hz_to_rad_s(f_hz);
    let el = b.element.as_ref().unwrap();
    let h = resetlab_core::hosidf::hosidf(el, &[w], &[1, n]).unwrap();
    let g1 = h.harmonic(1).unwrap().values[0] * b.tail_freq_response(w);
    let gn = h.harmonic(n).unwrap().values[0] * b.tail_freq_response(n as f64 * w);
    20.0 * (gn.norm() / g1.norm()).log10()
}

#[test]
fn every_view_names_what_it_computed_for_every_preset_and_part() {
    for (name, _) in resetlab_core::presets::PRESETS {
        for of in [HosidfOf::Element, HosidfOf::Cglp, HosidfOf::OpenLoop] {
            let mut app = ResetLabApp::default();
            app.load_preset(name);
            app.state.shared.of = of;
            app.state.shared.norm_of = of;
            for tab in [Tab::Bode, Tab::Normalised] {
                app.state.shared.tab = tab;
                let h = harness(std::mem::take(&mut app));
                app = h.into_state();
                let a = app.analysis().clone().unwrap();
                let (labels, used) = match tab {
                    Tab::Bode => (a.bode_labels(), a.of_used),
                    _ => (a.normalised_labels(), a.normalised_of),
                };
                // The labels are of the part computed, which is the part asked for unless the
                // design lacks it (no lead: the element; no element: the linear open loop).
                let b = app.state.shared.design.build().unwrap();
                let expect = match (b.element.is_some(), b.lead.is_some(), of) {
                    (false, _, _) => HosidfOf::OpenLoop,
                    (true, false, HosidfOf::Cglp) => HosidfOf::Element,
                    _ => of,
                };
                assert_eq!(used, expect, "{name} {of:?} {tab:?}");
                assert_eq!(labels.part, part_name(expect).0);
                let csv = app.current_csv();
                let header = csv.lines().next().unwrap_or_default();
                let h = harness(std::mem::take(&mut app));
                match tab {
                    Tab::Bode => {
                        assert!(header.contains(&labels.title), "{name}: {header}");
                        assert!(has(&h, &labels.title), "{name} {of:?}: title");
                    }
                    _ => {
                        assert!(header.contains(&labels.ratio_axis()), "{header}");
                        assert!(header.contains(labels.part), "{header}");
                        if b.element.is_some() {
                            assert!(has(&h, &format!("of the {}", labels.part)));
                        }
                    }
                }
                app = h.into_state();
                // The open loop's normalised third harmonic against its independent product.
                if tab == Tab::Normalised && used == HosidfOf::OpenLoop && b.element.is_some() {
                    let k = 200;
                    let (n3, v3) = &a.normalised_db[0];
                    assert_eq!(*n3, 3);
                    let want = open_loop_ratio_db(&b, a.f_hz[k], 3);
                    assert!((v3[k] - want).abs() < 1e-6, "{name}: {} vs {want}", v3[k]);
                    let row = format!("{} (dB),{:e},", labels.ratio(3), a.f_hz[k]);
                    assert!(csv.contains(&row), "{name}: CSV lacks {row}");
                }
            }
        }
    }
}

#[test]
fn the_normalised_view_shows_the_open_loop_by_default() {
    let app = ResetLabApp::default();
    assert_eq!(app.state.shared.norm_of, HosidfOf::OpenLoop);
    let mut app = app;
    app.state.shared.tab = Tab::Normalised;
    let h = harness(app);
    assert!(has(&h, "|L_n|/|L_1| of the open loop"));
}

/// A design whose α rule has no solution: a resonant SOSRE whose |G₁| exceeds 1 at ω_c.
fn alpha_infeasible() -> resetlab_core::design::Design {
    for beta in [0.05, 0.1, 0.2] {
        let mut d = resetlab_core::presets::preset("set1-sosre").unwrap();
        if let Some(ElementSpec::Sosre {
            w_ra_hz, beta: b, ..
        }) = &mut d.element
        {
            *b = beta;
            d.controller.w_c_hz = *w_ra_hz;
        }
        if let Err(e) = d.build() {
            if e.to_string().contains("α rule") {
                return d;
            }
        }
    }
    panic!("no α-infeasible design found");
}

#[test]
fn with_the_alpha_rule_infeasible_psi_and_the_element_still_draw() {
    use egui_kittest::kittest::NodeT as _;
    let d = alpha_infeasible();
    let el = d.build_element_only().unwrap();
    let mut app = ResetLabApp::default();
    assert!(!app.load_text("pasted text", &serde_json::to_string(&d).unwrap()));
    // Loading refuses it (the design does not build); set it as a slider would.
    app.notice = None;
    app.state.shared.design = d.clone();
    app.invalidate();
    app.state.shared.tab = Tab::Psi;
    let mut h = harness(app);
    let a = h
        .state_mut()
        .analysis()
        .clone()
        .expect("the element's views draw");
    // ψ: the core's exact ψ of the element alone.
    let w = resetlab_core::units::hz_list_to_rad_s(&a.f_hz);
    let psi =
        resetlab_core::psi::psi_response(&el, &w, resetlab_core::psi::PsiMethod::Exact).unwrap();
    assert_eq!(a.psi_exact_deg.len(), w.len());
    for (k, p) in psi.psi.iter().enumerate() {
        assert!((a.psi_exact_deg[k] - p.to_degrees()).abs() < 1e-9);
    }
    assert!(has(&h, "ψ(ω) = arg X2/E"));
    assert!(!has(&h, "Error:"));
    // The Bode view of the CgLp and the Results tab name the α rule.
    for tab in [Tab::Bode, Tab::Results, Tab::Time] {
        h.state_mut().state.shared.tab = tab;
        h.run();
        assert!(has(&h, "α rule"), "{tab:?} does not name the α rule");
    }
    // The element's HOSIDF still draws.
    h.state_mut().state.shared.of = HosidfOf::Element;
    h.state_mut().invalidate();
    h.state_mut().state.shared.tab = Tab::Bode;
    h.run();
    let a = h.state_mut().analysis().clone().unwrap();
    assert!(a.harmonics_error.is_none() && a.harmonics.len() == 4);
    let errors: Vec<String> = h
        .query_all_by_label_contains("Error:")
        .filter_map(|n| n.accesskit_node().label())
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
}

#[test]
fn step_window_follows_the_design_and_the_law() {
    for name in ["set1-sosre", "set2-fosre", "set1-pid"] {
        let mut app = ResetLabApp::default();
        app.load_preset(name);
        app.state.shared.sim.law = resetlab_core::sim::ResetLaw::Dwell { tau_s: 0.001 };
        app.state.shared.tab = Tab::Time;
        let h = harness(app);
        let b = h.state().state.shared.design.build().unwrap();
        let t = h.state().analysis.time().unwrap().as_ref().unwrap();
        // Five 2 % settling times of the slowest base-linear pole, within the bounds.
        let poles = b.base_linear_closed_loop().unwrap().poles().unwrap();
        let slowest = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        let want = (5.0 * 4.0 / -slowest).clamp(2e-3, 2.0);
        let end = t.step.t.last().copied().unwrap();
        // The last sample is at the end, or one sample of 2000 short of it.
        assert!(
            end <= want * (1.0 + 1e-12) && end >= want * (1.0 - 1e-3),
            "{name}: {end} vs {want}"
        );
        let law = if b.element.is_some() {
            "dwell:0.001"
        } else {
            "exact"
        };
        assert_eq!(t.step.law, law, "{name}");
        assert_eq!(
            step_window(&b, resetlab_core::sim::ResetLaw::TwoReset).law,
            resetlab_core::sim::ResetLaw::Exact
        );
    }
}

#[test]
fn the_element_state_plot_has_its_resets_input_and_output() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Time;
    let h = harness(app);
    let t = h.state().analysis.time().unwrap().as_ref().unwrap();
    let o = t.orbit.as_ref().expect("the element's orbit");
    // The element alone under e = sin ωt, exact orbit: two resets per period, at e = 0.
    assert_eq!(o.resets_s.len(), 2);
    let w = resetlab_core::units::hz_to_rad_s(h.state().state.shared.sim.freq_hz);
    for &tr in &o.resets_s {
        assert!(
            (w * tr).sin().abs() < 1e-6,
            "reset at e = {}",
            (w * tr).sin()
        );
    }
    assert_eq!(o.e.len(), o.u.len());
    assert!(has(&h, "its input, output and x2 with its resets"));
}

#[test]
fn copy_link_natively_gives_a_line_that_restores_the_state() {
    let mut app = ResetLabApp::default();
    app.load_preset("set2-sosre");
    app.state.shared.sim.freq_hz = 0.7;
    if std::env::var(resetlab::platform::WEB_URL_VAR).is_ok() {
        return; // configured by the caller: the link form is theirs
    }
    let text = resetlab::export::link_text(&app.state.shared);
    let line = text.strip_prefix("RESETLAB_STATE='").expect(&text);
    let fragment = line.strip_suffix('\'').expect(line);
    let mut other = ResetLabApp::default();
    other.apply_fragment(fragment);
    assert_eq!(other.state.shared, app.state.shared);
    assert!(!text.contains("resetlab://"));
}

#[test]
fn save_buttons_write_where_asked() {
    let dir = std::env::temp_dir().join(format!("resetlab-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The dialog-free path for scripts (the dialog itself needs a desktop).
    std::env::set_var(resetlab::platform::SAVE_DIR_VAR, &dir);
    let mut app = ResetLabApp::default();
    app.load_preset("set1-fosre");
    app.state.shared.tab = Tab::Normalised;
    let mut h = harness(app);
    h.get_by_label("Save design JSON").click();
    h.run();
    let saved: resetlab_core::design::Design =
        serde_json::from_str(&std::fs::read_to_string(dir.join("resetlab-design.json")).unwrap())
            .unwrap();
    assert_eq!(saved, h.state().state.shared.design);
    h.get_by_label("Export CSV").click();
    h.run();
    let csv = std::fs::read_to_string(dir.join("resetlab-normalised.csv")).unwrap();
    assert_eq!(csv, h.state_mut().current_csv());
    std::env::remove_var(resetlab::platform::SAVE_DIR_VAR);
    std::fs::remove_dir_all(&dir).ok();
}
