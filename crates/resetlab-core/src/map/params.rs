//! The parameters a map axis can move, by name: the catalogue's (`Design::set_param`: the
//! element's, the lead's α, the controller's) and, in a general loop (version 2), the loop's
//! crossover rule `crossover_rule_hz` and every numeric parameter of a block factor as
//! `BLOCK.INDEX.PARAM` — BLOCK one of `c_pre`, `c_s`, `c_par`, `c_pos`, `plant`, INDEX the
//! factor's place in the block from 0, PARAM the factor's catalogue name (`c_s.0.w_hz`: the
//! corner of the first factor of the trigger filter, a low-pass).

use crate::catalogue::{param_names as catalogue_names, ParamSpec, DESIGN_PARAMS};
use crate::design::{Block, Design, LoopSpec};
use crate::error::{Error, Result};

/// A general loop's blocks by their map names.
const BLOCKS: [&str; 5] = ["c_pre", "c_s", "c_par", "c_pos", "plant"];

fn block<'a>(lp: &'a LoopSpec, name: &str) -> Option<&'a Block> {
    match name {
        "c_pre" => lp.c_pre.as_ref(),
        "c_s" => lp.c_s.as_ref(),
        "c_par" => lp.c_par.as_ref(),
        "c_pos" => lp.c_pos.as_ref(),
        "plant" => Some(&lp.plant),
        _ => None,
    }
}

fn block_mut<'a>(lp: &'a mut LoopSpec, name: &str) -> Option<&'a mut Block> {
    match name {
        "c_pre" => lp.c_pre.as_mut(),
        "c_s" => lp.c_s.as_mut(),
        "c_par" => lp.c_par.as_mut(),
        "c_pos" => lp.c_pos.as_mut(),
        "plant" => Some(&mut lp.plant),
        _ => None,
    }
}

/// Every name a map axis can move on `design`, in the order: the design's own parameters,
/// the element's, then (general loop) the crossover rule and the block factors'.
pub fn param_names(design: &Design) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    if design.loop_.is_none() {
        names.extend(
            DESIGN_PARAMS
                .iter()
                .filter(|p| design.param(p.name).is_ok())
                .map(|p| p.name.to_string()),
        );
    }
    if let Some(entry) = design.element.as_ref().and_then(|e| e.entry().ok()) {
        names.extend(entry.params.iter().map(|p| p.name.to_string()));
    }
    if let Some(lp) = &design.loop_ {
        names.push("crossover_rule_hz".into());
        for b in BLOCKS {
            let Some(blk) = block(lp, b) else { continue };
            for (i, f) in blk.factors.iter().enumerate() {
                for p in f.entry().params {
                    if f.param(p.name).is_some() {
                        names.push(format!("{b}.{i}.{}", p.name));
                    }
                }
            }
        }
    }
    names
}

/// What a map name is: a block factor's `BLOCK.INDEX.PARAM` (split), a dotted name that does
/// not parse, or a plain name.
enum Name<'a> {
    Factor(&'a str, usize, &'a str),
    Malformed,
    Plain,
}

fn split(name: &str) -> Name<'_> {
    let Some((b, rest)) = name.split_once('.') else {
        return Name::Plain;
    };
    rest.split_once('.')
        .and_then(|(i, p)| i.parse().ok().map(|i| Name::Factor(b, i, p)))
        .unwrap_or(Name::Malformed)
}

/// The catalogue's entry of map parameter `name` on `design` (for a block factor's, its
/// factor kind's entry): its label, unit, range and scale.
pub fn param_spec(design: &Design, name: &str) -> Option<&'static ParamSpec> {
    let (b, index, param) = match split(name) {
        Name::Plain => return crate::catalogue::param(name),
        Name::Malformed => return None,
        Name::Factor(b, i, p) => (b, i, p),
    };
    let f = block(design.loop_.as_ref()?, b)?.factors.get(index)?;
    f.entry().params.iter().find(|p| p.name == param)
}

fn unknown(design: &Design, name: &str) -> Error {
    Error::Infeasible(format!(
        "unknown map parameter '{name}' for this design (it has: {})",
        param_names(design).join(", ")
    ))
}

/// Store `v` as parameter `name` (no range check: the build does it). An unknown name, or one
/// this design has no place for, is an error listing the names it has.
pub fn set_param(design: &mut Design, name: &str, v: f64) -> Result<()> {
    if let Name::Malformed = split(name) {
        return Err(unknown(design, name));
    }
    if let Name::Factor(b, index, param) = split(name) {
        let found = design
            .loop_
            .as_mut()
            .and_then(|lp| block_mut(lp, b))
            .and_then(|blk| blk.factors.get_mut(index))
            .filter(|f| f.param(param).is_some());
        return match found {
            Some(f) => f.set_param(param, v),
            None => Err(unknown(design, name)),
        };
    }
    if name == "crossover_rule_hz" {
        return match design.loop_.as_mut() {
            Some(lp) => {
                lp.crossover_rule_hz = Some(v);
                Ok(())
            }
            None => Err(unknown(design, name)),
        };
    }
    if !catalogue_names().contains(&name) {
        return Err(unknown(design, name));
    }
    design.set_param(name, v)
}

/// The value `name` has on `design` where known without building (`None`: left to a rule, α
/// and k_p); an error as [`set_param`]'s.
pub fn get_param(design: &Design, name: &str) -> Result<Option<f64>> {
    if let Name::Malformed = split(name) {
        return Err(unknown(design, name));
    }
    if let Name::Factor(b, index, param) = split(name) {
        return design
            .loop_
            .as_ref()
            .and_then(|lp| block(lp, b))
            .and_then(|blk| blk.factors.get(index))
            .and_then(|f| f.param(param))
            .map(Some)
            .ok_or_else(|| unknown(design, name));
    }
    if name == "crossover_rule_hz" {
        return match &design.loop_ {
            Some(lp) => Ok(lp.crossover_rule_hz),
            None => Err(unknown(design, name)),
        };
    }
    if !catalogue_names().contains(&name) {
        return Err(unknown(design, name));
    }
    design.param(name)
}
