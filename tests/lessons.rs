//! Teaching mode with egui_kittest: every lesson opens (also by link), its highlighted control is
//! moved by its accessible label to a value known from an independent truth, and its check turns
//! green; the element-alone view shows the jumps where the core's reset instants are.

use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::lessons::LESSONS;
use resetlab::state::Tab;
use resetlab_core::units::hz_to_rad_s;

fn harness(app: ResetLabApp) -> Harness<'static, ResetLabApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    h
}

fn lesson_app(n: usize) -> ResetLabApp {
    let mut app = ResetLabApp::default();
    app.apply_fragment(&format!("#lesson={n}"));
    assert_eq!(app.state.lesson, Some(n - 1), "lesson={n} did not open");
    app
}

fn done(h: &Harness<'_, ResetLabApp>) -> bool {
    h.query_by_label_contains("✔ Done:").is_some()
}

/// The check's readout line.
fn readout(h: &Harness<'_, ResetLabApp>) -> String {
    let s = h.state();
    let i = s.state.lesson.unwrap_or(0);
    format!(
        "{:?}",
        resetlab::lessons::CheckCache::default().verdict(i, &s.state.shared, None)
    )
}

/// Set the slider labelled `label` (through accesskit, as a screen reader would) and let the
/// app settle.
fn set(h: &mut Harness<'_, ResetLabApp>, label: &str, v: f64) {
    h.get_by_role_and_label(Role::Slider, label)
        .set_value_accesskit(v);
    h.run();
    h.run();
}

/// The value each lesson's control must reach, from a truth independent of its check.
fn goal(n: usize) -> (&'static str, f64) {
    match n {
        // Clegg DF: |G₁| = (1/ω)·√(16/π² + 1) = 1 at ω = √(16/π² + 1).
        1 => (
            "Lesson: input frequency f (Hz)",
            (16.0 / std::f64::consts::PI.powi(2) + 1.0).sqrt() / std::f64::consts::TAU,
        ),
        // FORE: −20° at ω_rα needs γ below ≈ −0.4 (docs/conventions.md's HOSIDF); full reset γ = −0.8.
        2 => ("Lesson: γ", -0.8),
        // CgLp with a full reset gives ≈ 41° at ω_c (γ = 0), more as γ falls.
        3 => ("Lesson: γ", -0.3),
        // Harmonics vanish as γ → 1 (A_ρ = I is linear).
        4 => ("Lesson: γ", 0.9),
        // SOSRE: ω_lb = ω_rα exactly.
        5 => ("Lesson: ω_rα (Hz)", 4.0),
        // FOSRE: the closed form of eq:w_lb for ω_lb = 2 Hz, λ −0.4, ω_l 2.5 Hz.
        6 => (
            "Lesson: ω_rα (Hz)",
            resetlab_core::psi::w_ra_for_w_lb(hz_to_rad_s(2.0), -0.4, hz_to_rad_s(2.5)).unwrap()
                / std::f64::consts::TAU,
        ),
        // A dwell time of a tenth of the period leaves two resets per period.
        7 => ("Lesson: dwell time τ (s)", 0.05),
        _ => unreachable!(),
    }
}

#[test]
fn every_lesson_opens_and_its_check_turns_green_when_its_control_moves() {
    assert_eq!(LESSONS.len(), 8);
    for n in 1..=7 {
        let mut h = harness(lesson_app(n));
        let title = LESSONS[n - 1].title;
        assert!(
            h.query_by_label_contains(title).is_some(),
            "lesson {n}: card not drawn"
        );
        assert!(h.query_by_label_contains("Error:").is_none(), "lesson {n}");
        assert!(!done(&h), "lesson {n} is green before the control moved");
        let (label, v) = goal(n);
        set(&mut h, label, v);
        let readout = readout(&h);
        assert!(
            done(&h),
            "lesson {n}: check not green after {label} = {v}: {readout:?}, f = {}",
            h.state().state.shared.sim.freq_hz
        );
    }
}

#[test]
fn the_guideline_lesson_turns_green_below_the_beta_of_its_psi_limit() {
    // ψ(ω_c) = −arg(jω_c + 2βω_rα + ω_rα² (jω_c/ω_l + 1)^λ) (Remark 1), for the fig-fosre
    // element (λ −0.1, ω_l 0.8 Hz) with ω_rα from the closed form for ω_lb = 2 Hz.
    use resetlab_core::Complex64;
    let (lambda, w_l, w_c) = (-0.1, hz_to_rad_s(0.8), hz_to_rad_s(150.0));
    let w_ra = resetlab_core::psi::w_ra_for_w_lb(hz_to_rad_s(2.0), lambda, w_l).unwrap();
    let psi_deg = |beta: f64| {
        let jw = Complex64::new(0.0, w_c);
        let den = jw + 2.0 * beta * w_ra + w_ra * w_ra * (jw / w_l + 1.0).powf(lambda);
        -den.arg().to_degrees()
    };
    assert!(psi_deg(1.0) > -85.0, "the lesson would start green");
    // The β where ψ(ω_c) = −85° (ψ falls monotonically as β falls), by bisection.
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if psi_deg(mid) < -85.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut h = harness(lesson_app(8));
    assert!(!done(&h), "{}", readout(&h));
    set(&mut h, "Lesson: β", hi + 0.02);
    assert!(!done(&h), "green above the limit β = {hi}: {}", readout(&h));
    set(&mut h, "Lesson: β", lo - 0.02);
    assert!(
        done(&h),
        "not green below the limit β = {lo}: {}",
        readout(&h)
    );
}

