//! The animated closed-loop time responses with egui_kittest: the cursor's time and the reset
//! flashes agree with the reset instants of the core's own simulation of the loop, slow motion
//! slows the cursor by its factor near the chosen reset, and the controls are reachable by label.

use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use resetlab::animation::{FLASH_WALL_S, SLOW_HALF_WIDTH_PERIODS};
use resetlab::app::ResetLabApp;
use resetlab::state::Tab;
use resetlab_core::sim::{simulate_closed_loop, Reference, ResetLaw, SimOptions, SimResult};
use resetlab_core::units::hz_to_rad_s;

const CURSOR: &str = "cursor t (s)";

/// The core's own run of set 1's SOSRE at 2 Hz (r = sin 4πt, 6 periods, 3000 samples).
fn core_run() -> SimResult {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    let built = app.state.shared.design.build().unwrap();
    let reference = Reference::sine(1.0, hz_to_rad_s(2.0)).unwrap();
    let mut opts = SimOptions::new(reference, 3.0, ResetLaw::Exact);
    opts.samples = 3000;
    opts.max_resets = 50_000;
    simulate_closed_loop(&built, &opts).unwrap()
}

/// The Time view of set 1's SOSRE at 2 Hz (two resets per period under the exact law), and the
/// reset instants of the core's own run of that loop.
fn time_view() -> (Harness<'static, ResetLabApp>, Vec<f64>) {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-sosre");
    app.state.shared.tab = Tab::Time;
    let s = &app.state.shared.sim;
    assert_eq!((s.freq_hz, s.amplitude, s.periods), (2.0, 1.0, 6.0));
    let resets = core_run().signals.resets_s;
    assert!(resets.len() >= 10, "{} resets", resets.len());
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    let shown = &h.state().store.time().unwrap().as_ref().unwrap().closed;
    assert_eq!(
        shown.signals.resets_s, resets,
        "the view animates another run"
    );
    (h, resets)
}

#[test]
fn the_time_csv_holds_the_elements_output_and_resetting_state_of_the_run() {
    let (mut h, resets) = time_view();
    let run = core_run();
    let csv = h.state_mut().current_csv();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 7, "{header:?}");
    assert_eq!(
        header[5],
        format!(
            "u_R (reset element output; jumps at the {} resets)",
            resets.len()
        )
    );
    assert_eq!(header[6], "x_r (resetting state)");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), run.signals.t.len());
    for (i, row) in rows.iter().enumerate() {
        // Written in full precision: the core's numbers, bit for bit.
        assert_eq!(row[0], run.signals.t[i]);
        assert_eq!(
            row[5], run.signals.u_r[i],
            "u_R at t = {}",
            run.signals.t[i]
        );
        assert_eq!(
            row[6], run.signals.x_reset[i],
            "x_r at t = {}",
            run.signals.t[i]
        );
    }
    // At its ω_lb the SOSRE's resetting state is zero at the resets (the paper's design point):
    // the sample nearest each reset is within one sample's travel of zero.
    let dt = run.signals.t[1] - run.signals.t[0];
    let slope = run
        .signals
        .x_reset
        .windows(2)
        .fold(0.0f64, |m, p| m.max((p[1] - p[0]).abs() / dt));
    for &tr in &resets {
        let k = ((tr - run.signals.t[0]) / dt).round() as usize;
        if k < rows.len() {
            assert!(
                rows[k][6].abs() <= slope * dt,
                "x_r({}) = {}",
                rows[k][0],
                rows[k][6]
            );
        }
    }
}

fn set(h: &mut Harness<'_, ResetLabApp>, label: &str, v: f64) {
    h.get_by_role_and_label(Role::Slider, label)
        .set_value_accesskit(v);
    h.run();
}

fn cursor(h: &Harness<'_, ResetLabApp>) -> f64 {
    h.get_by_role_and_label(Role::Slider, CURSOR)
        .accesskit_node()
        .numeric_value()
        .unwrap()
}

