//! One axis of a map: a parameter by name over a range, linear or logarithmic, at a resolution.
//! The grid is computed here only, so the job, the CLI, the figures and the app see the same
//! numbers for the same index.

use crate::error::{Error, Result};
use crate::units::log_point;

/// Most values along one axis (a 4096 × 4096 map is already 16 M designs).
pub const AXIS_MAX: usize = 4096;

/// A parameter (a name of [`super::param_names`]) over lo … hi in `n` values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub param: String,
    pub lo: f64,
    pub hi: f64,
    pub n: usize,
    /// Equal ratios between neighbours (lo > 0) instead of equal steps.
    pub log: bool,
}

impl Axis {
    /// A checked axis: lo and hi finite, 1 ≤ n ≤ [`AXIS_MAX`], lo < hi for n ≥ 2 (lo ≤ hi for
    /// n = 1), lo > 0 on a log axis. Whether the design has the parameter is the job's check.
    pub fn new(param: &str, lo: f64, hi: f64, n: usize, log: bool) -> Result<Self> {
        let bad = |why: String| Err(Error::Infeasible(format!("map axis '{param}': {why}")));
        if param.is_empty() {
            return Err(Error::Infeasible(
                "a map axis needs a parameter name".into(),
            ));
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return bad(format!("lo and hi must be finite, got {lo} .. {hi}"));
        }
        if n == 0 || n > AXIS_MAX {
            return bad(format!("N must be 1 … {AXIS_MAX}, got {n}"));
        }
        if (n >= 2 && lo >= hi) || hi < lo {
            return bad(format!(
                "lo must be below hi (or equal with N = 1), got {lo} .. {hi}"
            ));
        }
        if log && lo <= 0.0 {
            return bad(format!("a log axis needs lo > 0, got {lo}"));
        }
        Ok(Self {
            param: param.to_string(),
            lo,
            hi,
            n,
            log,
        })
    }

    /// `NAME:LO..HI:N` or `NAME:LO..HI:N:log` (the CLI's form), checked as [`Axis::new`].
    pub fn parse(text: &str) -> Result<Self> {
        let syntax = || {
            Error::Infeasible(format!(
                "'{text}' is not an axis: write NAME:LO..HI:N or NAME:LO..HI:N:log"
            ))
        };
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        let (name, range, n, log) = match parts.as_slice() {
            [name, range, n] => (*name, *range, *n, false),
            [name, range, n, "log"] => (*name, *range, *n, true),
            [name, range, n, "lin"] => (*name, *range, *n, false),
            _ => return Err(syntax()),
        };
        let (lo, hi) = range.split_once("..").ok_or_else(syntax)?;
        let num = |s: &str| s.trim().parse::<f64>().map_err(|_| syntax());
        let n = n.parse::<usize>().map_err(|_| syntax())?;
        Self::new(name, num(lo)?, num(hi)?, n, log)
    }

    /// The `i`-th value: lo at i = 0, hi at i = n − 1 exactly, lo for n = 1; between them
    /// lo + (hi − lo) i/(n − 1), or lo (hi/lo)^(i/(n − 1)) on a log axis ([`log_point`]).
    pub fn value(&self, i: usize) -> f64 {
        if self.log {
            return log_point(self.lo, self.hi, i, self.n);
        }
        if self.n < 2 {
            return self.lo;
        }
        if i + 1 == self.n {
            return self.hi;
        }
        self.lo + (self.hi - self.lo) * (i as f64 / (self.n - 1) as f64)
    }

    /// Every value, in order.
    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.value(i)).collect()
    }
}
