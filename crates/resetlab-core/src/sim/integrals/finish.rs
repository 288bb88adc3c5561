//! The end of the metrics: the states recorded at the period boundaries of the window (for the
//! periodicity test) and the steady state assembled from the running sums and the reset instants.

use num_complex::Complex64;

use super::{Integrals, Scratch, Window};
use crate::sim::flow::Flow;
use crate::sim::SteadyState;

impl Integrals {
    /// Record the states at the period boundaries inside [a, a + len] of a piece from `z` at a.
    pub fn boundaries(&mut self, flow: &Flow, sc: &mut Scratch, z: &[f64], a: f64, len: f64) {
        let Window { t0, period, .. } = self.window;
        let b = a + len;
        // Boundaries are met in time order: nothing to do before the next unrecorded one.
        if self.next_boundary >= self.boundary.len() || t0 + self.next_boundary as f64 * period > b
        {
            return;
        }
        // From the next unrecorded boundary on, every one this piece reaches. One that fell between
        // the previous piece's end and this piece's start (the two are the same instant, rounded
        // apart on a long run) is this piece's start.
        let mut k = self.next_boundary;
        while k < self.boundary.len() {
            let tk = t0 + k as f64 * period;
            if tk > b {
                break;
            }
            // Earlier than this piece only by rounding: every piece passes through here.
            debug_assert!(
                a - tk <= 1e-9 * period.max(a.abs()),
                "boundary {tk} before {a}"
            );
            let mut zk = flow.buffer();
            flow.advance(z, (tk - a).max(0.0), &mut zk, &mut sc.d);
            zk.truncate(self.n);
            self.boundary[k] = Some(zk);
            k += 1;
        }
        self.next_boundary = k;
    }

    /// The metrics, given every reset instant of the run.
    pub fn finish(&self, resets: &[f64]) -> SteadyState {
        let Window {
            t0,
            t1,
            period,
            periods,
        } = self.window;
        let span = t1 - t0;
        // A reset on a window boundary (the open loop's e = sin ωt crosses zero exactly there) is
        // located to rounding on either side of it: count the window shifted back by 10⁻⁹ T so it
        // is counted once, at the start.
        let eps = 1e-9 * period;
        let resets_in = resets
            .iter()
            .filter(|&&t| t >= t0 - eps && t < t1 - eps)
            .count();
        let harmonics: Vec<Complex64> = self
            .coeff
            .iter()
            .map(|c| c * Complex64::new(0.0, 2.0 / span))
            .collect();
        SteadyState {
            rms: (self.e2.max(0.0) / span).sqrt(),
            iae_per_period: self.abs / periods as f64,
            max_abs: self.max_abs,
            resets_per_period: resets_in as f64 / periods as f64,
            periodic: self.periodic(),
            periods_used: periods,
            window_start_s: t0,
            period_s: period,
            harmonics,
        }
    }

    /// The state repeats from one period boundary to the next to 10⁻⁶ of its size.
    fn periodic(&self) -> bool {
        let states: Vec<&Vec<f64>> = self.boundary.iter().flatten().collect();
        if states.len() < 2 || states.len() != self.boundary.len() {
            return false;
        }
        let amax = |z: &[f64]| z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = states.iter().map(|z| amax(z)).fold(0.0, f64::max);
        states.windows(2).all(|p| {
            let d = p[1]
                .iter()
                .zip(p[0])
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            d <= 1e-6 * scale + 1e-300
        })
    }
}
