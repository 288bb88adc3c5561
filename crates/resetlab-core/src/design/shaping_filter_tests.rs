use super::*;

fn spec(order: usize, nu: f64, k_inf: f64, cap_deg: Option<f64>) -> CsDesignSpec {
    CsDesignSpec {
        order,
        w_r: 2.0 * std::f64::consts::PI * 10.0,
        w_pk: 2.0 * std::f64::consts::PI * 10.0 * nu,
        k_inf,
        phase_cap: cap_deg.map(f64::to_radians),
    }
}

#[test]
fn explore() {
    for (p, nu, k, cap) in [
        (2, 3.24, 0.3, Some(15.0)),
        (2, 3.24, 0.8, None),
        (2, 9.5, 0.3, None),
        (3, 3.24, 0.3, None),
        (3, 3.24, 0.3, Some(15.0)),
        (3, 2.6, 0.3, Some(40.0)),
        (3, 9.5, 0.3, None),
        (1, 1.0, 0.3, None),
    ] {
        let t = std::time::Instant::now();
        let d = design_cs(&spec(p, nu, k, cap)).unwrap();
        println!(
            "p={p} nu={nu} k={k} cap={cap:?}: {:?} phase={:?} peak={:?} a={:?} b={:?} viol={:?} t={:?}",
            d.verdict,
            d.phase_at_peak.map(f64::to_degrees),
            d.peak_w.map(|w| w / d.spec.w_r),
            d.filter.as_ref().map(|f| &f.a),
            d.filter.as_ref().map(|f| &f.b),
            d.residuals.as_ref().map(|r| r.max_violation()),
            t.elapsed()
        );
    }
}
