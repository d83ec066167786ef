//! `tetherquad sweep SCENARIO --set KEY=V1,V2,… [--set …] --out FILE.csv`:
//! runs the scenario over the grid of the given values (the Cartesian
//! product) on all cores, one summary row per run: the kind of study that
//! produced Figs. 3–4. KEY is a dotted TOML path, e.g.
//! `controller.taut.tension` or `tether.links`.

use crate::cli::summary::{Summary, summarize};
use crate::io::AtomicFile;
use crate::physics::scenario::{Scenario, ScenarioFile};
use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One `--set` axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub key: String,
    pub values: Vec<toml::Value>,
}

/// Splits `V1,V2,…` at the commas outside brackets, so that a value may be
/// a TOML array: `[0.0, 1.0, 0.0],[1.0, 0.0, 0.0]`.
fn split_values(s: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0i32, 0);
    for (k, ch) in s.char_indices() {
        match ch {
            '[' => depth += 1,
            ']' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&s[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

/// Parses `KEY=V1,V2,…` (values are TOML values: 10, 2.5, "full", [0, 1, 0]).
pub fn parse_axis(s: &str) -> Result<Axis, String> {
    let (key, vals) = s
        .split_once('=')
        .ok_or_else(|| format!("--set needs KEY=V1,V2,…, got {s:?}"))?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(format!("--set: bad key {key:?}"));
    }
    let values = split_values(vals)
        .into_iter()
        .map(|v| {
            let v = v.trim();
            toml::from_str::<toml::Table>(&format!("v = {v}"))
                .ok()
                .and_then(|mut t| t.remove("v"))
                .ok_or_else(|| format!("--set {key}: {v:?} is not a TOML value"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if values.is_empty() {
        return Err(format!("--set {key}: no values"));
    }
    Ok(Axis {
        key: key.into(),
        values,
    })
}

fn set(root: &mut toml::Table, key: &str, v: toml::Value) -> Result<()> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut t = root;
    for p in &parts[..parts.len() - 1] {
        t = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(Default::default()))
            .as_table_mut()
            .with_context(|| format!("--set {key}: {p} is not a table"))?;
    }
    t.insert(parts[parts.len() - 1].to_string(), v);
    Ok(())
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        // An array has commas: quoted, as CSV wants.
        toml::Value::Array(_) => format!("\"{v}\""),
        other => other.to_string(),
    }
}

/// A number as the CSV of `simulate` writes it: Rust's shortest round-trip
/// form, an exponent for very small or large values, `NaN` where none.
fn number(v: f64) -> String {
    format!("{v:?}")
}

/// Runs the sweep; rows come out in grid order whatever the thread timing.
pub fn sweep(scenario: &Path, axes: &[Axis], out: &Path) -> Result<()> {
    let base = Scenario::load(scenario)?;
    let base_table = toml::Table::try_from(&base.file).context("scenario to TOML")?;
    let mut grid: Vec<Vec<usize>> = vec![vec![]];
    for a in axes {
        grid = grid
            .into_iter()
            .flat_map(|g| (0..a.values.len()).map(move |k| [g.clone(), vec![k]].concat()))
            .collect();
    }
    // Validate every grid point before running any.
    let mut jobs = Vec::with_capacity(grid.len());
    for g in &grid {
        let mut t = base_table.clone();
        for (a, &k) in axes.iter().zip(g) {
            set(&mut t, &a.key, a.values[k].clone())?;
        }
        let file: ScenarioFile =
            toml::Value::Table(t)
                .try_into()
                .map_err(|e: toml::de::Error| {
                    anyhow::anyhow!("{}: {}", scenario.display(), e.message().trim())
                })?;
        let s = Scenario::from_file(file).map_err(|e| {
            let point: Vec<String> = axes
                .iter()
                .zip(g)
                .map(|(a, &k)| format!("{}={}", a.key, value_text(&a.values[k])))
                .collect();
            anyhow::anyhow!("{} with {}: {e}", scenario.display(), point.join(", "))
        })?;
        jobs.push(s);
    }
    let mut file =
        AtomicFile::create(out).with_context(|| format!("cannot write {}", out.display()))?;
    let bar = indicatif::ProgressBar::new(jobs.len() as u64);
    let results: Mutex<Vec<Option<Result<Summary, String>>>> = Mutex::new(vec![None; jobs.len()]);
    let next = AtomicUsize::new(0);
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2);
    std::thread::scope(|s| {
        for _ in 0..threads.min(jobs.len()) {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    if k >= jobs.len() {
                        break;
                    }
                    let r = match summarize(&jobs[k]) {
                        Ok(s) => match &s.diverged {
                            Some(e) => Err(e.to_string()),
                            None => Ok(s),
                        },
                        Err(e) => Err(e.to_string()),
                    };
                    if let Ok(mut v) = results.lock() {
                        v[k] = Some(r);
                    }
                    bar.inc(1);
                }
            });
        }
    });
    bar.finish_and_clear();
    let results = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a sweep worker panicked"))?;
    let mut header: Vec<String> = axes.iter().map(|a| a.key.clone()).collect();
    header.extend(
        [
            "final_eq",
            "final_eR",
            "final_tension_error",
            "max_tension",
            "rms_lateral_x1",
            "rms_lateral_x3",
            "max_lateral",
            "final_position_error",
            "status",
            "tension_range",
        ]
        .map(String::from),
    );
    writeln!(file, "{}", header.join(","))?;
    let mut failed = 0;
    for (g, r) in grid.iter().zip(results) {
        let mut row: Vec<String> = axes
            .iter()
            .zip(g)
            .map(|(a, &k)| value_text(&a.values[k]))
            .collect();
        match r {
            Some(Ok(s)) => {
                row.extend(
                    [
                        s.e_q,
                        s.e_r,
                        s.tension_error,
                        s.max_tension,
                        s.lateral_rms.0,
                        s.lateral_rms.1,
                        s.max_lateral,
                        s.position_error,
                    ]
                    .map(number),
                );
                row.push("ok".into());
                row.push(number(s.tension_range));
            }
            Some(Err(e)) => {
                failed += 1;
                row.extend(std::iter::repeat_n(number(f64::NAN), 8));
                row.push(format!("\"{}\"", e.replace('"', "'")));
                row.push(number(f64::NAN));
            }
            None => bail!("a sweep run did not report"),
        }
        writeln!(file, "{}", row.join(","))?;
    }
    file.commit()
        .with_context(|| format!("cannot write {}", out.display()))?;
    eprintln!(
        "tetherquad: {} runs ({failed} diverged) written to {}",
        grid.len(),
        out.display()
    );
    Ok(())
}
