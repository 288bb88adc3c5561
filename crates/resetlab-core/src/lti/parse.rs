//! A transfer function typed as text ([`parse_tf`]): a recursive-descent parser over quotients
//! of polynomials, with the work bounded whatever the text (orders, exponents, nesting).

use crate::error::{Error, Result};

// The highest order of any polynomial of a parsed transfer function (and highest |exponent|)
// is the realisation's limit.
use super::MAX_TF_ORDER;
/// Deepest nesting of parentheses.
const MAX_DEPTH: usize = 100;

/// A transfer function typed as text, as an engineer writes it, as (num, den) in descending
/// powers of s: `3.038e4/(s^2 + 0.7413 s + 243.3)`, `(s/100+1)/(s/1000+1)`, `1/(s*(s+1))`,
/// `(s+1)^2*(s+3)/(s+2)^3`, `2 s^2/(s^2 + 1)`.
///
/// The grammar (lowest precedence first; spaces anywhere between tokens):
///
/// ```text
/// sum     = product { ("+" | "-") product }
/// product = signed { ("*" | "/") signed | implicit }   implicit: a signed that starts with s or (
/// signed  = { "+" | "-" } power                        −s^2 is −(s²)
/// power   = atom [ ("^" | "**") ["+" | "-"] integer ]  |exponent| ≤ 40
/// atom    = number | "s" | "(" sum ")"                 number: 12, .5, 3.038e4, 2.5E+2
/// ```
///
/// Implicit multiplication binds like `*` (`1/2s` is s/2) and needs an `s` or a `(` on its right
/// (`2 3` is an error, not 6). `−` (U+2212), `·` and `×` read as `-` and `*`. Values are quotients
/// of polynomials, so `a/b` may divide anything by anything (cross multiplication; a constant
/// divisor divides the numerator, so `s/100` is 0.01 s), but no `s` may sit in an exponent. Every
/// polynomial met on the way, numerator and denominator, has order at most [`MAX_TF_ORDER`] = 40,
/// exponents are at most 40 in size and parentheses nest at most 100 deep. The result is not
/// reduced except for common powers of s (`s/(s(s+1))` is 1/(s+1); (s+1)/(s+1) stays as typed)
/// and a constant denominator folded into the numerator.
///
/// A failure is one line: where the text stops making sense, [`Error::Parse`] with the 1-based
/// character and what was expected there ("at character 12: expected a number, `s` or `(`,
/// found `)`"; "at character 2: division by zero" for a zero denominator); or why the whole is
/// refused, "improper: numerator order 3 > denominator order 2" (proper ratios only) or
/// coefficients that overflow.
pub fn parse_tf(text: &str) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut p = Parser {
        chars: text.chars().collect(),
        pos: 0,
        depth: 0,
    };
    let r = p.sum()?;
    if let Some(c) = p.peek() {
        let what = if c == ')' {
            "unmatched `)`".to_string()
        } else {
            format!("expected an operator or the end, found `{c}`")
        };
        return Err(p.error(what));
    }
    finish(r)
}

/// A polynomial, ascending powers of s, never empty.
type Poly = Vec<f64>;

/// num/den; den is never the zero polynomial.
#[derive(Debug, Clone, PartialEq)]
struct Ratio {
    num: Poly,
    den: Poly,
}

impl Ratio {
    fn constant(k: f64) -> Self {
        Self {
            num: vec![k],
            den: vec![1.0],
        }
    }

    /// k for the constant k/1.
    fn scalar(&self) -> Option<f64> {
        (self.num.len() == 1 && self.den == [1.0]).then(|| self.num[0])
    }

    /// (n, d) for a constant n/d.
    fn fraction(&self) -> Option<(f64, f64)> {
        (self.num.len() == 1 && self.den.len() == 1).then(|| (self.num[0], self.den[0]))
    }
}

