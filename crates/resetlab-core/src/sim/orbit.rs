//! The open-loop element's periodic steady state under a sine, exactly.
//!
//! Under e = sin(ωt) the element's input crosses zero exactly at t = kπ/ω, so the periodic steady
//! state follows from the period map with two resets per period, solved as one linear system:
//! x₀⁺ = A_ρ(Φ A_ρ(Φ x₀⁺ + g) − g), Φ = e^{Aπ/ω}, g the forced response over a half period.
//! With a shaping filter C_s in the trigger path the trigger C_s v crosses zero at ωt = φ + kπ,
//! φ = −∠C_s(jω) (docs/conventions.md, "HOSIDF with a shaping filter"): the same map from
//! t₀ = φ/ω, with the sine generator started at (sin φ, cos φ) ([`open_loop_orbit_shaped`]).
//! Between resets the element and the sine generator form one autonomous linear system
//! ż = M z, z = [x; sin ωt; cos ωt], propagated by the matrix exponential — no time stepping.
//!
//! The harmonics of the output are Fourier integrals over the smooth segments between resets,
//! evaluated exactly: ∫₀^h e^{Kτ} dτ is the top-right block of exp([[K, I], [0, 0]] h) (Van Loan),
//! with K = M − jnωI. No FFT, which would converge only as O(1/N) across the jumps.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::element::ResetElement;
use crate::error::{positive, Error, Result};

/// The periodic steady state of the element under e = sin(ωt).
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicOrbit {
    /// ω (rad/s)
    pub w: f64,
    /// The reset phase in [0, π): resets at ωt = φ + kπ (0: at the zero crossings of e).
    pub phi: f64,
    /// The state just after the reset at t₀ = φ/ω (at t = 0, where e crosses zero upwards, for
    /// φ = 0).
    pub x0_plus: DVector<f64>,
}

/// Uniformly sampled signals over one period of the orbit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitSamples {
    pub t: Vec<f64>,
    pub e: Vec<f64>,
    pub u: Vec<f64>,
    /// The resetting state (x₂ for SOSRE/FOSRE) and its base-linear twin (A_ρ = I).
    pub x_reset: Vec<f64>,
    pub x_reset_linear: Vec<f64>,
    /// Reset instants (s) within the period.
    pub resets_s: Vec<f64>,
}

/// ż = M z for z = [x; s; c], s = sin ωt, c = cos ωt.
fn augmented(elem: &ResetElement, w: f64) -> DMatrix<f64> {
    let n = elem.order();
    let mut m = DMatrix::zeros(n + 2, n + 2);
    m.view_mut((0, 0), (n, n)).copy_from(&elem.sys.a);
    m.view_mut((0, n), (n, 1)).copy_from(&elem.sys.b);
    m[(n, n + 1)] = w;
    m[(n + 1, n)] = -w;
    m
}

/// The open-loop periodic orbit at ω (rad/s).
pub fn open_loop_orbit(elem: &ResetElement, w: f64) -> Result<PeriodicOrbit> {
    open_loop_orbit_shaped(elem, w, 0.0)
}

/// The open-loop periodic orbit at ω (rad/s) with resets at ωt = φ + kπ: the element driven by
/// v = sin ωt with a shaping filter C_s in the trigger path, φ = −∠C_s(jω)
/// ([`crate::hosidf::shaping_phase`]). φ is taken modulo π (the same resets).
pub fn open_loop_orbit_shaped(elem: &ResetElement, w: f64, phi: f64) -> Result<PeriodicOrbit> {
    positive("ω", w)?;
    crate::error::finite("reset phase φ", phi)?;
    let reset_phase = phi.rem_euclid(PI);
    let n = elem.order();
    let h = PI / w;
    let flow = (augmented(elem, w) * h).exp();
    let phi = flow.view((0, 0), (n, n)).into_owned();
    // Forced response over [t₀, t₀ + h) from x = 0, s = sin φ, c = cos φ.
    let (sin, cos) = reset_phase.sin_cos();
    let g: DVector<f64> =
        flow.view((0, n), (n, 1)).column(0) * sin + flow.view((0, n + 1), (n, 1)).column(0) * cos;
    let ar = &elem.a_rho;
    let lhs = DMatrix::identity(n, n) - ar * &phi * ar * &phi;
    let rhs = ar * &phi * ar * &g - ar * &g;
    let x0_plus = lhs.lu().solve(&rhs).ok_or_else(|| {
        Error::Infeasible(format!(
            "no unique periodic orbit at ω = {w} rad/s (I − (A_ρΦ)² is singular; Lemma 1 fails)"
        ))
    })?;
    Ok(PeriodicOrbit {
        w,
        phi: reset_phase,
        x0_plus,
    })
}

