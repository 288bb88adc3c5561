//! The dashboard and the closed-loop view through the UI (egui_kittest): the live time response
//! during a drag, cancellation of superseded runs, and the closed-loop curves against
//! independent truths (the open loop's own sensitivity, the paper's printed table, the core's
//! one-shot simulation).

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::jobs::Exec;
use resetlab::state::Tab;
use resetlab_core::presets::preset;
use resetlab_core::sim::{simulate_closed_loop, Reference, SimOptions};
use resetlab_core::units::{hz_to_rad_s, log_space};

/// One piece per frame: the smallest slice the browser can get.
const ONE_PIECE: Exec = Exec::Sliced { budget_s: 0.0 };

fn harness(preset: &str, tab: Option<Tab>, exec: Exec) -> Harness<'static, ResetLabApp> {
    let mut app = ResetLabApp::default();
    app.load_preset(preset);
    if let Some(tab) = tab {
        app.state.shared.tab = tab;
    }
    app.jobs.exec = exec;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.step();
    h
}

fn lambda(app: &ResetLabApp) -> f64 {
    match &app.state.shared.design.element {
        Some(resetlab_core::design::ElementSpec::Fosre { lambda, .. }) => *lambda,
        _ => panic!("not a FOSRE"),
    }
}

/// The app's e(t) equals the core's simulation of the same design run in one go.
fn assert_e_is_the_core_run(app: &ResetLabApp) {
    let d = app.store.live.live_data().expect("live data");
    assert!(d.done, "the live run did not finish");
    let built = app.state.shared.design.build().expect("builds");
    let sim = &app.state.shared.sim;
    let w = hz_to_rad_s(sim.freq_hz);
    let reference = Reference::sine(sim.amplitude, w).expect("reference");
    let mut opts = SimOptions::new(reference, sim.periods / sim.freq_hz, sim.law);
    opts.samples = 2000;
    opts.max_resets = 50_000;
    let r = simulate_closed_loop(&built, &opts).expect("simulates");
    assert_eq!(d.t.len(), r.signals.t.len());
    assert_eq!(d.resets_s.len(), r.signals.resets_s.len());
    for (a, b) in d.resets_s.iter().zip(&r.signals.resets_s) {
        assert!((a - b).abs() < 1e-12, "reset {a} vs {b}");
    }
    let scale = r.signals.e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in d.e.iter().zip(&r.signals.e) {
        assert!((a - b).abs() <= 1e-9 * scale, "e {a} vs {b}");
    }
}

#[test]
fn the_dashboard_is_the_view_on_start_with_every_panel() {
    let app = ResetLabApp::default();
    assert_eq!(app.state.shared.tab, Tab::Dashboard);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    assert!(h.query_by_label_contains("Error:").is_none());
    for label in ["Last row:", "normalised harmonics", "closed loop"] {
        assert!(
            h.query_all_by_label_contains(label).next().is_some(),
            "no {label}"
        );
    }
    // Inline (the default in tests): the live run is complete and is the core's run.
    assert_e_is_the_core_run(h.state());
}

