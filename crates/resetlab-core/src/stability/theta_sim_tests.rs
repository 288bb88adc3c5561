//! Exact checks beside θ_N's claim (issue 25, item 5): where θ_N holds (a first-order reset
//! element, every sampled N(ω) in one open half-plane, a stable base-linear loop), the reset loop
//! with r ≡ 0 is asymptotically stable, so the exact hybrid simulation (`ResetLaw::Exact`) must
//! go to zero from *any* initial state. Each such preset is run from random unit-norm loop states.
//! The negative controls show that the convergence check can fail: toolbox-cglp with ten times its
//! gain and gci, whose base-linear loops are unstable, diverge. Both meet the angle condition
//! (arcs 158.38° and 179.94°): only the base-linear presumption (`with_base_linear`) keeps their
//! verdict at "not proven", and clegg, in the same case, converges: the angles alone decide
//! nothing.
//!
//! The numbers. τ = 1/min|Re λ| over the base-linear closed loop's poles λ (A_ρ = I) is its
//! slowest time constant; a run lasts [`HORIZON_TAU`] τ, is cut into [`WINDOWS`] equal windows,
//! and each recorded signal s (e, the plant input u, y, the element output u_R and its state x_R)
//! gives an envelope env_k(s) = max |s| over window k. Converged means, for every signal: the
//! last window's envelope is below [`DECAY`] times the first's, and the envelope falls strictly
//! at the quarter points (windows W/4 > W/2 > 3W/4 > last). A base-linear loop would fall by
//! e^−HORIZON_TAU over the run; the measured decay rate of the reset loop (the log of the envelope
//! over the second half, per second, in units of 1/τ) is printed beside it.

use nalgebra::DVector;

use super::ThetaVerdict;
use crate::catalogue::FactorSpec;
use crate::design::BuiltDesign;
use crate::presets::{names, preset};
use crate::sim::{Hybrid, Reference, ResetLaw, SimJob, SimOptions, SimResult, StopReason};

/// The run's length in slowest base-linear time constants.
const HORIZON_TAU: f64 = 40.0;
/// Windows the run is cut into for the envelopes.
const WINDOWS: usize = 20;
/// The last window's envelope over the first's that counts as converged.
const DECAY: f64 = 1e-6;
/// Random initial states per preset.
const STARTS: usize = 5;

/// SplitMix64 (Steele, Lea, Flood 2014): a small deterministic generator for the initial states.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on (0, 1].
    fn unit(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A standard normal (Box–Muller).
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.unit(), self.unit());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }

    /// A direction uniform on the unit sphere of R^n.
    fn direction(&mut self, n: usize) -> DVector<f64> {
        let v = DVector::from_fn(n, |_, _| self.normal());
        let norm = v.norm();
        v / norm
    }
}

/// The slowest time constant of the base-linear closed loop (s), and whether that loop is stable.
fn slowest_tau(b: &BuiltDesign) -> (f64, bool) {
    let cl = b.closed_loop().unwrap();
    let poles = crate::lti::eigenvalues(&cl.a).unwrap();
    let stable = poles.iter().all(|p| p.re < 0.0);
    let sigma = poles
        .iter()
        .map(|p| p.re.abs())
        .fold(f64::INFINITY, f64::min);
    (1.0 / sigma, stable)
}

/// A run with r ≡ 0 (a step of height 0: no generator state, so z is the loop state alone) from
/// the loop state `x0`, under `law`, for `t_end` seconds, with the closed-loop run's step
/// (SimJob::closed_loop: 1/(200 f_c)).
fn run_from(b: &BuiltDesign, x0: &DVector<f64>, law: ResetLaw, t_end: f64) -> SimResult {
    let mut opts = SimOptions::new(Reference::step(0.0).unwrap(), t_end, law);
    opts.samples = 4001;
    opts.max_resets = 1_000_000;
    let cl = b.closed_loop().unwrap();
    let mut h = Hybrid::closed_loop(&cl, b.element.as_ref(), &opts.reference).unwrap();
    assert_eq!(h.z0.len(), h.n_x, "r ≡ 0 adds no generator state");
    assert_eq!(h.z0.norm(), 0.0, "a step of height 0 starts from rest");
    h.z0.copy_from(x0);
    let step = 1.0 / (200.0 * crate::units::rad_s_to_hz(b.w_c));
    SimJob::from_hybrid(&h, &opts, step)
        .unwrap()
        .finish()
        .unwrap()
}

