//! Every paper figure that has data (`resetlab figures`), as SVG plus CSV (long format: series,
//! x, y with units in the header). The data come from resetlab-core; this module only draws and
//! writes them, in the app's colours and line styles (`figure_style`): a harmonic has its colour,
//! a design its line style (FOSRE solid, SOSRE dashed, PID dotted and grey). A family of one
//! quantity over a parameter (ψ for several λ) has no view in the app; its members take the
//! palette's colours in order.

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;

use resetlab_core::crone::Crone;
use resetlab_core::design::HosidfOf;
use resetlab_core::element::ResetElement;
use resetlab_core::palette::{self, Dash};
use resetlab_core::presets::preset;
use resetlab_core::psi::{psi_response, PsiMethod};
use resetlab_core::sim::{
    open_loop_orbit, orbit_samples, simulate_closed_loop, Reference, ResetLaw, SimOptions,
};
use resetlab_core::units::{db, hz_list_to_rad_s, hz_to_rad_s, log_space};

use crate::figure_style::{
    decade_label, legend, legend_width, log_ticks, rgb, styled_line, value_label, Drawn, Sample,
    FONT, INK,
};

/// One curve: its name (the CSV's series), colour, line style and points.
pub struct Series {
    pub name: String,
    pub color: RGBColor,
    pub dash: Dash,
    pub pts: Vec<(f64, f64)>,
}

impl Series {
    fn new(name: impl Into<String>, (color, dash): (RGBColor, Dash), pts: Vec<(f64, f64)>) -> Self {
        let name = name.into();
        Series {
            name,
            color,
            dash,
            pts,
        }
    }
}

/// Member `i` of a family: the palette's colours in order, solid.
fn family(i: usize) -> (RGBColor, Dash) {
    let colors = [
        palette::HARMONICS[0],
        palette::HARMONICS[1],
        palette::HARMONICS[2],
        palette::HARMONICS[3],
        palette::LINEAR,
        palette::REALISED,
    ];
    (rgb(colors[i % colors.len()]), Dash::Solid)
}

/// The line style of a preset's design: FOSRE 0 (solid), SOSRE 1 (dashed), PID 2 (dotted).
fn design_dash(preset: &str) -> Dash {
    palette::design(design_index(preset))
}

fn design_index(preset: &str) -> usize {
    if preset.ends_with("fosre") {
        0
    } else if preset.ends_with("sosre") {
        1
    } else {
        2
    }
}

/// A design in a time figure (no harmonics there): its line style, in the PID grey or the
/// family colour of its index.
fn design_style(preset: &str) -> (RGBColor, Dash) {
    let color = if preset.ends_with("pid") {
        rgb(palette::PID)
    } else {
        family(design_index(preset)).0
    };
    (color, design_dash(preset))
}

/// Harmonic `n` of a preset's design: its colour, the design's line style.
fn harmonic_style(preset: &str, n: usize) -> (RGBColor, Dash) {
    (rgb(palette::harmonic(n)), design_dash(preset))
}

/// One figure: labelled series on shared axes.
pub struct Figure {
    pub file: String,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub series: Vec<Series>,
    pub hline: Option<f64>,
}

