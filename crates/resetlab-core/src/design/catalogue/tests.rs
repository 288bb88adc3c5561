use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::*;
use crate::design::{Design, ElementSpec, Override, OVERRIDE_PARAMS};
use crate::hosidf::harmonics_at;
use crate::lti::StateSpace;
use crate::presets::{names, preset};

/// C(jωI − A)⁻¹B + D by a dense complex solve, independent of `StateSpace::eval`'s closed forms
/// and Hessenberg resolvent.
pub(super) fn transfer(sys: &StateSpace, w: f64) -> Complex64 {
    let n = sys.order();
    let m = DMatrix::from_fn(n, n, |i, j| {
        let diag = if i == j {
            Complex64::new(0.0, w)
        } else {
            0.0.into()
        };
        diag - sys.a[(i, j)]
    });
    let b = DVector::from_fn(n, |i, _| Complex64::new(sys.b[i], 0.0));
    let x = m.lu().solve(&b).expect("jω is not a pole");
    (0..n).map(|i| sys.c[i] * x[i]).sum::<Complex64>() + sys.d
}

/// A value inside a parameter's range, away from its default.
fn inside(p: &ParamSpec) -> f64 {
    let (lo, hi) = p.range;
    let v = match p.scale {
        Scale::Log => (lo * lo * hi).cbrt(),
        Scale::Linear => lo + 0.3 * (hi - lo),
    };
    if p.integer {
        v.round()
    } else {
        v
    }
}

fn all_specs() -> Vec<&'static ParamSpec> {
    DESIGN_PARAMS
        .iter()
        .chain(ELEMENTS.iter().flat_map(|e| e.params.iter()))
        .chain(FACTORS.iter().flat_map(|f| f.params.iter()))
        .collect()
}

#[test]
fn every_kind_from_its_defaults_builds_and_with_gamma_1_is_base_linear() {
    let freqs = [0.3, 2.0, 17.0, 150.0, 1300.0];
    let mut without_gamma = Vec::new();
    for e in ELEMENTS {
        let Some(spec) = e.default_spec() else {
            without_gamma.push(e.kind);
            continue;
        };
        assert_eq!(spec.kind_name(), e.kind);
        spec.build()
            .unwrap_or_else(|err| panic!("{}: {err}", e.kind));
        // Made from every default explicitly, it builds the same element.
        let values: Vec<(&str, f64)> = e.params.iter().map(|p| (p.name, p.default)).collect();
        assert_eq!(
            e.spec(&values).unwrap().build().unwrap(),
            spec.build().unwrap(),
            "{}",
            e.kind
        );
        let mut linear = spec.clone();
        if linear.set_param("gamma", 1.0).is_err() {
            without_gamma.push(e.kind);
            continue;
        }
        let el = linear.build().unwrap();
        assert_eq!(
            el.a_rho,
            DMatrix::identity(el.order(), el.order()),
            "{}",
            e.kind
        );
        for w in freqs.map(crate::units::hz_to_rad_s) {
            let g1 = harmonics_at(&el, w, &[1]).unwrap()[0];
            let lin = transfer(el.base_linear(), w);
            assert!(
                (g1 - lin).norm() <= 1e-9 * lin.norm(),
                "{}: ω = {w}: {g1} vs {lin}",
                e.kind
            );
        }
    }
    // Only the Clegg integrator (A_ρ = 0 always) and the general element (matrices) lack γ.
    assert_eq!(without_gamma, ["clegg", "general"]);
}

#[test]
fn the_default_base_linear_systems_are_their_transfer_functions() {
    // The catalogue's defaults (ω_rα 2 Hz, β 1) against eq:fore and eq:sore written out.
    let w_ra = 2.0 * PI * 2.0;
    for w in [1.0, 12.566, 300.0] {
        let s = Complex64::new(0.0, w);
        let fore = element("fore")
            .unwrap()
            .default_spec()
            .unwrap()
            .build()
            .unwrap();
        let want = 1.0 / (s / w_ra + 1.0);
        assert!((transfer(fore.base_linear(), w) - want).norm() < 1e-12);
        for kind in ["sore", "sosre"] {
            let el = element(kind)
                .unwrap()
                .default_spec()
                .unwrap()
                .build()
                .unwrap();
            let want = 1.0 / ((s / w_ra) * (s / w_ra) + 2.0 * s / w_ra + 1.0);
            assert!(
                (transfer(el.base_linear(), w) - want).norm() < 1e-12,
                "{kind}"
            );
        }
        let gci = element("gci")
            .unwrap()
            .default_spec()
            .unwrap()
            .build()
            .unwrap();
        assert!((transfer(gci.base_linear(), w) - 1.0 / s).norm() < 1e-12);
    }
}

