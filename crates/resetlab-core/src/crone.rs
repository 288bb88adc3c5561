//! Oustaloup's CRONE approximation of a fractional operator (paper eq:04:crone and docs/conventions.md):
//!
//! s^λ ≈ C ∏_{m=1..N} (1 + s/ω_z,m)/(1 + s/ω_p,m),
//! ω_z,m = ω_l (ω_h/ω_l)^((2m−1−λ)/(2N)), ω_p,m = ω_l (ω_h/ω_l)^((2m−1+λ)/(2N)).
//!
//! With C = 1 (unit DC gain) it approximates ((s/ω_l+1)/(s/ω_h+1))^λ, i.e. (s/ω_l+1)^λ for a large
//! enough ω_h. It is realised as a cascade of first-order sections: expanding the products into
//! polynomials would overflow their conditioning, since the corners span several decades.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{frequency, lambda as check_lambda, Error, Result, CRONE_SPAN_MAX};
use crate::lti::StateSpace;

/// Default ratio ω_h/ω_l (docs/conventions.md).
pub const DEFAULT_SPAN: f64 = 1e4;

/// A validated CRONE approximation of (s/ω_l + 1)^λ; all frequencies in rad/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Crone {
    pub lambda: f64,
    pub w_l: f64,
    pub w_h: f64,
    pub n: usize,
}

impl Crone {
    /// λ ∈ (−1, 0], ω_l > 0, ω_h > ω_l (default 10⁴ ω_l), N ≥ 1 (default ⌈log₁₀(ω_h/ω_l)⌉ + 1,
    /// one pair more than the number of decades, as the paper advises).
    pub fn new(lambda: f64, w_l: f64, w_h: Option<f64>, n: Option<usize>) -> Result<Self> {
        check_lambda(lambda)?;
        frequency("ω_l", w_l)?;
        let w_h = match w_h {
            Some(w) => frequency("ω_h", w)?,
            None => DEFAULT_SPAN * w_l,
        };
        if w_h <= w_l {
            return Err(Error::Parameter {
                name: "ω_h".into(),
                requirement: "must be above ω_l",
                value: w_h,
            });
        }
        // A wider band needs more pairs than the cascade can condition, and ratios near the f64
        // range would round the corners onto each other.
        if w_h / w_l > CRONE_SPAN_MAX {
            return Err(Error::Parameter {
                name: "ω_h/ω_l (CRONE band)".into(),
                requirement: "must be at most 1e12 (12 decades)",
                value: w_h / w_l,
            });
        }
        let n = match n {
            Some(0) => {
                return Err(Error::Parameter {
                    name: "CRONE N".into(),
                    requirement: "must be at least 1",
                    value: 0.0,
                })
            }
            Some(n) if n > 64 => {
                return Err(Error::Parameter {
                    name: "CRONE N".into(),
                    requirement: "must be at most 64",
                    value: n as f64,
                })
            }
            Some(n) => n,
            None => Self::default_order(w_l, w_h),
        };
        Ok(Self {
            lambda,
            w_l,
            w_h,
            n,
        })
    }

    /// N = ⌈log₁₀(ω_h/ω_l)⌉ + 1.
    pub fn default_order(w_l: f64, w_h: f64) -> usize {
        // The small tolerance keeps an exact number of decades (10⁴ → 4) from rounding up; the
        // clamp keeps an infinite ratio (not yet refused: the band check follows) from
        // overflowing the + 1.
        ((w_h / w_l).log10() - 1e-9).ceil().clamp(0.0, 1e6) as usize + 1
    }

    fn corner(&self, exponent_num: f64) -> f64 {
        self.w_l * (self.w_h / self.w_l).powf(exponent_num / (2.0 * self.n as f64))
    }

    /// Zero frequencies ω_z,m (rad/s), m = 1..N.
    pub fn zeros(&self) -> Vec<f64> {
        (1..=self.n)
            .map(|m| self.corner(2.0 * m as f64 - 1.0 - self.lambda))
            .collect()
    }

    /// Pole frequencies ω_p,m (rad/s), m = 1..N.
    pub fn poles(&self) -> Vec<f64> {
        (1..=self.n)
            .map(|m| self.corner(2.0 * m as f64 - 1.0 + self.lambda))
            .collect()
    }

    /// The gain C; 1, so that the approximation has unit DC gain like (s/ω_l+1)^λ.
    pub fn gain(&self) -> f64 {
        1.0
    }

    /// The cascade of first-order sections realising the approximation.
    pub fn state_space(&self) -> StateSpace {
        let secs: Vec<StateSpace> = self
            .zeros()
            .into_iter()
            .zip(self.poles())
            .map(|(z, p)| StateSpace::lead_lag_unchecked(z, p))
            .collect();
        StateSpace::chain(&secs)
    }

    /// The reciprocal 1/approximation: zeros and poles swapped (exact, no new fit).
    pub fn reciprocal_state_space(&self) -> StateSpace {
        let secs: Vec<StateSpace> = self
            .zeros()
            .into_iter()
            .zip(self.poles())
            .map(|(z, p)| StateSpace::lead_lag_unchecked(p, z))
            .collect();
        StateSpace::chain(&secs)
    }

