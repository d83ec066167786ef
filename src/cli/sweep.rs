//! `tetherquad sweep SCENARIO --set KEY=V1,V2,… [--set …] --out FILE.csv`:
//! runs the scenario over the grid of the given values (the Cartesian
//! product) on all cores, one summary row per run: the kind of study that
//! produced Figs. 3–4. KEY is a dotted TOML path, e.g.
//! `controller.taut.tension` or `tether.links`.

use crate::io::AtomicFile;
use crate::physics::run::lane_groups;
use crate::physics::scenario::Scenario;
use crate::sweep::{Summary, grid_len, header, point, row, run_points};
use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

pub use crate::sweep::{Axis, parse_axis};

/// Runs the sweep; rows come out in grid order whatever the thread timing.
/// The grid, its validation and the rows are [`crate::sweep`]'s, shared
/// with the Python package's sweep.
pub fn sweep(scenario: &Path, axes: &[Axis], out: &Path) -> Result<()> {
    let base = Scenario::load(scenario)?;
    let shown = scenario.display().to_string();
    // Validate every grid point before running any.
    let jobs = (0..grid_len(axes))
        .map(|k| point(&base.file, &shown, axes, k))
        .collect::<Result<Vec<_>, String>>()
        .map_err(anyhow::Error::msg)?;
    let mut file =
        AtomicFile::create(out).with_context(|| format!("cannot write {}", out.display()))?;
    let bar = indicatif::ProgressBar::new(jobs.len() as u64);
    let results: Mutex<Vec<Option<Result<Summary, String>>>> = Mutex::new(vec![None; jobs.len()]);
    let next = AtomicUsize::new(0);
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2);
    // Open-loop points of one n go four (eight with AVX-512) at a time in SIMD lanes.
    let scenarios: Vec<&Scenario> = jobs.iter().map(|j| &j.scenario).collect();
    let groups = lane_groups(&scenarios, threads);
    std::thread::scope(|s| {
        for _ in 0..threads.min(groups.len()) {
            s.spawn(|| {
                loop {
                    let g = next.fetch_add(1, Ordering::SeqCst);
                    if g >= groups.len() {
                        break;
                    }
                    let group: Vec<&Scenario> = groups[g].iter().map(|&k| scenarios[k]).collect();
                    let rs = run_points(&group);
                    if let Ok(mut v) = results.lock() {
                        for (&k, r) in groups[g].iter().zip(rs) {
                            v[k] = Some(r);
                        }
                    }
                    bar.inc(groups[g].len() as u64);
                }
            });
        }
    });
    bar.finish_and_clear();
    let results = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a sweep worker panicked"))?;
    writeln!(file, "{}", header(axes))?;
    let mut failed = 0;
    for (job, r) in jobs.iter().zip(results) {
        let Some(r) = r else {
            bail!("a sweep run did not report")
        };
        failed += usize::from(r.is_err());
        writeln!(file, "{}", row(&job.labels, &r))?;
    }
    file.commit()
        .with_context(|| format!("cannot write {}", out.display()))?;
    eprintln!(
        "tetherquad: {} runs ({failed} diverged) written to {}",
        jobs.len(),
        out.display()
    );
    Ok(())
}
