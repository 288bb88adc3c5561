//! The frequency plots' hover readout through the UI (egui_kittest): hovering a plot gives the
//! curves' values at the hovered frequency, and those equal the core evaluated directly at that
//! frequency (the app interpolates its 400-point log grid; the truth is computed here, at the
//! exact frequency the readout names).

use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::state::Tab;
use resetlab_core::design::HosidfOf;
use resetlab_core::psi::{psi, PsiMethod};
use resetlab_core::units::{db, hz_to_rad_s};

fn harness(preset: &str, tab: Tab) -> Harness<'static, ResetLabApp> {
    let mut app = ResetLabApp::default();
    app.load_preset(preset);
    app.state.shared.tab = tab;
    app.state.shared.of = HosidfOf::Element;
    app.state.shared.harmonics = [true, true, false, false];
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    h
}

/// Hover at `pos` and return the readout: its frequency (Hz) and (name, value) per line.
fn readout(h: &mut Harness<'static, ResetLabApp>, pos: egui::Pos2) -> (f64, Vec<(String, f64)>) {
    h.hover_at(pos);
    h.run();
    h.hover_at(pos + egui::vec2(0.5, 0.0));
    h.run();
    let text = h
        .query_all_by_label_contains(" Hz\n")
        .filter_map(|n| {
            let node = n.accesskit_node();
            node.value().or_else(|| node.label())
        })
        .next()
        .unwrap_or_else(|| panic!("no readout at {pos:?}"));
    let mut lines = text.lines();
    let f: f64 = lines
        .next()
        .and_then(|l| l.strip_suffix(" Hz"))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no frequency in {text:?}"));
    let values = lines
        .filter_map(|l| {
            let (name, rest) = l.rsplit_once(": ")?;
            let v = rest.split_whitespace().next()?.parse().ok()?;
            Some((name.to_string(), v))
        })
        .collect();
    (f, values)
}

fn value(values: &[(String, f64)], name: &str) -> f64 {
    values
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| *v)
        .unwrap_or_else(|| panic!("no {name} in {values:?}"))
}

#[test]
fn the_bode_readout_is_the_core_hosidf_at_the_hovered_frequency() {
    let mut h = harness("fig-fosre", Tab::Bode);
    let built = h.state().state.shared.design.build().expect("builds");
    // The plots start below the title line "HOSIDF: …"; the magnitude plot is the upper half
    // of what is left, the phase plot the lower.
    let title = h.get_by_label_contains("HOSIDF: G_n").rect();
    let bottom = 900.0;
    let half = (bottom - title.bottom()) / 2.0;
    let mut freqs = Vec::new();
    for frac in [0.2f32, 0.45, 0.7, 0.9] {
        let x = title.left() + 60.0 + frac * (1280.0 - title.left() - 80.0);
        for (phase, y) in [
            (false, title.bottom() + 0.5 * half),
            (true, title.bottom() + 1.4 * half),
        ] {
            let (f, values) = readout(&mut h, egui::pos2(x, y));
            let truth = built
                .hosidf(HosidfOf::Element, &[hz_to_rad_s(f)], &[1, 3])
                .expect("hosidf");
            for (k, n) in [1usize, 3].iter().enumerate() {
                let g = truth.harmonics[k].values[0];
                let shown = value(&values, &format!("G_{n}"));
                // The readout prints two decimals and names the frequency to five digits.
                if phase {
                    let expect = g.arg().to_degrees();
                    assert!(
                        (shown - expect).abs() < 0.02,
                        "∠G_{n} at {f} Hz: readout {shown}°, core {expect}°"
                    );
                } else {
                    let expect = db(g.norm());
                    assert!(
                        (shown - expect).abs() < 0.02,
                        "|G_{n}| at {f} Hz: readout {shown} dB, core {expect} dB"
                    );
                }
            }
            freqs.push(f);
        }
    }
    // The readout follows the cursor's x (four different frequencies, each on both plots).
    freqs.dedup_by(|a, b| (*a / *b - 1.0).abs() < 1e-3);
    assert!(freqs.len() >= 4, "{freqs:?}");
}

#[test]
fn the_psi_readout_is_the_core_psi_at_the_hovered_frequency() {
    let mut h = harness("set1-sosre", Tab::Psi);
    let built = h.state().state.shared.design.build().expect("builds");
    let el = built.element.as_ref().expect("an element");
    let title = h
        .get_by_label_contains("the reset does nothing where")
        .rect();
    for frac in [0.15f32, 0.5, 0.85] {
        let x = title.left() + 60.0 + frac * (1280.0 - title.left() - 80.0);
        let (f, values) = readout(&mut h, egui::pos2(x, title.bottom() + 300.0));
        let expect = psi(el, hz_to_rad_s(f), PsiMethod::Exact)
            .expect("psi")
            .to_degrees();
        let shown = value(&values, "ψ exact (the fractional operator itself)");
        assert!(
            (shown - expect).abs() < 0.02,
            "ψ at {f} Hz: readout {shown}°, core {expect}°"
        );
    }
}

#[test]
fn a_pinned_design_reads_out_beside_the_current_one() {
    // Current: the FOSRE of the paper's figure; pinned: the SOSRE of the same figure.
    let sosre = resetlab_core::presets::preset("fig-sosre").expect("preset");
    let mut app = ResetLabApp::default();
    app.load_preset("fig-fosre");
    app.state.pinned.push(("SOSRE".into(), sosre.clone()));
    app.state.shared.tab = Tab::Bode;
    app.state.shared.of = HosidfOf::Element;
    app.state.shared.harmonics = [false, true, false, false];
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    let fosre = h.state().state.shared.design.build().expect("builds");
    let sosre = sosre.build().expect("builds");
    let title = h.get_by_label_contains("HOSIDF: G_n").rect();
    let (f, values) = readout(
        &mut h,
        egui::pos2(title.left() + 400.0, title.bottom() + 150.0),
    );
    let w = [hz_to_rad_s(f)];
    for (name, built) in [("current G_3", &fosre), ("SOSRE G_3", &sosre)] {
        let g = built
            .hosidf(HosidfOf::Element, &w, &[3])
            .expect("hosidf")
            .harmonics[0]
            .values[0];
        let shown = value(&values, name);
        assert!(
            (shown - db(g.norm())).abs() < 0.02,
            "{name} at {f} Hz: readout {shown} dB, core {} dB",
            db(g.norm())
        );
    }
    // The two designs differ there by more than the readout's resolution (else the test
    // could not tell them apart).
    assert!((value(&values, "current G_3") - value(&values, "SOSRE G_3")).abs() > 0.5);
    // The side panel lists both with the line style their curves have: solid for the current
    // design, egui_plot's loose dashes (10 px) for the first pin.
    for (label, style) in [("current design", "Solid"), ("SOSRE", "Dashed(10 px)")] {
        let at = h.get_by_label(label).rect().left_center() - egui::vec2(20.0, 0.0);
        h.hover_at(at);
        h.run();
        h.hover_at(at + egui::vec2(0.5, 0.0));
        h.run();
        let tip = format!("{style} in the plots");
        assert!(
            h.query_by_label(&tip).is_some(),
            "{label}: no tooltip '{tip}'"
        );
    }
}
