//! The closed loop over frequency: the HOSISFs |S_n|, the pseudo-sensitivity |S_∞|, the
//! base-linear and PID-loop sensitivities (the prediction, live while a slider moves), against
//! the exact simulation's max|e| and RMS·√2 at a few frequencies (a job) and the paper's table.

mod points;

use egui_plot::{Legend, MarkerShape, Plot, PlotUi, Points, Span};
use resetlab_core::hosisf::HosisfResponse;
use resetlab_core::paper::{PAPER_SET1, PAPER_SET2, TABLE_FREQS_HZ};
use resetlab_core::units::{db, hz_list_to_rad_s, log_space, rad_s_list_to_hz};

pub use points::{SimPoint, SimPointsWork, SIMULATED_HZ};

use super::{Panel, View};
use crate::action::Action;
use crate::curves;
use crate::state::Tab;
use crate::style;

/// Prediction grid (Hz): 300 points cost a few ms per edit, fewer than the plot's pixels.
pub const PREDICTION_HZ: (f64, f64, usize) = (0.1, 1000.0, 300);
/// Highest harmonic of the prediction (the CLI's default).
pub const MAX_HARMONIC: usize = 15;
/// The harmonics drawn.
pub const DRAWN: [usize; 3] = [1, 3, 5];

/// The prediction's curves (dB against Hz) of one build.
pub struct Prediction {
    pub f_hz: Vec<f64>,
    /// (n, |S_n| dB) for n in [`DRAWN`].
    pub s_db: Vec<(usize, Vec<f64>)>,
    pub pseudo_db: Vec<f64>,
    pub base_linear_db: Vec<f64>,
    /// Frequency intervals (Hz) with more than two predicted crossings per period, and the
    /// largest count in each.
    pub bands: Vec<(f64, f64, usize)>,
    pub w_c_hz: f64,
}

/// The grid of the prediction, in rad/s.
pub fn grid_rad_s() -> Vec<f64> {
    hz_list_to_rad_s(&log_space(
        PREDICTION_HZ.0,
        PREDICTION_HZ.1,
        PREDICTION_HZ.2,
    ))
}

/// The curves of a computed prediction.
pub fn curves(r: &HosisfResponse, w_c: f64) -> Prediction {
    let f_hz = rad_s_list_to_hz(&r.freq);
    let to_db = |v: &[f64]| v.iter().map(|&x| db(x)).collect::<Vec<_>>();
    let s_db = DRAWN
        .iter()
        .filter_map(|&n| {
            r.harmonic(n)
                .map(|h| (n, h.values.iter().map(|g| db(g.norm())).collect()))
        })
        .collect();
    let c = &r.predicted_crossings_per_period;
    let mid = |i: usize| (f_hz[i] * f_hz[i + 1]).sqrt();
    let mut bands = Vec::new();
    let mut open: Option<(f64, usize)> = None;
    for (i, &k) in c.iter().enumerate() {
        match (k > 2, open) {
            (true, None) => open = Some((if i == 0 { f_hz[0] } else { mid(i - 1) }, k)),
            (true, Some((s, m))) => open = Some((s, m.max(k))),
            (false, Some((s, m))) => {
                bands.push((s, mid(i - 1), m));
                open = None;
            }
            (false, None) => {}
        }
    }
    if let (Some((s, m)), Some(&last)) = (open, f_hz.last()) {
        bands.push((s, last, m));
    }
    Prediction {
        s_db,
        pseudo_db: to_db(&r.pseudo_sensitivity),
        base_linear_db: to_db(&r.base_linear_sensitivity_abs),
        bands,
        w_c_hz: w_c / std::f64::consts::TAU,
        f_hz,
    }
}

/// The paper's table RMS·√2 (dB) of the chosen set's controller, if the preset is a table loop.
pub fn paper_points(preset_name: &str) -> Vec<[f64; 2]> {
    let Some((set, kind)) = preset_name.split_once('-') else {
        return Vec::new();
    };
    let table = match set {
        "set1" => &PAPER_SET1,
        "set2" => &PAPER_SET2,
        _ => return Vec::new(),
    };
    let controller = match kind {
        "pid" => "PID".to_string(),
        k => format!("{} CgLp", k.to_uppercase()),
    };
    table
        .iter()
        .find(|(c, _)| *c == controller)
        .map(|(_, rows)| {
            TABLE_FREQS_HZ
                .iter()
                .zip(rows)
                .map(|(&f, &(rms, _))| [f.log10(), db(rms * std::f64::consts::SQRT_2)])
                .collect()
        })
        .unwrap_or_default()
}

