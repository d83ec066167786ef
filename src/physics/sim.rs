//! A running simulation: RK4 at a fixed step with re-projection onto
//! (S²)ⁿ × SO(3), the controller in the loop, divergence detection, and the
//! samples every front end (CSV, renderer, window) records.
//!
//! Integrator: classical RK4 on the embedded state `(q_i, ω_i, R, Ω)` with
//! the controller evaluated at every stage (continuous-time feedback, as the
//! paper analyses it), then [`State::project`]: `q_i ← q_i/‖q_i‖`, `ω_i`
//! made normal to `q_i`, `R` polar-projected. The exact vector field keeps
//! the manifold invariant, so the projection only removes the O(dt⁵) local
//! error normal to it and keeps 4th order. All scratch is allocated once.

use super::controller::{ControlOutput, Controller, Frame, ModelKind};
use super::dynamics::{ChainAccel, Dynamics, LinkLoads, body_rate_dot};
use super::elastic::{Cable, Context};
use super::energy::total_energy_moving;
use super::environment::{Environment, EnvironmentSample};
use super::model::Model;
pub use super::pull::Pull;
use super::reel::Reel;
use super::rotors::{COUNT as ROTOR_COUNT, Rotors};
use super::sensors::{SensorRun, Sensors, measurement_error};
use super::so3::{E3, M3, V3, hat};
use super::stability::round_down_1;
pub use super::stability::{
    ATTITUDE_STEP_FRACTION, CHAIN_STEP_FRACTION, RK4_BOUND, expected_max_tension,
    fastest_chain_mode, stable_dt,
};
use super::state::State;

/// Bound on a link's or the vehicle's angular rate, rad/s, past which the
/// run is declared diverged.
pub const MAX_RATE: f64 = 1e4;

/// Why a run stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("simulation diverged at t = {t:.4} s: {reason}")]
    Diverged { t: f64, reason: String },
}

/// Changes the controller's output at time `t` in state `s` (of the links
/// as `model` has them: an elastic tether's segments have their current
/// lengths there) before the plant sees it: see [`Simulation::step_with`].
pub trait InputHook: FnMut(f64, &Model, &State, &mut ControlOutput) {}
impl<F: FnMut(f64, &Model, &State, &mut ControlOutput)> InputHook for F {}

/// The hook of the native path: the controller's output as it is.
fn no_hook(_: f64, _: &Model, _: &State, _: &mut ControlOutput) {}

/// Time derivative of a [`State`].
#[derive(Clone, Debug)]
struct Deriv {
    q: Vec<V3>,
    omega: Vec<V3>,
    r: M3,
    big_omega: V3,
    /// `e_x` of the flexible law's integral action (zero without it).
    integral: V3,
    /// `ω̇_k` of lagging rotors (empty without).
    rotors: Vec<f64>,
}

impl Deriv {
    fn new(n: usize) -> Self {
        Self {
            q: vec![V3::zeros(); n],
            omega: vec![V3::zeros(); n],
            r: M3::zeros(),
            big_omega: V3::zeros(),
            integral: V3::zeros(),
            rotors: Vec::new(),
        }
    }
}

/// A simulation in progress.
#[derive(Clone, Debug)]
pub struct Simulation {
    pub model: Model,
    pub controller: Controller,
    pub state: State,
    pub t: f64,
    pub dt: f64,
    pub steps: u64,
    /// Time and step count when `dt` last changed ([`Simulation::set_dt`]):
    /// `t = t_base + (steps − steps_base) dt`, so a run at one dt has
    /// `t = steps · dt` exactly.
    t_base: f64,
    steps_base: u64,
    dynamics: Dynamics,
    accel: ChainAccel,
    k: [Deriv; 4],
    stage: State,
    /// An external force on the quadrotor (inertial, N) and until when it acts:
    /// the app's impulse and gust buttons.
    disturbance: Option<(V3, f64)>,
    /// A spring pulling a point of the chain (the window's Ctrl+drag).
    pull: Option<Pull>,
    /// The loads of a stage while something pulls: the weights, plus the pull.
    weights: LinkLoads,
    loads: LinkLoads,
    /// Wind, drag and the ground station (SPEC §6).
    env: Environment,
    /// The environment at the last evaluation.
    env_now: EnvironmentSample,
    /// SPEC §8's elastic tether: then the nodes are the state, and `state`
    /// and `model` are the controllers' rigid view of them.
    cable: Option<Box<Cable>>,
    /// SPEC §9's rotors between the controller and the vehicle (`None`:
    /// `f` and `M` act directly, as in the paper).
    rotors: Option<Rotors>,
    /// SPEC §9's sensors between the state and the controller (`None`: the
    /// controller reads the exact state, as in the paper).
    sensors: Option<Box<SensorRun>>,
    /// SPEC §8's winch on the rigid chain: then the links' lengths follow
    /// its drum ([`crate::physics::reel`]).
    reel: Option<Box<Reel>>,
}

