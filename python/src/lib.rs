//! `tetherquad._native`: the Python extension of tetherquad (SPEC §7),
//! built from the physics layer of the main crate (its `gui` feature off:
//! no window, no GPU). The Python package `tetherquad` re-exports it and
//! adds the Gymnasium environment and the Ray sweep in Python.
//!
//! Every number handed to Python comes from the same Rust values the CLI
//! formats (`tetherquad::csv::values`, `tetherquad::sweep::row`), so runs
//! are bit-identical to `tetherquad simulate` and sweep rows byte-identical
//! to `tetherquad sweep`. Long native work runs with the GIL released.

mod controller;
mod convert;
mod simulation;
mod state;
mod vec_env;

use controller::PyController;
use simulation::Simulation;

use convert::{from_toml_value, to_toml_value};
use numpy::PyArray1;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use tetherquad::physics::controller::{ControllerError, ModelKind};
use tetherquad::physics::scenario::{FromTomlError, LoadError, Scenario as RsScenario};
use tetherquad::physics::sim::{Sample, SimError};
use tetherquad::{csv, sweep};

pyo3::create_exception!(
    tetherquad,
    Diverged,
    PyRuntimeError,
    "A run diverged. `t` and `reason` say when and why; `columns` holds the rows up to then (for `simulate`, `simulate_many`), as `simulate` returns them."
);

/// The shipped scenario files (`assets/scenarios/`: the paper's four
/// examples, the environment's four and SPEC §8's elastic tether), built in so that the package runs
/// them without the repository.
const SHIPPED: [(&str, &str); 14] = [
    (
        "fig2-taut-n1",
        include_str!("../../assets/scenarios/fig2-taut-n1.toml"),
    ),
    (
        "fig3-taut-n5-T10",
        include_str!("../../assets/scenarios/fig3-taut-n5-T10.toml"),
    ),
    (
        "fig4-taut-n5-T20",
        include_str!("../../assets/scenarios/fig4-taut-n5-T20.toml"),
    ),
    (
        "fig5-flexible-n5",
        include_str!("../../assets/scenarios/fig5-flexible-n5.toml"),
    ),
    (
        "ship-flexible-n5",
        include_str!("../../assets/scenarios/ship-flexible-n5.toml"),
    ),
    (
        "slack-elastic-n20",
        include_str!("../../assets/scenarios/slack-elastic-n20.toml"),
    ),
    (
        "winch-wind-n10",
        include_str!("../../assets/scenarios/winch-wind-n10.toml"),
    ),
    (
        "takeoff-winch-n10",
        include_str!("../../assets/scenarios/takeoff-winch-n10.toml"),
    ),
    (
        "truck-taut-n10",
        include_str!("../../assets/scenarios/truck-taut-n10.toml"),
    ),
    (
        "wind-flexible-n5",
        include_str!("../../assets/scenarios/wind-flexible-n5.toml"),
    ),
    (
        "wind-integral-n5",
        include_str!("../../assets/scenarios/wind-integral-n5.toml"),
    ),
    (
        "noisy-flexible-n5",
        include_str!("../../assets/scenarios/noisy-flexible-n5.toml"),
    ),
    (
        "waypoints-taut-n5",
        include_str!("../../assets/scenarios/waypoints-taut-n5.toml"),
    ),
    (
        "wind-taut-n5",
        include_str!("../../assets/scenarios/wind-taut-n5.toml"),
    ),
];

