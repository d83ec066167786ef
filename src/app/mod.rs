//! The application layer: the window, the panel, the plots and the physics
//! thread. Owns threads and I/O; the physics and the renderer know nothing
//! of it.

pub mod camera;
pub mod panel;
pub mod physics_thread;
pub mod plots;
pub mod window;

use crate::physics::scenario::Scenario;
use anyhow::Result;
use std::path::{Path, PathBuf};

/// The built-in default scenario (Fig. 2).
pub fn default_scenario() -> Result<Scenario> {
    Scenario::from_toml(panel::SHIPPED[0].1).map_err(|e| anyhow::anyhow!("built-in scenario: {e}"))
}

/// `tetherquad [SCENARIO]`: the window, or — with no display — the
/// scenario rendered headless into `./tetherquad-frames/`.
pub fn run_default(
    path: Option<&Path>,
    screenshot: Option<PathBuf>,
    exit_after_frames: Option<u64>,
) -> Result<()> {
    let scenario = match path {
        Some(p) => Scenario::load(p)?,
        None => default_scenario()?,
    };
    if !window::display_available() {
        if screenshot.is_some() {
            anyhow::bail!(
                "--screenshot needs a display (no DISPLAY/WAYLAND_DISPLAY): run under xvfb-run, or use `tetherquad render`"
            );
        }
        let out = PathBuf::from("tetherquad-frames");
        eprintln!(
            "tetherquad: no display (DISPLAY/WAYLAND_DISPLAY unset): rendering \"{}\" headless to {}/ instead",
            if scenario.name.is_empty() {
                "the scenario"
            } else {
                &scenario.name
            },
            out.display()
        );
        let scenario_file =
            std::env::temp_dir().join(format!("tetherquad-default-{}.toml", std::process::id()));
        std::fs::write(&scenario_file, Scenario::to_toml(&scenario.file))?;
        let result = crate::cli::render::render(&crate::cli::render::RenderArgs {
            scenario: path
                .map(Path::to_path_buf)
                .unwrap_or_else(|| scenario_file.clone()),
            out,
            fps: 30.0,
            size: (960, 540),
            frames: None,
            video: None,
            gif: None,
            verbose: false,
            msaa: Default::default(),
        });
        let _ = std::fs::remove_file(&scenario_file);
        return result;
    }
    window::run_window(window::WindowOptions {
        scenario,
        screenshot,
        exit_after_frames,
        size: (1280, 800),
    })
}
