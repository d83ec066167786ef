//! The controllers of SPEC §2: `taut` (Section III), `flexible` (Section
//! IV), `open-loop` and `none`, each for the `full` model (thrust along
//! `−R e3`, attitude controller of Section III-C) or the `simplified` one
//! (the commanded `u` is applied directly).
//!
//! Every evaluation returns the inputs together with the controller's
//! errors and desired values, for the CSV, the plots and the renderer.

pub mod attitude;
pub mod feedforward;
pub mod flexible;
mod memo;
pub mod taut;

use crate::physics::model::Model;
use crate::physics::reference::Reference;
use crate::physics::so3::{E3, M3, V3};
use crate::physics::state::State;
use crate::physics::trajectory::DirectionRef;
pub use attitude::AttitudeGains;
pub use flexible::FlexibleGains;
use memo::Memo;
use std::sync::Arc;
pub use taut::TautGains;

/// Which equations of motion the input acts through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// `u = −f R e3` with the attitude dynamics ((eqn dotR), (eqn Wdot)).
    Full,
    /// `u` applied directly; no attitude dynamics (`R`, `Ω` stay constant).
    Simplified,
}

/// Constant inputs of the `open-loop` mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenLoop {
    /// Inertial thrust `u`, simplified model.
    pub thrust: V3,
    /// Thrust magnitude `f` and body moment `M`, full model.
    pub f: f64,
    pub moment: V3,
}

/// The controller mode and its gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    Taut(TautGains),
    Flexible(FlexibleGains),
    OpenLoop(OpenLoop),
    None,
}

impl Mode {
    pub fn name(&self) -> &'static str {
        match self {
            Mode::Taut(_) => "taut",
            Mode::Flexible(_) => "flexible",
            Mode::OpenLoop(_) => "open-loop",
            Mode::None => "none",
        }
    }
}

/// Actuator limits (`[quadrotor] min_thrust`, `max_thrust`, `max_moment`).
///
/// The default is what a quadrotor can do with nothing else said: its
/// rotors push, they cannot pull, so `f ≥ 0` (`min_thrust = 0`), and no
/// upper bound.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Limits {
    /// Lower bound on `f` (full model) or `‖u‖` (simplified), N; 0 by
    /// default (a rotor cannot push down); negative for reversible rotors.
    pub min_thrust: f64,
    /// Bound on `‖u‖` (simplified) or `f` (full), N.
    pub max_thrust: Option<f64>,
    /// Bound on `‖M‖`, N m.
    pub max_moment: Option<f64>,
}

impl Limits {
    /// `f` within `[min_thrust, max_thrust]`, and whether it was clipped.
    pub fn bound_f(&self, f: f64) -> (f64, bool) {
        let hi = self.max_thrust.unwrap_or(f64::INFINITY);
        let bounded = f.clamp(self.min_thrust, hi);
        (bounded, bounded != f)
    }

    /// The full model's input `(f, M)` within the limits, and whether any
    /// limit clipped it.
    pub fn apply_full(&self, f: f64, moment: V3) -> (f64, V3, bool) {
        let (f, mut clipped) = self.bound_f(f);
        let mut moment = moment;
        if let Some(max) = self.max_moment {
            let nm = moment.norm();
            if nm > max {
                moment *= max / nm;
                clipped = true;
            }
        }
        (f, moment, clipped)
    }

    /// The simplified model's `u` with `‖u‖` within the limits (its
    /// direction kept; a zero `u` has none and stays zero), and whether
    /// a limit clipped it.
    pub fn apply_simplified(&self, u: V3) -> (V3, bool) {
        let nu = u.norm();
        if let Some(max) = self.max_thrust
            && nu > max
        {
            return (u * (max / nu), true);
        }
        if nu < self.min_thrust && nu > 0.0 {
            return (u * (self.min_thrust / nu), true);
        }
        (u, false)
    }
}

/// Everything the controller needs to know.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    pub mode: Mode,
    pub model: ModelKind,
    pub attitude: AttitudeGains,
    pub limits: Limits,
}