/// Highest nonzero coefficient kept (the zero polynomial is [0]).
fn trim(mut p: Poly) -> Poly {
    while p.len() > 1 && p.last() == Some(&0.0) {
        p.pop();
    }
    p
}

fn is_zero(p: &[f64]) -> bool {
    p.iter().all(|&c| c == 0.0)
}

fn mul(a: &[f64], b: &[f64]) -> Poly {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    trim(out)
}

fn add(a: &[f64], b: &[f64], sign: f64) -> Poly {
    let mut out = vec![0.0; a.len().max(b.len())];
    for (i, o) in out.iter_mut().enumerate() {
        *o = a.get(i).copied().unwrap_or(0.0) + sign * b.get(i).copied().unwrap_or(0.0);
    }
    trim(out)
}

fn scale(a: &[f64], k: f64) -> Poly {
    trim(a.iter().map(|x| x * k).collect())
}

struct Parser {
    chars: Vec<char>,
    /// Index of the next character (0-based; messages say pos + 1).
    pos: usize,
    depth: usize,
}

impl Parser {
    fn error(&self, what: impl Into<String>) -> Error {
        self.error_at(self.pos, what)
    }

    fn error_at(&self, pos: usize, what: impl Into<String>) -> Error {
        Error::Parse {
            at: pos + 1,
            what: what.into(),
        }
    }

    /// The next significant character (spaces skipped), with the typographic forms read as ASCII.
    fn peek(&mut self) -> Option<char> {
        while self.chars.get(self.pos).is_some_and(|c| c.is_whitespace()) {
            self.pos += 1;
        }
        self.chars.get(self.pos).map(|&c| match c {
            '−' => '-',
            '·' | '×' => '*',
            c => c,
        })
    }

    /// What the messages call the next character.
    fn found(&mut self) -> String {
        match self.peek() {
            Some(c) => format!("`{c}`"),
            None => "the end".into(),
        }
    }

    /// The checked order of a result made at the operator at `at`.
    fn bounded(&self, r: Ratio, at: usize) -> Result<Ratio> {
        let order = r.num.len().max(r.den.len()) - 1;
        if order > MAX_TF_ORDER {
            return Err(self.error_at(
                at,
                format!(
                    "this makes a polynomial of order {order}, above the limit of {MAX_TF_ORDER}"
                ),
            ));
        }
        Ok(r)
    }

    fn sum(&mut self) -> Result<Ratio> {
        let mut acc = self.product()?;
        while let Some(op @ ('+' | '-')) = self.peek() {
            let at = self.pos;
            self.pos += 1;
            let rhs = self.product()?;
            let sign = if op == '+' { 1.0 } else { -1.0 };
            let r = if acc.den == rhs.den {
                Ratio {
                    num: add(&acc.num, &rhs.num, sign),
                    den: acc.den,
                }
            } else {
                Ratio {
                    num: add(&mul(&acc.num, &rhs.den), &mul(&rhs.num, &acc.den), sign),
                    den: mul(&acc.den, &rhs.den),
                }
            };
            acc = self.bounded(r, at)?;
        }
        Ok(acc)
    }

    fn product(&mut self) -> Result<Ratio> {
        let mut acc = self.signed()?;
        loop {
            let next = self.peek();
            let at = self.pos;
            let op = match next {
                Some('*') => {
                    self.pos += 1;
                    '*'
                }
                Some('/') => {
                    self.pos += 1;
                    '/'
                }
                // Implicit multiplication: 2s, 2 s^2, 3(s + 1), (s+1)(s+2).
                Some('s' | '(') => '*',
                _ => return Ok(acc),
            };
            let rhs = self.signed()?;
            let r = if op == '*' {
                times(&acc, &rhs)
            } else {
                if is_zero(&rhs.num) {
                    return Err(self.error_at(at, "division by zero"));
                }
                over(&acc, &rhs)
            };
            acc = self.bounded(r, at)?;
        }
    }

