//! The command line (SPEC §4): argument parsing and the headless commands.

pub mod atomic;
pub mod interrupt;
pub mod simulate;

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
}
