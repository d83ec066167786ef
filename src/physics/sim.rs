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

use super::controller::{ControlOutput, Controller, ModelKind};
use super::dynamics::{ChainAccel, Dynamics, LinkLoads, body_rate_dot};
use super::energy::total_energy;
use super::model::Model;
use super::so3::{E3, M3, V3, hat};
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
            disturbance: None,
            pull: None,
            weights: LinkLoads::default(),
            loads: LinkLoads::default(),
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

    /// The loads on the chain in state `s` when something pulls it.
    fn loads_in(&mut self, from_stage: bool) -> Option<&LinkLoads> {
        let pull = self.pull?;
        let s = if from_stage { &self.stage } else { &self.state };
        let f = pull.force(&self.model, s);
        self.loads.clone_from(&self.weights);
        if pull.link < s.n() {
            self.loads.add_force(pull.link, &f, pull.arm);
        } else {
            self.loads.vehicle += f;
        }
        Some(&self.loads)
    }

    fn disturbance_at(&self, t: f64) -> V3 {
        match self.disturbance {
            Some((f, until)) if t < until => f,
            _ => V3::zeros(),
        }
    }

    fn eval(&mut self, t: f64, which: usize, from_stage: bool) {
        let c = {
            let s = if from_stage { &self.stage } else { &self.state };
            self.controller.evaluate(&self.model, t, s)
        };
        let force = c.u + self.disturbance_at(t);
        let pulled = self.pull.is_some();
        if pulled {
            self.loads_in(from_stage);
        }
        let s = if from_stage { &self.stage } else { &self.state };
        let k = &mut self.k[which];
        // The attitude feedforward swept the chain with this very force (and
        // no pull, which the controller does not know).
        match self.controller.omega_dot_for(&force).filter(|_| !pulled) {
            Some(omega_dot) => k.omega.copy_from_slice(omega_dot),
            None => {
                let loads = pulled.then_some(&self.loads);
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
        let (t, h) = (self.t, self.dt);
        self.controller.begin_step(t);
        self.eval(t, 0, false);
        self.set_stage(0, h / 2.0);
        self.eval(t + h / 2.0, 1, true);
        self.set_stage(1, h / 2.0);
        self.eval(t + h / 2.0, 2, true);
        self.set_stage(2, h);
        self.eval(t + h, 3, true);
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
        self.t = self.steps as f64 * self.dt;
        self.check()
    }

    fn check(&self) -> Result<(), SimError> {
        let s = &self.state;
        let fail = |reason: String| Err(SimError::Diverged { t: self.t, reason });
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
        self.controller.begin_step(self.t);
        let mut out = Sample {
            t: 0.0,
            x: V3::zeros(),
            v: V3::zeros(),
            control: self.controller.evaluate(&self.model, self.t, &self.state),
            tension: 0.0,
            link_tension: Vec::new(),
            energy: 0.0,
            r: M3::zeros(),
            link_ends: Vec::new(),
            q: Vec::new(),
        };
        self.sample_into(&mut out);
        out
    }

    /// [`Simulation::sample`] into an existing sample, reusing its buffers.
    pub fn sample_into(&mut self, out: &mut Sample) {
        // What the step that starts now will apply.
        self.controller.begin_step(self.t);
        let c = self.controller.evaluate(&self.model, self.t, &self.state);
        let force = c.u + self.disturbance_at(self.t);
        let pulled = self.loads_in(false).is_some();
        let s = &self.state;
        self.dynamics.chain_loaded(
            &self.model,
            &s.q,
            &s.omega,
            &force,
            pulled.then_some(&self.loads),
            &mut self.accel,
        );
        out.t = self.t;
        out.x = s.position(&self.model.link_len);
        out.v = s.velocity(&self.model.link_len);
        out.control = c;
        out.tension = self.accel.tension(&s.q);
        out.link_tension.clear();
        out.link_tension
            .extend((0..s.n()).map(|i| self.accel.link_tension(&s.q, i)));
        out.energy = total_energy(&self.model, s);
        out.r = s.r;
        s.link_ends(&self.model.link_len, &mut out.link_ends);
        out.q.clear();
        out.q.extend_from_slice(&s.q);
    }
}