/// The segment start states z(t₀⁺) and z(t₀ + h⁺) (after the resets at t₀ = φ/ω and t₀ + h).
fn segment_starts(elem: &ResetElement, orbit: &PeriodicOrbit) -> [DVector<f64>; 2] {
    let n = elem.order();
    let w = orbit.w;
    let flow = (augmented(elem, w) * (PI / w)).exp();
    let mut z0 = DVector::zeros(n + 2);
    z0.rows_mut(0, n).copy_from(&orbit.x0_plus);
    let (sin, cos) = orbit.phi.sin_cos();
    z0[n] = sin;
    z0[n + 1] = cos;
    let zh = &flow * &z0;
    let mut z1 = zh.clone();
    let xr = &elem.a_rho * zh.rows(0, n);
    z1.rows_mut(0, n).copy_from(&xr);
    [z0, z1]
}

/// Output harmonics of the simulated orbit, with the convention of docs/conventions.md
/// (u = Σ |G_n| sin(nωt + ∠G_n), so G_n = b_n + j a_n = j·(2/T)∫u e^{−jnωt} dt).
pub fn orbit_harmonics(
    elem: &ResetElement,
    orbit: &PeriodicOrbit,
    ns: &[usize],
) -> Result<Vec<Complex64>> {
    let n = elem.order();
    let w = orbit.w;
    let h = PI / w;
    let t0 = orbit.phi / w;
    let m = augmented(elem, w);
    let starts = segment_starts(elem, orbit);
    // u = C x + D s
    let mut c_aug = DVector::<Complex64>::zeros(n + 2);
    for i in 0..n {
        c_aug[i] = Complex64::new(elem.sys.c[i], 0.0);
    }
    c_aug[n] = Complex64::new(elem.sys.d, 0.0);
    let dim = n + 2;
    let mut out = Vec::with_capacity(ns.len());
    for &order in ns {
        let nw = order as f64 * w;
        // Van Loan block: exp([[K, I], [0, 0]] h) has ∫₀^h e^{Kτ}dτ as its top-right block.
        let mut big = DMatrix::<Complex64>::zeros(2 * dim, 2 * dim);
        for i in 0..dim {
            for j in 0..dim {
                big[(i, j)] = Complex64::new(m[(i, j)], 0.0);
            }
            big[(i, i)] -= Complex64::new(0.0, nw);
            big[(i, dim + i)] = Complex64::new(1.0, 0.0);
        }
        let e = (big * Complex64::new(h, 0.0)).exp();
        let integral = e.view((0, dim), (dim, dim)).into_owned();
        let mut acc = Complex64::new(0.0, 0.0);
        for (k, z) in starts.iter().enumerate() {
            let zc = z.map(|x| Complex64::new(x, 0.0));
            let seg: Complex64 = (c_aug.transpose() * (&integral * zc))[0];
            // e^{−jnω t_k} for the segment starting at t_k = t₀ + k h.
            acc += seg * Complex64::from_polar(1.0, -nw * (t0 + k as f64 * h));
        }
        let c_n = acc * (2.0 / (2.0 * h));
        out.push(Complex64::new(0.0, 1.0) * c_n);
    }
    Ok(out)
}