/// A validated scenario (SPEC §3). Immutable: `with_values` returns a new one.
#[pyclass(name = "Scenario", module = "tetherquad", frozen, from_py_object)]
#[derive(Clone)]
pub struct Scenario {
    inner: RsScenario,
    /// What error messages call it: the file it came from, or `<toml>` / `<dict>`.
    shown: String,
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

#[pymethods]
impl Scenario {
    /// Reads and validates a scenario file. A bad file raises `ValueError`
    /// with the CLI's one-line message (`path: [table] key: reason`); a
    /// missing one `FileNotFoundError`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        match RsScenario::load(&path) {
            Ok(inner) => Ok(Self {
                inner,
                shown: path.display().to_string(),
            }),
            Err(e) => Err(match &e {
                LoadError::Io { cause, .. } if cause.kind() == std::io::ErrorKind::NotFound => {
                    PyFileNotFoundError::new_err(e.to_string())
                }
                LoadError::Io { .. } => PyOSError::new_err(e.to_string()),
                _ => value_error(e),
            }),
        }
    }

    /// Parses and validates TOML text (`ValueError` on bad input, with the
    /// message the CLI gives without the file name).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let inner = RsScenario::from_toml(text).map_err(|e| match e {
            FromTomlError::Parse(m) => value_error(m),
            FromTomlError::Invalid(e) => value_error(e),
        })?;
        Ok(Self {
            inner,
            shown: "<toml>".into(),
        })
    }

    /// Builds a scenario from a dict of the TOML file's tables
    /// (`{"quadrotor": {"mass": 0.755, ...}, ...}`; numpy arrays allowed).
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !d.is_instance_of::<PyDict>() {
            return Err(PyTypeError::new_err(format!(
                "Scenario.from_dict needs a dict, got {}",
                d.get_type().name()?
            )));
        }
        // Through TOML text, so that a wrong type is named by its table and
        // key as in a file (the text's line number means nothing here).
        let text = match to_toml_value(d, "")? {
            toml::Value::Table(t) => toml::to_string(&t).map_err(value_error)?,
            _ => unreachable!("a dict converts to a table"),
        };
        let inner = RsScenario::from_toml(&text).map_err(|e| match e {
            FromTomlError::Parse(m) => value_error(strip_line(&m)),
            FromTomlError::Invalid(e) => value_error(e),
        })?;
        Ok(Self {
            inner,
            shown: "<dict>".into(),
        })
    }

    /// A shipped scenario by file stem (`shipped_names()`): the paper's
    /// `fig2-taut-n1` … `fig5-flexible-n5` and the environment's
    /// `wind-taut-n5`, `wind-flexible-n5`, `truck-taut-n10`, `ship-flexible-n5`.
    #[staticmethod]
    fn shipped(name: &str) -> PyResult<Self> {
        let stem = name.trim_end_matches(".toml");
        let (_, text) = SHIPPED.iter().find(|(n, _)| *n == stem).ok_or_else(|| {
            let names: Vec<&str> = SHIPPED.iter().map(|(n, _)| *n).collect();
            value_error(format!(
                "no shipped scenario {name:?} (there are: {})",
                names.join(", ")
            ))
        })?;
        let mut s = Self::from_toml(text)?;
        s.shown = format!("{stem}.toml");
        Ok(s)
    }

    /// The names `shipped` accepts.
    #[staticmethod]
    fn shipped_names() -> Vec<&'static str> {
        SHIPPED.iter().map(|(n, _)| *n).collect()
    }

    /// The scenario with each dotted key (the keys of `tetherquad sweep
    /// --set`, e.g. `"controller.taut.tension"`) set to its value, validated.
    fn with_values(&self, values: &Bound<'_, PyAny>) -> PyResult<Self> {
        let pairs = dotted_pairs(values)?;
        let refs: Vec<(&str, toml::Value)> =
            pairs.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        let inner = sweep::with_values(&self.inner.file, &refs).map_err(|e| match e {
            sweep::WithValuesError::Key(m) => value_error(m),
            sweep::WithValuesError::Parse(m) => value_error(format!("{}: {m}", self.shown)),
            sweep::WithValuesError::Invalid(e) => {
                let point: Vec<String> = pairs
                    .iter()
                    .map(|(k, v)| format!("{k}={}", sweep::value_text(v)))
                    .collect();
                value_error(format!("{} with {}: {e}", self.shown, point.join(", ")))
            }
        })?;
        Ok(Self {
            inner,
            shown: self.shown.clone(),
        })
    }

    /// Pickling (for Ray tasks, multiprocessing): the file as TOML text,
    /// whose numbers are written exactly, so the copy runs the same bits.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let me = slf.get();
        Ok((
            slf.get_type().getattr("_restore")?,
            (RsScenario::to_toml(&me.inner.file), me.shown.clone()),
        ))
    }

    #[staticmethod]
    fn _restore(text: &str, shown: String) -> PyResult<Self> {
        let mut s = Self::from_toml(text)?;
        s.shown = shown;
        Ok(s)
    }

    /// The scenario as TOML text (what `tetherquad simulate` reads).
    fn to_toml(&self) -> String {
        RsScenario::to_toml(&self.inner.file)
    }

    /// The scenario file as a dict of tables (the inverse of `from_dict`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = toml::Value::try_from(&self.inner.file).map_err(value_error)?;
        from_toml_value(py, &v)
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Number of links n.
    #[getter]
    fn links(&self) -> usize {
        self.inner.model.n()
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }

    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }

    /// Number of fixed steps of the whole run.
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }

    /// `"taut"`, `"flexible"`, `"open-loop"` or `"none"`.
    #[getter]
    fn mode(&self) -> &'static str {
        self.inner.controller.mode.name()
    }

    /// `"full"` or `"simplified"`.
    #[getter]
    fn model(&self) -> &'static str {
        match self.inner.controller.model {
            ModelKind::Full => "full",
            ModelKind::Simplified => "simplified",
        }
    }

    /// `"rigid"` (the paper's links) or `"elastic"` (SPEC §8's
    /// spring-damper segments, whose state is their nodes).
    #[getter]
    fn tether_model(&self) -> &'static str {
        if self.inner.cable.is_some() {
            "elastic"
        } else {
            "rigid"
        }
    }

    /// Whether the scenario has a `[winch]` (SPEC §8): a drum that
    /// `Simulation.set_reel_speed` can command.
    #[getter]
    fn has_winch(&self) -> bool {
        self.inner.reel.is_some() || self.inner.cable.as_ref().is_some_and(|c| c.winch.is_some())
    }

    /// Link lengths l_i, m.
    #[getter]
    fn link_lengths(&self) -> Vec<f64> {
        self.inner.model.link_len.clone()
    }

    /// Total mass of quadrotor and tether, kg.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.model.total_mass()
    }

    /// Gravity, m/s².
    #[getter]
    fn g(&self) -> f64 {
        self.inner.model.g
    }

    /// The CSV columns of a run of this scenario, in order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        columns(self.inner.model.n(), csv::Optional::of(&self.inner))
    }

    /// Warnings the CLI prints for this scenario (e.g. dt past RK4's bound).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, links={}, mode={:?}, model={:?}, dt={}, duration={})",
            if self.inner.name.is_empty() {
                &self.shown
            } else {
                &self.inner.name
            },
            self.inner.model.n(),
            self.mode(),
            self.model(),
            self.inner.dt,
            self.inner.duration
        )
    }
}