impl Simulation {
    pub fn new(model: Model, controller: Controller, state: State, dt: f64) -> Self {
        let n = model.n();
        Self {
            dynamics: Dynamics::new(n),
            accel: ChainAccel::new(n),
            k: [Deriv::new(n), Deriv::new(n), Deriv::new(n), Deriv::new(n)],
            stage: state.clone(),
            model,
            controller,
            state,
            t: 0.0,
            dt,
            steps: 0,
            t_base: 0.0,
            steps_base: 0,
            disturbance: None,
            pull: None,
            weights: LinkLoads::default(),
            loads: LinkLoads::default(),
            env: Environment::default(),
            env_now: EnvironmentSample::default(),
            cable: None,
            rotors: None,
            sensors: None,
            reel: None,
        }
    }

    /// Puts the rigid chain's length on `winch`'s drum from now on (`None`:
    /// it keeps the length it has).
    pub fn set_reel(&mut self, winch: Option<super::winch::Winch>) {
        self.reel = winch.map(|w| Box::new(Reel::new(w, &self.model)));
        if let Some(reel) = self.reel.as_deref() {
            let d = reel.drum;
            reel.prepare(self.t, &d, &mut self.model);
        } else {
            self.model.stretch_accel = 0.0;
            self.model.stretch_rate = 0.0;
        }
    }

    /// The rigid chain's drum, if a winch pays it out.
    pub fn reel(&self) -> Option<&Reel> {
        self.reel.as_deref()
    }

    /// Puts `sensors` between the state and the controller from now on.
    pub fn set_sensors(&mut self, sensors: Option<Sensors>) {
        self.sensors = sensors.map(|s| Box::new(SensorRun::new(s, self.dt, &self.state)));
    }

    /// Starts the sensors afresh from the current state (a state set from
    /// outside: a timeline's record, Python's `set_state`): the states kept
    /// for the delay and the held command belonged to another history. The
    /// controller then updates at once (as at power-on) and keeps its rate.
    pub fn reset_sensors(&mut self) {
        let sensors = self.sensors.as_deref().map(|s| s.sensors);
        self.set_sensors(sensors);
    }

    /// The sensors, and what the controller saw last.
    pub fn sensors(&self) -> Option<&SensorRun> {
        self.sensors.as_deref()
    }

    /// Before a step (or a sample) at the current instant: records the
    /// state for the sensors' delay and, when a controller at its own rate
    /// is due, measures and runs it once, holding its command. A sample
    /// (`again`) runs it again at an update instant, with its own hook: the
    /// step that follows then holds what the sample saw (a simulation
    /// sampled first without the hook, as the Python package's is when it
    /// is built, must not keep that command).
    fn sense(&mut self, hook: &mut impl InputHook, again: bool) {
        if let Some(sr) = self.sensors.as_deref_mut() {
            let (step, t) = (self.steps, self.t);
            super::sensors::sense(
                sr,
                &mut self.controller,
                &self.model,
                step,
                t,
                &self.state,
                hook,
                again,
            );
        }
    }

    /// The controller's output at `t` for the stage (or the state): from
    /// the exact state, from its measurement, or the command held since
    /// the last update of a controller at its own rate (its thrust along
    /// the actual `−R e3`). Rotors not applied yet.
    fn control(&mut self, t: f64, from_stage: bool, hook: &mut impl InputHook) -> ControlOutput {
        let s = if from_stage { &self.stage } else { &self.state };
        if self.sensors.is_none() && self.controller.is_open_loop() {
            // `evaluate`'s output, bit for bit, without its memo's
            // bookkeeping (an open loop's output is a function of `R`
            // alone; `set_config` forgot any earlier law's sweep): 7 % of
            // a free chain's step at n = 5.
            let mut c = self.controller.open_loop_output(&s.r);
            hook(t, &self.model, s, &mut c);
            return c;
        }
        super::sensors::control(
            self.sensors.as_deref_mut(),
            &mut self.controller,
            &self.model,
            t,
            s,
            hook,
        )
    }

