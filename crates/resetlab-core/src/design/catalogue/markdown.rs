//! `docs/catalogue.md`, rendered from the catalogue (the CLI prints it with the hidden command
//! `catalogue-markdown`; a test there keeps the file equal to this rendering).

use std::fmt::Write as _;

use super::{flag, ParamSpec, Scale, DESIGN_PARAMS, ELEMENTS, FACTORS};
use crate::design::OVERRIDE_PARAMS;
use crate::error::Num;

const INTRO: &str = "\
# The catalogue

Generated from the core's catalogue (`resetlab_core::catalogue`); a test fails when this file and
the catalogue disagree. Regenerate with

```sh
cargo run -q -p resetlab-cli -- catalogue-markdown > docs/catalogue.md
```

Every element kind, design parameter and block factor with its parameters. The app's sliders
(label, range, scale, tooltip, the defaults when the element type changes), the CLI's override
flags and the names a script or a map axis uses all come from here. A name is the design JSON's
field; its flag, where the CLI has one, is `--` and the name with `-` for `_`. A range is where a
slider starts, not a limit: a design may carry a value outside it, and building the design checks
the core's own limits (docs/conventions.md).
";

/// Markdown table cell text: `|` escaped.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

fn range(p: &ParamSpec) -> String {
    format!("{} … {}", Num(p.range.0), Num(p.range.1))
}

fn scale(p: &ParamSpec) -> &'static str {
    match (p.scale, p.integer) {
        (_, true) => "whole",
        (Scale::Log, _) => "log",
        (Scale::Linear, _) => "linear",
    }
}

fn names(ps: &[ParamSpec]) -> String {
    if ps.is_empty() {
        return "—".into();
    }
    ps.iter()
        .map(|p| format!("`{}`", p.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One row per parameter: name, symbol, unit, range, default, scale, where it applies, flag,
/// meaning.
fn param_table(md: &mut String, rows: &[(&ParamSpec, String)], with_flag: bool) {
    let flag_col = if with_flag { " CLI flag |" } else { "" };
    let flag_rule = if with_flag { "---|" } else { "" };
    let _ = writeln!(
        md,
        "| name | symbol | unit | range | default | scale | of |{flag_col} meaning |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|{flag_rule}---|");
    for (p, of) in rows {
        let mut meaning = p.tooltip.to_string();
        if let Some(r) = p.rule {
            let _ = write!(meaning, ". Left out (\"{}\"): {}", r.label, r.tooltip);
        }
        let flag = if !with_flag {
            String::new()
        } else if OVERRIDE_PARAMS.contains(&p.name) {
            format!(" `{}` |", flag(p.name))
        } else {
            " — |".into()
        };
        let unit = if p.unit.is_empty() { "—" } else { p.unit };
        let _ = writeln!(
            md,
            "| `{}` | {} | {unit} | {} | {} | {} | {of} |{flag} {} |",
            p.name,
            p.label,
            range(p),
            Num(p.default),
            scale(p),
            cell(&meaning)
        );
    }
}

/// The whole of docs/catalogue.md.
pub fn markdown() -> String {
    let mut md = String::from(INTRO);
    md.push_str("\n## Element kinds\n\n");
    md.push_str("| kind | element | base-linear (A_ρ = I) and reset | CgLp lead | parameters |\n");
    md.push_str("|---|---|---|---|---|\n");
    for e in ELEMENTS {
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} |",
            e.kind,
            e.title,
            cell(e.law),
            if e.cglp { "yes" } else { "no" },
            names(e.params)
        );
    }
    md.push_str("\n## Parameters of a design\n\n");
    md.push_str(
        "The loop's own parameters, then the elements' (each name once, with the kinds that have \
         it).\n\n",
    );
    let mut rows: Vec<(&ParamSpec, String)> = DESIGN_PARAMS
        .iter()
        .map(|p| (p, "loop".to_string()))
        .collect();
    for e in ELEMENTS {
        for p in e.params {
            if rows.iter().any(|(q, _)| q.name == p.name) {
                continue;
            }
            let kinds: Vec<String> = ELEMENTS
                .iter()
                .filter(|k| k.params.iter().any(|q| q.name == p.name))
                .map(|k| format!("`{}`", k.kind))
                .collect();
            rows.push((p, kinds.join(", ")));
        }
    }
    param_table(&mut md, &rows, true);
    md.push_str("\n## Block factors\n\n");
    md.push_str(
        "The linear factors the loop editor will multiply a loop from (not yet used by a design: \
         today's loop is the fixed chain of docs/conventions.md). Frequencies in Hz.\n\n",
    );
    md.push_str("| kind | factor | transfer function | parameters |\n|---|---|---|---|\n");
    for f in FACTORS {
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} |",
            f.kind,
            f.title,
            cell(f.formula),
            names(f.params)
        );
    }
    md.push('\n');
    let mut rows: Vec<(&ParamSpec, String)> = Vec::new();
    for f in FACTORS {
        for p in f.params {
            if rows.iter().any(|(q, _)| q.name == p.name) {
                continue;
            }
            let kinds: Vec<String> = FACTORS
                .iter()
                .filter(|k| k.params.iter().any(|q| q.name == p.name))
                .map(|k| format!("`{}`", k.kind))
                .collect();
            rows.push((p, kinds.join(", ")));
        }
    }
    param_table(&mut md, &rows, false);
    md
}
