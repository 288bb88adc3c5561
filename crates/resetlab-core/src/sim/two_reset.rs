//! The `two-reset` law: the periodic orbit with exactly two resets per period, by shooting
//! (MATH.md). With a sine reference the steady state is half-wave antisymmetric, so with resets at
//! t₁ and t₁ + T/2 the state just after the first reset satisfies
//! x⁺ = −R(Φ_xx x⁺ + Φ_xξ ξ(t₁)), R = blockdiag(A_ρ, I) — linear in x⁺ for a given t₁ — and t₁ is
//! the root of e(t₁) = 0. The orbit is flagged invalid when e crosses zero between its resets.

use nalgebra::{DMatrix, DVector};

use super::engine::{output_dt, Hybrid, HybridRun, Powers};
use super::integrals::{Integrals, Window};
use super::{SimOptions, TwoResetReport};
use crate::error::{Error, Result};

fn post_reset_state(h: &Hybrid, t1: f64, flow_half: &DMatrix<f64>) -> Result<DVector<f64>> {
    let n = h.n_x;
    let nz = h.m.nrows();
    // Reference state at t₁: ξ(t₁) = e^{F t₁} ξ(0).
    let f = h.m.view((n, n), (nz - n, nz - n)).into_owned();
    let xi = crate::lti::expm_balanced(&f, t1) * h.z0.rows(n, nz - n);
    let phi_xx = flow_half.view((0, 0), (n, n)).into_owned();
    let phi_xr = flow_half.view((0, n), (n, nz - n)).into_owned();
    let mut r = DMatrix::<f64>::identity(n, n);
    let k = h.a_rho.nrows();
    r.view_mut((0, 0), (k, k)).copy_from(&h.a_rho);
    let lhs = DMatrix::<f64>::identity(n, n) + &r * &phi_xx;
    let rhs = -(&r * (&phi_xr * &xi));
    let x = lhs
        .lu()
        .solve(&rhs)
        .ok_or_else(|| Error::Infeasible("the two-reset shooting matrix is singular".into()))?;
    let mut z = DVector::zeros(nz);
    z.rows_mut(0, n).copy_from(&x);
    z.rows_mut(n, nz - n).copy_from(&xi);
    Ok(z)
}

