//! The app state and its panels. The app only presents what resetlab-core computes.

use std::f64::consts::PI;

use egui_plot::{HLine, Legend, Line, Plot, VLine};
use resetlab_core::design::{Design, ElementSpec, HosidfOf, Margins};
use resetlab_core::presets::{preset, PRESETS};
use resetlab_core::psi::{psi_response, PsiMethod};
use serde::{Deserialize, Serialize};

const HZ: f64 = 2.0 * PI;

/// Everything needed to restore the view: the design and the plot choices.
#[derive(Serialize, Deserialize)]
#[serde(default)]
pub struct ResetLabApp {
    pub preset_name: String,
    pub design: Design,
    pub of: HosidfOf,
    #[serde(skip)]
    analysis: Option<Result<Analysis, String>>,
}

impl Default for ResetLabApp {
    fn default() -> Self {
        let name = "fig-fosre";
        Self {
            preset_name: name.into(),
            design: preset(name).expect("the default preset exists"),
            of: HosidfOf::Cglp,
            analysis: None,
        }
    }
}

/// What the plots show, recomputed whenever the design changes.
struct Analysis {
    f_hz: Vec<f64>,
    psi_exact_deg: Vec<f64>,
    psi_crone_deg: Vec<f64>,
    w_lb_hz: Vec<f64>,
    harmonics_db: Vec<(usize, Vec<f64>)>,
    margins: Option<Margins>,
}

fn log_grid_hz(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
        .collect()
}

fn analyse(design: &Design, of: HosidfOf) -> Result<Analysis, String> {
    let built = design.build().map_err(|e| e.to_string())?;
    let f_hz = log_grid_hz(0.1, 1000.0, 400);
    let w: Vec<f64> = f_hz.iter().map(|f| HZ * f).collect();
    let (mut psi_exact_deg, mut psi_crone_deg, mut w_lb_hz, mut harmonics_db) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    if let Some(el) = &built.element {
        if el.reset_state.is_some() {
            let ex = psi_response(el, &w, PsiMethod::Exact).map_err(|e| e.to_string())?;
            let cr = psi_response(el, &w, PsiMethod::Crone).map_err(|e| e.to_string())?;
            psi_exact_deg = ex.psi.iter().map(|p| p.to_degrees()).collect();
            psi_crone_deg = cr.psi.iter().map(|p| p.to_degrees()).collect();
            w_lb_hz = ex.w_lb.iter().map(|w| w / HZ).collect();
        }
        let of = if built.lead.is_none() && of == HosidfOf::Cglp {
            HosidfOf::Element
        } else {
            of
        };
        let h = built
            .hosidf(of, &w, &[1, 3, 5, 7])
            .map_err(|e| e.to_string())?;
        harmonics_db = h
            .harmonics
            .iter()
            .map(|hn| {
                (
                    hn.n,
                    hn.values
                        .iter()
                        .map(|g| 20.0 * g.norm().max(1e-300).log10())
                        .collect(),
                )
            })
            .collect();
    }
    Ok(Analysis {
        f_hz,
        psi_exact_deg,
        psi_crone_deg,
        w_lb_hz,
        harmonics_db,
        margins: built.margins().ok(),
    })
}

impl ResetLabApp {
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        cc.storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default()
    }

    fn load_preset(&mut self, name: &str) {
        if let Ok(d) = preset(name) {
            self.preset_name = name.into();
            self.design = d;
            self.analysis = None;
        }
    }

    fn side_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("resetlab");
        let mut chosen = None;
        egui::ComboBox::from_label("Preset")
            .selected_text(&self.preset_name)
            .show_ui(ui, |ui| {
                for (name, desc) in PRESETS {
                    if ui
                        .selectable_label(self.preset_name == *name, *name)
                        .on_hover_text(*desc)
                        .clicked()
                    {
                        chosen = Some(*name);
                    }
                }
            });
        if let Some(n) = chosen {
            self.load_preset(n);
        }
        ui.separator();
        let mut changed = false;
        if let Some(el) = &mut self.design.element {
            changed |= element_sliders(ui, el);
        } else {
            ui.label("Linear controller (PID): no reset element.");
        }
        ui.separator();
        ui.label("HOSIDF of");
        for (of, label) in [
            (HosidfOf::Element, "element"),
            (HosidfOf::Cglp, "CgLp"),
            (HosidfOf::OpenLoop, "open loop"),
        ] {
            changed |= ui.radio_value(&mut self.of, of, label).changed();
        }
        if changed {
            self.analysis = None;
        }
        ui.separator();
        match &self.analysis {
            Some(Ok(a)) => {
                let lbs: Vec<String> = a.w_lb_hz.iter().map(|f| format!("{f:.4}")).collect();
                ui.label(format!(
                    "ω_lb: {} Hz",
                    if lbs.is_empty() {
                        "none".into()
                    } else {
                        lbs.join(", ")
                    }
                ));
                if let Some(m) = &a.margins {
                    ui.label(format!("k_p = {:.4}", m.kp));
                    if let Some(al) = m.alpha {
                        ui.label(format!("α = {al:.4}"));
                    }
                    ui.label(format!("DF phase margin: {:.2}°", m.phase_margin_deg));
                    ui.label(format!(
                        "base-linear phase margin: {:.2}°",
                        m.base_linear_phase_margin_deg
                    ));
                    ui.label(format!("crossover: {:.2} Hz", m.crossover_hz));
                }
            }
            Some(Err(e)) => {
                ui.colored_label(egui::Color32::RED, e);
            }
            None => {}
        }
    }
}

