//! The exact flow between events, as dense kernels without allocation.
//!
//! Everything the engine does per step is one matrix–vector product with a precomputed stack of
//! rows (the step exponential e^{MΔ}, e and ė at the step end, and the rows of the steady-state
//! integrals), so the hot loop is one blocked gemv. Arbitrary offsets 0 ≤ τ ≤ Δ are reached by the
//! radix-16 expansion of τ/Δ with the precomputed e^{M dΔ/16^k} (d = 1…15, k = 1…12): at most
//! twelve products, where the binary expansion needed up to 45. e on a step is also available as
//! a Chebyshev series (interpolation at Chebyshev–Lobatto points, rows q e^{Mτⱼ} precomputed), which
//! the crossing locator and the integrals of partial steps use; both check it against exact values.

use nalgebra::DMatrix;

/// Radix-16 levels: offsets are resolved to Δ·16⁻¹² = Δ·2⁻⁴⁸.
pub(crate) const RADIX_LEVELS: usize = 12;
/// Deepest dyadic level available (e^{MΔ/2^k} for k ≤ 48).
pub(crate) const DYADIC_MAX: usize = 4 * RADIX_LEVELS;
/// Chebyshev–Lobatto points per step: e on a step with |λ|Δ ≤ 3 is interpolated to ~10⁻¹⁸ of
/// its modal amplitudes (Chebyshev error 2(|λ|Δ/4)^K/K!).
pub(crate) const CHEB: usize = 18;
/// Rows are padded to a multiple of this (the gemv works on blocks of eight rows).
const BLOCK: usize = 8;

/// Rows padded to a whole number of blocks.
pub(crate) fn padded(rows: usize) -> usize {
    rows.div_ceil(BLOCK) * BLOCK
}

/// A stack of row vectors of length `cols`, stored column-major with `ld` (padded) rows, so that
/// `out = S x` is a sequence of independent per-row sums in a fixed order: the result does not
/// depend on the SIMD width the kernel runs with.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Stack {
    pub rows: usize,
    pub ld: usize,
    pub cols: usize,
    data: Vec<f64>,
}

impl Stack {
    pub fn from_rows<'a>(cols: usize, rows: impl IntoIterator<Item = &'a [f64]>) -> Self {
        let rows: Vec<&[f64]> = rows.into_iter().collect();
        let ld = padded(rows.len().max(1));
        let mut data = vec![0.0; ld * cols];
        for (i, r) in rows.iter().enumerate() {
            debug_assert_eq!(r.len(), cols);
            for (j, &v) in r.iter().enumerate() {
                data[j * ld + i] = v;
            }
        }
        Self {
            rows: rows.len(),
            ld,
            cols,
            data,
        }
    }

    pub fn from_matrix(m: &DMatrix<f64>) -> Self {
        let (rows, cols) = m.shape();
        let ld = padded(rows.max(1));
        let mut data = vec![0.0; ld * cols];
        for j in 0..cols {
            for i in 0..rows {
                data[j * ld + i] = m[(i, j)];
            }
        }
        Self {
            rows,
            ld,
            cols,
            data,
        }
    }

    /// Row i (a copy; for setup).
    pub fn row(&self, i: usize) -> Vec<f64> {
        (0..self.cols).map(|j| self.data[j * self.ld + i]).collect()
    }

    /// out[..ld] = S x (the padding rows give 0).
    #[inline]
    pub fn apply(&self, x: &[f64], out: &mut [f64]) {
        gemv(&self.data, self.ld, &x[..self.cols], &mut out[..self.ld]);
    }

    /// r S for a row r of length `rows` (setup only: r S = Sᵀ rᵀ, one dot per column).
    pub fn left(&self, r: &[f64]) -> Vec<f64> {
        (0..self.cols)
            .map(|j| {
                let col = &self.data[j * self.ld..j * self.ld + self.rows];
                col.iter().zip(r).map(|(a, b)| a * b).sum()
            })
            .collect()
    }
}

#[inline(always)]
fn gemv_kernel(a: &[f64], ld: usize, x: &[f64], out: &mut [f64]) {
    for (b, o) in out.chunks_exact_mut(BLOCK).enumerate() {
        let mut acc = [0.0f64; BLOCK];
        for (col, &xj) in a.chunks_exact(ld).zip(x) {
            let c: &[f64; BLOCK] = match col[b * BLOCK..(b + 1) * BLOCK].try_into() {
                Ok(c) => c,
                Err(_) => unreachable!("ld is a multiple of BLOCK"),
            };
            for i in 0..BLOCK {
                acc[i] += c[i] * xj;
            }
        }
        o.copy_from_slice(&acc);
    }
}