impl ControllerConfig {
    /// `mode` through `model`, with the default attitude gains and no
    /// actuator limits.
    pub fn new(mode: Mode, model: ModelKind) -> Self {
        Self {
            mode,
            model,
            attitude: AttitudeGains::default(),
            limits: Limits::default(),
        }
    }
}

/// One evaluation of the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput {
    /// Inertial thrust actually applied to the quadrotor.
    pub u: V3,
    /// Thrust the outer loop asked for ((eqn u), (eqn uFT) or (eqn uLC)), before the
    /// attitude loop and the limits.
    pub u_cmd: V3,
    pub f: f64,
    /// Body moment `M`.
    pub moment: V3,
    /// Norms of the active controller's errors (0 where it has none).
    pub e_q: f64,
    pub e_w: f64,
    pub e_r: f64,
    pub e_big_omega: f64,
    /// Desired link direction (taut).
    pub q_d: Option<V3>,
    /// Desired quadrotor position: `L q_d` (taut), `y_d` then `x_d` (flexible).
    pub x_d: Option<V3>,
    /// Desired tension (taut).
    pub tension_d: Option<f64>,
    /// Commanded attitude (full model with an outer loop).
    pub r_c: Option<M3>,
    /// Its rate `Ω_c = (R_cᵀṘ_c)^∨` (body frame), the feedforward of (eqn Mi).
    pub omega_c: Option<V3>,
    /// Its rate `Ω̇_c` (body frame), the other feedforward of (eqn Mi).
    pub omega_c_dot: Option<V3>,
    /// Flexible mode: the linear stabilizer (eqn uLC) is active.
    pub stabilizing: bool,
    /// An actuator limit clipped the input.
    pub saturated: bool,
    /// `d/dt ∫e_x`: the rate of [`State::integral`] the integrator applies
    /// (the flexible law's integral action; zero without it).
    pub integral_rate: V3,
    /// Beyond the paper: the rotors are stopped ([`Landing`]).
    pub disarmed: bool,
}

/// Why a controller cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControllerError {
    /// For n = 1, 𝓑(q) of (eqn xddotFT) is singular.
    #[error(
        "the flexible controller needs a tether of at least 2 links (with one link it cannot move the quadrotor freely)"
    )]
    FlexibleNeedsTwoLinks,
    /// The LQR of (eqn LEOM) costs O(n³) ([`flexible::MAX_LINKS`]).
    #[error(
        "the flexible controller supports at most {max} links (its LQR gain costs O(n³): {max} links take a few seconds, {n} would take {factor:.0}× longer); use fewer links or the taut mode"
    )]
    FlexibleTooManyLinks { n: usize, max: usize, factor: f64 },
    /// (Not a `#[source]`: the message carries the reason already, and a
    /// chain printed with `{:#}` would say it twice.)
    #[error("LQR for (eqn LEOM) failed: {0}")]
    Lqr(crate::physics::lqr::LqrError),
}

impl From<crate::physics::lqr::LqrError> for ControllerError {
    fn from(e: crate::physics::lqr::LqrError) -> Self {
        Self::Lqr(e)
    }
}

/// What a moving ground station reports to the controller (SPEC §6): the
/// apparent gravity `g e3 − p̈0(t)` of its frame and its first two rates,
/// `−p⃛0(t)` and `−p0⁗(t)`, for the feedforward's predictions at `t ± h`
/// (`Ω̇_c` needs the second: a heaving deck's snap). The controller acts on
/// the state relative to the anchor; it does not know the wind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub gravity: V3,
    pub gravity_rate: V3,
    pub gravity_accel: V3,
}

impl Frame {
    /// The frame of a ground station moving as `a`, with gravity `g e3`.
    pub fn of(a: &crate::physics::environment::AnchorMotion, g: f64) -> Self {
        Self {
            gravity: E3 * g - a.a,
            gravity_rate: -a.j,
            gravity_accel: -a.s,
        }
    }

    /// The apparent gravity `tau` seconds later, to second order (exact
    /// for the second differences of the feedforward).
    pub fn gravity_at(&self, tau: f64) -> V3 {
        self.gravity + self.gravity_rate * tau + self.gravity_accel * (0.5 * tau * tau)
    }
}

