//! The design's sliders and selectors of the side panel. Each edits the design it is given (the
//! side panel's copy) and says whether it changed.

use resetlab_core::design::{Design, ElementSpec};

/// The element type: switching keeps ω_rα, β, γ where both types have them.
pub fn element_type_combo(ui: &mut egui::Ui, d: &mut Design) -> bool {
    let current = d
        .element
        .as_ref()
        .map(|e| e.kind_name())
        .unwrap_or("none (PID)");
    let mut chosen = None;
    egui::ComboBox::from_label("element type")
        .selected_text(current)
        .show_ui(ui, |ui| {
            for kind in ["clegg", "gci", "fore", "sore", "sosre", "fosre"] {
                if ui.selectable_label(current == kind, kind).clicked() && current != kind {
                    chosen = Some(kind);
                }
            }
        });
    let Some(kind) = chosen else {
        return false;
    };
    let (w_ra_hz, beta, gamma) = match &d.element {
        Some(ElementSpec::Fosre {
            w_ra_hz,
            beta,
            gamma,
            ..
        })
        | Some(ElementSpec::Sore {
            w_ra_hz,
            beta,
            gamma,
        })
        | Some(ElementSpec::Sosre {
            w_ra_hz,
            beta,
            gamma,
        }) => (*w_ra_hz, *beta, *gamma),
        Some(ElementSpec::Fore { w_ra_hz, gamma }) => (*w_ra_hz, 1.0, *gamma),
        Some(ElementSpec::Gci { gamma }) => (2.0, 1.0, *gamma),
        _ => (2.0, 1.0, 0.2),
    };
    d.element = Some(match kind {
        "clegg" => ElementSpec::Clegg,
        "gci" => ElementSpec::Gci { gamma },
        "fore" => ElementSpec::Fore { w_ra_hz, gamma },
        "sore" => ElementSpec::Sore {
            w_ra_hz,
            beta,
            gamma,
        },
        "sosre" => ElementSpec::Sosre {
            w_ra_hz,
            beta,
            gamma,
        },
        _ => ElementSpec::Fosre {
            w_ra_hz,
            beta,
            gamma,
            lambda: -0.4,
            w_l_hz: 2.5,
            w_h_hz: None,
            crone_n: None,
        },
    });
    // A CgLp lead exists for FORE, SORE, SOSRE and FOSRE lags only.
    d.cglp = match kind {
        "clegg" | "gci" => None,
        _ => Some(d.cglp.clone().unwrap_or_default()),
    };
    true
}

/// `range` widened to hold `v`: a design from a file or a link may lie outside the usual range,
/// and the slider must show the value used, not a clamped one.
pub fn holding(v: f64, range: std::ops::RangeInclusive<f64>) -> std::ops::RangeInclusive<f64> {
    let (lo, hi) = (*range.start(), *range.end());
    // A log slider (positive range) can only widen to a positive value.
    if v.is_finite() && (lo <= 0.0 || v > 0.0) {
        lo.min(v)..=hi.max(v)
    } else {
        range
    }
}

/// A log slider in Hz with a tooltip.
fn freq_slider(
    ui: &mut egui::Ui,
    v: &mut f64,
    range: std::ops::RangeInclusive<f64>,
    label: &str,
    tip: &str,
) -> bool {
    let range = holding(*v, range);
    ui.add(egui::Slider::new(v, range).logarithmic(true).text(label))
        .on_hover_text(tip)
        .changed()
}

fn gamma_slider(ui: &mut egui::Ui, gamma: &mut f64) -> bool {
    ui.add(egui::Slider::new(gamma, holding(*gamma, -1.0..=1.0)).text("γ"))
        .on_hover_text("γ: reset coefficient of the resetting state; γ -> -1 gives more phase lead and larger jumps (harmonics)")
        .changed()
}

fn beta_slider(ui: &mut egui::Ui, beta: &mut f64) -> bool {
    ui.add(egui::Slider::new(beta, holding(*beta, 0.0..=2.0)).text("β"))
        .on_hover_text("β: damping of the base-linear element; lowering it brings ψ(ω_c) towards -90° (tuning step 5)")
        .changed()
}

const WRA_TIP: &str = "ω_rα: corner of the reset lag (ω_r = α ω_rα); for a SOSRE ω_lb = ω_rα, for a FOSRE it sets ω_lb through eq:w_lb";

