//! A series chain of linear blocks (the paths of a loop: its blocks' factors, the Lur'e form's
//! paths): each block kept as a state space
//! and evaluated through its prepared [`Resolvent`] or by a closed-form formula of the same
//! transfer function.

use std::sync::Arc;

use num_complex::Complex64;

use super::resolvent::Resolvent;
use crate::error::Result;
use crate::lti::StateSpace;

/// How one block of a chain is evaluated.
#[derive(Clone)]
enum Evaluator {
    State(Resolvent),
    /// A closed-form evaluation of the same transfer function (faster, and more accurate than
    /// a realisation with a large feedthrough or repeated poles).
    Formula(Arc<dyn Fn(Complex64) -> Complex64 + Send + Sync>),
}

impl Evaluator {
    fn mul_many(&self, s: &[Complex64], out: &mut [Complex64]) {
        match self {
            Evaluator::State(r) => r.mul_many(s, out),
            Evaluator::Formula(f) => {
                for (o, &sk) in out.iter_mut().zip(s) {
                    *o *= f(sk);
                }
            }
        }
    }

    fn eval(&self, s: Complex64) -> Complex64 {
        match self {
            Evaluator::State(r) => r.eval(s),
            Evaluator::Formula(f) => f(s),
        }
    }
}

impl std::fmt::Debug for Evaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Evaluator::State(r) => r.fmt(f),
            Evaluator::Formula(_) => f.write_str("Formula(..)"),
        }
    }
}

/// A series chain of linear blocks, first block first; empty means the unit gain. Each block is a
/// state space (kept for time-domain use) evaluated either through its prepared Schur form or by
/// a closed-form formula of the same transfer function.
#[derive(Debug, Clone)]
pub struct Chain {
    blocks: Vec<StateSpace>,
    evaluators: Vec<Evaluator>,
    /// Blocks known only as data (a measured FRF): they have no realisation.
    data: Vec<String>,
    /// The band (rad/s) in which every block is defined (data end somewhere).
    w_min: f64,
    w_max: f64,
}

impl Chain {
    /// The chain of `blocks` (first block first), each evaluated through its realisation.
    pub fn new(blocks: Vec<StateSpace>) -> Result<Self> {
        let mut chain = Self::unit();
        for b in blocks {
            chain.push(b)?;
        }
        Ok(chain)
    }

    /// The unit gain.
    pub fn unit() -> Self {
        Self {
            blocks: Vec::new(),
            evaluators: Vec::new(),
            data: Vec::new(),
            w_min: 0.0,
            w_max: f64::INFINITY,
        }
    }

    /// Append a block evaluated through its realisation.
    pub fn push(&mut self, sys: StateSpace) -> Result<()> {
        self.evaluators
            .push(Evaluator::State(Resolvent::new(&sys)?));
        self.blocks.push(sys);
        Ok(())
    }

    /// Append a block whose transfer function `formula` gives in closed form; `sys` is its
    /// realisation (the two must agree: the caller's tests check that they do).
    pub fn push_formula(
        &mut self,
        sys: StateSpace,
        formula: impl Fn(Complex64) -> Complex64 + Send + Sync + 'static,
    ) {
        self.evaluators.push(Evaluator::Formula(Arc::new(formula)));
        self.blocks.push(sys);
    }

    /// Append a block known only by its frequency response in `band` (rad/s), e.g. a
    /// measured FRF named `what`; the chain then has no realisation.
    pub fn push_data(
        &mut self,
        what: String,
        band: (f64, f64),
        response: impl Fn(Complex64) -> Complex64 + Send + Sync + 'static,
    ) {
        self.evaluators.push(Evaluator::Formula(Arc::new(response)));
        self.data.push(what);
        self.w_min = self.w_min.max(band.0);
        self.w_max = self.w_max.min(band.1);
    }

    /// Append every block of `other` (the series connection self → other).
    pub fn append(&mut self, other: &Chain) {
        self.blocks.extend(other.blocks.iter().cloned());
        self.evaluators.extend(other.evaluators.iter().cloned());
        self.data.extend(other.data.iter().cloned());
        self.w_min = self.w_min.max(other.w_min);
        self.w_max = self.w_max.min(other.w_max);
    }

    /// The realised blocks, first first (data blocks have none).
    pub fn blocks(&self) -> &[StateSpace] {
        &self.blocks
    }

    /// The highest frequency (rad/s) where the chain is defined (∞ without data).
    pub fn w_max(&self) -> f64 {
        self.w_max
    }

    /// The lowest frequency (rad/s) where the chain is defined (0 without data).
    pub fn w_min(&self) -> f64 {
        self.w_min
    }

    /// True for the unit gain (no block at all).
    pub fn is_unit(&self) -> bool {
        self.evaluators.is_empty()
    }

    /// The whole chain as one state space; a data block has none.
    pub fn state_space(&self) -> Result<StateSpace> {
        if let Some(what) = self.data.first() {
            return Err(crate::error::Error::Infeasible(format!(
                "{what} is measured data with no model: fit one (resetlab fit) for the time simulation and the state-space checks"
            )));
        }
        Ok(StateSpace::chain(&self.blocks))
    }

    /// The product of the blocks' transfer functions at s.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.evaluators
            .iter()
            .fold(Complex64::new(1.0, 0.0), |acc, e| acc * e.eval(s))
    }

    /// out\[k\] = the chain at s\[k\].
    pub fn eval_many(&self, s: &[Complex64], out: &mut [Complex64]) {
        out.iter_mut().for_each(|o| *o = Complex64::new(1.0, 0.0));
        for e in &self.evaluators {
            e.mul_many(s, out);
        }
    }
}
