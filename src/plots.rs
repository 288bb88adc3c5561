//! Plot helpers: log-frequency axes in Hz labelled at decades (and 1-2-5 when zoomed), dB and
//! degree axes at round steps.

use egui_plot::{GridInput, GridMark, Line, Plot, PlotPoints};

/// A curve against time.
pub fn time_line(name: impl Into<String>, t: &[f64], y: &[f64]) -> Line<'static> {
    let pts: Vec<[f64; 2]> = t
        .iter()
        .zip(y)
        .filter(|(_, v)| v.is_finite())
        .map(|(t, v)| [*t, *v])
        .collect();
    Line::new(name.into(), PlotPoints::from(pts))
}

/// The hovered curve's name (empty off a curve) and point.
fn hovered<'a>(pos: &'a egui_plot::HoverPosition<'a>) -> (&'a str, &'a egui_plot::PlotPoint) {
    match pos {
        egui_plot::HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => (plot_name, position),
        egui_plot::HoverPosition::Elsewhere { position } => ("", position),
    }
}

/// Hover readout of a time plot.
pub fn time_label(unit: &'static str) -> impl Fn(&egui_plot::HoverPosition<'_>) -> Option<String> {
    move |pos| {
        let (name, p) = hovered(pos);
        Some(
            format!("{name}\n{:.6} s\n{:.4e} {unit}", p.x, p.y)
                .trim_start()
                .to_string(),
        )
    }
}

/// The y quantity of a frequency plot: where its round ticks go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum YUnit {
    Db,
    Deg,
}

/// A frequency plot: x is log₁₀ f with Hz ticks at decades, y at round dB or degree steps.
pub fn freq_plot(id: &str, y: YUnit, y_label: impl Into<egui::WidgetText>) -> Plot<'static> {
    let steps: &'static [f64] = match y {
        YUnit::Db => DB_STEPS,
        YUnit::Deg => DEG_STEPS,
    };
    Plot::new(id.to_owned())
        .x_grid_spacer(log_hz_marks)
        .x_axis_formatter(hz_axis)
        .y_grid_spacer(move |input| round_marks(input, steps))
        .y_axis_formatter(value_axis)
        .y_axis_label(y_label)
}

/// log₁₀ 2 and log₁₀ 5: the 1-2-5 marks between decades.
const LOG2: f64 = std::f64::consts::LOG10_2;
const LOG5: f64 = 1.0 - std::f64::consts::LOG10_2;

/// Grid marks of a log₁₀-frequency axis: decades (every third, 1 Hz, 1 kHz…, stronger), 2 and
/// 5 between them (labelled once a decade spans ≳ 240 px: their `step_size` is 0.25 decade)
/// and faint lines at 3, 4, 6…9. Over more than 30 decades, egui's own spacing.
pub fn log_hz_marks(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    if hi - lo > 30.0 {
        return egui_plot::log_grid_spacer(10)(input);
    }
    let mut marks = Vec::new();
    for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
        let d0 = d as f64;
        let decade = if d.rem_euclid(3) == 0 { 3.0 } else { 1.0 };
        marks.push((d0, decade));
        marks.push((d0 + LOG2, 0.25));
        marks.push((d0 + LOG5, 0.25));
        for m in [3.0f64, 4.0, 6.0, 7.0, 8.0, 9.0] {
            marks.push((d0 + m.log10(), 0.05));
        }
    }
    marks
        .into_iter()
        .filter(|(v, _)| (lo..=hi).contains(v))
        .map(|(value, step_size)| GridMark { value, step_size })
        .collect()
}

/// A frequency in Hz as a tick label: "1 Hz", "20 Hz", "500 Hz", "1 kHz", "0.05 Hz".
pub fn fmt_hz(f: f64) -> String {
    let (v, unit) = if f >= 1e6 {
        (f / 1e6, "MHz")
    } else if f >= 1e3 {
        (f / 1e3, "kHz")
    } else {
        (f, "Hz")
    };
    if (1e-3..1.0).contains(&v) {
        let decimals = (-v.log10().floor() as usize).min(3);
        format!("{v:.decimals$} {unit}")
    } else if v < 1e-3 {
        format!("{v:.0e} {unit}")
    } else {
        format!("{v:.0} {unit}")
    }
}

/// Tick labels of a log₁₀-frequency axis, in Hz: marks at 1, 2 or 5 × 10ᵏ Hz are labelled,
/// the others (faint grid lines) are not.
pub fn hz_axis(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let x = mark.value;
    let frac = x - x.floor();
    let nice = [0.0, LOG2, LOG5, 1.0]
        .iter()
        .any(|m| (frac - m).abs() < 1e-6);
    if !nice {
        return String::new();
    }
    // Round to the nearest 1-2-5 value (log₁₀ of it is not exact in floating point).
    let f = 10f64.powf(x);
    let p = 10f64.powf(x.floor());
    let m = (f / p).round();
    fmt_hz(m * p)
}

/// Round steps of a dB axis (10, 20, 40 dB for the usual ranges).
pub const DB_STEPS: &[f64] = &[
    0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 40.0, 200.0, 1000.0, 2000.0,
    10_000.0,
];
/// Round steps of a degree axis (15°, 45°, 90°, 180°…).
pub const DEG_STEPS: &[f64] = &[
    0.01, 0.05, 0.1, 0.5, 1.0, 5.0, 15.0, 45.0, 90.0, 180.0, 360.0, 720.0, 1440.0, 2880.0,
];