    /// Puts `rotors` between the controller and the vehicle from now on. Lagging
    /// rotors start at the speeds of the controller's command now, so a run
    /// does not begin with its rotors at rest.
    pub fn set_rotors(&mut self, rotors: Option<Rotors>) {
        self.rotors = rotors;
        let lagging = rotors.filter(|r| r.lags());
        let count = if lagging.is_some() { ROTOR_COUNT } else { 0 };
        for k in &mut self.k {
            k.rotors.resize(count, 0.0);
        }
        self.stage.rotors.resize(count, 0.0);
        self.state.rotors.clear();
        if let Some(r) = lagging {
            self.controller.begin_step(self.t);
            let c = self.controller.evaluate(&self.model, self.t, &self.state);
            let (t, _) = r.allocate_limited(c.f, &c.moment);
            self.state.rotors.extend_from_slice(&r.speeds_for(&t));
        }
        if let Some(cable) = self.cable.as_deref_mut() {
            cable.set_rotors(&self.state.rotors);
        }
    }

    /// The rotors between the controller and the vehicle.
    pub fn rotors(&self) -> Option<&Rotors> {
        self.rotors.as_ref()
    }

    /// Runs the tether as `cable` from now on (SPEC §8's elastic model).
    pub fn set_cable(&mut self, cable: Cable) {
        let mut cable = Box::new(cable);
        cable.sync(self.t, &mut self.model, &mut self.state, &self.env);
        self.cable = Some(cable);
    }

    /// Gives the drum a new command from now on: the elastic tether's
    /// (`None`: it stops and holds the length), or the rigid chain's
    /// ([`crate::physics::reel`]), which keeps its length and speed and
    /// takes up the new command within its acceleration limit: a rigid
    /// chain's reel speed cannot jump (`ẋ = Σ l̇ q + l q̇` would), so a
    /// drum that starts turning starts at rest, and `None` on a turning
    /// drum brakes it to a stop rather than dropping it. Returns whether
    /// a drum took the command.
    pub fn set_winch(&mut self, winch: Option<super::winch::Winch>) -> bool {
        if let Some(cable) = self.cable.as_deref_mut() {
            if winch.is_none() {
                cable.nodes.drum.speed = 0.0;
            }
            cable.nodes.drum.integral = 0.0;
            cable.winch = winch;
            return true;
        }
        match (self.reel.as_deref_mut(), winch) {
            (Some(reel), Some(w)) => {
                reel.winch = w;
                reel.drum.integral = 0.0;
            }
            (Some(reel), None) if reel.drum.speed != 0.0 => {
                reel.winch.mode = super::winch::WinchMode::Speed(vec![(0.0, 0.0)]);
            }
            (Some(_), None) => self.set_reel(None),
            (None, Some(w)) => {
                self.set_reel(Some(w));
                if let Some(reel) = self.reel.as_deref_mut() {
                    reel.drum.speed = 0.0;
                    reel.stage = reel.drum;
                    let d = reel.drum;
                    reel.prepare(self.t, &d, &mut self.model);
                }
            }
            (None, None) => {}
        }
        true
    }

    /// The drum's command now (the elastic tether's or the rigid chain's;
    /// `None` without a winch).
    pub fn winch(&self) -> Option<&super::winch::Winch> {
        match (self.cable.as_deref(), self.reel.as_deref()) {
            (Some(c), _) => c.winch.as_ref(),
            (None, Some(r)) => Some(&r.winch),
            (None, None) => None,
        }
    }

    /// The elastic tether, if the run has one.
    pub fn cable(&self) -> Option<&Cable> {
        self.cable.as_deref()
    }

