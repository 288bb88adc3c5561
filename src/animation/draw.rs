//! The animation cursor on screen: its controls (play, scrub, speed, slow motion), its marks on
//! a time plot (the cursor line, the slow-motion window, the flashing resets) and the phase
//! portrait with the cursor's point.

use std::ops::Range;

use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints, PlotUi, Points, VLine};

use super::{flashing, passed, Cursor, Motion, SLOW_FACTORS, SLOW_HALF_WIDTH_PERIODS};

/// At most this many flashing resets are drawn (a chattering run passes thousands at once).
const MAX_FLASH_DRAWN: usize = 50;

/// What the controls leave for the plots of this frame.
pub struct Frame {
    pub cursor: Cursor,
    pub motion: Motion,
    /// Indices into the run's resets flashing now.
    pub flashing: Range<usize>,
}

/// Play / pause, scrub, speed and slow motion of the cursor `id` through a run of `t_end_s`
/// seconds with these resets; the flash line under them. Labels: "▶ Play" / "■ Pause",
/// "cursor t (s)", "speed (periods/s)", "slow around reset k", "slow-motion factor".
pub fn controls(
    ui: &mut egui::Ui,
    id: &str,
    t_end_s: f64,
    period_s: f64,
    resets_s: &[f64],
) -> Frame {
    let id = egui::Id::unique(id);
    let mut c = ui
        .ctx()
        .data(|d| d.get_temp::<Cursor>(id))
        .unwrap_or_default();
    let n = resets_s.len();
    c.slow_reset = c.slow_reset.min(n);
    // Advanced before the controls are drawn, so the slider shows the time the plots show.
    if c.playing {
        let dt = f64::from(ui.ctx().input(|i| i.stable_dt).min(0.1));
        c.t = Motion::new(&c, period_s, resets_s).advance(c.t, dt);
        if c.t > t_end_s {
            c.t = 0.0;
        }
    }
    c.t = c.t.clamp(0.0, t_end_s.max(0.0));
    ui.horizontal_wrapped(|ui| {
        let label = if c.playing { "■ Pause" } else { "▶ Play" };
        if ui.button(label).clicked() {
            c.playing = !c.playing;
        }
        ui.add(egui::Slider::new(&mut c.t, 0.0..=t_end_s).text("cursor t (s)"));
        ui.add(
            egui::Slider::new(&mut c.speed, 0.01..=2.0)
                .logarithmic(true)
                .text("speed (periods/s)"),
        )
        .on_hover_text("Periods of the reference per second of wall time");
        ui.add_enabled(
            n > 0,
            egui::Slider::new(&mut c.slow_reset, 0..=n).text("slow around reset k"),
        )
        .on_hover_text(format!(
            "0: off. Around the k-th reset (±{} period) the cursor moves the factor below slower",
            SLOW_HALF_WIDTH_PERIODS
        ));
        ui.add(egui::Slider::new(&mut c.slow_factor, SLOW_FACTORS).text("slow-motion factor"));
        if c.slow_reset > 0 && ui.button("Go to reset k").clicked() {
            let half = SLOW_HALF_WIDTH_PERIODS * period_s;
            c.t = (resets_s[c.slow_reset - 1] - half).max(0.0);
            c.playing = true;
            // The slider above was drawn with the old time: draw the frame again.
            ui.ctx().request_discard("the cursor jumped to a reset");
        }
    });
    let motion = Motion::new(&c, period_s, resets_s);
    if c.playing {
        ui.ctx().request_repaint();
    }
    c.t = c.t.clamp(0.0, t_end_s.max(0.0));
    ui.ctx().data_mut(|d| d.insert_temp(id, c));
    let flashing = flashing(resets_s, c.t, &motion);
    match flashing.clone().last() {
        Some(k) => ui.colored_label(
            crate::style::RESET_COLOR,
            format!(
                "● reset at t = {:.6} s (reset {} of {n}{})",
                resets_s[k],
                k + 1,
                if flashing.len() > 1 {
                    format!("; {} flashing", flashing.len())
                } else {
                    String::new()
                }
            ),
        ),
        None => ui.label(format!(
            "cursor at t = {:.6} s: {} of {n} resets passed",
            c.t,
            passed(resets_s, c.t)
        )),
    };
    Frame {
        cursor: c,
        motion,
        flashing,
    }
}

/// The cursor's vertical line, the slow-motion window and the flashing resets (thick red lines,
/// a large dot at `y_of(reset)`) on a time plot.
pub fn marks(
    p: &mut PlotUi<'_>,
    frame: &Frame,
    resets_s: &[f64],
    lw: f32,
    y_of: impl Fn(f64) -> f64,
) {
    p.vline(VLine::new("cursor", frame.cursor.t).width(lw));
    if let Some((a, b)) = frame.motion.window {
        p.span(
            egui_plot::Span::new("slow-motion window", a..=b)
                .fill(egui::Color32::from_rgba_unmultiplied(120, 120, 255, 40)),
        );
    }
    let f = &frame.flashing;
    let from = f.end.saturating_sub(MAX_FLASH_DRAWN).max(f.start);
    let now: Vec<[f64; 2]> = resets_s[from..f.end]
        .iter()
        .map(|&r| [r, y_of(r)])
        .collect();
    for &[r, _] in &now {
        p.vline(
            VLine::new("reset now", r)
                .width(2.5 * lw)
                .color(crate::style::RESET_COLOR),
        );
    }
    if !now.is_empty() {
        p.points(
            Points::new("reset now", now)
                .radius(4.0 * lw)
                .color(crate::style::RESET_COLOR),
        );
    }
}

/// The phase portrait of e against the resetting state (the jumps are vertical segments), with
/// the cursor's point (red while a reset flashes) and, if given, the base-linear twin dashed.
#[allow(clippy::too_many_arguments)]
pub fn portrait(
    ui: &mut egui::Ui,
    id: &str,
    size: egui::Vec2,
    (e, x): (&[f64], &[f64]),
    twin: Option<(&[f64], &[f64])>,
    now: [f64; 2],
    flash: bool,
    lw: f32,
) {
    let pairs = |e: &[f64], x: &[f64]| -> Vec<[f64; 2]> {
        e.iter().zip(x).map(|(e, x)| [*e, *x]).collect()
    };
    Plot::new(id)
        .width(size.x)
        .height(size.y)
        .legend(Legend::default())
        .x_axis_label("e")
        .y_axis_label("resetting state")
        .show(ui, |p| {
            p.line(Line::new("with reset", PlotPoints::from(pairs(e, x))).width(lw));
            if let Some((e, x)) = twin {
                p.line(
                    Line::new("base-linear", PlotPoints::from(pairs(e, x)))
                        .width(lw)
                        .style(LineStyle::dashed_loose()),
                );
            }
            let color = if flash {
                crate::style::RESET_COLOR
            } else {
                egui::Color32::YELLOW
            };
            p.points(
                Points::new("cursor", vec![now])
                    .radius(3.0 + 2.0 * lw)
                    .color(color),
            );
        });
}