fn freq_slider(ui: &mut egui::Ui, v: &mut f64, label: &str, tip: &str) -> bool {
    ui.add(
        egui::Slider::new(v, 0.001..=1000.0)
            .logarithmic(true)
            .text(label),
    )
    .on_hover_text(tip)
    .changed()
}

fn element_sliders(ui: &mut egui::Ui, el: &mut ElementSpec) -> bool {
    let mut changed = false;
    let gamma_tip = "γ: reset coefficient; γ → −1 gives more phase lead and larger jumps";
    let beta_tip = "β: damping of the base-linear element; lowering it moves ψ towards −90° faster";
    let wra_tip = "ω_rα: corner frequency of the reset lag; sets ω_lb";
    match el {
        ElementSpec::Clegg => {
            ui.label("Clegg integrator: no parameters");
        }
        ElementSpec::Gci { gamma } => {
            changed |= ui
                .add(egui::Slider::new(gamma, -1.0..=1.0).text("γ"))
                .on_hover_text(gamma_tip)
                .changed();
        }
        ElementSpec::Fore { w_ra_hz, gamma } => {
            changed |= freq_slider(ui, w_ra_hz, "ω_rα (Hz)", wra_tip);
            changed |= ui
                .add(egui::Slider::new(gamma, -1.0..=1.0).text("γ"))
                .on_hover_text(gamma_tip)
                .changed();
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
            changed |= freq_slider(ui, w_ra_hz, "ω_rα (Hz)", wra_tip);
            changed |= ui
                .add(egui::Slider::new(beta, 0.0..=2.0).text("β"))
                .on_hover_text(beta_tip)
                .changed();
            changed |= ui
                .add(egui::Slider::new(gamma, -1.0..=1.0).text("γ"))
                .on_hover_text(gamma_tip)
                .changed();
        }
        ElementSpec::Fosre {
            w_ra_hz,
            beta,
            gamma,
            lambda,
            w_l_hz,
            ..
        } => {
            changed |= ui
                .add(egui::Slider::new(lambda, -0.99..=0.0).text("λ"))
                .on_hover_text("λ → −1: more phase lead, larger harmonics at low frequencies")
                .changed();
            changed |= freq_slider(
                ui,
                w_l_hz,
                "ω_l (Hz)",
                "ω_l: lower corner of the fractional operator; raising it brings ψ closer to 0 below ω_lb",
            );
            changed |= freq_slider(ui, w_ra_hz, "ω_rα (Hz)", wra_tip);
            changed |= ui
                .add(egui::Slider::new(beta, 0.0..=2.0).text("β"))
                .on_hover_text(beta_tip)
                .changed();
            changed |= ui
                .add(egui::Slider::new(gamma, -1.0..=1.0).text("γ"))
                .on_hover_text(gamma_tip)
                .changed();
        }
        ElementSpec::General { .. } => {
            ui.label("User element (edit its JSON)");
        }
    }
    changed
}

fn log_line(name: &str, f_hz: &[f64], y: &[f64]) -> Line<'static> {
    let pts: Vec<[f64; 2]> = f_hz
        .iter()
        .zip(y)
        .filter(|(_, v)| v.is_finite())
        .map(|(f, v)| [f.log10(), *v])
        .collect();
    Line::new(name.to_string(), pts)
}

fn log_axis_label(mark: egui_plot::GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    format!("{:.3} Hz", 10f64.powf(mark.value))
}

impl eframe::App for ResetLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        if self.analysis.is_none() {
            self.analysis = Some(analyse(&self.design, self.of));
        }
        egui::Panel::left("controls")
            .min_size(280.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.side_panel(ui));
            });
        egui::CentralPanel::default().show(ui, |ui| {
            let Some(Ok(a)) = &self.analysis else {
                ui.label("Fix the design on the left to see its plots.");
                return;
            };
            let h = (ui.available_height() / 2.0 - 20.0).max(120.0);
            let link = ui.scope_id().with("freq-axis");
            ui.label("ψ(ω) = ∠X2/E of the base-linear element (degrees)");
            Plot::new("psi")
                .height(h)
                .legend(Legend::default())
                .link_axis(link, [true, false])
                .x_axis_formatter(log_axis_label)
                .show(ui, |p| {
                    p.hline(HLine::new("ψ = 0", 0.0));
                    for f in &a.w_lb_hz {
                        p.vline(VLine::new(format!("ω_lb = {f:.3} Hz"), f.log10()));
                    }
                    if !a.psi_exact_deg.is_empty() {
                        p.line(log_line("ψ exact", &a.f_hz, &a.psi_exact_deg));
                        p.line(log_line("ψ CRONE", &a.f_hz, &a.psi_crone_deg));
                    }
                });
            ui.label("HOSIDF magnitude (dB)");
            Plot::new("hosidf")
                .height(h)
                .legend(Legend::default())
                .link_axis(link, [true, false])
                .x_axis_formatter(log_axis_label)
                .show(ui, |p| {
                    for (n, db) in &a.harmonics_db {
                        p.line(log_line(&format!("n = {n}"), &a.f_hz, db));
                    }
                });
        });
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, self);
    }
}