    /// Whether the tether's nodes or the drum move by their own state (an
    /// elastic tether or a winch), so that `state` alone is not the run.
    fn cable_context(&mut self) -> Option<(&mut Cable, Context<'_>)> {
        let cable = self.cable.as_deref_mut()?;
        Some((
            cable,
            Context {
                model: &mut self.model,
                state: &mut self.state,
                controller: &mut self.controller,
                env: &mut self.env,
                pull: self.pull,
                disturbance: self.disturbance,
                sensors: self.sensors.as_deref_mut(),
                rotors: self.rotors,
                steps: self.steps,
            },
        ))
    }

    /// Puts the run in `env` from now on (wind, drag, a moving anchor).
    pub fn set_environment(&mut self, env: Environment) {
        self.env = env;
        self.env_now = EnvironmentSample::default();
    }

    pub fn environment(&self) -> &Environment {
        &self.env
    }

    /// Whether the environment changes the dynamics: drag, or an anchor
    /// that accelerates (an anchor at constant velocity is a Galilean frame:
    /// the plain sweep, only the positions are offset).
    fn env_loads(&self) -> bool {
        self.env.drags() || self.env.anchor.accelerates() || self.env.ground.is_some()
    }

    /// Steps at `dt` from now on (the window's step control); time goes on
    /// from where it is.
    pub fn set_dt(&mut self, dt: f64) {
        if dt != self.dt {
            self.t_base = self.t;
            self.steps_base = self.steps;
            self.dt = dt;
            if let Some(sr) = self.sensors.as_deref_mut() {
                sr.set_dt(dt);
            }
        }
    }

    /// Applies an inertial force `force` on the quadrotor until `t + duration`.
    pub fn disturb(&mut self, force: V3, duration: f64) {
        self.disturbance = Some((force, self.t + duration));
    }

    /// Pulls a point of the chain with a spring from now on (`None`: lets go).
    pub fn set_pull(&mut self, pull: Option<Pull>) {
        if pull.is_some() && self.weights.force.len() != self.model.n() {
            self.weights = LinkLoads::weights(&self.model, &(E3 * self.model.g));
        }
        self.pull = pull;
    }

    pub fn pull(&self) -> Option<Pull> {
        self.pull
    }

    /// Fills `self.loads` for the stage (or the state) at `t` when anything
    /// besides the weights in `g e3` acts on the chain: the environment
    /// (apparent weights and drag) and the window's pull. Returns whether it
    /// did, and whether the controller knows every load (then its sweep is
    /// the plant's). Tells the controller the anchor's frame.
    fn update_loads(&mut self, t: f64, from_stage: bool) -> (bool, bool) {
        let env = self.env_loads();
        let mut frame = None;
        if self.env.anchor.moves() {
            let a = self.env.anchor.at(t);
            self.env_now.anchor = a;
            if self.env.anchor.accelerates() {
                frame = Some(Frame::of(&a, self.model.g));
            }
        }
        self.controller.set_frame(frame);
        if !env && self.pull.is_none() {
            return (false, true);
        }
        let s = if from_stage { &self.stage } else { &self.state };
        if env {
            self.env_now = self.env.loads(&self.model, s, t, &mut self.loads);
        } else {
            self.loads.clone_from(&self.weights);
        }
        if let Some(pull) = self.pull {
            let a = self.env_now.anchor;
            let f = pull.force_moving(&self.model, s, &a.p, &a.v);
            if pull.link < s.n() {
                self.loads.add_force(pull.link, &f, pull.arm);
            } else {
                self.loads.vehicle += f;
            }
        }
        // The controllers know the apparent weights, not drag, a pull or the
        // ground's contact.
        let known = self.pull.is_none() && !self.env.drags() && self.env.ground.is_none();
        (true, known)
    }

