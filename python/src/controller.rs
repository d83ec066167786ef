//! `tetherquad.Controller`: a scenario's built-in controller as a Python
//! callable, for residual policies on the paper's controllers.

use crate::state::{Read, array, control_dict, read_state};
use crate::{scenario_arg, value_error};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tetherquad::physics::controller::{ControlOutput, Controller, Frame, ModelKind};
use tetherquad::physics::state::State;

/// The built-in controller of a scenario, callable from Python as a
/// controller callback: `Controller(scenario)(t, state)` returns `(f, M)`
/// (full model) or `u` (simplified), as the scenario's controller computes
/// them. Used to build residual policies on the paper's controllers.
#[pyclass(name = "Controller", module = "tetherquad")]
#[derive(Clone)]
pub struct PyController {
    controller: Controller,
    model: tetherquad::physics::model::Model,
    state: State,
    /// The ground station's motion, which the controller knows (SPEC §6).
    anchor: tetherquad::physics::environment::Anchor,
}

#[pymethods]
impl PyController {
    /// A copy with everything the law latched (the flexible law's switch
    /// and `y_d`'s start, the feedforward's memo): called alike, the copy
    /// and this give the same bits.
    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Refused, as `Simulation`'s is.
    fn __reduce__(&self) -> PyResult<()> {
        Err(crate::not_picklable("a Controller", "its scenario"))
    }

    #[new]
    fn new(scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        let s = scenario_arg(scenario)?;
        let mut controller = Controller::new(s.inner.controller, &s.inner.model, &s.inner.initial)
            .map_err(value_error)?;
        controller.set_reference(s.inner.reference.clone());
        controller.set_landing(s.inner.landing);
        Ok(Self {
            controller,
            model: s.inner.model.clone(),
            state: s.inner.initial.clone(),
            anchor: s.inner.environment.anchor.clone(),
        })
    }

    /// The controller's input at `(t, state)`; `state` as a Simulation's
    /// controller callback gets it (`q`, `omega`, `R`, `Omega`, all four
    /// required; `x`, `v` checked against them; `t_step`, the time the RK4
    /// step began). The flexible mode decides its law (tracking or
    /// stabilizing) once per step, at `t_step` as a Simulation does, or at
    /// `t` for a state without it.
    fn __call__<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let c = self.output(t, state)?;
        Ok(match self.controller.config().model {
            ModelKind::Full => (c.f, array(py, c.moment.as_slice(), None)?)
                .into_pyobject(py)?
                .into_any(),
            ModelKind::Simplified => array(py, c.u.as_slice(), None)?,
        })
    }

    /// The controller's whole output at `(t, state)`: inputs, errors and references.
    fn evaluate<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let c = self.output(t, state)?;
        control_dict(py, &c)
    }
}

impl PyController {
    /// An elastic tether's state gives its segments' current lengths and
    /// masses (`link_lengths`, `link_masses`): the controller sees them as
    /// its links, as in the native run (SPEC §8).
    fn read_links(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let Ok(d) = state.cast::<PyDict>() else {
            return Ok(());
        };
        let n = self.model.n();
        let get = |key: &str| -> PyResult<Option<Vec<f64>>> {
            let Some(v) = d.get_item(key)? else {
                return Ok(None);
            };
            let v: Vec<f64> = v
                .extract()
                .map_err(|_| value_error(format!("state['{key}'] must be {n} numbers")))?;
            if v.len() != n || v.iter().any(|x| !x.is_finite() || *x <= 0.0) {
                return Err(value_error(format!(
                    "state['{key}'] must be {n} finite numbers > 0, got {v:?}"
                )));
            }
            Ok(Some(v))
        };
        let (lengths, masses) = (get("link_lengths")?, get("link_masses")?);
        if let Some(l) = lengths {
            let mass = match masses {
                Some(m) if m.iter().all(|x| *x == m[0]) => m[0],
                Some(m) => {
                    return Err(value_error(format!(
                        "state['link_masses'] must be equal (an elastic tether's segments), got {m:?}"
                    )));
                }
                None => self.model.link_mass[0],
            };
            self.model.set_links(l.into_iter(), mass);
        }
        // A rigid chain on a winch: the links' l̈/l and l̇/l.
        for (key, slot) in [
            ("stretch_accel", &mut self.model.stretch_accel),
            ("stretch_rate", &mut self.model.stretch_rate),
            ("nominal_length", &mut self.model.nominal_length),
        ] {
            if let Some(v) = d.get_item(key)? {
                let v: f64 = v
                    .extract()
                    .map_err(|_| value_error(format!("state['{key}'] must be a number")))?;
                if !v.is_finite() {
                    return Err(value_error(format!(
                        "state['{key}'] must be finite, got {v}"
                    )));
                }
                *slot = v;
            }
        }
        Ok(())
    }

    /// The controller's output at `(t, state)`, in the frame of the ground
    /// station at `t` as a simulation tells it (`Simulation::update_loads`).
    fn output(&mut self, t: f64, state: &Bound<'_, PyAny>) -> PyResult<ControlOutput> {
        self.read_links(state)?;
        let t_step = read_state(
            state,
            &mut self.state,
            Read::Controller,
            &self.model.link_len,
        )?;
        let frame = self
            .anchor
            .accelerates()
            .then(|| Frame::of(&self.anchor.at(t), self.model.g));
        self.controller.set_frame(frame);
        // The law of the step the state belongs to, as a Simulation fixes it.
        self.controller.begin_step(t_step.unwrap_or(t));
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            self.controller.evaluate(&self.model, t, &self.state)
        }))
        .map_err(|_| PyRuntimeError::new_err("internal error: the controller panicked"))
    }
}
