//! Where the plant G comes from, besides its factors: a transfer function typed as text, measured
//! FRF data (a CSV file, each of its variations kept for the Bode view, the first one the plant),
//! and a rational model fitted to that data. Plain functions of the design and the app state; the
//! Loop view asks for them by `Action`s, the app shell and `Action::edit` apply them.

use resetlab_core::catalogue::FactorSpec;
use resetlab_core::design::{Block, Design, HosidfOf};
use resetlab_core::fit::{fit_frf, FitOptions, FitResult};
use resetlab_core::frf::{parse_csv, FrfData};

use crate::state::{AppState, PlantFit};
use crate::store::Store;

/// The fit orders the Loop view offers (the core's 1 … 40) and its default.
pub const FIT_ORDERS: std::ops::RangeInclusive<usize> = 1..=resetlab_core::fit::FIT_ORDER_MAX;
pub const FIT_ORDER_DEFAULT: usize = 8;

pub use crate::analysis::measured_plant as measured;

/// The plant as text that [`typed`] reads back exactly: a version-1 plant, or a general loop's
/// plant of one `tf` factor; `None` for any other plant.
pub fn tf_text(d: &Design) -> Option<String> {
    match &d.loop_ {
        None => Some(ratio_text(&d.plant.num, &d.plant.den)),
        Some(l) => match l.plant.factors.as_slice() {
            [FactorSpec::Tf { num, den }] => Some(ratio_text(num, den)),
            _ => None,
        },
    }
}

/// num/den (descending powers of s) as text that [`parse_plant`] reads back exactly.
pub fn ratio_text(num: &[f64], den: &[f64]) -> String {
    let wrap = |c: &[f64]| {
        let p = poly_text(c);
        if p.contains(' ') {
            format!("({p})")
        } else {
            p
        }
    };
    format!("{}/{}", wrap(num), wrap(den))
}

/// A plant typed as text: (num, den) in descending powers of s, or the core's message ("at
/// character N: …").
pub fn parse_plant(text: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
    resetlab_core::lti::parse_tf(text).map_err(|e| e.to_string())
}

/// A number as `parse_tf` reads it back to the same bits (the shortest form Rust prints).
fn number_text(a: f64) -> String {
    if a == 0.0 || (1e-4..1e6).contains(&a.abs()) {
        format!("{a}")
    } else {
        format!("{a:e}")
    }
}

/// Descending coefficients as `2 s^2 - 0.5 s + 3`.
fn poly_text(c: &[f64]) -> String {
    let n = c.len();
    let mut out = String::new();
    for (i, &a) in c.iter().enumerate() {
        let power = n - 1 - i;
        if a == 0.0 && !(out.is_empty() && power == 0) {
            continue;
        }
        let s = match power {
            0 => String::new(),
            1 => "s".into(),
            p => format!("s^{p}"),
        };
        let term = match (a.abs() == 1.0, s.is_empty()) {
            (_, true) => number_text(a.abs()),
            (true, false) => s,
            (false, false) => format!("{} {s}", number_text(a.abs())),
        };
        match (out.is_empty(), a < 0.0) {
            (true, true) => out = format!("-{term}"),
            (true, false) => out = term,
            (false, true) => out.push_str(&format!(" - {term}")),
            (false, false) => out.push_str(&format!(" + {term}")),
        }
    }
    out
}

/// The design with the plant typed as `text`: a version-1 design keeps its form (its plant's
/// num/den, so the paper's rules stay as they are), a general loop's plant becomes one `tf`
/// factor. The error is the core's ("at character N: …").
pub fn typed(d: &Design, text: &str) -> Result<Design, String> {
    let (num, den) = parse_plant(text)?;
    let mut out = d.clone();
    match out.loop_.as_mut() {
        None => {
            out.plant.num = num;
            out.plant.den = den;
        }
        Some(l) => l.plant = Block::of(FactorSpec::Tf { num, den }),
    }
    Ok(out)
}

/// The variations of a CSV text named after its file (`stage_pos_a.csv` → `stage_pos_a`); the
/// error is the core's one line naming the line and column.
pub fn read_frf(source: &str, text: &str) -> Result<Vec<FrfData>, String> {
    let stem = std::path::Path::new(source)
        .file_stem()
        .map_or_else(|| source.to_string(), |s| s.to_string_lossy().into_owned());
    parse_csv(text, &stem).map_err(|e| e.to_string())
}

/// The design with `data` as its plant (a version-1 design becomes its general loop: only a
/// block holds data).
pub fn with_data(d: &Design, data: FrfData) -> Result<Design, String> {
    let plant = Block::of(FactorSpec::Frf(data));
    match &d.loop_ {
        None => d.with_plant(plant).map_err(|e| e.to_string()),
        Some(_) => {
            let mut out = d.clone();
            if let Some(l) = out.loop_.as_mut() {
                l.plant = plant;
            }
            Ok(out)
        }
    }
}

/// Whether a file is FRF data by its name (`.csv`, `.txt`) rather than a design JSON.
pub fn is_frf_file(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    lower.ends_with(".csv") || lower.ends_with(".txt")
}

