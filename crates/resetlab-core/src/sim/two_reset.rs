//! The `two-reset` law: the periodic orbit with exactly two resets per period, by shooting
//! (docs/conventions.md). With a sine reference the steady state is half-wave antisymmetric, so with resets at
//! t₁ and t₁ + T/2 the state just after the first reset satisfies
//! x⁺ = −R(Φ_xx x⁺ + Φ_xξ ξ(t₁)), R = blockdiag(A_ρ, I) — linear in x⁺ for a given t₁ — and t₁ is
//! the root of q(t₁) = 0, q the trigger (e, or C_s v with a shaping filter, whose states are among
//! the unreset ones). The orbit is flagged invalid when q crosses zero between its resets.
//!
//! The computation is resumable: one residual, one candidate orbit, one metrics piece or one
//! output sample per `step`.

use nalgebra::{DMatrix, DVector};

use super::engine::{integrate, output_dt, Hybrid, Kit};
use super::integrals::{Ends, Integrals, Window};
use super::{SimOptions, SimResult, SteadyState, TwoResetReport};
use crate::error::{Error, Result};
use crate::solve::{Bracket, Split};

/// Points of the scan of q(t₁) over a half period.
const SCAN: usize = 400;
/// Bisection steps per root of q(t₁).
const ROOT_BISECTIONS: usize = 80;
/// Points of the check for extra zero crossings between the resets.
const CHECK_POINTS: usize = 2000;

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

#[derive(Debug, Clone)]
enum Stage {
    Start,
    Scan {
        i: usize,
        prev: f64,
    },
    Bisect {
        i: usize,
        bracket: Bracket,
        fa: f64,
        iter: usize,
        cur: f64,
    },
    Choose {
        idx: usize,
    },
    Metrics {
        acc: Box<Integrals>,
        kit: Box<Kit>,
        /// Pieces per half period, and the next piece (0 … 2·pieces − 1).
        pieces: usize,
        piece: usize,
        z: Vec<f64>,
    },
    Sample {
        j: usize,
    },
    Done,
}

/// The orbit computation as a resumable sequence of small units of work.
#[derive(Debug, Clone)]
pub(crate) struct TwoResetRun {
    h: Hybrid,
    period: f64,
    flow_half: DMatrix<f64>,
    /// The engine's crossing-check step: the metrics' pieces are no longer, so that extra zero
    /// crossings of e (ringing between resets) are located.
    step: f64,
    t_end: f64,
    harmonics: usize,
    dt_out: f64,
    n_out: usize,
    stage: Stage,
    roots: Vec<f64>,
    chosen: Option<(f64, Vec<f64>, bool)>,
    /// Flow over a half period (sampling and the crossing check).
    kit_half: Kit,
    pub steady: Option<SteadyState>,
    pub report: Option<TwoResetReport>,
}

impl TwoResetRun {
    pub fn new(h: &Hybrid, opts: &SimOptions, step: f64) -> Result<Self> {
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
        let dt_out = output_dt(opts);
        Ok(Self {
            flow_half: crate::lti::expm_balanced(&h.m, half),
            kit_half: Kit::new(h, half),
            h: h.clone(),
            period,
            step,
            t_end: opts.t_end,
            harmonics: opts.harmonics,
            dt_out,
            n_out: (opts.t_end / dt_out).floor() as usize + 1,
            stage: Stage::Start,
            roots: Vec::new(),
            chosen: None,
            steady: None,
            report: None,
        })
    }

    fn residual(&self, t1: f64) -> Result<f64> {
        Ok(self.h.q(&post_reset_state(&self.h, t1, &self.flow_half)?))
    }

    fn scan_t(&self, i: usize) -> f64 {
        self.period / 2.0 * i as f64 / SCAN as f64
    }

    /// Share of the work done (the scan, the orbit and its metrics, the samples).
    pub fn fraction(&self) -> f64 {
        match &self.stage {
            Stage::Start => 0.0,
            Stage::Scan { i, .. } | Stage::Bisect { i, .. } => 0.4 * *i as f64 / SCAN as f64,
            Stage::Choose { .. } => 0.4,
            Stage::Metrics { piece, pieces, .. } => {
                0.4 + 0.4 * *piece as f64 / (2 * *pieces) as f64
            }
            Stage::Sample { j } => 0.8 + 0.2 * *j as f64 / self.n_out.max(1) as f64,
            Stage::Done => 1.0,
        }
    }

    /// Simulated time the samples cover.
    pub fn time(&self) -> f64 {
        match self.stage {
            Stage::Sample { j } => (j as f64 * self.dt_out).min(self.t_end),
            Stage::Done => self.t_end,
            _ => 0.0,
        }
    }

