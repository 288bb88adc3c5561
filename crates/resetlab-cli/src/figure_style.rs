//! What the figures share with the app's plots, so a figure reads like the view it comes from:
//! the core's palette (one colour per harmonic, one line style per design), frequency ticks at
//! decades labelled as numbers (0.1, 1, 10, 100, 1k), and the legend beside the data, never over
//! a curve.

use plotters::coord::Shift;
use plotters::element::{DashedPathElement, DottedPathElement};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use resetlab_core::palette::{Dash, Rgb};

/// A colour of the core's palette.
pub const fn rgb([r, g, b]: Rgb) -> RGBColor {
    RGBColor(r, g, b)
}

/// ψ and |S_∞|: the app draws them in the theme's strongest text colour, black on white.
pub const INK: RGBColor = BLACK;

/// Width of the curves (px).
const LINE_WIDTH: u32 = 2;

/// An SVG drawing area and the results of drawing on it.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
pub type Drawn = Result<(), Box<dyn std::error::Error>>;

/// The label of a tick at `f` Hz on a log axis: the decades as plain numbers, "0.1", "1", "10",
/// "100", then "1k", "10k", "1M" (the app's "1 kHz" with the unit in the axis title); nothing at
/// any other tick.
pub fn decade_label(f: f64) -> String {
    let k = f.log10().round();
    if !(f > 0.0 && (f.log10() - k).abs() < 1e-9) {
        return String::new();
    }
    let k = k as i32;
    let scaled = |unit: i32, suffix: &str| format!("{}{suffix}", 10i64.pow((k - unit) as u32));
    match k {
        ..=-1 => format!("{:.*}", k.unsigned_abs() as usize, 10f64.powi(k)),
        0..=2 => scaled(0, ""),
        3..=5 => scaled(3, "k"),
        6..=8 => scaled(6, "M"),
        _ => scaled(9, "G"),
    }
}

/// The label of a tick on a linear axis: as many decimals as the value needs ("-40", "0.5",
/// "0.005"), as the app writes its dB and degree ticks, not plotters' "-40.0".
pub fn value_label(v: &f64) -> String {
    let printer = plotters::data::float::FloatPrettyPrinter {
        allow_scientific: false,
        min_decimal: 0,
        max_decimal: 5,
    };
    printer.print(*v)
}

/// The decades in `lo..=hi` (Hz), and the 2…9 multiples between them for the faint grid.
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut decades, mut minor) = (Vec::new(), Vec::new());
    for k in (lo.log10().floor() as i32)..=(hi.log10().ceil() as i32) {
        let d = 10f64.powi(k);
        decades.push(d);
        minor.extend((2..10).map(|m| f64::from(m) * d));
    }
    let inside = |v: &f64| (lo * (1.0 - 1e-12)..=hi * (1.0 + 1e-12)).contains(v);
    decades.retain(inside);
    minor.retain(inside);
    (decades, minor)
}

/// A marker of simulated or tabulated points.
#[derive(Clone, Copy)]
pub enum Marker {
    Filled,
    Hollow,
    Cross,
    Triangle,
}

/// A marker at `p` (data or pixel coordinates).
pub fn marker<DB: DrawingBackend, C: Clone + 'static>(
    m: Marker,
    p: C,
    c: RGBColor,
) -> DynElement<'static, DB, C> {
    match m {
        Marker::Filled => Circle::new(p, 4, c.filled()).into_dyn(),
        Marker::Hollow => Circle::new(p, 6, c.stroke_width(1)).into_dyn(),
        Marker::Cross => Cross::new(p, 5, c.stroke_width(2)).into_dyn(),
        Marker::Triangle => TriangleMarker::new(p, 5, c.filled()).into_dyn(),
    }
}

fn px(x: f32) -> i32 {
    x.round() as i32
}

