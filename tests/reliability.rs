//! The data analyses in the app (egui_kittest): θ_N in the Results view (the verdict of
//! docs/conventions.md's table), σ₂, σ_t, σ_d and Ψ under the closed-loop plot (finite or absent
//! with a reason, the unreliable bands where σ_d > 100 %), and the reset-instant probe, whose
//! exact simulation puts the resets where the prediction does where σ_t ≈ 0.

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::state::Tab;
use resetlab_core::stability::ThetaVerdict;

mod common;

use common::harness;

fn app_on(preset: &str, tab: Tab) -> Harness<'static, ResetLabApp> {
    let mut app = ResetLabApp::default();
    app.load_preset(preset);
    app.state.shared.tab = tab;
    harness(app)
}

#[test]
fn results_show_theta_n_with_both_tests() {
    for (preset, verdict) in [
        ("toolbox-aggressive-cs", ThetaVerdict::Holds),
        ("pci-stage", ThetaVerdict::NotProven),
        ("set1-fosre", ThetaVerdict::NotApplicable),
    ] {
        let h = app_on(preset, Tab::Results);
        let c = h.state().store.checks().expect("checks");
        let t = c.theta.as_ref().expect("θ_N evaluated");
        assert_eq!(t.verdict, verdict, "{preset}: {}", t.reason);
        assert!(h
            .query_all_by_label_contains("θ_N (sufficient)")
            .next()
            .is_some());
        if verdict != ThetaVerdict::NotApplicable {
            let s = t.summary.as_ref().expect("summary");
            assert_eq!(s.arc_deg < 180.0, verdict == ThetaVerdict::Holds);
            assert!(h
                .query_all_by_label_contains("branch-free test")
                .next()
                .is_some());
        }
    }
}

#[test]
fn the_closed_loop_view_shows_sigma_t_sigma_d_and_psi() {
    let h = app_on("toolbox-aggressive-cs", Tab::ClosedLoop);
    let Some(Ok(p)) = h.state().store.live.prediction() else {
        panic!("no prediction")
    };
    let r = (h.state().store.live.reliability())
        .expect("computed for the closed-loop view")
        .as_ref()
        .expect("reliability");
    assert_eq!(r.f_hz.len(), p.f_hz.len());
    for k in 0..r.f_hz.len() {
        for v in [r.sigma_t[k], r.sigma_d[k]].into_iter().flatten() {
            assert!(v.is_finite() && v >= 0.0);
        }
        assert_eq!(
            r.sigma_t[k].is_none() || r.sigma_d[k].is_none(),
            r.absent[k].is_some()
        );
        // Two resets per predicted zero per half period.
        assert_eq!(r.predicted_ms[k].len(), 2 * r.offsets_ms[k].len());
    }
    // The toolbox's aggressive loop has extra crossings at low frequencies: shaded.
    assert!(!r.unreliable.is_empty());
    let psi = r.psi.as_ref().expect("Ψ");
    assert!(psi.psi_db.iter().flatten().all(|v| v.is_finite()));
    assert!(h
        .query_all_by_label_contains("Reliability of the reset trigger")
        .next()
        .is_some());
    // The dashboard does not show them: they are not computed for it.
    let h = app_on("toolbox-aggressive-cs", Tab::Dashboard);
    assert!(h.state().store.live.reliability().is_none());
}

#[test]
fn the_probe_simulates_the_resets_where_the_prediction_puts_them() {
    let mut h = app_on("toolbox-aggressive-cs", Tab::ClosedLoop);
    // 400 Hz: σ_t ≈ 0 (two clean crossings).
    let f = 400.0;
    h.state_mut().state.probe_hz = Some(f);
    for _ in 0..200 {
        h.run();
        if h.state().store.live.probe().is_some() {
            break;
        }
    }
    let probe = h.state().store.live.probe().expect("the probe ran").clone();
    assert_eq!(probe.f_hz, f);
    let sim = probe.nominal_ms.as_ref().expect("a steady state");
    let pert = probe
        .perturbed_ms
        .as_ref()
        .expect("a perturbed steady state");
    assert_eq!(sim.len(), 2, "{sim:?}");
    assert_eq!(pert.len(), 2);
    // The prediction at the nearest grid point of the view.
    let r = (h.state().store.live.reliability())
        .expect("computed for the closed-loop view")
        .as_ref()
        .expect("reliability");
    let k = (0..r.f_hz.len())
        .min_by(|&i, &j| (r.f_hz[i] - f).abs().total_cmp(&(r.f_hz[j] - f).abs()))
        .expect("grid");
    let period_ms = 1e3 / r.f_hz[k];
    let predicted = &r.predicted_ms[k];
    assert_eq!(predicted.len(), 2);
    // Where σ_t ≈ 0 the two-reset prediction is exact up to its harmonics' truncation and the
    // grid point's distance from 400 Hz (under 1.6 % in log f: the phase of q₁ moves little).
    for (s, q) in sim.iter().zip(predicted) {
        let d = (s - q).rem_euclid(period_ms);
        let d = d.min(period_ms - d);
        assert!(d < 0.02 * period_ms, "simulated {s} ms, predicted {q} ms");
    }
    let moved = probe.moved_ms().expect("both ran");
    assert!(moved.is_finite() && moved < 0.05 * period_ms, "{moved}");
}

#[test]
fn the_cs_designer_says_infeasible_for_the_toolbox_example_and_sets_a_feasible_c_s() {
    // toolbox-aggressive: the element's corner is 30.9 Hz and the crossover 100 Hz, so the
    // form's defaults (order 2, k_∞ = 0.3, the peak at the crossover) are the toolbox's own
    // example, ω_pk/ω_r = 3.24: infeasible (docs/conventions.md, "The C_s designer").
    let mut h = app_on("toolbox-aggressive", Tab::Loop);
    h.get_by_label("C_s block").click();
    h.run();
    h.get_by_label("Design C_s for maximum phase (the toolbox's problem)")
        .click();
    h.run();
    h.get_by_label("Design and use as C_s").click();
    for _ in 0..5 {
        h.run();
    }
    let status = h.state().jobs.cs_status.clone().expect("the designer ran");
    let e = status.expect_err("the toolbox's example is infeasible");
    assert!(e.starts_with("infeasible"), "{e}");
    assert!(h
        .state()
        .state
        .shared
        .design
        .loop_
        .as_ref()
        .unwrap()
        .c_s
        .is_none());
    // At ω_pk = 9.5 ω_r it has a solution (12.5°): set as the loop's C_s, the design builds.
    let w_r = 2.0 * std::f64::consts::PI * 30.883;
    let spec = resetlab_core::design::CsDesignSpec {
        order: 2,
        w_r,
        w_pk: 9.5 * w_r,
        k_inf: 0.3,
        phase_cap: None,
    };
    let design = h.state().state.shared.design.clone();
    let ctx = h.ctx.clone();
    h.state_mut().jobs.design_cs(design, spec, &ctx);
    for _ in 0..5 {
        h.run();
    }
    let msg = h.state().jobs.cs_status.clone().unwrap().expect("feasible");
    assert!(msg.starts_with("C_s of order 2 set"), "{msg}");
    let d = h.state().state.shared.design.clone();
    let cs = d.loop_.as_ref().unwrap().c_s.as_ref().expect("C_s set");
    assert_eq!(cs.factors.len(), 1);
    assert!(d.build().is_ok());
}