    /// The rigid chain's drum in tension mode ([`crate::physics::reel`]):
    /// with the thrust `force`, the tension at the drum `T(L̈) = T₀ + T₁ L̈`
    /// from two sweeps, the drum's rate from the root of its loop, and the
    /// model's stretch set to that `L̈`; into `omega_dot`, if given, the
    /// sweep's `ω̇'` at that `L̈` (affine in it too: no third sweep). With
    /// `known`, the controller's feedforward swept these links at `L̈ = 0`
    /// with this very force and these loads: its `ω̇'` and `G_0` are the
    /// first sweep's, bit for bit. `None` for any other drum.
    pub(super) fn solve_reel_tension(
        &mut self,
        t: f64,
        from_stage: bool,
        force: &V3,
        loaded: bool,
        known: bool,
        omega_dot: Option<&mut Vec<V3>>,
    ) -> Option<super::winch::WinchRate> {
        let reel = self.reel.as_deref().filter(|r| r.holds_tension())?;
        let d = if from_stage { reel.stage } else { reel.drum };
        let s = if from_stage { &self.stage } else { &self.state };
        let loads = loaded.then_some(&self.loads);
        // The loop needs T and ω̇ at L̈ = 0 and their change per unit of
        // l̈/l: the feedforward's sweep (same model, same force) and one
        // right-hand side on its factors, or, when the controller did not
        // sweep this, the same two here: the same bits either way.
        self.controller.keep_factors(true);
        if self.accel.omega_dot.len() != s.n() {
            self.accel = ChainAccel::new(s.n());
        }
        let mut omega_dot = omega_dot;
        let reused = match (
            known
                .then(|| self.controller.omega_dot_for(force))
                .flatten(),
            self.controller.pivot_force_for(force),
        ) {
            (Some(w0), Some(g0)) if omega_dot.is_some() => {
                if let Some(w) = omega_dot.as_deref_mut() {
                    w.clear();
                    w.extend_from_slice(w0);
                }
                Some(g0.dot(&s.q[0]))
            }
            _ => None,
        };
        let model = &mut self.model;
        model.stretch_accel = 0.0;
        let sensitivity = reused.and_then(|t0| {
            self.controller
                .stretch_sensitivity_for(force, model, &s.q, &mut self.accel.omega_dot)
                .map(|dg| (t0, dg))
        });
        let (t0, dg0) = match sensitivity {
            Some(both) => both,
            None => {
                let dynamics = &mut self.dynamics;
                let w = &mut self.accel.omega_dot;
                dynamics.omega_dot_kept(model, &s.q, &s.omega, force, loads, w);
                let t0 = dynamics.pivot_force().dot(&s.q[0]);
                if let Some(out) = omega_dot.as_deref_mut() {
                    out.clone_from(w);
                }
                (t0, dynamics.stretch_sensitivity(model, &s.q, w))
            }
        };
        let unit = 1.0 / d.length;
        let t1 = dg0.dot(&s.q[0]) * unit;
        let (rate, _) = reel.solve_tension(t, &d, t0, t1);
        model.stretch_accel = rate.speed * unit;
        if let Some(w) = omega_dot {
            let scale = rate.speed * unit;
            for (w0, dw) in w.iter_mut().zip(&self.accel.omega_dot) {
                *w0 += dw * scale;
            }
        }
        Some(rate)
    }

    pub(super) fn disturbance_at(&self, t: f64) -> V3 {
        match self.disturbance {
            Some((f, until)) if t < until => f,
            _ => V3::zeros(),
        }
    }