/// A TOML parse message without its `line N: ` prefix.
fn strip_line(m: &str) -> &str {
    m.strip_prefix("line ")
        .and_then(|r| r.split_once(": "))
        .filter(|(n, _)| n.chars().all(|c| c.is_ascii_digit()))
        .map_or(m, |(_, rest)| rest)
}

/// `{"a.b": v, ...}` (a dict, or pairs) as dotted keys and TOML values.
fn dotted_pairs(values: &Bound<'_, PyAny>) -> PyResult<Vec<(String, toml::Value)>> {
    let items: Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>)> = if let Ok(d) = values.cast::<PyDict>() {
        d.iter().collect()
    } else {
        return Err(PyTypeError::new_err(format!(
            "values must be a dict of dotted keys, got {}",
            values.get_type().name()?
        )));
    };
    items
        .into_iter()
        .map(|(k, v)| {
            let k: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("the keys of values must be str"))?;
            let v = to_toml_value(&v, &k)?;
            Ok((k, v))
        })
        .collect()
}

/// A scenario argument: a `Scenario`, or the path of a scenario file.
fn scenario_arg(ob: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    if let Ok(s) = ob.cast::<Scenario>() {
        return Ok(s.get().clone());
    }
    if let Ok(p) = ob.extract::<PathBuf>() {
        return Scenario::load(p);
    }
    Err(PyTypeError::new_err(format!(
        "expected a tetherquad.Scenario or a path, got {}",
        ob.get_type().name()?
    )))
}