/// Beyond the paper: the rotors stop at touchdown (`[controller.landing]`).
/// A vehicle the controller sees within `height` of the ground (or below
/// it) at the start of a step at or after `after` is disarmed for that
/// step: `f = 0`, `M = 0`, whatever the law asks (its `u_cmd` is still
/// reported). The rule has no memory, so the timeline and a restored state
/// need nothing more than the state; once down with its rotors off the
/// vehicle stays down (its weight holds it, and the ground's friction its
/// attitude: [`crate::physics::environment::Ground::moment`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    /// s: touchdowns before this (the take-off from the ground) do not count.
    pub after: f64,
    /// m above the ground.
    pub height: f64,
    /// The ground's `z` relative to the anchor, m (e3 down: `−[ground] height`).
    pub ground_z: f64,
}

impl Landing {
    /// Whether the vehicle at `x` (relative to the anchor) at `t` is down.
    pub fn down(&self, t: f64, x: &V3) -> bool {
        t >= self.after && self.ground_z - x.z <= self.height
    }
}

/// A controller with its scratch space. Gains can be changed between
/// evaluations ([`Controller::set_config`]) without a reset.
#[derive(Clone, Debug)]
pub struct Controller {
    config: ControllerConfig,
    link: taut::LinkConstants,
    flexible: Option<flexible::FlexibleLaw>,
    feedforward: feedforward::Feedforward,
    /// Flexible mode: the law of the current step (see [`Controller::begin_step`]).
    stabilizing: bool,
    /// The moving anchor's frame at the next evaluation (`None`: fixed).
    frame: Option<Frame>,
    /// The integral action's `e_x` and `ė_x` at the last evaluation: its
    /// `∫e_x` at `t ± h`, to second order, for the feedforward.
    integral_error: (V3, V3),
    /// SPEC §9's own reference (`None`: the mode's built-in one).
    reference: Option<Arc<Reference>>,
    /// Beyond the paper: the rotors stop at touchdown.
    landing: Option<Landing>,
    /// [`Landing`]'s verdict for the current step: `None` until the step's
    /// first evaluation decides it from the state it is given.
    disarmed: Option<bool>,
    /// No evaluation yet in the current step: the flexible law's gain may
    /// be rescheduled over the tether's length (SPEC §8) at this one.
    step_start: bool,
    /// The built-in `q_d(t)` at the times asked lately.
    directions: crate::physics::trajectory::DirectionCache,
    /// The last evaluation at a step's start and what it was computed from.
    memo: Memo,
}

