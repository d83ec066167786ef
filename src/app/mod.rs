//! The application layer: the window, the panel, the plots and the physics
//! thread. Owns threads and I/O; the physics and the renderer know nothing
//! of it.

pub mod camera;
pub mod environment_ui;
mod gfx;
pub mod help;
pub mod lqr_job;
pub mod messages;
pub mod panel;
pub mod physics_thread;
pub mod pick;
pub mod plots;
pub mod record;
pub mod reference_ui;
pub mod refresh;
pub mod sensing_ui;
mod shipped;
pub mod status;
mod supervise;
pub mod timeline;
pub mod view_input;
mod view_section;
pub mod widgets;
mod winch_ui;
pub mod window;

use crate::physics::scenario::Scenario;
use anyhow::Result;
use std::path::PathBuf;

/// The built-in default scenario (Fig. 2).
pub fn default_scenario() -> Result<Scenario> {
    Scenario::from_toml(panel::SHIPPED[0].1).map_err(|e| anyhow::anyhow!("built-in scenario: {e}"))
}

/// Opens the window on `scenario` (a display is needed: see
/// [`window::display_available`]).
pub fn run(
    scenario: Scenario,
    screenshot: Option<PathBuf>,
    exit_after_frames: Option<u64>,
) -> Result<()> {
    window::run_window(window::WindowOptions {
        scenario,
        screenshot,
        exit_after_frames,
        size: (1280, 800),
    })
}