/// Draw the closed-loop plot (the view and the dashboard's panel). `compact`: no legend.
pub fn plot(ui: &mut egui::Ui, view: &View<'_>, id: &str, height: f32, compact: bool) {
    let live = view.live;
    let pred = match live.prediction() {
        Some(Ok(p)) => p,
        Some(Err(e)) => return super::error(ui, e),
        None => {
            ui.spinner();
            return;
        }
    };
    let mut curves: Vec<(String, Vec<[f64; 2]>, egui::Color32, egui_plot::LineStyle)> = Vec::new();
    for (n, v) in &pred.s_db {
        curves.push((
            format!("|S_{n}|"),
            curves::log_points(&pred.f_hz, v),
            style::harmonic_color(*n),
            egui_plot::LineStyle::Solid,
        ));
    }
    curves.push((
        "|S_∞| (pseudo-sensitivity)".into(),
        curves::log_points(&pred.f_hz, &pred.pseudo_db),
        style::pseudo_color(ui.ctx()),
        egui_plot::LineStyle::Solid,
    ));
    curves.push((
        "base-linear".into(),
        curves::log_points(&pred.f_hz, &pred.base_linear_db),
        style::LINEAR_COLOR,
        egui_plot::LineStyle::dashed_loose(),
    ));
    if let Some(pid) = live.pid_db() {
        curves.push((
            "PID loop (set 1)".into(),
            curves::log_points(&pred.f_hz, pid),
            style::PID_COLOR,
            egui_plot::LineStyle::dotted_dense(),
        ));
    }
    let readout: Vec<(String, Vec<[f64; 2]>)> = curves
        .iter()
        .map(|(n, p, _, _)| (n.clone(), p.clone()))
        .collect();
    let sims = live.sim_points();
    let paper = paper_points(&view.shared.preset_name);
    let mut plot = Plot::new(id.to_owned())
        .height(height)
        .x_axis_formatter(crate::plots::hz_axis)
        .label_formatter(move |pos| {
            let mut text = curves::freq_readout(&readout, "dB")(pos)?;
            // A simulated point near the cursor: its resets per period.
            if let egui_plot::HoverPosition::NearDataPoint {
                plot_name, index, ..
            } = pos
            {
                // The points drawn are those with a steady state: the index counts only them.
                if plot_name.starts_with("simulated") {
                    if let Some(s) = sims.iter().filter(|s| s.max_db.is_some()).nth(*index) {
                        text.push_str(&sim_text(s));
                    }
                }
            }
            Some(text)
        })
        .y_axis_label("|e|/|r| (dB)");
    if !compact {
        plot = plot.legend(Legend::default());
    }
    let lw = style::line_width(ui.ctx());
    plot.show(ui, |p| {
        bands(p, &pred.bands);
        style::freq_markers(p, &view.freq.w_lb_hz, Some(pred.w_c_hz));
        for (name, pts, color, line_style) in curves {
            p.line(
                egui_plot::Line::new(name, egui_plot::PlotPoints::from(pts))
                    .color(color)
                    .style(line_style)
                    .width(lw),
            );
        }
        let sims = live.sim_points();
        let max: Vec<[f64; 2]> = sims
            .iter()
            .filter_map(|s| s.max_db.map(|v| [s.f_hz.log10(), v]))
            .collect();
        let rms: Vec<[f64; 2]> = sims
            .iter()
            .filter_map(|s| s.rms_db.map(|v| [s.f_hz.log10(), v]))
            .collect();
        p.points(
            Points::new("simulated max|e|", max)
                .radius(3.5)
                .color(style::SIM_COLOR),
        );
        p.points(
            Points::new("simulated RMS·√2", rms)
                .radius(3.5)
                .filled(false)
                .color(style::SIM_COLOR),
        );
        if !paper.is_empty() {
            p.points(
                Points::new("paper table RMS·√2", paper)
                    .shape(MarkerShape::Cross)
                    .radius(5.0)
                    .color(style::PAPER_COLOR),
            );
        }
    });
}

