//! Reset elements (paper eq:reset): ẋ = A x + B e while e ≠ 0, x⁺ = A_ρ x when e crosses zero,
//! u = C x + D e. The base-linear systems (A_ρ = I) of the FORE, SORE and SOSRE have unit DC gain
//! (the SOSRE with the output matrix C = [ω_rα², 0] of docs/conventions.md; the paper's [ω_rα, 0]
//! is a typo); the Clegg integrator and the GCI are 1/s; the FOSRE of eq:fosre has
//! 1/(2β/ω_rα + 1) at s = 0, as the paper writes it (test `named_elements_have_their_dc_gain`).

use std::any::Any;
use std::sync::{Arc, Mutex};

use nalgebra::{DMatrix, DVector, RowDVector};
use serde::{Deserialize, Serialize};

use crate::crone::Crone;
use crate::error::{beta as check_beta, frequency, gamma as check_gamma, Error, Result};
use crate::lti::StateSpace;

/// Which architecture an element has; decides the resetting state used by ψ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ElementKind {
    Clegg,
    Gci,
    /// Proportional-Clegg integrator: a proportional path beside a resetting integrator.
    Pci,
    Fore,
    Sore,
    Sosre,
    Fosre,
    General,
}

/// A validated reset element.
#[derive(Debug, Clone, PartialEq)]
pub struct ResetElement {
    pub kind: ElementKind,
    /// The base-linear system (A, B, C, D).
    pub sys: StateSpace,
    /// The reset matrix A_ρ.
    pub a_rho: DMatrix<f64>,
    /// The single resetting state (the x₂ of ψ), where the architecture has one.
    pub reset_state: Option<usize>,
    /// The CRONE approximation inside a FOSRE.
    pub crone: Option<Crone>,
    /// Parameters of the second-order and fractional elements (rad/s), for the exact ψ.
    pub w_ra: Option<f64>,
    pub beta: Option<f64>,
    /// The modal form, decomposed at its first use and then shared by ψ, the HOSIDF sweeps, the
    /// margins and the closed-loop prediction of this element (`hosidf::Modal::of`).
    pub(crate) modal: Memo,
}

/// Something derived from an element and kept with it, opaque here: the module that derives it
/// (`hosidf::Modal::of`) decides what it holds and when it is stale, so this layer names nothing
/// above it. Not part of what an element is: any two are equal, and a clone starts with what
/// the original holds.
#[derive(Default)]
pub(crate) struct Memo(Mutex<Option<Arc<dyn Any + Send + Sync>>>);

impl Memo {
    /// What is kept, if any (and if the lock is sound).
    pub(crate) fn get(&self) -> Option<Arc<dyn Any + Send + Sync>> {
        self.0.lock().ok().and_then(|g| g.clone())
    }

    /// Keep `value` in place of what was kept.
    pub(crate) fn set(&self, value: Arc<dyn Any + Send + Sync>) {
        if let Ok(mut g) = self.0.lock() {
            *g = Some(value);
        }
    }
}

impl Clone for Memo {
    fn clone(&self) -> Self {
        Self(Mutex::new(self.get()))
    }
}

impl PartialEq for Memo {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for Memo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Memo")
    }
}

/// Most states of a general reset element (its checks cost O(n³) per frequency).
pub const MAX_ELEMENT_STATES: usize = 40;

impl ResetElement {
    /// A general element (A, B, C, D, A_ρ), validated for dimensions and finite values.
    pub fn general(
        a: DMatrix<f64>,
        b: DVector<f64>,
        c: RowDVector<f64>,
        d: f64,
        a_rho: DMatrix<f64>,
    ) -> Result<Self> {
        let n = a.nrows();
        if n > MAX_ELEMENT_STATES {
            return Err(Error::Infeasible(format!(
                "a general reset element of {n} states is beyond the limit of {MAX_ELEMENT_STATES} (docs/conventions.md, \"Input limits\")"
            )));
        }
        let sys = StateSpace::new(a, b, c, d)?;
        if n == 0 {
            return Err(Error::Dimension(
                "a reset element needs at least one state".into(),
            ));
        }
        if a_rho.nrows() != n || a_rho.ncols() != n {
            return Err(Error::Dimension(format!(
                "A_ρ must be {n}×{n}, got {}×{}",
                a_rho.nrows(),
                a_rho.ncols()
            )));
        }
        if a_rho.iter().any(|x| !x.is_finite()) {
            return Err(Error::Infeasible(
                "A_ρ must contain only finite numbers".into(),
            ));
        }
        let reset_state = single_reset_state(&a_rho);
        Ok(Self {
            kind: ElementKind::General,
            sys,
            a_rho,
            reset_state,
            crone: None,
            w_ra: None,
            beta: None,
            modal: Default::default(),
        })
    }