impl Controller {
    /// `initial` supplies `x(0)` for the flexible mode's `y_d(t)`.
    pub fn new(
        config: ControllerConfig,
        model: &Model,
        initial: &State,
    ) -> Result<Self, ControllerError> {
        let mut c = Self {
            config,
            link: taut::LinkConstants::of(model),
            flexible: None,
            feedforward: feedforward::Feedforward::new(model.n()),
            stabilizing: false,
            frame: None,
            integral_error: (V3::zeros(), V3::zeros()),
            reference: None,
            landing: None,
            disarmed: None,
            step_start: true,
            directions: Default::default(),
            memo: Memo::default(),
        };
        c.set_config(config, model, initial, 0.0)?;
        c.begin_step(0.0);
        Ok(c)
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The flexible law (its gain and schedule), in flexible mode.
    pub fn flexible_law(&self) -> Option<&flexible::FlexibleLaw> {
        self.flexible.as_ref()
    }

    /// The flexible mode's `y_d(t − t0)` as the law tracks it now (it
    /// starts where the quadrotor was when the mode was entered).
    pub fn flexible_reference(&self) -> Option<crate::physics::trajectory::PositionRef> {
        self.flexible.as_ref().map(|law| law.reference)
    }

    /// Changes gains live at time `t`. Switching *into* the flexible mode
    /// starts its `y_d` (and counts its `switch_time`) from the quadrotor's
    /// position in `state` at `t`; changing flexible gains keeps both.
    pub fn set_config(
        &mut self,
        config: ControllerConfig,
        model: &Model,
        state: &State,
        t: f64,
    ) -> Result<(), ControllerError> {
        if let Mode::Flexible(g) = config.mode {
            if model.n() < 2 {
                return Err(ControllerError::FlexibleNeedsTwoLinks);
            }
            flexible::check_links(model.n())?;
            match (&mut self.flexible, self.config.mode) {
                (Some(law), Mode::Flexible(_)) => law.set_gains(model, g)?,
                _ => {
                    let x0 = state.position(&model.link_len);
                    let mut law = flexible::FlexibleLaw::new(model, g, x0, t)?;
                    law.custom = self.reference.clone();
                    self.flexible = Some(law);
                }
            }
        } else {
            self.flexible = None;
        }
        self.config = config;
        self.memo.valid = false;
        // The last law's sweep is not this one's to offer the integrator:
        // an open loop never evaluates again to forget it (its step goes
        // straight to `open_loop_output`).
        self.feedforward.invalidate();
        Ok(())
    }

    /// Decides what holds for the whole step that starts at `t`: the
    /// flexible mode's law ((eqn uFT) or (eqn uLC)). Every stage of the step and
    /// every feedforward prediction uses it, so that a switch makes `R_c`
    /// jump once, at a step boundary, where `e_R` absorbs it.
    /// (And [`Landing`]'s verdict, which the step's first evaluation takes
    /// from the state at the step's start.)
    pub fn begin_step(&mut self, t: f64) {
        self.stabilizing = self
            .flexible
            .as_ref()
            .is_some_and(|law| law.stabilizing_at(t));
        self.disarmed = None;
        self.step_start = true;
    }

    /// Stops the rotors at touchdown from now on (`None`: never).
    pub fn set_landing(&mut self, landing: Option<Landing>) {
        self.landing = landing;
        self.disarmed = None;
        self.memo.valid = false;
    }

    /// The landing rule set by [`Controller::set_landing`].
    pub fn landing(&self) -> Option<&Landing> {
        self.landing.as_ref()
    }

    /// Follows `reference` from now on instead of the mode's built-in one
    /// (SPEC §9): its path as the taut law's `q_d` or the flexible law's
    /// tracked `x_d`, its schedule as `T_d`.
    pub fn set_reference(&mut self, reference: Option<Arc<Reference>>) {
        if let Some(law) = self.flexible.as_mut() {
            law.custom = reference.clone();
        }
        self.reference = reference;
        self.memo.valid = false;
    }

    /// The reference set by [`Controller::set_reference`].
    pub fn reference(&self) -> Option<&Arc<Reference>> {
        self.reference.as_ref()
    }

    /// The taut law's `q_d` and gains at `t`: the own reference's path and
    /// `T_d` where it has them.
    /// `anchor`: the time whose spline piece the own reference is read on
    /// (the predictions at `t ± h` keep the piece of `t`), and whose
    /// figure-eight angles those at `t ± h` are shifted from.
    fn taut_at(&mut self, g: &TautGains, t: f64, anchor: f64) -> (DirectionRef, TautGains) {
        let r = self.reference.as_deref();
        let dir = r
            .and_then(|r| r.direction_on_piece_of(t, anchor))
            .unwrap_or_else(|| self.directions.near(&g.trajectory, anchor, t));
        let tension = r.and_then(|r| r.tension_at(t)).unwrap_or(g.tension);
        (dir, TautGains { tension, ..*g })
    }

    /// Whether the state's [`State::integral`] is integrated: the flexible
    /// law with integral action (beyond the paper).
    pub fn integrates(&self) -> bool {
        matches!(self.config.mode, Mode::Flexible(g) if g.integral > 0.0)
    }

    /// The frame of a moving anchor for the evaluations that follow
    /// (`None`: the paper's fixed pivot and `g e3`).
    pub fn set_frame(&mut self, frame: Option<Frame>) {
        self.frame = frame;
    }

    /// `ω̇_i` that the last [`Controller::evaluate`] computed for its
    /// feedforward, when the plant's force is exactly `force` (the full
    /// model's thrust without a disturbance): the integrator reuses it.
    pub fn omega_dot_for(&self, force: &V3) -> Option<&[V3]> {
        self.feedforward.omega_dot_for(force)
    }

    /// `ω̇_i` for `force` on the state the feedforward just swept, its own
    /// or on its kept factors (see
    /// [`feedforward::Feedforward::omega_dot_at`]): its `G_0`.
    pub fn omega_dot_at(
        &mut self,
        force: &V3,
        model: &Model,
        q: &[V3],
        omega_dot: &mut [V3],
    ) -> Option<V3> {
        self.feedforward.omega_dot_at(force, model, q, omega_dot)
    }

    /// The same sweep's force of the chain on the pivot, `G_0`.
    pub fn pivot_force_for(&self, force: &V3) -> Option<V3> {
        self.feedforward.pivot_force_for(force)
    }

    /// Whether the feedforward's sweep keeps its factors for
    /// [`Controller::stretch_sensitivity_for`] (a rigid drum holding a
    /// tension); its numbers are the same bits either way.
    pub fn keep_factors(&mut self, keep: bool) {
        self.feedforward.keep_factors(keep);
        self.memo.valid = false;
    }

    /// The same sweep's `δG_0` and `δω̇_i` per unit of `l̈/l`, if it kept
    /// its factors and was for exactly `force` (see
    /// [`crate::physics::dynamics::Dynamics::stretch_sensitivity`]).
    pub fn stretch_sensitivity_for(
        &mut self,
        force: &V3,
        model: &Model,
        q: &[V3],
        omega_dot: &mut [V3],
    ) -> Option<V3> {
        self.feedforward
            .stretch_sensitivity_for(force, model, q, omega_dot)
    }

    /// A disarmed vehicle's output: no thrust, no moment; the law's
    /// `u_cmd` and errors as it would have asked (the plots keep them).
    fn disarmed_output(&mut self, model: &Model, t: f64, s: &State) -> ControlOutput {
        let mut out = self.outer(model, t, s).unwrap_or_else(ControlOutput::zero);
        out.u = V3::zeros();
        out.f = 0.0;
        out.moment = V3::zeros();
        out.saturated = false;
        // No integral wind-up on the ground.
        out.integral_rate = V3::zeros();
        out.disarmed = true;
        out
    }

    /// The outer loop at `(t, s)`: its output, or None without one.
    fn outer(&mut self, model: &Model, t: f64, s: &State) -> Option<ControlOutput> {
        let mut out = ControlOutput::zero();
        match self.config.mode {
            Mode::Taut(g) => {
                // The tether as the model has it at this call: an elastic
                // one stretches and a winch pays it out (SPEC §8). The
                // paper's fixed links keep the constants of the start.
                if model.tether_length() != self.link.l || model.tether_mass() != self.link.ml {
                    self.link = taut::LinkConstants::of(model);
                }
                let (q, w) = taut::link_state(&model.link_len, &s.q, &s.omega);
                let (r, g) = self.taut_at(&g, t, t);
                let (e_q, e_w) = taut::errors(&q, &w, &r);
                let gravity = self.frame.map(|f| f.gravity);
                out.u_cmd = taut::thrust_in(&g, &self.link, &q, &w, &r, gravity.as_ref());
                out.e_q = e_q.norm();
                out.e_w = e_w.norm();
                out.q_d = Some(r.q);
                out.x_d = Some(r.q * self.link.l);
                out.tension_d = Some(g.tension);
            }
            Mode::Flexible(g) => {
                let law = self.flexible.as_mut()?;
                // SPEC §8: the gain over the length a winch paid out, at a
                // step's start (a failed Riccati solve keeps the gain).
                if self.step_start {
                    let _ = law.schedule(model);
                }
                let gravity = self.frame.map(|f| f.gravity);
                let fo = law.thrust(
                    model,
                    t,
                    &s.q,
                    &s.omega,
                    self.stabilizing,
                    gravity.as_ref(),
                    &s.integral,
                );
                if g.integral > 0.0 {
                    let k = law.integral_gains(model);
                    let (_, rate) = flexible::integral_action(&k, model.g, &s.integral, &fo.e_x);
                    out.integral_rate = rate;
                    self.integral_error = (fo.e_x, fo.e_v);
                }
                out.u_cmd = fo.u;
                out.x_d = Some(fo.x_ref);
                out.stabilizing = fo.stabilizing;
                let up_dir = -E3;
                out.e_q =
                    s.q.iter()
                        .map(|q| up_dir.cross(q).norm_squared())
                        .sum::<f64>()
                        .sqrt();
                out.e_w = s.omega.iter().map(|w| w.norm_squared()).sum::<f64>().sqrt();
            }
            Mode::OpenLoop(_) | Mode::None => return None,
        }
        Some(out)
    }

    /// The outer loop's thrust at `t ± h` along the actual closed loop of
    /// the chain ([`feedforward`]), given its thrust `u0` at `t`.
    fn predicted_thrusts(
        &mut self,
        model: &Model,
        t: f64,
        s: &State,
        u0: &V3,
        thrust: feedforward::AppliedThrust,
        h: f64,
    ) -> [V3; 2] {
        // The references at t ± h (the own reference's, where there is one).
        let mut at = |dt: f64| match self.config.mode {
            Mode::Taut(g) => Some(self.taut_at(&g, t + dt, t)),
            _ => None,
        };
        let taut_refs = [at(-h), at(h)];
        let Self {
            config,
            link,
            flexible,
            feedforward,
            stabilizing,
            frame,
            integral_error,
            reference: _,
            landing: _,
            disarmed: _,
            step_start: _,
            directions: _,
            memo: _,
        } = self;
        let frame = frame.as_ref();
        let gravity = |tau: f64| frame.map(|f| f.gravity_at(tau));
        match config.mode {
            Mode::Taut(_) => {
                let [Some(minus), Some(plus)] = taut_refs else {
                    return [*u0; 2];
                };
                let refs = [minus, plus];
                // For n = 1 the law reads the link itself (as at t), so the
                // path carries the chain; for n > 1 only the vehicle.
                let single = s.n() == 1;
                feedforward.predict(model, s, u0, thrust, h, single, frame, |tau, p| {
                    let (q, w) = if single {
                        (p.q[0], p.omega[0])
                    } else {
                        taut::virtual_link(&p.x, &p.v)
                    };
                    let (r, g) = &refs[usize::from(tau > 0.0)];
                    taut::thrust_in(g, link, &q, &w, r, gravity(tau).as_ref())
                })
            }
            Mode::Flexible(_) => match flexible.as_mut() {
                Some(law) => {
                    law.reference_piece = Some(t);
                    let u = feedforward.predict(model, s, u0, thrust, h, true, frame, |tau, p| {
                        let g = gravity(tau);
                        // ∫e_x at t + τ: I + τ e_x + τ² ė_x / 2 (zero-cost
                        // without integral action, which ignores it).
                        let (e_x, e_v) = *integral_error;
                        let integral = s.integral + e_x * tau + e_v * (0.5 * tau * tau);
                        law.thrust(
                            model,
                            t + tau,
                            p.q,
                            p.omega,
                            *stabilizing,
                            g.as_ref(),
                            &integral,
                        )
                        .u
                    });
                    law.reference_piece = None;
                    u
                }
                None => [*u0; 2],
            },
            Mode::OpenLoop(_) | Mode::None => [*u0; 2],
        }
    }

    /// Evaluates the controller at `(t, s)`.
    pub fn evaluate(&mut self, model: &Model, t: f64, s: &State) -> ControlOutput {
        let at_start = self.step_start;
        if at_start
            && let Some(out) = self.memo.out
            && self
                .memo
                .matches(t, s, model, self.frame.as_ref(), self.stabilizing)
        {
            self.disarmed = self.memo.disarmed;
            self.step_start = false;
            #[cfg(test)]
            {
                self.memo.hits += 1;
            }
            return out;
        }
        self.memo.valid = false;
        self.feedforward.invalidate();
        if let Some(landing) = self.landing {
            let down = *self
                .disarmed
                .get_or_insert_with(|| landing.down(t, &s.position(&model.link_len)));
            if down {
                let out = self.disarmed_output(model, t, s);
                self.step_start = false;
                return out;
            }
        }
        let limits = self.config.limits;
        let full = self.config.model == ModelKind::Full;
        let mut out = match self.outer(model, t, s) {
            Some(mut out) => {
                if full {
                    // (eqn fi), as the plant will apply it.
                    let f = -out.u_cmd.dot(&(s.r * E3));
                    let (bounded, clipped) = limits.bound_f(f);
                    let thrust = feedforward::AppliedThrust {
                        f: bounded,
                        clipped,
                    };
                    let h = attitude::FEEDFORWARD_H;
                    let [um, up] = self.predicted_thrusts(model, t, s, &out.u_cmd, thrust, h);
                    let a = attitude::control(
                        &self.config.attitude,
                        model,
                        &s.r,
                        &s.big_omega,
                        &[um, out.u_cmd, up],
                        h,
                    );
                    out.f = a.f;
                    out.moment = a.moment;
                    out.e_r = a.e_r.norm();
                    out.e_big_omega = a.e_omega.norm();
                    out.r_c = Some(a.r_c);
                    out.omega_c = Some(a.omega_c);
                    out.omega_c_dot = Some(a.omega_c_dot);
                } else {
                    out.u = out.u_cmd;
                }
                out
            }
            None => self.open_loop(),
        };
        self.limit(&mut out, &s.r);
        if at_start {
            self.memo
                .store(t, s, model, self.frame.as_ref(), self.stabilizing);
            self.memo.disarmed = self.disarmed;
            self.memo.out = Some(out);
        }
        self.step_start = false;
        out
    }
}

impl Controller {
    /// The output of a mode without an outer loop (`None`, `OpenLoop`)
    /// before the limits.
    fn open_loop(&self) -> ControlOutput {
        let mut out = ControlOutput::zero();
        if let Mode::OpenLoop(o) = self.config.mode {
            if self.config.model == ModelKind::Full {
                out.f = o.f;
                out.moment = o.moment;
            } else {
                out.u = o.thrust;
            }
            out.u_cmd = out.u;
        }
        out
    }

