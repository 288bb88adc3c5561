//! UI tests (egui_kittest) of what goes in and out of the app: share links (exact round trip,
//! bad and extreme links refused with a message), pasted links, dropped design files, CSV and PNG
//! export, "Copy link" and the save buttons.

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::state::Tab;

mod common;

use common::harness;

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
