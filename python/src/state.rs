//! What crosses between Python and the physics at a controller call: the
//! state as a dict of numpy arrays (both ways, checked by key), the input a
//! Python controller returns (checked, then put through the scenario's
//! actuator limits as the native controller's is), the output as a dict.

use crate::convert::{vec3, vec3s};
use crate::value_error;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use tetherquad::csv;
use tetherquad::physics::controller::{ControlOutput, Limits, ModelKind};
use tetherquad::physics::sim::{Sample, Simulation};
use tetherquad::physics::so3::{E3, M3, V3};
use tetherquad::physics::state::State;

/// The input a Python controller returned, checked.
pub(crate) enum Input {
    /// Full model: thrust magnitude and body moment.
    Full(f64, V3),
    /// Simplified model: the inertial thrust.
    Simplified(V3),
}

pub(crate) fn parse_input(ob: &Bound<'_, PyAny>, kind: ModelKind) -> PyResult<Input> {
    let finite = |v: &V3, what: &str| {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(value_error(format!(
                "the controller returned a non-finite {what}: {:?}",
                [v.x, v.y, v.z]
            )))
        }
    };
    match kind {
        ModelKind::Full => {
            let t = ob.cast::<PyTuple>().ok().filter(|t| t.len() == 2).ok_or_else(|| {
                PyTypeError::new_err(
                    "a controller of the full model must return a tuple (f, M): f a number, M 3 numbers",
                )
            })?;
            let f: f64 = t
                .get_item(0)?
                .extract()
                .map_err(|_| PyTypeError::new_err("the controller's f must be a number"))?;
            if !f.is_finite() {
                return Err(value_error(format!(
                    "the controller returned a non-finite f: {f}"
                )));
            }
            let m = vec3(&t.get_item(1)?, "the controller's M")?;
            finite(&m, "M")?;
            Ok(Input::Full(f, m))
        }
        ModelKind::Simplified => {
            let u = vec3(
                ob,
                "a controller of the simplified model must return u, which",
            )?;
            finite(&u, "u")?;
            Ok(Input::Simplified(u))
        }
    }
}

/// Puts a Python controller's input into the controller's output as
/// `Controller::evaluate` would have: the scenario's actuator limits,
/// `u = −f R e3` (full) or `f = ‖u‖` (simplified).
pub(crate) fn apply_input(input: &Input, c: &mut ControlOutput, s: &State, limits: &Limits) {
    match *input {
        Input::Full(f, m) => {
            (c.f, c.moment, c.saturated) = limits.apply_full(f, m);
            c.u = -(s.r * E3) * c.f;
        }
        Input::Simplified(u) => {
            (c.u, c.saturated) = limits.apply_simplified(u);
            c.f = c.u.norm();
        }
    }
    c.u_cmd = c.u;
}

pub(crate) fn array<'py>(
    py: Python<'py>,
    v: &[f64],
    shape: Option<[usize; 2]>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = PyArray1::from_slice(py, v);
    Ok(match shape {
        Some(sh) => a.reshape(sh)?.into_any(),
        None => a.into_any(),
    })
}

pub(crate) fn flat(vs: &[V3]) -> Vec<f64> {
    vs.iter().flat_map(|v| [v.x, v.y, v.z]).collect()
}

/// The state as the Python API shows it: `q`, `omega` (n, 3), `R` (3, 3),
/// `Omega` (3,), `x`, `v` (3,): relative to the ground station, as the
/// controllers see it (inertial for the paper's fixed anchor; the CSV's
/// positions are inertial, SPEC §6).
pub(crate) fn state_dict<'py>(
    py: Python<'py>,
    s: &State,
    link_len: &[f64],
) -> PyResult<Bound<'py, PyDict>> {
    let n = s.n();
    let d = PyDict::new(py);
    d.set_item("q", array(py, &flat(&s.q), Some([n, 3]))?)?;
    d.set_item("omega", array(py, &flat(&s.omega), Some([n, 3]))?)?;
    let r: Vec<f64> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| s.r[(i, j)])
        .collect();
    d.set_item("R", array(py, &r, Some([3, 3]))?)?;
    d.set_item("Omega", array(py, s.big_omega.as_slice(), None)?)?;
    let x = s.position(link_len);
    let v = s.velocity(link_len);
    d.set_item("x", array(py, x.as_slice(), None)?)?;
    d.set_item("v", array(py, v.as_slice(), None)?)?;
    // The flexible law's ∫e_x (beyond the paper; zero without it).
    d.set_item("integral", array(py, s.integral.as_slice(), None)?)?;
    Ok(d)
}

/// The CSV row `smp` of the run `sim` as `{column: value}`: the numbers
/// `tetherquad simulate` writes, under the columns it writes for that run
/// (`Simulation.sample`, `VecSimulation.sample`).
pub(crate) fn sample_dict<'py>(
    py: Python<'py>,
    sim: &Simulation,
    smp: &Sample,
) -> PyResult<Bound<'py, PyDict>> {
    let mut vals = Vec::new();
    csv::values(smp, &mut vals);
    let d = PyDict::new(py);
    let optional = csv::Optional::of_sim(sim);
    for (name, v) in crate::columns(sim.model.n(), optional).iter().zip(vals) {
        d.set_item(name, v)?;
    }
    Ok(d)
}

