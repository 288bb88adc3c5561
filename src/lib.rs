//! The resetlab app (egui): it only presents what resetlab-core computes. Who may use whom:
//! `state` (plain data) ← `share`, `analysis`, `tasks`, `controls`, `panels` ← `app` (the shell).
//! No module uses `app`; every web/native difference is in `platform`.

mod action;
pub mod analysis;
pub mod animation;
pub mod app;
mod controls;
mod curves;
pub mod export;
mod files;
pub mod jobs;
pub mod lessons;
mod loading;
pub mod map_settings;
pub mod map_workers;
mod panels;
mod plant;
pub mod platform;
mod plots;
pub mod presentation;
pub mod share;
mod sliders;
pub mod state;
pub mod store;
pub mod style;
pub mod tasks;
mod thin;
