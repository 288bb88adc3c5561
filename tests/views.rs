//! UI tests (egui_kittest) of honest views: every tab draws its own content for every preset, a
//! slider shows the value used, verdicts (H_β not checked, a stopped or unstable run, the
//! two-reset orbit) are shown as they are, every view names the part it computed, the α rule's
//! failure still leaves ψ and the element drawn, and the step window and the element's orbit.

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::analysis::{part_name, step_window};
use resetlab::app::ResetLabApp;
use resetlab::state::Tab;
use resetlab_core::design::{ElementSpec, HosidfOf};
use resetlab_core::stability::Verdict;

mod common;

use common::harness;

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
    let why = core
        .stopped
        .as_ref()
        .expect("the core stops this run")
        .to_string();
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
    let t = h.state().store.time().unwrap().as_ref().unwrap();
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
    let t = h.state().store.time().unwrap().as_ref().unwrap();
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
        let t = h.state().store.time().unwrap().as_ref().unwrap();
        // Five 2 % settling times of the slowest base-linear pole, within the bounds.
        let poles = b.base_linear_closed_loop().unwrap().poles().unwrap();
        let slowest = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        let want = (5.0 * 4.0 / -slowest).clamp(2e-3, 2.0);
        let end = t.step.signals.t.last().copied().unwrap();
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
    let t = h.state().store.time().unwrap().as_ref().unwrap();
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
