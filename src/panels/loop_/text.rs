//! What the diagram's boxes say: each block's factors as short formulas (the catalogue's
//! `formula`, or its `title` where the formula is long), and on hover every factor with its
//! values. A version-1 design's blocks are written from its fields (the paper's loop), without
//! building it.

use resetlab_core::catalogue::{self, FactorSpec, Root};
use resetlab_core::design::{Block, BuiltDesign, Design, LoopSpec};

use super::BlockId;

/// One box of the diagram.
pub struct BoxSpec {
    pub id: BlockId,
    /// The lines shown in the box.
    pub lines: Vec<String>,
    /// The hover text: every factor with its values.
    pub details: String,
    /// The block is absent (no parallel path: C_par = 0): drawn faint.
    pub absent: bool,
}

/// A number as a person reads it: four significant decimals, or an exponent far from 1.
pub fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if (1e-3..1e5).contains(&a) {
        let s = format!("{x:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        return s.to_string();
    }
    let s = format!("{x:.3e}");
    match s.split_once('e') {
        Some((m, e)) => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        None => s,
    }
}

/// A polynomial in s from its coefficients in descending powers: "s² + 0.7413 s + 243.3".
pub fn poly(c: &[f64]) -> String {
    const SUP: [&str; 10] = ["⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"];
    let n = c.len();
    let mut out = String::new();
    for (i, &a) in c.iter().enumerate() {
        if a == 0.0 && n > 1 {
            continue;
        }
        let power = n - 1 - i;
        let s = match power {
            0 => String::new(),
            1 => "s".to_string(),
            p if p < 10 => format!("s{}", SUP[p]),
            p => format!("s^{p}"),
        };
        let sign = if a < 0.0 { "−" } else { "+" };
        let mag = a.abs();
        let term = match (mag == 1.0, s.is_empty()) {
            (_, true) => num(mag),
            (true, false) => s,
            (false, false) => format!("{} {s}", num(mag)),
        };
        if out.is_empty() {
            out = if a < 0.0 { format!("−{term}") } else { term };
        } else {
            out.push_str(&format!(" {sign} {term}"));
        }
    }
    if out.is_empty() {
        "0".into()
    } else {
        out
    }
}

/// num(s)/den(s) written out, each side in parentheses when it has several terms.
pub fn ratio(num_c: &[f64], den_c: &[f64]) -> String {
    let wrap = |p: String| {
        if p.contains(" + ") || p.contains(" − ") {
            format!("({p})")
        } else {
            p
        }
    };
    format!("{}/{}", wrap(poly(num_c)), wrap(poly(den_c)))
}

fn roots(r: &[Root]) -> String {
    let one = |r: &Root| match r {
        Root::Real(x) => num(*x),
        Root::Complex([re, im]) => format!(
            "{} {} {}j",
            num(*re),
            if *im < 0.0 { "−" } else { "+" },
            num(im.abs())
        ),
    };
    format!("[{}]", r.iter().map(one).collect::<Vec<_>>().join(", "))
}

/// A factor without scalar parameters (tf, zpk, ss, CgLp lead) written out: its coefficients.
pub fn fixed_text(f: &FactorSpec) -> Option<String> {
    Some(match f {
        FactorSpec::Tf { num: n, den } => {
            format!("{}   (num = {n:?}, den = {den:?})", ratio(n, den))
        }
        FactorSpec::Zpk {
            zeros_hz,
            poles_hz,
            k,
        } => format!(
            "k = {}, zeros (Hz) {}, poles (Hz) {}",
            num(*k),
            roots(zeros_hz),
            roots(poles_hz)
        ),
        FactorSpec::Ss { a, d, .. } => format!(
            "{} states (A {}×{}, B, C), D = {}",
            a.len(),
            a.len(),
            a.first().map_or(0, Vec::len),
            num(*d)
        ),
        FactorSpec::CglpLead {
            w_r_hz,
            w_f_hz,
            beta,
            fractional,
        } => {
            let mut s = format!("ω_r = {} Hz, ω_f = {} Hz", num(*w_r_hz), num(*w_f_hz));
            if let Some(b) = beta {
                s.push_str(&format!(", β = {}", num(*b)));
            }
            if let Some(fr) = fractional {
                s.push_str(&format!(
                    ", fractional: λ = {}, ω_l = {} Hz",
                    num(fr.lambda),
                    num(fr.w_l_hz)
                ));
            }
            s
        }
        FactorSpec::Frf(d) => match (d.freq_hz.first(), d.freq_hz.last()) {
            (Some(a), Some(b)) => format!(
                "'{}': {} points, {} … {} Hz",
                d.name,
                d.len(),
                num(*a),
                num(*b)
            ),
            _ => format!("'{}': no data", d.name),
        },
        _ => return None,
    })
}

