//! `tetherquad simulate SCENARIO --out FILE.csv [--record-every K]`.

use crate::cli::atomic::AtomicFile;
use crate::csv;
use crate::physics::controller::Controller;
use crate::physics::scenario::Scenario;
use crate::physics::sim::{Sample, SimError, Simulation};
use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Builds the simulation a scenario describes.
pub fn simulation_of(s: &Scenario) -> Result<Simulation> {
    let controller = Controller::new(s.controller, &s.model, &s.initial)
        .map_err(|e| anyhow::anyhow!("[controller]: {e}"))?;
    Ok(Simulation::new(
        s.model.clone(),
        controller,
        s.initial.clone(),
        s.dt,
    ))
}

/// Runs the whole scenario, calling `record` on the initial sample and every
/// `record_every` steps after it. Returns the error of a diverged run after
/// recording what came before.
pub fn run(
    s: &Scenario,
    record_every: u64,
    mut record: impl FnMut(&Sample) -> Result<()>,
) -> Result<Option<SimError>> {
    let mut sim = simulation_of(s)?;
    let steps = s.steps();
    let mut sample = sim.sample();
    record(&sample)?;
    for k in 1..=steps {
        if let Err(e) = sim.step() {
            return Ok(Some(e));
        }
        if k % record_every == 0 || k == steps {
            sim.sample_into(&mut sample);
            record(&sample)?;
        }
    }
    Ok(None)
}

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
    let mut line = String::with_capacity(4096);
    let header = csv::header(scenario.model.n());
    if out == Path::new("-") {
        let stdout = std::io::stdout();
        let mut w = std::io::BufWriter::new(stdout.lock());
        w.write_all(header.as_bytes())?;
        let diverged = run(&scenario, record_every, |s| {
            line.clear();
            csv::row(s, &mut line);
            w.write_all(line.as_bytes())?;
            Ok(())
        })?;
        w.flush()?;
        if let Some(e) = diverged {
            anyhow::bail!("{}: {e}", scenario_path.display());
        }
        return Ok(());
    }
    let mut file =
        AtomicFile::create(out).with_context(|| format!("cannot write {}", out.display()))?;
    file.write_all(header.as_bytes())?;
    let diverged = run(&scenario, record_every, |s| {
        line.clear();
        csv::row(s, &mut line);
        file.write_all(line.as_bytes())?;
        Ok(())
    })?;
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