/// `count` uniform samples over one period [0, 2π/ω) of the orbit, with the base-linear twin.
pub fn orbit_samples(
    elem: &ResetElement,
    orbit: &PeriodicOrbit,
    count: usize,
) -> Result<OrbitSamples> {
    if count < 2 {
        return Err(Error::Empty("sample count".into()));
    }
    let n = elem.order();
    let w = orbit.w;
    let h = PI / w;
    let m = augmented(elem, w);
    let r = elem.reset_state.unwrap_or(0);
    let t0 = orbit.phi / w;
    let starts = segment_starts(elem, orbit);
    // Base-linear steady state: x = Im[(jωI − A)⁻¹B e^{jωt}], the sinusoidal response.
    let lin = crate::lti::resolvent_apply(&elem.sys.a, Complex64::new(0.0, w), &elem.sys.b)
        .ok_or_else(|| Error::Infeasible("pole on the imaginary axis".into()))?;
    let dt = 2.0 * h / count as f64;
    let mut s = OrbitSamples {
        t: Vec::with_capacity(count),
        e: Vec::with_capacity(count),
        u: Vec::with_capacity(count),
        x_reset: Vec::with_capacity(count),
        x_reset_linear: Vec::with_capacity(count),
        resets_s: vec![t0, t0 + h],
    };
    // One exponential per step, applied sample after sample (an exponential per sample cost the
    // live dashboard most of its frame in the browser); each half period restarts from its
    // exact start, so the error is that of at most `count` products.
    let step = (&m * dt).exp();
    let mut seg_now = usize::MAX;
    let mut z = starts[0].clone();
    for k in 0..count {
        let t = k as f64 * dt;
        // Before t₀ the orbit is in the segment that starts at t₀ + h, one period earlier.
        let (seg, tau) = if t < t0 {
            (1, t - t0 + h)
        } else if t < t0 + h {
            (0, t - t0)
        } else {
            (1, t - t0 - h)
        };
        if seg != seg_now {
            seg_now = seg;
            z = (&m * tau).exp() * &starts[seg];
        } else {
            z = &step * &z;
        }
        let e = (w * t).sin();
        let x = z.rows(0, n);
        s.t.push(t);
        s.e.push(e);
        s.u.push((&elem.sys.c * x)[0] + elem.sys.d * e);
        s.x_reset.push(x[r]);
        s.x_reset_linear
            .push((lin[r] * Complex64::from_polar(1.0, w * t)).im);
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::crone::Crone;
    use crate::hosidf::harmonics_at;

    const HZ: f64 = crate::units::RAD_PER_HZ;

    fn elements() -> Vec<ResetElement> {
        vec![
            ResetElement::clegg(),
            ResetElement::fore(HZ * 10.0, 0.2).unwrap(),
            ResetElement::sore(HZ * 10.0, 1.0, 0.2).unwrap(),
            ResetElement::sosre(HZ * 2.0, 1.0, 0.2).unwrap(),
            ResetElement::fosre(
                HZ * 3.18,
                1.0,
                0.2,
                Crone::new(-0.1, HZ * 0.8, None, None).unwrap(),
            )
            .unwrap(),
        ]
    }

    #[test]
    fn simulated_harmonics_equal_closed_form_hosidf() {
        // Issue 3: harmonics 1, 3, 5 of the simulated periodic steady state vs the closed form,
        // ≤ 1e-8 relative to |G₁|, at ≥ 5 frequencies in 0.1 … 500 Hz.
        let mut worst: f64 = 0.0;
        for el in elements() {
            for &f in &[0.1, 0.7, 2.0, 7.0, 40.0, 500.0] {
                let w = HZ * f;
                let orbit = open_loop_orbit(&el, w).unwrap();
                let sim = orbit_harmonics(&el, &orbit, &[1, 3, 5]).unwrap();
                let cf = harmonics_at(&el, w, &[1, 3, 5]).unwrap();
                for (a, b) in sim.iter().zip(&cf) {
                    let err = (a - b).norm() / cf[0].norm();
                    worst = worst.max(err);
                    assert!(err < 1e-8, "{:?} f={f} Hz: {a} vs {b} ({err:e})", el.kind);
                }
            }
        }
        eprintln!("worst relative disagreement simulation vs HOSIDF: {worst:e}");
    }

    #[test]
    fn orbit_is_half_wave_antisymmetric_and_resets_at_crossings() {
        let el = &elements()[4];
        let w = HZ * 1.0;
        let orbit = open_loop_orbit(el, w).unwrap();
        let s = orbit_samples(el, &orbit, 400).unwrap();
        // u(t + T/2) = −u(t) for an odd periodic input.
        for k in 0..200 {
            assert!((s.u[k] + s.u[k + 200]).abs() < 1e-9 * (1.0 + s.u[k].abs()));
        }
        // Away from ω_lb the reset state jumps and departs from its base-linear twin …
        let gap = s
            .x_reset
            .iter()
            .zip(&s.x_reset_linear)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let scale = s.x_reset_linear.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(gap > 1e-2 * scale, "gap {gap} of {scale}");
    }

    #[test]
    fn at_w_lb_the_orbit_is_the_base_linear_response() {
        // Remark 1: SOSRE at ω_lb = ω_rα — the state is zero at the crossings, the reset does nothing.
        let el = ResetElement::sosre(HZ * 2.0, 1.0, 0.2).unwrap();
        let orbit = open_loop_orbit(&el, HZ * 2.0).unwrap();
        let s = orbit_samples(&el, &orbit, 256).unwrap();
        let scale = s.x_reset_linear.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in s.x_reset.iter().zip(&s.x_reset_linear) {
            assert!((a - b).abs() < 1e-10 * scale, "{a} vs {b}");
        }
    }
}
