//! `tetherquad summary SCENARIO...`: runs each scenario and prints one
//! Markdown table row of what it produced (the README's table comes from
//! this command).

use crate::physics::scenario::Scenario;
use crate::physics::sim::SimError;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

pub use crate::sweep::{Summary, summarize};

fn fmt(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else {
        format!("{v:.2e}")
    }
}

/// Loads a summary input: a scenario file; a CSV of `simulate` is refused
/// with a word on what to give instead (a CSV holds no scenario to run).
fn load(p: &Path) -> Result<Scenario> {
    if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")) {
        anyhow::bail!(
            "{}: summary runs scenario files (TOML), not CSV files: give the scenario the CSV came from",
            p.display()
        );
    }
    Ok(Scenario::load(p)?)
}

/// One row of the table; a diverged run says so beside its name.
pub fn row(file: &str, r: &Summary) -> String {
    let name = match &r.diverged {
        None => format!("`{file}`"),
        Some(SimError::Diverged { t, .. }) => format!("`{file}` (diverged at t = {t:.3} s)"),
    };
    format!(
        "| {name} | {} | {} | {} | {:.2} | {} / {} | {} | {:.2} | {:.3} for {:.0} |",
        fmt(r.e_q),
        fmt(r.e_r),
        fmt(r.tension_error),
        r.max_tension,
        fmt(r.lateral_rms.0),
        fmt(r.lateral_rms.1),
        fmt(r.position_error),
        r.settling_time,
        r.wall_seconds,
        r.simulated_seconds
    )
}

/// The `summary` command: every input is loaded before anything runs; every
/// run is printed, a diverged one marked in its row (and named on stderr).
pub fn summary(paths: &[PathBuf]) -> Result<()> {
    let scenarios: Vec<Scenario> = paths.iter().map(|p| load(p)).collect::<Result<_>>()?;
    println!(
        "| scenario | final e_q | final e_R | final \\|T − T_d\\| (N) | max T (N) | RMS lateral x_1 / x_3 after 5 s (m) | final \\|x − x_d\\| (m) | e_q last above 0.02 at (s) | run time (s) for simulated (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (p, s) in paths.iter().zip(&scenarios) {
        let r = summarize(s).with_context(|| p.display().to_string())?;
        let file = p
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        println!("{}", row(&file, &r));
        if let Some(e) = &r.diverged {
            eprintln!("tetherquad: {}: {e}", p.display());
        }
    }
    Ok(())
}
