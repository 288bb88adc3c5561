use super::job::refinement_order;
use super::*;
use crate::presets::preset;
use crate::psi::{psi_response, PsiMethod};
use crate::sim::{Budget, ResetLaw};
use crate::stability::Verdict;
use crate::units::{hz_to_rad_s, rad_s_to_hz};

fn metric(kind: MetricKind, place: Option<Place>) -> Metric {
    Metric::new(kind, place, 15, ResetLaw::Exact).unwrap()
}

fn plan(name: &str, x: Axis, y: Axis, m: Metric) -> MapPlan {
    MapPlan::new(&preset(name).unwrap(), MapSpec { x, y, metric: m }).unwrap()
}

fn fosre_axes(nx: usize, ny: usize) -> (Axis, Axis) {
    (
        Axis::new("gamma", -0.4, 0.6, nx, false).unwrap(),
        Axis::new("w_ra_hz", 1.0, 4.0, ny, true).unwrap(),
    )
}

/// The single-design result, by the calls the CLI's commands make.
fn direct(d: &crate::design::Design, kind: MetricKind, at_hz: f64) -> Result<f64> {
    let w = hz_to_rad_s(at_hz);
    Ok(match kind {
        MetricKind::PhaseMarginDeg => d.build()?.margins()?.phase_margin_deg,
        MetricKind::CrossoverHz => d.build()?.margins()?.crossover_hz,
        MetricKind::PseudoSensitivity => {
            d.build()?.closed_loop_hosisf(&[w], 15)?.pseudo_sensitivity[0]
        }
        MetricKind::Sigma2Percent => d.build()?.closed_loop_hosisf(&[w], 15)?.sigma2_percent[0],
        MetricKind::PsiDeg => psi_response(
            &d.element.as_ref().unwrap().build()?,
            &[w],
            PsiMethod::Exact,
        )?
        .psi[0]
            .to_degrees(),
        MetricKind::WLbHz => rad_s_to_hz(
            psi_response(
                &d.element.as_ref().unwrap().build()?,
                &[w],
                PsiMethod::Exact,
            )?
            .w_lb[0],
        ),
        MetricKind::HBeta => match d.build()?.h_beta()?.verdict {
            Verdict::Holds => 1.0,
            Verdict::NotChecked => 0.0,
            Verdict::Fails => -1.0,
        },
        _ => unreachable!(),
    })
}

#[test]
fn random_cells_equal_the_single_design_result_bit_for_bit() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = |n: usize| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as usize
    };
    let base = preset("set1-fosre").unwrap();
    for kind in [
        MetricKind::PhaseMarginDeg,
        MetricKind::CrossoverHz,
        MetricKind::PseudoSensitivity,
        MetricKind::Sigma2Percent,
        MetricKind::PsiDeg,
        MetricKind::WLbHz,
        MetricKind::HBeta,
    ] {
        let place = (kind.needs() != Needs::Nothing).then_some(Place::At { hz: 10.0 });
        let (x, y) = fosre_axes(17, 9);
        let p = plan("set1-fosre", x.clone(), y.clone(), metric(kind, place));
        for _ in 0..3 {
            let (i, j) = (next(17), next(9));
            let mut d = base.clone();
            d.set_param("gamma", x.value(i)).unwrap();
            d.set_param("w_ra_hz", y.value(j)).unwrap();
            let want = direct(&d, kind, 10.0).map_err(|e| e.to_string());
            let got = p.cell(j * 17 + i);
            match (&got, &want) {
                (Ok(a), Ok(b)) => assert_eq!(a.to_bits(), b.to_bits(), "{kind:?} at ({i}, {j})"),
                _ => assert_eq!(got, want, "{kind:?} at ({i}, {j})"),
            }
        }
    }
}

#[test]
fn a_band_is_the_peak_of_the_prediction_over_its_grid() {
    let place = Place::Peak {
        lo_hz: 1.0,
        hi_hz: 100.0,
        points: 7,
    };
    let (x, y) = fosre_axes(2, 2);
    let p = plan(
        "set1-fosre",
        x,
        y,
        metric(MetricKind::PseudoSensitivity, Some(place)),
    );
    let d = p.design_at(1, 1).unwrap();
    let w = crate::units::checked_hz_list("f", &place.hz()).unwrap();
    let r = d.build().unwrap().closed_loop_hosisf(&w, 15).unwrap();
    let peak = r
        .pseudo_sensitivity
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(p.cell(3).unwrap().to_bits(), peak.to_bits());
}