/// Load FRF data as the plant: the first variation in the plant, all kept in
/// `state.plant_variations`, the design built once (adopted by the store). The notice, or
/// (starting with "Error") why nothing changed.
pub fn load_frf(
    state: &mut AppState,
    store: &mut Store,
    source: &str,
    text: &str,
) -> Result<String, String> {
    let variations = read_frf(source, text).map_err(|e| format!("Error: {source}: {e}"))?;
    let Some(first) = variations.first().cloned() else {
        return Err(format!("Error: {source} holds no FRF data"));
    };
    let design = with_data(&state.shared.design, first.clone())
        .map_err(|e| format!("Error: {source}: {e}"))?;
    let built = store
        .build(&design)
        .map_err(|e| format!("Error: {source}: the design with this plant does not build: {e}"))?;
    let shared = &mut state.shared;
    shared.design = design;
    store.adopt(&shared.design, built);
    // A general loop has no CgLp of its own: its lead is a factor of C_pos.
    for of in [&mut shared.of, &mut shared.norm_of] {
        if *of == HosidfOf::Cglp {
            *of = HosidfOf::OpenLoop;
        }
    }
    let n = variations.len();
    state.plant_variations = variations;
    state.plant_fit = None;
    let others = if n > 1 {
        format!(
            " ({} more variations drawn beside it on the Bode view)",
            n - 1
        )
    } else {
        String::new()
    };
    Ok(format!(
        "the plant is the measured FRF '{}' from {source}, {} points{others}; the time views and H_β need a model: fit one in the Loop view",
        first.name,
        first.len()
    ))
}

/// Fit the plant's data with `order` poles (inline, in the frame: for 1600 points about 40 ms at
/// order 8, half a second at order 40).
pub fn fit(data: &FrfData, order: usize) -> PlantFit {
    PlantFit {
        data: data.clone(),
        order,
        result: fit_frf(data, &FitOptions::new(order)).map_err(|e| e.to_string()),
    }
}

/// The fitted model as a state-space factor.
pub fn model_factor(fit: &FitResult) -> Result<FactorSpec, String> {
    let ss = fit.state_space().map_err(|e| e.to_string())?;
    Ok(FactorSpec::Ss {
        a: (0..ss.a.nrows())
            .map(|i| ss.a.row(i).iter().copied().collect())
            .collect(),
        b: ss.b.iter().copied().collect(),
        c: ss.c.iter().copied().collect(),
        d: ss.d,
    })
}

/// Fit the current plant's data (the fit is kept in `state.plant_fit`).
pub fn fit_plant(state: &mut AppState, order: usize) {
    state.plant_fit = measured(&state.shared.design).map(|data| fit(data, order));
}

/// Replace the measured plant's data by the fitted model (the data stays a variation, drawn
/// beside it on the Bode view). Nothing happens without a fit of the current data.
pub fn use_model(state: &mut AppState) {
    let Some(fit) = state.plant_fit.take() else {
        return;
    };
    let Ok(result) = &fit.result else {
        state.plant_fit = Some(fit);
        return;
    };
    let model = match model_factor(result) {
        Ok(m) => m,
        Err(e) => {
            // Shown where the fit's errors are (the Loop view's fit row).
            let e = format!("its model cannot be realised: {e}");
            state.plant_fit = Some(PlantFit {
                result: Err(e),
                ..fit
            });
            return;
        }
    };
    let Some(l) = state.shared.design.loop_.as_mut() else {
        return;
    };
    let data =
        (l.plant.factors.iter_mut()).find(|f| matches!(f, FactorSpec::Frf(d) if *d == fit.data));
    if let Some(f) = data {
        *f = model;
        if !state.plant_variations.contains(&fit.data) {
            state.plant_variations.insert(0, fit.data);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use resetlab_core::presets::preset;

    #[test]
    fn the_plants_text_reads_back_to_the_same_coefficients() {
        for (num, den) in [
            (vec![3.038e4], vec![1.0, 0.7413, 243.3]),
            (vec![-2.5e-7, 0.0, 1.0], vec![1.0, 1e7, -3.0]),
            (vec![1.0], vec![0.1, 1.0]),
        ] {
            let mut d = preset("set1-sosre").expect("preset");
            d.plant.num = num.clone();
            d.plant.den = den.clone();
            let text = tf_text(&d).expect("a v1 plant");
            let back = typed(&d, &text).expect(&text);
            assert_eq!((back.plant.num, back.plant.den), (num, den), "{text}");
        }
        let d = preset("set1-sosre").expect("preset");
        assert_eq!(
            tf_text(&d).as_deref(),
            Some("30380/(s^2 + 0.7413 s + 243.3)")
        );
        let e = typed(&d, "1/(s^2 +").expect_err("incomplete");
        assert!(e.starts_with("at character 9"), "{e}");
    }

    #[test]
    fn a_general_loops_typed_plant_is_one_tf_factor() {
        let d = preset("set1-sosre").expect("preset");
        let g = d.to_general().expect("general");
        let typed_g = typed(&g, "1/(s+1)").expect("parses");
        let l = typed_g.loop_.expect("still general");
        assert_eq!(
            l.plant,
            Block::of(FactorSpec::Tf {
                num: vec![1.0],
                den: vec![1.0, 1.0]
            })
        );
        assert!(is_frf_file("Stage.CSV") && is_frf_file("a.txt") && !is_frf_file("d.json"));
    }
}