/// Grid marks at round `steps`: the labelled step is the smallest whose spacing is ≥ 30 px
/// (egui labels y ticks from 20 px on, opaque from 30), a finer one below 20 px for faint lines
/// and a coarser one for strong lines, each dividing the next so the grid stays regular.
pub fn round_marks(input: GridInput, steps: &[f64]) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    // base_step_size is the value of egui's minimum grid spacing, 8 px.
    let per_px = input.base_step_size / 8.0;
    if !(lo.is_finite() && hi.is_finite() && per_px > 0.0) || hi <= lo {
        return Vec::new();
    }
    let divides = |a: f64, b: f64| ((b / a) - (b / a).round()).abs() < 1e-9;
    let Some(k) = steps.iter().position(|s| s / per_px >= 30.0) else {
        return egui_plot::log_grid_spacer(10)(input);
    };
    let label = steps[k];
    let fine = steps[..k]
        .iter()
        .rev()
        .find(|s| divides(**s, label) && **s / per_px < 20.0 && **s / per_px >= 8.0);
    let coarse = steps[k + 1..].iter().find(|s| divides(label, **s));
    let mut marks: Vec<GridMark> = Vec::new();
    for step in fine.into_iter().chain([&label]).chain(coarse) {
        let n = (hi - lo) / step;
        if n > 1000.0 {
            continue;
        }
        for i in ((lo / step).ceil() as i64)..=((hi / step).floor() as i64) {
            marks.push(GridMark {
                value: i as f64 * step,
                step_size: *step,
            });
        }
    }
    // One mark per value: the one of the coarsest step (the strongest line, the label).
    marks.sort_by(|a, b| {
        a.value
            .total_cmp(&b.value)
            .then(b.step_size.total_cmp(&a.step_size))
    });
    marks.dedup_by(|b, a| (a.value - b.value).abs() < 1e-9 * a.step_size);
    marks
}

/// A y tick label: the value with as many decimals as its step needs ("-40", "0.5").
pub fn value_axis(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let decimals = (-(mark.step_size.log10()) + 1e-9).ceil().clamp(0.0, 6.0) as usize;
    let v = if mark.value.abs() < 1e-9 * mark.step_size {
        0.0
    } else {
        mark.value
    };
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The labels egui draws on a log-frequency x axis `px_per_decade` wide over `bounds`: it
    /// skips a tick whose `step_size` spans ≤ 60 px (the x axis's label spacing).
    fn x_labels(bounds: (f64, f64), px_per_decade: f64) -> Vec<String> {
        let input = GridInput {
            bounds,
            base_step_size: 8.0 / px_per_decade,
        };
        log_hz_marks(input)
            .into_iter()
            .filter(|m| m.step_size * px_per_decade > 60.0)
            .map(|m| hz_axis(m, &(bounds.0..=bounds.1)))
            .filter(|s| !s.is_empty())
            .collect()
    }

    #[test]
    fn frequency_ticks_are_labelled_at_decades_and_1_2_5_when_zoomed() {
        // 0.1…1000 Hz across 880 px (the Bode view): one label per decade.
        assert_eq!(
            x_labels((-1.0, 3.0), 220.0),
            ["0.1 Hz", "1 Hz", "10 Hz", "100 Hz", "1 kHz"]
        );
        // Zoomed to 1…100 Hz across the same width: 1, 2, 5 in every decade.
        assert_eq!(
            x_labels((0.0, 2.0), 440.0),
            ["1 Hz", "2 Hz", "5 Hz", "10 Hz", "20 Hz", "50 Hz", "100 Hz"]
        );
        // Eight decades in 300 px: only every third decade (1 Hz, 1 kHz) keeps its label.
        assert_eq!(x_labels((-2.0, 6.0), 37.5), ["1 Hz", "1 kHz", "1 MHz"]);
        // Sub-hertz and kilohertz names.
        assert_eq!(fmt_hz(0.05), "0.05 Hz");
        assert_eq!(fmt_hz(0.002), "0.002 Hz");
        assert_eq!(fmt_hz(20_000.0), "20 kHz");
    }

    /// The y labels egui draws (ticks whose step spans > 20 px) on a `px`-high axis.
    fn y_labels(bounds: (f64, f64), px: f64, steps: &[f64]) -> Vec<f64> {
        let per_px = (bounds.1 - bounds.0) / px;
        let input = GridInput {
            bounds,
            base_step_size: 8.0 * per_px,
        };
        round_marks(input, steps)
            .into_iter()
            .filter(|m| m.step_size / per_px > 20.0)
            .map(|m| value_axis(m, &(bounds.0..=bounds.1)).parse().unwrap())
            .collect()
    }

    #[test]
    fn db_and_degree_ticks_are_at_round_steps() {
        // −120…10 dB on 300 px: every 20 dB.
        assert_eq!(
            y_labels((-120.0, 10.0), 300.0, DB_STEPS),
            [-120.0, -100.0, -80.0, -60.0, -40.0, -20.0, 0.0]
        );
        // −3…1 dB on 200 px: every 1 dB (0.5 dB would be 25 px apart, under 30).
        assert_eq!(
            y_labels((-3.0, 1.0), 200.0, DB_STEPS),
            [-3.0, -2.0, -1.0, 0.0, 1.0]
        );
        // −3…1 dB on 400 px: every 0.5 dB.
        assert_eq!(
            y_labels((-3.0, 1.0), 400.0, DB_STEPS),
            [-3.0, -2.5, -2.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0]
        );
        // −270…0° on 300 px: every 45°; −180…180° on 150 px: every 90°.
        assert_eq!(
            y_labels((-270.0, 0.0), 300.0, DEG_STEPS),
            [-270.0, -225.0, -180.0, -135.0, -90.0, -45.0, 0.0]
        );
        assert_eq!(
            y_labels((-180.0, 180.0), 150.0, DEG_STEPS),
            [-180.0, -90.0, 0.0, 90.0, 180.0]
        );
    }
}
