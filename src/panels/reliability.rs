//! Beside the closed-loop prediction: σ₂, σ_t and σ_d of the predicted reset trigger (%), the
//! bands where σ_d > 100 % (extra crossings: the trigger is unreliable), the predicted reset
//! instants on hover; and the Ψ bound with the weight of the loop's C_pre as F.

use egui_plot::{Legend, Line, Plot, PlotPoints, Span};

use crate::action::Action;
use crate::analysis::closed_loop::{ProbeResult, PERTURBATION};
use crate::analysis::reliability::{Reliability, PSI_SIGMA2_MAX};
use crate::curves;
use crate::style;

fn some_points(f_hz: &[f64], v: &[Option<f64>]) -> Vec<[f64; 2]> {
    f_hz.iter()
        .zip(v)
        .filter_map(|(f, v)| v.filter(|x| x.is_finite()).map(|x| [f.log10(), x]))
        .collect()
}

/// The readout at the hovered frequency: the three numbers, why one is absent, and where the
/// predicted resets lie relative to the first harmonic's zero.
fn readout(r: &Reliability, probe: Option<&ProbeResult>, x: f64) -> Option<String> {
    let k = (0..r.f_hz.len()).min_by(|&i, &j| {
        (r.f_hz[i].log10() - x)
            .abs()
            .total_cmp(&(r.f_hz[j].log10() - x).abs())
    })?;
    let pct = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.3} %"));
    let mut text = format!(
        "{:.4} Hz: σ₂ {:.3} %, σ_t {}, σ_d {}",
        r.f_hz[k],
        r.sigma2[k],
        pct(r.sigma_t[k]),
        pct(r.sigma_d[k])
    );
    if let Some(why) = &r.absent[k] {
        text.push_str(&format!("\n({why})"));
    }
    let offs: Vec<String> = r.offsets_ms[k].iter().map(|o| format!("{o:+.4}")).collect();
    text.push_str(&format!(
        "\npredicted resets per half period: {} at {} ms from q₁'s zero",
        offs.len(),
        offs.join(", ")
    ));
    if r.sigma_d[k].is_some_and(|d| d > 100.0) {
        text.push_str("\nσ_d > 100 %: extra crossings: the prediction is not to be trusted here");
    }
    let ms = |v: &[f64]| -> String {
        v.iter()
            .map(|t| format!("{t:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    text.push_str(&format!(
        "\npredicted resets in a period: {} ms",
        ms(&r.predicted_ms[k])
    ));
    // The probe's simulation, when it is of (about) this frequency.
    match probe.filter(|p| (p.f_hz.log10() - r.f_hz[k].log10()).abs() < 0.01) {
        Some(p) => text.push_str(&probe_text(p, &ms)),
        None => text.push_str("\nclick to simulate the reset instants here"),
    }
    Some(text)
}

fn probe_text(p: &ProbeResult, ms: &dyn Fn(&[f64]) -> String) -> String {
    let one = |v: &Result<Vec<f64>, String>| match v {
        Ok(v) => format!("{} ms", ms(v)),
        Err(e) => format!("no steady state ({e})"),
    };
    let mut t = format!(
        "\nsimulated ({}) at {:.4} Hz: {}\nwith the loop gain ×{PERTURBATION}: {}",
        p.law,
        p.f_hz,
        one(&p.nominal_ms),
        one(&p.perturbed_ms)
    );
    if let Some(d) = p.moved_ms() {
        t.push_str(&format!(
            "\nthe resets moved by up to {d:.4} ms ({:.2} % of half a period)",
            d / (500.0 / p.f_hz) * 100.0
        ));
    }
    t
}