// The same kernel compiled for AVX2. Multiplies and adds stay separate (no FMA), so it gives
// the same roundings as the portable kernel.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn gemv_avx2(a: &[f64], ld: usize, x: &[f64], out: &mut [f64]) {
    gemv_kernel(a, ld, x, out);
}

/// out = A x for column-major A with `ld` rows (a multiple of BLOCK).
#[inline]
fn gemv(a: &[f64], ld: usize, x: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above); the kernel is safe code.
            unsafe { gemv_avx2(a, ld, x, out) };
            return;
        }
    }
    gemv_kernel(a, ld, x, out);
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    // Four partial sums in a fixed order (vectorisable, deterministic).
    let mut s = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..4 {
            s[i] += x[i] * y[i];
        }
    }
    let mut t = (s[0] + s[1]) + (s[2] + s[3]);
    for (x, y) in ra.iter().zip(rb) {
        t += x * y;
    }
    t
}

/// e^{Mτ} on one step, for every offset needed: e^{MΔ}, its radix-16 fractions, and M.
#[derive(Debug, Clone)]
pub(crate) struct Flow {
    pub n: usize,
    pub step: f64,
    pub p0: Stack,
    /// e^{M dΔ/16^k} at index (k − 1)·15 + d − 1.
    digits: Vec<Stack>,
    pub m: Stack,
    /// ‖D⁻¹MD‖∞ of the balanced M: δ‖·‖ bounds the relative Taylor remainder of e^{Mδ} ≈ I + Mδ
    /// in the state's natural scaling.
    pub m_norm: f64,
}

mod expm;
use expm::{expm_small, level_digits};

