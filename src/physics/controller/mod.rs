//! The controllers of SPEC §2: `taut` (Section III), `flexible` (Section
//! IV), `open-loop` and `none`, each for the `full` model (thrust along
//! `−R e3`, attitude controller of Section III-C) or the `simplified` one
//! (the commanded `u` is applied directly).
//!
//! Every evaluation returns the inputs together with the controller's
//! errors and desired values, for the CSV, the plots and the renderer.

pub mod attitude;
pub mod flexible;
pub mod taut;

use crate::physics::model::Model;
use crate::physics::so3::{E3, M3, V3};
use crate::physics::state::State;
pub use attitude::AttitudeGains;
pub use flexible::FlexibleGains;
pub use taut::TautGains;

/// Which equations of motion the input acts through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// `u = −f R e3` with the attitude dynamics (eqns dotR, Wdot).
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

/// Optional actuator limits (`[quadrotor] max_thrust`, `max_moment`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Limits {
    /// Bound on `‖u‖` (simplified) or `|f|` (full), N.
    pub max_thrust: Option<f64>,
    /// Bound on `‖M‖`, N m.
    pub max_moment: Option<f64>,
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
    /// Thrust the outer loop asked for (eqn u, uFT or uLC), before the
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
    /// Flexible mode: the linear stabilizer (eqn uLC) is active.
    pub stabilizing: bool,
    /// An actuator limit clipped the input.
    pub saturated: bool,
}

/// Why a controller cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControllerError {
    #[error(
        "the flexible controller needs n ≥ 2 links (for n = 1, 𝓑(q) of eqn xddotFT is singular)"
    )]
    FlexibleNeedsTwoLinks,
    #[error("LQR for eqn (LEOM) failed: {0}")]
    Lqr(#[from] crate::physics::lqr::LqrError),
}

/// A controller with its scratch space. Gains can be changed between
/// evaluations ([`Controller::set_config`]) without a reset.
#[derive(Clone, Debug)]
pub struct Controller {
    config: ControllerConfig,
    link: taut::LinkConstants,
    flexible: Option<(flexible::FlexibleLaw, flexible::ChainPredictor)>,
}

impl Controller {
    /// `initial` supplies `x(0)` for the flexible mode's `y_d(t)`.
    pub fn new(
        config: ControllerConfig,
        model: &Model,
        initial: &State,
    ) -> Result<Self, ControllerError> {
        let flexible = match config.mode {
            Mode::Flexible(g) => {
                if model.n() < 2 {
                    return Err(ControllerError::FlexibleNeedsTwoLinks);
                }
                let x0 = initial.position(&model.link_len);
                Some((
                    flexible::FlexibleLaw::new(model, g, x0)?,
                    flexible::ChainPredictor::new(model.n()),
                ))
            }
            _ => None,
        };
        Ok(Self {
            config,
            link: taut::LinkConstants::of(model),
            flexible,
        })
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Changes gains live. Switching *into* the flexible mode keeps `x(0)`
    /// of the original run when there is one, else uses `state`.
    pub fn set_config(
        &mut self,
        config: ControllerConfig,
        model: &Model,
        state: &State,
    ) -> Result<(), ControllerError> {
        if let Mode::Flexible(g) = config.mode {
            match &mut self.flexible {
                Some((law, _)) => law.set_gains(model, g)?,
                None => {
                    if model.n() < 2 {
                        return Err(ControllerError::FlexibleNeedsTwoLinks);
                    }
                    let x0 = state.position(&model.link_len);
                    self.flexible = Some((
                        flexible::FlexibleLaw::new(model, g, x0)?,
                        flexible::ChainPredictor::new(model.n()),
                    ));
                }
            }
        }
        self.config = config;
        Ok(())
    }

    /// The outer loop at `t`, with its thrust at `t ± h` when `predict`.
    fn outer(
        &mut self,
        model: &Model,
        t: f64,
        s: &State,
        predict: Option<f64>,
    ) -> Option<(ControlOutput, V3, V3)> {
        let mut out = ControlOutput::zero();
        match self.config.mode {
            Mode::Taut(g) => {
                let (q, w) = if s.n() == 1 {
                    (s.q[0], s.omega[0])
                } else {
                    taut::virtual_link(&s.position(&model.link_len), &s.velocity(&model.link_len))
                };
                let r = g.trajectory.at(t);
                let (e_q, e_w) = taut::errors(&q, &w, &r);
                out.u_cmd = taut::thrust(&g, &self.link, &q, &w, &r);
                out.e_q = e_q.norm();
                out.e_w = e_w.norm();
                out.q_d = Some(r.q);
                out.x_d = Some(r.q * self.link.l);
                out.tension_d = Some(g.tension);
                let (um, up) = match predict {
                    Some(h) => {
                        let at = |h: f64| {
                            let (half, end) =
                                (g.trajectory.at(t + h / 2.0), g.trajectory.at(t + h));
                            taut::predicted_thrust(&g, &self.link, &q, &w, [&r, &half, &end], h)
                        };
                        (at(-h), at(h))
                    }
                    None => (out.u_cmd, out.u_cmd),
                };
                Some((out, um, up))
            }
            Mode::Flexible(_) => {
                let (law, pred) = self.flexible.as_mut()?;
                let fo = law.thrust(model, t, &s.q, &s.omega);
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
                let (um, up) = match predict {
                    Some(h) => (
                        pred.predicted_thrust(law, model, &s.q, &s.omega, t, -h),
                        pred.predicted_thrust(law, model, &s.q, &s.omega, t, h),
                    ),
                    None => (out.u_cmd, out.u_cmd),
                };
                Some((out, um, up))
            }
            Mode::OpenLoop(_) | Mode::None => None,
        }
    }

    /// Evaluates the controller at `(t, s)`.
    pub fn evaluate(&mut self, model: &Model, t: f64, s: &State) -> ControlOutput {
        let limits = self.config.limits;
        let full = self.config.model == ModelKind::Full;
        let h = attitude::FEEDFORWARD_H;
        let mut out = match self.outer(model, t, s, full.then_some(h)) {
            Some((mut out, um, up)) => {
                if full {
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
                } else {
                    out.u = out.u_cmd;
                }
                out
            }
            None => {
                let mut out = ControlOutput::zero();
                if let Mode::OpenLoop(o) = self.config.mode {
                    if full {
                        out.f = o.f;
                        out.moment = o.moment;
                    } else {
                        out.u = o.thrust;
                    }
                    out.u_cmd = out.u;
                }
                out
            }
        };
        if full {
            if let Some(max) = limits.max_thrust
                && out.f.abs() > max
            {
                out.f = out.f.clamp(-max, max);
                out.saturated = true;
            }
            if let Some(max) = limits.max_moment {
                let nm = out.moment.norm();
                if nm > max {
                    out.moment *= max / nm;
                    out.saturated = true;
                }
            }
            out.u = -(s.r * E3) * out.f;
        } else {
            if let Some(max) = limits.max_thrust {
                let nu = out.u.norm();
                if nu > max {
                    out.u *= max / nu;
                    out.saturated = true;
                }
            }
            out.f = out.u.norm();
        }
        out
    }
}

impl ControlOutput {
    fn zero() -> Self {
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
            stabilizing: false,
            saturated: false,
        }
    }
}
