use clap::Parser;
use std::process::ExitCode;
use tetherquad::cli::{Cli, Command};

/// Mesa's lavapipe prints an error on every start when XDG_RUNTIME_DIR is
/// unset (common in containers and CI): give it a private one.
fn ensure_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::{MetadataExt, PermissionsExt};
        let uid = std::fs::metadata("/proc/self")
            .map(|m| m.uid())
            .unwrap_or(0);
        let dir = std::env::temp_dir().join(format!("tetherquad-runtime-{uid}"));
        if std::fs::create_dir_all(&dir).is_ok()
            && std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).is_ok()
        {
            // SAFETY: called first thing in main, before any thread exists.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        }
    }
}

fn main() -> ExitCode {
    ensure_runtime_dir();
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    if let Some(msg) = tetherquad::cli::unknown_command(&args) {
        eprintln!("tetherquad: error: {msg} (see tetherquad --help)");
        return ExitCode::from(2);
    }
    let cli = match Cli::try_parse_from(&args) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // One line, as every other error (SPEC §4).
            let msg = tetherquad::cli::one_line(&e.render().to_string());
            eprintln!("tetherquad: error: {msg} (see tetherquad --help)");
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
            metrics,
            width,
            panel_height,
        }) => tetherquad::cli::plot::plot_command(
            inputs,
            out,
            tetherquad::cli::plot::Choice {
                panels,
                snapshots,
                metrics,
            },
            width,
            panel_height,
        ),
        Some(Command::Sweep {
            scenario,
            axes,
            out,
        }) => tetherquad::cli::sweep::sweep(&scenario, &axes, &out),
        Some(Command::Summary { scenarios }) => tetherquad::cli::summary::summary(&scenarios),
        Some(Command::Render(args)) => tetherquad::cli::render::render(&args),
        None => tetherquad::cli::window(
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
