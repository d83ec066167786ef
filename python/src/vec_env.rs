//! `tetherquad._native.VecSimulation`: many runs of one scenario stepped
//! together in native code, the engine of `tetherquad.gym.TetherVecEnv`
//! and (a batch of one) of `TetherEnv`. Each run is the scenario's own
//! controller plus a residual held over the control step, or the raw
//! input, applied at every RK4 stage without a Python call: the same
//! [`apply_input`] on the same numbers as a Python callback adding the
//! residual to `tetherquad.Controller` would return, bit for bit
//! (`python/tests/test_gym.py` holds the two equal). The runs are split
//! over threads with the GIL released.

use crate::state::{Input, Read, apply_input, read_state, sample_dict, state_dict};
use crate::{Scenario, value_error};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tetherquad::physics::controller::{ControlOutput, ModelKind};
use tetherquad::physics::model::Model;
use tetherquad::physics::sim::{Sample, Simulation as RsSimulation};
use tetherquad::physics::so3::V3;
use tetherquad::physics::state::State;
use tetherquad::physics::winch::{Winch, WinchMode};

/// How an action becomes the input (`TetherEnv`'s `action` and scales).
#[derive(Clone, Copy, Debug)]
struct Actuation {
    residual: bool,
    full: bool,
    f_scale: f64,
    m_scale: f64,
    /// `m_T g`: the raw full model's thrust about hover.
    hover: f64,
    /// m/s per unit of the last action component, with `reel=`.
    reel: Option<f64>,
}

impl Actuation {
    /// The input for action `a` on the controller's output `c`, as
    /// `TetherEnv._control` returns it.
    fn input(&self, a: &[f64], c: &ControlOutput) -> Input {
        if self.full {
            let (f, m) = (
                a[0] * self.f_scale,
                V3::new(a[1], a[2], a[3]) * self.m_scale,
            );
            if self.residual {
                Input::Full(c.f + f, c.moment + m)
            } else {
                Input::Full(self.hover + f, m)
            }
        } else {
            let u = V3::new(a[0], a[1], a[2]) * self.f_scale;
            if self.residual {
                Input::Simplified(c.u + u)
            } else {
                Input::Simplified(u)
            }
        }
    }
}

/// Many runs of one scenario, stepped together.
#[pyclass(name = "VecSimulation", module = "tetherquad")]
#[derive(Clone)]
pub struct VecSimulation {
    scenario: Scenario,
    sims: Vec<RsSimulation>,
    samples: Vec<Sample>,
    act: Actuation,
    substeps: u64,
    threads: usize,
    /// Each run's last outcome (buffers reused from step to step).
    outs: Vec<Outcome>,
}

/// What one control step of one run gave.
#[derive(Clone, Default)]
struct Outcome {
    obs: Vec<f64>,
    ex2: f64,
    et: f64,
    t: f64,
    diverged: Option<String>,
}

impl VecSimulation {
    fn fresh(&self) -> PyResult<RsSimulation> {
        let mut sim = RsSimulation::from_scenario(&self.scenario.inner).map_err(value_error)?;
        // As `tetherquad.Simulation` does when it is built.
        let _ = sim.sample();
        Ok(sim)
    }

    fn obs_len(&self) -> usize {
        18 + 6 * self.scenario.inner.model.n() + 1 + if self.act.reel.is_some() { 2 } else { 0 }
    }

    fn run(&self, i: usize) -> PyResult<usize> {
        if i < self.sims.len() {
            Ok(i)
        } else {
            Err(value_error(format!("run {i} of {}", self.sims.len())))
        }
    }

    fn action_len(&self) -> usize {
        (if self.act.full { 4 } else { 3 }) + usize::from(self.act.reel.is_some())
    }
}

/// `TetherEnv._observe` of a run whose sample is `smp`: the observation,
/// `‖e_x‖²` and `T − T_d` (0 without a T_d). The sample's fields are the
/// numbers of the CSV row that `TetherEnv` reads (`csv::values`).
fn observe(sim: &RsSimulation, smp: &Sample, reel: bool, out: &mut Outcome) {
    let s = &sim.state;
    let link_len = &sim.model.link_len;
    let (x, v) = (s.position(link_len), s.velocity(link_len));
    let xd = smp.control.x_d.unwrap_or_default();
    let e = [x.x - xd.x, x.y - xd.y, x.z - xd.z];
    let (tension, tension_d) = (smp.tension, smp.control.tension_d.unwrap_or(0.0));
    out.obs.clear();
    out.obs.extend_from_slice(&e);
    out.obs.extend_from_slice(v.as_slice());
    for i in 0..3 {
        for j in 0..3 {
            out.obs.push(s.r[(i, j)]);
        }
    }
    out.obs.extend_from_slice(s.big_omega.as_slice());
    for q in &s.q {
        out.obs.extend_from_slice(q.as_slice());
    }
    for w in &s.omega {
        out.obs.extend_from_slice(w.as_slice());
    }
    let et = if tension_d != 0.0 {
        tension - tension_d
    } else {
        0.0
    };
    out.obs.push(et);
    if reel {
        out.obs.extend([smp.length, smp.reel_speed]);
    }
    out.ex2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    out.et = et;
    out.t = sim.t;
}

