//! `--plant-frf FILE` (repeatable; docs/cli.md): the plant replaced by measured frequency-response
//! data. Each file, or each FRF column group of one file, is one variation of the plant; a
//! command then runs once per variation. One variation prints the command's usual output; several
//! print `{"variations": [{"name": …, …the usual output…}, …], "worst": …}` with the worst case
//! where the command defines one (the smallest margin, the largest pseudo-sensitivity).

use serde::Serialize;

use resetlab_core::catalogue::FactorSpec;
use resetlab_core::design::{Block, Design};
use resetlab_core::frf::{parse_csv, FrfData};

use crate::args::DesignArgs;
use crate::fail::Fail;

/// A command's output, once or per variation of the plant.
#[derive(Serialize)]
#[serde(untagged)]
pub enum Varied<T: Serialize, W: Serialize> {
    One(T),
    Many {
        variations: Vec<Variation<T>>,
        #[serde(skip_serializing_if = "Option::is_none")]
        worst: Option<W>,
    },
}

/// One variation's output, under the name of its data.
#[derive(Serialize)]
pub struct Variation<T: Serialize> {
    pub name: String,
    #[serde(flatten)]
    pub output: T,
}

/// The FRFs of the `--plant-frf` files, in order (a file of several column groups gives several).
pub fn plant_frfs(files: &[String]) -> Result<Vec<FrfData>, Fail> {
    let mut all = Vec::new();
    for path in files {
        let flag = format!("--plant-frf {path}");
        let bytes = std::fs::read(path).map_err(|e| Fail::flag(&flag, e))?;
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            Fail::flag(
                &flag,
                format!(
                    "not a text file (invalid UTF-8 at byte {})",
                    e.valid_up_to()
                ),
            )
        })?;
        let name = std::path::Path::new(path)
            .file_stem()
            .map_or_else(|| path.clone(), |s| s.to_string_lossy().into_owned());
        all.extend(parse_csv(text, &name).map_err(|e| Fail::flag(&flag, e))?);
    }
    Ok(all)
}

/// Run `one` on the design, or on each variation of its plant, and pick the worst case.
pub fn run_varied<T: Serialize, W: Serialize>(
    args: &DesignArgs,
    one: impl Fn(Design) -> Result<T, Fail>,
    worst: impl Fn(&[Variation<T>]) -> Option<W>,
) -> Result<Varied<T, W>, Fail> {
    let design = args.load_design()?;
    if args.plant_frf.is_empty() {
        return Ok(Varied::One(one(design)?));
    }
    let frfs = plant_frfs(&args.plant_frf)?;
    let mut variations = Vec::with_capacity(frfs.len());
    for data in frfs {
        let name = data.name.clone();
        let d = design
            .with_plant(Block::of(FactorSpec::Frf(data)))
            .map_err(|e| Fail::flag("--plant-frf", e))?;
        let output = one(d).map_err(|e| match e {
            Fail::Input(m) => Fail::Input(format!("--plant-frf {name}: {m}")),
            other => other,
        })?;
        variations.push(Variation { name, output });
    }
    if variations.len() == 1 {
        return Ok(Varied::One(variations.remove(0).output));
    }
    let worst = worst(&variations);
    Ok(Varied::Many { variations, worst })
}
