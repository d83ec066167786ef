use clap::Parser;
use std::process::ExitCode;
use tetherquad::cli::{Cli, Command};

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // One line, as every other error (SPEC §4).
            let text = e.render().to_string();
            let first = text
                .lines()
                .next()
                .unwrap_or("invalid arguments")
                .trim_start_matches("error: ");
            eprintln!("tetherquad: error: {first} (see tetherquad --help)");
            return ExitCode::from(2);
        }
    };
    tetherquad::cli::interrupt::install();
    let result = match cli.command {
        Some(Command::Simulate {
            scenario,
            out,
            record_every,
        }) => tetherquad::cli::simulate::simulate(&scenario, &out, record_every),
        Some(Command::Plot {
            inputs,
            out,
            panels,
            snapshots,
            width,
            panel_height,
        }) => tetherquad::cli::plot_command(inputs, out, panels, snapshots, width, panel_height),
        Some(Command::Sweep {
            scenario,
            axes,
            out,
        }) => tetherquad::cli::sweep::sweep(&scenario, &axes, &out),
        Some(Command::Summary { scenarios }) => tetherquad::cli::summary::summary(&scenarios),
        Some(Command::Render {
            scenario,
            out,
            fps,
            size,
            frames,
            video,
            gif,
            verbose,
        }) => tetherquad::cli::render::render(&tetherquad::cli::render::RenderArgs {
            scenario,
            out,
            fps,
            size,
            frames,
            video,
            gif,
            verbose,
        }),
        None => tetherquad::app::run_default(
            cli.scenario.as_deref(),
            cli.screenshot,
            cli.exit_after_frames,
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tetherquad: error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}