/// σ₂, σ_t, σ_d against log f; a click probes the reset instants at the clicked frequency.
pub fn plot(
    ui: &mut egui::Ui,
    rel: &Result<Reliability, String>,
    probe: Option<&ProbeResult>,
    height: f32,
    actions: &mut Vec<Action>,
) {
    let r = match rel {
        Ok(r) => r.clone(),
        Err(e) => return super::error(ui, e),
    };
    let probe = probe.cloned();
    let lw = style::line_width(ui.ctx());
    let sigma2 = curves::log_points(&r.f_hz, &r.sigma2);
    let (st, sd) = (
        some_points(&r.f_hz, &r.sigma_t),
        some_points(&r.f_hz, &r.sigma_d),
    );
    let bands = r.unreliable.clone();
    Plot::new("reliability")
        .height(height)
        .legend(Legend::default())
        .x_axis_formatter(crate::plots::hz_axis)
        .y_axis_label("%")
        .include_y(0.0)
        .label_formatter(move |pos| readout(&r, probe.as_ref(), curves::hovered_x(pos)))
        .show(ui, |p| {
            for (a, b) in bands {
                p.span(
                    Span::new(
                        "σ_d > 100 %: trigger unreliable (extra crossings)",
                        a.log10()..=b.log10(),
                    )
                    .fill(style::BAND_COLOR),
                );
            }
            p.line(
                Line::new("σ₂", PlotPoints::from(sigma2))
                    .color(style::harmonic_color(3))
                    .width(lw),
            );
            p.line(
                Line::new("σ_t", PlotPoints::from(st))
                    .color(style::harmonic_color(5))
                    .width(lw),
            );
            p.line(
                Line::new("σ_d", PlotPoints::from(sd))
                    .color(style::harmonic_color(7))
                    .width(lw)
                    .style(egui_plot::LineStyle::dashed_loose()),
            );
            if p.response().clicked() {
                if let Some(at) = p.pointer_coordinate() {
                    actions.push(Action::ProbeResets(10f64.powf(at.x)));
                }
            }
        });
}

/// Ψ (dB) for σ₂,max = 15 %, and with a C_pre its weight W and σ₂ before and after.
pub fn psi_plot(ui: &mut egui::Ui, rel: &Result<Reliability, String>, height: f32) {
    let Ok(r) = rel else {
        return;
    };
    let psi = match &r.psi {
        Ok(p) => p,
        Err(e) => return super::error(ui, e),
    };
    match &psi.sigma2_without {
        Some(before) => {
            let peak = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
            ui.label(format!(
                "Ψ bound, σ₂,max = {:.0} %, with the loop's C_pre as F (F⁻¹ in C_pos): where W ≤ Ψ the shaped σ₂ stays below it. Peak σ₂ without the pair {:.2} %, with it {:.2} %.",
                PSI_SIGMA2_MAX * 100.0,
                peak(before),
                peak(&r.sigma2)
            ));
        }
        None => {
            ui.label(format!(
                "Ψ bound, σ₂,max = {:.0} %: a complementary pair F (C_pre), F⁻¹ (C_pos) keeps σ₂ below it where |F(jω)| max|F⁻¹(jnω)| ≤ Ψ. Add a C_pre in the Loop view to see its weight.",
                PSI_SIGMA2_MAX * 100.0
            ));
        }
    }
    let lw = style::line_width(ui.ctx());
    let psi_colour = style::pseudo_color(ui.ctx());
    let psi_pts = some_points(&r.f_hz, &psi.psi_db);
    let weight = psi
        .weight_db
        .as_ref()
        .map(|w| curves::log_points(&r.f_hz, w));
    let readout: Vec<(String, Vec<[f64; 2]>)> = std::iter::once(("Ψ".to_string(), psi_pts.clone()))
        .chain(weight.clone().map(|w| ("W".to_string(), w)))
        .collect();
    Plot::new("psi-bound")
        .height(height)
        .legend(Legend::default())
        .x_axis_formatter(crate::plots::hz_axis)
        .y_axis_label("dB")
        .label_formatter(move |pos| curves::freq_readout(&readout, "dB")(pos))
        .show(ui, |p| {
            p.line(
                Line::new("Ψ", PlotPoints::from(psi_pts))
                    .color(psi_colour)
                    .width(lw),
            );
            if let Some(w) = weight {
                p.line(
                    Line::new("W of C_pre", PlotPoints::from(w))
                        .color(style::LINEAR_COLOR)
                        .width(lw)
                        .style(egui_plot::LineStyle::dashed_loose()),
                );
            }
        });
}
