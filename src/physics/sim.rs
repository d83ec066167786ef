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

use super::controller::{ControlOutput, Controller, ControllerConfig, Frame, Mode, ModelKind};
use super::dynamics::{ChainAccel, Dynamics, LinkLoads, body_rate_dot};
use super::energy::total_energy_moving;
use super::environment::{Environment, EnvironmentSample};
use super::model::Model;
use super::so3::{E3, M3, V3, hat};
use super::state::State;

/// Bound on a link's or the vehicle's angular rate, rad/s, past which the
/// run is declared diverged.
pub const MAX_RATE: f64 = 1e4;

/// RK4's stability bound on `|λ| dt` (SPEC §1; 2.83 on the imaginary axis,
/// 2.78 on the real one).
pub const RK4_BOUND: f64 = 2.78;

/// The most `λ dt` that [`stable_dt`] allows for the chain's fastest mode
/// `λ` as it estimates it: a tenth of [`RK4_BOUND`], measured, not derived.
/// The linear estimate is not the whole story: the tension swings past it
/// (to 44 N in Fig. 2 at n = 100, against 31 N expected) and the taut law's
/// attitude feedforward couples the chain's fast modes into the moment.
/// Fig. 2 at n = 100 diverges at 9.8 s with `λ dt` = 1.4 and runs 20 s at
/// 0.32; at n = 200 it diverges at 0.7 and runs at 0.35.
pub const CHAIN_STEP_FRACTION: f64 = 0.1;

/// The fraction of [`RK4_BOUND`] allowed for the attitude poles (linear, so
/// the bound holds as it is; half of it leaves room for the gains' margin).
pub const ATTITUDE_STEP_FRACTION: f64 = 0.5;

/// The largest tension the chain is expected to see, N: three times the
/// largest of T_d, the whole system's weight, an open-loop thrust and the
/// thrust limit (the tension of Fig. 3 swings to 2.1 T_d).
pub fn expected_max_tension(model: &Model, config: &ControllerConfig) -> f64 {
    let weight = model.total_mass() * model.g;
    let commanded = match config.mode {
        Mode::Taut(g) => g.tension,
        Mode::OpenLoop(o) => o.f.abs().max(o.thrust.norm()),
        Mode::Flexible(_) | Mode::None => 0.0,
    };
    let limit = config.limits.max_thrust.unwrap_or(0.0);
    3.0 * weight.max(commanded).max(limit)
}

/// The fastest mode of the chain, s⁻¹: the zig-zag of a link of mass `m_i`
/// and length `l_i` between its neighbours under tension `T`. The link turns
/// about its middle (kinetic energy `(m_i/3) ẏ²/2` for a joint offset `y`)
/// and the tension pulls it straight (stiffness `4 T/l_i`), so
/// `ω_i = √(12 T/(m_i l_i))`, with `T` from [`expected_max_tension`]. It
/// grows like n: about 3150 s⁻¹ for 200 links of Fig. 3's tether.
pub fn fastest_chain_mode(model: &Model, config: &ControllerConfig) -> f64 {
    let tension = expected_max_tension(model, config);
    model
        .link_mass
        .iter()
        .zip(&model.link_len)
        .map(|(m, l)| (12.0 * tension / (m * l)).sqrt())
        .fold(0.0, f64::max)
}

/// A step at which RK4 runs `model` under `config` stably: the chain's
/// fastest mode ([`fastest_chain_mode`]) times `dt` within
/// [`CHAIN_STEP_FRACTION`] of [`RK4_BOUND`], and the attitude poles (full
/// model with an attitude loop) within [`ATTITUDE_STEP_FRACTION`] of it.
/// The window steps at the smaller of this and the scenario's dt;
/// `simulate` keeps the scenario's dt exactly.
pub fn stable_dt(model: &Model, config: &ControllerConfig) -> f64 {
    let chain = CHAIN_STEP_FRACTION * RK4_BOUND / fastest_chain_mode(model, config).max(1e-12);
    let attitude = if config.model == ModelKind::Full
        && matches!(config.mode, Mode::Taut(_) | Mode::Flexible(_))
    {
        let j = model.j.diagonal().min();
        ATTITUDE_STEP_FRACTION * RK4_BOUND / config.attitude.fastest_pole(j).max(1e-12)
    } else {
        f64::INFINITY
    };
    chain.min(attitude)
}

