//! A real periodic signal given by its harmonics (the closed-loop error's steady state as the
//! HOSISFs predict it): its value, samples, RMS, and — by the exact searches of `periodic` — its
//! maximum of |v| and its zero crossings per period.

use std::f64::consts::PI;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::periodic::{eval3, max_abs, zero_crossings, PhaseGrid};
use crate::error::{Error, Param, Result};

/// A periodic signal by its harmonics (orders ascending, coefficients as in the HOSIDF convention).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeriodicSignal {
    /// Fundamental frequency ω (rad/s).
    pub w: f64,
    /// Harmonic orders n_k, ascending.
    pub orders: Vec<usize>,
    /// Complex amplitudes c_k: the k-th term is |c_k| sin(n_k ωt + ∠c_k).
    pub coefficients: Vec<Complex64>,
}

impl PeriodicSignal {
    /// A signal with the given orders (ascending, ≥ 1) and coefficients (finite).
    pub fn new(w: f64, orders: Vec<usize>, coefficients: Vec<Complex64>) -> Result<Self> {
        crate::error::frequency("ω", w)?;
        if orders.len() != coefficients.len() {
            return Err(Error::Dimension(format!(
                "{} harmonic orders but {} coefficients",
                orders.len(),
                coefficients.len()
            )));
        }
        if orders.is_empty() {
            return Err(Error::Empty(Param::HarmonicList));
        }
        if orders[0] == 0 || orders.windows(2).any(|p| p[1] <= p[0]) {
            return Err(Error::Infeasible(format!(
                "harmonic orders must be ≥ 1 and strictly ascending, got {orders:?}"
            )));
        }
        if coefficients
            .iter()
            .any(|c| !(c.re.is_finite() && c.im.is_finite()))
        {
            return Err(Error::Infeasible(
                "harmonic coefficients must be finite".into(),
            ));
        }
        Ok(Self {
            w,
            orders,
            coefficients,
        })
    }

    /// The period 2π/ω (s).
    pub fn period(&self) -> f64 {
        2.0 * PI / self.w
    }

    /// v(t).
    pub fn value(&self, t: f64) -> f64 {
        eval3(&self.orders, &self.coefficients, self.w * t).0
    }

    /// `points` samples over one period, t = k T/points: (t, v(t)).
    pub fn sample(&self, points: usize) -> Vec<(f64, f64)> {
        let period = self.period();
        (0..points)
            .map(|k| {
                let t = period * k as f64 / points as f64;
                (t, self.value(t))
            })
            .collect()
    }

    /// max over a period of |v(t)|, by root-finding on v′ (module docs).
    pub fn max_abs(&self) -> f64 {
        let mut grid = PhaseGrid::new(&self.orders);
        max_abs(&mut grid, &self.coefficients)
    }

    /// The number of sign changes of v over one period.
    pub fn zero_crossings(&self) -> usize {
        let mut grid = PhaseGrid::new(&self.orders);
        zero_crossings(&mut grid, &self.coefficients)
    }

    /// RMS over a period: √(Σ|c_k|²/2) (Parseval).
    pub fn rms(&self) -> f64 {
        (self.coefficients.iter().map(|c| c.norm_sqr()).sum::<f64>() / 2.0).sqrt()
    }
}