    /// One unit of work; false once the run is over.
    pub fn step(&mut self, res: &mut SimResult) -> Result<bool> {
        let stage = std::mem::replace(&mut self.stage, Stage::Done);
        self.stage = match stage {
            Stage::Start => Stage::Scan {
                i: 1,
                prev: self.residual(0.0)?,
            },
            Stage::Scan { i, prev } => {
                let cur = self.residual(self.scan_t(i))?;
                if prev == 0.0 || prev * cur < 0.0 {
                    Stage::Bisect {
                        i,
                        bracket: Bracket::new(self.scan_t(i - 1), self.scan_t(i), Split::Linear)?,
                        fa: prev,
                        iter: 0,
                        cur,
                    }
                } else {
                    self.after_scan(i, cur)?
                }
            }
            Stage::Bisect {
                i,
                mut bracket,
                fa,
                iter,
                cur,
            } => {
                let fm = self.residual(bracket.mid())?;
                bracket.halve(fm == 0.0 || (fm > 0.0) == (fa > 0.0));
                if iter + 1 < ROOT_BISECTIONS {
                    Stage::Bisect {
                        i,
                        bracket,
                        fa,
                        iter: iter + 1,
                        cur,
                    }
                } else {
                    self.roots.push(bracket.mid());
                    self.after_scan(i, cur)?
                }
            }
            Stage::Choose { idx } => {
                // Prefer an orbit where q does not cross zero between its resets.
                let t1 = self.roots[idx];
                let z1: Vec<f64> = post_reset_state(&self.h, t1, &self.flow_half)?
                    .iter()
                    .copied()
                    .collect();
                let valid = self.no_extra_crossing(&z1);
                if valid || self.chosen.is_none() {
                    self.chosen = Some((t1, z1, valid));
                }
                if valid || idx + 1 == self.roots.len() {
                    self.start_metrics()
                } else {
                    Stage::Choose { idx: idx + 1 }
                }
            }
            Stage::Metrics {
                mut acc,
                mut kit,
                pieces,
                piece,
                mut z,
            } => {
                let (t1, z1) = match &self.chosen {
                    Some((t1, z1, _)) => (*t1, z1),
                    None => return Err(Error::Infeasible("no orbit".into())),
                };
                let len = kit.flow.step;
                let n = kit.n;
                if piece == pieces {
                    // The second half starts from −z₁ (antisymmetry).
                    for (a, b) in z.iter_mut().zip(z1) {
                        *a = -b;
                    }
                }
                let half = piece / pieces;
                let a = t1 + half as f64 * self.period / 2.0 + (piece % pieces) as f64 * len;
                kit.step(&z, true);
                let mut gl = [0.0; 8];
                gl.copy_from_slice(&kit.out[kit.off..kit.off + 8]);
                let ((e_a, d_a), (e_b, d_b)) = (kit.e_at(&z), kit.e_end());
                let ends = Ends { e_a, e_b, d_a, d_b };
                let mut poly = None;
                integrate(&mut kit, &mut acc, &mut poly, &z, a, len, ends, None, &gl);
                acc.boundaries(&kit.flow, &mut kit.sc, &z, a, len);
                z[..n].copy_from_slice(&kit.out[..n]);
                if piece + 1 < 2 * pieces {
                    Stage::Metrics {
                        acc,
                        kit,
                        pieces,
                        piece: piece + 1,
                        z,
                    }
                } else {
                    self.steady = Some(acc.finish(&[t1, t1 + self.period / 2.0]));
                    Stage::Sample { j: 0 }
                }
            }
            Stage::Sample { j } => {
                if j >= self.n_out {
                    self.resets(res);
                    Stage::Done
                } else {
                    self.sample(res, j);
                    Stage::Sample { j: j + 1 }
                }
            }
            Stage::Done => return Ok(false),
        };
        Ok(!matches!(self.stage, Stage::Done))
    }

