//! Reference signals as autonomous linear generators ξ̇ = F ξ, r = h ξ, so that the closed loop
//! with its reference stays one linear autonomous system between resets.

use nalgebra::{DMatrix, DVector, RowDVector};

use crate::error::{finite, frequency, Error, Result};

/// Largest |amplitude| of a reference (the loops are linear between resets, so the amplitude only
/// scales; beyond 1e12 the squares in the metrics would leave f64).
pub const MAX_AMPLITUDE: f64 = 1e12;

/// A finite amplitude within ±MAX_AMPLITUDE.
pub(crate) fn amplitude(name: &'static str, a: f64) -> Result<f64> {
    finite(name, a)?;
    if a.abs() > MAX_AMPLITUDE {
        return Err(Error::Parameter {
            name: name.into(),
            requirement: "must lie in [−1e12, 1e12]",
            value: a,
        });
    }
    Ok(a)
}

/// r(t) = Σ a_k sin(ω_k t + φ_k) + c (a step of height c from t = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// (amplitude, ω rad/s, phase rad)
    pub sines: Vec<(f64, f64, f64)>,
    pub constant: f64,
}

impl Reference {
    pub fn sine(amplitude: f64, w: f64) -> Result<Self> {
        self::amplitude("amplitude", amplitude)?;
        frequency("reference frequency", w)?;
        Ok(Self {
            sines: vec![(amplitude, w, 0.0)],
            constant: 0.0,
        })
    }

    pub fn step(amplitude: f64) -> Result<Self> {
        self::amplitude("step amplitude", amplitude)?;
        Ok(Self {
            sines: Vec::new(),
            constant: amplitude,
        })
    }

    /// A sum of sines (and an optional offset), validated.
    pub fn sum(sines: Vec<(f64, f64, f64)>, constant: f64) -> Result<Self> {
        for &(a, w, p) in &sines {
            amplitude("amplitude", a)?;
            frequency("reference frequency", w)?;
            finite("phase", p)?;
        }
        amplitude("offset", constant)?;
        if sines.is_empty() && constant == 0.0 {
            return Err(Error::Empty("reference (no sine and no step)".into()));
        }
        Ok(Self { sines, constant })
    }

    /// The common period when every sine is a harmonic of the slowest one (and there is no step).
    pub fn period(&self) -> Option<f64> {
        if self.constant != 0.0 || self.sines.is_empty() {
            return None;
        }
        let w0 = self.sines.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
        let harmonic = self
            .sines
            .iter()
            .all(|s| ((s.1 / w0) - (s.1 / w0).round()).abs() < 1e-9);
        harmonic.then(|| 2.0 * std::f64::consts::PI / w0)
    }

    /// (F, h, ξ(0)).
    pub fn generator(&self) -> (DMatrix<f64>, RowDVector<f64>, DVector<f64>) {
        let n = 2 * self.sines.len() + usize::from(self.constant != 0.0);
        let mut f = DMatrix::zeros(n, n);
        let mut h = RowDVector::zeros(n);
        let mut xi = DVector::zeros(n);
        for (k, &(a, w, p)) in self.sines.iter().enumerate() {
            let (i, j) = (2 * k, 2 * k + 1);
            // s = a sin(ωt + φ), c = a cos(ωt + φ)
            f[(i, j)] = w;
            f[(j, i)] = -w;
            h[i] = 1.0;
            xi[i] = a * p.sin();
            xi[j] = a * p.cos();
        }
        if self.constant != 0.0 {
            h[n - 1] = 1.0;
            xi[n - 1] = self.constant;
        }
        (f, h, xi)
    }
}
