//! tetherquad: simulator and real-time 3D visualizer of a quadrotor UAV tied
//! to the ground by a flexible tether, after T. Lee, "Geometric Controls for
//! a Tethered Quadrotor UAV".
//!
//! Three layers, each knowing only the one below it: [`physics`] (no GPU, no
//! UI), `render` (wgpu only) and `app` (winit + egui). The renderer, the
//! window and the command line sit behind the `gui` feature (on by
//! default); without it the crate is the physics layer with the CSV and
//! sweep formats, what the Python extension (`python/`) builds on.

#[cfg(feature = "gui")]
pub mod cli;
pub mod csv;
pub mod io;
pub mod physics;
#[cfg(feature = "gui")]
pub mod render;
pub mod ring;
pub mod sweep;
#[cfg(feature = "gui")]
pub mod view;

#[cfg(feature = "gui")]
pub mod app;
