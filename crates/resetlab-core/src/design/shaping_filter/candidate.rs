//! One point of the C_s search, in the variable y = x/ν_pk = ω/ω_pk: the even coefficients of
//! P(x) = A(x)B(−x) (scaled, u_j = c_{2j} ν_pk^{2j}, u_0 = 1) give the top one by the phase-peak
//! condition, P's roots give A (those in the left half-plane) and B (the mirror images of those
//! in the right half-plane), hence k_∞, the damping and the phase. Also the polynomial helpers
//! the residuals use (roots by the companion matrix, the continuous phase from the roots).

use nalgebra::DMatrix;
use num_complex::Complex64;

/// Smallest damping ζ = −Re r/|r| of any root of A or B: the toolbox's `ZetaMin` (its sections
/// have ζ ≥ 0.02), which keeps C_s away from the imaginary axis, where its phase jumps.
pub const CS_MIN_DAMPING: f64 = 0.02;
/// Every root lies within four decades of ω_pk (|r|/ν_pk ∈ [10⁻⁴, 10⁴]): the toolbox bounds its
/// sections' log-parameters for the same reason, a C_s with a pole or zero at 0 or ∞ is a lower
/// order in disguise.
pub const CS_ROOT_SPAN: f64 = 1e4;
/// The band where the phase at ω_pk must be the highest: ω_pk · 10^{±0.6} (the toolbox's
/// `GridDec`), checked at 241 log-spaced frequencies.
pub const CS_BAND_DECADES: f64 = 0.6;
/// Frequencies of the band check (the toolbox takes 9).
pub const BAND_POINTS: usize = 241;

/// P's roots split p / p: its coefficients, the roots ρ (of P(νy)) left and right of the
/// imaginary axis, and ln k_∞ = Σ_right ln|ρ| − Σ_left ln|ρ|.
pub struct Split {
    pub left: Vec<Complex64>,
    pub right: Vec<Complex64>,
    pub ln_k: f64,
}

impl Split {
    /// Smallest |Re ρ|/|ρ| over P's roots: the damping of A's and B's roots alike.
    pub fn damping(&self) -> f64 {
        self.left
            .iter()
            .chain(&self.right)
            .map(|r| r.re.abs() / r.norm())
            .fold(f64::INFINITY, f64::min)
    }

    /// Every root within [`CS_ROOT_SPAN`] of ω_pk.
    pub fn in_span(&self) -> bool {
        self.left
            .iter()
            .chain(&self.right)
            .all(|r| (1.0 / CS_ROOT_SPAN..=CS_ROOT_SPAN).contains(&r.norm()))
    }

    /// A's roots (x = s/ω_r) and B's, from P's: r = ν ρ for A, −ν ρ for B.
    pub fn zeros_poles(&self, nu: f64) -> (Vec<Complex64>, Vec<Complex64>) {
        (
            self.left.iter().map(|r| r * nu).collect(),
            self.right.iter().map(|r| -r * nu).collect(),
        )
    }
}

/// P(νy)'s ascending coefficients for the free even coefficients `u` (u_1 … u_{p−1}; u_0 = 1):
/// the odd ones are −ν u_j (the conditions Eq_m), the top one (−1)^p H with
/// H = R²/((2p − 1)R − νR′) (the phase-peak condition at y = 1), R = Σ(−1)^j u_j,
/// νR′ = Σ(−1)^j 2j u_j. `None` where H is not positive and finite (no peak there with
/// a_p b_p > 0, which stability needs).
pub fn p_coefficients(p: usize, nu: f64, u: &[f64]) -> Option<Vec<f64>> {
    let mut even = Vec::with_capacity(p);
    even.push(1.0);
    even.extend_from_slice(u);
    let sign = |j: usize| if j.is_multiple_of(2) { 1.0 } else { -1.0 };
    let r: f64 = even.iter().enumerate().map(|(j, v)| sign(j) * v).sum();
    let nr1: f64 = even
        .iter()
        .enumerate()
        .map(|(j, v)| sign(j) * 2.0 * j as f64 * v)
        .sum();
    let h = r * r / ((2 * p - 1) as f64 * r - nr1);
    if !(h.is_finite() && h > 0.0) {
        return None;
    }
    let mut c = vec![0.0; 2 * p + 1];
    for (j, v) in even.iter().enumerate() {
        c[2 * j] = *v;
        c[2 * j + 1] = -nu * v;
    }
    c[2 * p] = sign(p) * h;
    Some(c)
}

/// The split of P's roots, `None` unless exactly p lie on each side (none on the axis).
pub fn split(p: usize, nu: f64, u: &[f64]) -> Option<Split> {
    let c = p_coefficients(p, nu, u)?;
    let roots = poly_roots(&c)?;
    let mut left = Vec::with_capacity(p);
    let mut right = Vec::with_capacity(p);
    for r in roots {
        if !(r.re.is_finite() && r.im.is_finite()) || r.re.abs() <= 1e-12 * r.norm() {
            return None;
        }
        if r.re < 0.0 {
            left.push(r);
        } else {
            right.push(r);
        }
    }
    if left.len() != p {
        return None;
    }
    let ln = |v: &[Complex64]| v.iter().map(|r| r.norm().ln()).sum::<f64>();
    let ln_k = ln(&right) - ln(&left);
    ln_k.is_finite().then_some(Split { left, right, ln_k })
}