/// What a run shows: the envelopes' decay per signal and whether it converged.
struct Decay {
    /// Over every signal: the largest last-window / first-window envelope ratio.
    worst_ratio: f64,
    /// Over every signal: the slowest decay rate over the second half, in units of 1/τ.
    slowest_rate_tau: f64,
    /// The envelopes fell strictly at the quarter points, for every signal.
    decreasing: bool,
    resets: usize,
    stopped: Option<StopReason>,
}

impl Decay {
    fn converged(&self) -> bool {
        self.stopped.is_none() && self.decreasing && self.worst_ratio < DECAY
    }
}

/// The envelopes over the time the samples cover: the whole run, or up to where it stopped (an
/// unstable run then shows its growth, a ratio above 1).
fn decay(res: &SimResult, tau: f64) -> Decay {
    let s = &res.signals;
    let signals = [&s.e, &s.u, &s.y, &s.u_r, &s.x_reset];
    let t_end = *s.t.last().unwrap();
    let window = |t: f64| ((t / t_end * WINDOWS as f64) as usize).min(WINDOWS - 1);
    let mut worst_ratio = 0.0f64;
    let mut slowest_rate_tau = f64::INFINITY;
    let mut decreasing = true;
    for sig in signals.into_iter().filter(|v| !v.is_empty()) {
        let mut env = [0.0f64; WINDOWS];
        for (&t, &v) in s.t.iter().zip(sig) {
            let k = window(t);
            env[k] = env[k].max(v.abs());
        }
        if env[0] == 0.0 {
            continue; // this signal does not see the initial state
        }
        let last = WINDOWS - 1;
        worst_ratio = worst_ratio.max(env[last] / env[0]);
        let half = WINDOWS / 2;
        let rate = (env[half] / env[last]).ln() / ((last - half) as f64 * t_end / WINDOWS as f64);
        slowest_rate_tau = slowest_rate_tau.min(rate * tau);
        let q = [WINDOWS / 4, half, 3 * WINDOWS / 4, last];
        decreasing &= q.windows(2).all(|p| env[p[1]] < env[p[0]]);
    }
    Decay {
        worst_ratio,
        slowest_rate_tau,
        decreasing,
        resets: s.resets_s.len(),
        stopped: res.stopped.clone(),
    }
}

/// The runs of one loop from [`STARTS`] random unit-norm states under the exact law.
fn runs(name: &str, b: &BuiltDesign, seed: u64) -> Vec<Decay> {
    let (tau, _) = slowest_tau(b);
    let t_end = HORIZON_TAU * tau;
    let n = b.closed_loop().unwrap().a.nrows();
    let mut rng = SplitMix(seed);
    (0..STARTS)
        .map(|k| {
            let x0 = rng.direction(n);
            let d = decay(&run_from(b, &x0, ResetLaw::Exact, t_end), tau);
            eprintln!(
                "  {name} start {k}: last/first envelope {:.2e}, decay rate {:.3}/τ over the second half, {} resets, stopped: {}",
                d.worst_ratio,
                d.slowest_rate_tau,
                d.resets,
                d.stopped.as_ref().map_or("no".to_string(), |s| s.to_string())
            );
            d
        })
        .collect()
}

#[test]
fn where_theta_n_holds_the_exact_simulation_converges_from_random_states() {
    let mut held = Vec::new();
    for (i, name) in names().enumerate() {
        let b = preset(name).unwrap().build().unwrap();
        let (tau, stable) = slowest_tau(&b);
        let r = b.theta_n().unwrap().with_base_linear(Some(stable));
        eprintln!(
            "{name}: θ_N {} (base-linear stable: {stable}, τ = {tau:.4e} s)",
            r.verdict.label()
        );
        if r.verdict != ThetaVerdict::Holds {
            continue;
        }
        assert_eq!(b.element.as_ref().unwrap().order(), 1, "{name}");
        for (k, d) in runs(name, &b, 0x7E7A_0000 + i as u64).iter().enumerate() {
            assert!(
                d.converged(),
                "{name} start {k}: θ_N holds but the exact run does not converge: last/first {:e}, decreasing {}, stopped {:?}",
                d.worst_ratio,
                d.decreasing,
                d.stopped
            );
        }
        held.push(name);
    }
    eprintln!("θ_N holds for {held:?}");
    assert!(held.len() >= 2, "θ_N holds for too few presets: {held:?}");
}