    /// Clegg integrator: 1/s, reset to zero.
    pub fn clegg() -> Self {
        Self::integrator(ElementKind::Clegg, 0.0)
    }

    /// Generalised Clegg integrator: 1/s, x⁺ = γ x.
    pub fn gci(gamma: f64) -> Result<Self> {
        Ok(Self::integrator(ElementKind::Gci, check_gamma(gamma)?))
    }

    /// Proportional-Clegg integrator (PCI): 1 + ω_ri/s, the integrator's state reset by γ
    /// (x⁺ = γ x); the proportional path is the feedthrough D = 1, so it never jumps.
    pub fn pci(w_ri: f64, gamma: f64) -> Result<Self> {
        let mut el = Self::integrator(ElementKind::Pci, check_gamma(gamma)?);
        el.sys.c[0] = frequency("ω_ri", w_ri)?;
        el.sys.d = 1.0;
        Ok(el)
    }

    fn integrator(kind: ElementKind, gamma: f64) -> Self {
        Self {
            kind,
            sys: StateSpace {
                a: DMatrix::zeros(1, 1),
                b: DVector::from_element(1, 1.0),
                c: RowDVector::from_element(1, 1.0),
                d: 0.0,
            },
            a_rho: DMatrix::from_element(1, 1, gamma),
            reset_state: Some(0),
            crone: None,
            w_ra: None,
            beta: None,
            modal: Default::default(),
        }
    }

    /// FORE / GFORE: 1/(s/ω_rα + 1), x⁺ = γ x (eq:fore).
    pub fn fore(w_ra: f64, gamma: f64) -> Result<Self> {
        frequency("ω_rα", w_ra)?;
        check_gamma(gamma)?;
        Ok(Self {
            kind: ElementKind::Fore,
            sys: StateSpace::low_pass1(w_ra)?,
            a_rho: DMatrix::from_element(1, 1, gamma),
            reset_state: Some(0),
            crone: None,
            w_ra: Some(w_ra),
            beta: None,
            modal: Default::default(),
        })
    }

    fn second_order(w_ra: f64, beta: f64) -> Result<StateSpace> {
        frequency("ω_rα", w_ra)?;
        check_beta(beta)?;
        Ok(StateSpace {
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w_ra * w_ra, -2.0 * beta * w_ra]),
            b: DVector::from_column_slice(&[0.0, 1.0]),
            c: RowDVector::from_row_slice(&[w_ra * w_ra, 0.0]),
            d: 0.0,
        })
    }

    /// SORE: 1/((s/ω_rα)² + 2βs/ω_rα + 1), both states reset by γ (eq:sore).
    pub fn sore(w_ra: f64, beta: f64, gamma: f64) -> Result<Self> {
        let sys = Self::second_order(w_ra, beta)?;
        check_gamma(gamma)?;
        Ok(Self {
            kind: ElementKind::Sore,
            sys,
            a_rho: DMatrix::from_diagonal_element(2, 2, gamma),
            reset_state: None,
            crone: None,
            w_ra: Some(w_ra),
            beta: Some(beta),
            modal: Default::default(),
        })
    }

    /// SOSRE: same base-linear system as SORE, only x₂ (the velocity-like state) resets.
    pub fn sosre(w_ra: f64, beta: f64, gamma: f64) -> Result<Self> {
        let sys = Self::second_order(w_ra, beta)?;
        check_gamma(gamma)?;
        Ok(Self {
            kind: ElementKind::Sosre,
            sys,
            a_rho: DMatrix::from_diagonal(&DVector::from_column_slice(&[1.0, gamma])),
            reset_state: Some(1),
            crone: None,
            w_ra: Some(w_ra),
            beta: Some(beta),
            modal: Default::default(),
        })
    }

    /// FOSRE (eq:fosre_ss): x = [x₂; CRONE states], ẋ₂ = e − 2βω_rα x₂ − ω_rα² x₁ with
    /// x₁ = CRONE(x₂) ≈ (s/ω_l+1)^λ x₂, u = ω_rα² x₁, A_ρ = diag(γ, 1, …, 1).
    pub fn fosre(w_ra: f64, beta: f64, gamma: f64, crone: Crone) -> Result<Self> {
        frequency("ω_rα", w_ra)?;
        check_beta(beta)?;
        check_gamma(gamma)?;
        let cr = crone.state_space();
        let n = cr.order();
        let w2 = w_ra * w_ra;
        let mut a = DMatrix::zeros(n + 1, n + 1);
        a[(0, 0)] = -2.0 * beta * w_ra - w2 * cr.d;
        for j in 0..n {
            a[(0, j + 1)] = -w2 * cr.c[j];
            a[(j + 1, 0)] = cr.b[j];
        }
        a.view_mut((1, 1), (n, n)).copy_from(&cr.a);
        let mut b = DVector::zeros(n + 1);
        b[0] = 1.0;
        let mut c = RowDVector::zeros(n + 1);
        c[0] = w2 * cr.d;
        for j in 0..n {
            c[j + 1] = w2 * cr.c[j];
        }
        let mut rho = DVector::from_element(n + 1, 1.0);
        rho[0] = gamma;
        Ok(Self {
            kind: ElementKind::Fosre,
            sys: StateSpace { a, b, c, d: 0.0 },
            a_rho: DMatrix::from_diagonal(&rho),
            reset_state: Some(0),
            crone: Some(crone),
            w_ra: Some(w_ra),
            beta: Some(beta),
            modal: Default::default(),
        })
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.sys.order()
    }

    /// The element with A_ρ = I (no reset at all).
    pub fn base_linear(&self) -> &StateSpace {
        &self.sys
    }
}

