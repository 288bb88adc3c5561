//! G(jω) between the frequencies of measured data, never outside them.
//!
//! The rule: in x = ln ω, log|G| and the phase unwrapped along
//! frequency are each interpolated by a cubic spline, and G = e^{ln|G| + j∠G}. Magnitude and
//! phase are smooth in log frequency across decades (a resonance is a bump of width ζ in ln ω,
//! wherever it sits), where real and imaginary parts oscillate and span orders of magnitude.
//!
//! **Which cubic.** A C² cubic spline with not-a-knot ends. On smooth data its error is
//! O(h⁴ max|y⁗|) with h the spacing in ln ω: halving the spacing divides it by ≈ 16 (a test
//! measures it). A local C¹ Hermite cubic (Akima, monotone/PCHIP) estimates the slopes from
//! neighbouring differences, which is only O(h²) or O(h³) accurate, so its error falls by 4 or 8
//! per halving; the spline's slopes come from the global C² condition, which makes them O(h⁴).
//! Natural ends (y'' = 0) would put an O(h²) error at both ends of the band, where data rarely
//! has zero curvature; not-a-knot ends (the first and last two intervals are one cubic) keep
//! O(h⁴) up to the ends. The price of a global spline: a noisy point moves its neighbours a
//! little (the influence decays by ≈ 3.7× per interval), and between points of very noisy data
//! the spline can overshoot where a monotone Hermite would not; measured data dense enough for
//! the analyses is smooth on the scale of its spacing.
//!
//! At a data frequency the value is the data value (to rounding: e^{ln|G|} and the phase's 2π
//! multiples cost a few ulps). The phase is unwrapped by taking, from each point to the next, the
//! step of least magnitude (|Δ∠G| ≤ π): data must be dense enough that the true phase moves by
//! less than 180° between neighbouring points, or a turn is lost (at a lightly damped pole pair
//! the phase falls by 180° over ≈ 2ζ in ln ω; a delay τ turns it by 360° every 1/τ Hz).

use num_complex::Complex64;

use super::FrfData;
use crate::error::{data_error, DataPlace, Error, Num, Result};
use crate::units::hz_to_rad_s;

/// FRF data prepared for interpolation ([`FrfInterp::new`]); frequencies in rad/s.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfInterp {
    name: String,
    /// The splines' knots, one per data row, strictly increasing in x (one cache line holds a
    /// knot and most of the next).
    knots: Vec<Knot>,
    /// `start[b]`: the interval holding the start of bucket b, equal widths in x; an interval
    /// is found from its bucket by a bisection over a few intervals at most, even for scattered
    /// points in a long data set.
    start: Vec<u32>,
    /// Buckets per unit of x.
    per_x: f64,
    w_min: f64,
    w_max: f64,
}

/// One knot of the two splines: x = ln ω, ln|G| and the unwrapped ∠G (rad) with their second
/// derivatives in x.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Knot {
    x: f64,
    mag: f64,
    mag2: f64,
    phase: f64,
    phase2: f64,
}

