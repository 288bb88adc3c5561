//! The resetlab app (egui): it only presents what resetlab-core computes.

pub mod app;
mod files;
mod plots;
pub mod share;