/// A factor's line in its box: a gain's value, a transfer function's polynomials, else the
/// catalogue's formula when short and its title otherwise.
pub fn factor_line(f: &FactorSpec) -> String {
    let e = f.entry();
    match f {
        FactorSpec::Gain { k } => format!("k = {}", num(*k)),
        FactorSpec::Tf { num: n, den } => ratio(n, den),
        _ => {
            let short = e.formula.split(" (").next().unwrap_or(e.formula);
            if short.chars().count() <= 24 && !short.contains(", ") {
                short.to_string()
            } else {
                e.title.to_string()
            }
        }
    }
}

/// A factor with its values: "Lead/lag (s/ω_z + 1)/(s/ω_p + 1): ω_z = 50 Hz, ω_p = 500 Hz".
pub fn factor_detail(f: &FactorSpec) -> String {
    let e = f.entry();
    let values: Vec<String> = (e.params.iter())
        .filter_map(|p| {
            let v = f.param(p.name)?;
            let unit = if p.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", p.unit)
            };
            Some(format!("{} = {}{unit}", p.label, num(v)))
        })
        .collect();
    let values = match fixed_text(f) {
        Some(t) => t,
        None => values.join(", "),
    };
    if values.is_empty() {
        format!("{} {}", e.title, e.formula)
    } else {
        format!("{} {}: {values}", e.title, e.formula)
    }
}

fn block_box(id: BlockId, block: Option<&Block>, unit: &str) -> BoxSpec {
    let factors = block.map_or(&[][..], |b| b.factors.as_slice());
    let mut lines: Vec<String> = factors.iter().map(factor_line).collect();
    let mut details: Vec<String> = factors.iter().map(factor_detail).collect();
    if lines.is_empty() {
        lines.push(unit.into());
        details.push(format!("{} = {unit}: no factors", id.name()));
    }
    BoxSpec {
        id,
        lines,
        details: details.join("\n"),
        absent: false,
    }
}

/// The reset element's box: its kind and its γ (or R = 1 without one).
fn element_box(d: &Design) -> BoxSpec {
    let Some(el) = &d.element else {
        return BoxSpec {
            id: BlockId::Reset,
            lines: vec!["none: R = 1".into()],
            details: "no reset element (a linear loop)".into(),
            absent: false,
        };
    };
    let mut lines = vec![el.kind_name().to_uppercase()];
    if let Some(g) = el.param("gamma") {
        lines.push(format!("γ = {}", num(g)));
    }
    let details = match el.entry() {
        Ok(e) => (e.params.iter())
            .filter_map(|p| {
                el.param(p.name)
                    .map(|v| format!("{} = {}", p.slider_text(), num(v)))
            })
            .collect::<Vec<_>>()
            .join("\n"),
        Err(_) => String::new(),
    };
    BoxSpec {
        id: BlockId::Reset,
        lines,
        details: format!(
            "the reset element ({}), edited in the side panel\n{details}",
            el.kind_name()
        ),
        absent: false,
    }
}

/// The boxes of a version-2 design's loop.
pub fn general_boxes(d: &Design, l: &LoopSpec, built: Option<&BuiltDesign>) -> Vec<BoxSpec> {
    let mut pos = block_box(BlockId::Pos, l.c_pos.as_ref(), "1");
    if let Some(f) = l.crossover_rule_hz {
        let gain = built.and_then(BuiltDesign::general).map(|g| g.gain);
        let k = gain.map_or(String::new(), |k| format!(" = {}", num(k)));
        if l.c_pos.as_ref().is_none_or(|b| b.factors.is_empty()) {
            pos.lines.clear();
        }
        pos.lines
            .insert(0, format!("k_p{k} (rule at {} Hz)", num(f)));
        pos.details = format!(
            "k_p{k}: the crossover rule |L₁(j2π·{} Hz)| = 1\n{}",
            num(f),
            pos.details
        );
    }
    let par = match &l.c_par {
        Some(b) => block_box(BlockId::Par, Some(b), "1"),
        None => BoxSpec {
            id: BlockId::Par,
            lines: vec!["0 (no path)".into()],
            details: "no parallel path: C_par = 0".into(),
            absent: true,
        },
    };
    vec![
        block_box(BlockId::Pre, l.c_pre.as_ref(), "1"),
        block_box(BlockId::Trigger, l.c_s.as_ref(), "1"),
        element_box(d),
        par,
        pos,
        block_box(BlockId::Plant, Some(&l.plant), "1"),
    ]
}

