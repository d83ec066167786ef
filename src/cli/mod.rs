//! The command line (SPEC §4): argument parsing and the headless commands.

pub mod atomic;
pub mod interrupt;
pub mod render;
pub mod simulate;
pub mod summary;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Simulator and real-time 3D visualizer of a tethered quadrotor UAV.
#[derive(Parser, Debug)]
#[command(
    name = "tetherquad",
    version,
    about,
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Scenario file for the interactive window (default: the built-in Fig. 2 scenario).
    pub scenario: Option<PathBuf>,
    /// Window: save a screenshot of the frame given by --exit-after-frames (default 300) and exit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Window: exit after this many frames.
    #[arg(long)]
    pub exit_after_frames: Option<u64>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a scenario headless, as fast as possible, and write CSV.
    Simulate {
        scenario: PathBuf,
        /// Output CSV file, or - for stdout.
        #[arg(long)]
        out: PathBuf,
        /// Record one row every K steps (plus the initial row).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
        record_every: u64,
    },
    /// Run scenarios and print a Markdown table of what they produce.
    Summary {
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
    /// Render the run offscreen (no window, no display) to DIR/frame_00000.png …
    Render {
        scenario: PathBuf,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Frames per second of simulated time.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// Frame size WxH in pixels.
        #[arg(long, default_value = "640x360", value_parser = render::parse_size)]
        size: (u32, u32),
        /// Render at most N frames.
        #[arg(long)]
        frames: Option<u64>,
        /// Also stream the frames to ffmpeg into an MP4 file.
        #[arg(long)]
        video: Option<PathBuf>,
        /// Also write an animated GIF.
        #[arg(long)]
        gif: Option<PathBuf>,
        /// Print the adapter chosen and the scenario's warnings.
        #[arg(long)]
        verbose: bool,
    },
}