pub(crate) fn control_dict<'py>(
    py: Python<'py>,
    c: &ControlOutput,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("f", c.f)?;
    d.set_item("M", array(py, c.moment.as_slice(), None)?)?;
    d.set_item("u", array(py, c.u.as_slice(), None)?)?;
    d.set_item("e_q", c.e_q)?;
    d.set_item("e_w", c.e_w)?;
    d.set_item("e_R", c.e_r)?;
    d.set_item("e_Omega", c.e_big_omega)?;
    d.set_item("x_d", c.x_d.map(|x| vec![x.x, x.y, x.z]))?;
    d.set_item("q_d", c.q_d.map(|x| vec![x.x, x.y, x.z]))?;
    d.set_item("tension_d", c.tension_d)?;
    d.set_item("saturated", c.saturated)?;
    Ok(d)
}

/// Who reads a state dict, and so what it must hold.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Read {
    /// `Simulation.set_state`: any of `q`, `omega`, `R`, `Omega` (the rest
    /// keep their values), projected onto the manifold.
    SetState,
    /// `Controller`: all four, as given (RK4's stage states are off the
    /// manifold by design), and `t_step`.
    Controller,
}

/// The keys of a state dict.
pub(crate) const STATE_KEYS: [&str; 4] = ["q", "omega", "R", "Omega"];

/// Reads a state dict (`q`, `omega` (n, 3), `R` (3, 3), `Omega` (3,), and
/// the derived `x`, `v` (3,), which must agree with them) into `out`,
/// checked. An unknown key, or (for a controller) a missing one, is a
/// `ValueError` naming it. Returns `t_step` where the controller's state
/// has it.
pub(crate) fn read_state(
    ob: &Bound<'_, PyAny>,
    out: &mut State,
    read: Read,
    link_len: &[f64],
) -> PyResult<Option<f64>> {
    let d = ob
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("state must be a dict (q, omega, R, Omega)"))?;
    let mut t_step = None;
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| value_error(format!("state keys must be strings, got {k}")))?;
        match key.as_str() {
            "q" | "omega" | "R" | "Omega" | "x" | "v" | "integral" => {}
            // An elastic tether's segments (SPEC §8): read by the controller.
            "link_lengths" | "link_masses" | "stretch_accel" | "stretch_rate"
            | "nominal_length"
                if read == Read::Controller => {}
            "t_step" if read == Read::Controller => {
                let t: f64 = v
                    .extract()
                    .map_err(|_| value_error("state['t_step'] must be a number"))?;
                t_step = Some(t);
            }
            _ => {
                let known = if read == Read::Controller {
                    "q, omega, R, Omega, integral (x, v derived; t_step; link_lengths, link_masses)"
                } else {
                    "q, omega, R, Omega, integral (x, v derived)"
                };
                return Err(value_error(format!(
                    "state has no key '{key}': its keys are {known}"
                )));
            }
        }
    }
    if read == Read::Controller
        && let Some(k) = STATE_KEYS
            .iter()
            .find(|k| !d.contains(**k).unwrap_or(false))
    {
        return Err(value_error(format!(
            "state['{k}'] is missing: a controller needs the whole state (q, omega, R, Omega)"
        )));
    }
    let n = out.n();
    let mut next = out.clone();
    if let Some(q) = d.get_item("q")? {
        let q = vec3s(&q, "state['q']", n)?;
        for (i, v) in q.iter().enumerate() {
            if !(v.iter().all(|x| x.is_finite()) && v.norm() > 1e-12) {
                return Err(value_error(format!(
                    "state['q'][{i}] must be a finite non-zero vector, got {:?}",
                    [v.x, v.y, v.z]
                )));
            }
        }
        next.q = q;
    }
    if let Some(w) = d.get_item("omega")? {
        next.omega = vec3s(&w, "state['omega']", n)?;
    }
    if let Some(r) = d.get_item("R")? {
        let rows = vec3s(&r, "state['R']", 3)?;
        next.r = M3::from_rows(&[
            rows[0].transpose(),
            rows[1].transpose(),
            rows[2].transpose(),
        ]);
    }
    if let Some(w) = d.get_item("Omega")? {
        next.big_omega = vec3(&w, "state['Omega']")?;
    }
    if let Some(i) = d.get_item("integral")? {
        next.integral = vec3(&i, "state['integral']")?;
    }
    if !next.is_finite() {
        return Err(value_error("the state must be finite"));
    }
    // x and v are derived from q and ω: a value that disagrees was meant
    // to change something it cannot.
    let scale = 1e-9 * (1.0 + link_len.iter().sum::<f64>());
    for (key, derived) in [
        ("x", next.position(link_len)),
        ("v", next.velocity(link_len)),
    ] {
        if let Some(given) = d.get_item(key)? {
            let given = vec3(&given, &format!("state['{key}']"))?;
            let gap = (given - derived).norm();
            if gap.is_nan() || gap > scale * (1.0 + derived.norm()) {
                return Err(value_error(format!(
                    "state['{key}'] = {:?} disagrees with q and omega, from which it follows ({:?}): set q and omega instead",
                    [given.x, given.y, given.z],
                    [derived.x, derived.y, derived.z]
                )));
            }
        }
    }
    if read == Read::SetState {
        next.project();
    }
    *out = next;
    Ok(t_step)
}
