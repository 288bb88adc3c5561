//! The exact fallback of the metrics, for pieces where e's Chebyshev series fails its check: the
//! piece is decomposed into dyadic pieces Δ/2^k whose rows l, h_n and gᵢ were precomputed by
//! doubling, split at a sign change of e, with interior extrema by bisection on the exact flow.

use num_complex::Complex64;

use super::{Integrals, Scratch, Window, LEVELS};
use crate::sim::flow::{dot, Flow};
use crate::solve::{self, Split};

impl Integrals {
    /// The exact fallback for the piece [t + lo, t + hi] of a step from state `z` at t (cut to
    /// the window): the dyadic decomposition, splitting at a sign change of e when `sign` is None.
    #[allow(clippy::too_many_arguments)]
    pub fn part_exact(
        &mut self,
        flow: &Flow,
        sc: &mut Scratch,
        z: &[f64],
        t: f64,
        lo: f64,
        hi: f64,
        sign: Option<f64>,
    ) {
        self.fallbacks += 1;
        let mut za = std::mem::take(&mut sc.a);
        flow.advance(z, lo, &mut za, &mut sc.d);
        match sign {
            Some(s) => self.dyadic_piece(flow, sc, &za, t + lo, hi - lo, s),
            None => {
                let mut zb = std::mem::take(&mut sc.b);
                flow.advance(z, hi, &mut zb, &mut sc.d);
                let (e_a, e_b) = (self.e(&za), self.e(&zb));
                if e_a * e_b >= 0.0 {
                    let s = if e_a != 0.0 {
                        e_a.signum()
                    } else {
                        e_b.signum()
                    };
                    self.dyadic_piece(flow, sc, &za, t + lo, hi - lo, s);
                } else {
                    // Bisect the crossing in [lo, hi] (a valid bracket: e changes sign in it,
                    // so lo < hi; the predicate cannot fail).
                    let s_a = e_a.signum();
                    let side = |mid: f64| {
                        flow.advance(z, mid, &mut zb, &mut sc.d);
                        Ok(self.e(&zb) * s_a > 0.0)
                    };
                    let a = solve::bisect_by(side, lo, hi, Split::Linear, 0.0, 60)
                        .map_or(lo, |br| br.lo());
                    self.dyadic_piece(flow, sc, &za, t + lo, a - lo, s_a);
                    flow.advance(z, a, &mut zb, &mut sc.d);
                    self.dyadic_piece(flow, sc, &zb, t + a, hi - a, -s_a);
                }
                sc.b = zb;
            }
        }
        sc.a = za;
    }

    /// Add the dyadic piece of level `lev` from time `t` in state `z` (ending in `z_end`), on
    /// which e keeps `sign`.
    #[allow(clippy::too_many_arguments)]
    fn dyadic(
        &mut self,
        flow: &Flow,
        sc: &mut Scratch,
        z: &[f64],
        z_end: &[f64],
        t: f64,
        lev: usize,
        sign: f64,
    ) {
        let (e_a, e_b) = (self.e(z), self.e(z_end));
        self.e2 += match self.quad.get(lev) {
            Some(rows) => rows
                .iter()
                .map(|g| dot(g, &z[..self.n]).powi(2))
                .sum::<f64>(),
            None => self.lengths[lev] * (e_a * e_a + e_a * e_b + e_b * e_b) / 3.0,
        };
        self.abs += sign * dot(&self.lin[lev], &z[..self.n]);
        if !self.coeff.is_empty() {
            self.rotations(t);
            for (i, c) in self.coeff.iter_mut().enumerate() {
                let (re, im) = &self.harm[lev][i];
                let v = Complex64::new(dot(re, &z[..self.n]), dot(im, &z[..self.n]));
                *c += v * self.rot[i];
            }
        }
        self.max_abs = self.max_abs.max(e_a.abs()).max(e_b.abs());
        let (d_a, d_b) = (self.de(z), self.de(z_end));
        if d_a * d_b < 0.0 {
            let peak = self.extremum_exact(flow, sc, z, lev, d_a);
            self.max_abs = self.max_abs.max(peak);
        }
    }

    /// |e| where ė = 0 inside a dyadic piece of level `lev` from z, by bisection on the exact flow.
    pub fn extremum_exact(
        &self,
        flow: &Flow,
        sc: &mut Scratch,
        z: &[f64],
        lev: usize,
        d_a: f64,
    ) -> f64 {
        let n = self.n;
        sc.c[..n].copy_from_slice(&z[..n]);
        for k in lev + 1..=LEVELS {
            flow.dyadic(k).apply(&sc.c, &mut sc.d);
            if self.de(&sc.d) * d_a > 0.0 {
                let (c, d) = (&mut sc.c, &sc.d);
                c[..n].copy_from_slice(&d[..n]);
            }
        }
        self.e(&sc.c).abs()
    }

    /// A piece from `z` at time `a`, `len` ≤ Δ long, e keeping `sign`, cut to the window and
    /// decomposed into dyadic pieces.
    fn dyadic_piece(
        &mut self,
        flow: &Flow,
        sc: &mut Scratch,
        z: &[f64],
        a: f64,
        len: f64,
        sign: f64,
    ) {
        let Window { t0, t1, .. } = self.window;
        let b = a + len;
        let (lo, hi) = (a.max(t0), b.min(t1));
        if hi <= lo {
            return;
        }
        let n = self.n;
        let mut zc = flow.buffer();
        let mut zn = flow.buffer();
        flow.advance(z, lo - a, &mut zc, &mut sc.d);
        // Binary expansion of hi − lo, as the bisection walks it.
        let mut rest = hi - lo;
        let mut t = lo;
        for lev in 0..=LEVELS {
            if rest >= self.lengths[lev] {
                flow.dyadic(lev).apply(&zc, &mut zn);
                self.dyadic(flow, sc, &zc, &zn, t, lev, sign);
                zc[..n].copy_from_slice(&zn[..n]);
                t += self.lengths[lev];
                rest -= self.lengths[lev];
            }
        }
    }
}
