//! The Map view (egui_kittest and its job): a 1 × 1 map is the current design, a refining map
//! only ever shows values of the final map, a cell's design has the axis values, the settings
//! survive a link, the view draws for a general loop and a paper preset, failed cells say why.

use std::time::Instant;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::jobs::{Step, Work};
use resetlab::map_settings::MapSettings;
use resetlab::state::{SharedState, Tab};
use resetlab::tasks::map::{cell_design, plan, MapSnapshot, MapWork, Pace};
use resetlab_core::map::{get_param, param_names, Map};
use resetlab_core::presets::preset;

mod common;

use common::harness;

fn app_on(preset_name: &str, map: Option<MapSettings>) -> Harness<'static, ResetLabApp> {
    let mut app = ResetLabApp::default();
    app.load_preset(preset_name);
    app.state.shared.tab = Tab::Map;
    if let Some(m) = map {
        app.state.shared.map = m;
    }
    harness(app)
}

fn shared_on(preset_name: &str) -> SharedState {
    SharedState {
        preset_name: preset_name.into(),
        design: preset(preset_name).unwrap(),
        ..SharedState::default()
    }
}

fn resolution(shared: &SharedState, n: usize) -> MapSettings {
    let mut m = shared.map.resolved(&shared.design);
    m.x.n = n;
    m.y.n = n;
    m
}

/// The map of `shared`, computed cell by cell, with every snapshot on the way.
fn stepped(shared: &SharedState, cells: u64) -> (Vec<MapSnapshot>, MapSnapshot) {
    let mut work = MapWork::new(plan(shared).unwrap(), Pace::Cells(cells), 1);
    let mut snaps = Vec::new();
    loop {
        match work.step() {
            Step::Running(s) => snaps.push((*s).clone()),
            Step::Done(s) => return (snaps, (*s).clone()),
        }
    }
}

fn bits(m: &Map, i: usize, j: usize) -> Option<Result<u64, String>> {
    m.get(i, j)
        .map(|c| c.as_ref().map(|v| v.to_bits()).map_err(Clone::clone))
}

#[test]
fn a_one_by_one_map_is_the_current_design_bit_for_bit() {
    for name in ["set1-fosre", "toolbox-aggressive-cs"] {
        let mut shared = shared_on(name);
        shared.map = resolution(&shared, 1);
        let p = plan(&shared).unwrap();
        let (_, done) = stepped(&shared, 1);
        let want = p.spec().metric.eval(&shared.design).map(f64::to_bits);
        let got = done.map.get(0, 0).unwrap().as_ref().map(|v| v.to_bits());
        assert_eq!(got.ok(), want.ok(), "{name}");
        // The cell's design is the design itself.
        assert_eq!(cell_design(&shared, 0, 0).unwrap(), shared.design, "{name}");
        // And the app shows that map.
        let h = app_on(name, Some(shared.map.clone()));
        let snap = h.state().store.map.latest().expect("a map").clone();
        assert_eq!(bits(&snap.map, 0, 0), bits(&done.map, 0, 0), "{name}: app");
    }
}

#[test]
fn a_refining_map_only_shows_values_of_the_final_map() {
    let mut shared = shared_on("set1-fosre");
    shared.map = resolution(&shared, 16);
    let (snaps, done) = stepped(&shared, 7);
    assert!(done.map.is_complete());
    assert!(snaps.len() > 5);
    let (nx, ny) = (done.map.xs.len(), done.map.ys.len());
    let mut coarse_seen = false;
    for s in &snaps {
        for j in 0..ny {
            for i in 0..nx {
                if let Some(((ci, cj), c)) = s.map.shown(i, j) {
                    let c = c.as_ref().map(|v| v.to_bits()).map_err(Clone::clone);
                    // The value shown is the final map's at the cell it came from.
                    assert_eq!(Some(c), bits(&done.map, ci, cj));
                    coarse_seen |= (ci, cj) != (i, j);
                }
            }
        }
    }
    assert!(coarse_seen, "blocks were shown while refining");
    // The parallel path gives the same numbers.
    let mut par = MapWork::new(plan(&shared).unwrap(), Pace::Parallel(13), 2);
    let par = loop {
        if let Step::Done(s) = par.step() {
            break s;
        }
    };
    assert_eq!(par.map, done.map);
}

#[test]
fn a_cells_design_has_the_axis_values() {
    for name in ["set1-fosre", "toolbox-aggressive-cs"] {
        let mut shared = shared_on(name);
        shared.map = resolution(&shared, 8);
        let p = plan(&shared).unwrap();
        let spec = p.spec();
        for (i, j) in [(0, 0), (3, 5), (7, 7)] {
            let d = cell_design(&shared, i, j).unwrap();
            assert_eq!(
                get_param(&d, &spec.x.param).unwrap(),
                Some(p.xs()[i]),
                "{name}"
            );
            assert_eq!(
                get_param(&d, &spec.y.param).unwrap(),
                Some(p.ys()[j]),
                "{name}"
            );
        }
        assert!(cell_design(&shared, 8, 0).is_err());
    }
}

#[test]
fn the_map_settings_survive_a_link_and_old_links_read() {
    let mut shared = shared_on("set1-fosre");
    let mut m = resolution(&shared, 16);
    m.metric = "sigma2_percent".into();
    m.freq_hz = 123.5;
    m.band = true;
    m.levels = vec![1.0, 2.5];
    m.y.log = false;
    shared.map = m;
    shared.tab = Tab::Map;
    let back = resetlab::share::decode(&resetlab::share::encode(&shared)).unwrap();
    assert_eq!(back, shared);
    // A state without the map (as links made before it) reads with the defaults.
    let mut json: serde_json::Value = serde_json::to_value(&shared).unwrap();
    json.as_object_mut().unwrap().remove("map");
    json["tab"] = "Bode".into();
    let old: SharedState = serde_json::from_value(json).unwrap();
    assert_eq!(old.map, MapSettings::default());
}

