//! The solvers against functions with analytic (or classical) answers, and their errors.

use super::*;
use std::f64::consts::{E, FRAC_PI_2, LN_10};

/// Wallis' cubic x³ − 2x − 5 = 0, the classical test of root finders: 2.0945514815423265.
const WALLIS: f64 = 2.094_551_481_542_326_5;
/// The Dottie number, cos x = x.
const DOTTIE: f64 = 0.739_085_133_215_160_7;

fn wallis(x: f64) -> Result<f64> {
    Ok(x * x * x - 2.0 * x - 5.0)
}

fn solve_err(r: Result<impl std::fmt::Debug>) -> String {
    match r {
        Err(e @ Error::Solve { .. }) => e.to_string(),
        other => panic!("expected Error::Solve, got {other:?}"),
    }
}

#[test]
fn bisection_finds_wallis_root_and_the_dottie_number_to_the_last_bit() {
    let x = bisect(wallis, 2.0, 3.0, Split::Linear, 0.0, 200).unwrap();
    assert!((x - WALLIS).abs() <= 2.0 * f64::EPSILON * WALLIS, "{x}");
    let x = bisect(|x| Ok(x.cos() - x), 0.0, 1.0, Split::Linear, 0.0, 200).unwrap();
    assert!((x - DOTTIE).abs() <= 2.0 * f64::EPSILON, "{x}");
    // Either orientation: f(lo) < 0 here.
    let x = bisect(|x| Ok(x - x.cos()), 0.0, 1.0, Split::Linear, 0.0, 200).unwrap();
    assert!((x - DOTTIE).abs() <= 2.0 * f64::EPSILON, "{x}");
}

#[test]
fn log_space_bisection_solves_exp_x_equal_10_over_six_decades() {
    let x = bisect(|x| Ok(x.exp() - 10.0), 1e-3, 1e3, Split::Log, 0.0, 200).unwrap();
    assert!((x / LN_10 - 1.0).abs() <= 4.0 * f64::EPSILON, "{x}");
    // A root at 10⁵ rad/s in [10⁻⁶, 10⁹]: ω² = 10¹⁰.
    let w = bisect(|w| Ok(w * w - 1e10), 1e-6, 1e9, Split::Log, 0.0, 200).unwrap();
    assert!((w / 1e5 - 1.0).abs() <= 4.0 * f64::EPSILON, "{w}");
    // A relative stop: 10⁻⁶ of the bracket, not the last bit.
    let x = bisect(|x| Ok(x.exp() - 10.0), 1e-3, 1e3, Split::Log, 1e-6, 200).unwrap();
    assert!((x / LN_10 - 1.0).abs() < 1e-6 && (x / LN_10 - 1.0).abs() > 1e-15);
}

#[test]
fn an_exact_zero_ends_the_bisection() {
    // x − 1/2 is exactly 0 at the first midpoint of [0, 1], and at an end.
    let mut calls = 0;
    let x = bisect(
        |x| {
            calls += 1;
            Ok(x - 0.5)
        },
        0.0,
        1.0,
        Split::Linear,
        0.0,
        200,
    )
    .unwrap();
    assert_eq!((x, calls), (0.5, 3));
    assert_eq!(
        bisect(|x| Ok(x - 1.0), 0.0, 1.0, Split::Linear, 0.0, 9).unwrap(),
        1.0
    );
}

#[test]
fn predicate_bisection_and_a_bracket_stepped_by_hand() {
    // x² < 2 below √2: the bracket closes on √2 to one ulp.
    let br = bisect_by(|x| Ok(x * x < 2.0), 1.0, 2.0, Split::Linear, 0.0, 200).unwrap();
    let r2 = std::f64::consts::SQRT_2;
    assert!(br.lo() <= r2 && r2 <= br.hi() && br.exhausted(), "{br:?}");
    assert!(br.hi() - br.lo() <= f64::EPSILON * 2.0);
    // An absolute stop: hi − lo < 10⁻¹⁰, from a width of 1 in 34 halvings.
    let mut steps = 0;
    let br = bisect_by(
        |x| {
            steps += 1;
            Ok(x * x < 2.0)
        },
        1.0,
        2.0,
        Split::Linear,
        1e-10,
        200,
    )
    .unwrap();
    assert_eq!(steps, 34);
    assert!(br.narrower_than(1e-10) && br.lo() < r2 && r2 < br.hi());
    // The same by hand, as a resumable job does it.
    let mut hand = Bracket::new(1.0, 2.0, Split::Linear).unwrap();
    for _ in 0..34 {
        let m = hand.mid();
        hand.halve(m * m < 2.0);
    }
    assert_eq!(hand, br);
    // max_niter caps the work: 3 halvings of [1, 2] leave a width of 1/8.
    let br = bisect_by(|x| Ok(x * x < 2.0), 1.0, 2.0, Split::Linear, 0.0, 3).unwrap();
    assert_eq!((br.lo(), br.hi()), (1.375, 1.5));
}

