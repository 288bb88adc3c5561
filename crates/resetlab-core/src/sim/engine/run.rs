//! The step loop of a [`FlowRun`] under the `exact`, `dwell` and `sampled` laws: setting a run up
//! against the step budget, one step of Δ (or up to the next crossing) at a time, what a crossing
//! does under each law, the guards that stop a run (work budget, growth, Zeno, chattering), and
//! the uniform output samples.

use super::graze::{graze, suspicious, GRAZE_DEPTH};
use super::{
    integrate, output_dt, sgn, FlowRun, Hybrid, Kit, Stats, GROWTH_LIMIT, MAX_STEPS,
    STEP_BUDGET_ORDER, ZENO_RESETS,
};
use crate::error::{Error, Result, Work};
use crate::sim::flow::Stack;
use crate::sim::integrals::{Ends, Integrals, Window};
use crate::sim::{ResetLaw, SimOptions, SimResult, SteadyState, StopReason};

impl FlowRun {
    /// Set up a run from t = 0 with crossing checks every `step` seconds (the sampling period
    /// itself for `sampled`).
    pub fn new(h: &Hybrid, opts: &SimOptions, step: f64) -> Result<Self> {
        let step = match opts.law {
            ResetLaw::Sampled { f_s_hz } => 1.0 / f_s_hz,
            _ => step,
        };
        let t_end = opts.t_end;
        let n_steps = t_end / step;
        if !(step.is_finite() && step > 0.0) {
            return Err(Error::Infeasible(format!(
                "the integration step {step:e} s is not a positive number"
            )));
        }
        let order = h.m.nrows() as f64;
        let limit = MAX_STEPS * (STEP_BUDGET_ORDER / order.max(STEP_BUDGET_ORDER)).powi(2);
        if n_steps > limit {
            return Err(Error::Budget {
                what: Work::Run,
                value: n_steps,
                unit: "steps",
                limit,
                hint: "shorten t_end, raise the reference frequency, lower the sampling rate or the CRONE order",
            });
        }
        let mut kit = Kit::new(h, step);
        let acc = opts
            .reference
            .period()
            .and_then(|t| Window::second_half(t_end, t))
            .map(|w| {
                let (q, qm) = kit.e_rows();
                Integrals::new(&kit.flow, q, qm, w, opts.harmonics)
            });
        if let Some(acc) = &acc {
            kit = kit.with_integrals(acc);
        }
        let linear = h.a_rho.nrows() == 0;
        let n = kit.n;
        let z: Vec<f64> = h.z0.iter().copied().collect();
        let growth_limit = GROWTH_LIMIT
            * z.iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(f64::MIN_POSITIVE);
        let q_a = kit.q_at(&z);
        let dq_a = kit.dq_at(&z);
        let e_a = kit.e_at(&z);
        let mut s_prev = sgn(q_a);
        if s_prev == 0 {
            s_prev = match sgn(dq_a) {
                0 => 1,
                s => s,
            };
        }
        let dt_out = output_dt(opts);
        // z, zc and kit.out are swapped, not copied: one length for all three.
        let mut zc = vec![0.0; kit.out.len()];
        zc[..n].copy_from_slice(&z);
        Ok(Self {
            a_rho: Stack::from_matrix(&h.a_rho),
            k_el: h.a_rho.nrows(),
            rho: vec![0.0; crate::sim::flow::padded(h.a_rho.nrows().max(1))],
            graze_bufs: (0..GRAZE_DEPTH).map(|_| kit.flow.buffer()).collect(),
            acc,
            law: opts.law,
            t_end,
            step,
            max_resets: opts.max_resets,
            unsigned: matches!(opts.law, ResetLaw::Sampled { .. }) || linear || !kit.e_is_trigger(),
            linear,
            z: zc.clone(),
            zc,
            q_a,
            dq_a,
            e_a,
            s_prev,
            anchor: 0.0,
            k: 0,
            next_j: 0,
            n_out: (t_end / dt_out).floor() as usize + 1,
            dt_out,
            last_reset: f64::NEG_INFINITY,
            close_resets: 0,
            crossings: 0,
            work: 0.0,
            work_limit: limit,
            growth_limit,
            stopped: None,
            done: false,
            stats: Stats::default(),
            #[cfg(test)]
            force_bisect: false,
            kit,
        })
    }

