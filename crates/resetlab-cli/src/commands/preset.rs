//! `resetlab preset NAME`: a preset's design JSON (the schema `--design FILE` reads back).

use clap::Args;

use resetlab_core::design::Design;
use resetlab_core::presets::preset;

use super::Doc;
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct PresetArgs {
    /// The preset (see `resetlab presets`).
    pub name: String,
}

pub fn run(a: PresetArgs) -> Result<Design, Fail> {
    Ok(preset(&a.name)?)
}

/// The design schema, shared with `tune` (its `design` key).
pub const DESIGN_KEYS: &[(&str, &str)] = &[
    ("name", "the design's name"),
    ("description", "one line about it"),
    (
        "element",
        "the reset element, or null for a PID: `kind` (clegg, gci, fore, sore, sosre, fosre, general) and its parameters in Hz",
    ),
    ("element.*", "(per kind)"),
    ("cglp", "the CgLp lead after the element, or null"),
    ("cglp.alpha", "α, or null for the α rule"),
    ("controller", "PI, tamed derivative, low-pass and crossover target"),
    ("controller.kp", "k_p, or null for the crossover rule"),
    ("controller.w_i_hz", "PI corner ω_i (Hz)"),
    ("controller.w_d_hz", "tamed-derivative zero ω_d (Hz)"),
    ("controller.w_t_hz", "tamed-derivative pole ω_t (Hz)"),
    ("controller.w_f_hz", "low-pass corner ω_f (Hz)"),
    ("controller.w_c_hz", "crossover target ω_c (Hz)"),
    ("plant", "plant num(s)/den(s)"),
    ("plant.num", "numerator, descending powers of s"),
    ("plant.den", "denominator, descending powers of s"),
];

pub const DOC: Doc = Doc {
    example: "preset set1-fosre",
    keys: DESIGN_KEYS,
};