    /// The approximation at s, evaluated as the product formula.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        // The corners are geometric: z_m = ω_l r^(2m−1−λ), p_m = ω_l r^(2m−1+λ) with
        // r = (ω_h/ω_l)^(1/2N), so products instead of 2N powers and two vectors per call (sweeps
        // call this for every harmonic at every frequency). With L = ln r: r² = e^{2L},
        // z₁ = ω_l e^{(1−λ)L}, p₁ = ω_l e^{(1+λ)L}: one logarithm and three exponentials (a power
        // is both, and costs more in the browser).
        let one = Complex64::new(1.0, 0.0);
        let l = (self.w_h / self.w_l).ln() / (2.0 * self.n as f64);
        let r2 = (2.0 * l).exp();
        let (mut z, mut p) = (
            self.w_l * ((1.0 - self.lambda) * l).exp(),
            self.w_l * ((1.0 + self.lambda) * l).exp(),
        );
        let mut acc = one;
        for _ in 0..self.n {
            acc *= (one + s / z) / (one + s / p);
            z *= r2;
            p *= r2;
        }
        acc * self.gain()
    }

    /// The exact fractional operator (jω/ω_l + 1)^λ the approximation stands for.
    pub fn exact(&self, w: f64) -> Complex64 {
        fractional(self.lambda, self.w_l, w)
    }
}

/// (jω/ω_l + 1)^λ on the principal branch.
pub fn fractional(lambda: f64, w_l: f64, w: f64) -> Complex64 {
    Complex64::new(1.0, w / w_l).powf(lambda)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
            .collect()
    }

    #[test]
    fn extreme_bands_are_refused_not_emptied() {
        // 1e-300 … 1e300 Hz used to give an empty cascade without a word.
        let hz = 2.0 * PI;
        let e = Crone::new(-0.5, hz * 1e-300, Some(hz * 1e300), None).unwrap_err();
        assert!(e.to_string().contains("between 1e-6 Hz and 1e9 Hz"), "{e}");
        let e = Crone::new(-0.5, hz * 1e-6, Some(hz * 1e9), None).unwrap_err();
        assert!(e.to_string().contains("12 decades"), "{e}");
        // The widest band accepted has the default N of the paper's rule and no repeated corner.
        let c = Crone::new(-0.5, hz * 1e-3, Some(hz * 1e9), None).unwrap();
        assert_eq!(c.n, 13);
        let (z, p) = (c.zeros(), c.poles());
        assert!(z.iter().chain(&p).all(|w| w.is_finite() && *w > 0.0));
    }

    #[test]
    fn defaults_follow_math_md() {
        let c = Crone::new(-0.4, 2.0 * PI, None, None).unwrap();
        assert!((c.w_h / c.w_l - 1e4).abs() < 1e-9);
        assert_eq!(c.n, 5);
        let c = Crone::new(-0.4, 1.0, Some(2000.0), None).unwrap();
        assert_eq!(c.n, 5); // 3.3 decades → 4 + 1
    }

    #[test]
    fn corners_are_the_oustaloup_formula() {
        let c = Crone::new(-0.3, 10.0, Some(1e5), Some(4)).unwrap();
        let (z, p) = (c.zeros(), c.poles());
        for m in 1..=4 {
            let mz = 10.0 * (1e4f64).powf((2.0 * m as f64 - 1.0 + 0.3) / 8.0);
            let mp = 10.0 * (1e4f64).powf((2.0 * m as f64 - 1.0 - 0.3) / 8.0);
            assert!((z[m - 1] / mz - 1.0).abs() < 1e-14);
            assert!((p[m - 1] / mp - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn cascade_equals_product_formula() {
        let c = Crone::new(-0.4, 2.0 * PI * 2.5, None, None).unwrap();
        let ss = c.state_space();
        for w in log_grid(1e-2, 1e7, 60) {
            let s = Complex64::new(0.0, w);
            let a = ss.eval(s);
            let b = c.eval(s);
            assert!((a - b).norm() <= 1e-12 * b.norm(), "w={w}: {a} vs {b}");
        }
    }

    #[test]
    fn inside_band_matches_fractional_within_ripple() {
        for &lambda in &[-0.1, -0.4, -0.8] {
            let c = Crone::new(lambda, 1.0, None, None).unwrap();
            // Stay a decade inside the band, where ((s/ω_l+1)/(s/ω_h+1))^λ ≈ (s/ω_l+1)^λ too.
            for w in log_grid(10.0, 1e3, 40) {
                let approx = c.eval(Complex64::new(0.0, w));
                let band =
                    (Complex64::new(1.0, w / c.w_l) / Complex64::new(1.0, w / c.w_h)).powf(lambda);
                let gain_err = (approx.norm() / band.norm() - 1.0).abs();
                let phase_err = (approx.arg() - band.arg()).abs().to_degrees();
                assert!(gain_err < 0.03, "λ={lambda} w={w} gain err {gain_err}");
                assert!(phase_err < 1.2, "λ={lambda} w={w} phase err {phase_err}°");
                let exact = c.exact(w);
                assert!((approx.norm() / exact.norm() - 1.0).abs() < 0.03);
            }
        }
    }

    #[test]
    fn reciprocal_times_original_is_one() {
        let c = Crone::new(-0.7, 3.0, Some(3e5), Some(6)).unwrap();
        let (f, r) = (c.state_space(), c.reciprocal_state_space());
        for w in log_grid(1e-3, 1e8, 50) {
            let s = Complex64::new(0.0, w);
            let p = f.eval(s) * r.eval(s);
            assert!((p - 1.0).norm() < 1e-11, "w={w}: {p}");
        }
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(Crone::new(0.1, 1.0, None, None).is_err());
        assert!(Crone::new(-1.0, 1.0, None, None).is_err());
        assert!(Crone::new(f64::NAN, 1.0, None, None).is_err());
        assert!(Crone::new(-0.5, -1.0, None, None).is_err());
        assert!(Crone::new(-0.5, 1.0, Some(0.5), None).is_err());
        assert!(Crone::new(-0.5, 1.0, None, Some(0)).is_err());
    }
}
