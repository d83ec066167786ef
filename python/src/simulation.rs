//! `tetherquad.Simulation`: a run in progress, stepped from Python, driven
//! by its scenario's controller or by a Python callable at every RK4 stage.

use crate::state::{
    Input, Read, apply_input, array, parse_input, read_state, sample_dict, state_dict,
};
use crate::{Scenario, diverged, dotted_pairs, scenario_arg, value_error};
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tetherquad::physics::controller::{ControlOutput, ModelKind};
use tetherquad::physics::model::Model;
use tetherquad::physics::run::STOP_EVERY;
use tetherquad::physics::sim::{Sample, Simulation as RsSimulation};
use tetherquad::physics::state::State;

/// A simulation in progress: step it, read its state and samples, change
/// its gains, or drive it with a Python controller.
#[pyclass(name = "Simulation", module = "tetherquad")]
pub struct Simulation {
    sim: RsSimulation,
    scenario: Scenario,
    controller: Option<Py<PyAny>>,
    sample: Sample,
}

impl Simulation {
    /// [`Simulation::step`] with a Python controller, called at every RK4
    /// stage (its exceptions, KeyboardInterrupt too, stop the call).
    fn step_with_python(&mut self, py: Python<'_>, k: i64) -> PyResult<()> {
        let shown = self.scenario.shown.clone();
        let Some(ctrl) = self.controller.as_ref().map(|c| c.clone_ref(py)) else {
            return Ok(());
        };
        let ctrl = ctrl.bind(py);
        for _ in 0..k {
            // The step's start: where it is restored to, and each stage's `t_step`.
            let (state, t0, steps) = (self.sim.state.clone(), self.sim.t, self.sim.steps);
            // An elastic tether's state is its nodes, a drum's its own: kept
            // whole to restore.
            let whole =
                (self.sim.cable().is_some() || self.sim.reel().is_some()).then(|| self.sim.clone());
            let elastic = self.links_vary();
            let mut failure: Option<PyErr> = None;
            let kind = self.sim.controller.config().model;
            let limits = self.sim.controller.config().limits;
            let mut hook = |t: f64, m: &Model, s: &State, c: &mut ControlOutput| {
                if failure.is_some() {
                    return;
                }
                match call_controller(py, ctrl, (t, t0), s, m, elastic, kind) {
                    Ok(input) => apply_input(&input, c, s, &limits),
                    Err(e) => failure = Some(e),
                }
            };
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                self.sim.step_with(&mut hook)
            }))
            .map_err(|_| PyRuntimeError::new_err("internal error: the step panicked"))?;
            if let Some(e) = failure {
                match whole {
                    Some(before) => self.sim = before,
                    None => {
                        self.sim.state = state;
                        self.sim.t = t0;
                        self.sim.steps = steps;
                    }
                }
                return Err(e);
            }
            r.map_err(|e| diverged(py, &shown, &e, None))?;
        }
        Ok(())
    }
}