/// Roots of a polynomial given by ascending real coefficients (the top one nonzero): the
/// eigenvalues of its companion matrix (balanced Schur, [`crate::lti::eigenvalues`]), each
/// polished by two Newton steps that are kept only where they lower |poly|.
pub fn poly_roots(asc: &[f64]) -> Option<Vec<Complex64>> {
    let n = asc.len().checked_sub(1)?;
    let lead = *asc.last()?;
    if n == 0 || lead == 0.0 || asc.iter().any(|v| !v.is_finite()) {
        return (n == 0).then(Vec::new);
    }
    let mut m = DMatrix::<f64>::zeros(n, n);
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    for i in 0..n {
        m[(i, n - 1)] = -asc[i] / lead;
    }
    let mut roots = crate::lti::eigenvalues(&m).ok()?;
    for r in &mut roots {
        for _ in 0..2 {
            let (v, d) = horner_d(asc, *r);
            let next = *r - v / d;
            if next.re.is_finite() && next.im.is_finite() && horner_d(asc, next).0.norm() < v.norm()
            {
                *r = next;
            }
        }
    }
    Some(roots)
}

/// A polynomial (ascending coefficients) and its derivative at z.
pub fn horner_d(asc: &[f64], z: Complex64) -> (Complex64, Complex64) {
    let mut v = Complex64::new(0.0, 0.0);
    let mut d = Complex64::new(0.0, 0.0);
    for c in asc.iter().rev() {
        d = d * z + v;
        v = v * z + c;
    }
    (v, d)
}

/// Π (1 − x/r) over `roots` as ascending real coefficients (constant term 1): the real parts of
/// the complex product, the roots coming in conjugate pairs.
pub fn from_roots(roots: &[Complex64]) -> Vec<f64> {
    let mut c = vec![Complex64::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![Complex64::new(0.0, 0.0); c.len() + 1];
        for (i, v) in c.iter().enumerate() {
            next[i] += v;
            next[i + 1] -= v / r;
        }
        c = next;
    }
    c.iter().map(|v| v.re).collect()
}

/// The continuous phase of Π(1 − jν/z)/Π(1 − jν/q) (zeros z, poles q, none on the imaginary axis):
/// every factor stays in one half-plane as ν runs over (0, ∞), so the sum of their principal
/// arguments is the phase unwrapped from 0 at ν = 0.
pub fn phase(zeros: &[Complex64], poles: &[Complex64], nu: f64) -> f64 {
    let arg = |r: &Complex64| (Complex64::new(1.0, 0.0) - Complex64::new(0.0, nu) / r).arg();
    zeros.iter().map(arg).sum::<f64>() - poles.iter().map(arg).sum::<f64>()
}

/// dφ/d ln ν and d²φ/d(ln ν)² of [`phase`] at ν, exactly: a factor 1 − jν/z has the argument
/// arg(jν − z) − arg(−z), whose ν-derivatives are g′ = Im(j/(jν − z)) and g″ = Im(1/(jν − z)²);
/// in ln ν they are ν g′ and ν g′ + ν² g″.
pub fn slope_curvature(zeros: &[Complex64], poles: &[Complex64], nu: f64) -> (f64, f64) {
    let jn = Complex64::new(0.0, nu);
    let terms = |rs: &[Complex64]| {
        rs.iter().fold((0.0, 0.0), |(s, c), r| {
            let q = -r + jn;
            let g1 = (Complex64::new(0.0, 1.0) / q).im;
            let g2 = (Complex64::new(1.0, 0.0) / (q * q)).im;
            (s + nu * g1, c + nu * g1 + nu * nu * g2)
        })
    };
    let (sz, cz) = terms(zeros);
    let (sp, cp) = terms(poles);
    (sz - sp, cz - cp)
}

/// The largest φ(ν) − φ(ν_pk) over the band ν_pk·10^{±0.6} (ν_pk itself left out), and the
/// continuous phase at ν_pk.
pub fn band_excess(zeros: &[Complex64], poles: &[Complex64], nu_pk: f64) -> (f64, f64) {
    let at = phase(zeros, poles, nu_pk);
    let half = (BAND_POINTS - 1) / 2;
    let excess = (0..BAND_POINTS)
        .filter(|&i| i != half)
        .map(|i| {
            let t = CS_BAND_DECADES * (i as f64 - half as f64) / half as f64;
            phase(zeros, poles, nu_pk * 10f64.powf(t)) - at
        })
        .fold(f64::NEG_INFINITY, f64::max);
    (excess, at)
}