    fn eval(&mut self, t: f64, which: usize, from_stage: bool, hook: &mut impl InputHook) {
        // A rigid chain on a winch: the links of this stage's drum.
        let stretch_rate = match self.reel.as_deref_mut() {
            Some(reel) => {
                let d = if from_stage { reel.stage } else { reel.drum };
                let (rate, r) = reel.prepare(t, &d, &mut self.model);
                reel.k[which] = rate;
                Some(r)
            }
            None => None,
        };
        let (loaded, known) = self.update_loads(t, from_stage);
        let mut c = self.control(t, from_stage, hook);
        if let Some(r) = &self.rotors {
            let s = if from_stage { &self.stage } else { &self.state };
            r.apply(&mut c, s, &mut self.k[which].rotors);
        }
        // The feedforward's sweep was for the measured state, not this one.
        // (With a reel it swept this very model, stretch included: its ω̇'
        // is corrected below like the integrator's own.)
        let mut known = known && self.sensors.is_none();
        let force = c.u + self.disturbance_at(t);
        // A drum holding a tension: its L̈ from the tension it makes, and
        // the chain's ω̇' with it (the feedforward swept the links at L̈ = 0).
        let mut swept = false;
        if self.reel.as_deref().is_some_and(|r| r.holds_tension()) {
            let mut omega_dot = std::mem::take(&mut self.k[which].omega);
            let rate =
                self.solve_reel_tension(t, from_stage, &force, loaded, known, Some(&mut omega_dot));
            self.k[which].omega = omega_dot;
            if let (Some(rate), Some(reel)) = (rate, self.reel.as_deref_mut()) {
                reel.k[which] = rate;
            }
            known = false;
            swept = true;
        }
        let s = if from_stage { &self.stage } else { &self.state };
        let k = &mut self.k[which];
        // The attitude feedforward swept the chain with this very force and
        // these loads (not the pull or the drag, which it does not know).
        // Another force on that state (a hook's input, rotors, an impulse):
        // the same sweep's answer plus its kept factors' answer to the
        // difference.
        let reused = swept
            || (known
                && self
                    .controller
                    .omega_dot_at(&force, &self.model, &s.q, &mut k.omega)
                    .is_some());
        if !reused {
            let loads = loaded.then_some(&self.loads);
            self.dynamics.omega_dot_loaded(
                &self.model,
                &s.q,
                &s.omega,
                &force,
                loads,
                &mut k.omega,
            );
        }
        for i in 0..s.n() {
            k.q[i] = s.omega[i].cross(&s.q[i]);
        }
        if let Some(r) = stretch_rate {
            // The sweep solved for ω̇' = ω̇ + 2 (l̇/l) ω.
            for i in 0..s.n() {
                k.omega[i] -= s.omega[i] * (2.0 * r);
            }
        }
        k.integral = c.integral_rate;
        match self.controller.config().model {
            ModelKind::Full => {
                k.r = s.r * hat(&s.big_omega);
                k.big_omega = if self.env_now.ground_moment != V3::zeros() {
                    body_rate_dot(
                        &self.model,
                        &s.big_omega,
                        &(c.moment + self.env_now.ground_moment),
                    )
                } else {
                    body_rate_dot(&self.model, &s.big_omega, &c.moment)
                };
            }
            ModelKind::Simplified => {
                k.r = M3::zeros();
                k.big_omega = V3::zeros();
            }
        }
    }

    fn set_stage(&mut self, from: usize, h: f64) {
        let (s, k) = (&self.state, &self.k[from]);
        for i in 0..s.n() {
            self.stage.q[i] = s.q[i] + k.q[i] * h;
            self.stage.omega[i] = s.omega[i] + k.omega[i] * h;
        }
        self.stage.r = s.r + k.r * h;
        self.stage.big_omega = s.big_omega + k.big_omega * h;
        self.stage.integral = s.integral + k.integral * h;
        if let Some(reel) = self.reel.as_deref_mut() {
            reel.stage = reel.drum.add(&reel.k[from], h);
        }
        for (w, (w0, dw)) in self
            .stage
            .rotors
            .iter_mut()
            .zip(s.rotors.iter().zip(&k.rotors))
        {
            *w = w0 + dw * h;
        }
    }

    /// One RK4 step of size `dt`, then the projection. A diverged state is
    /// reported and left in place (the caller decides what to show).
    pub fn step(&mut self) -> Result<(), SimError> {
        self.step_with(&mut no_hook)
    }

