//! `parse_tf` against hand-computed coefficients, and each refusal against the character it names.

use super::*;
use crate::lti::StateSpace;
use num_complex::Complex64;

fn ok(text: &str) -> (Vec<f64>, Vec<f64>) {
    parse_tf(text).unwrap_or_else(|e| panic!("{text}: {e}"))
}

fn err(text: &str) -> String {
    match parse_tf(text) {
        Ok(r) => panic!("{text}: parsed as {r:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn what_an_engineer_types_gives_the_hand_computed_coefficients() {
    let cases: &[(&str, &[f64], &[f64])] = &[
        // The paper's plant, with implicit and explicit products.
        (
            "3.038e4/(s^2 + 0.7413 s + 243.3)",
            &[3.038e4],
            &[1.0, 0.7413, 243.3],
        ),
        (
            "3.038e4/(s^2+0.7413*s+243.3)",
            &[3.038e4],
            &[1.0, 0.7413, 243.3],
        ),
        // A lead: s/100 is 0.01 s (a constant divisor divides the numerator).
        ("(s/100+1)/(s/1000+1)", &[0.01, 1.0], &[0.001, 1.0]),
        ("1/(s*(s+1))", &[1.0], &[1.0, 1.0, 0.0]),
        // (s+1)²(s+3) = s³ + 5s² + 7s + 3, (s+2)³ = s³ + 6s² + 12s + 8.
        ("1/((s+1)^2*(s+3))", &[1.0], &[1.0, 5.0, 7.0, 3.0]),
        (
            "(s+1)^2*(s+3)/(s+2)^3",
            &[1.0, 5.0, 7.0, 3.0],
            &[1.0, 6.0, 12.0, 8.0],
        ),
        (
            "(s+1)^2 (s+3) / (s+2)**3",
            &[1.0, 5.0, 7.0, 3.0],
            &[1.0, 6.0, 12.0, 8.0],
        ),
        // Implicit multiplication.
        ("2s/(s+1)", &[2.0, 0.0], &[1.0, 1.0]),
        ("2 s^2/(s^2 + 1)", &[2.0, 0.0, 0.0], &[1.0, 0.0, 1.0]),
        ("2(s+1)/(s+3)", &[2.0, 2.0], &[1.0, 3.0]),
        ("(s+1)(s+2)/(s^2+3s+2)", &[1.0, 3.0, 2.0], &[1.0, 3.0, 2.0]),
        // 1/2s reads as (1/2)·s (implicit × binds like *): its reciprocal is 1/(0.5 s).
        ("1/(1/2s)", &[1.0], &[0.5, 0.0]),
        // Unary minus (−s² is −(s²)), the typographic minus, a double sign.
        ("-1/(s+1)", &[-1.0], &[1.0, 1.0]),
        ("(-s+1)/(s+1)", &[-1.0, 1.0], &[1.0, 1.0]),
        ("-s^2/(s^2+1)", &[-1.0, 0.0, 0.0], &[1.0, 0.0, 1.0]),
        ("1/(s - -2)", &[1.0], &[1.0, 2.0]),
        ("−2/(s+1)", &[-2.0], &[1.0, 1.0]),
        ("-(s^2+1)/(s^2+2)", &[-1.0, 0.0, -1.0], &[1.0, 0.0, 2.0]),
        // Scientific notation and bare decimals.
        ("1e-3/(2.5E+2 s + 1)", &[0.001], &[250.0, 1.0]),
        ("1e−3/(s + 1)", &[0.001], &[1.0, 1.0]),
        (".5/(s+.25)", &[0.5], &[1.0, 0.25]),
        // Powers: **, negative exponents.
        ("1/(s**2+1)", &[1.0], &[1.0, 0.0, 1.0]),
        ("s**-1", &[1.0], &[1.0, 0.0]),
        ("s^-2 * (s+1)", &[1.0, 1.0], &[1.0, 0.0, 0.0]),
        // Quotients of quotients, by cross multiplication.
        ("(1/(s+1))/(1/(s+2))", &[1.0, 2.0], &[1.0, 1.0]),
        ("(s + 1/s)/(s^2+2)", &[1.0, 0.0, 1.0], &[1.0, 0.0, 2.0, 0.0]),
        ("1/(s+1) + 1/(s+2)", &[2.0, 3.0], &[1.0, 3.0, 2.0]),
        ("1/(s+1) - 1/(s+1)", &[0.0], &[1.0, 1.0]),
        // Common powers of s cancel; other common factors stay.
        ("s/(s*(s+1))", &[1.0], &[1.0, 1.0]),
        ("(s+1)/(s+1)", &[1.0, 1.0], &[1.0, 1.0]),
        // Constants.
        ("5", &[5.0], &[1.0]),
        ("1/2", &[0.5], &[1.0]),
        ("2^-1", &[0.5], &[1.0]),
        ("0", &[0.0], &[1.0]),
    ];
    for (text, num, den) in cases {
        let (n, d) = ok(text);
        assert_eq!((&n[..], &d[..]), (*num, *den), "{text}");
    }
}

#[test]
fn each_refusal_names_the_character_and_what_was_expected() {
    let cases = [
        (
            "3.038e4/(s^2 + 0.7413 s + )",
            "at character 27: expected a number, `s` or `(`, found `)`",
        ),
        (
            "1/(s+1",
            "at character 7: expected `)` to close the `(` at character 3, found the end",
        ),
        ("1/(s+1))", "at character 8: unmatched `)`"),
        (
            "1/(s+1)x",
            "at character 8: expected an operator or the end, found `x`",
        ),
        (
            "1/(x+1)",
            "at character 4: expected a number, `s` or `(`, found `x`",
        ),
        (
            "",
            "at character 1: expected a number, `s` or `(`, found the end",
        ),
        (
            "   ",
            "at character 4: expected a number, `s` or `(`, found the end",
        ),
        (
            "1/(s+1) +",
            "at character 10: expected a number, `s` or `(`, found the end",
        ),
        (
            "1 + * s",
            "at character 5: expected a number, `s` or `(`, found `*`",
        ),
        (
            "2 3",
            "at character 3: expected an operator or the end, found `3`",
        ),
        // Exponents: integers only, never s, at most 40.
        (
            "s^x/(s^2+1)",
            "at character 3: expected an integer exponent (at most 40), found `x`",
        ),
        (
            "1/s^s",
            "at character 5: expected an integer exponent (at most 40), found `s`",
        ),
        (
            "1/s^",
            "at character 5: expected an integer exponent (at most 40), found the end",
        ),
        (
            "1/s^2.5",
            "at character 5: expected an integer exponent, found a fraction",
        ),
        (
            "1/s^41",
            "at character 5: the exponent 41 is above the limit of 40",
        ),
        (
            "1/s^99999999999999999999999",
            "at character 5: the exponent 99999999999999999999999 is above the limit of 40",
        ),
        // Numbers.
        (
            "1e400/s",
            "at character 1: the number `1e400` is out of range",
        ),
        (
            "1e/s",
            "at character 1: `1e` is not a number: its exponent needs digits",
        ),
        // Zero denominators, at the operator that makes them.
        ("1/0", "at character 2: division by zero"),
        ("1/(s-s)", "at character 2: division by zero"),
        ("(s+1)/(0*s)", "at character 6: division by zero"),
        ("0^-1", "at character 2: zero to a negative power"),
        // The order bound, at the operator that exceeds it.
        (
            "1/(s+1)^40/(s+2)^40",
            "at character 11: this makes a polynomial of order 80, above the limit of 40",
        ),
        (
            "1/((s+1)^21 (s+2)^20)",
            "at character 13: this makes a polynomial of order 41, above the limit of 40",
        ),
        // Improper ratios.
        (
            "s^3/(s^2+1)",
            "improper: numerator order 3 > denominator order 2",
        ),
        (
            "(s+1)^2*(s+3)",
            "improper: numerator order 3 > denominator order 0",
        ),
        ("s^2/s", "improper: numerator order 1 > denominator order 0"),
        ("1/2s", "improper: numerator order 1 > denominator order 0"),
    ];
    for (text, want) in cases {
        assert_eq!(err(text), want, "{text}");
    }
    // Nesting is bounded, so a hostile text cannot exhaust the stack.
    let deep = format!("{}s{}", "(".repeat(101), ")".repeat(101));
    assert_eq!(
        err(&deep),
        "at character 101: more than 100 nested parentheses"
    );
    let ok_deep = format!("1/{}s+1{}", "(".repeat(100), ")".repeat(100));
    assert_eq!(ok(&ok_deep), (vec![1.0], vec![1.0, 1.0]));
    // Every message is one line.
    assert!(!err("1/(s+1").contains('\n'));
}

#[test]
fn a_typed_plant_is_the_realised_plant() {
    // StateSpace::from_text is the parse and from_num_den: the paper's plant at a few frequencies.
    let g = StateSpace::from_text("3.038e4/(s^2 + 0.7413 s + 243.3)").unwrap();
    for &w in &[0.1, 15.6, 100.0, 1e4] {
        let s = Complex64::new(0.0, w);
        let want = 3.038e4 / (s * s + 0.7413 * s + 243.3);
        assert!(
            (g.freq_response(w) - want).norm() <= 1e-12 * want.norm(),
            "ω = {w}"
        );
    }
    assert!(StateSpace::from_text("s^2/(s+1)").is_err());
}

#[test]
fn random_text_never_panics_and_every_success_is_proper_and_finite() {
    // Texts drawn from the grammar's own characters (and a few others): each either parses to a
    // proper, finite ratio or is refused with one line.
    let alphabet: Vec<char> = "s0123456789.eE+-*/^() −x".chars().collect();
    let mut state: u64 = 0x5EED;
    let mut next = |m: usize| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) as usize) % m
    };
    let mut parsed = 0;
    for _ in 0..20_000 {
        let len = 1 + next(24);
        let text: String = (0..len).map(|_| alphabet[next(alphabet.len())]).collect();
        match parse_tf(&text) {
            Ok((num, den)) => {
                parsed += 1;
                assert!(num.len() <= den.len(), "{text}: {num:?}/{den:?}");
                assert!(num.iter().chain(&den).all(|x| x.is_finite()), "{text}");
                assert!(den.iter().any(|&x| x != 0.0), "{text}");
            }
            Err(e) => assert!(!e.to_string().contains('\n'), "{text}: {e}"),
        }
    }
    assert!(parsed > 100, "only {parsed} texts parsed");
}