/// The CSV columns for n links and the optional ones (`csv::header_with`'s names).
fn columns(n: usize, optional: csv::Optional) -> Vec<String> {
    csv::header_with(n, optional)
        .trim_end()
        .split(',')
        .map(str::to_owned)
        .collect()
}

/// The rows of a run, flat, `columns.len()` values each.
struct Rows {
    columns: Vec<String>,
    values: Vec<f64>,
}

impl Rows {
    fn new(s: &RsScenario) -> Self {
        Self {
            columns: columns(s.model.n(), csv::Optional::of(s)),
            values: Vec::new(),
        }
    }

    fn push(&mut self, s: &Sample, scratch: &mut Vec<f64>) {
        csv::values(s, scratch);
        debug_assert_eq!(scratch.len(), self.columns.len());
        self.values.extend_from_slice(scratch);
    }

    /// `{column: array}` in the CSV's order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let w = self.columns.len();
        let rows = self.values.len().checked_div(w).unwrap_or(0);
        for (c, name) in self.columns.iter().enumerate() {
            let col: Vec<f64> = (0..rows).map(|r| self.values[r * w + c]).collect();
            d.set_item(name, PyArray1::from_vec(py, col))?;
        }
        Ok(d)
    }
}

/// A run's outcome without the GIL: its rows and how it ended.
enum RunEnd {
    Done(Rows),
    Diverged(Rows, SimError),
    /// No controller could be built (e.g. the LQR of the flexible mode failed).
    Failed(String),
    /// A bug: a panic caught before it reached Python.
    Panicked(String),
}

/// Runs a scenario to its end as `tetherquad simulate` does
/// ([`tetherquad::physics::run::run`]), recording the values of the CSV.
fn run_rows(s: &RsScenario, record_every: u64) -> RunEnd {
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut rows = Rows::new(s);
        let mut scratch = Vec::with_capacity(rows.columns.len());
        let r = tetherquad::physics::run::run::<ControllerError>(s, record_every, |smp| {
            rows.push(smp, &mut scratch);
            Ok(())
        });
        match r {
            Ok(None) => RunEnd::Done(rows),
            Ok(Some(e)) => RunEnd::Diverged(rows, e),
            Err(e) => RunEnd::Failed(e.to_string()),
        }
    }));
    caught.unwrap_or_else(|_| RunEnd::Panicked("internal error: the run panicked".into()))
}

/// [`run_rows`] for each of `group`, stepped together in SIMD lanes where
/// they can be ([`tetherquad::physics::run::run_group`]): the same rows,
/// bit for bit.
fn run_group_rows(group: &[&RsScenario], record_every: u64) -> Vec<RunEnd> {
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut rows: Vec<Rows> = group.iter().map(|s| Rows::new(s)).collect();
        let mut scratch = Vec::new();
        let ends = tetherquad::physics::run::run_group::<ControllerError>(
            group,
            record_every,
            |k, smp| {
                rows[k].push(smp, &mut scratch);
                Ok(())
            },
        );
        rows.into_iter()
            .zip(ends)
            .map(|(rows, end)| match end {
                Ok(None) => RunEnd::Done(rows),
                Ok(Some(e)) => RunEnd::Diverged(rows, e),
                Err(e) => RunEnd::Failed(e.to_string()),
            })
            .collect()
    }));
    caught.unwrap_or_else(|_| {
        group
            .iter()
            .map(|_| RunEnd::Panicked("internal error: the run panicked".into()))
            .collect()
    })
}

