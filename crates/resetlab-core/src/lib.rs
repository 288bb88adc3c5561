//! resetlab-core: the numerics of reset control after the paper *Fractional-Order Single State
//! Reset Element* (FOSRE). Pure computation: no UI, no I/O, no panics on user input. Internally
//! rad/s and seconds; Hz appears only in the serde design types ([`design`], [`presets`]), named
//! `*_hz`, and [`units`] converts at the edges.
//!
//! The conventions (signs, harmonics, the CRONE defaults, the k_p and α rules, the reset laws)
//! and the places where resetlab departs from the paper are written up in `docs/conventions.md`
//! of the repository.
//!
//! # Map
//!
//! - [`element`]: the reset elements (Clegg, GCI, FORE, SORE, SOSRE, FOSRE, general);
//!   [`crone`]: the CRONE approximation inside a FOSRE; [`lti`]: state spaces, the loop's blocks
//!   and transfer functions typed as text ([`lti::parse_tf`]).
//! - [`hosidf`]: higher-order sinusoidal-input describing functions (also with a shaping filter
//!   in the trigger path); [`psi`]: ψ(ω) and ω_lb.
//! - [`design`] and [`presets`]: a whole loop (element, CgLp lead, PID, plant) as serde data, and
//!   its realisation with the k_p and α rules and the phase margins; [`catalogue`] (kept in
//!   `design`): every element kind, design parameter and block factor with its parameters.
//! - [`stability`]: Lemma 1 and the H_β condition; [`closed_loop`]: the loop as one state space.
//! - [`sim`]: the exact hybrid time simulation under the reset laws (resetting on e, or in open
//!   loop on a shaped trigger C_s r); [`paper`]: the paper's tables.
//! - [`units`] and [`solve`]: unit conversions and grids; the scalar solvers (bisection, bracketed
//!   Newton, secant, golden section) that every root and optimum search of the core calls.
//! - [`tune`]: the paper's tuning guideline (Sec. 5); [`hosisf`]: the closed-loop frequency
//!   analysis (HOSISFs, pseudo-sensitivity), beyond the paper.
//! - [`palette`]: the colours and line styles of every view (plain numbers; no UI here).
//! - [`frf`]: measured frequency-response data of a plant (CSV in and out, interpolation in log
//!   frequency, the harmonics it can predict); [`fit`]: a rational model of such data by vector
//!   fitting, as a real state space and as zeros, poles and gain.
//! - [`map`]: the tuning landscape, any scalar result over any two parameters, resumable and
//!   refined coarse to fine, on every core natively.
//!
//! # Examples
//!
//! Each example checks the core against a result obtained another way.
//!
//! A design from a preset. The k_p rule makes the first-harmonic open loop cross 1 at ω_c; for the
//! PID preset that is k_p = 1/|rest of L(jω_c)|, written out here block by block
//! (PI, tamed derivative, low-pass, plant of Table tab:params and eq:plant):
//!
//! ```
//! use resetlab_core::{presets::preset, units::hz_to_rad_s, Complex64};
//! # fn main() -> resetlab_core::Result<()> {
//! let pid = preset("set1-pid")?.build()?;
//! let s = Complex64::new(0.0, hz_to_rad_s(150.0));
//! let [w_i, w_d, w_t, w_f] = [15.0, 32.0, 705.0, 1500.0].map(hz_to_rad_s);
//! let rest = (1.0 + w_i / s) * (s / w_d + 1.0) / (s / w_t + 1.0)
//!     / ((s / w_f) * (s / w_f) + 2.0 * s / w_f + 1.0)
//!     * 3.038e4 / (s * s + 0.7413 * s + 243.3);
//! assert!((pid.kp * rest.norm() - 1.0).abs() < 1e-9);
//! let m = pid.margins()?;
//! assert!((m.crossover_hz - 150.0).abs() < 1e-6);
//! // A linear loop: the DF margin is the linear one, 180° + ∠L(jω_c).
//! let pm = 180.0 + (pid.kp * rest).arg().to_degrees();
//! assert!((m.phase_margin_deg - pm).abs() < 1e-6);
//! # Ok(())
//! # }
//! ```
//!
//! The HOSIDF of the Clegg integrator is known in closed form: G₁ = (1/ω)(4/π − j), so
//! |G₁| = 1.6190/ω and ∠G₁ = −38.146°, and G_n = 4/(nπω) for odd n:
//!
//! ```
//! use resetlab_core::{element::ResetElement, hosidf::harmonics_at};
//! use std::f64::consts::PI;
//! # fn main() -> resetlab_core::Result<()> {
//! let w = 2.0 * PI * 5.0;
//! let g = harmonics_at(&ResetElement::clegg(), w, &[1, 2, 3])?;
//! assert!((g[0].norm() * w - 1.6190).abs() < 1e-4);
//! assert!((g[0].arg().to_degrees() + 38.146).abs() < 1e-3);
//! assert_eq!(g[1].norm(), 0.0); // even harmonics vanish
//! assert!((g[2].re - 4.0 / (3.0 * PI * w)).abs() < 1e-12 && g[2].im.abs() < 1e-12);
//! # Ok(())
//! # }
//! ```
//!
//! With a shaping filter C_s in the trigger path the Clegg integrator resets at ωt = φ + kπ,
//! φ = −∠C_s(jω): its output is −cos(ωt)/ω plus cos φ/ω times a square wave switching there, so
//! H_n = 4 cos φ e^{−jnφ}/(nπω) for odd n ≥ 3 (here C_s is a lead typed as text):
//!
//! ```
//! use resetlab_core::{element::ResetElement, lti::StateSpace, Complex64};
//! use resetlab_core::hosidf::{harmonics_at_shaped, shaping_phase};
//! use std::f64::consts::PI;
//! # fn main() -> resetlab_core::Result<()> {
//! let cs = StateSpace::from_text("(s/10 + 1)/(s/100 + 1)")?;
//! let w = 20.0;
//! let phi = shaping_phase(cs.freq_response(w))?;
//! let h3 = harmonics_at_shaped(&ResetElement::clegg(), w, phi, &[3])?[0];
//! let want = Complex64::from_polar(4.0 * phi.cos() / (3.0 * PI * w), -3.0 * phi);
//! assert!((h3 - want).norm() < 1e-14);
//! # Ok(())
//! # }
//! ```
//!
//! ψ and ω_lb. For a SOSRE X₂/E = s/(s² + 2βω_rα s + ω_rα²), so ψ = 0 at ω_lb = ω_rα. For a FOSRE the
//! closed-form inverse of eq:w_lb gives the ω_rα that puts ω_lb where asked; the exact fractional
//! X₂/E = 1/(jω + 2βω_rα + ω_rα²(jω/ω_l + 1)^λ), written out here, is then real there:
//!
//! ```
//! use resetlab_core::crone::Crone;
//! use resetlab_core::element::ResetElement;
//! use resetlab_core::psi::{psi, w_lb_roots, w_ra_for_w_lb, PsiMethod, ROOT_RANGE};
//! use resetlab_core::{units::hz_to_rad_s, Complex64};
//! # fn main() -> resetlab_core::Result<()> {
//! let w_ra = hz_to_rad_s(2.0);
//! let sosre = ResetElement::sosre(w_ra, 1.0, 0.2)?;
//! let roots = w_lb_roots(&sosre, PsiMethod::Exact, ROOT_RANGE.0, ROOT_RANGE.1)?;
//! assert_eq!(roots.len(), 1);
//! assert!((roots[0] / w_ra - 1.0).abs() < 1e-12);
//!
//! let (w_lb, lambda, w_l, beta) = (hz_to_rad_s(2.0), -0.4, hz_to_rad_s(2.5), 1.0);
//! let w_ra = w_ra_for_w_lb(w_lb, lambda, w_l)?;
//! let x2 = 1.0
//!     / (Complex64::new(2.0 * beta * w_ra, w_lb)
//!         + w_ra * w_ra * Complex64::new(1.0, w_lb / w_l).powf(lambda));
//! assert!(x2.re > 0.0 && x2.im.abs() < 1e-12 * x2.norm());
//! let fosre = ResetElement::fosre(w_ra, beta, 0.2, Crone::new(lambda, w_l, None, None)?)?;
//! assert!(psi(&fosre, w_lb, PsiMethod::Exact)?.abs() < 1e-12);
//! # Ok(())
//! # }
//! ```
//!
//! Simulation. The element alone under r = sin(2π·1.3 t) resets at the zero crossings of r,
//! t = k/2.6 s; a linear loop (the PID) has the steady-state RMS error |S(jω)|/√2 with
//! S = 1/(1 + L) of its base-linear loop:
//!
//! ```
//! use resetlab_core::element::ResetElement;
//! use resetlab_core::presets::preset;
//! use resetlab_core::sim::{simulate_closed_loop, simulate_open_loop, Reference, ResetLaw, SimOptions};
//! use resetlab_core::units::hz_to_rad_s;
//! # fn main() -> resetlab_core::Result<()> {
//! let fore = ResetElement::fore(hz_to_rad_s(5.0), 0.2)?;
//! let opts = SimOptions::new(Reference::sine(1.0, hz_to_rad_s(1.3))?, 2.0, ResetLaw::Exact);
//! let run = simulate_open_loop(&fore, &opts)?;
//! assert_eq!(run.signals.resets_s.len(), 5);
//! for (k, t) in run.signals.resets_s.iter().enumerate() {
//!     assert!((t - (k + 1) as f64 / 2.6).abs() < 1e-9);
//! }
//!
//! let pid = preset("set1-pid")?.build()?;
//! let w = hz_to_rad_s(2.0);
//! let opts = SimOptions::new(Reference::sine(1.0, w)?, 2.0, ResetLaw::Exact);
//! let ss = simulate_closed_loop(&pid, &opts)?.steady_state.expect("a steady state");
//! let l = pid.l1(w, true)?;
//! let expect = (1.0 / (1.0 + l)).norm() / 2f64.sqrt();
//! assert!((ss.rms / expect - 1.0).abs() < 1e-9);
//! # Ok(())
//! # }
//! ```
//!
//! Stability checks. Lemma 1 for a FORE: ρ(A_ρ e^{Aδ}) = |γ| e^{−ω_r δ}, largest at the smallest δ.
//! H_β for a Clegg integrator in a loop with 1/(s + 1): H_β(s) = (β + s + 1)/(s² + s + 1) is
//! strictly positive real exactly for β ∈ (−1, 0). A SORE resets two states, where H_β is an LMI
//! in β and P_ρ: a search finds a certificate or reports "not checked" with the best margin (the
//! SORE preset's loop: none found, and said so).
//!
//! ```
//! use resetlab_core::closed_loop::close_loop;
//! use resetlab_core::element::ResetElement;
//! use resetlab_core::lti::StateSpace;
//! use resetlab_core::presets::preset;
//! use resetlab_core::stability::{h_beta, lemma1, Verdict};
//! # fn main() -> resetlab_core::Result<()> {
//! let l1 = lemma1(&ResetElement::fore(10.0, 0.5)?)?;
//! assert!(l1.holds);
//! assert!((l1.max_spectral_radius - 0.5 * (-10.0 * l1.delta_range_s.0).exp()).abs() < 1e-12);
//!
//! let clegg = ResetElement::clegg();
//! let plant = StateSpace::from_num_den(&[1.0], &[1.0, 1.0])?;
//! let cl = close_loop(Some(&clegg.sys), &StateSpace::gain(1.0), &plant)?;
//! let hb = h_beta(&cl, 0)?;
//! assert_eq!(hb.verdict, Verdict::Holds);
//! let (lo, hi) = hb.beta_interval.expect("an interval");
//! assert!((lo + 1.0).abs() < 1e-12 && hi.abs() < 1e-12);
//!
//! let sore = preset("sore")?.build()?;
//! assert_eq!(sore.h_beta()?.verdict, Verdict::NotChecked);
//! # Ok(())
//! # }
//! ```
//!
//! Closed-loop analysis (the HOSISFs of van Eijk, Kostić and HosseinNia, beyond the paper). At the
//! SOSRE's ω_lb the reset does nothing in steady state, so the predicted error is the base-linear
//! one, |1/(1 + L_bl)|, with no higher harmonics and two crossings per period — and the exact
//! simulation under the literal law agrees:
//!
//! ```
//! use resetlab_core::presets::preset;
//! use resetlab_core::sim::{simulate_closed_loop, Reference, ResetLaw, SimOptions};
//! use resetlab_core::units::hz_to_rad_s;
//! # fn main() -> resetlab_core::Result<()> {
//! let b = preset("set1-sosre")?.build()?;
//! let w = hz_to_rad_s(2.0);
//! let p = b.closed_loop_hosisf(&[w], 15)?;
//! let s_bl = (1.0 / (1.0 + b.l1(w, true)?)).norm();
//! assert!((p.df_sensitivity_abs[0] / s_bl - 1.0).abs() < 1e-9);
//! assert!((p.pseudo_sensitivity[0] / s_bl - 1.0).abs() < 1e-9);
//! assert!(p.sigma2_percent[0] < 1e-6);
//! assert_eq!(p.predicted_crossings_per_period[0], 2);
//! let opts = SimOptions::new(Reference::sine(1.0, w)?, 3.0, ResetLaw::Exact);
//! let ss = simulate_closed_loop(&b, &opts)?.steady_state.expect("a steady state");
//! assert_eq!(ss.resets_per_period, 2.0);
//! assert!((ss.rms / p.predicted_rms[0] - 1.0).abs() < 1e-6);
//! # Ok(())
//! # }
//! ```
//!
//! Tuning (Sec. 5): a FOSRE CgLp for ω_lb = 2 Hz, crossover 150 Hz and 45° phase margin, checked
//! on the rebuilt design with ψ and the margins:
//!
//! ```
//! use resetlab_core::presets::preset;
//! use resetlab_core::psi::{psi, PsiMethod};
//! use resetlab_core::tune::{tune, TuneRequest, PSI_C_LIMIT_DEG};
//! use resetlab_core::units::hz_to_rad_s;
//! # fn main() -> resetlab_core::Result<()> {
//! let req = TuneRequest { w_lb_hz: 2.0, w_c_hz: 150.0, pm_deg: 45.0 };
//! let (design, _report) = tune(preset("set1-fosre")?, req)?;
//! let built = design.build()?;
//! let el = built.element.as_ref().expect("a FOSRE");
//! assert!(psi(el, hz_to_rad_s(2.0), PsiMethod::Exact)?.abs() < 1e-9);
//! assert!(psi(el, hz_to_rad_s(150.0), PsiMethod::Exact)?.to_degrees() < PSI_C_LIMIT_DEG);
//! assert!((built.margins()?.phase_margin_deg - 45.0).abs() < 0.5);
//! # Ok(())
//! # }
//! ```

pub mod crone;
pub mod element;
pub mod error;
pub mod hosidf;
pub mod hosisf;
pub mod lti;

pub use error::{DataPlace, Error, Param, Result, Work};
pub use num_complex::Complex64;
pub mod closed_loop;
pub mod design;
pub mod fit;
pub mod frf;
pub mod map;
pub mod palette;
pub use design::catalogue;
pub mod paper;
pub mod presets;
pub mod psi;
pub mod sim;
pub mod solve;
pub mod stability;
pub mod tune;
pub mod units;