/// One control step of one run with action `a`: the reel command, then
/// `substeps` steps with the input held, then the observation.
#[allow(clippy::too_many_arguments)]
fn control_step(
    sim: &mut RsSimulation,
    smp: &mut Sample,
    a: &[f64],
    act: Actuation,
    substeps: u64,
    shown: &str,
    out: &mut Outcome,
) {
    if let Some(scale) = act.reel {
        let speed = a[a.len() - 1] * scale;
        if let Some(w) = sim.winch() {
            let w = Winch {
                mode: WinchMode::Speed(vec![(0.0, speed)]),
                ..w.clone()
            };
            sim.set_winch(Some(w));
        }
    }
    let limits = sim.controller.config().limits;
    let mut hook = |_t: f64, _m: &Model, s: &State, c: &mut ControlOutput| {
        let input = act.input(a, c);
        apply_input(&input, c, s, &limits);
    };
    for _ in 0..substeps {
        if let Err(e) = sim.step_with(&mut hook) {
            out.diverged = Some(format!("{shown}: {e}"));
            out.t = sim.t;
            return;
        }
    }
    out.diverged = None;
    sim.sample_into_with(smp, &mut hook);
    observe(sim, smp, act.reel.is_some(), out);
}

#[pymethods]
impl VecSimulation {
    /// `num_envs` runs of `scenario`, each stepped `substeps` steps per
    /// control step; the action as `TetherEnv` takes it (`residual`, the
    /// scales, `hover` = m_T g, `reel` m/s or None); `threads` (default:
    /// the machine's cores).
    #[new]
    #[pyo3(signature = (scenario, num_envs, residual, substeps, f_scale, m_scale, hover, reel = None, threads = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &Bound<'_, PyAny>,
        num_envs: usize,
        residual: bool,
        substeps: u64,
        f_scale: f64,
        m_scale: f64,
        hover: f64,
        reel: Option<f64>,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        let scenario = crate::scenario_arg(scenario)?;
        if num_envs == 0 || substeps == 0 {
            return Err(value_error("num_envs and substeps must be ≥ 1"));
        }
        let act = Actuation {
            residual,
            full: scenario.inner.controller.model == ModelKind::Full,
            f_scale,
            m_scale,
            hover,
            reel,
        };
        let threads = threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .clamp(1, num_envs);
        let mut me = Self {
            scenario,
            sims: Vec::new(),
            samples: Vec::new(),
            act,
            substeps,
            threads,
            outs: Vec::new(),
        };
        for _ in 0..num_envs {
            let mut sim = me.fresh()?;
            let smp = sim.sample();
            me.sims.push(sim);
            me.samples.push(smp);
        }
        Ok(me)
    }

    /// A copy of every run as it is now (state, controller, sensors, winch,
    /// time): stepped alike, the copy and this give the same bits, and
    /// neither sees the other's steps. What `copy.deepcopy` of a
    /// `TetherEnv` or `TetherVecEnv` calls (a search branching from a state).
    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Pickling would have to carry every part of a run's state; refused
    /// with what to do instead.
    fn __reduce__(&self) -> PyResult<()> {
        Err(crate::not_picklable(
            "a VecSimulation (the native runs of TetherEnv / TetherVecEnv)",
            "the env's arguments",
        ))
    }

    /// Starts run `i` afresh, its state then set from `state` (a dict as
    /// `Simulation.set_state` takes it) if given; returns its observation
    /// with the zero action's input (as `TetherEnv.reset` does).
    #[pyo3(signature = (i, state = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        i: usize,
        state: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.run(i)?;
        let mut sim = self.fresh()?;
        if let Some(st) = state {
            let link_len = sim.model.link_len.clone();
            read_state(st, &mut sim.state, Read::SetState, &link_len)?;
            sim.reset_sensors();
        }
        let zero = vec![0.0; self.action_len()];
        let act = self.act;
        let limits = sim.controller.config().limits;
        let mut hook = |_t: f64, _m: &Model, s: &State, c: &mut ControlOutput| {
            apply_input(&act.input(&zero, c), c, s, &limits);
        };
        // (Into the run's own buffer: no extra sample before the hook's.)
        let smp = &mut self.samples[i];
        sim.sample_into_with(smp, &mut hook);
        let mut out = Outcome::default();
        observe(&sim, smp, self.act.reel.is_some(), &mut out);
        self.sims[i] = sim;
        Ok(PyArray1::from_vec(py, out.obs))
    }

    /// One control step of every run with `actions` (num_envs, A), or of
    /// those `active` says: `(obs (num_envs, D), ‖e_x‖², T − T_d, t,
    /// diverged)`, `diverged[i]` the message of a run that diverged (its
    /// observation then zeros), else None (a run left out: zeros).
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (actions, active = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        active: Option<Vec<bool>>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Vec<Option<String>>,
    )> {
        let a = actions.as_array();
        let (n, width) = (self.sims.len(), self.action_len());
        if a.shape() != [n, width] {
            return Err(value_error(format!(
                "actions must be ({n}, {width}), got {:?}",
                a.shape()
            )));
        }
        let rows: Vec<f64> = a.iter().copied().collect();
        let active = active.unwrap_or_else(|| vec![true; n]);
        if active.len() != n {
            return Err(value_error(format!("active must have {n} entries")));
        }
        // The outcomes' buffers live from step to step.
        let mut outs = std::mem::take(&mut self.outs);
        outs.resize_with(n, Outcome::default);
        let (act, substeps) = (self.act, self.substeps);
        let shown = self.scenario.shown.clone();
        let chunk = n.div_ceil(self.threads);
        let sims = &mut self.sims;
        let samples = &mut self.samples;
        let ok = py.detach(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let run = |sims: &mut [RsSimulation],
                           smps: &mut [Sample],
                           rows: &[f64],
                           outs: &mut [Outcome],
                           active: &[bool]| {
                    for ((((sim, smp), a), out), &on) in sims
                        .iter_mut()
                        .zip(smps)
                        .zip(rows.chunks(width))
                        .zip(outs)
                        .zip(active)
                    {
                        if on {
                            control_step(sim, smp, a, act, substeps, &shown, out);
                        } else {
                            (out.ex2, out.et, out.t) = (0.0, 0.0, 0.0);
                        }
                    }
                };
                std::thread::scope(|scope| {
                    let mut parts = sims
                        .chunks_mut(chunk)
                        .zip(samples.chunks_mut(chunk))
                        .zip(rows.chunks(chunk * width))
                        .zip(outs.chunks_mut(chunk))
                        .zip(active.chunks(chunk));
                    // The first part on this thread, the others on their own.
                    let first = parts.next();
                    for ((((sims, smps), rows), outs), active) in parts {
                        scope.spawn(move || run(sims, smps, rows, outs, active));
                    }
                    if let Some(((((sims, smps), rows), outs), active)) = first {
                        run(sims, smps, rows, outs, active);
                    }
                });
            }))
            .is_ok()
        });
        if !ok {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "internal error: a step panicked",
            ));
        }
        let d = self.obs_len();
        let mut obs = vec![0.0; n * d];
        for (k, o) in outs.iter().enumerate() {
            if o.diverged.is_none() && active[k] {
                obs[k * d..(k + 1) * d].copy_from_slice(&o.obs);
            }
        }
        let obs = PyArray1::from_vec(py, obs).reshape([n, d])?;
        let ex2 = PyArray1::from_iter(py, outs.iter().map(|o| o.ex2));
        let et = PyArray1::from_iter(py, outs.iter().map(|o| o.et));
        let t = PyArray1::from_iter(py, outs.iter().map(|o| o.t));
        let diverged = outs.iter_mut().map(|o| o.diverged.take()).collect();
        self.outs = outs;
        Ok((obs, ex2, et, t, diverged))
    }

    /// Run `i`'s state now, as `Simulation.state` gives it.
    fn state<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        let sim = &self.sims[self.run(i)?];
        state_dict(py, &sim.state, &sim.model.link_len)
    }

    /// Run `i`'s CSV row at its time now, with the input of its last
    /// action (the row its observation was read from), as
    /// `Simulation.sample` gives it.
    fn sample<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        let i = self.run(i)?;
        sample_dict(py, &self.sims[i], &self.samples[i])
    }

    /// Number of runs.
    #[getter]
    fn num_envs(&self) -> usize {
        self.sims.len()
    }
}