fn sim_text(s: &SimPoint) -> String {
    match (s.resets_per_period, &s.stopped) {
        (Some(r), _) => format!("\nsimulated at {:.3} Hz: {r:.1} resets/period", s.f_hz),
        (None, Some(why)) => format!("\nsimulated at {:.3} Hz: stopped: {why}", s.f_hz),
        (None, None) => String::new(),
    }
}

/// Shade and name the bands where the prediction is not self-consistent.
fn bands(p: &mut PlotUi<'_>, bands: &[(f64, f64, usize)]) {
    for (a, b, m) in bands {
        p.span(
            Span::new(
                format!("prediction not self-consistent (up to {m} crossings/period)"),
                a.log10()..=b.log10(),
            )
            .fill(style::BAND_COLOR),
        );
    }
}

pub struct ClosedLoopPanel;

impl Panel for ClosedLoopPanel {
    fn tab(&self) -> Tab {
        Tab::ClosedLoop
    }

    fn title(&self) -> &'static str {
        "Closed loop"
    }

    fn explain(&self) -> &'static str {
        "HOSISFs (van Eijk, Kostić, HosseinNia 2025): for r = sin(wt), e(t) = sum |S_n| sin(nwt + arg S_n); S_1 = 1/(1 + L H_1), the higher ones circulate through the base-linear loop. |S_inf| = max |e(t)| per unit amplitude (pseudo-sensitivity).\nShaded: the predicted reset input crosses zero more than twice per period, so the prediction is not self-consistent there.\nPoints: the exact simulation's max|e| (filled) and RMS·√2 (hollow) under the chosen law, the paper's table (crosses).\nTry: move λ and watch |S_3| and the band; compare the points with |S_inf| above 100 Hz."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, _actions: &mut Vec<Action>) {
        let live = view.live;
        ui.horizontal(|ui| {
            ui.label(format!(
                "Prediction with harmonics up to {MAX_HARMONIC}, {} frequencies.",
                PREDICTION_HZ.2
            ));
            if live.sim_points_running() {
                ui.spinner();
                ui.label(format!(
                    "simulating ({} of {} frequencies, law {})",
                    live.sim_points().len(),
                    SIMULATED_HZ.2,
                    view.shared.sim.law.label()
                ));
            } else if let Some(e) = live.sim_points_error() {
                super::error(ui, e);
            }
        });
        let h = (ui.available_height() - 8.0).max(150.0);
        plot(ui, view, "closed-loop", h, false);
    }

    fn csv(&self, view: &View<'_>) -> String {
        match view.live.prediction() {
            Some(Ok(p)) => {
                let mut series: Vec<(String, &[f64])> = p
                    .s_db
                    .iter()
                    .map(|(n, v)| (format!("|S_{n}| (dB)"), v.as_slice()))
                    .collect();
                series.push(("|S_inf| (dB)".into(), &p.pseudo_db));
                series.push(("base-linear sensitivity (dB)".into(), &p.base_linear_db));
                crate::export::freq_csv(&p.f_hz, "dB", &series)
            }
            _ => String::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_papers_table_row_of_the_preset() {
        // Set 1's FOSRE (tab:rms_iae_2): RMS 9.36e-6 at 0.5 Hz, 1.31e-4 at 4 Hz.
        let p = super::paper_points("set1-fosre");
        assert_eq!(p.len(), 4);
        assert!((p[0][0] - 0.5f64.log10()).abs() < 1e-12);
        assert!((p[0][1] - 20.0 * (9.36e-6 * 2f64.sqrt()).log10()).abs() < 1e-9);
        assert!((p[3][1] - 20.0 * (1.31e-4 * 2f64.sqrt()).log10()).abs() < 1e-9);
        assert!(super::paper_points("fig-fosre").is_empty());
        assert_eq!(super::paper_points("set2-pid").len(), 4);
    }
}
