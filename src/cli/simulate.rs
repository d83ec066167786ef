//! `tetherquad simulate SCENARIO --out FILE.csv [--record-every K]`.

use super::progress::Progress;
use crate::csv;
use crate::io::AtomicFile;
use crate::physics::run::{STOP_EVERY, run_until};
use crate::physics::scenario::Scenario;
use crate::physics::sim::SimError;
use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Name of the partial file a diverged run leaves: `run.csv` → `run.partial.csv`.
pub fn partial_name(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = out
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    out.with_file_name(format!("{stem}.partial{ext}"))
}

/// Runs the scenario, writing the CSV (header and rows) to `w`; returns the
/// error of a diverged run after the rows before it.
fn write_csv(
    scenario: &Scenario,
    record_every: u64,
    w: &mut impl Write,
) -> Result<Option<SimError>> {
    let optional = csv::Optional::of(scenario);
    w.write_all(csv::header_with(scenario.model.n(), optional).as_bytes())?;
    let mut line = String::with_capacity(4096);
    // A line on a terminal's stderr while a long run goes on, from the
    // steps done (asked every STOP_EVERY steps).
    let progress = Progress::new(scenario.steps(), scenario.dt);
    let asked = std::cell::Cell::new(0u64);
    let tick = || {
        asked.set(asked.get() + 1);
        progress.tick(asked.get() * STOP_EVERY);
        false
    };
    let r = run_until(
        scenario,
        record_every,
        |s| {
            line.clear();
            csv::row(s, &mut line);
            w.write_all(line.as_bytes())?;
            Ok(())
        },
        &tick,
    );
    progress.finish();
    r
}

/// The `simulate` command.
pub fn simulate(scenario_path: &Path, out: &Path, record_every: u64) -> Result<()> {
    anyhow::ensure!(
        record_every >= 1,
        "--record-every must be ≥ 1, got {record_every}"
    );
    let scenario = Scenario::load(scenario_path)?;
    for w in &scenario.warnings {
        eprintln!("tetherquad: warning: {}: {w}", scenario_path.display());
    }
    crate::physics::run::prepare_lqr_verbose(&scenario)
        .with_context(|| scenario_path.display().to_string())?;
    if out == Path::new("-") {
        let mut w = std::io::BufWriter::new(std::io::stdout().lock());
        let diverged = write_csv(&scenario, record_every, &mut w)?;
        w.flush()?;
        if let Some(e) = diverged {
            anyhow::bail!("{}: {e}", scenario_path.display());
        }
        return Ok(());
    }
    let mut file =
        AtomicFile::create(out).with_context(|| format!("cannot write {}", out.display()))?;
    let diverged = write_csv(&scenario, record_every, &mut file)?;
    match diverged {
        None => file
            .commit()
            .with_context(|| format!("cannot write {}", out.display())),
        Some(e) => {
            let partial = partial_name(out);
            file.commit_to(&partial)?;
            anyhow::bail!(
                "{}: {e}; the rows up to then are in {} ({} was not written)",
                scenario_path.display(),
                partial.display(),
                out.display()
            )
        }
    }
}
