//! Whole runs from Python: `simulate` and `simulate_many` (runs of one n
//! that fit stepped four (eight with AVX-512) at a time in SIMD lanes), their rows as the CSV
//! has them, and the scoped threads that run a batch.

use crate::interrupt::{Interrupt, detached};
use crate::{Diverged, Scenario, columns, scenario_arg, value_error};
use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use tetherquad::csv;
use tetherquad::physics::controller::ControllerError;
use tetherquad::physics::scenario::Scenario as RsScenario;
use tetherquad::physics::sim::{Sample, SimError};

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

/// The rows of each of `group` (a diverged run's up to then), stepped
/// together in SIMD lanes where they can be ([`tetherquad::physics::run::run_group`]): the same rows,
/// bit for bit. `stop` ends them early ([`Interrupt`]).
fn run_group_rows(
    group: &[&RsScenario],
    record_every: u64,
    stop: &dyn Fn() -> bool,
) -> Vec<RunEnd> {
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut rows: Vec<Rows> = group.iter().map(|s| Rows::new(s)).collect();
        let mut scratch = Vec::new();
        let ends = tetherquad::physics::run::run_group_until::<ControllerError>(
            group,
            record_every,
            |k, smp| {
                rows[k].push(smp, &mut scratch);
                Ok(())
            },
            stop,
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
pub(crate) fn diverged(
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
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    record_every: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_arg(scenario)?;
    let every = check_record_every(record_every)?;
    let end = detached(py, s.inner.steps(), |stop| {
        run_group_rows(&[&s.inner], every, stop).remove(0)
    })?;
    end_to_py(py, &s.shown, end)
}

/// Runs many scenarios in parallel on `threads` threads (default: all
/// cores) with the GIL released; returns one `simulate` result per
/// scenario, in input order. If a run diverges, `Diverged` is raised for
/// the first such scenario (its `index` attribute says which), after all
/// have run. With `lanes` (the default), runs of the same n that can
/// ([`tetherquad::physics::run::lanes_fit`]: the rigid chain under `none`
/// or `open-loop`, no ground) are stepped four (eight with AVX-512) at a time in SIMD
/// lanes, with the same results bit for bit; `lanes=False` runs each
/// alone (to compare).
#[pyfunction]
#[pyo3(signature = (scenarios, threads = None, record_every = 1, lanes = true))]
pub(crate) fn simulate_many<'py>(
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
    let interrupt = Interrupt::default();
    let ends = py.detach(|| {
        in_lane_groups(&inner, threads, lanes, &interrupt, |g| {
            run_group_rows(g, every, &|| interrupt.stopped())
        })
    });
    let ends = interrupt.result(ends)?;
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

/// `f` of each group of `scenarios` on `threads` threads: with `lanes`,
/// the groups of [`tetherquad::physics::run::lane_groups`] (runs that fit
/// go four (eight with AVX-512) at a time in SIMD lanes), else each alone. One result per
/// scenario, in input order; `None` where a worker died. The calling
/// thread waits with `interrupt` ([`parallel`]): `f` should stop its runs
/// once [`Interrupt::stopped`].
pub(crate) fn in_lane_groups<R: Send>(
    scenarios: &[&RsScenario],
    threads: usize,
    lanes: bool,
    interrupt: &Interrupt,
    f: impl Fn(&[&RsScenario]) -> Vec<R> + Sync,
) -> Vec<Option<R>> {
    let groups = if lanes {
        tetherquad::physics::run::lane_groups(scenarios, threads)
    } else {
        (0..scenarios.len()).map(|k| vec![k]).collect()
    };
    let done = parallel(&groups, threads, interrupt, |g| {
        let group: Vec<&RsScenario> = g.iter().map(|&k| scenarios[k]).collect();
        f(&group)
    });
    let mut out: Vec<Option<R>> = scenarios.iter().map(|_| None).collect();
    for (g, d) in groups.iter().zip(done) {
        for (&k, r) in g.iter().zip(d.into_iter().flatten()) {
            out[k] = Some(r);
        }
    }
    out
}

/// `f` of every item on `threads` scoped threads (work stealing by an
/// atomic counter); results in input order, `None` where a worker died
/// (the callers' `f` catch their own panics, so only a bug gives one) or
/// was not begun after an interrupt. The calling thread runs Python's
/// signal handlers while it waits ([`Interrupt::check`], every 20 ms),
/// and the workers take no new item once [`Interrupt::stopped`].
fn parallel<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    interrupt: &Interrupt,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<Option<R>> {
    /// Says that its worker ended, even by a panic.
    struct Ended(mpsc::Sender<()>);
    impl Drop for Ended {
        fn drop(&mut self) {
            let _ = self.0.send(());
        }
    }
    let next = AtomicUsize::new(0);
    let threads = threads.clamp(1, items.len().max(1));
    let (tx, rx) = mpsc::channel();
    let (f, next) = (&f, &next);
    let parts: Vec<Vec<(usize, R)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                let ended = Ended(tx.clone());
                scope.spawn(move || {
                    let _ended = ended;
                    let mut mine = Vec::new();
                    while !interrupt.stopped() {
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
        drop(tx);
        crate::interrupt::wait(&rx, handles.len(), interrupt);
        handles.into_iter().filter_map(|h| h.join().ok()).collect()
    });
    let mut out: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
    for (k, r) in parts.into_iter().flatten() {
        out[k] = Some(r);
    }
    out
}