    /// The actuator limits on `out`, and the thrust vector `u` as the plant
    /// applies it with the attitude `r` (full model: `−f R e3`).
    fn limit(&self, out: &mut ControlOutput, r: &M3) {
        let limits = self.config.limits;
        if self.config.model == ModelKind::Full {
            let (f, moment, clipped) = limits.apply_full(out.f, out.moment);
            out.f = f;
            out.moment = moment;
            out.saturated = clipped;
            out.u = -(r * E3) * out.f;
        } else {
            let (u, clipped) = limits.apply_simplified(out.u);
            out.u = u;
            out.saturated = clipped;
            out.f = out.u.norm();
        }
    }

    /// Whether the output depends on the state only through the attitude's
    /// `R e3` (`None` and `OpenLoop` without a landing): then
    /// [`Controller::open_loop_output`] is [`Controller::evaluate`], bit for
    /// bit, and nothing of an evaluation is kept for later (no memo is
    /// needed; [`Controller::set_config`] forgets a previous law's sweep).
    /// What lets a run go in lanes ([`crate::physics::sim::Lanes`]).
    pub fn is_open_loop(&self) -> bool {
        matches!(self.config.mode, Mode::None | Mode::OpenLoop(_)) && self.landing.is_none()
    }

    /// [`Controller::evaluate`] of an open-loop controller
    /// ([`Controller::is_open_loop`]) in a state of attitude `r`, by the same
    /// operations, without touching its memo.
    pub fn open_loop_output(&self, r: &M3) -> ControlOutput {
        let mut out = self.open_loop();
        self.limit(&mut out, r);
        out
    }
}

impl ControlOutput {
    pub(crate) fn zero() -> Self {
        Self {
            u: V3::zeros(),
            u_cmd: V3::zeros(),
            f: 0.0,
            moment: V3::zeros(),
            e_q: 0.0,
            e_w: 0.0,
            e_r: 0.0,
            e_big_omega: 0.0,
            q_d: None,
            x_d: None,
            tension_d: None,
            r_c: None,
            omega_c: None,
            omega_c_dot: None,
            stabilizing: false,
            saturated: false,
            integral_rate: V3::zeros(),
            disarmed: false,
        }
    }
}
