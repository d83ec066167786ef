//! Sweeps from Python: the plan and rows of `python -m tetherquad.sweep`
//! (locally or as Ray tasks) and `summarize`, from the same code as
//! `tetherquad sweep`; open-loop points of one n go in SIMD lanes.

use crate::interrupt::{Interrupt, detached};
use crate::runs::in_lane_groups;
use crate::{scenario_arg, value_error};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use tetherquad::physics::scenario::Scenario as RsScenario;
use tetherquad::sweep;

/// Validates a sweep as `tetherquad sweep SCENARIO --set …` does (every
/// grid point, before anything runs): returns the scenario file's text,
/// the CSV header and the number of grid points. `ValueError` carries the
/// CLI's message.
#[pyfunction]
pub(crate) fn _sweep_plan(path: PathBuf, axes: Vec<String>) -> PyResult<(String, String, usize)> {
    let axes = parse_axes(&axes)?;
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            PyFileNotFoundError::new_err(format!("{shown}: cannot read: {e}"))
        } else {
            PyOSError::new_err(format!("{shown}: cannot read: {e}"))
        }
    })?;
    let base = RsScenario::load(&path).map_err(value_error)?;
    for k in 0..sweep::grid_len(&axes) {
        sweep::point(&base.file, &shown, &axes, k).map_err(value_error)?;
    }
    Ok((text, sweep::header(&axes), sweep::grid_len(&axes)))
}

fn parse_axes(axes: &[String]) -> PyResult<Vec<sweep::Axis>> {
    if axes.is_empty() {
        return Err(value_error("a sweep needs at least one --set KEY=V1,V2,…"));
    }
    axes.iter()
        .map(|a| sweep::parse_axis(a).map_err(value_error))
        .collect()
}

/// The sweep rows (CSV lines without the newline) of the grid points
/// `indices` of the scenario `text` (what `_sweep_plan` returned), as
/// `tetherquad sweep` writes them, run on `threads` threads with the GIL
/// released. One call is one Ray task's batch.
#[pyfunction]
#[pyo3(signature = (text, shown, axes, indices, threads = 1))]
pub(crate) fn _sweep_rows(
    py: Python<'_>,
    text: &str,
    shown: &str,
    axes: Vec<String>,
    indices: Vec<usize>,
    threads: usize,
) -> PyResult<Vec<String>> {
    let axes = parse_axes(&axes)?;
    let base = RsScenario::from_toml(text).map_err(value_error)?;
    let n = sweep::grid_len(&axes);
    if let Some(k) = indices.iter().find(|&&k| k >= n) {
        return Err(value_error(format!("grid point {k} out of range (0..{n})")));
    }
    let points = indices
        .iter()
        .map(|&k| sweep::point(&base.file, shown, &axes, k))
        .collect::<Result<Vec<_>, String>>()
        .map_err(value_error)?;
    let interrupt = Interrupt::default();
    let rows = py.detach(|| {
        // Open-loop points of one n go four (eight with AVX-512) at a time in SIMD lanes.
        let scenarios: Vec<&RsScenario> = points.iter().map(|p| &p.scenario).collect();
        let results = in_lane_groups(&scenarios, threads, true, &interrupt, |g| {
            let stop = || interrupt.stopped();
            std::panic::catch_unwind(|| sweep::run_points_until(g, &stop)).unwrap_or_else(|_| {
                g.iter()
                    .map(|_| Err("internal error: the run panicked".into()))
                    .collect()
            })
        });
        results
            .into_iter()
            .zip(&points)
            .map(|(r, p)| r.map(|r| sweep::row(&p.labels, &r)))
            .collect::<Vec<_>>()
    });
    let rows = interrupt.result(rows)?;
    rows.into_iter()
        .map(|r| r.ok_or_else(|| PyRuntimeError::new_err("internal error: a worker thread died")))
        .collect()
}

/// The metrics of one run as a sweep row has them (`final_eq`,
/// `final_eR`, `final_tension_error`, `max_tension`, `rms_lateral_x1`,
/// `rms_lateral_x3`, `max_lateral`, `final_position_error`,
/// `tension_range`, `max_moment`: floats, NaN where they do not apply; `status`: `"ok"`
/// or why the run stopped), from
/// the same code as `tetherquad sweep`. The GIL is released while it runs.
#[pyfunction]
pub(crate) fn summarize<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_arg(scenario)?;
    let r = detached(py, s.inner.steps(), |stop| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            sweep::run_point_until(&s.inner, stop)
        }))
        .unwrap_or_else(|_| Err("internal error: the run panicked".into()))
    })?;
    let d = PyDict::new(py);
    let vals = match &r {
        Ok(m) => [
            m.e_q,
            m.e_r,
            m.tension_error,
            m.max_tension,
            m.lateral_rms.0,
            m.lateral_rms.1,
            m.max_lateral,
            m.position_error,
        ],
        Err(_) => [f64::NAN; 8],
    };
    for (name, v) in sweep::METRICS.iter().zip(vals) {
        d.set_item(*name, v)?;
    }
    d.set_item("status", r.as_ref().err().map_or("ok", String::as_str))?;
    d.set_item(
        "tension_range",
        r.as_ref().map_or(f64::NAN, |m| m.tension_range),
    )?;
    d.set_item("max_moment", r.as_ref().map_or(f64::NAN, |m| m.max_moment))?;
    Ok(d)
}