/// The `Diverged` exception for `e`, carrying `columns` (or None).
fn diverged(
    py: Python<'_>,
    shown: &str,
    e: &SimError,
    columns: Option<Bound<'_, PyDict>>,
) -> PyErr {
    let err = Diverged::new_err(format!("{shown}: {e}"));
    let SimError::Diverged { t, reason } = e;
    let v = err.value(py);
    let _ = v.setattr("t", *t);
    let _ = v.setattr("reason", reason.as_str());
    let _ = v.setattr("columns", columns);
    err
}

fn end_to_py<'py>(py: Python<'py>, shown: &str, end: RunEnd) -> PyResult<Bound<'py, PyDict>> {
    match end {
        RunEnd::Done(rows) => rows.to_dict(py),
        RunEnd::Diverged(rows, e) => Err(diverged(py, shown, &e, Some(rows.to_dict(py)?))),
        RunEnd::Failed(m) => Err(value_error(format!("{shown}: {m}"))),
        RunEnd::Panicked(m) => Err(PyRuntimeError::new_err(format!("{shown}: {m}"))),
    }
}

fn check_record_every(record_every: i64) -> PyResult<u64> {
    if record_every < 1 {
        return Err(value_error(format!(
            "record_every must be ≥ 1, got {record_every}"
        )));
    }
    Ok(record_every as u64)
}

/// Runs a scenario headless to its end: the CSV columns of `tetherquad
/// simulate` (`t`, `x`, …, `link{i}_x`, …) as numpy arrays, one value per
/// recorded row (the initial row, every `record_every`-th step, the last),
/// bit-identical to the CLI's CSV. A diverged run raises `Diverged` with the
/// rows up to then. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (scenario, record_every = 1))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    record_every: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_arg(scenario)?;
    let every = check_record_every(record_every)?;
    let end = py.detach(|| run_rows(&s.inner, every));
    end_to_py(py, &s.shown, end)
}

/// Runs many scenarios in parallel on `threads` threads (default: all
/// cores) with the GIL released; returns one `simulate` result per
/// scenario, in input order. If a run diverges, `Diverged` is raised for
/// the first such scenario (its `index` attribute says which), after all
/// have run. With `lanes` (the default), runs of the same n that can
/// ([`tetherquad::physics::run::lanes_fit`]: the rigid chain under `none`
/// or `open-loop`, no environment) are stepped four at a time in SIMD
/// lanes, with the same results bit for bit; `lanes=False` runs each
/// alone (to compare).
#[pyfunction]
#[pyo3(signature = (scenarios, threads = None, record_every = 1, lanes = true))]
fn simulate_many<'py>(
    py: Python<'py>,
    scenarios: &Bound<'py, PyAny>,
    threads: Option<i64>,
    record_every: i64,
    lanes: bool,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let every = check_record_every(record_every)?;
    let list: Vec<Scenario> = scenarios
        .try_iter()
        .map_err(|_| PyTypeError::new_err("scenarios must be an iterable of Scenario"))?
        .map(|ob| scenario_arg(&ob?))
        .collect::<PyResult<_>>()?;
    let threads = match threads {
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
        Some(t) if t >= 1 => t as usize,
        Some(t) => return Err(value_error(format!("threads must be ≥ 1, got {t}"))),
    };
    let inner: Vec<&RsScenario> = list.iter().map(|s| &s.inner).collect();
    let ends = py.detach(|| {
        if !lanes {
            return parallel(&inner, threads, |s| run_rows(s, every));
        }
        let groups = tetherquad::physics::run::lane_groups(&inner, threads);
        let done = parallel(&groups, threads, |g| {
            let group: Vec<&RsScenario> = g.iter().map(|&k| inner[k]).collect();
            run_group_rows(&group, every)
        });
        let mut ends: Vec<Option<RunEnd>> = inner.iter().map(|_| None).collect();
        for (g, d) in groups.iter().zip(done) {
            for (&k, end) in g.iter().zip(d.into_iter().flatten()) {
                ends[k] = Some(end);
            }
        }
        ends
    });
    let ends = ends.into_iter().map(|e| {
        e.unwrap_or_else(|| RunEnd::Panicked("internal error: a worker thread died".into()))
    });
    let mut out = Vec::with_capacity(ends.len());
    let mut first_err: Option<PyErr> = None;
    for (k, (end, s)) in ends.into_iter().zip(&list).enumerate() {
        match end_to_py(py, &s.shown, end) {
            Ok(d) => out.push(d),
            Err(e) => {
                if first_err.is_none() {
                    let _ = e.value(py).setattr("index", k);
                    first_err = Some(e);
                }
                out.push(PyDict::new(py));
            }
        }
    }
    match first_err {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// `f` of every item on `threads` scoped threads (work stealing by an
/// atomic counter); results in input order, `None` where a worker died
/// (the callers' `f` catch their own panics, so only a bug gives one).
fn parallel<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<Option<R>> {
    let next = AtomicUsize::new(0);
    let threads = threads.clamp(1, items.len().max(1));
    let parts: Vec<Vec<(usize, R)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= items.len() {
                            break;
                        }
                        mine.push((k, f(&items[k])));
                    }
                    mine
                })
            })
            .collect();
        handles.into_iter().filter_map(|h| h.join().ok()).collect()
    });
    let mut out: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
    for (k, r) in parts.into_iter().flatten() {
        out[k] = Some(r);
    }
    out
}