#[test]
fn dragging_lambda_redraws_e_each_frame_and_cancels_superseded_runs() {
    for exec in [ONE_PIECE, Exec::Worker] {
        let mut h = harness("fig-fosre", Some(Tab::Dashboard), exec);
        h.run_steps(3);
        let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "λ");
        let r = slider.rect();
        let (y, x0) = (r.center().y, r.left() + 0.6 * r.width());
        let lambda0 = lambda(h.state());
        let starts0 = h.state().store.live.live_starts;
        h.hover_at(egui::pos2(x0, y));
        h.step();
        h.drag_at(egui::pos2(x0, y));
        h.step();
        // (λ, e drawn) per frame.
        let mut frames: Vec<(f64, Vec<f64>)> = Vec::new();
        for k in 1..=12 {
            h.hover_at(egui::pos2(x0 - 4.0 * k as f32, y));
            // The frame that moves λ edits the design; the next one restarts the run.
            h.step();
            h.step();
            // A worker delivers the newest run's first piece a few frames later (the pointer
            // still held, not moving).
            for _ in 0..2000 {
                if h.state().store.live.live_delivered() {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(2));
                h.step();
            }
            assert!(
                h.ctx.input(|i| i.pointer.any_down()),
                "the pointer was released"
            );
            let e = (h.state().store.live.live_data())
                .map(|d| d.e.clone())
                .unwrap_or_default();
            frames.push((lambda(h.state()), e));
        }
        // Every frame that moved λ drew a different e(t).
        let moved: Vec<bool> = frames.windows(2).map(|w| w[0].0 != w[1].0).collect();
        let redrawn = frames
            .windows(2)
            .filter(|w| w[0].0 != w[1].0 && w[0].1 != w[1].1);
        assert!(
            moved.iter().filter(|m| **m).count() >= 6,
            "{exec:?}: λ moved {moved:?}"
        );
        assert_eq!(
            redrawn.count(),
            moved.iter().filter(|m| **m).count(),
            "{exec:?}: a frame that moved λ drew the old e(t)"
        );
        let app = h.state();
        assert!(lambda(app) < lambda0 - 0.05, "{exec:?}: λ did not move");
        assert!(
            app.store.live.live_starts - starts0 >= 6,
            "{exec:?}: {} restarts",
            app.store.live.live_starts - starts0
        );
        h.drop_at(egui::pos2(x0 - 48.0, y));
        // Let the newest run finish; every superseded one was cancelled, none delivered.
        for _ in 0..20_000 {
            h.step();
            if !h.state().store.live.live_running() {
                break;
            }
            if exec == Exec::Worker {
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
        }
        let app = h.state();
        assert!(
            !app.store.live.live_running(),
            "{exec:?}: the run never ended"
        );
        assert!(
            app.store.live.live.cancelled() >= 5,
            "{exec:?}: {} cancelled",
            app.store.live.live.cancelled()
        );
        assert_e_is_the_core_run(app);
    }
}

#[test]
fn closed_loop_view_of_the_pid_loop_is_its_linear_sensitivity() {
    // A PID loop is linear: |S_1| = |S_∞| = |1/(1 + L)| from the open loop itself, and the
    // PID-loop curve (the paper's set-1 PID) is the same curve.
    let mut h = harness("set1-pid", Some(Tab::ClosedLoop), Exec::Inline);
    h.run();
    assert!(h.query_by_label_contains("Error:").is_none());
    let app = h.state();
    let Some(Ok(p)) = app.store.live.prediction() else {
        panic!("no prediction");
    };
    let built = preset("set1-pid").unwrap().build().unwrap();
    let w: Vec<f64> = p.f_hz.iter().map(|&f| hz_to_rad_s(f)).collect();
    let l = built.linear_open_loop(&w).unwrap();
    let pid = app.store.live.pid_db().expect("PID curve");
    let s1 = &p.s_db.iter().find(|(n, _)| *n == 1).expect("S_1").1;
    for k in 0..w.len() {
        let truth = -20.0 * (1.0 + l[k]).norm().log10();
        assert!((s1[k] - truth).abs() < 1e-6, "S_1 at {} Hz", p.f_hz[k]);
        assert!(
            (p.pseudo_db[k] - truth).abs() < 1e-6,
            "S_inf at {} Hz",
            p.f_hz[k]
        );
        assert!((pid[k] - truth).abs() < 1e-6, "PID at {} Hz", p.f_hz[k]);
    }
    assert!(
        p.bands.is_empty(),
        "a linear loop has two crossings everywhere"
    );
    // The simulated points: the linear loop's max|e| is |S| at each frequency (after settling).
    let sims = app.store.live.sim_points();
    assert_eq!(sims.len(), 20);
    let fs = log_space(0.2, 500.0, 20);
    for (s, f) in sims.iter().zip(&fs) {
        assert!((s.f_hz - f).abs() < 1e-12);
        let l = built.linear_open_loop(&[hz_to_rad_s(*f)]).unwrap()[0];
        let truth = -20.0 * (1.0 + l).norm().log10();
        let max = s.max_db.expect("simulated");
        assert!(
            (max - truth).abs() < 0.01,
            "max|e| at {f} Hz: {max} vs {truth}"
        );
        let rms = s.rms_db.expect("simulated");
        assert!(
            (rms - truth).abs() < 0.01,
            "RMS·√2 at {f} Hz: {rms} vs {truth}"
        );
        assert_eq!(s.resets_per_period, Some(0.0));
    }
}