/// Compute the two-reset orbit and sample it over [0, t_end].
/// `step` is the engine's crossing-check step for this loop: the metrics' pieces are no longer, so
/// that extra zero crossings of e (ringing between resets) are located.
pub fn run(h: &Hybrid, opts: &SimOptions, step: f64) -> Result<HybridRun> {
    let period = match (&opts.reference.sines[..], opts.reference.constant) {
        ([(_, w, _)], 0.0) => 2.0 * std::f64::consts::PI / w,
        _ => {
            return Err(Error::Infeasible(
                "the two-reset law needs a single sine reference".into(),
            ))
        }
    };
    if h.a_rho.nrows() == 0 {
        return Err(Error::Infeasible(
            "the two-reset law needs a reset element".into(),
        ));
    }
    let half = period / 2.0;
    let flow_half = crate::lti::expm_balanced(&h.m, half);
    let residual = |t1: f64| -> Result<f64> { Ok(h.e(&post_reset_state(h, t1, &flow_half)?)) };
    // Scan t₁ over one half period for roots of e(t₁), refine by bisection.
    let scan = 400;
    let mut roots = Vec::new();
    let mut prev = residual(0.0)?;
    for i in 1..=scan {
        let t = half * i as f64 / scan as f64;
        let cur = residual(t)?;
        if prev == 0.0 || prev * cur < 0.0 {
            let (mut a, mut b, fa) = (half * (i - 1) as f64 / scan as f64, t, prev);
            for _ in 0..80 {
                let mid = 0.5 * (a + b);
                let fm = residual(mid)?;
                if fm == 0.0 || (fm > 0.0) == (fa > 0.0) {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            roots.push(0.5 * (a + b));
        }
        prev = cur;
    }
    if roots.is_empty() {
        return Err(Error::Infeasible(
            "no two-reset periodic orbit: e(t₁) has no root over a half period".into(),
        ));
    }
    let pw = Powers::new(&h.m, half);
    // Prefer an orbit where e does not cross zero between its resets.
    let mut chosen = None;
    for &t1 in &roots {
        let z1 = post_reset_state(h, t1, &flow_half)?;
        let valid = no_extra_crossing(h, &pw, &z1, half);
        if valid || chosen.is_none() {
            chosen = Some((t1, z1, valid));
        }
        if valid {
            break;
        }
    }
    let (t1, z1, valid) = chosen.ok_or_else(|| Error::Infeasible("no orbit".into()))?;
    let report = TwoResetReport {
        roots: roots.len(),
        roots_s: roots.clone(),
        chosen_t1_s: t1,
        valid,
        rule: if valid {
            "the earliest root t₁ in [0, T/2) whose orbit has no zero crossing of e between its resets"
                .into()
        } else {
            "no root gives an orbit without extra zero crossings of e between resets: the earliest root, flagged invalid"
                .into()
        },
    };
    let mut run = HybridRun {
        dt_out: output_dt(opts),
        two_reset: Some(report),
        steady: Some(orbit_metrics(h, &z1, t1, period, step, opts.harmonics)),
        ..Default::default()
    };
    // State after the reset at t₁ + kT/2 is (−1)^k z₁ (antisymmetry, the reference included).
    let n_out = (opts.t_end / run.dt_out).floor() as usize + 1;
    for j in 0..n_out {
        let t = j as f64 * run.dt_out;
        let kf = ((t - t1) / half).floor();
        let start = t1 + kf * half;
        let sign = if (kf as i64).rem_euclid(2) == 0 {
            1.0
        } else {
            -1.0
        };
        let z = pw.advance(&(&z1 * sign), t - start);
        run.push(h, t, &z);
    }
    let mut k = 0.0;
    loop {
        let t = t1 + k * half;
        if t > opts.t_end {
            break;
        }
        run.resets.push(t);
        k += 1.0;
    }
    Ok(run)
}

/// The exact metrics of the orbit over one period from the reset at t₁: two half periods, from
/// z₁ and from −z₁, in pieces no longer than `step` (and T/400), so that extra zero crossings and
/// extrema are located.
fn orbit_metrics(
    h: &Hybrid,
    z1: &DVector<f64>,
    t1: f64,
    period: f64,
    step: f64,
    n_harm: usize,
) -> super::SteadyState {
    let pieces = ((period / 2.0) / step.min(period / 400.0)).ceil().max(1.0) as usize;
    let piece = period / 2.0 / pieces as f64;
    let pw = Powers::new(&h.m, piece);
    let window = Window {
        t0: t1,
        t1: t1 + period,
        period,
        periods: 1,
    };
    let mut acc = Integrals::new(h, &pw, window, n_harm);
    for (half, start) in [(0usize, z1.clone()), (1, -z1)] {
        let mut z = start;
        for i in 0..pieces {
            let a = t1 + half as f64 * period / 2.0 + i as f64 * piece;
            acc.piece_unsigned(&pw, &z, a, piece);
            z = &pw.p[0] * &z;
        }
    }
    let resets = [t1, t1 + period / 2.0];
    acc.finish(&resets)
}

/// No sign change of e strictly inside (0, T/2) after the reset (checked on 2000 points).
fn no_extra_crossing(h: &Hybrid, pw: &Powers, z1: &DVector<f64>, half: f64) -> bool {
    let pts = 2000;
    let mut prev: Option<bool> = None;
    for i in 1..pts {
        let z = pw.advance(z1, half * i as f64 / pts as f64);
        let e = h.e(&z);
        if e == 0.0 {
            continue;
        }
        let pos = e > 0.0;
        if let Some(p) = prev {
            if p != pos {
                return false;
            }
        }
        prev = Some(pos);
    }
    true
}