#[test]
fn bracketed_newton_converges_where_plain_newton_diverges() {
    // Newton on atan from x = 10 overshoots to −138 and diverges; kept in [−10, 30] it finds 0.
    let g = |x: f64| Ok((-x.atan(), -1.0 / (1.0 + x * x)));
    let x = newton_bracketed(g, -10.0, 30.0, 1e-15, 100).unwrap();
    assert!(x.abs() < 1e-13, "{x}");
    // cos x − x falls through the Dottie number.
    let g = |x: f64| Ok((x.cos() - x, -x.sin() - 1.0));
    let x = newton_bracketed(g, 0.0, 1.0, 1e-15, 100).unwrap();
    assert!((x - DOTTIE).abs() <= 2.0 * f64::EPSILON, "{x}");
    let g = |x: f64| Ok((5.0 + 2.0 * x - x * x * x, 2.0 - 3.0 * x * x));
    // The stop rule's tolerance, 10⁻¹⁵·max(|lo|, |hi|, hi − lo) = 3·10⁻¹⁵.
    let x = newton_bracketed(g, 2.0, 3.0, 1e-15, 100).unwrap();
    assert!((x - WALLIS).abs() <= 3e-15, "{x}");
    // 3x − x³ on [−2, 0]: g′ = 0 at the first midpoint −1 (a bisection step instead); the root at
    // hi = 0 is not the one inside, −√3.
    let g = |x: f64| Ok((3.0 * x - x * x * x, 3.0 - 3.0 * x * x));
    let x = newton_bracketed(g, -2.0, 0.0, 1e-15, 100).unwrap();
    assert!((x + 3f64.sqrt()).abs() <= 4.0 * f64::EPSILON, "{x}");
    // x³ − 3x on [−√3, 0], as a scan resumes at a previous root: g(lo) is that root's rounding (of
    // either sign), g > 0 above it, and the root at hi = 0 counts.
    let g = |x: f64| Ok((x * x * x - 3.0 * x, 3.0 * x * x - 3.0));
    let x = newton_bracketed(g, -3f64.sqrt(), 0.0, 1e-15, 100).unwrap();
    assert!(x.abs() <= 1e-15 * 3f64.sqrt(), "{x}"); // the stop rule's tolerance
}

#[test]
fn secant_on_smooth_functions() {
    let x = secant(wallis, 2.0, 3.0, 1e-15, 50).unwrap();
    assert!((x - WALLIS).abs() <= 2.0 * f64::EPSILON * WALLIS, "{x}");
    let x = secant(|x| Ok(x.cos() - x), 0.0, 1.0, 1e-15, 50).unwrap();
    assert!((x - DOTTIE).abs() <= 2.0 * f64::EPSILON, "{x}");
    // e^x = 10 from starts that do not bracket the root.
    let x = secant(|x| Ok(x.exp() - 10.0), 3.0, 3.5, 1e-15, 50).unwrap();
    assert!((x - LN_10).abs() <= 4.0 * f64::EPSILON, "{x}");
}

/// The same checks for both forms of the search.
macro_rules! golden_checks {
    ($search:ident) => {{
        // (x − 2)² + 1: the minimum is flat to rounding within ~1e-8 of 2, the value exact.
        let m = $search(
            |x| Ok((x - 2.0).powi(2) + 1.0),
            0.0,
            5.0,
            Goal::Min,
            0.0,
            100,
        )
        .unwrap();
        assert!(
            (m.x - 2.0).abs() < 1e-7 && (m.fx - 1.0).abs() <= f64::EPSILON,
            "{m:?}"
        );
        assert!(m.lo <= m.x && m.x <= m.hi && m.lo < 2.0 + 1e-7 && m.hi > 2.0 - 1e-7);
        // sin on [0, 3]: the maximum 1 at π/2.
        let m = $search(|x| Ok(x.sin()), 0.0, 3.0, Goal::Max, 0.0, 100).unwrap();
        assert!(
            (m.x - FRAC_PI_2).abs() < 1e-7 && (m.fx - 1.0).abs() < 1e-15,
            "{m:?}"
        );
        // eˣ on [1, 3]: the minimum at the end x = 1, approached to the steps' resolution.
        let m = $search(|x| Ok(x.exp()), 1.0, 3.0, Goal::Min, 0.0, 100).unwrap();
        assert!(
            (m.x - 1.0).abs() < 1e-15 && (m.fx - E).abs() < 1e-14,
            "{m:?}"
        );
        // … and at the upper end for the maximum; a width stop after ~ln(2/10⁻⁶)/ln φ steps.
        let mut calls = 0;
        let m = $search(
            |x| {
                calls += 1;
                Ok(x.exp())
            },
            1.0,
            3.0,
            Goal::Max,
            1e-6,
            100,
        )
        .unwrap();
        assert!((m.x - 3.0).abs() < 1e-6 && m.hi - m.lo <= 1e-6, "{m:?}");
        assert!(calls <= 2 * 32, "{calls}");
    }};
}

#[test]
fn golden_section_minimum_maximum_and_an_extremum_at_an_end() {
    golden_checks!(golden);
    golden_checks!(golden_fresh);
}