#[test]
fn the_view_draws_for_a_general_loop_and_a_paper_preset() {
    for name in ["toolbox-aggressive-cs", "set1-fosre"] {
        let mut h = app_on(name, None);
        h.run();
        assert!(h.query_by_label("Map").is_some(), "{name}: the tab");
        let snap = h.state().store.map.latest().expect("a map").clone();
        assert!(snap.map.is_complete(), "{name}");
        assert_eq!(snap.map.xs.len(), 32);
        // The first two parameters that have a value on the design.
        let d = &h.state().state.shared.design;
        let names: Vec<String> = param_names(d)
            .into_iter()
            .filter(|n| get_param(d, n).unwrap().is_some())
            .collect();
        assert_eq!(snap.spec.x.param, names[0]);
        assert_eq!(snap.spec.y.param, names[1]);
        assert_eq!(snap.spec.metric.kind.name(), "phase_margin_deg");
        let csv = h.state_mut().current_csv();
        assert!(csv.starts_with(&format!(
            "{},{},phase_margin_deg (deg),reason",
            names[0], names[1]
        )));
        assert_eq!(csv.lines().count(), 1 + 32 * 32, "{name}");
    }
}

#[test]
fn a_failed_cell_says_why() {
    let shared = shared_on("set1-fosre");
    let mut m = resolution(&shared, 8);
    // A corner frequency through zero: the cells below it do not build.
    m.y.lo = -5.0;
    m.y.hi = 5.0;
    m.y.log = false;
    let mut h = app_on("set1-fosre", Some(m));
    let snap = h.state().store.map.latest().expect("a map").clone();
    let (i, j) = (0..8)
        .flat_map(|j| (0..8).map(move |i| (i, j)))
        .find(|&(i, j)| matches!(snap.map.get(i, j), Some(Err(_))))
        .expect("a failed cell");
    let text = snap.readout(i, j).unwrap();
    assert!(text.contains("no value: "), "{text}");
    assert!(h.query_by_label_contains("cells without a value").is_some());
    let why = snap.map.get(i, j).unwrap().as_ref().unwrap_err().clone();
    let csv = h.state_mut().current_csv();
    assert!(
        csv.contains(&format!(",,\"{}\"", why.replace('"', "'"))),
        "{csv}"
    );
}

/// The native figures of the report: the time to the first complete coarse lattice and to the
/// final 32 × 32 and 64 × 64 phase-margin maps on every core (printed; `--nocapture`).
#[test]
fn native_map_timings() {
    for n in [32, 64] {
        let mut shared = shared_on("set1-fosre");
        shared.map = resolution(&shared, n);
        let pace = MapWork::pace_for(resetlab::jobs::Exec::Worker, false);
        let mut work = MapWork::new(plan(&shared).unwrap(), pace, 1);
        let t0 = Instant::now();
        let mut first_coarse = None;
        let done = loop {
            match work.step() {
                Step::Running(s) => {
                    if first_coarse.is_none() && s.progress.stride.is_some() {
                        first_coarse =
                            Some((t0.elapsed(), s.progress.stride, s.progress.cells_done));
                    }
                }
                Step::Done(s) => break s,
            }
        };
        let total = t0.elapsed();
        println!(
            "map {n}×{n} phase margin (set1-fosre, {:?}): first complete lattice {:?}, final {total:?} ({} cells)",
            pace, first_coarse, done.progress.cells_total
        );
    }
}

#[test]
fn map_links_for_the_browser_test() {
    // The browser test's maps as links (written where RESETLAB_MAP_LINKS_JSON says): a 16 × 16
    // phase-margin map of set1-fosre over γ × ω_rα (computed by the workers and by the page's
    // slices: the same fingerprint), and the 64 × 64 pseudo-sensitivity map at 200 frequencies
    // (0.1 … 100 Hz, the peak) with 15 harmonics, the benchmark.
    let mut shared = shared_on("set1-fosre");
    shared.tab = Tab::Map;
    let mut m = shared.map.resolved(&shared.design);
    m.x.param = "gamma".into();
    (m.x.lo, m.x.hi, m.x.log) = (-0.6, 0.9, false);
    m.y.param = "w_ra_hz".into();
    (m.y.lo, m.y.hi, m.y.log) = (0.5, 8.0, true);
    (m.x.n, m.y.n) = (16, 16);
    m.metric = "phase_margin_deg".into();
    shared.map = m.clone();
    assert!(plan(&shared).is_ok());
    let small = resetlab::share::encode(&shared);
    (m.x.n, m.y.n) = (64, 64);
    m.metric = "pseudo_sensitivity".into();
    m.band = true;
    (m.band_lo_hz, m.band_hi_hz, m.band_points) = (0.1, 100.0, 200);
    shared.map = m;
    let p = plan(&shared).unwrap();
    assert_eq!(p.len(), 4096);
    let bench = resetlab::share::encode(&shared);
    if let Ok(path) = std::env::var("RESETLAB_MAP_LINKS_JSON") {
        std::fs::write(
            &path,
            format!("{{\"small\":\"{small}\",\"bench\":\"{bench}\"}}\n"),
        )
        .expect("writes the links");
    }
}