#[test]
fn get_of_set_is_the_value_for_every_parameter() {
    for e in ELEMENTS.iter().filter(|e| e.from_params()) {
        for p in e.params {
            let mut spec = e.default_spec().unwrap();
            for v in [inside(p), p.range.1 * 3.0] {
                spec.set_param(p.name, v).unwrap();
                assert_eq!(spec.param(p.name), Some(v), "{} {}", e.kind, p.name);
            }
        }
        assert!(e.default_spec().unwrap().param("no_such").is_none());
    }
    // On a design: every name the catalogue knows, where the design has it.
    let mut d = preset("set1-fosre").unwrap();
    let mut set = 0;
    for name in param_names() {
        // A parameter of another element kind only (the PCI's ω_ri) has no place in a FOSRE.
        if d.param(name).is_err() {
            assert!(
                ELEMENTS
                    .iter()
                    .any(|e| e.kind != "fosre" && e.params.iter().any(|q| q.name == name)),
                "{name}"
            );
            continue;
        }
        set += 1;
        let p = param(name).unwrap();
        let v = inside(p);
        d.set_param(name, v).unwrap();
        assert_eq!(d.param(name).unwrap(), Some(v), "{name}");
    }
    assert!(
        set >= DESIGN_PARAMS.len() + 7,
        "only {set} parameters set on the FOSRE design"
    );
    for f in FACTORS {
        for p in f.params {
            let mut spec = f.default_spec();
            spec.set_param(p.name, inside(p)).unwrap();
            assert_eq!(spec.param(p.name), Some(inside(p)), "{} {}", f.kind, p.name);
        }
    }
}

#[test]
fn left_out_values_read_as_their_defaults_or_rules() {
    let mut d = preset("set1-fosre").unwrap();
    // ω_h left out: 10⁴ ω_l; the CRONE order: decades + 1 = 5.
    assert_eq!(d.param("w_h_hz").unwrap(), Some(2.5e4));
    assert_eq!(d.param("crone_n").unwrap(), Some(5.0));
    d.set_param("w_h_hz", 250.0).unwrap();
    assert_eq!(d.param("crone_n").unwrap(), Some(3.0));
    d.clear_param("w_h_hz").unwrap();
    assert!(matches!(
        d.element,
        Some(ElementSpec::Fosre { w_h_hz: None, .. })
    ));
    // α and k_p from their rules: no value before the build.
    assert_eq!(d.param("alpha").unwrap(), None);
    assert_eq!(d.param("kp").unwrap(), None);
    d.set_param("kp", 30.0).unwrap();
    assert_eq!(d.controller.kp, Some(30.0));
    d.clear_param("kp").unwrap();
    assert_eq!(d.controller.kp, None);
    assert!(d.clear_param("w_c_hz").is_err());
    assert!(d.set_param("crone_n", 2.5).is_err());
    assert!(d.set_param("crone_n", -1.0).is_err());
    let e = d.set_param("omega", 1.0).unwrap_err();
    assert!(e.to_string().contains("unknown parameter 'omega'"), "{e}");
    // Out-of-range values are stored as given; the build rejects them.
    d.set_param("gamma", 3.0).unwrap();
    assert_eq!(d.param("gamma").unwrap(), Some(3.0));
    assert!(d.build().is_err());
}

#[test]
fn parameters_a_design_lacks_are_errors_naming_them() {
    let pid = preset("set1-pid").unwrap();
    let e = pid.param("gamma").unwrap_err();
    assert_eq!(
        e.to_string(),
        "γ (gamma) does not apply: the design has no reset element"
    );
    let e = pid.param("alpha").unwrap_err();
    assert_eq!(
        e.to_string(),
        "α (alpha) does not apply: the design has no CgLp lead"
    );
    let mut s = preset("set1-sosre").unwrap();
    assert_eq!(
        s.apply(Override::Lambda(-0.2)).unwrap_err().to_string(),
        "λ (--lambda) does not apply: the design has a sosre element"
    );
    assert_eq!(
        s.apply(Override::CroneN(4)).unwrap_err().to_string(),
        "CRONE N (--crone-n) does not apply: the design has a sosre element"
    );
    let mut c = preset("clegg").unwrap();
    assert_eq!(
        c.apply(Override::Alpha(1.0)).unwrap_err().to_string(),
        "α (--alpha) does not apply: the design has no CgLp lead"
    );
    assert_eq!(
        c.apply(Override::Beta(1.0)).unwrap_err().to_string(),
        "β (--beta) does not apply: the design has a clegg element"
    );
}

#[test]
fn every_override_is_its_catalogue_parameter_set() {
    let all = [
        Override::Lambda(-0.3),
        Override::WlHz(1.5),
        Override::WhHz(5e3),
        Override::CroneN(7),
        Override::WraHz(3.0),
        Override::Beta(0.8),
        Override::Gamma(-0.1),
        Override::Alpha(1.3),
        Override::Kp(40.0),
    ];
    let names: Vec<&str> = all.iter().map(Override::param).collect();
    assert_eq!(names, OVERRIDE_PARAMS);
    for name in OVERRIDE_PARAMS {
        assert!(param(name).is_some(), "{name}");
    }
    for preset_name in names_of_presets() {
        for o in all {
            let (mut a, mut b) = (preset(preset_name).unwrap(), preset(preset_name).unwrap());
            let ra = a.apply(o);
            let rb = b.set_param(o.param(), o.value());
            assert_eq!(ra.is_ok(), rb.is_ok(), "{preset_name} {o:?}");
            assert_eq!(a, b, "{preset_name} {o:?}");
        }
    }
    // The CRONE order keeps a whole number exactly, however large (the build rejects it).
    let mut d = preset("set1-fosre").unwrap();
    d.apply(Override::CroneN(usize::MAX)).unwrap();
    assert!(matches!(
        d.element,
        Some(ElementSpec::Fosre {
            crone_n: Some(usize::MAX),
            ..
        })
    ));
}