pub fn element_sliders(ui: &mut egui::Ui, el: &mut ElementSpec) -> bool {
    let mut changed = false;
    match el {
        ElementSpec::Clegg => {
            ui.label("Clegg integrator: no parameters");
        }
        ElementSpec::Gci { gamma } => changed |= gamma_slider(ui, gamma),
        ElementSpec::Fore { w_ra_hz, gamma } => {
            changed |= freq_slider(ui, w_ra_hz, 0.01..=1000.0, "ω_rα (Hz)", WRA_TIP);
            changed |= gamma_slider(ui, gamma);
        }
        ElementSpec::Sore {
            w_ra_hz,
            beta,
            gamma,
        }
        | ElementSpec::Sosre {
            w_ra_hz,
            beta,
            gamma,
        } => {
            changed |= freq_slider(ui, w_ra_hz, 0.01..=1000.0, "ω_rα (Hz)", WRA_TIP);
            changed |= beta_slider(ui, beta);
            changed |= gamma_slider(ui, gamma);
        }
        ElementSpec::Fosre {
            w_ra_hz,
            beta,
            gamma,
            lambda,
            w_l_hz,
            w_h_hz,
            crone_n,
        } => {
            changed |= ui
                .add(egui::Slider::new(lambda, holding(*lambda, -0.99..=0.0)).text("λ"))
                .on_hover_text("λ -> -1: more phase lead, larger harmonics at low frequencies; λ = 0 removes ω_lb")
                .changed();
            changed |= freq_slider(ui, w_l_hz, 0.001..=100.0, "ω_l (Hz)",
                "ω_l: lower corner of the fractional operator (s/ω_l+1)^λ; raising it brings ψ closer to 0 below ω_lb without losing phase at crossover");
            changed |= freq_slider(ui, w_ra_hz, 0.01..=1000.0, "ω_rα (Hz)", WRA_TIP);
            changed |= beta_slider(ui, beta);
            changed |= gamma_slider(ui, gamma);
            let mut wh = w_h_hz.unwrap_or(1e4 * *w_l_hz);
            if freq_slider(
                ui,
                &mut wh,
                1.0..=1e7,
                "ω_h (Hz)",
                "ω_h: upper corner of the CRONE band (default 10^4 ω_l)",
            ) {
                *w_h_hz = Some(wh);
                changed = true;
            }
            let mut n = crone_n.unwrap_or(resetlab_core::crone::Crone::default_order(*w_l_hz, wh));
            let n_max = n.max(12);
            if ui
                .add(egui::Slider::new(&mut n, 1..=n_max).text("CRONE N"))
                .on_hover_text("Number of CRONE zero/pole pairs (default: decades + 1)")
                .changed()
            {
                *crone_n = Some(n);
                changed = true;
            }
        }
        ElementSpec::General { .. } => {
            ui.label("User element (edit its JSON)");
        }
    }
    changed
}

pub fn loop_sliders(ui: &mut egui::Ui, d: &mut Design) -> bool {
    let mut changed = false;
    if let Some(c) = &mut d.cglp {
        let mut alpha = c.alpha.unwrap_or(1.0);
        let mut rule = c.alpha.is_none();
        ui.horizontal(|ui| {
            changed |= ui
                .checkbox(&mut rule, "α from rule")
                .on_hover_text(
                    "α gives the CgLp unit first-harmonic gain at ω_c (docs/conventions.md)",
                )
                .changed();
        });
        if !rule {
            let alpha_range = holding(alpha, 0.1..=10.0);
            changed |= ui
                .add(
                    egui::Slider::new(&mut alpha, alpha_range)
                        .logarithmic(true)
                        .text("α"),
                )
                .on_hover_text("α: ω_r = α ω_rα, the corner of the lead D(s)")
                .changed();
        }
        c.alpha = if rule { None } else { Some(alpha) };
    }
    let ctl = &mut d.controller;
    changed |= freq_slider(
        ui,
        &mut ctl.w_f_hz,
        10.0..=1e5,
        "ω_f (Hz)",
        "ω_f: corner of the 2nd-order low-pass of D(s) (and of the PID)",
    );
    changed |= freq_slider(
        ui,
        &mut ctl.w_c_hz,
        1.0..=1e4,
        "ω_c (Hz)",
        "ω_c: target crossover; k_p gives |L1(jω_c)| = 1",
    );
    changed
}
