//! Frame times of the app while a slider is dragged (release build, egui_kittest harness: UI
//! layout plus every recomputation, without GPU painting).
//! Run: `cargo bench -p resetlab --bench frames`.

use std::time::Instant;

use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::jobs::Exec;
use resetlab::state::Tab;
use resetlab_core::design::ElementSpec;

fn drag_w_ra(tab: Tab, preset: &str) -> (f64, f64) {
    let mut app = ResetLabApp::default();
    app.load_preset(preset);
    app.state.shared.tab = tab;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    let mut times = Vec::new();
    for k in 0..60 {
        // What a drag does each frame: move ω_rα, redraw.
        let f = 1.0 + 0.05 * k as f64;
        {
            let app = h.state_mut();
            if let Some(ElementSpec::Fosre { w_ra_hz, .. } | ElementSpec::Sosre { w_ra_hz, .. }) =
                &mut app.state.shared.design.element
            {
                *w_ra_hz = f;
            }
        }
        let t0 = Instant::now();
        h.step();
        times.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(|a, b| a.total_cmp(b));
    (times[times.len() / 2], times[times.len() - 1])
}

fn main() {
    for (tab, name) in [
        (Tab::Psi, "psi"),
        (Tab::Bode, "HOSIDF Bode"),
        (Tab::Normalised, "normalised"),
        (
            Tab::Results,
            "results (every frame a release: simulations + stability checks rerun)",
        ),
    ] {
        let (med, max) = drag_w_ra(tab, "fig-fosre");
        println!(
            "frame while dragging ω_rα, fig-fosre, tab {name}: median {med:.2} ms, max {max:.2} ms"
        );
    }
    // Releasing a slider on the time tab recomputes the simulations once (off the drag path).
    let design = resetlab_core::presets::preset("set1-fosre").expect("preset");
    let built = std::sync::Arc::new(design.build().expect("builds"));
    let settings = resetlab::state::SimSettings::default();
    let t0 = Instant::now();
    let r = resetlab::analysis::simulate(built, &settings).expect("simulate");
    println!(
        "time responses on release, set1-fosre (exact law, 6 periods at 2 Hz, {} resets, + step + orbit): {:.1} ms",
        r.closed.signals.resets_s.len(),
        t0.elapsed().as_secs_f64() * 1e3
    );
    long_run_in_background();
    sliced_jobs();
    for tab in [Tab::Dashboard, Tab::Psi, Tab::Bode, Tab::Time, Tab::Results] {
        paint_load(tab);
    }
    for closed_loop in [false, true] {
        let (med, max, starts) = drag_dashboard(closed_loop);
        println!(
            "frame while dragging ω_rα, fig-fosre, dashboard ({}), live e(t) in the browser's slices: median {med:.2} ms, max {max:.2} ms ({starts} live runs started)",
            if closed_loop { "last row: closed-loop prediction, 300 frequencies × 15 harmonics per frame" } else { "last row: normalised harmonics" }
        );
    }
}

/// The dashboard during a drag, as the browser runs it: the live run in time slices restarted
/// by every frame's new ω_rα, the ψ/HOSIDF sweeps and (optionally) the closed-loop prediction.
fn drag_dashboard(closed_loop: bool) -> (f64, f64, usize) {
    let mut app = ResetLabApp::default();
    app.load_preset("fig-fosre");
    app.state.shared.tab = Tab::Dashboard;
    app.jobs.exec = resetlab::platform::default_exec_web();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.ctx
        .data_mut(|d| d.insert_temp(egui::Id::unique("dashboard-extra-closed-loop"), closed_loop));
    h.run_steps(5);
    let starts0 = h.state().store.live.live_starts;
    let mut times = Vec::new();
    for k in 0..60 {
        let f = 2.0 + 0.03 * k as f64;
        {
            let app = h.state_mut();
            if let Some(ElementSpec::Fosre { w_ra_hz, .. }) = &mut app.state.shared.design.element {
                *w_ra_hz = f;
            }
        }
        let t0 = Instant::now();
        h.step();
        times.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let (med, max) = median_max(times);
    (med, max, h.state().store.live.live_starts - starts0)
}

/// What one frame gives the GPU to draw (in the browser a software rasteriser pays for every
/// triangle and every covered pixel): meshes, vertices, triangles, and the heaviest clip areas.
fn paint_load(tab: Tab) {
    let mut app = ResetLabApp::default();
    app.load_preset("fig-fosre");
    app.state.shared.tab = tab;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    // Let the first live or background run finish and draw.
    for _ in 0..40 {
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    h.step();
    let out = h.output().clone();
    let prims = h.ctx.tessellate(out.shapes, out.pixels_per_point);
    let mut by_clip: Vec<(String, usize)> = Vec::new();
    let (mut vertices, mut indices, mut area) = (0usize, 0usize, 0.0f64);
    for p in &prims {
        if let egui::epaint::Primitive::Mesh(m) = &p.primitive {
            vertices += m.vertices.len();
            indices += m.indices.len();
            let mut mesh_area = 0.0;
            for t in m.indices.chunks_exact(3) {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| m.vertices[i as usize].pos);
                mesh_area += 0.5 * ((b - a).x * (c - a).y - (b - a).y * (c - a).x).abs() as f64;
            }
            area += mesh_area;
            if std::env::var_os("RESETLAB_PAINT_DETAIL").is_some() {
                let bbox =
                    egui::Rect::from_points(&m.vertices.iter().map(|v| v.pos).collect::<Vec<_>>());
                println!(
                    "  mesh in {:?} (vertices in {bbox:?}): {} triangles, {:.3}× the window",
                    p.clip_rect,
                    m.indices.len() / 3,
                    mesh_area / (1280.0 * 800.0)
                );
            }
            let r = p.clip_rect;
            let key = format!(
                "clip {:.0}×{:.0} at ({:.0},{:.0})",
                r.width().min(9999.0),
                r.height().min(9999.0),
                r.min.x.max(-1.0),
                r.min.y.max(-1.0)
            );
            match by_clip.iter_mut().find(|(k, _)| *k == key) {
                Some((_, n)) => *n += m.indices.len() / 3,
                None => by_clip.push((key, m.indices.len() / 3)),
            }
        }
    }
    by_clip.sort_by_key(|c| std::cmp::Reverse(c.1));
    let top: Vec<String> = by_clip
        .iter()
        .take(4)
        .map(|(k, n)| format!("{k}: {n}"))
        .collect();
    println!(
        "paint load, tab {tab:?}, 1280×800: {} meshes, {vertices} vertices, {} triangles covering {:.2}× the window; heaviest: {}",
        prims.len(),
        indices / 3,
        area / (1280.0 * 800.0),
        top.join("; ")
    );
}

/// Median and maximum of frame times (ms).
fn median_max(mut times: Vec<f64>) -> (f64, f64) {
    times.sort_by(|a, b| a.total_cmp(b));
    (times[times.len() / 2], times[times.len() - 1])
}

/// The browser's way natively: a long simulation, the paper table, the tuner and the peak
/// search in time slices (the web app's budget per frame). The longest frame is about the
/// budget plus the longest piece.
fn sliced_jobs() {
    type Start = fn(&mut ResetLabApp, &egui::Context);
    type Busy = fn(&ResetLabApp) -> bool;
    let runs: [(&str, &str, Tab, Start, Busy); 4] = [
        (
            "long run set1-fosre (50 periods at 0.5 Hz, exact law), simulation pieces per frame",
            "set1-fosre",
            Tab::Time,
            |a, _| {
                a.state.shared.sim.freq_hz = 0.5;
                a.state.shared.sim.periods = 50.0;
            },
            |a| a.store.sim.running(),
        ),
        (
            "paper table set 1 (exact law), whole rows per frame",
            "set1-sosre",
            Tab::Results,
            |a, ctx| a.jobs.run_table(1, a.state.shared.sim.law, ctx),
            |a| a.jobs.table.running(),
        ),
        (
            "tuning set1-fosre (45°), tuner steps per frame",
            "set1-fosre",
            Tab::Tune,
            |a, ctx| {
                let d = a.state.shared.design.clone();
                a.jobs.run_tuning(d, &a.state.tune_inputs.clone(), ctx);
            },
            |a| a.jobs.tune.running(),
        ),
        (
            "3rd-harmonic peak set1-sosre (one piece)",
            "set1-sosre",
            Tab::Tune,
            |a, ctx| a.jobs.locate_peak(a.state.shared.design.clone(), ctx),
            |a| a.jobs.peak.running(),
        ),
    ];
    for (what, preset, tab, start, busy) in runs {
        let mut app = ResetLabApp::default();
        app.load_preset(preset);
        app.state.shared.tab = tab;
        app.jobs.exec = resetlab::platform::default_exec_web();
        let mut h = Harness::builder()
            .with_size(egui::vec2(1280.0, 800.0))
            .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
        h.step();
        let ctx = h.ctx.clone();
        start(h.state_mut(), &ctx);
        let (t0, mut times) = (Instant::now(), Vec::new());
        loop {
            let f0 = Instant::now();
            h.step();
            times.push(f0.elapsed().as_secs_f64() * 1e3);
            if !busy(h.state()) || t0.elapsed().as_secs() > 120 {
                break;
            }
        }
        let (med, max) = median_max(times.clone());
        println!(
            "{what} in slices: {:.2} s over {} frames, frame median {med:.1} ms, max {max:.1} ms",
            t0.elapsed().as_secs_f64(),
            times.len()
        );
    }
}

/// A long run (50 periods at 0.5 Hz, exact law, set1-fosre) on the time tab with background
/// simulations: wall time of the run, and the frame times while it is on its thread.
fn long_run_in_background() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-fosre");
    app.state.shared.tab = Tab::Time;
    app.state.shared.sim.freq_hz = 0.5;
    app.state.shared.sim.periods = 50.0;
    app.jobs.exec = Exec::Worker;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    let t0 = Instant::now();
    let mut times = Vec::new();
    loop {
        let f0 = Instant::now();
        h.step();
        times.push(f0.elapsed().as_secs_f64() * 1e3);
        if !h.state().store.sim.running() || t0.elapsed().as_secs() > 60 {
            break;
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let resets = match h.state().store.time() {
        Some(Ok(t)) => t.closed.signals.resets_s.len(),
        _ => 0,
    };
    times.sort_by(|a, b| a.total_cmp(b));
    println!(
        "long run in the background (set1-fosre, 50 periods at 0.5 Hz, exact law, {resets} resets): {wall:.2} s; {} frames meanwhile, median {:.2} ms, max {:.2} ms",
        times.len(),
        times[times.len() / 2],
        times[times.len() - 1]
    );
}