fn flash_of(k: usize, resets: &[f64]) -> String {
    format!(
        "reset at t = {:.6} s (reset {} of {}",
        resets[k - 1],
        k,
        resets.len()
    )
}

fn shows(h: &Harness<'_, ResetLabApp>, text: &str) -> bool {
    h.query_by_label_contains(text).is_some()
}

#[test]
fn the_cursor_flashes_reset_k_exactly_when_it_passes_the_simulated_instant() {
    let (mut h, resets) = time_view();
    let n = resets.len();
    for k in [1, 4, n / 2, n] {
        let r = resets[k - 1];
        set(&mut h, CURSOR, r - 1e-7);
        assert!(!shows(&h, &flash_of(k, &resets)), "reset {k} flashes early");
        // Just before it, the cursor has passed the k − 1 resets before it (none flashing: the
        // resets are a quarter period apart, the flash lasts 0.05 s of simulated time).
        assert!(
            shows(&h, &format!("{} of {n} resets passed", k - 1)),
            "before reset {k}"
        );
        set(&mut h, CURSOR, r + 1e-7);
        assert!(shows(&h, &flash_of(k, &resets)), "reset {k} does not flash");
        // It stops flashing after the flash time: 0.4 s of wall time at 0.25 periods/s.
        let flash_s = FLASH_WALL_S * 0.25 * 0.5;
        set(&mut h, CURSOR, (r + 1.05 * flash_s).min(2.999));
        if r + 1.05 * flash_s < 2.999 {
            assert!(!shows(&h, "reset at t ="), "reset {k} flashes too long");
            assert!(shows(&h, &format!("{k} of {n} resets passed")));
        }
    }
}

#[test]
fn playing_flashes_each_reset_as_the_cursor_passes_it() {
    let (mut h, resets) = time_view();
    let k = 5;
    set(&mut h, CURSOR, resets[k - 1] - 0.03);
    h.get_by_label("▶ Play").click();
    let mut seen = false;
    for _ in 0..10 {
        h.step();
        let t = cursor(&h);
        let passed = resets.partition_point(|&r| r <= t);
        // The cursor moves 0.125 s per wall second: the latest passed reset flashes while
        // t − r < 0.4 s × 0.125 = 0.05 s.
        let flashing = passed > 0 && (t - resets[passed - 1]) / 0.125 < FLASH_WALL_S;
        assert_eq!(
            shows(&h, "reset at t ="),
            flashing,
            "t = {t}, passed {passed}"
        );
        if flashing {
            assert!(shows(&h, &flash_of(passed, &resets)), "t = {t}");
            seen |= passed == k;
        }
    }
    assert!(seen, "reset {k} never flashed while playing");
    h.get_by_label("■ Pause").click();
    h.run();
    let t = cursor(&h);
    h.step();
    h.step();
    assert_eq!(cursor(&h), t, "the cursor moves while paused");
}

#[test]
fn slow_motion_is_the_factor_slower_around_the_chosen_reset() {
    let (mut h, resets) = time_view();
    let k = 6;
    set(&mut h, "slow around reset k", k as f64);
    set(&mut h, "slow-motion factor", 20.0);
    // Distance the cursor travels in three frames (the harness's fixed frame time) from t0.
    let travel = |h: &mut Harness<'_, ResetLabApp>, t0: f64| {
        set(h, CURSOR, t0);
        h.get_by_label("▶ Play").click();
        h.step();
        let a = cursor(h);
        h.step();
        h.step();
        let b = cursor(h);
        h.get_by_label("■ Pause").click();
        h.run();
        b - a
    };
    let r = resets[k - 1];
    let inside = travel(&mut h, r - 0.25 * SLOW_HALF_WIDTH_PERIODS * 0.5);
    let outside = travel(&mut h, r + 3.0 * SLOW_HALF_WIDTH_PERIODS * 0.5);
    assert!(inside > 0.0 && outside > 0.0, "{inside} {outside}");
    let ratio = outside / inside;
    assert!((ratio - 20.0).abs() < 1e-6, "slowed {ratio}× (want 20)");
    // Go to reset k starts the cursor before the window and plays through the reset.
    h.get_by_label("Go to reset k").click();
    h.step();
    let t = cursor(&h);
    assert!(
        t < r && t >= r - SLOW_HALF_WIDTH_PERIODS * 0.5,
        "t = {t}, reset at {r}"
    );
    assert!(h.query_by_label("■ Pause").is_some());
}