/// `x` rounded down to one significant digit (a step to suggest).
fn round_down_1(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    (x / p).floor() * p
}

/// Why a run stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("simulation diverged at t = {t:.4} s: {reason}")]
    Diverged { t: f64, reason: String },
}

/// Changes the controller's output at time `t` in state `s` before the
/// plant sees it: see [`Simulation::step_with`].
pub trait InputHook: FnMut(f64, &State, &mut ControlOutput) {}
impl<F: FnMut(f64, &State, &mut ControlOutput)> InputHook for F {}

/// The hook of the native path: the controller's output as it is.
fn no_hook(_: f64, _: &State, _: &mut ControlOutput) {}

/// Time derivative of a [`State`].
#[derive(Clone, Debug)]
struct Deriv {
    q: Vec<V3>,
    omega: Vec<V3>,
    r: M3,
    big_omega: V3,
}

impl Deriv {
    fn new(n: usize) -> Self {
        Self {
            q: vec![V3::zeros(); n],
            omega: vec![V3::zeros(); n],
            r: M3::zeros(),
            big_omega: V3::zeros(),
        }
    }
}

/// Everything a front end records at one instant.
#[derive(Clone, Debug)]
pub struct Sample {
    pub t: f64,
    pub x: V3,
    pub v: V3,
    pub control: ControlOutput,
    /// Tension at the quadrotor joint.
    pub tension: f64,
    /// Axial force in the middle of each link (> 0 stretched).
    pub link_tension: Vec<f64>,
    pub energy: f64,
    pub r: M3,
    /// End points `x_i`.
    pub link_ends: Vec<V3>,
    pub q: Vec<V3>,
    /// The ground station `p0` (SPEC §6; 0 for a fixed anchor).
    pub anchor: V3,
    /// The wind at the vehicle, gusts included (inertial).
    pub wind: V3,
    /// Power of all drag forces, W.
    pub drag_power: f64,
    /// Power of the thrust and the moment, `u·v + M·Ω` (inertial `v`), W.
    pub thrust_power: f64,
    /// Power of the ground station on link 1, `−G_0·ṗ0` (SPEC §6), W.
    pub anchor_power: f64,
    /// The tether's length `L = Σ l_i`, m (SPEC §8; fixed: no winch yet).
    pub length: f64,
    /// Power of the ground's contact forces on the tether and the vehicle
    /// (SPEC §8), W.
    pub ground_power: f64,
    /// The force of the tether on the anchor, `G_0` (inertial), N: what the
    /// ground station (a winch) must hold.
    pub anchor_force: V3,
    /// The tension where the tether leaves the anchor, `G_0 · q_1`, N
    /// (> 0: pulling).
    pub anchor_tension: f64,
    /// The drag force on each link (empty without tether drag).
    pub link_drag: Vec<V3>,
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
}

/// A spring from a point of the chain to a point in space, as MuJoCo's
/// viewer pulls bodies with the mouse: `F = k (target − p) − c ṗ`, evaluated
/// at every RK4 stage from that stage's state, so the pull is part of the
/// dynamics (with `c = 0` it conserves the energy plus `½ k ‖target − p‖²`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pull {
    /// Link index 0..n, or n for the vehicle.
    pub link: usize,
    /// Where along the link, from its lower joint, as a fraction in [0, 1].
    pub arm: f64,
    /// Where the spring's other end is (inertial, m).
    pub target: V3,
    /// Stiffness, N/m.
    pub stiffness: f64,
    /// Damping on the point's velocity, N s/m.
    pub damping: f64,
}