impl Figure {
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.pts.iter())
            .filter(|p| p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if let Some(h) = self.hline {
            y0 = y0.min(h);
            y1 = y1.max(h);
        }
        let pad = ((y1 - y0) * 0.05).max(1e-12);
        (x0, x1, y0 - pad, y1 + pad)
    }

    pub fn write(&self, dir: &Path) -> Result<(), String> {
        let mut csv = format!("series,{},{}\n", self.x_label, self.y_label);
        for Series { name, pts, .. } in &self.series {
            for (x, y) in pts {
                let _ = writeln!(csv, "{name},{x:e},{y:e}");
            }
        }
        let csv_path = dir.join(format!("{}.csv", self.file));
        std::fs::write(&csv_path, csv).map_err(|e| format!("{}: {e}", csv_path.display()))?;
        let svg_path = dir.join(format!("{}.svg", self.file));
        self.svg(&svg_path)
            .map_err(|e| format!("{}: {e}", svg_path.display()))
    }

    fn svg(&self, path: &Path) -> Drawn {
        const CHART: (u32, u32) = (900, 520);
        let side = legend_width(self.series.iter().map(|s| s.name.as_str()));
        let root = SVGBackend::new(path, (CHART.0 + side, CHART.1)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, ("sans-serif", 18))?;
        let (plot, strip) = root.split_horizontally(CHART.0);
        let (x0, x1, y0, y1) = self.bounds();
        let mut builder = ChartBuilder::on(&plot);
        let chart = builder
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70);
        macro_rules! draw {
            ($ch:expr) => {{
                let mut ch = $ch;
                let mut mesh = ch.configure_mesh();
                mesh.x_desc(self.x_label.as_str())
                    .y_desc(self.y_label.as_str())
                    .y_label_formatter(&value_label);
                if self.log_x {
                    mesh.x_label_formatter(&|f| decade_label(*f));
                } else {
                    mesh.x_label_formatter(&value_label);
                }
                mesh.draw()?;
                if let Some(h) = self.hline {
                    ch.draw_series(LineSeries::new(vec![(x0, h), (x1, h)], BLACK.mix(0.4)))?;
                }
                for s in &self.series {
                    let pts = s.pts.iter().copied().filter(|p| p.1.is_finite());
                    styled_line(&mut ch, pts.collect(), s.color, s.dash)?;
                }
            }};
        }
        if self.log_x {
            let (decades, minor) = log_ticks(x0, x1);
            let x = (x0..x1)
                .log_scale()
                .with_key_points(decades)
                .with_light_points(minor);
            draw!(chart.build_cartesian_2d(x, y0..y1)?);
        } else {
            draw!(chart.build_cartesian_2d(x0..x1, y0..y1)?);
        }
        let entries: Vec<(&str, Sample)> = self
            .series
            .iter()
            .map(|s| (s.name.as_str(), Sample::Line(s.color, s.dash)))
            .collect();
        legend(&strip, 12 + FONT.1 as i32, &entries)?;
        root.present()?;
        Ok(())
    }
}

fn psi_sweep(
    name: &str,
    style: (RGBColor, Dash),
    el: &ResetElement,
    f: &[f64],
) -> Result<Series, String> {
    let w = hz_list_to_rad_s(f);
    let r = psi_response(el, &w, PsiMethod::Exact).map_err(|e| e.to_string())?;
    Ok(Series::new(
        name,
        style,
        f.iter()
            .zip(&r.psi)
            .map(|(x, p)| (*x, p.to_degrees()))
            .collect(),
    ))
}

fn fosre(w_ra_hz: f64, lambda: f64, w_l_hz: f64) -> Result<ResetElement, String> {
    let c = Crone::new(lambda, hz_to_rad_s(w_l_hz), None, None).map_err(|e| e.to_string())?;
    ResetElement::fosre(hz_to_rad_s(w_ra_hz), 1.0, 0.2, c).map_err(|e| e.to_string())
}