#[test]
fn the_controls_are_reachable_by_label() {
    let (h, _) = time_view();
    for label in [
        CURSOR,
        "speed (periods/s)",
        "slow around reset k",
        "slow-motion factor",
    ] {
        h.get_by_role_and_label(Role::Slider, label);
    }
    h.get_by_label("▶ Play");
}

/// The number after `key` in `text` (up to the next space).
fn number_after(text: &str, key: &str) -> f64 {
    let rest = &text[text
        .find(key)
        .unwrap_or_else(|| panic!("no {key:?} in {text:?}"))
        + key.len()..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn u_r_jumps_at_a_simulated_reset_by_what_the_reset_matrix_predicts() {
    // The FORE preset (1/(s/ω_rα + 1), x⁺ = γ x, u_R = x) under a dwell time (isolated resets).
    let mut app = ResetLabApp::default();
    app.load_preset("fore");
    app.state.shared.tab = Tab::Time;
    app.state.shared.sim = resetlab::state::SimSettings {
        law: ResetLaw::Dwell { tau_s: 0.01 },
        ..Default::default()
    };
    let built = app.state.shared.design.build().unwrap();
    let el = built.element.clone().unwrap();
    assert_eq!((el.sys.c[0], el.sys.d, el.a_rho.nrows()), (1.0, 0.0, 1));
    let gamma = el.a_rho[(0, 0)];
    let reference = Reference::sine(1.0, hz_to_rad_s(2.0)).unwrap();
    let mut opts = SimOptions::new(reference, 3.0, ResetLaw::Dwell { tau_s: 0.01 });
    opts.samples = 3000;
    opts.max_resets = 50_000;
    let core = simulate_closed_loop(&built, &opts).unwrap();
    let resets = core.signals.resets_s.clone();
    assert!(resets.len() >= 10, "{} resets", resets.len());
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    let shown = &h.state().store.time().unwrap().as_ref().unwrap().closed;
    assert_eq!(
        shown.signals.resets_s, resets,
        "the view animates another run"
    );
    for k in [3, resets.len() / 2, resets.len()] {
        let r = resets[k - 1];
        set(&mut h, CURSOR, r - 1e-7);
        // (The reset before may still flash: the resets are closer than the flash.)
        let key = format!("at reset {k} (");
        assert!(
            !shows(&h, &key),
            "reset {k}: its jump named before the instant"
        );
        set(&mut h, CURSOR, r + 1e-7);
        let node = h
            .query_by_label_contains(&key)
            .unwrap_or_else(|| panic!("reset {k}: no u_R jump named"));
        let n = node.accesskit_node();
        let text = n.label().or_else(|| n.value()).unwrap_or_default();
        let before = number_after(&text, "u_R jumps ");
        let after = number_after(&text, "→ ");
        // The state just before, from the core's own samples: u_R = x is continuous up to the
        // reset, so the last sample before it is within one sample interval's change.
        let j = core.signals.t.partition_point(|&t| t < r);
        let x_prev = core.signals.x_reset[j - 1];
        assert!(
            (before - x_prev).abs() <= 0.5 * x_prev.abs(),
            "reset {k}: u_R(t⁻) {before:e}, x at the sample before {x_prev:e}"
        );
        // The jump C (A_ρ − I) x⁻ = (γ − 1) u_R(t⁻), to the six digits shown.
        let want = (gamma - 1.0) * before;
        assert!(
            (after - before - want).abs() <= 2e-6 * (before.abs() + after.abs()),
            "reset {k}: u_R {before:e} → {after:e}, jump {:e}, (γ − 1) x⁻ = {want:e}",
            after - before
        );
        assert!(want.abs() > 0.0);
    }
}