/// A polyline in `dash`'s style: the app's dash length and golden-ratio gap, or dots of the
/// line's width, as egui_plot draws them.
pub fn styled_line<X, Y, DB>(
    ch: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    pts: Vec<(f64, f64)>,
    color: RGBColor,
    dash: Dash,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
    DB: DrawingBackend,
{
    let style = color.stroke_width(LINE_WIDTH);
    match dash {
        Dash::Solid => ch.draw_series(LineSeries::new(pts, style)).map(drop),
        Dash::Dashed { length } => ch
            .draw_series(DashedLineSeries::new(
                pts,
                px(length),
                px(dash.gap()),
                style,
            ))
            .map(drop),
        Dash::Dotted { spacing } => ch
            .draw_series(DottedLineSeries::new(pts, 0, px(spacing), move |c| {
                Circle::new(c, LINE_WIDTH / 2 + 1, color.filled())
            }))
            .map(drop),
    }
}

/// What a legend entry shows beside its name.
pub enum Sample {
    Line(RGBColor, Dash),
    Mark(Marker, RGBColor),
    Band(RGBColor),
}

/// Font of titles and legends.
pub const FONT: (&str, u32) = ("sans-serif", 13);

/// Width (px) a legend of these names needs beside the chart.
pub fn legend_width<'a>(names: impl IntoIterator<Item = &'a str>) -> u32 {
    let chars = names.into_iter().map(|n| n.chars().count()).max();
    (chars.unwrap_or(0) as u32 * 7 + 56).max(120)
}

/// The legend, one entry per row from the top of `area` (the strip right of the chart).
pub fn legend(area: &Area<'_>, top: i32, entries: &[(&str, Sample)]) -> Drawn {
    let (x0, x1) = (8, 40);
    for (i, (name, sample)) in entries.iter().enumerate() {
        let y = top + 20 * i as i32;
        let seg = vec![(x0, y), (x1, y)];
        match *sample {
            Sample::Line(c, Dash::Solid) => {
                area.draw(&PathElement::new(seg, c.stroke_width(LINE_WIDTH)))?;
            }
            Sample::Line(c, dash @ Dash::Dashed { length }) => area.draw(
                &DashedPathElement::new(seg, px(length), px(dash.gap()), c.stroke_width(2)),
            )?,
            Sample::Line(c, Dash::Dotted { spacing }) => {
                area.draw(&DottedPathElement::new(seg, 0, px(spacing), move |p| {
                    Circle::new(p, LINE_WIDTH / 2 + 1, c.filled())
                }))?;
            }
            Sample::Mark(m, c) => area.draw(&marker(m, ((x0 + x1) / 2, y), c))?,
            Sample::Band(c) => {
                area.draw(&Rectangle::new([(x0, y - 6), (x1, y + 6)], c.filled()))?;
            }
        }
        let font = FONT
            .into_text_style(area)
            .pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(name.to_string(), (x1 + 8, y), font))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decades_are_labelled_as_numbers_and_nothing_else_is() {
        let want = [
            (0.01, "0.01"),
            (0.1, "0.1"),
            (1.0, "1"),
            (10.0, "10"),
            (100.0, "100"),
            (1000.0, "1k"),
            (1e4, "10k"),
            (1e6, "1M"),
        ];
        for (f, label) in want {
            assert_eq!(decade_label(f), label, "{f}");
        }
        // The decades as a log axis computes them (10^k, not exactly the literal).
        assert_eq!(decade_label(10f64.powf(-1.0)), "0.1");
        assert_eq!(decade_label(10f64.powf(3.0)), "1k");
        for f in [
            0.2, 0.5, 2.0, 3.0, 20.0, 50.0, 200.0, 500.0, 2000.0, 0.0, -10.0,
        ] {
            assert_eq!(decade_label(f), "", "{f}");
        }
    }

    #[test]
    fn linear_ticks_have_the_decimals_they_need() {
        for (v, label) in [
            (100.0, "100"),
            (-40.0, "-40"),
            (0.0, "0"),
            (0.5, "0.5"),
            (1.2, "1.2"),
        ] {
            assert_eq!(value_label(&v), label);
        }
        assert_eq!(value_label(&0.005), "0.005");
    }

    #[test]
    fn log_ticks_are_the_decades_and_their_multiples_inside_the_range() {
        let (d, m) = log_ticks(0.1, 500.0);
        assert_eq!(d, [0.1, 1.0, 10.0, 100.0]);
        assert_eq!(m.len(), 8 * 3 + 4);
        assert!(m.iter().all(|v| (0.1..=500.0).contains(v)));
        assert!((m[0] - 0.2).abs() < 1e-15 && m.last() == Some(&500.0));
    }
}
