//! Designs: the serde schema shared by the app and the CLI (frequencies in Hz, named `*_hz`), and
//! their realisation in rad/s as the loop of Fig. closed-loop:
//!
//! r → e → [reset element R → lead D(s) → 2nd-order low-pass] (the CgLp) → k_p(1 + ω_i/s)
//!   → tamed derivative (s/ω_d+1)/(s/ω_t+1) → plant G(s) → y.
//!
//! A PID is the same chain without R and D. One job per file:
//!
//! - `schema`: [`Design`] and its parts, plain serde data;
//! - `overrides`: [`Override`], the CLI flags and app sliders applied to a design in order;
//! - `build`: [`Design::build`] realises everything in rad/s as a [`BuiltDesign`], whose linear
//!   tail after the element (lead, PI, tamed derivative, plant) is realised once, block by block
//!   with k_p = 1, and evaluated as the product of those blocks (the series connection);
//!   [`Design::build_element_only`] realises the element alone, for the analyses that need nothing
//!   else;
//! - `lead`: the CgLp lead D(s) ([`Lead`], [`LeadKind`]);
//! - `rules`: the α and k_p rules of docs/conventions.md (the paper leaves both open: k_p gives
//!   |L₁(jω_c)| = 1, α gives the CgLp unit first-harmonic gain at ω_c; either can be given instead);
//! - `general`: the general loop of a version-2 design ([`GeneralLoop`]: C_pre, the trigger
//!   filter C_s, C_par, C_pos and the plant, each a chain of catalogue factors);
//! - `margins`: first-harmonic loop, crossover and phase margins ([`Margins`]);
//! - [`catalogue`]: every element kind, design parameter and block factor with its parameters
//!   (also `resetlab_core::catalogue`); the element kinds' realisations
//!   ([`ElementSpec::build`]), get/set by name and [`Design::apply`] live there;
//! - `shaping_filter`: the trigger filter C_s designed for a phase peak ([`design_cs`], the
//!   toolbox's `design_Cs_maxPhase` problem).

mod build;
pub mod catalogue;
#[cfg(test)]
mod frf_tests;
mod general;
#[cfg(test)]
mod general_tests;
mod lead;
mod margins;
mod overrides;
mod rules;
mod schema;
mod shaping_filter;
#[cfg(test)]
mod shaping_filter_more_tests;
#[cfg(test)]
mod shaping_filter_tests;

pub use build::{BuiltDesign, HosidfOf};
pub(crate) use general::chain_of;
pub use general::{GeneralLoop, LoopChains, MAX_BLOCK_STATES, MAX_LOOP_STATES};
pub use lead::{Lead, LeadKind};
pub use margins::Margins;
pub use overrides::{Override, OVERRIDE_PARAMS};
pub use schema::{
    Block, CglpSpec, ControllerSpec, Design, ElementSpec, LoopSpec, PlantSpec, GENERAL_VERSION,
};
pub use shaping_filter::{
    cs_residuals, design_cs, CsDesign, CsDesignSpec, CsFilter, CsResiduals, CsVerdict,
    CS_BAND_DECADES, CS_MAX_ORDER, CS_MIN_DAMPING, CS_ROOT_SPAN, CS_TOLERANCE,
};