#[pymethods]
impl Simulation {
    /// `controller`: None (the scenario's controller), or a callable
    /// `(t, state) -> (f, M)` (full model) or `-> u` (simplified), called at
    /// every RK4 stage with `state` as `state()` gives it plus `t_step`, the
    /// time the RK4 step began (pass the dict on to `tetherquad.Controller`
    /// as it is: the flexible law is fixed per step from it). Its input
    /// replaces the scenario controller's (which still gives the error
    /// columns of `sample()`); the scenario's actuator limits apply.
    ///
    /// `reference`: None (the scenario's), or a callable `t -> (p, ṗ, p̈)`
    /// (three 3-sequences, SPEC §9) that replaces the law's path: the
    /// flexible law tracks `x_d = p`, the taut law follows `q_d = p/‖p‖`.
    /// It is sampled every 10 ms over the scenario's duration plus 1 s when
    /// the Simulation is made, and joined by quintic Hermite pieces that
    /// match `p`, `ṗ` and `p̈` at every sample (beyond, the path goes on
    /// straight at its last rate); a `[reference] tension` schedule stays.
    #[new]
    #[pyo3(signature = (scenario, controller = None, reference = None))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        controller: Option<Bound<'_, PyAny>>,
        reference: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let scenario = scenario_arg(scenario)?;
        if let Some(c) = &controller
            && !c.is_callable()
        {
            return Err(PyTypeError::new_err(format!(
                "controller must be callable (t, state) -> (f, M) or u, got {}",
                c.get_type().name()?
            )));
        }
        let mut sim = RsSimulation::from_scenario(&scenario.inner).map_err(value_error)?;
        if let Some(f) = &reference {
            let r = sampled_reference(f, &scenario.inner)?;
            sim.controller.set_reference(Some(std::sync::Arc::new(r)));
        }
        let sample = sim.sample();
        Ok(Self {
            sim,
            scenario,
            controller: controller.map(Bound::unbind),
            sample,
        })
    }

    /// Advances `k` steps of dt. A diverged step raises `Diverged` (the
    /// state is left where it diverged); an exception in the controller
    /// stops the run and propagates, the state left at the last whole step.
    #[pyo3(signature = (k = 1))]
    fn step(slf: &Bound<'_, Self>, k: i64) -> PyResult<()> {
        let py = slf.py();
        if k < 0 {
            return Err(value_error(format!("k must be ≥ 0, got {k}")));
        }
        let has_controller = slf.borrow().controller.is_some();
        if has_controller {
            return slf.borrow_mut().step_with_python(py, k);
        }
        let shown = slf.borrow().scenario.shown.clone();
        let mut left = k as u64;
        // A long call on Python's main thread goes in slices of about
        // SLICE, the GIL released in each and Python's signal handlers run
        // between them with this Simulation free (a handler may read it):
        // Ctrl+C stops the call at the last whole step, as a controller's
        // exception does. A short call (a loop of `step()`), or one on
        // another thread (where no handler runs), is one slice.
        let sliced = left > crate::interrupt::LONG && crate::interrupt::on_main_thread(py)?;
        while left > 0 {
            let mut me = slf.borrow_mut();
            let sim = &mut me.sim;
            let r = py.detach(|| {
                let t0 = std::time::Instant::now();
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    let mut done = 0u64;
                    while done < left {
                        sim.step()?;
                        done += 1;
                        if sliced
                            && done.is_multiple_of(STOP_EVERY)
                            && t0.elapsed() >= crate::interrupt::SLICE
                        {
                            break;
                        }
                    }
                    Ok(done)
                }))
            });
            drop(me);
            match r {
                Ok(Ok(done)) => left -= done,
                Ok(Err(e)) => return Err(diverged(py, &shown, &e, None)),
                Err(_) => {
                    return Err(PyRuntimeError::new_err("internal error: the step panicked"));
                }
            }
            if left > 0 {
                py.check_signals()?;
            }
        }
        Ok(())
    }

    /// Simulated time, s.
    #[getter]
    fn t(&self) -> f64 {
        self.sim.t
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.sim.steps
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.sim.dt
    }

    /// The scenario it runs (with any gains set since).
    #[getter]
    fn scenario(&self) -> Scenario {
        self.scenario.clone()
    }

    /// The state now: `q`, `omega` (n, 3), `R` (3, 3), `Omega` (3,), `x`, `v` (3,).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, &self.sim.state, &self.sim.model.link_len)
    }

    /// Replaces the state (keys as `state()` gives them; missing keys keep
    /// their value; `x`, `v` must agree with `q`, `omega`; an unknown key is
    /// a `ValueError`), projected onto the manifold.
    fn set_state(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let sim = &mut self.sim;
        if sim.cable().is_some() {
            return Err(value_error(
                "set_state: an elastic tether's state is its nodes' positions and velocities, which set_state does not set (give the scenario's [initial] instead)",
            ));
        }
        read_state(state, &mut sim.state, Read::SetState, &sim.model.link_len)?;
        // The sensors' past states and held command were of the old state.
        sim.reset_sensors();
        Ok(())
    }

    /// One CSV row of the current instant, as `{column: float}` (what the
    /// controller — a Python one included — applies now).
    fn sample<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match self.controller.as_ref().map(|c| c.clone_ref(py)) {
            None => self.sim.sample_into(&mut self.sample),
            Some(ctrl) => {
                let ctrl = ctrl.bind(py);
                let kind = self.sim.controller.config().model;
                let limits = self.sim.controller.config().limits;
                let elastic = self.links_vary();
                let mut failure: Option<PyErr> = None;
                let t0 = self.sim.t;
                let mut hook =
                    |t: f64, m: &Model, s: &State, c: &mut ControlOutput| match call_controller(
                        py,
                        ctrl,
                        (t, t0),
                        s,
                        m,
                        elastic,
                        kind,
                    ) {
                        Ok(input) => apply_input(&input, c, s, &limits),
                        Err(e) => failure = Some(e),
                    };
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    self.sim.sample_into_with(&mut self.sample, &mut hook)
                }))
                .map_err(|_| PyRuntimeError::new_err("internal error: the sample panicked"))?;
                if let Some(e) = failure {
                    return Err(e);
                }
            }
        }
        sample_dict(py, &self.sim, &self.sample)
    }

    /// Changes controller keys live (dotted, as `Scenario.with_values`:
    /// `{"controller.taut.kq": 20.0}`), validated as a scenario is; the run
    /// goes on from where it is.
    fn set_gains(&mut self, values: &Bound<'_, PyAny>) -> PyResult<()> {
        let pairs = dotted_pairs(values)?;
        if let Some((k, _)) = pairs.iter().find(|(k, _)| !k.starts_with("controller.")) {
            return Err(value_error(format!(
                "set_gains changes controller keys only (controller.…), got {k:?}"
            )));
        }
        let next = self.scenario.with_values(values)?;
        self.sim
            .controller
            .set_config(
                next.inner.controller,
                &self.sim.model,
                &self.sim.state,
                self.sim.t,
            )
            .map_err(value_error)?;
        self.scenario = next;
        Ok(())
    }

    /// Commands the winch's reel speed from now on (m/s, > 0 pays out;
    /// SPEC §8), within its limits: the drum takes it up at its
    /// acceleration limit and lag, as the window's buttons do. Needs a
    /// `[winch]` in the scenario (its mode becomes "speed").
    fn set_reel_speed(&mut self, speed: f64) -> PyResult<()> {
        if !speed.is_finite() {
            return Err(value_error(format!("speed must be finite, got {speed}")));
        }
        let Some(w) = self.sim.winch() else {
            return Err(value_error(format!(
                "{} has no [winch]: there is no drum to command",
                self.scenario.shown
            )));
        };
        let w = tetherquad::physics::winch::Winch {
            mode: tetherquad::physics::winch::WinchMode::Speed(vec![(0.0, speed)]),
            ..w.clone()
        };
        self.sim.set_winch(Some(w));
        Ok(())
    }

    /// A copy of the run as it is now: stepped alike, the copy and this
    /// give the same bits, and neither sees the other's steps. A Python
    /// controller is shared (`copy.copy`) or deep-copied with `memo`
    /// (`copy.deepcopy`), as Python copies an attribute.
    fn __copy__(&self, py: Python<'_>) -> Self {
        Self {
            sim: self.sim.clone(),
            scenario: self.scenario.clone(),
            controller: self.controller.as_ref().map(|c| c.clone_ref(py)),
            sample: self.sample.clone(),
        }
    }

    /// The copy is in `memo` before its controller is copied, so a
    /// controller that refers back to its simulation refers to the copy
    /// (as Python's own `copy.deepcopy` of an object does).
    fn __deepcopy__(slf: &Bound<'_, Self>, memo: &Bound<'_, PyAny>) -> PyResult<Py<Self>> {
        let py = slf.py();
        let (bare, controller) = {
            let me = slf.borrow();
            let controller = me.controller.as_ref().map(|c| c.clone_ref(py));
            (
                Self {
                    controller: None,
                    ..me.__copy__(py)
                },
                controller,
            )
        };
        let copy = Py::new(py, bare)?;
        let id = py.import("builtins")?.getattr("id")?.call1((slf,))?;
        memo.set_item(id, copy.clone_ref(py))?;
        if let Some(c) = controller {
            let c = py
                .import("copy")?
                .call_method1("deepcopy", (c.bind(py), memo))?
                .unbind();
            copy.borrow_mut(py).controller = Some(c);
        }
        Ok(copy)
    }

    /// Refused, as `VecSimulation`'s is.
    fn __reduce__(&self) -> PyResult<()> {
        Err(crate::not_picklable("a Simulation", "its scenario"))
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation(t={}, steps={}, links={}, python_controller={})",
            self.sim.t,
            self.sim.steps,
            self.sim.model.n(),
            self.controller.is_some()
        )
    }
}