    fn signed(&mut self) -> Result<Ratio> {
        // A loop, not recursion: a run of signs costs no stack.
        let mut sign = 1.0;
        while let Some(c @ ('+' | '-')) = self.peek() {
            self.pos += 1;
            if c == '-' {
                sign = -sign;
            }
        }
        let r = self.power()?;
        Ok(Ratio {
            num: scale(&r.num, sign),
            den: r.den,
        })
    }

    fn power(&mut self) -> Result<Ratio> {
        let base = self.atom()?;
        let next = self.peek();
        let at = self.pos;
        match next {
            Some('^') => self.pos += 1,
            Some('*') if self.chars.get(self.pos + 1) == Some(&'*') => self.pos += 2,
            _ => return Ok(base),
        }
        let k = self.exponent()?;
        if k < 0 && is_zero(&base.num) {
            return Err(self.error_at(at, "zero to a negative power"));
        }
        let (num, den) = if k < 0 {
            (&base.den, &base.num)
        } else {
            (&base.num, &base.den)
        };
        let mut r = Ratio::constant(1.0);
        for _ in 0..k.unsigned_abs() {
            r = self.bounded(
                Ratio {
                    num: mul(&r.num, num),
                    den: mul(&r.den, den),
                },
                at,
            )?;
        }
        Ok(r)
    }

    /// An integer exponent with an optional sign, |k| ≤ MAX_TF_ORDER.
    fn exponent(&mut self) -> Result<i64> {
        let mut negative = false;
        if let Some(c @ ('+' | '-')) = self.peek() {
            negative = c == '-';
            self.pos += 1;
        }
        let _ = self.peek();
        let start = self.pos;
        let expected = |p: &mut Self| {
            let found = p.found();
            p.error(format!(
                "expected an integer exponent (at most {MAX_TF_ORDER}), found {found}"
            ))
        };
        while self.chars.get(self.pos).is_some_and(|c| c.is_ascii_digit()) {
            self.pos += 1;
        }
        if self.pos == start {
            return Err(expected(self));
        }
        if self
            .chars
            .get(self.pos)
            .is_some_and(|&c| c == '.' || c == 'e' || c == 'E')
        {
            self.pos = start;
            return Err(self.error("expected an integer exponent, found a fraction"));
        }
        let digits: String = self.chars[start..self.pos].iter().collect();
        let k: u64 = digits.parse().unwrap_or(u64::MAX);
        if k > MAX_TF_ORDER as u64 {
            return Err(self.error_at(
                start,
                format!("the exponent {digits} is above the limit of {MAX_TF_ORDER}"),
            ));
        }
        Ok(if negative { -(k as i64) } else { k as i64 })
    }