impl FrfInterp {
    /// The splines through validated data ([`FrfData::validate`]). A value |G| = 0 has no
    /// logarithm and is an error naming its row, as are two frequencies so close that their
    /// logarithms are the same number.
    pub fn new(data: &FrfData) -> Result<Self> {
        data.validate()?;
        let n = data.len();
        let mut x = Vec::with_capacity(n);
        let mut log_mag = Vec::with_capacity(n);
        let mut phase: Vec<f64> = Vec::with_capacity(n);
        let mut unit_prev = Complex64::new(1.0, 0.0);
        for k in 0..n {
            let at = DataPlace::Row { row: k + 1 };
            let f = data.freq_hz[k];
            let xk = hz_to_rad_s(f).ln();
            if let Some(&prev) = x.last() {
                if xk <= prev {
                    return Err(data_error(
                        &data.name,
                        at,
                        format!(
                            "the frequency {} Hz is too close to the previous row's {} Hz to \
                             interpolate between them (their logarithms are equal)",
                            Num(f),
                            Num(data.freq_hz[k - 1])
                        ),
                    ));
                }
            }
            x.push(xk);
            let g = data.value(k);
            let r = g.norm();
            if r == 0.0 {
                return Err(data_error(
                    &data.name,
                    at,
                    format!(
                        "|G| = 0 at {} Hz: the interpolation works on log|G|, which does not exist there",
                        Num(f)
                    ),
                ));
            }
            log_mag.push(r.ln());
            let unit = g / r;
            let arg = g.arg();
            let p = match phase.last() {
                None => arg,
                Some(&prev) => {
                    // The step of least magnitude from the previous point, then snapped to this
                    // point's own angle plus whole turns (no rounding drift along the data).
                    let guess = prev + (unit * unit_prev.conj()).arg();
                    arg + std::f64::consts::TAU * ((guess - arg) / std::f64::consts::TAU).round()
                }
            };
            phase.push(p);
            unit_prev = unit;
        }
        let mag2 = not_a_knot(&x, &log_mag);
        let phase2 = not_a_knot(&x, &phase);
        let knots: Vec<Knot> = (0..n)
            .map(|k| Knot {
                x: x[k],
                mag: log_mag[k],
                mag2: mag2[k],
                phase: phase[k],
                phase2: phase2[k],
            })
            .collect();
        let finite = |k: &Knot| {
            [k.mag, k.mag2, k.phase, k.phase2]
                .iter()
                .all(|v| v.is_finite())
        };
        if !knots.iter().all(finite) {
            return Err(Error::NotFinite {
                what: "the interpolating spline",
                context: format!(" of the FRF data '{}'", data.name),
            });
        }
        // As many buckets as intervals; n ≤ FRF_ROWS_MAX fits a u32.
        let buckets = n - 1;
        let per_x = buckets as f64 / (x[n - 1] - x[0]);
        let mut start = Vec::with_capacity(buckets + 1);
        let mut i = 0;
        for b in 0..=buckets {
            let xb = x[0] + b as f64 / per_x;
            while i + 2 < n && x[i + 1] <= xb {
                i += 1;
            }
            start.push(i as u32);
        }
        Ok(Self {
            name: data.name.clone(),
            w_min: hz_to_rad_s(data.freq_hz[0]),
            w_max: hz_to_rad_s(data.freq_hz[n - 1]),
            knots,
            start,
            per_x,
        })
    }

    /// The name of the data.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The lowest frequency of the data (rad/s).
    pub fn w_min(&self) -> f64 {
        self.w_min
    }

    /// The highest frequency of the data (rad/s).
    pub fn w_max(&self) -> f64 {
        self.w_max
    }

    /// G(jω) at ω rad/s; `None` outside [[`Self::w_min`], [`Self::w_max`]] (and for NaN): data
    /// is never extrapolated.
    pub fn eval(&self, w_rad_s: f64) -> Option<Complex64> {
        let mut hint = 0;
        self.eval_hinted(w_rad_s, &mut hint)
    }

    /// [`Self::eval`] at every ω of a list (rad/s). Increasing lists (sweeps) find each interval
    /// next to the previous one; any order is right.
    pub fn eval_many(&self, w_rad_s: &[f64]) -> Vec<Option<Complex64>> {
        let mut hint = 0;
        w_rad_s
            .iter()
            .map(|&w| self.eval_hinted(w, &mut hint))
            .collect()
    }

    /// The highest harmonic n ≥ 1 with nω ≤ [`Self::w_max`] (0 when ω itself is above the data,
    /// or not a finite positive number): an analysis at ω can use the data's harmonics up to
    /// there and must truncate from n + 1 on, and say so. (Below [`Self::w_min`] the low
    /// harmonics are missing too: [`Self::eval`] says `None` there.)
    pub fn harmonic_limit(&self, w: f64) -> usize {
        if !(w.is_finite() && w > 0.0) {
            return 0;
        }
        let mut n = (self.w_max / w).floor();
        if n * w > self.w_max {
            n -= 1.0;
        }
        if (n + 1.0) * w <= self.w_max {
            n += 1.0;
        }
        // `as` saturates: a tiny ω gives usize::MAX, not a wrapped count.
        n.max(0.0) as usize
    }

    fn eval_hinted(&self, w: f64, hint: &mut usize) -> Option<Complex64> {
        if !(w >= self.w_min && w <= self.w_max) {
            return None;
        }
        let (first, last) = (self.knots[0].x, self.knots[self.knots.len() - 1].x);
        // ω inside the band has ln ω inside [x₀, x_{n−1}] but for rounding.
        let x = w.ln().clamp(first, last);
        let i = self.locate(x, hint);
        let (k0, k1) = (&self.knots[i], &self.knots[i + 1]);
        let (t, h) = (x - k0.x, k1.x - k0.x);
        let log_mag = cubic(k0.mag, k1.mag, k0.mag2, k1.mag2, t, h);
        let phase = cubic(k0.phase, k1.phase, k0.phase2, k1.phase2, t, h);
        Some(Complex64::from_polar(log_mag.exp(), phase))
    }