    /// Simulated time reached.
    pub fn time(&self) -> f64 {
        (self.anchor + self.k as f64 * self.step).min(self.t_end)
    }

    /// Samples in [a, b) from the state `self.z` at a.
    fn emit(&mut self, res: &mut SimResult, a: f64, b: f64) {
        while self.next_j < self.n_out {
            let tj = self.next_j as f64 * self.dt_out;
            if tj >= b {
                break;
            }
            let kit = &mut self.kit;
            kit.flow.advance(&self.z, tj - a, &mut kit.b1, &mut kit.b2);
            let zj = std::mem::take(&mut kit.b1);
            kit.push(res, tj, &zj);
            kit.b1 = zj;
            self.next_j += 1;
        }
    }

    fn apply_reset(&mut self) {
        let k = self.k_el;
        if k == 0 {
            return;
        }
        self.a_rho.apply(&self.zc[..k], &mut self.rho);
        self.zc[..k].copy_from_slice(&self.rho[..k]);
    }

    /// One step (up to Δ or to the next crossing); false once the run is over.
    pub fn step(&mut self, res: &mut SimResult) -> bool {
        if self.done {
            return false;
        }
        let n = self.kit.n;
        let step = self.step;
        let t0 = self.anchor + self.k as f64 * step;
        if t0 > self.t_end {
            self.done = true;
            return false;
        }
        self.stats.steps += 1;
        self.work += 1.0;
        if self.work > self.work_limit {
            self.stopped = Some(StopReason::WorkBudget {
                work: self.work,
                t_s: t0,
                limit: self.work_limit,
            });
            self.done = true;
            return false;
        }
        let in_window = self.acc.as_ref().is_some_and(|a| a.overlaps(t0, t0 + step));
        self.kit.step(&self.z, in_window);
        let (q_b, dq_b) = (self.kit.out[n], self.kit.out[n + 1]);
        let e_b = self.kit.e_end();
        let mut gl = [0.0; 8];
        if in_window {
            let off = self.kit.off;
            gl.copy_from_slice(&self.kit.out[off..off + 8]);
        }
        // `!(≤)` also catches NaN.
        let limit = self.growth_limit;
        if !self.kit.out[..n].iter().all(|v| v.abs() <= limit) {
            self.emit(res, t0, t0 + step);
            self.stopped = Some(StopReason::Unstable {
                t_s: t0 + step,
                pole: None,
            });
            self.done = true;
            return false;
        }
        let ends = Ends {
            e_a: self.e_a.0,
            e_b: e_b.0,
            d_a: self.e_a.1,
            d_b: e_b.1,
        };
        let mut poly = None;
        let crossing = if self.linear {
            // A linear controller has nothing to reset: no crossing search at all.
            None
        } else if let ResetLaw::Sampled { .. } = self.law {
            let s1 = sgn(q_b);
            (s1 != 0 && s1 != self.s_prev).then(|| {
                self.zc[..n].copy_from_slice(&self.kit.out[..n]);
                step
            })
        } else {
            // The common case inline: a sign change at the step end, or a step far from zero.
            let s = self.s_prev;
            let hit = if sgn(q_b) != 0 && sgn(q_b) != s {
                Some((0.0, 0))
            } else if !suspicious(self.q_a, q_b, self.dq_a * step, dq_b * step, s) {
                None
            } else {
                graze(
                    &self.kit,
                    &self.z,
                    (self.q_a, self.dq_a),
                    (q_b, dq_b),
                    self.s_prev,
                    0,
                    &mut self.graze_bufs,
                )
            };
            if hit.is_some_and(|(_, l)| l > 0) {
                self.stats.grazing += 1;
            }
            hit.map(|(a, level)| self.locate(&mut poly, a, level))
        };
        // e's sign on the piece is the trigger's when e is the trigger; e's series is then the
        // trigger's too, so the cache is shared.
        let sign = (!self.unsigned).then_some(f64::from(self.s_prev));
        let mut e_poly = None;
        let e_poly = if self.kit.e_is_trigger() {
            &mut poly
        } else {
            &mut e_poly
        };
        match crossing {
            None => {
                if let Some(acc) = self.acc.as_mut() {
                    if in_window {
                        integrate(
                            &mut self.kit,
                            acc,
                            e_poly,
                            &self.z,
                            t0,
                            step,
                            ends,
                            sign,
                            &gl,
                        );
                    }
                    acc.boundaries(&self.kit.flow, &mut self.kit.sc, &self.z, t0, step);
                }
                self.emit(res, t0, t0 + step);
                let s1 = sgn(q_b);
                if s1 != 0 {
                    self.s_prev = s1;
                }
                std::mem::swap(&mut self.z, &mut self.kit.out);
                self.q_a = q_b;
                self.dq_a = dq_b;
                self.e_a = e_b;
                self.k += 1;
            }
            Some(tau) => {
                let tc = t0 + tau;
                if let Some(acc) = self.acc.as_mut() {
                    if in_window {
                        integrate(
                            &mut self.kit,
                            acc,
                            e_poly,
                            &self.z,
                            t0,
                            tau,
                            ends,
                            sign,
                            &gl,
                        );
                    }
                    acc.boundaries(&self.kit.flow, &mut self.kit.sc, &self.z, t0, tau);
                }
                self.emit(res, t0, tc);
                if tc > self.t_end {
                    self.done = true;
                    return false;
                }
                let new_sign = -self.s_prev;
                let allowed = match self.law {
                    ResetLaw::Dwell { tau_s } => tc - self.last_reset >= tau_s,
                    _ => true,
                };
                if allowed {
                    let before = self.kit.u_r(&self.zc);
                    self.apply_reset();
                    res.signals.resets_s.push(tc);
                    if let (Some(a), Some(b)) = (before, self.kit.u_r(&self.zc)) {
                        res.u_r_at_resets.push([a, b]);
                    }
                    self.close_resets = if tc - self.last_reset < 1e-9 {
                        self.close_resets + 1
                    } else {
                        0
                    };
                    self.last_reset = tc;
                    if self.close_resets >= ZENO_RESETS {
                        self.stopped = Some(StopReason::Zeno { t_s: tc });
                        self.done = true;
                        return false;
                    }
                    if res.signals.resets_s.len() >= self.max_resets {
                        self.stopped = Some(StopReason::Chattering {
                            resets: res.signals.resets_s.len(),
                            t_s: tc,
                            limit: self.max_resets,
                        });
                        self.done = true;
                        return false;
                    }
                }
                // Keep the post-crossing sign (docs/conventions.md): q evaluated right at the crossing is
                // rounding noise, and trusting it would make one crossing reset many times.
                self.s_prev = new_sign;
                self.crossings += 1;
                if self.crossings >= 20 * self.max_resets {
                    self.stopped = Some(StopReason::Crossings {
                        crossings: self.crossings,
                        t_s: tc,
                    });
                    self.done = true;
                    return false;
                }
                std::mem::swap(&mut self.z, &mut self.zc);
                self.q_a = self.kit.q_at(&self.z);
                self.dq_a = self.kit.dq_at(&self.z);
                self.e_a = self.kit.e_at(&self.z);
                self.anchor = tc;
                self.k = 0;
            }
        }
        true
    }

    /// The exact steady-state metrics of a finished run that did not stop.
    pub fn steady(&self, resets: &[f64]) -> Option<SteadyState> {
        if self.stopped.is_some() {
            return None;
        }
        self.acc.as_ref().map(|a| a.finish(resets))
    }

    #[cfg(test)]
    pub fn fallbacks(&self) -> usize {
        self.acc.as_ref().map_or(0, |a| a.fallbacks)
    }
}