    /// What the messages call the trigger: e where it is e.
    fn trigger_name(&self) -> &'static str {
        if self.h.trigger == self.h.q_e {
            "e"
        } else {
            "q"
        }
    }

    /// After the scan point i (with residual `cur`): the next point, or the choice of orbit.
    fn after_scan(&mut self, i: usize, cur: f64) -> Result<Stage> {
        if i < SCAN {
            return Ok(Stage::Scan {
                i: i + 1,
                prev: cur,
            });
        }
        if self.roots.is_empty() {
            return Err(Error::Infeasible(format!(
                "no two-reset periodic orbit: {}(t₁) has no root over a half period",
                self.trigger_name()
            )));
        }
        Ok(Stage::Choose { idx: 0 })
    }

    fn start_metrics(&mut self) -> Stage {
        let Some((t1, z1, valid)) = &self.chosen else {
            return Stage::Done;
        };
        self.report = Some(TwoResetReport {
            roots: self.roots.len(),
            roots_s: self.roots.clone(),
            chosen_t1_s: *t1,
            valid: *valid,
            rule: if *valid {
                format!("the earliest root t₁ in [0, T/2) whose orbit has no zero crossing of {} between its resets", self.trigger_name())
            } else {
                format!("no root gives an orbit without extra zero crossings of {} between resets: the earliest root, flagged invalid", self.trigger_name())
            },
        });
        // The exact metrics of the orbit over one period from the reset at t₁: two half periods,
        // from z₁ and from −z₁, in pieces no longer than the engine's step (and T/400), so that
        // extra zero crossings and extrema are located.
        let pieces = ((self.period / 2.0) / self.step.min(self.period / 400.0))
            .ceil()
            .max(1.0);
        let piece = self.period / 2.0 / pieces;
        let pieces = pieces as usize;
        let window = Window {
            t0: *t1,
            t1: *t1 + self.period,
            period: self.period,
            periods: 1,
        };
        let kit = Kit::new(&self.h, piece);
        let (q, qm) = kit.e_rows();
        let acc = Integrals::new(&kit.flow, q, qm, window, self.harmonics);
        let kit = kit.with_integrals(&acc);
        let mut z = kit.flow.buffer();
        z[..z1.len()].copy_from_slice(z1);
        Stage::Metrics {
            acc: Box::new(acc),
            kit: Box::new(kit),
            pieces,
            piece: 0,
            z,
        }
    }

    /// Output sample j: the state after the reset at t₁ + kT/2 is (−1)^k z₁ (antisymmetry, the
    /// reference included).
    fn sample(&mut self, res: &mut SimResult, j: usize) {
        let Some((t1, z1, _)) = &self.chosen else {
            return;
        };
        let half = self.period / 2.0;
        let t = j as f64 * self.dt_out;
        let kf = ((t - t1) / half).floor();
        let start = t1 + kf * half;
        let sign = if (kf as i64).rem_euclid(2) == 0 {
            1.0
        } else {
            -1.0
        };
        let kit = &mut self.kit_half;
        let mut z0 = std::mem::take(&mut kit.b3);
        for (a, b) in z0.iter_mut().zip(z1) {
            *a = sign * b;
        }
        kit.flow.advance(&z0, t - start, &mut kit.b1, &mut kit.b2);
        let zj = std::mem::take(&mut kit.b1);
        kit.push(res, t, &zj);
        kit.b1 = zj;
        kit.b3 = z0;
    }

    fn resets(&self, res: &mut SimResult) {
        let Some((t1, z1, _)) = &self.chosen else {
            return;
        };
        // u_R on both sides of the reset at t₁ + kT/2: (−1)^k times its values in the state
        // −e^{MT/2} z₁ just before t₁ and z₁ just after (u_R is linear in the state).
        let kit = &self.kit_half;
        let (mut before, mut tmp) = (kit.flow.buffer(), kit.flow.buffer());
        kit.flow
            .advance(z1, self.period / 2.0, &mut before, &mut tmp);
        let sides = kit.u_r(&before).zip(kit.u_r(z1)).map(|(a, b)| [-a, b]);
        let mut k = 0.0;
        loop {
            let t = t1 + k * self.period / 2.0;
            if t > self.t_end {
                break;
            }
            res.signals.resets_s.push(t);
            if let Some([a, b]) = sides {
                let s = if (k as i64).rem_euclid(2) == 0 {
                    1.0
                } else {
                    -1.0
                };
                res.u_r_at_resets.push([s * a, s * b]);
            }
            k += 1.0;
        }
    }

    /// No sign change of the trigger strictly inside (0, T/2) after the reset (checked on 2000
    /// points).
    fn no_extra_crossing(&mut self, z1: &[f64]) -> bool {
        let half = self.period / 2.0;
        let kit = &mut self.kit_half;
        let mut prev: Option<bool> = None;
        for i in 1..CHECK_POINTS {
            kit.flow.advance(
                z1,
                half * i as f64 / CHECK_POINTS as f64,
                &mut kit.b1,
                &mut kit.b2,
            );
            let q = kit.q_at(&kit.b1);
            if q == 0.0 {
                continue;
            }
            let pos = q > 0.0;
            if let Some(p) = prev {
                if p != pos {
                    return false;
                }
            }
            prev = Some(pos);
        }
        true
    }
}