    /// [`Simulation::step`] with `hook` given the controller's output at
    /// every RK4 stage, to change the input before the plant sees it (the
    /// Python package's controller callback). The native path passes a
    /// no-op, which inlines away.
    pub fn step_with(&mut self, hook: &mut impl InputHook) -> Result<(), SimError> {
        let (t, h) = (self.t, self.dt);
        if let Some((cable, mut cx)) = self.cable_context() {
            cable.step(t, h, &mut cx, hook);
            self.tick();
            let t = self.t;
            if let Some(cable) = self.cable.as_deref_mut() {
                cable.sync(t, &mut self.model, &mut self.state, &self.env);
                // The segments' rates are the controllers' view, not a
                // measure of divergence (a slack segment folds up).
                let reason = cable.diverged().or_else(|| {
                    (self.state.big_omega.norm() > MAX_RATE).then(|| {
                        format!(
                            "the body rate reached {:.3e} rad/s (> {MAX_RATE:.0e})",
                            self.state.big_omega.norm()
                        )
                    })
                });
                if let Some(reason) = reason {
                    return Err(SimError::Diverged { t, reason });
                }
            }
            return Ok(());
        }
        self.controller.begin_step(t);
        self.sense(hook, false);
        self.eval(t, 0, false, hook);
        self.set_stage(0, h / 2.0);
        self.eval(t + h / 2.0, 1, true, hook);
        self.set_stage(1, h / 2.0);
        self.eval(t + h / 2.0, 2, true, hook);
        self.set_stage(2, h);
        self.eval(t + h, 3, true, hook);
        let s = &mut self.state;
        let k = &self.k;
        let w = h / 6.0;
        for i in 0..s.n() {
            s.q[i] += (k[0].q[i] + k[1].q[i] * 2.0 + k[2].q[i] * 2.0 + k[3].q[i]) * w;
            s.omega[i] +=
                (k[0].omega[i] + k[1].omega[i] * 2.0 + k[2].omega[i] * 2.0 + k[3].omega[i]) * w;
        }
        s.r += (k[0].r + k[1].r * 2.0 + k[2].r * 2.0 + k[3].r) * w;
        s.big_omega +=
            (k[0].big_omega + k[1].big_omega * 2.0 + k[2].big_omega * 2.0 + k[3].big_omega) * w;
        if self.controller.integrates() {
            s.integral +=
                (k[0].integral + k[1].integral * 2.0 + k[2].integral * 2.0 + k[3].integral) * w;
        }
        if let Some(reel) = self.reel.as_deref_mut() {
            let d = [reel.k[0], reel.k[1], reel.k[2], reel.k[3]];
            let drum = &mut reel.drum;
            drum.length += (d[0].length + 2.0 * d[1].length + 2.0 * d[2].length + d[3].length) * w;
            drum.speed += (d[0].speed + 2.0 * d[1].speed + 2.0 * d[2].speed + d[3].speed) * w;
        }
        for (j, rotor) in s.rotors.iter_mut().enumerate() {
            *rotor +=
                (k[0].rotors[j] + k[1].rotors[j] * 2.0 + k[2].rotors[j] * 2.0 + k[3].rotors[j]) * w;
        }
        s.project();
        self.tick();
        if let Some(reel) = self.reel.as_deref() {
            // The links as the drum has them now, for what reads the model.
            let d = reel.drum;
            reel.prepare(self.t, &d, &mut self.model);
        }
        self.check()
    }

    /// Counts the step just taken: `t = t_base + (steps − steps_base) dt`.
    fn tick(&mut self) {
        self.steps += 1;
        self.t = self.t_base + (self.steps - self.steps_base) as f64 * self.dt;
    }

    fn check(&self) -> Result<(), SimError> {
        let s = &self.state;
        let fail = |reason: String| {
            // When the step is past what RK4 runs this chain at stably, say
            // so and which step would do (the usual cause with many links).
            let stable = stable_dt(&self.model, self.controller.config());
            let reason = if self.dt > stable {
                format!(
                    "{reason}; dt = {:.3e} s is above the step RK4 is stable at for these links and gains, about {stable:.2e} s: try [simulation] dt = {:.1e}",
                    self.dt,
                    round_down_1(stable)
                )
            } else {
                reason
            };
            Err(SimError::Diverged { t: self.t, reason })
        };
        if !s.is_finite() {
            return fail("the state is no longer finite (NaN or ∞)".into());
        }
        if let Some((i, w)) = s
            .omega
            .iter()
            .enumerate()
            .find(|(_, w)| w.norm_squared() > MAX_RATE * MAX_RATE)
        {
            return fail(format!(
                "link {} spins at {:.3e} rad/s (> {MAX_RATE:.0e})",
                i + 1,
                w.norm()
            ));
        }
        if s.big_omega.norm() > MAX_RATE {
            return fail(format!(
                "the body rate reached {:.3e} rad/s (> {MAX_RATE:.0e})",
                s.big_omega.norm()
            ));
        }
        Ok(())
    }
}

#[path = "sim_sample.rs"]
mod sample;
pub use sample::Sample;

#[path = "sim_lanes.rs"]
mod lanes;
pub use lanes::{LaneError, Lanes, WIDTH};

#[cfg(test)]
#[path = "sim_tests.rs"]
mod tests;