/// The index of the only state whose reset differs from identity, if A_ρ is diagonal with exactly
/// one such state.
fn single_reset_state(a_rho: &DMatrix<f64>) -> Option<usize> {
    let n = a_rho.nrows();
    let mut found = None;
    for i in 0..n {
        for j in 0..n {
            if i != j && a_rho[(i, j)] != 0.0 {
                return None;
            }
        }
        if a_rho[(i, i)] != 1.0 {
            if found.is_some() {
                return None;
            }
            found = Some(i);
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;
    use std::f64::consts::PI;

    #[test]
    fn named_elements_have_their_dc_gain() {
        let elems = [
            ResetElement::fore(10.0, 0.2).unwrap(),
            ResetElement::sore(10.0, 0.7, 0.2).unwrap(),
            ResetElement::sosre(10.0, 1.0, 0.2).unwrap(),
        ];
        for e in &elems {
            let g = e.sys.eval(Complex64::new(0.0, 0.0));
            assert!((g - 1.0).norm() < 1e-12, "{:?}: DC gain {g}", e.kind);
        }
        // eq:fosre at s = 0: 1/(2β/ω_rα + 1) (the paper's form is not normalised to unit DC gain).
        let (w_ra, beta) = (2.0 * PI * 2.0, 1.0);
        let crone = Crone::new(-0.4, 2.0 * PI * 2.5, None, None).unwrap();
        let f = ResetElement::fosre(w_ra, beta, 0.2, crone).unwrap();
        let g = f.sys.eval(Complex64::new(0.0, 0.0));
        assert!((g - 1.0 / (2.0 * beta / w_ra + 1.0)).norm() < 1e-12);
    }

    #[test]
    fn fosre_base_linear_is_the_fractional_transfer_function() {
        // eq:fosre: 1/((s/ω_l+1)^(−λ)(s/ω_rα² + 2β/ω_rα) + 1), within the CRONE ripple.
        let (w_ra, beta, lambda, w_l) = (2.0 * PI * 3.18, 1.0, -0.1, 2.0 * PI * 0.8);
        let crone = Crone::new(lambda, w_l, None, None).unwrap();
        let e = ResetElement::fosre(w_ra, beta, 0.2, crone.clone()).unwrap();
        for k in 0..40 {
            let w = w_l * 10f64.powf(k as f64 / 13.0); // ω_l … 10³ ω_l, inside the band
            let s = Complex64::new(0.0, w);
            let f = Complex64::new(1.0, w / w_l).powf(-lambda);
            let exact = 1.0 / (f * (s / (w_ra * w_ra) + 2.0 * beta / w_ra) + 1.0);
            let ss = e.sys.eval(s);
            // The same expression with the CRONE factor is exact up to rounding.
            let fc = 1.0 / crone.eval(s);
            let crone_tf = 1.0 / (fc * (s / (w_ra * w_ra) + 2.0 * beta / w_ra) + 1.0);
            assert!((ss - crone_tf).norm() < 1e-12 * crone_tf.norm());
            assert!((ss.norm() / exact.norm() - 1.0).abs() < 0.03, "w={w}");
            assert!((ss.arg() - exact.arg()).abs().to_degrees() < 1.2, "w={w}");
        }
    }

    #[test]
    fn sosre_matches_second_order_transfer_function() {
        let (w, b) = (7.0, 0.6);
        let e = ResetElement::sosre(w, b, 0.0).unwrap();
        let s = Complex64::new(0.0, 3.3);
        let expect = 1.0 / ((s / w) * (s / w) + 2.0 * b * s / w + 1.0);
        assert!((e.sys.eval(s) - expect).norm() < 1e-13);
        assert_eq!(e.reset_state, Some(1));
    }

    #[test]
    fn invalid_elements_are_rejected() {
        assert!(ResetElement::gci(1.5).is_err());
        assert!(ResetElement::fore(0.0, 0.0).is_err());
        assert!(ResetElement::fore(1.0, f64::NAN).is_err());
        assert!(ResetElement::sosre(1.0, -0.1, 0.0).is_err());
        let a = DMatrix::from_element(2, 2, 1.0);
        let bad = ResetElement::general(
            a.clone(),
            DVector::zeros(2),
            RowDVector::zeros(2),
            0.0,
            DMatrix::identity(3, 3),
        );
        assert!(bad.is_err());
        let nan = ResetElement::general(
            DMatrix::from_element(1, 1, f64::NAN),
            DVector::zeros(1),
            RowDVector::zeros(1),
            0.0,
            DMatrix::identity(1, 1),
        );
        assert!(nan.is_err());
    }

    #[test]
    fn general_element_detects_its_resetting_state() {
        let e = ResetElement::general(
            DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 1.0, -2.0]),
            DVector::from_column_slice(&[1.0, 0.0]),
            RowDVector::from_row_slice(&[0.0, 2.0]),
            0.0,
            DMatrix::from_diagonal(&DVector::from_column_slice(&[1.0, 0.3])),
        )
        .unwrap();
        assert_eq!(e.reset_state, Some(1));
    }

    #[test]
    fn pci_is_a_proportional_path_beside_a_clegg_integrator() {
        use crate::hosidf::harmonics_at;
        use crate::sim::{open_loop_orbit, orbit_harmonics};
        let w_ri = 2.0 * PI * 10.0;
        for w in [2.0 * PI * 1.0, 2.0 * PI * 10.0, 2.0 * PI * 300.0] {
            // γ = 0: the Clegg DF (1/ω)(4/π − j) and its harmonics 4/(nπω), scaled by ω_ri, plus
            // the unit proportional path in the first harmonic only.
            let pci = ResetElement::pci(w_ri, 0.0).unwrap();
            let g = harmonics_at(&pci, w, &[1, 3, 5]).unwrap();
            let g1 = 1.0 + w_ri / w * Complex64::new(4.0 / PI, -1.0);
            assert!(
                (g[0] - g1).norm() < 1e-12 * g1.norm(),
                "{w}: {} vs {g1}",
                g[0]
            );
            for (k, n) in [(1, 3.0), (2, 5.0)] {
                let gn = w_ri * 4.0 / (n * PI * w);
                assert!((g[k] - gn).norm() < 1e-12 * gn, "{w}, n = {n}: {}", g[k]);
            }
            // The simulated periodic steady state has the same harmonics.
            let orbit = open_loop_orbit(&pci, w).unwrap();
            let sim = orbit_harmonics(&pci, &orbit, &[1, 3, 5]).unwrap();
            for (a, b) in sim.iter().zip(&g) {
                assert!((a - b).norm() < 1e-10 * g[0].norm(), "{w}: {a} vs {b}");
            }
            // A_ρ = I: the base-linear 1 + ω_ri/(jω), no harmonics.
            let lin = ResetElement::pci(w_ri, 1.0).unwrap();
            let g = harmonics_at(&lin, w, &[1, 3]).unwrap();
            let want = 1.0 + w_ri / Complex64::new(0.0, w);
            assert!((g[0] - want).norm() < 1e-12 * want.norm());
            assert!(g[1].norm() < 1e-12 * want.norm());
        }
        assert!(ResetElement::pci(-1.0, 0.0).is_err());
        assert!(ResetElement::pci(w_ri, 1.5).is_err());
    }
}
