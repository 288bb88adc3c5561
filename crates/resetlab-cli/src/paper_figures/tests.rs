use super::*;

/// A figure of two harmonics of two designs, drawn: the app's colours of n = 1 and n = 3
/// (src/style.rs: 0, 114, 189 and 217, 83, 25) are in the SVG, the frequency ticks are the
/// decades as numbers, and the legend lies right of the data area.
#[test]
fn a_figure_has_the_app_colours_decade_ticks_and_the_legend_outside() {
    let f = log_space(0.1, 500.0, 50);
    let series = ["fig-fosre", "fig-sosre"]
        .into_iter()
        .flat_map(|name| [1, 3].map(|n| (name, n)))
        .map(|(name, n)| {
            let pts = f
                .iter()
                .map(|&x| (x, -20.0 * x.log10() / n as f64))
                .collect();
            Series::new(format!("{name} n={n}"), harmonic_style(name, n), pts)
        })
        .collect();
    let fig = Figure {
        file: "fig_style_test".into(),
        title: "style".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "magnitude (dB)".into(),
        log_x: true,
        series,
        hline: None,
    };
    let dir = std::env::temp_dir().join(format!("resetlab-style-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    fig.write(&dir).unwrap();
    let svg = std::fs::read_to_string(dir.join("fig_style_test.svg")).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert!(svg.contains("#0072BD"), "harmonic 1");
    assert!(svg.contains("#D95319"), "harmonic 3");
    // Every text of the SVG: its x and its content.
    let texts: Vec<(f64, &str)> = svg
        .split("<text ")
        .skip(1)
        .map(|t| {
            let x = t.split("x=\"").nth(1).and_then(|x| x.split('"').next());
            let body = t.split_once('>').map_or("", |b| b.1);
            let body = body.split("</text>").next().unwrap_or("").trim();
            (x.and_then(|x| x.parse().ok()).unwrap_or(f64::NAN), body)
        })
        .collect();
    let has = |label: &str| texts.iter().any(|t| t.1 == label);
    for tick in ["0.1", "1", "10", "100"] {
        assert!(has(tick), "{tick}");
    }
    for bad in ["1.0", "10.0", "100.0", "0.2", "2", "50", "500"] {
        assert!(!has(bad), "{bad}");
    }
    // Every legend entry starts right of the chart (900 px wide).
    let x_of = |name: &str| texts.iter().find(|t| t.1 == name).map(|t| t.0);
    for name in ["fig-fosre n=1", "fig-sosre n=3"] {
        assert!(
            x_of(name).is_some_and(|x| x > 900.0),
            "{name}: {:?}",
            x_of(name)
        );
    }
}
