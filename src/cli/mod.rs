//! The command line (SPEC §4): argument parsing and the headless commands.

pub mod atomic;
pub mod interrupt;
pub mod render;
pub mod simulate;
pub mod summary;
pub mod sweep;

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
        /// Scenario file (TOML, see the README).
        scenario: PathBuf,
        /// Output CSV file, or - for stdout.
        #[arg(long)]
        out: PathBuf,
        /// Record one row every K steps (plus the initial row).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
        record_every: u64,
    },
    /// Run a scenario over a grid of values on all cores; one summary row per run.
    Sweep {
        /// Scenario file (TOML) the grid varies.
        scenario: PathBuf,
        /// KEY=V1,V2,… with KEY a dotted TOML path (repeatable), e.g. controller.taut.tension=5,10,20.
        #[arg(long = "set", required = true, value_name = "KEY=V1,V2,…", value_parser = sweep::parse_axis)]
        axes: Vec<sweep::Axis>,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run scenarios and print a Markdown table of what they produce.
    Summary {
        /// Scenario files (TOML).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
    /// Draw the paper's figure panels for scenarios or simulate CSV files (PNG or SVG).
    Plot {
        /// Scenario files (run here) or CSV files written by `simulate`.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output figure, .png or .svg.
        #[arg(long)]
        out: PathBuf,
        /// Comma-separated panels: snapshots, position, eq, er, tension, links, lateral
        /// (default: chosen for the inputs).
        #[arg(long)]
        panels: Option<String>,
        /// Comma-separated times of the 3D snapshots, s (default: spread over the run).
        #[arg(long)]
        snapshots: Option<String>,
        /// Figure width in pixels.
        #[arg(long, default_value_t = 1400)]
        width: u32,
        /// Height of one row of panels in pixels.
        #[arg(long, default_value_t = 330)]
        panel_height: u32,
    },
    /// Render the run offscreen (no window, no display) to DIR/frame_00000.png …
    Render(render::RenderArgs),
}

/// The `plot` command: parses the lists, picks default panels, draws.
pub fn plot_command(
    inputs: Vec<PathBuf>,
    out: PathBuf,
    panels: Option<String>,
    snapshots: Option<String>,
    width: u32,
    panel_height: u32,
) -> anyhow::Result<()> {
    use crate::plot::Panel;
    let panels = match panels {
        Some(list) => list
            .split(',')
            .map(Panel::parse)
            .collect::<anyhow::Result<Vec<_>>>()?,
        None => {
            // One-link runs have no links to show; longer chains have no e_R worth a panel of its own.
            let scenarios: Vec<_> = inputs
                .iter()
                .filter(|p| p.extension().is_none_or(|e| e != "csv"))
                .filter_map(|p| crate::physics::scenario::Scenario::load(p).ok())
                .collect();
            let one_link = !scenarios.is_empty() && scenarios.iter().all(|s| s.model.n() == 1);
            let mut v = Vec::new();
            if !scenarios.is_empty() && out.extension().is_some_and(|e| e == "png") {
                v.push(Panel::Snapshots);
            }
            if one_link {
                v.extend([Panel::Position, Panel::Eq, Panel::Er, Panel::Tension]);
            } else {
                v.extend([
                    Panel::Position,
                    Panel::Eq,
                    Panel::Tension,
                    Panel::Links,
                    Panel::Lateral,
                    Panel::Er,
                ]);
            }
            v
        }
    };
    let snapshots = match snapshots {
        Some(list) => list
            .split(',')
            .map(|t| {
                let v: f64 = t
                    .trim()
                    .parse()
                    .map_err(|_| anyhow::anyhow!("--snapshots: {t:?} is not a time"))?;
                anyhow::ensure!(
                    v.is_finite() && v >= 0.0,
                    "--snapshots: times must be ≥ 0, got {v}"
                );
                Ok(v)
            })
            .collect::<anyhow::Result<Vec<_>>>()?,
        None => {
            let d = inputs
                .iter()
                .find_map(|p| crate::physics::scenario::Scenario::load(p).ok())
                .map(|s| s.duration)
                .unwrap_or(10.0);
            [0.0, 0.1, 0.25, 0.6, 1.0].iter().map(|f| f * d).collect()
        }
    };
    crate::plot::plot(&crate::plot::PlotArgs {
        inputs,
        out: out.clone(),
        panels,
        snapshots,
        width,
        panel_height,
    })?;
    eprintln!("tetherquad: wrote {}", out.display());
    Ok(())
}