#[test]
fn a_loop_with_ten_times_the_gain_is_not_held_and_does_not_converge() {
    // toolbox-cglp with a gain of 10 in front of C_pos: the crossover moves up a decade past the
    // 0.5 ms delay, and the base-linear loop is unstable (poles at 779 ± 2231j rad/s). The angle
    // condition still holds (arc 158.38°): the verdict is "not proven" only by the base-linear
    // presumption. Every run grows past the growth guard (10⁹ × its initial size) within ~10 ms.
    let mut d = preset("toolbox-cglp").unwrap();
    let pos = d.loop_.as_mut().unwrap().c_pos.as_mut().unwrap();
    pos.factors.insert(0, FactorSpec::Gain { k: 10.0 });
    let b = d.build().unwrap();
    let (_, stable) = slowest_tau(&b);
    assert!(
        !stable,
        "the raised gain should destabilise the base-linear loop"
    );
    let r = b.theta_n().unwrap();
    assert_eq!(r.verdict, ThetaVerdict::Holds, "{}", r.reason);
    eprintln!(
        "toolbox-cglp ×10: θ_N angles alone {} (arc {:.2}°), base-linear loop unstable",
        r.verdict.label(),
        r.summary.as_ref().unwrap().arc_deg
    );
    let r = r.with_base_linear(Some(stable));
    assert_ne!(r.verdict, ThetaVerdict::Holds, "{}", r.reason);
    // τ of an unstable loop is still 1/min|Re λ|: the run is as long as for a stable one.
    for (k, d) in runs("toolbox-cglp ×10", &b, 0xBAD).iter().enumerate() {
        assert!(!d.converged(), "start {k}: the negative control converged");
        assert!(
            d.worst_ratio > 1.0,
            "start {k}: no growth, {:e}",
            d.worst_ratio
        );
        assert!(
            d.stopped.as_ref().is_some_and(StopReason::is_unstable),
            "start {k}: {:?}",
            d.stopped
        );
    }
}

#[test]
fn without_a_stable_base_linear_loop_the_angles_alone_decide_nothing() {
    // clegg and gci: the angle condition holds (arcs 179.95° and 179.94°), but the base-linear
    // loop is unstable, which θ_N presumes, so the verdict is "not proven". The exact runs show
    // why neither answer could be given: gci's state grows past the growth guard within a few
    // τ, while clegg's resets hold the loop and it decays at about 0.9/τ (the run then ends as
    // "unstable base-linear loop, bounded", the engine's word for it).
    for (name, seed) in [("clegg", 0xC1E6), ("gci", 0x6C1)] {
        let b = preset(name).unwrap().build().unwrap();
        let (_, stable) = slowest_tau(&b);
        assert!(!stable, "{name}");
        let r = b.theta_n().unwrap();
        assert_eq!(r.verdict, ThetaVerdict::Holds, "{name}: {}", r.reason);
        let r = r.with_base_linear(Some(stable));
        assert_eq!(r.verdict, ThetaVerdict::NotProven, "{name}");
        eprintln!(
            "{name}: θ_N angles hold, base-linear loop unstable: {}",
            r.verdict.label()
        );
        for (k, d) in runs(name, &b, seed).iter().enumerate() {
            assert!(
                !d.converged(),
                "{name} start {k}: a run of an unstable base-linear loop must say so"
            );
            if name == "gci" {
                assert!(
                    matches!(d.stopped, Some(StopReason::Unstable { .. })),
                    "{name} start {k}: {:?}",
                    d.stopped
                );
                assert!(d.worst_ratio > 1.0, "{name} start {k}: {:e}", d.worst_ratio);
            } else {
                assert!(
                    matches!(d.stopped, Some(StopReason::UnstableBaseLinear { .. })),
                    "{name} start {k}: {:?}",
                    d.stopped
                );
                assert!(
                    d.decreasing && d.worst_ratio < DECAY,
                    "{name} start {k}: {:e}",
                    d.worst_ratio
                );
            }
        }
    }
}