#[test]
fn serial_and_parallel_maps_are_identical() {
    let (x, y) = fosre_axes(7, 5);
    for m in [
        metric(MetricKind::PhaseMarginDeg, None),
        metric(MetricKind::PseudoSensitivity, Some(Place::At { hz: 10.0 })),
    ] {
        let p = plan("set1-fosre", x.clone(), y.clone(), m);
        let serial = MapJob::new(p.clone()).finish();
        let parallel = compute_parallel(p.clone());
        assert_eq!(serial.cells.len(), 35);
        for (a, b) in serial.cells.iter().zip(&parallel.cells) {
            match (a, b) {
                (Some(Ok(a)), Some(Ok(b))) => assert_eq!(a.to_bits(), b.to_bits()),
                _ => assert_eq!(a, b),
            }
        }
        // Batches on the job, as the app would run them.
        let mut job = MapJob::new(p);
        while !job.advance_parallel(4).done {}
        assert_eq!(job.partial(), &parallel);
    }
}

#[test]
fn refinement_shows_only_final_values_and_covers_the_map_early() {
    let (x, y) = fosre_axes(9, 6);
    let p = plan("set1-fosre", x, y, metric(MetricKind::PhaseMarginDeg, None));
    let fin = MapJob::new(p.clone()).finish();
    let mut job = MapJob::new(p);
    let mut views = 0;
    while !job.is_done() {
        let prog = job.advance(Budget::Steps(3));
        let m = job.partial();
        for j in 0..6 {
            for i in 0..9 {
                if let Some(c) = m.get(i, j) {
                    assert_eq!(Some(c), fin.get(i, j));
                }
                if let Some(((i0, j0), c)) = m.shown(i, j) {
                    assert_eq!(Some(c), fin.get(i0, j0));
                }
            }
        }
        if prog.stride.is_some() {
            // The coarse level done: every cell is drawn.
            assert!((0..6).all(|j| (0..9).all(|i| m.shown(i, j).is_some())));
            views += 1;
        }
    }
    assert!(views >= 3);
    assert_eq!(job.partial().stride, Some(1));
    // The coarse lattice is 8-strided here (cells (0, 0) and (8, 0)), then the 4-strided one
    // adds (4, 0) and row 4.
    let (order, levels) = refinement_order(9, 6);
    assert_eq!(&order[..6], &[0, 8, 4, 36, 40, 44]);
    assert_eq!(&levels[..2], &[(8, 2), (4, 6)]);
    assert_eq!(levels.last(), Some(&(1, 54)));
    assert_eq!(refinement_order(1, 1), (vec![0], vec![(1, 1)]));
    let mut sorted = order.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, (0..54).collect::<Vec<_>>());
}

#[test]
fn a_one_by_one_map_is_the_current_design() {
    let d = preset("set1-fosre").unwrap();
    let (g, w) = (
        d.param("gamma").unwrap().unwrap(),
        d.param("w_ra_hz").unwrap().unwrap(),
    );
    for (kind, place) in [
        (MetricKind::PhaseMarginDeg, None),
        (MetricKind::PseudoSensitivity, Some(Place::At { hz: 10.0 })),
    ] {
        let spec = MapSpec {
            x: Axis::new("gamma", g, g, 1, false).unwrap(),
            y: Axis::new("w_ra_hz", w, w, 1, true).unwrap(),
            metric: metric(kind, place),
        };
        let map = MapJob::new(MapPlan::new(&d, spec).unwrap()).finish();
        let want = direct(&d, kind, 10.0).unwrap();
        assert_eq!(map.value(0, 0).map(f64::to_bits), Some(want.to_bits()));
    }
}

