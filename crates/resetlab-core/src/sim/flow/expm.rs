//! The matrix exponentials of a [`Flow`](super::Flow): short Taylor series where the norm allows
//! (a rigorous remainder bound), nalgebra's Padé scaling and squaring otherwise, and a radix
//! level's 15 digits from shared powers.

use nalgebra::DMatrix;

/// Highest Taylor degree used before Padé takes over.
const TAYLOR_MAX_DEGREE: usize = 8;

/// ‖X‖₁.
fn norm1(x: &DMatrix<f64>) -> f64 {
    (0..x.ncols())
        .map(|j| x.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The lowest Taylor degree d ≤ [`TAYLOR_MAX_DEGREE`] whose remainder for e^X is below 2⁻⁶⁰ when
/// ‖X‖₁ ≤ `norm` (rigorously: ‖Σ_{k>d} X^k/k!‖ ≤ ‖X‖^{d+1}/(d+1)! / (1 − ‖X‖/(d+2))); `None` if
/// there is none.
fn taylor_degree(norm: f64) -> Option<usize> {
    if !(norm.is_finite() && norm < 1.0) {
        return None;
    }
    let mut term = norm; // ‖X‖^d/d!
    for d in 1..=TAYLOR_MAX_DEGREE {
        let next = term * norm / (d + 1) as f64;
        if next / (1.0 - norm / (d + 2) as f64) <= 2f64.powi(-60) {
            return Some(d);
        }
        term = next;
    }
    None
}

/// e^X by its Taylor series where [`taylor_degree`] allows it (Horner, d − 1 products instead of
/// Padé's powers, norm estimates and LU), else nalgebra's Padé scaling and squaring.
pub(super) fn expm_small(x: &DMatrix<f64>) -> DMatrix<f64> {
    let Some(d) = taylor_degree(norm1(x)) else {
        return x.exp();
    };
    // I + X(I + X/2(I + … (I + X/d))).
    let eye = DMatrix::<f64>::identity(x.nrows(), x.ncols());
    let mut acc = &eye + x / d as f64;
    for k in (1..d).rev() {
        acc = &eye + (x * &acc) / k as f64;
    }
    acc
}

/// The 15 digits e^{dX}, d = 1 … 15, of one radix level. When the series of e^{15X} is short
/// (every level below the first two or three) all of them come from the same powers
/// X, X², …, X^D: e^{dX} = I + Σ_k d^k X^k/k!, D − 1 products for the whole level. Otherwise the
/// binary digits are exponentials and the rest products of two of them (11 products).
pub(super) fn level_digits(x: &DMatrix<f64>) -> Vec<DMatrix<f64>> {
    let n = x.nrows();
    if let Some(deg) = taylor_degree(15.0 * norm1(x)) {
        let mut powers = vec![x.clone()];
        for _ in 1..deg {
            let next = x * &powers[powers.len() - 1];
            powers.push(next);
        }
        return (1..16usize)
            .map(|dgt| {
                // The smallest terms first.
                let coef: Vec<f64> = (1..=deg)
                    .scan(1.0, |c, k| {
                        *c *= dgt as f64 / k as f64;
                        Some(*c)
                    })
                    .collect();
                let mut e = DMatrix::<f64>::zeros(n, n);
                for (p, c) in powers.iter().zip(&coef).rev() {
                    e.zip_apply(p, |a, b| *a += c * b);
                }
                for i in 0..n {
                    e[(i, i)] += 1.0;
                }
                e
            })
            .collect();
    }
    let mut level: Vec<Option<DMatrix<f64>>> = vec![None; 16];
    for b in [1usize, 2, 4, 8] {
        level[b] = Some(expm_small(&(x * b as f64)));
    }
    for dgt in 1..16usize {
        if level[dgt].is_none() {
            let hi = 1usize << (usize::BITS - 1 - dgt.leading_zeros());
            if let (Some(a), Some(b)) = (&level[hi], &level[dgt - hi]) {
                level[dgt] = Some(a * b);
            }
        }
    }
    level.into_iter().skip(1).flatten().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stiff, non-normal 14×14 matrix of unit 1-norm: poles spread over four decades, strong
    /// coupling above the diagonal.
    fn stiff() -> DMatrix<f64> {
        let n = 14;
        let m = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -(10f64.powf(4.0 * i as f64 / (n - 1) as f64))
            } else if j == i + 1 {
                50.0 * (1.0 + i as f64)
            } else {
                ((i * 7 + j * 3) % 5) as f64 - 2.0
            }
        });
        &m / norm1(&m)
    }

    #[test]
    fn taylor_exponential_equals_pade_below_and_hands_over_above() {
        // The stiff matrix scaled to norms from 1e-14 to 3: wherever the series is used it must
        // equal the Padé exponential to rounding, and e^X e^{−X} = I checks both independently;
        // the series must serve the small norms and Padé the large ones.
        let base = stiff();
        let n = base.nrows();
        let mut used_series = 0;
        for k in 0..=30 {
            let s = 3.0 * 10f64.powf(-(k as f64) * 14.0 / 30.0);
            let x = &base * s;
            let fast = expm_small(&x);
            let pade = x.exp();
            let scale = norm1(&pade);
            assert!(
                norm1(&(&fast - &pade)) <= 1e-15 * scale,
                "‖X‖ = {s}: {:e}",
                norm1(&(&fast - &pade)) / scale
            );
            let inv = expm_small(&(-&x));
            let eye = DMatrix::<f64>::identity(n, n);
            assert!(norm1(&(&fast * &inv - &eye)) <= 1e-14, "‖X‖ = {s}");
            if taylor_degree(norm1(&x)).is_some() {
                used_series += 1;
            }
        }
        assert!(
            (20..31).contains(&used_series),
            "series used at {used_series} of 31 scales"
        );
    }

    #[test]
    fn every_radix_digit_equals_its_exponential() {
        // e^{dX}, d = 1 … 15, of a level from the shared powers (short series) or from binary
        // exponentials and products (long series), against a Padé exponential of dX itself.
        let base = stiff();
        let (mut series, mut products) = (0, 0);
        for k in 0..=12 {
            let x = &base * (0.3 * 16f64.powi(-k));
            match taylor_degree(15.0 * norm1(&x)) {
                Some(_) => series += 1,
                None => products += 1,
            }
            for (i, e) in level_digits(&x).iter().enumerate() {
                let pade = (&x * (i + 1) as f64).exp();
                let err = norm1(&(e - &pade)) / norm1(&pade);
                assert!(err <= 2e-15, "level {k}, digit {}: {err:e}", i + 1);
            }
        }
        assert!(series >= 10 && products >= 1, "{series} {products}");
    }
}
