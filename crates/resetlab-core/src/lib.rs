//! resetlab-core: the numerics of reset control after "Fractional-Order Single State Reset
//! Element" (FOSRE). Pure computation: no UI, no I/O, no panics on user input. Internally rad/s
//! and seconds; Hz appears only in the serde design types (`design`, `presets`), named `*_hz`.

pub mod crone;
pub mod element;
pub mod error;
pub mod hosidf;
pub mod lti;

pub use error::{Error, Result};
pub use num_complex::Complex64;
pub mod closed_loop;
pub mod design;
pub mod paper;
pub mod presets;
pub mod psi;
pub mod sim;
pub mod stability;
pub mod tune;
pub mod units;