    fn atom(&mut self) -> Result<Ratio> {
        match self.peek() {
            Some('s') => {
                self.pos += 1;
                Ok(Ratio {
                    num: vec![0.0, 1.0],
                    den: vec![1.0],
                })
            }
            Some('(') => {
                let open = self.pos;
                if self.depth >= MAX_DEPTH {
                    return Err(self.error(format!("more than {MAX_DEPTH} nested parentheses")));
                }
                self.pos += 1;
                self.depth += 1;
                let r = self.sum()?;
                self.depth -= 1;
                if self.peek() != Some(')') {
                    let found = self.found();
                    return Err(self.error(format!(
                        "expected `)` to close the `(` at character {}, found {found}",
                        open + 1
                    )));
                }
                self.pos += 1;
                Ok(r)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            _ => {
                let found = self.found();
                Err(self.error(format!("expected a number, `s` or `(`, found {found}")))
            }
        }
    }

    /// digits [. digits] [(e|E) [+|-] digits], at least one mantissa digit.
    fn number(&mut self) -> Result<Ratio> {
        let start = self.pos;
        let digit = |p: &Self, i: usize| p.chars.get(i).is_some_and(|c| c.is_ascii_digit());
        let mut i = start;
        while digit(self, i) {
            i += 1;
        }
        let mut mantissa = i > start;
        if self.chars.get(i) == Some(&'.') {
            i += 1;
            mantissa |= digit(self, i);
            while digit(self, i) {
                i += 1;
            }
        }
        if !mantissa {
            return Err(self.error("expected a number, `s` or `(`, found `.`"));
        }
        if matches!(self.chars.get(i), Some('e' | 'E')) {
            let mut j = i + 1;
            if matches!(self.chars.get(j), Some('+' | '-' | '−')) {
                j += 1;
            }
            if !digit(self, j) {
                let text: String = self.chars[start..j.min(self.chars.len())].iter().collect();
                return Err(self.error(format!(
                    "`{text}` is not a number: its exponent needs digits"
                )));
            }
            while digit(self, j) {
                j += 1;
            }
            i = j;
        }
        let text: String = self.chars[start..i]
            .iter()
            .map(|&c| if c == '−' { '-' } else { c })
            .collect();
        let value: f64 = text
            .parse()
            .map_err(|_| self.error(format!("`{text}` is not a number")))?;
        if !value.is_finite() {
            return Err(self.error(format!("the number `{text}` is out of range")));
        }
        self.pos = i;
        Ok(Ratio::constant(value))
    }
}

/// a·b, a constant factor scaling the other's numerator.
fn times(a: &Ratio, b: &Ratio) -> Ratio {
    match (a.scalar(), b.scalar()) {
        (Some(k), _) => Ratio {
            num: scale(&b.num, k),
            den: b.den.clone(),
        },
        (_, Some(k)) => Ratio {
            num: scale(&a.num, k),
            den: a.den.clone(),
        },
        _ => Ratio {
            num: mul(&a.num, &b.num),
            den: mul(&a.den, &b.den),
        },
    }
}

/// a/b for b ≠ 0: a constant divisor divides the numerator (s/100 is 0.01 s), anything else
/// cross-multiplies.
fn over(a: &Ratio, b: &Ratio) -> Ratio {
    match b.fraction() {
        Some((n, d)) => Ratio {
            num: trim(a.num.iter().map(|x| x * d / n).collect()),
            den: a.den.clone(),
        },
        None => Ratio {
            num: mul(&a.num, &b.den),
            den: mul(&a.den, &b.num),
        },
    }
}

/// Common powers of s cancelled, a constant denominator folded into the numerator, the ratio
/// checked (proper, finite) and returned in descending powers.
fn finish(mut r: Ratio) -> Result<(Vec<f64>, Vec<f64>)> {
    if !is_zero(&r.num) {
        while r.num[0] == 0.0 && r.den[0] == 0.0 {
            r.num.remove(0);
            r.den.remove(0);
        }
    }
    if let Some(&d) = r.den.first().filter(|_| r.den.len() == 1) {
        if d != 1.0 {
            r.num = r.num.iter().map(|x| x / d).collect();
            r.den = vec![1.0];
        }
    }
    if r.num.iter().chain(&r.den).any(|x| !x.is_finite()) {
        return Err(Error::Infeasible(
            "the transfer function's coefficients overflow (they are not finite numbers)".into(),
        ));
    }
    if is_zero(&r.den) {
        return Err(Error::Infeasible(
            "the denominator is zero (its coefficients underflow)".into(),
        ));
    }
    let (nn, nd) = (r.num.len() - 1, r.den.len() - 1);
    if nn > nd {
        return Err(Error::Infeasible(format!(
            "improper: numerator order {nn} > denominator order {nd}"
        )));
    }
    // Descending, and −0 (from a sign) printed as 0.
    let out = |p: Poly| p.into_iter().rev().map(|x| x + 0.0).collect();
    Ok((out(r.num), out(r.den)))
}

#[cfg(test)]
#[path = "parse_tests.rs"]
mod tests;
