//! `resetlab hosidf`: the HOSIDF of the element, the CgLp or the open loop over a frequency list.
//! For the element alone only the element is realised (no controller, no α or k_p rule). A script
//! pays for the whole process, so the output is written straight from the response, and a very
//! long list is swept on two threads (every frequency is independent: the result is the same, bit
//! for bit).

use clap::{Args, ValueEnum};
use serde::ser::{SerializeSeq, SerializeStruct, Serializer};
use serde::Serialize;

use resetlab_core::Complex64;

use resetlab_core::design::HosidfOf;
use resetlab_core::hosidf::{hosidf, HosidfResponse};
use resetlab_core::units::checked_hz_list;
use resetlab_core::{Error, Param};

use super::Doc;
use crate::args::{parse_list, parse_orders, DesignArgs, List, Orders};
use crate::fail::Fail;
use crate::variations::{run_varied, Varied};
use resetlab_core::design::Design;

#[derive(Args, Debug, Clone)]
pub struct HosidfArgs {
    #[command(flatten)]
    pub design: DesignArgs,
    /// Frequencies (Hz), a LIST.
    #[arg(long = "freq-hz", value_name = "LIST", value_parser = parse_list, allow_hyphen_values = true)]
    pub freq_hz: List,
    /// Harmonic orders, a LIST (even orders are zero).
    #[arg(long, value_name = "LIST", value_parser = parse_orders, default_value = "1,3,5")]
    pub harmonics: Orders,
    /// Which part of the loop.
    #[arg(long, value_enum, default_value_t = Of::Element)]
    pub of: Of,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Of {
    /// The reset element alone.
    Element,
    /// The CgLp: element, lead D(s) and its low-pass.
    Cglp,
    /// The whole open loop L.
    OpenLoop,
}

/// One harmonic over the frequency list, written as `{"n", "re": [...], "im": [...]}` straight
/// from the complex values.
pub struct HarmonicOut {
    pub n: usize,
    pub values: Vec<Complex64>,
}

impl Serialize for HarmonicOut {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("HarmonicOut", 3)?;
        st.serialize_field("n", &self.n)?;
        st.serialize_field("re", &Parts(&self.values, |z| z.re))?;
        st.serialize_field("im", &Parts(&self.values, |z| z.im))?;
        st.end()
    }
}

/// One part (real or imaginary) of a list of complex numbers, as a JSON array.
struct Parts<'a>(&'a [Complex64], fn(&Complex64) -> f64);

impl Serialize for Parts<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for z in self.0 {
            seq.serialize_element(&(self.1)(z))?;
        }
        seq.end()
    }
}

#[derive(Serialize)]
pub struct HosidfOutput {
    pub freq_hz: Vec<f64>,
    pub harmonics: Vec<HarmonicOut>,
}

/// Lists at least this long are split over two threads. Below it the saving (half of a sweep of a
/// few milliseconds) is smaller than what a thread can cost on a busy machine, where it may wait a
/// scheduler slice before it runs: measured on 2 busy cores, a split 1000-point sweep was slower
/// than one pass.
const SPLIT_MIN: usize = 4096;

/// `sweep` over `w`, on two threads for a long list; the halves are joined in order, and an error
/// is the one the lower half meets first, as in one pass.
fn split_sweep<F>(w: &[f64], sweep: F) -> Result<HosidfResponse, Error>
where
    F: Fn(&[f64]) -> Result<HosidfResponse, Error> + Sync,
{
    if w.len() < SPLIT_MIN {
        return sweep(w);
    }
    let (lo, hi) = w.split_at(w.len() / 2);
    // The command line is native only (the browser runs the app, never this binary).
    #[allow(clippy::disallowed_methods)]
    let (first, second) = std::thread::scope(|s| {
        let upper = s.spawn(|| sweep(hi));
        let lower = sweep(lo);
        (lower, upper.join())
    });
    let mut first = first?;
    let second = second.map_err(|_| Error::Infeasible("the HOSIDF sweep panicked".into()))??;
    first.freq.extend_from_slice(&second.freq);
    for (h, h2) in first.harmonics.iter_mut().zip(second.harmonics) {
        h.values.extend_from_slice(&h2.values);
    }
    Ok(first)
}

/// Errors of the sweep that come from the harmonic list are the `--harmonics` flag's.
fn attribute(e: Error) -> Fail {
    match &e {
        Error::Parameter { name, .. } if name.is_harmonic() => Fail::flag("--harmonics", e),
        Error::Empty(Param::HarmonicList) => Fail::flag("--harmonics", e),
        _ => e.into(),
    }
}

pub fn run(a: HosidfArgs) -> Result<Varied<HosidfOutput, ()>, Fail> {
    run_varied(&a.design, |d| run_one(&a, d), |_| None)
}

fn run_one(a: &HosidfArgs, design: Design) -> Result<HosidfOutput, Fail> {
    let w = checked_hz_list("frequency", &a.freq_hz).map_err(|e| Fail::flag("--freq-hz", e))?;
    let ns = &a.harmonics;
    let response = match a.of {
        // A general loop's element is shaped by its trigger filter C_s: the built loop says how.
        // A linear loop answers with R = 1 (no higher harmonics).
        Of::Element if design.loop_.is_some() || design.element.is_none() => {
            let built = design.build()?;
            split_sweep(&w, |w| built.hosidf(HosidfOf::Element, w, ns))
        }
        Of::Element => {
            let el = design.build_element_only()?;
            split_sweep(&w, |w| hosidf(&el, w, ns))
        }
        Of::Cglp | Of::OpenLoop => {
            let of = match a.of {
                Of::Cglp => HosidfOf::Cglp,
                _ => HosidfOf::OpenLoop,
            };
            let built = design.build()?;
            split_sweep(&w, |w| built.hosidf(of, w, ns))
        }
    }
    .map_err(attribute)?;
    Ok(HosidfOutput {
        freq_hz: a.freq_hz.clone(),
        harmonics: response
            .harmonics
            .into_iter()
            .map(|h| HarmonicOut {
                n: h.n,
                values: h.values,
            })
            .collect(),
    })
}

pub const DOC: Doc = Doc {
    example: "hosidf --preset fig-fosre --freq-hz 0.1,1,10,100 --harmonics 1,3 --of cglp",
    keys: &[
        ("freq_hz", "the frequencies asked for (Hz)"),
        ("harmonics", "one entry per harmonic order"),
        ("harmonics[].n", "the order n"),
        (
            "harmonics[].re",
            "Re G_n at each frequency: e = sin(ωt) gives the output Σ |G_n| sin(nωt + ∠G_n)",
        ),
        ("harmonics[].im", "Im G_n at each frequency"),
        (
            "variations.*",
            "with several `--plant-frf` variations: `[{\"name\": …, …the keys above…}]`, one per variation",
        ),
    ],
};