/// Validates a sweep as `tetherquad sweep SCENARIO --set …` does (every
/// grid point, before anything runs): returns the scenario file's text,
/// the CSV header and the number of grid points. `ValueError` carries the
/// CLI's message.
#[pyfunction]
fn _sweep_plan(path: PathBuf, axes: Vec<String>) -> PyResult<(String, String, usize)> {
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
fn _sweep_rows(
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
    let rows = py.detach(|| {
        // Open-loop points of one n go four at a time in SIMD lanes.
        let scenarios: Vec<&RsScenario> = points.iter().map(|p| &p.scenario).collect();
        let groups = tetherquad::physics::run::lane_groups(&scenarios, threads);
        let done = parallel(&groups, threads, |g| {
            let group: Vec<&RsScenario> = g.iter().map(|&k| scenarios[k]).collect();
            let rs = std::panic::catch_unwind(|| sweep::run_points(&group)).unwrap_or_else(|_| {
                g.iter()
                    .map(|_| Err("internal error: the run panicked".into()))
                    .collect()
            });
            g.iter()
                .zip(rs)
                .map(|(&k, r)| sweep::row(&points[k].labels, &r))
                .collect::<Vec<_>>()
        });
        let mut rows: Vec<Option<String>> = points.iter().map(|_| None).collect();
        for (g, d) in groups.iter().zip(done) {
            for (&k, row) in g.iter().zip(d.into_iter().flatten()) {
                rows[k] = Some(row);
            }
        }
        rows
    });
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
fn summarize<'py>(py: Python<'py>, scenario: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_arg(scenario)?;
    let r = py.detach(|| {
        std::panic::catch_unwind(|| sweep::run_point(&s.inner))
            .unwrap_or_else(|_| Err("internal error: the run panicked".into()))
    });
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

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scenario>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<PyController>()?;
    m.add_class::<vec_env::VecSimulation>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_many, m)?)?;
    m.add_function(wrap_pyfunction!(summarize, m)?)?;
    m.add_function(wrap_pyfunction!(_sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(_sweep_rows, m)?)?;
    m.add("Diverged", m.py().get_type::<Diverged>())?;
    Ok(())
}