#[test]
fn next_and_previous_walk_the_lessons_and_a_bad_number_explains() {
    let mut h = harness(lesson_app(1));
    for n in 2..=8 {
        h.get_by_label("Next lesson ▶").click();
        h.run();
        assert_eq!(h.state().state.lesson, Some(n - 1));
        assert!(h.query_by_label_contains(LESSONS[n - 1].title).is_some());
    }
    h.get_by_label("◀ Previous lesson").click();
    h.run();
    assert_eq!(h.state().state.lesson, Some(6));
    assert_eq!(h.state().state.shared.tab, Tab::Time);
    let mut app = ResetLabApp::default();
    app.apply_fragment("#lesson=99");
    assert!(app
        .notice
        .as_deref()
        .unwrap_or("")
        .contains("does not exist"));
    assert_eq!(app.state.lesson, None);
}

#[test]
fn the_element_view_shows_the_clegg_jumps_at_the_cores_reset_instants() {
    let mut h = harness(lesson_app(1));
    assert_eq!(h.state().state.shared.tab, Tab::Element);
    assert!(h.query_by_label_contains("Element alone").is_some());
    // e = sin(2πt) crosses zero every half period: t = k/2 s, and the Clegg output is reset there.
    let csv = h.state_mut().current_csv();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 1000);
    // The Clegg output is ∫ sin since the last crossing: (1 − cos 2πt)/(2π) on the first half
    // period, (−1 − cos 2πt)/(2π) on the second (from 0 at t = 1/2), against the linear −cos/(2π)
    // up to its constant.
    let w = std::f64::consts::TAU;
    for r in rows.iter().filter(|r| r[0] > 1.0 && r[0] < 3.0) {
        let t = r[0];
        let since = t - (2.0 * t).floor() / 2.0;
        let phase0 = (2.0 * t).floor() / 2.0;
        let expect = ((w * phase0).cos() - (w * t).cos()) / w;
        assert!(
            (r[2] - expect).abs() < 1e-6,
            "t = {t} ({since} after a reset): u = {}, expected {expect}",
            r[2]
        );
    }
}

#[test]
fn the_dwell_time_slider_regularises_the_chattering_continuously() {
    let mut app = ResetLabApp::default();
    app.load_preset("set1-fosre");
    app.state.shared.tab = Tab::Time;
    app.state.shared.sim.freq_hz = 2.0;
    app.state.shared.sim.law = resetlab_core::sim::ResetLaw::Dwell { tau_s: 1e-3 };
    let mut h = harness(app);
    let per_period = |h: &Harness<'_, ResetLabApp>| {
        let t = h.state().store.time().expect("simulated");
        let run = &t.as_ref().expect("ok").closed;
        run.steady_state
            .as_ref()
            .expect("steady state")
            .resets_per_period
    };
    // docs/conventions.md: the paper's loops chatter (tens to ~1000 resets per period) under a short τ …
    assert!(per_period(&h) > 10.0, "{}", per_period(&h));
    // … and a dwell time of a tenth of the period leaves the two resets of the ideal orbit.
    set(&mut h, "dwell time τ (s)", 0.05);
    assert_eq!(
        h.state().state.shared.sim.law,
        resetlab_core::sim::ResetLaw::Dwell { tau_s: 0.05 }
    );
    assert_eq!(per_period(&h), 2.0);
    // The sampled law's rate is a slider too.
    h.state_mut().state.shared.sim.law = resetlab_core::sim::ResetLaw::Sampled { f_s_hz: 1e4 };
    h.run();
    set(&mut h, "sampling rate f_s (Hz)", 2000.0);
    assert_eq!(
        h.state().state.shared.sim.law,
        resetlab_core::sim::ResetLaw::Sampled { f_s_hz: 2000.0 }
    );
}

#[test]
fn zoom_by_keyboard_is_remembered_and_the_light_theme_applies() {
    let mut h = harness(ResetLabApp::default());
    assert_eq!(h.state().state.presentation.zoom, 1.0);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Plus);
    h.run();
    let z = h.state().state.presentation.zoom;
    assert!(z > 1.05, "Ctrl + did not zoom: {z}");
    // Remembered: the persisted state carries it, and a new app applies it on its first frame.
    let saved = serde_json::to_string(&h.state().state).unwrap();
    let restored: resetlab::state::AppState = serde_json::from_str(&saved).unwrap();
    assert_eq!(restored.presentation.zoom, z);
    let mut app = ResetLabApp::default();
    app.state = restored;
    let h2 = harness(app);
    assert!((h2.ctx.zoom_factor() - z).abs() < 1e-6);
    h.get_by_label("Light theme").click();
    h.run();
    assert!(h.state().state.presentation.light);
    assert_eq!(h.ctx.theme(), egui::Theme::Light);
}

#[test]
fn the_cursor_flashes_at_the_simulated_reset_instants() {
    // Clegg at 1 Hz (lesson 1): e = sin(2πt) crosses zero at t = k/2 s, so the resets are there.
    let mut h = harness(lesson_app(1));
    let check = |h: &mut Harness<'_, ResetLabApp>, t: f64, expect: Option<f64>| {
        set(h, "cursor t (s)", t);
        match expect {
            Some(tr) => assert!(
                h.query_by_label_contains(&format!("reset at t = {tr:.6} s"))
                    .is_some(),
                "no flash of the reset at {tr} s with the cursor at {t} s"
            ),
            None => assert!(
                h.query_by_label_contains("reset at t =").is_none(),
                "a flash with the cursor at {t} s"
            ),
        }
    };
    check(&mut h, 1.505, Some(1.5));
    check(&mut h, 2.0 + 1e-4, Some(2.0));
    check(&mut h, 1.75, None);
    check(&mut h, 1.499, None);
    // Playing moves the cursor forward (its glyphs are in the embedded font).
    h.get_by_label("▶ Play").click();
    h.step();
    h.step();
    assert!(h.query_by_label("■ Pause").is_some());
}