#[test]
fn bad_input_is_refused_with_reasons() {
    assert!(Axis::new("gamma", 0.0, 1.0, 0, false).is_err());
    assert!(Axis::new("gamma", 1.0, 1.0, 2, false).is_err());
    assert!(Axis::new("gamma", 2.0, 1.0, 1, false).is_err());
    assert!(Axis::new("gamma", f64::NAN, 1.0, 3, false).is_err());
    assert!(Axis::new("gamma", 0.0, f64::INFINITY, 3, false).is_err());
    assert!(Axis::new("w_ra_hz", 0.0, 1.0, 3, true).is_err());
    assert!(Axis::new("w_ra_hz", -1.0, 1.0, 3, true).is_err());
    assert!(Axis::new("gamma", 0.0, 1.0, AXIS_MAX + 1, false).is_err());
    assert!(Axis::parse("gamma:0..1").is_err());
    assert!(Axis::parse("gamma:0..x:3").is_err());
    let a = Axis::parse("w_ra_hz:1..100:3:log").unwrap();
    let v = a.values();
    assert_eq!((v[0], v[2]), (1.0, 100.0));
    assert!((v[1] / 10.0 - 1.0).abs() < 1e-15);
    let lin = Axis::parse("gamma:-1..1:5").unwrap().values();
    assert_eq!(lin, [-1.0, -0.5, 0.0, 0.5, 1.0]);
    let d = preset("set1-sosre").unwrap();
    let m = metric(MetricKind::PhaseMarginDeg, None);
    let (x, _) = fosre_axes(2, 2);
    let spec = |y: &str| MapSpec {
        x: x.clone(),
        y: Axis::new(y, 1.0, 2.0, 2, false).unwrap(),
        metric: m.clone(),
    };
    let e = MapPlan::new(&d, spec("zeta_q")).unwrap_err().to_string();
    assert!(
        e.contains("unknown map parameter 'zeta_q'") && e.contains("w_ra_hz"),
        "{e}"
    );
    let e = MapPlan::new(&d, spec("lambda")).unwrap_err().to_string();
    assert!(e.contains("does not apply") && e.contains("beta"), "{e}");
    assert!(MapPlan::new(&d, spec("gamma")).is_err());
    assert!(MapPlan::new(&d, spec("c_s.0.w_z_hz")).is_err());
    // Metrics and their places.
    assert!(MetricKind::from_name("pm")
        .unwrap_err()
        .to_string()
        .contains("phase_margin_deg"));
    let k = MetricKind::PseudoSensitivity;
    assert!(Metric::new(k, None, 15, ResetLaw::Exact).is_err());
    assert!(Metric::new(
        MetricKind::PhaseMarginDeg,
        Some(Place::At { hz: 1.0 }),
        15,
        ResetLaw::Exact
    )
    .is_err());
    assert!(Metric::new(k, Some(Place::At { hz: f64::NAN }), 15, ResetLaw::Exact).is_err());
    assert!(Metric::new(k, Some(Place::At { hz: -1.0 }), 15, ResetLaw::Exact).is_err());
    let band = Place::Peak {
        lo_hz: 10.0,
        hi_hz: 1.0,
        points: 5,
    };
    assert!(Metric::new(k, Some(band), 15, ResetLaw::Exact).is_err());
    assert!(Metric::new(
        MetricKind::PsiDeg,
        Some(Place::Peak {
            lo_hz: 1.0,
            hi_hz: 10.0,
            points: 5
        }),
        15,
        ResetLaw::Exact
    )
    .is_err());
}

#[test]
fn a_failing_cell_carries_its_reason_and_never_a_nan() {
    // γ beyond 1 does not build; ψ of a SOSRE at its values is defined.
    let x = Axis::new("gamma", 0.5, 1.5, 3, false).unwrap();
    let y = Axis::new("w_ra_hz", 1.0, 2.0, 2, false).unwrap();
    let map = MapJob::new(plan(
        "set1-sosre",
        x,
        y,
        metric(MetricKind::PhaseMarginDeg, None),
    ))
    .finish();
    let why = map.get(2, 0).unwrap().as_ref().unwrap_err();
    assert!(why.contains('γ'), "{why}");
    assert!(map.value(0, 0).is_some_and(f64::is_finite));
    // A PID has no ψ.
    let x = Axis::new("w_i_hz", 10.0, 20.0, 2, false).unwrap();
    let y = Axis::new("w_c_hz", 100.0, 200.0, 2, false).unwrap();
    let map = MapJob::new(plan("set1-pid", x, y, metric(MetricKind::WLbHz, None))).finish();
    assert!(map.cells.iter().all(|c| matches!(c, Some(Err(_)))));
}

#[test]
fn block_factors_of_a_general_loop_are_axes() {
    let d = preset("shaped-ci-stage").unwrap();
    let names = param_names(&d);
    assert!(names.iter().any(|n| n == "c_s.0.w_z_hz"), "{names:?}");
    let x = Axis::new("c_s.0.w_z_hz", 30.0, 60.0, 2, true).unwrap();
    assert!(names.iter().any(|n| n == "crossover_rule_hz"), "{names:?}");
    let y = Axis::new("crossover_rule_hz", 100.0, 200.0, 2, false).unwrap();
    let p = MapPlan::new(
        &d,
        MapSpec {
            x,
            y,
            metric: metric(MetricKind::PhaseMarginDeg, None),
        },
    )
    .unwrap();
    let mut direct = d.clone();
    set_param(&mut direct, "c_s.0.w_z_hz", 60.0).unwrap();
    set_param(&mut direct, "crossover_rule_hz", 100.0).unwrap();
    assert_eq!(get_param(&direct, "c_s.0.w_z_hz").unwrap(), Some(60.0));
    let want = direct.build().unwrap().margins().unwrap().phase_margin_deg;
    assert_eq!(p.cell(1).unwrap().to_bits(), want.to_bits());
    assert!(set_param(&mut direct, "c_s.7.w_z_hz", 1.0).is_err());
    assert!(set_param(&mut direct, "c_s.0.zeta", 1.0).is_err());
}