/// Build every figure.
pub fn all_figures(law: ResetLaw) -> Result<Vec<Figure>, String> {
    let e = |x: resetlab_core::Error| x.to_string();
    let f = log_space(0.01, 1000.0, 500);
    let mut figs = Vec::new();
    // fig:lambda and fig:w_l
    let mut s = Vec::new();
    for (i, l) in [-0.2, -0.4, -0.6, -0.8].into_iter().enumerate() {
        let el = fosre(3.18, l, 0.001)?;
        s.push(psi_sweep(&format!("λ = {l}"), family(i), &el, &f)?);
    }
    figs.push(Figure {
        file: "fig_lambda".into(),
        title: "ψ for several λ (ω_rα 3.18 Hz, β 1, ω_l 0.001 Hz)".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "ψ (deg)".into(),
        log_x: true,
        series: s,
        hline: Some(0.0),
    });
    let mut s = Vec::new();
    for (i, wl) in [0.01, 0.1, 1.0, 3.0, 10.0].into_iter().enumerate() {
        s.push(psi_sweep(
            &format!("ω_l = {wl} Hz"),
            family(i),
            &fosre(3.18, -0.4, wl)?,
            &f,
        )?);
    }
    figs.push(Figure {
        file: "fig_w_l".into(),
        title: "ψ for several ω_l (ω_rα 3.18 Hz, β 1, λ −0.4)".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "ψ (deg)".into(),
        log_x: true,
        series: s,
        hline: Some(0.0),
    });
    // fig:FOSRE_HOSIDF_bpp
    let fb = log_space(0.1, 500.0, 500);
    let wb = hz_list_to_rad_s(&fb);
    let (mut mag, mut psi) = (Vec::new(), Vec::new());
    for name in ["fig-fosre", "fig-sosre"] {
        let b = preset(name).map_err(e)?.build().map_err(e)?;
        let h = b.hosidf(HosidfOf::Cglp, &wb, &[1, 3]).map_err(e)?;
        for hn in &h.harmonics {
            mag.push(Series::new(
                format!("{name} n={}", hn.n),
                harmonic_style(name, hn.n),
                fb.iter()
                    .zip(&hn.values)
                    .map(|(x, g)| (*x, db(g.norm())))
                    .collect(),
            ));
        }
        if let Some(el) = &b.element {
            let style = (INK, design_dash(name));
            psi.push(psi_sweep(&format!("{name} ψ"), style, el, &fb)?);
        }
    }
    figs.push(Figure {
        file: "fig_FOSRE_HOSIDF_bpp".into(),
        title: "HOSIDF of the FOSRE and SOSRE CgLp (n = 1, 3)".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "magnitude (dB)".into(),
        log_x: true,
        series: mag,
        hline: None,
    });
    figs.push(Figure {
        file: "fig_FOSRE_HOSIDF_bpp_psi".into(),
        title: "ψ of the FOSRE and SOSRE CgLp".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "ψ (deg)".into(),
        log_x: true,
        series: psi,
        hline: Some(0.0),
    });
    // fig:open_loop and fig:open_loop_norm
    for set in [1, 2] {
        let (mut ol, mut norm) = (Vec::new(), Vec::new());
        for kind in ["pid", "sosre", "fosre"] {
            let name = format!("set{set}-{kind}");
            let b = preset(&name).map_err(e)?.build().map_err(e)?;
            if b.element.is_none() {
                let l = b.linear_open_loop(&wb).map_err(e)?;
                ol.push(Series::new(
                    format!("{name} L"),
                    design_style(&name),
                    fb.iter().zip(&l).map(|(x, g)| (*x, db(g.norm()))).collect(),
                ));
                continue;
            }
            let h = b.hosidf(HosidfOf::OpenLoop, &wb, &[1, 3, 5]).map_err(e)?;
            for hn in &h.harmonics {
                ol.push(Series::new(
                    format!("{name} n={}", hn.n),
                    harmonic_style(&name, hn.n),
                    fb.iter()
                        .zip(&hn.values)
                        .map(|(x, g)| (*x, db(g.norm())))
                        .collect(),
                ));
            }
            for (n, v) in h.normalised().map_err(e)? {
                if n > 1 {
                    norm.push(Series::new(
                        format!("{name} |L{n}|/|L1|"),
                        harmonic_style(&name, n),
                        fb.iter().zip(&v).map(|(x, r)| (*x, db(*r))).collect(),
                    ));
                }
            }
        }
        figs.push(Figure {
            file: format!("fig_open_loop_set{set}"),
            title: format!("Open-loop HOSIDF, set {set}"),
            x_label: "frequency (Hz)".into(),
            y_label: "magnitude (dB)".into(),
            log_x: true,
            series: ol,
            hline: Some(0.0),
        });
        figs.push(Figure {
            file: format!("fig_open_loop_norm_set{set}"),
            title: format!("Normalised harmonics |L_n|/|L_1|, set {set} (−40 dB line)"),
            x_label: "frequency (Hz)".into(),
            y_label: "magnitude (dB)".into(),
            log_x: true,
            series: norm,
            hline: Some(-40.0),
        });
    }
    // fig:FOSRE_time_compare: x₂ under sin(2πt), element alone, with its base-linear twin.
    let mut s = Vec::new();
    for name in ["fig-fosre", "fig-sosre"] {
        let el = preset(name).map_err(e)?.build_element_only().map_err(e)?;
        let orbit = open_loop_orbit(&el, hz_to_rad_s(1.0)).map_err(e)?;
        let o = orbit_samples(&el, &orbit, 1000).map_err(e)?;
        // The resetting state in the first harmonic's colour, its base-linear twin in the
        // base-linear colour; the design by line style.
        s.push(Series::new(
            format!("{name} x2"),
            (rgb(palette::harmonic(1)), design_dash(name)),
            o.t.iter().zip(&o.x_reset).map(|(t, x)| (*t, *x)).collect(),
        ));
        s.push(Series::new(
            format!("{name} x2 base-linear"),
            (rgb(palette::LINEAR), design_dash(name)),
            o.t.iter()
                .zip(&o.x_reset_linear)
                .map(|(t, x)| (*t, *x))
                .collect(),
        ));
    }
    figs.push(Figure {
        file: "fig_FOSRE_time_compare".into(),
        title: "x2 of the FOSRE and SOSRE under sin(2πt), steady state".into(),
        x_label: "time (s)".into(),
        y_label: "x2".into(),
        log_x: false,
        series: s,
        hline: Some(0.0),
    });
    // fig:simulation_error, fig:c_4_hz, fig:step
    for set in [1, 2] {
        for &fr in &[0.5, 0.8, 2.0, 4.0] {
            let mut s = Vec::new();
            let mut u = Vec::new();
            for kind in ["pid", "sosre", "fosre"] {
                let name = format!("set{set}-{kind}");
                let b = preset(&name).map_err(e)?.build().map_err(e)?;
                let row_law = if b.element.is_none() {
                    ResetLaw::Exact
                } else {
                    law
                };
                let periods = if row_law == ResetLaw::TwoReset {
                    2.0
                } else {
                    8.0
                };
                let mut opts = SimOptions::new(
                    Reference::sine(1.0, hz_to_rad_s(fr)).map_err(e)?,
                    periods / fr,
                    row_law,
                );
                opts.samples = 4000;
                let r = simulate_closed_loop(&b, &opts).map_err(e)?;
                let t_from = (periods - 2.0) / fr;
                let pick = |v: &Vec<f64>| -> Vec<(f64, f64)> {
                    r.signals
                        .t
                        .iter()
                        .zip(v)
                        .filter(|(t, _)| **t >= t_from)
                        .map(|(t, y)| (*t - t_from, *y))
                        .collect()
                };
                s.push(Series::new(&name, design_style(&name), pick(&r.signals.e)));
                u.push(Series::new(&name, design_style(&name), pick(&r.signals.u)));
            }
            let tag = format!("{fr}").replace('.', "_");
            figs.push(Figure {
                file: format!("fig_simulation_error_set{set}_{tag}hz"),
                title: format!(
                    "Steady-state error, set {set}, r = sin(2π·{fr} t), law {}",
                    law.label()
                ),
                x_label: "time (s)".into(),
                y_label: "e".into(),
                log_x: false,
                series: s,
                hline: Some(0.0),
            });
            if set == 1 && fr == 4.0 {
                figs.push(Figure {
                    file: "fig_c_4_hz".into(),
                    title: format!("Control input, set 1, r = sin(8πt), law {}", law.label()),
                    x_label: "time (s)".into(),
                    y_label: "u".into(),
                    log_x: false,
                    series: u,
                    hline: None,
                });
            }
        }
    }
    let mut s = Vec::new();
    for kind in ["pid", "sosre", "fosre"] {
        let name = format!("set1-{kind}");
        let b = preset(&name).map_err(e)?.build().map_err(e)?;
        let mut opts = SimOptions::new(Reference::step(1.0).map_err(e)?, 0.05, ResetLaw::Exact);
        opts.samples = 2000;
        let r = simulate_closed_loop(&b, &opts).map_err(e)?;
        let pts = r
            .signals
            .t
            .iter()
            .zip(&r.signals.y)
            .map(|(t, y)| (*t, *y))
            .collect();
        s.push(Series::new(&name, design_style(&name), pts));
    }
    figs.push(Figure {
        file: "fig_step".into(),
        title: "Step response, set 1 (exact law)".into(),
        x_label: "time (s)".into(),
        y_label: "y".into(),
        log_x: false,
        series: s,
        hline: Some(1.0),
    });
    Ok(figs)
}

#[cfg(test)]
mod tests;