impl Flow {
    pub fn new(m: &DMatrix<f64>, step: f64) -> Self {
        let n = m.nrows();
        // e^{Mt} = D e^{D⁻¹MD t} D⁻¹ on the balanced matrix (as lti::expm_balanced, balanced once).
        let (mb, d) = crate::lti::balancing(m, n);
        // Everything in the balanced coordinates, back to z's once per matrix kept.
        let unbalance = |mut e: DMatrix<f64>| {
            for j in 0..n {
                for i in 0..n {
                    e[(i, j)] *= d[i] / d[j];
                }
            }
            Stack::from_matrix(&e)
        };
        let p0 = unbalance(expm_small(&(&mb * step)));
        let mut digits = Vec::with_capacity(RADIX_LEVELS * 15);
        for k in 1..=RADIX_LEVELS {
            let h = step / 16f64.powi(k as i32);
            digits.extend(level_digits(&(&mb * h)).into_iter().map(unbalance));
        }
        let m_norm = (0..n)
            .map(|i| (0..n).map(|j| mb[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        Self {
            n,
            step,
            p0,
            digits,
            m: Stack::from_matrix(m),
            m_norm,
        }
    }

    /// e^{M dΔ/16^k}, 1 ≤ k ≤ RADIX_LEVELS, 1 ≤ d ≤ 15.
    fn digit(&self, k: usize, d: usize) -> &Stack {
        &self.digits[(k - 1) * 15 + d - 1]
    }

    /// e^{MΔ/2^k}, 0 ≤ k ≤ DYADIC_MAX.
    pub fn dyadic(&self, k: usize) -> &Stack {
        debug_assert!(k <= DYADIC_MAX);
        if k == 0 {
            return &self.p0;
        }
        let level = k.div_ceil(4);
        self.digit(level, 1 << (4 * level - k))
    }

    /// Scratch of the right length for `advance`.
    pub fn buffer(&self) -> Vec<f64> {
        vec![0.0; self.p0.ld]
    }

    /// out = z(τ) from z(0) for 0 ≤ τ ≤ Δ, by the radix-16 expansion of τ/Δ (truncated at
    /// Δ·2⁻⁴⁸); returns the offset actually reached. `out` and `tmp` have `buffer()` length.
    pub fn advance(&self, z: &[f64], tau: f64, out: &mut [f64], tmp: &mut [f64]) -> f64 {
        let n = self.n;
        if tau >= self.step {
            self.p0.apply(z, out);
            return self.step;
        }
        let mut frac = (tau / self.step).max(0.0);
        out[..n].copy_from_slice(&z[..n]);
        let mut reached = 0.0;
        let mut scale = 1.0;
        // The products alternate between the two buffers; `in_out` says where the state is.
        let mut in_out = true;
        for k in 1..=RADIX_LEVELS {
            // Multiplying by 16 and removing the integer part are exact in binary floating point.
            frac *= 16.0;
            scale /= 16.0;
            let d = frac.floor();
            frac -= d;
            if d >= 1.0 {
                let m = self.digit(k, d as usize);
                if in_out {
                    m.apply(out, tmp);
                } else {
                    m.apply(tmp, out);
                }
                in_out = !in_out;
                reached += d * scale;
            }
            if frac == 0.0 {
                break;
            }
        }
        if !in_out {
            out[..n].copy_from_slice(&tmp[..n]);
        }
        reached * self.step
    }

    /// q e^{Mτ} for a row q and 0 ≤ τ ≤ Δ (setup only).
    pub fn row_at(&self, q: &[f64], tau: f64) -> Vec<f64> {
        if tau >= self.step {
            return self.p0.left(q);
        }
        let mut frac = (tau / self.step).max(0.0);
        let mut r = q.to_vec();
        for k in 1..=RADIX_LEVELS {
            frac *= 16.0;
            let d = frac.floor();
            frac -= d;
            if d >= 1.0 {
                r = self.digit(k, d as usize).left(&r);
            }
        }
        r
    }
}

/// τ of the Chebyshev–Lobatto point j on [0, len] (j = 0 gives τ = len, j = CHEB − 1 gives 0).
fn lobatto(j: usize, len: f64) -> f64 {
    let x = (std::f64::consts::PI * j as f64 / (CHEB - 1) as f64).cos();
    0.5 * len * (1.0 + x)
}

/// Rows that give the Chebyshev coefficients of e(τ) = q e^{Mτ} z on a step directly from z.
pub(crate) fn chebyshev_rows(flow: &Flow, q: &[f64]) -> Stack {
    let k = CHEB - 1;
    let values: Vec<Vec<f64>> = (0..CHEB)
        .map(|j| flow.row_at(q, lobatto(j, flow.step)))
        .collect();
    // c_m = (2/k) Σ″ f_j cos(jmπ/k), halved at m = 0 and m = k (discrete cosine transform I).
    let rows: Vec<Vec<f64>> = (0..CHEB)
        .map(|m| {
            let mut r = vec![0.0; flow.n];
            for (j, v) in values.iter().enumerate() {
                let mut w =
                    (std::f64::consts::PI * (j * m) as f64 / k as f64).cos() * 2.0 / k as f64;
                if j == 0 || j == k {
                    w *= 0.5;
                }
                if m == 0 || m == k {
                    w *= 0.5;
                }
                for (a, b) in r.iter_mut().zip(v) {
                    *a += w * b;
                }
            }
            r
        })
        .collect();
    Stack::from_rows(flow.n, rows.iter().map(|r| r.as_slice()))
}

/// e(τ) = Σ c_m T_m(2τ/len − 1) on [0, len].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cheb {
    pub c: [f64; CHEB],
    pub len: f64,
}

impl Cheb {
    pub fn new(coef: &[f64], len: f64) -> Self {
        let mut c = [0.0; CHEB];
        c.copy_from_slice(&coef[..CHEB]);
        Self { c, len }
    }

    fn x(&self, tau: f64) -> f64 {
        2.0 * tau / self.len - 1.0
    }

    /// e(τ) (Clenshaw).
    pub fn eval(&self, tau: f64) -> f64 {
        let x = self.x(tau);
        let (mut b1, mut b2) = (0.0, 0.0);
        for &c in self.c[1..].iter().rev() {
            let b0 = 2.0 * x * b1 - b2 + c;
            b2 = b1;
            b1 = b0;
        }
        x * b1 - b2 + self.c[0]
    }

    /// de/dτ as a series of the same length (the last coefficient is 0).
    pub fn derivative(&self) -> Cheb {
        let n = CHEB - 1;
        let mut d = [0.0; CHEB];
        if n >= 1 {
            // d_{m−1} = d_{m+1} + 2m c_m, from the top; then d_0 halved.
            let mut next = 0.0; // d_{m+1}
            let mut cur = 0.0; // d_m
            for m in (1..=n).rev() {
                let prev = next + 2.0 * m as f64 * self.c[m];
                next = cur;
                cur = prev;
                d[m - 1] = prev;
            }
            d[0] *= 0.5;
        }
        let s = 2.0 / self.len;
        for v in &mut d {
            *v *= s;
        }
        Cheb {
            c: d,
            len: self.len,
        }
    }

    /// An antiderivative (zero at τ = 0 is not guaranteed; use differences).
    pub fn integral(&self) -> Cheb {
        // ∫T_m = T_{m+1}/(2(m+1)) − T_{m−1}/(2(m−1)); the top term is dropped (c_{K−1} is at
        // rounding level for an accurate series).
        let n = CHEB;
        let mut a = [0.0; CHEB];
        let c = |m: usize| if m < n { self.c[m] } else { 0.0 };
        for (m, am) in a.iter_mut().enumerate().skip(1) {
            *am = (c(m - 1) - c(m + 1)) / (2.0 * m as f64);
        }
        a[1] = c(0) - 0.5 * c(2);
        let s = 0.5 * self.len;
        for v in &mut a {
            *v *= s;
        }
        Cheb {
            c: a,
            len: self.len,
        }
    }
}