#[test]
fn the_golden_ratio_is_the_one_the_searches_computed() {
    assert_eq!(INV_PHI, (5f64.sqrt() - 1.0) / 2.0);
    assert!((INV_PHI * INV_PHI + INV_PHI - 1.0).abs() < 1e-16);
}

#[test]
fn a_bad_interval_a_nan_or_no_bracket_is_an_error_not_a_panic() {
    // No sign change.
    let e = solve_err(bisect(
        |x| Ok(x * x + 1.0),
        -1.0,
        1.0,
        Split::Linear,
        0.0,
        9,
    ));
    assert_eq!(
        e,
        "bisection needs f(lo) and f(hi) of opposite signs, got f(-1) = 2 and f(1) = 2"
    );
    let e = solve_err(newton_bracketed(
        |x| Ok((x * x + 1.0, 2.0 * x)),
        -1.0,
        1.0,
        1e-15,
        9,
    ));
    assert_eq!(
        e,
        "bracketed Newton needs g(hi) ≤ 0 (g falling through zero in [lo, hi]), got g(1) = 2"
    );
    // A NaN at an end and inside.
    let hole = |x: f64| {
        Ok(if (0.4..0.6).contains(&x) {
            f64::NAN
        } else {
            x - 0.5
        })
    };
    let e = solve_err(bisect(hole, 0.0, 1.0, Split::Linear, 0.0, 9));
    assert_eq!(
        e,
        "bisection needs function values that are not NaN, got f(0.5) = NaN"
    );
    solve_err(bisect(
        |x: f64| Ok(x.ln()),
        -1.0,
        2.0,
        Split::Linear,
        0.0,
        9,
    ));
    solve_err(newton_bracketed(
        |x| Ok((-hole(x)?, -1.0)),
        0.0,
        1.0,
        1e-15,
        9,
    ));
    let wide = |x: f64| {
        Ok(if (0.3..0.7).contains(&x) {
            f64::NAN
        } else {
            x * x
        })
    };
    solve_err(golden(wide, 0.0, 1.0, Goal::Min, 0.0, 9));
    solve_err(golden_fresh(wide, 0.0, 1.0, Goal::Max, 0.0, 9));
    solve_err(secant(hole, 0.45, 0.55, 1e-15, 9));
    // Inverted, empty and non-finite intervals.
    let e = solve_err(bisect(wallis, 3.0, 2.0, Split::Linear, 0.0, 9));
    assert_eq!(
        e,
        "bisection needs a bracket of finite numbers lo < hi, got [3, 2]"
    );
    solve_err(bisect(wallis, 2.0, 2.0, Split::Linear, 0.0, 9));
    solve_err(bisect(wallis, 0.0, 3.0, Split::Log, 0.0, 9));
    solve_err(bisect(wallis, 2.0, f64::INFINITY, Split::Linear, 0.0, 9));
    solve_err(bisect_by(
        |_| Ok(true),
        f64::NAN,
        1.0,
        Split::Linear,
        0.0,
        9,
    ));
    solve_err(Bracket::new(1.0, -1.0, Split::Linear));
    solve_err(newton_bracketed(|x| Ok((x, 1.0)), 1.0, -1.0, 1e-15, 9));
    let e = solve_err(golden(|x| Ok(x * x), 1.0, 1.0, Goal::Min, 0.0, 9));
    assert_eq!(
        e,
        "golden-section search needs an interval of finite numbers lo < hi, got [1, 1]"
    );
    solve_err(golden_fresh(|x| Ok(x * x), 2.0, -2.0, Goal::Min, 0.0, 9));
    solve_err(secant(wallis, 2.0, 2.0, 1e-15, 9));
    // The secant without a real root (x² + 1) or without enough iterations.
    solve_err(secant(|x| Ok(x * x + 1.0), 0.5, 1.0, 1e-15, 100));
    let e = solve_err(secant(wallis, 2.0, 3.0, 1e-15, 2));
    assert!(
        e.starts_with(
            "the secant method needs to converge within the iterations allowed, got a last step of"
        ),
        "{e}"
    );
}

#[test]
fn the_function_s_own_error_comes_through() {
    let fail = |_: f64| -> Result<f64> { Err(Error::Infeasible("the model".into())) };
    let is_it = |r: Result<f64>| assert_eq!(r, Err(Error::Infeasible("the model".into())));
    is_it(bisect(fail, 0.0, 1.0, Split::Linear, 0.0, 9));
    is_it(secant(fail, 0.0, 1.0, 1e-15, 9));
    is_it(golden(fail, 0.0, 1.0, Goal::Min, 0.0, 9).map(|m| m.x));
    is_it(golden_fresh(fail, 0.0, 1.0, Goal::Min, 0.0, 9).map(|m| m.x));
    is_it(newton_bracketed(
        |x| Ok((fail(x)?, 1.0)),
        0.0,
        1.0,
        1e-15,
        9,
    ));
    is_it(bisect_by(|x| Ok(fail(x)? > 0.0), 0.0, 1.0, Split::Linear, 0.0, 9).map(|b| b.mid()));
}