#[test]
fn closed_loop_view_shows_the_papers_table_and_the_unreliable_band() {
    let mut h = harness("set1-fosre", Some(Tab::ClosedLoop), ONE_PIECE);
    h.step();
    h.step();
    let app = h.state();
    let Some(Ok(p)) = app.store.live.prediction() else {
        panic!("no prediction");
    };
    // The documented band of more than two crossings for this loop: about 9.4 to 64 Hz.
    assert_eq!(p.bands.len(), 1, "{:?}", p.bands);
    let (a, b, m) = p.bands[0];
    assert!(
        (8.5..10.5).contains(&a) && (58.0..70.0).contains(&b),
        "{a}..{b}"
    );
    assert!(m > 2);
    assert!(h.query_by_label_contains("simulating").is_some());
}

#[test]
fn slider_positions_for_the_browser_test() {
    // The browser test drags the sliders by position (egui draws no DOM): the default app at the
    // browser test's 1280×800 gives them (and a link to mutate), written where RESETLAB_SLIDERS_JSON
    // says.
    let app = ResetLabApp::default();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    let mut json = Vec::new();
    for (key, label) in [("lambda", "λ"), ("w_ra", "ω_rα (Hz)")] {
        let r = h
            .get_by_role_and_label(egui::accesskit::Role::Slider, label)
            .rect();
        // In the side panel, on screen, a usable width.
        assert!(
            r.left() >= 0.0 && r.right() < 640.0 && r.width() > 50.0,
            "{label}: {r:?}"
        );
        assert!(r.top() >= 0.0 && r.bottom() <= 800.0, "{label}: {r:?}");
        json.push(format!(
            "\"{key}\":{{\"x\":{},\"y\":{},\"w\":{}}}",
            r.left(),
            r.center().y,
            r.width()
        ));
    }
    // And the default state's link, which the browser test mutates and opens as the address.
    let link = resetlab::share::encode(&h.state().state.shared);
    assert!(resetlab::share::decode(&link).is_ok());
    json.push(format!("\"link\":\"{link}\""));
    if let Ok(path) = std::env::var("RESETLAB_SLIDERS_JSON") {
        std::fs::write(&path, format!("{{{}}}\n", json.join(","))).expect("writes the positions");
    }
}

/// The rect of a dashboard plot's data area (its accessible name), or of a splitter.
fn plot(h: &Harness<'_, ResetLabApp>, name: &str) -> egui::Rect {
    h.get_by_role_and_label(egui::accesskit::Role::Image, name)
        .rect()
}

/// A splitter's rect; `grab(r)` is a point on it away from where the row splitter crosses the
/// column splitter (its middle).
fn splitter(h: &Harness<'_, ResetLabApp>, name: &str) -> egui::Rect {
    h.get_by_role_and_label(egui::accesskit::Role::Splitter, name)
        .rect()
}

fn grab(r: egui::Rect) -> egui::Pos2 {
    if r.height() > r.width() {
        egui::pos2(r.center().x, r.top() + 0.25 * r.height())
    } else {
        egui::pos2(r.left() + 0.25 * r.width(), r.center().y)
    }
}

/// Press at `from`, move to `to` in two steps with the button held, release there.
fn drag(h: &mut Harness<'_, ResetLabApp>, from: egui::Pos2, to: egui::Pos2) {
    h.hover_at(from);
    h.step();
    h.drag_at(from);
    h.step();
    h.hover_at(from + 0.5 * (to - from));
    h.step();
    h.hover_at(to);
    h.step();
    h.drop_at(to);
    h.run();
}

const PLOTS: [&str; 5] = [
    "ψ plot",
    "HOSIDF plot",
    "e(t) plot",
    "state plot",
    "normalised harmonics plot",
];