impl Pull {
    /// The pulled point's position and velocity in state `s`.
    pub fn point(&self, model: &Model, s: &State) -> (V3, V3) {
        let (mut x, mut v) = (V3::zeros(), V3::zeros());
        let n = s.n();
        for i in 0..self.link.min(n) {
            x += s.q[i] * model.link_len[i];
            v += s.omega[i].cross(&s.q[i]) * model.link_len[i];
        }
        if self.link < n {
            let l = model.link_len[self.link] * self.arm;
            x += s.q[self.link] * l;
            v += s.omega[self.link].cross(&s.q[self.link]) * l;
        }
        (x, v)
    }

    /// The spring's force on the point in state `s` (relative to an anchor
    /// at `p0` moving at `v0`; the target is inertial).
    pub fn force_moving(&self, model: &Model, s: &State, p0: &V3, v0: &V3) -> V3 {
        let (x, v) = self.point(model, s);
        (self.target - (x + p0)) * self.stiffness - (v + v0) * self.damping
    }

    /// The spring's force on the point in state `s`.
    pub fn force(&self, model: &Model, s: &State) -> V3 {
        let (x, v) = self.point(model, s);
        (self.target - x) * self.stiffness - v * self.damping
    }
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
        }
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

    fn disturbance_at(&self, t: f64) -> V3 {
        match self.disturbance {
            Some((f, until)) if t < until => f,
            _ => V3::zeros(),
        }
    }

    fn eval(&mut self, t: f64, which: usize, from_stage: bool, hook: &mut impl InputHook) {
        let (loaded, known) = self.update_loads(t, from_stage);
        let c = {
            let s = if from_stage { &self.stage } else { &self.state };
            let mut c = self.controller.evaluate(&self.model, t, s);
            hook(t, s, &mut c);
            c
        };
        let force = c.u + self.disturbance_at(t);
        let s = if from_stage { &self.stage } else { &self.state };
        let k = &mut self.k[which];
        // The attitude feedforward swept the chain with this very force and
        // these loads (not the pull or the drag, which it does not know).
        match self.controller.omega_dot_for(&force).filter(|_| known) {
            Some(omega_dot) => k.omega.copy_from_slice(omega_dot),
            None => {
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
        }
        for i in 0..s.n() {
            k.q[i] = s.omega[i].cross(&s.q[i]);
        }
        match self.controller.config().model {
            ModelKind::Full => {
                k.r = s.r * hat(&s.big_omega);
                k.big_omega = body_rate_dot(&self.model, &s.big_omega, &c.moment);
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
        self.controller.begin_step(t);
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
        s.project();
        self.steps += 1;
        self.t = self.t_base + (self.steps - self.steps_base) as f64 * self.dt;
        self.check()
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

    /// Records the current instant (evaluates the controller and the
    /// dynamics once more; nothing is changed).
    pub fn sample(&mut self) -> Sample {
        let mut out = Sample {
            t: 0.0,
            x: V3::zeros(),
            v: V3::zeros(),
            // Filled by sample_into (one controller evaluation, not two).
            control: ControlOutput::zero(),
            tension: 0.0,
            link_tension: Vec::new(),
            energy: 0.0,
            r: M3::zeros(),
            link_ends: Vec::new(),
            q: Vec::new(),
            anchor: V3::zeros(),
            wind: V3::zeros(),
            drag_power: 0.0,
            thrust_power: 0.0,
            anchor_power: 0.0,
            length: 0.0,
            ground_power: 0.0,
            anchor_force: V3::zeros(),
            anchor_tension: 0.0,
            link_drag: Vec::new(),
        };
        self.sample_into(&mut out);
        out
    }

    /// [`Simulation::sample`] into an existing sample, reusing its buffers.
    pub fn sample_into(&mut self, out: &mut Sample) {
        self.sample_into_with(out, &mut no_hook);
    }

    /// [`Simulation::sample_into`] with the input changed by `hook`, as
    /// [`Simulation::step_with`] changes it.
    pub fn sample_into_with(&mut self, out: &mut Sample, hook: &mut impl InputHook) {
        // What the step that starts now will apply.
        self.controller.begin_step(self.t);
        let (loaded, _) = self.update_loads(self.t, false);
        let mut c = self.controller.evaluate(&self.model, self.t, &self.state);
        hook(self.t, &self.state, &mut c);
        let force = c.u + self.disturbance_at(self.t);
        let s = &self.state;
        self.dynamics.chain_loaded(
            &self.model,
            &s.q,
            &s.omega,
            &force,
            loaded.then_some(&self.loads),
            &mut self.accel,
        );
        let moves = self.env.anchor.moves();
        let (p0, v0) = if moves {
            (self.env_now.anchor.p, self.env_now.anchor.v)
        } else {
            (V3::zeros(), V3::zeros())
        };
        out.t = self.t;
        out.x = s.position(&self.model.link_len);
        out.v = s.velocity(&self.model.link_len);
        s.link_ends(&self.model.link_len, &mut out.link_ends);
        // Positions in the inertial frame (the controllers' are relative);
        // nothing is added for a fixed anchor, not even 0 (−0 + 0 = +0).
        if moves {
            c.x_d = c.x_d.map(|x| x + p0);
            out.x += p0;
            out.v += v0;
            for p in &mut out.link_ends {
                *p += p0;
            }
        }
        out.control = c;
        out.tension = self.accel.tension(&s.q);
        out.link_tension.clear();
        out.link_tension
            .extend((0..s.n()).map(|i| self.accel.link_tension(&s.q, i)));
        out.energy = total_energy_moving(&self.model, s, &p0, &v0);
        out.r = s.r;
        out.q.clear();
        out.q.extend_from_slice(&s.q);
        out.anchor = p0;
        // The powers that close the energy balance (SPEC §6): thrust and
        // moment on the vehicle, and the pivot's force −G_0 moving at ṗ0.
        let c = &out.control;
        out.thrust_power = c.u.dot(&out.v) + c.moment.dot(&s.big_omega);
        out.anchor_power = if moves {
            -self.accel.joint_force[0].dot(&v0)
        } else {
            0.0
        };
        // The loads on the ground station (SPEC §8): G_0 is the force link
        // 1 puts on the pivot.
        out.length = self.model.tether_length();
        out.anchor_force = self.accel.joint_force[0];
        out.anchor_tension = out.anchor_force.dot(&s.q[0]);
        out.ground_power = if self.env.ground.is_some() {
            self.env_now.ground_power
        } else {
            0.0
        };
        if self.env.wind.blows() || self.env.drags() {
            if !self.env_loads() {
                // Wind, but nothing it acts on: still reported at the vehicle.
                let x = out.x;
                self.env_now.wind_at_vehicle = self.env.wind_at(&x, self.t);
            }
            out.wind = self.env_now.wind_at_vehicle;
            out.drag_power = self.env_now.drag_power;
            if self.env.tether_drag() > 0.0 {
                let s = &self.state;
                self.env
                    .link_drags(&self.model, s, self.t, &mut out.link_drag);
            } else {
                out.link_drag.clear();
            }
        } else {
            out.link_drag.clear();
            out.wind = V3::zeros();
            out.drag_power = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::controller::{AttitudeGains, TautGains};
    use crate::physics::trajectory::DirectionTrajectory;

    fn taut(tension: f64, attitude: AttitudeGains) -> ControllerConfig {
        let mut c = ControllerConfig::new(
            Mode::Taut(TautGains {
                kq: 4.0,
                kw: 4.0,
                tension,
                trajectory: DirectionTrajectory::FigureEight,
            }),
            ModelKind::Full,
        );
        c.attitude = attitude;
        c
    }

    fn model(n: usize) -> Model {
        Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap()
    }

    #[test]
    fn stable_dt_follows_the_shortest_link_and_the_attitude_poles() {
        let c = taut(10.0, AttitudeGains::default());
        // Fig. 3's tether: T = 3 m_T g = 31.0 N (the weight beats T_d = 10).
        let m5 = model(5);
        let t = expected_max_tension(&m5, &c);
        assert!((t - 3.0 * 1.055 * 9.81).abs() < 1e-12, "{t}");
        // Five links of 0.06 kg, 1 m: ω = √(12 T/(m l)).
        let w = (12.0 * t / 0.06).sqrt();
        assert!((fastest_chain_mode(&m5, &c) - w).abs() < 1e-9 * w);
        // The attitude poles (-25, -114 1/s) allow 0.5 · 2.78/114 = 12 ms;
        // the chain 0.278/78.7 = 3.5 ms: the chain decides.
        let dt5 = stable_dt(&m5, &c);
        assert!((dt5 - 0.278 / w).abs() < 1e-12, "{dt5}");
        assert!(dt5 > 1e-3, "the shipped n = 5 keeps its 1 ms step");
        // Twice the links, half as long and heavy: twice the frequency.
        let r = stable_dt(&model(100), &c) / stable_dt(&model(200), &c);
        assert!((r - 2.0).abs() < 1e-9, "{r}");
        // At n = 200 (Fig. 2 diverges at 1 ms and at 0.22 ms): 88 µs.
        let dt200 = stable_dt(&model(200), &c);
        assert!((8.7e-5..8.9e-5).contains(&dt200), "{dt200}");
        // T_d above the weight raises the tension that counts.
        assert!(stable_dt(&m5, &taut(100.0, AttitudeGains::default())) < dt5 / 2.0);
        // Fast attitude gains decide once their pole is the fastest:
        // kR/ε² = 1e4, kΩ/ε = 20, J = 0.0043: pole at (20 + √228)/0.0086 = 4081 1/s.
        let stiff = AttitudeGains {
            k_r: 1.0,
            k_omega: 0.2,
            eps: 0.01,
            ..AttitudeGains::default()
        };
        let pole = stiff.fastest_pole(0.0043);
        assert!((4080.0..4082.0).contains(&pole), "{pole}");
        let dt = stable_dt(&m5, &taut(10.0, stiff));
        assert!((dt - 0.5 * 2.78 / pole).abs() < 1e-12, "{dt}");
        // No attitude loop (simplified model): the chain alone.
        let mut simple = c;
        simple.model = ModelKind::Simplified;
        assert_eq!(stable_dt(&m5, &simple), dt5);
    }

    #[test]
    fn a_hook_that_zeroes_the_input_is_the_unforced_run() {
        // Taut controller with its input replaced by zeros, against mode
        // none: the same plant, so the same bits.
        let m = model(3);
        let mut s = State::upright(3);
        s.q[0] = V3::new(0.6, 0.0, -0.8);
        let run = |config: ControllerConfig, zero: bool| {
            let controller = Controller::new(config, &m, &s).unwrap();
            let mut sim = Simulation::new(m.clone(), controller, s.clone(), 1e-3);
            let mut calls = 0;
            let mut hook = |_: f64, _: &State, c: &mut ControlOutput| {
                calls += 1;
                if zero {
                    c.f = 0.0;
                    c.moment = V3::zeros();
                    c.u = V3::zeros();
                }
            };
            for _ in 0..200 {
                sim.step_with(&mut hook).unwrap();
            }
            (sim.state, calls)
        };
        let (hooked, calls) = run(taut(10.0, AttitudeGains::default()), true);
        let (none, _) = run(ControllerConfig::new(Mode::None, ModelKind::Full), false);
        assert_eq!(calls, 4 * 200, "one call per RK4 stage");
        assert_eq!(hooked, none);
        let (taut_run, _) = run(taut(10.0, AttitudeGains::default()), false);
        assert_ne!(taut_run, none, "the taut controller does act");
    }

    #[test]
    fn a_new_step_keeps_time_going_on() {
        let m = model(2);
        let s = State::upright(2);
        let c = ControllerConfig::new(Mode::None, ModelKind::Simplified);
        let controller = Controller::new(c, &m, &s).unwrap();
        let mut sim = Simulation::new(m, controller, s, 1e-3);
        for _ in 0..10 {
            sim.step().unwrap();
        }
        assert_eq!(sim.t, 10.0 * 1e-3);
        sim.set_dt(2.5e-4);
        for _ in 0..4 {
            sim.step().unwrap();
        }
        assert!((sim.t - 0.011).abs() < 1e-15, "{}", sim.t);
        assert_eq!(sim.steps, 14);
    }
}
