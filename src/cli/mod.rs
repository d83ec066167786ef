//! The command line (SPEC §4): argument parsing and the headless commands.

pub mod interrupt;
pub mod plot;
mod plot_series;
mod plot_style;
mod progress;
pub mod render;
pub mod simulate;
pub mod summary;
pub mod sweep;
pub mod sweep_plot;

use clap::{CommandFactory, Parser, Subcommand};
use std::path::{Path, PathBuf};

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
        /// Scenario files (run here) or CSV files written by `simulate`; or
        /// CSV files written by `sweep` (metrics against the first key).
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output figure, .png or .svg.
        #[arg(long)]
        out: PathBuf,
        /// Comma-separated panels: snapshots, position, eq, er, tension, links, lateral, wind
        /// (default: chosen for the inputs).
        #[arg(long, value_delimiter = ',', value_parser = plot::PlotPanel::parse)]
        panels: Option<Vec<plot::PlotPanel>>,
        /// Comma-separated times of the 3D snapshots, s (default: spread over the run).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = plot::parse_time)]
        snapshots: Option<Vec<f64>>,
        /// Sweep CSVs only: comma-separated metric columns, one panel each
        /// (default: rms_lateral_x1, rms_lateral_x3, tension_range).
        #[arg(long, value_delimiter = ',')]
        metrics: Option<Vec<String>>,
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

/// `tetherquad [SCENARIO]`: the window, or — with no display — the
/// scenario rendered headless into `./tetherquad-frames/`.
pub fn window(
    path: Option<&Path>,
    screenshot: Option<PathBuf>,
    exit_after_frames: Option<u64>,
) -> anyhow::Result<()> {
    use crate::physics::scenario::Scenario;
    let scenario = match path {
        Some(p) => Scenario::load(p)?,
        None => crate::app::default_scenario()?,
    };
    if crate::app::window::display_available() {
        return crate::app::run(scenario, screenshot, exit_after_frames);
    }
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
    let result = render::render(&render::RenderArgs {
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
    result
}

/// Edit distance (insertions, deletions, substitutions) between two words.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// The first argument is either a command or the window's scenario file. A
/// word that is neither (no file by that name, nothing that looks like a
/// path) is a mistyped command: `unknown command 'simulte' (did you mean
/// 'simulate'?)`. `None` when the arguments are for clap to judge.
pub fn unknown_command(args: &[std::ffi::OsString]) -> Option<String> {
    let first = args.get(1)?.to_str()?;
    let looks_like_path = first.contains(['.', '/', std::path::MAIN_SEPARATOR]);
    if first.is_empty() || first.starts_with('-') || looks_like_path || Path::new(first).exists() {
        return None;
    }
    let cli = Cli::command();
    let mut names: Vec<&str> = cli.get_subcommands().map(|c| c.get_name()).collect();
    names.push("help");
    if names.contains(&first) {
        return None;
    }
    let best = names
        .iter()
        .map(|n| (edit_distance(first, n), *n))
        .min()
        .filter(|(d, n)| *d <= 2.max(n.len() / 3));
    Some(match best {
        Some((_, n)) => format!("unknown command '{first}' (did you mean '{n}'?)"),
        None => format!(
            "unknown command '{first}' (commands: {}; or a scenario file)",
            names.join(", ")
        ),
    })
}

/// clap's error message on one line: the reason without the usage block,
/// the tips and the "For more information" line — except clap's guess at a
/// mistyped flag or value, which becomes "(did you mean '--record-every'?)",
/// as a mistyped command gets.
pub fn one_line(clap_text: &str) -> String {
    let mut guess = None;
    let parts: Vec<&str> = clap_text
        .lines()
        .take_while(|l| !l.starts_with("Usage:"))
        .map(str::trim)
        .filter(|l| {
            if let Some(tip) = l.strip_prefix("tip:") {
                // "a similar argument exists: '--record-every'", "a similar
                // value exists: 'x'", "some similar …: 'a', 'b'".
                if let Some((_, quoted)) = tip.split_once("exists: ") {
                    guess.get_or_insert_with(|| quoted.trim().to_string());
                }
                return false;
            }
            !l.is_empty() && !l.starts_with("For more information")
        })
        .collect();
    let line = parts.join(" ").trim_start_matches("error: ").to_string();
    match guess {
        Some(g) => format!("{line} (did you mean {g}?)"),
        None => line,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(a: &[&str]) -> Vec<std::ffi::OsString> {
        a.iter().map(Into::into).collect()
    }

    #[test]
    fn a_mistyped_command_is_named_with_the_closest_one() {
        assert_eq!(
            unknown_command(&args(&["tq", "simulte", "x.toml"])).as_deref(),
            Some("unknown command 'simulte' (did you mean 'simulate'?)")
        );
        assert_eq!(
            unknown_command(&args(&["tq", "rendr"])).as_deref(),
            Some("unknown command 'rendr' (did you mean 'render'?)")
        );
        assert!(
            unknown_command(&args(&["tq", "qwertyuiop"]))
                .is_some_and(|m| m.starts_with("unknown command 'qwertyuiop' (commands: "))
        );
        for ok in [
            &["tq"][..],
            &["tq", "simulate", "x.toml"],
            &["tq", "fig2.toml"],
            &["tq", "scenarios/x"],
            &["tq", "--screenshot", "a.png"],
            &["tq", "help"],
        ] {
            assert_eq!(unknown_command(&args(ok)), None, "{ok:?}");
        }
    }

    #[test]
    fn a_mistyped_flag_gets_clap_s_guess() {
        let e = Cli::try_parse_from([
            "tq",
            "simulate",
            "x.toml",
            "--out",
            "o.csv",
            "--recordevery",
            "10",
        ])
        .unwrap_err();
        assert_eq!(
            one_line(&e.render().to_string()),
            "unexpected argument '--recordevery' found (did you mean '--record-every'?)"
        );
    }

    #[test]
    fn clap_errors_lose_their_usage_and_help_lines() {
        let e = Cli::try_parse_from(["tq", "render", "s.toml", "--out", "d", "--fps", "abc"])
            .unwrap_err();
        let line = one_line(&e.render().to_string());
        assert!(
            line.starts_with("invalid value 'abc' for '--fps <FPS>'"),
            "{line}"
        );
        assert!(
            !line.contains("For more information") && !line.contains("Usage"),
            "{line}"
        );
        assert!(!line.contains('\n'));
    }
}