    /// The interval i (x_i ≤ x < x_{i+1}, the last one closed) holding x: the hint or its
    /// successor (a sweep), else a bisection among the intervals of x's bucket.
    fn locate(&self, x: f64, hint: &mut usize) -> usize {
        let k = &self.knots;
        let last = k.len() - 2;
        let inside = |i: usize| i <= last && k[i].x <= x && (x < k[i + 1].x || i == last);
        let i = if inside(*hint) {
            *hint
        } else if inside(*hint + 1) {
            *hint + 1
        } else {
            let buckets = self.start.len() - 1;
            // `as` saturates; x ≥ x₀, so the bucket is ≥ 0.
            let b = (((x - k[0].x) * self.per_x) as usize).min(buckets - 1);
            let (lo, hi) = (self.start[b] as usize, self.start[b + 1] as usize);
            let j = k[lo + 1..=hi + 1].partition_point(|kn| kn.x <= x);
            let i = (lo + j).min(last);
            if inside(i) {
                i
            } else {
                // x rounded across a bucket's edge: search everything.
                k.partition_point(|kn| kn.x <= x)
                    .saturating_sub(1)
                    .min(last)
            }
        };
        *hint = i;
        i
    }
}

/// The cubic of an interval of width h at t from its start, from its end values y₀, y₁ and
/// second derivatives m₀, m₁ (t = 0 gives y₀ exactly).
fn cubic(y0: f64, y1: f64, m0: f64, m1: f64, t: f64, h: f64) -> f64 {
    let b = (y1 - y0) / h - h * (2.0 * m0 + m1) / 6.0;
    y0 + t * (b + t * (0.5 * m0 + t * (m1 - m0) / (6.0 * h)))
}

/// The second derivatives M_i at the knots of the C² cubic spline through (x_i, y_i) with
/// not-a-knot ends (y‴ continuous at x₁ and x_{n−2}), for n ≥ 4 strictly increasing x. The
/// not-a-knot rows are folded into the first and last equation, which leaves a diagonally
/// dominant tridiagonal system (Thomas algorithm, O(n), stable without pivoting).
fn not_a_knot(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    debug_assert!(n >= 4 && y.len() == n);
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    // Unknowns M_1 … M_{n−2}; row i: h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1}
    // = 6(d_i − d_{i−1}).
    let p = n - 2;
    let mut sub = vec![0.0; p];
    let mut diag = vec![0.0; p];
    let mut sup = vec![0.0; p];
    let mut rhs = vec![0.0; p];
    for r in 0..p {
        let i = r + 1;
        sub[r] = h[i - 1];
        diag[r] = 2.0 * (h[i - 1] + h[i]);
        sup[r] = h[i];
        rhs[r] = 6.0 * (d[i] - d[i - 1]);
    }
    // M_0 = ((h₀ + h₁) M₁ − h₀ M₂)/h₁ into row 1.
    let (h0, h1) = (h[0], h[1]);
    diag[0] = (h0 + h1) * (h0 + 2.0 * h1) / h1;
    sup[0] = (h1 - h0) * (h1 + h0) / h1;
    sub[0] = 0.0;
    // M_{n−1} = ((u + v) M_{n−2} − v M_{n−3})/u, u = h_{n−3}, v = h_{n−2}, into row n−2.
    let (u, v) = (h[n - 3], h[n - 2]);
    diag[p - 1] = (u + v) * (2.0 * u + v) / u;
    sub[p - 1] = (u - v) * (u + v) / u;
    sup[p - 1] = 0.0;
    for r in 1..p {
        let w = sub[r] / diag[r - 1];
        diag[r] -= w * sup[r - 1];
        rhs[r] -= w * rhs[r - 1];
    }
    let mut m = vec![0.0; n];
    m[p] = rhs[p - 1] / diag[p - 1];
    for r in (0..p - 1).rev() {
        m[r + 1] = (rhs[r] - sup[r] * m[r + 2]) / diag[r];
    }
    m[0] = ((h0 + h1) * m[1] - h0 * m[2]) / h1;
    m[n - 1] = ((u + v) * m[n - 2] - v * m[n - 3]) / u;
    m
}
