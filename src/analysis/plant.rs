//! The plant beside its measurements, for the Bode view: each measured variation's points (the
//! app state's plant variations, and the plant's own data when it is measured) and the plant's
//! model G(jω) on a grid over the views' band and the data's, so that data and model are seen
//! together (a fitted model beside the data it was fitted to).

use resetlab_core::design::{BuiltDesign, Design};
use resetlab_core::frf::FrfData;
use resetlab_core::units::{db, hz_to_rad_s, log_space};
use resetlab_core::Complex64;

use resetlab_core::catalogue::FactorSpec;

/// One plant response: its name and its points (Hz, dB, degrees in (−180°, 180°]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlantSeries {
    pub name: String,
    pub f_hz: Vec<f64>,
    pub db: Vec<f64>,
    pub deg: Vec<f64>,
}

/// The measured variations and the plant's model, when there is one (a measured plant is its
/// data: no curve beside it).
#[derive(Debug, Clone, PartialEq)]
pub struct PlantCurves {
    pub data: Vec<PlantSeries>,
    pub model: Option<PlantSeries>,
}

/// The plant's measured data (its first `frf` factor), if the plant is measured.
pub fn measured_plant(d: &Design) -> Option<&FrfData> {
    let l = d.loop_.as_ref()?;
    l.plant.factors.iter().find_map(|f| match f {
        FactorSpec::Frf(data) => Some(data),
        _ => None,
    })
}

/// The curves of the plant beside its data; `None` when there is no data to show (the Bode
/// view is then as it always was).
pub fn plant_curves(
    design: &Design,
    built: Option<&BuiltDesign>,
    variations: &[FrfData],
) -> Option<PlantCurves> {
    let mut data: Vec<&FrfData> = variations.iter().collect();
    if let Some(m) = measured_plant(design).filter(|m| !variations.contains(m)) {
        data.insert(0, m);
    }
    if data.is_empty() {
        return None;
    }
    let series = data
        .iter()
        .map(|d| {
            let values = d.values();
            PlantSeries {
                name: d.name.clone(),
                f_hz: d.freq_hz.clone(),
                db: values.iter().map(|g| db(g.norm())).collect(),
                deg: values.iter().map(|g| g.arg().to_degrees()).collect(),
            }
        })
        .collect();
    Some(PlantCurves {
        data: series,
        model: built.and_then(|b| model_curve(b, &data)),
    })
}

/// G(jω) of a modelled plant from 0.1 Hz (or the data's start) to 1 kHz (or the data's end).
fn model_curve(b: &BuiltDesign, data: &[&FrfData]) -> Option<PlantSeries> {
    let first = |d: &&FrfData| d.freq_hz.first().copied();
    let last = |d: &&FrfData| d.freq_hz.last().copied();
    let lo = data.iter().filter_map(first).fold(0.1, f64::min);
    let hi = data.iter().filter_map(last).fold(1000.0, f64::max);
    let f_hz = log_space(lo, hi, 600);
    let s = |f: f64| Complex64::new(0.0, hz_to_rad_s(f));
    let g: Vec<Complex64> = match b.general() {
        // A measured plant is its data.
        Some(g) if g.plant.w_max().is_finite() => return None,
        Some(g) => f_hz.iter().map(|&f| g.plant.eval(s(f))).collect(),
        None => (f_hz.iter())
            .map(|&f| b.plant.freq_response(hz_to_rad_s(f)))
            .collect(),
    };
    if !g.iter().all(|v| v.norm().is_finite() && v.norm() > 0.0) {
        return None;
    }
    Some(PlantSeries {
        name: "G (model)".into(),
        f_hz,
        db: g.iter().map(|v| db(v.norm())).collect(),
        deg: g.iter().map(|v| v.arg().to_degrees()).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use resetlab_core::frf::FrfData;
    use resetlab_core::presets::preset;

    #[test]
    fn a_modelled_plant_is_drawn_over_its_data_band_and_a_measured_one_is_its_data() {
        let d = preset("set1-sosre").expect("preset");
        let b = d.build().expect("builds");
        let g = b.plant.clone();
        let f: Vec<f64> = log_space(0.5, 5000.0, 50);
        let values = f.iter().map(|&f| g.freq_response(hz_to_rad_s(f))).collect();
        let data = FrfData::new("stage", f.clone(), values).expect("valid");
        assert!(plant_curves(&d, Some(&b), &[]).is_none());
        let c = plant_curves(&d, Some(&b), std::slice::from_ref(&data)).expect("data");
        let model = c.model.expect("a model");
        assert_eq!((model.f_hz[0], model.f_hz[599]), (0.1, 5000.0));
        assert_eq!(c.data.len(), 1);
        assert!((c.data[0].db[10] - db(g.freq_response(hz_to_rad_s(f[10])).norm())).abs() < 1e-12);
        let m = crate::plant::with_data(&d, data).expect("measured");
        let mb = m.build().expect("builds");
        let c = plant_curves(&m, Some(&mb), &[]).expect("its own data");
        assert!(c.model.is_none() && c.data.len() == 1);
    }
}
