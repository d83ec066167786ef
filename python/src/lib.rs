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
mod interrupt;
mod runs;
mod simulation;
mod state;
mod sweeps;
mod vec_env;

use controller::PyController;
pub(crate) use runs::diverged;
use simulation::Simulation;

use convert::{from_toml_value, to_toml_value};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use tetherquad::physics::controller::ModelKind;
use tetherquad::physics::scenario::{FromTomlError, LoadError, Scenario as RsScenario};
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

/// Why a run cannot be pickled (`what`: the object; `build`: what to
/// build it from in another process), for each `__reduce__`: its native
/// state has no file format, and `copy.deepcopy` copies it.
pub(crate) fn not_picklable(what: &str, build: &str) -> PyErr {
    pyo3::exceptions::PyTypeError::new_err(format!(
        "{what} cannot be pickled: copy.deepcopy copies it within a process; in another \
         process, build it from {build}"
    ))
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
pub(crate) fn columns(n: usize, optional: csv::Optional) -> Vec<String> {
    csv::header_with(n, optional)
        .trim_end()
        .split(',')
        .map(str::to_owned)
        .collect()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // numpy's C API is fetched on first use, by importing numpy: done here,
    // at import, so it is never first fetched with a KeyboardInterrupt
    // pending (the `numpy` crate panics when that import raises).
    let _ = numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add_class::<Scenario>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<PyController>()?;
    m.add_class::<vec_env::VecSimulation>()?;
    m.add_function(wrap_pyfunction!(runs::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(runs::simulate_many, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::summarize, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::_sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::_sweep_rows, m)?)?;
    m.add("Diverged", m.py().get_type::<Diverged>())?;
    Ok(())
}