impl Simulation {
    /// Whether the links' lengths change in the run (an elastic tether, a
    /// rigid chain on a winch): the controller's state then carries them.
    fn links_vary(&self) -> bool {
        self.sim.cable().is_some() || self.sim.reel().is_some()
    }
}

/// Calls the Python controller at one RK4 stage and checks what it returns.
/// Spacing of the samples of a Python reference, s.
const REFERENCE_SPACING: f64 = 0.01;

/// A Python `reference(t) -> (p, ṗ, p̈)` sampled into quintic Hermite
/// pieces (see `Simulation.__new__`).
fn sampled_reference(
    f: &Bound<'_, PyAny>,
    s: &tetherquad::physics::scenario::Scenario,
) -> PyResult<tetherquad::physics::reference::Reference> {
    use tetherquad::physics::controller::Mode;
    use tetherquad::physics::reference::{Points, Reference, Spline};
    if !f.is_callable() {
        return Err(PyTypeError::new_err(format!(
            "reference must be callable t -> (p, p_dot, p_ddot), got {}",
            f.get_type().name()?
        )));
    }
    if !matches!(s.controller.mode, Mode::Taut(_) | Mode::Flexible(_)) {
        return Err(value_error(
            "a reference needs [controller] mode = \"taut\" or \"flexible\"",
        ));
    }
    let count = ((s.duration + 1.0) / REFERENCE_SPACING).ceil() as usize;
    let mut samples = Vec::with_capacity(count + 1);
    for k in 0..=count {
        let t = k as f64 * REFERENCE_SPACING;
        let r = f.call1((t,))?;
        let parts: Vec<Bound<'_, PyAny>> =
            r.try_iter().and_then(|i| i.collect()).map_err(|_| {
                PyTypeError::new_err(format!("reference({t}) must return (p, p_dot, p_ddot)"))
            })?;
        if parts.len() != 3 {
            return Err(value_error(format!(
                "reference({t}) must return 3 vectors (p, p_dot, p_ddot), got {}",
                parts.len()
            )));
        }
        let v = |i: usize, what: &str| {
            crate::convert::vec3(&parts[i], &format!("reference({t}) {what}"))
        };
        let (p, pd, pdd) = (v(0, "p")?, v(1, "p_dot")?, v(2, "p_ddot")?);
        if matches!(s.controller.mode, Mode::Taut(_)) && p.norm() < 1e-9 {
            return Err(value_error(format!(
                "reference({t}) p is zero: the taut law follows the direction p/|p|"
            )));
        }
        samples.push((t, p, pd, pdd));
    }
    let path = Spline::hermite(&samples).map_err(value_error)?;
    let tension = s
        .reference
        .as_ref()
        .map(|r| r.tension.clone())
        .unwrap_or_default();
    Ok(Reference {
        path: Some(path),
        points: Points::Either,
        tension,
    })
}

/// `t_step`: when the RK4 step began (a state key, so that
/// `tetherquad.Controller` fixes its law once per step as the native run does).
fn call_controller(
    py: Python<'_>,
    ctrl: &Bound<'_, PyAny>,
    (t, t_step): (f64, f64),
    s: &State,
    model: &Model,
    elastic: bool,
    kind: ModelKind,
) -> PyResult<Input> {
    let d = state_dict(py, s, &model.link_len)?;
    if elastic {
        // The segments' (or the reeled links') current lengths and masses,
        // and the links' stretch, as the built-in controller sees them
        // (SPEC §8).
        d.set_item("link_lengths", array(py, &model.link_len, None)?)?;
        d.set_item("link_masses", array(py, &model.link_mass, None)?)?;
        d.set_item("stretch_accel", model.stretch_accel)?;
        d.set_item("stretch_rate", model.stretch_rate)?;
        d.set_item("nominal_length", model.nominal_length)?;
    }
    d.set_item("t_step", t_step)?;
    let out = ctrl.call1((t, d))?;
    parse_input(&out, kind)
}