#[test]
fn dashboard_splitters_resize_the_plots_and_clamp_at_the_minimum() {
    let app = ResetLabApp::default();
    // Frames 1/60 s apart (a double-click is two clicks within 0.3 s; one event per frame).
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    let rects = |h: &Harness<'_, ResetLabApp>| PLOTS.map(|n| plot(h, n));
    let r0 = rects(&h);
    // By default (1280×800) every plot is on screen, the columns equal, rows 1 and 2 equal.
    for (n, r) in PLOTS.iter().zip(&r0) {
        assert!(
            r.min.x >= 0.0 && r.max.x <= 1280.0 && r.max.y <= 800.0,
            "{n}: {r:?}"
        );
        assert!(r.width() > 100.0 && r.height() > 90.0, "{n}: {r:?}");
    }
    let [psi, hos, e, x, norm] = r0;
    assert!((psi.height() - e.height()).abs() < 0.5, "{psi:?} {e:?}");
    let col = splitter(&h, "Resize the columns");
    // Each column spans from its outer edge to the splitter (the y axis is on the left).
    let row_left = h.get_by_label("Last row:").rect().left();
    assert!(((col.left() - row_left) - (hos.right() - col.right())).abs() < 0.5);
    assert!((psi.right() - col.left()).abs() < 0.5 && (e.right() - col.left()).abs() < 0.5);

    // Drag the column splitter 60 points right: the left plots 60 wider, the right ones narrower.
    let d = 60.0;
    drag(&mut h, grab(col), grab(col) + egui::vec2(d, 0.0));
    let r1 = rects(&h);
    for (k, sign) in [(0, 1.0), (1, -1.0), (2, 1.0), (3, -1.0)] {
        let grown = r1[k].width() - r0[k].width();
        assert!((grown - sign * d).abs() < 1.0, "{}: {grown}", PLOTS[k]);
        assert!(
            (r1[k].height() - r0[k].height()).abs() < 0.5,
            "{}",
            PLOTS[k]
        );
    }
    assert!((splitter(&h, "Resize the columns").center().x - col.center().x - d).abs() < 0.5);
    // The split stays over the next frames (kept in memory), the pointer released.
    h.run_steps(5);
    assert_eq!(rects(&h), r1);

    // Far beyond the right minimum: the right column stops at 120 points (plot and axis).
    let col = splitter(&h, "Resize the columns");
    drag(&mut h, grab(col), egui::pos2(1275.0, grab(col).y));
    let col = splitter(&h, "Resize the columns");
    let right_w = plot(&h, "HOSIDF plot").right() - col.right();
    assert!((right_w - 120.0).abs() < 0.5, "right column {right_w}");
    assert!((plot(&h, "state plot").right() - col.right() - 120.0).abs() < 0.5);
    // And beyond the left one.
    drag(&mut h, grab(col), egui::pos2(2.0, grab(col).y));
    let col = splitter(&h, "Resize the columns");
    assert!(
        (col.left() - row_left - 120.0).abs() < 0.5,
        "left column {col:?}"
    );
    // Double-click: the equal split again.
    h.hover_at(grab(col));
    h.step();
    for pressed in [true, false, true, false] {
        h.event(egui::Event::PointerButton {
            pos: grab(col),
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
    }
    h.run();
    assert_eq!(rects(&h), r0);

    // Rows: 40 points down from the gap between rows 1 and 2: row 1 taller, row 2 lower, the
    // last row (and the widths) as they were.
    let gap_y = h.ctx.global_style().spacing.item_spacing.y;
    let rows = splitter(&h, "Resize rows 1 and 2");
    let d = 40.0;
    drag(&mut h, grab(rows), grab(rows) + egui::vec2(0.0, d));
    let r2 = rects(&h);
    for (k, grown) in [(0, d), (1, d), (2, -d), (3, -d), (4, 0.0)] {
        let dh = r2[k].height() - r0[k].height();
        assert!((dh - grown).abs() < 1.0, "{}: {dh}", PLOTS[k]);
        assert!((r2[k].width() - r0[k].width()).abs() < 0.5, "{}", PLOTS[k]);
    }
    assert!((r2[4].top() - norm.top()).abs() < 0.5);
    h.run_steps(5);
    assert_eq!(rects(&h), r2);
    // Far up: row 1 stops at 120 points (plot and x axis; its data area starts at the top).
    let rows = splitter(&h, "Resize rows 1 and 2");
    drag(&mut h, grab(rows), egui::pos2(grab(rows).x, 5.0));
    let rows = splitter(&h, "Resize rows 1 and 2");
    let row1_h = rows.center().y - 0.5 * gap_y - plot(&h, "ψ plot").top();
    assert!((row1_h - 120.0).abs() < 0.5, "row 1 {row1_h}");
    // The lower splitter down to the window's bottom: the last row keeps 120 points, row 1 too.
    let low = splitter(&h, "Resize row 2 and the last row");
    drag(&mut h, grab(low), egui::pos2(grab(low).x, 798.0));
    let rows = splitter(&h, "Resize rows 1 and 2");
    let row1_h = rows.center().y - 0.5 * gap_y - plot(&h, "ψ plot").top();
    assert!((row1_h - 120.0).abs() < 0.5, "row 1 {row1_h}");
    let last = plot(&h, "normalised harmonics plot");
    assert!(last.height() > 90.0 && last.bottom() <= 800.0, "{last:?}");
    let _ = (x, hos);
}
