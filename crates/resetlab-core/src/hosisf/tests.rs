use super::*;
use crate::presets::preset;

#[test]
fn explore() {
    let b = preset("set1-fosre").unwrap().build().unwrap();
    let lure = LureForm::from_design(&b).unwrap();
    let w = 2.0 * PI * 0.5;
    let p = hosisf_at(&lure, w, 15).unwrap();
    println!("{:?}", p);
    let dense = (0..100000)
        .map(|k| p.error.value(p.error.period() * k as f64 / 1e5).abs())
        .fold(0.0, f64::max);
    println!(
        "dense {dense:e} rf {:e} rel {:e}",
        p.pseudo_sensitivity,
        (p.pseudo_sensitivity - dense) / dense
    );
}
