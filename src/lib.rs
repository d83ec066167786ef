//! tetherquad: simulator and real-time 3D visualizer of a quadrotor UAV tied
//! to the ground by a flexible tether, after T. Lee, "Geometric Controls for
//! a Tethered Quadrotor UAV".
//!
//! Three layers, each knowing only the one below it: [`physics`] (no GPU, no
//! UI), `render` (wgpu only) and `app` (winit + egui).

pub mod cli;
pub mod csv;
pub mod io;
pub mod physics;
pub mod render;
pub mod ring;
pub mod view;

pub mod app;