fn names_of_presets() -> Vec<&'static str> {
    names().collect()
}

#[test]
fn switching_kind_keeps_the_shared_parameters() {
    // The side panel's rule before the catalogue: ω_rα, β, γ carried over where both kinds have
    // them, else 2 Hz, 1, 0.2; a FOSRE gets λ −0.4, ω_l 2.5 Hz and the CRONE defaults; a CgLp
    // lead for FORE … FOSRE only.
    let mut d = preset("fig-fosre").unwrap();
    d.set_element_kind("sore").unwrap();
    assert_eq!(
        d.element,
        Some(ElementSpec::Sore {
            w_ra_hz: 3.18,
            beta: 1.0,
            gamma: 0.2
        })
    );
    assert_eq!(d.cglp.as_ref().unwrap().alpha, Some(0.94));
    d.set_element_kind("gci").unwrap();
    assert_eq!(d.element, Some(ElementSpec::Gci { gamma: 0.2 }));
    assert!(d.cglp.is_none());
    d.set_param("gamma", 0.5).unwrap();
    d.set_element_kind("fosre").unwrap();
    assert_eq!(
        d.element,
        Some(ElementSpec::Fosre {
            w_ra_hz: 2.0,
            beta: 1.0,
            gamma: 0.5,
            lambda: -0.4,
            w_l_hz: 2.5,
            w_h_hz: None,
            crone_n: None
        })
    );
    assert_eq!(d.cglp.as_ref().unwrap().alpha, None);
    let mut pid = preset("set1-pid").unwrap();
    pid.set_element_kind("fore").unwrap();
    assert_eq!(
        pid.element,
        Some(ElementSpec::Fore {
            w_ra_hz: 2.0,
            gamma: 0.2
        })
    );
    assert!(pid.set_element_kind("general").is_err());
    assert!(pid.set_element_kind("no-such-kind").is_err());
}

#[test]
fn shared_names_have_one_spec_and_defaults_lie_in_their_ranges() {
    let specs = all_specs();
    for p in &specs {
        for q in &specs {
            if p.name == q.name {
                assert_eq!(p, q, "{}", p.name);
            }
        }
        let (lo, hi) = p.range;
        assert!(lo < hi && (lo..=hi).contains(&p.default), "{}", p.name);
        if p.scale == Scale::Log {
            assert!(lo > 0.0, "{}: a log range is positive", p.name);
        }
        assert!(!p.label.is_empty() && !p.tooltip.is_empty(), "{}", p.name);
        assert!(p.unit.is_empty() || p.unit == "Hz" || p.unit == "s");
        // A name in Hz or in seconds says so (the schema's convention).
        assert_eq!(p.unit == "Hz", p.name.ends_with("_hz"), "{}", p.name);
        assert_eq!(p.unit == "s", p.name.ends_with("_s"), "{}", p.name);
    }
    // Every element kind of the schema has its entry (presets cover all but the general one).
    for name in names() {
        if let Some(e) = preset(name).unwrap().element {
            assert!(e.entry().is_ok(), "{name}");
        }
    }
}

#[test]
fn every_preset_reads_its_own_values() {
    for name in names() {
        let d: Design = preset(name).unwrap();
        if d.loop_.is_some() {
            // A general loop's controller is its blocks' factors: the paper's names refuse.
            assert!(d
                .param("w_i_hz")
                .unwrap_err()
                .to_string()
                .contains("general loop"));
            continue;
        }
        let c = &d.controller;
        assert_eq!(d.param("w_i_hz").unwrap(), Some(c.w_i_hz));
        assert_eq!(d.param("w_c_hz").unwrap(), Some(c.w_c_hz));
        if let Some(ElementSpec::Sosre { w_ra_hz, .. }) = d.element {
            assert_eq!(d.param("w_ra_hz").unwrap(), Some(w_ra_hz));
        }
    }
}

// Block factors against their analytic formulas.

#[test]
fn the_rendering_names_every_kind_and_parameter() {
    let md = markdown();
    for e in ELEMENTS {
        assert!(md.contains(&format!("| `{}` |", e.kind)), "{}", e.kind);
    }
    for f in FACTORS {
        assert!(md.contains(&format!("| `{}` |", f.kind)), "{}", f.kind);
    }
    for p in all_specs() {
        assert!(
            md.contains(&format!("| `{}` | {} |", p.name, p.label)),
            "{}",
            p.name
        );
    }
    assert!(md.contains("`--w-ra-hz`") && md.contains("`--crone-n`"));
    // A `|` inside a cell is escaped (|L1(jω_c)| in ω_c's tooltip).
    assert!(md.contains("k_p gives \\|L1(jω_c)\\| = 1"));
}
