//! tetherquad: simulator and real-time 3D visualizer of a quadrotor UAV tied
//! to the ground by a flexible tether, after T. Lee, "Geometric Controls for
//! a Tethered Quadrotor UAV".
//!
//! Three layers, each knowing only the one below it: [`physics`] (no GPU, no
//! UI), `render` (wgpu only) and `app` (winit + egui).

pub mod cli;
pub mod csv;
pub mod physics;
pub mod render;
pub mod view;

pub mod app {
    //! Placeholder until the window lands: the main command runs the default scenario headless.
    pub fn run_default(_s: Option<&std::path::Path>) -> anyhow::Result<()> {
        anyhow::bail!("the interactive window is not built yet; use `tetherquad simulate`")
    }
}