/// The boxes of a version-1 design: the paper's loop, C_pre = C_s = 1, C_par = 0,
/// C_pos = k_p · PID · lead · LPF, G = num/den.
pub fn paper_boxes(d: &Design, built: Option<&BuiltDesign>) -> Vec<BoxSpec> {
    let c = &d.controller;
    let formula = |kind: &str| catalogue::factor(kind).map_or("", |e| e.formula);
    let kp = match (c.kp, built) {
        (Some(k), _) => format!("k_p = {}", num(k)),
        (None, Some(b)) => format!("k_p = {} (rule at {} Hz)", num(b.kp), num(c.w_c_hz)),
        (None, None) => format!("k_p (rule at {} Hz)", num(c.w_c_hz)),
    };
    let alpha = match (&d.cglp, built.and_then(|b| b.lead.as_ref())) {
        (None, _) => None,
        (Some(s), lead) => Some(match (s.alpha, lead) {
            (Some(a), _) => format!("α = {}", num(a)),
            (None, Some(l)) => format!("α = {} (rule)", num(l.alpha)),
            (None, None) => "α (rule)".to_string(),
        }),
    };
    let (lead_line, lead_detail) = match &alpha {
        Some(a) => (
            format!("D(s) lead, {a}"),
            format!(
                "the CgLp lead D(s) with its low-pass: {a}, ω_f = {} Hz",
                num(c.w_f_hz)
            ),
        ),
        None => (
            formula("low-pass2").to_string(),
            format!(
                "the second-order low-pass (ζ = 1): ω_f = {} Hz",
                num(c.w_f_hz)
            ),
        ),
    };
    let pos = BoxSpec {
        id: BlockId::Pos,
        lines: vec![
            kp.clone(),
            formula("pi").to_string(),
            formula("tamed-derivative").to_string(),
            lead_line,
        ],
        details: [
            kp,
            format!("PI: ω_i = {} Hz", num(c.w_i_hz)),
            format!(
                "tamed derivative: ω_d = {} Hz, ω_t = {} Hz",
                num(c.w_d_hz),
                num(c.w_t_hz)
            ),
            lead_detail,
        ]
        .join("\n"),
        absent: false,
    };
    let unit = |id: BlockId| BoxSpec {
        id,
        lines: vec!["1".into()],
        details: format!("{} = 1 in the paper's loop", id.name()),
        absent: false,
    };
    let plant = ratio(&d.plant.num, &d.plant.den);
    vec![
        unit(BlockId::Pre),
        unit(BlockId::Trigger),
        element_box(d),
        BoxSpec {
            id: BlockId::Par,
            lines: vec!["0 (no path)".into()],
            details: "C_par = 0 in the paper's loop".into(),
            absent: true,
        },
        pos,
        BoxSpec {
            id: BlockId::Plant,
            lines: vec![plant.clone()],
            details: format!("the plant G(s) = {plant}"),
            absent: false,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_polynomials_read_as_written() {
        assert_eq!(num(243.3), "243.3");
        assert_eq!(num(30380.0), "30380");
        assert_eq!(num(1e-4), "1e-4");
        assert_eq!(num(-2.5e6), "-2.5e6");
        assert_eq!(poly(&[1.0, 0.7413, 243.3]), "s² + 0.7413 s + 243.3");
        assert_eq!(poly(&[-2.0, 0.0, 1.0]), "−2 s² + 1");
        assert_eq!(
            ratio(&[3.038e4], &[1.0, 0.7413, 243.3]),
            "30380/(s² + 0.7413 s + 243.3)"
        );
    }
}
