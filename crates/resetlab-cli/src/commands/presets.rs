//! `resetlab presets`: the named designs with a one-line description.

use clap::Args;
use serde::Serialize;

use resetlab_core::presets;

use super::Doc;
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct PresetsArgs {}

/// One preset.
#[derive(Serialize)]
pub struct PresetEntry {
    pub name: &'static str,
    pub description: &'static str,
}

pub fn run(_: PresetsArgs) -> Result<Vec<PresetEntry>, Fail> {
    Ok(presets::all()
        .map(|&(name, description)| PresetEntry { name, description })
        .collect())
}

pub const DOC: Doc = Doc {
    example: "presets",
    keys: &[
        ("[].name", "preset name, for `--preset`"),
        (
            "[].description",
            "what it is and where it comes from in the paper",
        ),
    ],
};
