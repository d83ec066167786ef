//! From a running controller back to the scenario file's tables: what the
//! window shows and saves ([`ControllerSection::describing`]), and the one
//! conversion the tables' defaults use too.

use super::{AttitudeSection, ControllerSection, FlexibleSection, OpenLoopSection, TautSection};
use crate::physics::controller::{
    AttitudeGains, ControllerConfig, FlexibleGains, Mode, ModelKind, TautGains,
};
use crate::physics::trajectory::DirectionTrajectory;

impl From<&TautGains> for TautSection {
    fn from(g: &TautGains) -> Self {
        let (trajectory, direction) = match g.trajectory {
            DirectionTrajectory::FigureEight => (Some("figure-eight".into()), None),
            DirectionTrajectory::Fixed(d) => (None, Some([d.x, d.y, d.z])),
        };
        Self {
            kq: g.kq,
            kw: g.kw,
            tension: g.tension,
            trajectory,
            direction,
        }
    }
}

impl From<&AttitudeGains> for AttitudeSection {
    fn from(a: &AttitudeGains) -> Self {
        Self {
            k_r: a.k_r,
            k_omega: a.k_omega,
            eps: a.eps,
            b1d: [a.b1d.x, a.b1d.y, a.b1d.z],
        }
    }
}

impl From<&FlexibleGains> for FlexibleSection {
    fn from(g: &FlexibleGains) -> Self {
        Self {
            kx: g.kx,
            kv: g.kv,
            delta: g.delta,
            gamma: g.gamma,
            switch_time: g.switch_time,
            lqr_q: g.lqr_q,
            lqr_r: g.lqr_r,
            integral: g.integral,
            lqr_integral: g.lqr_integral,
        }
    }
}

impl ControllerSection {
    /// The section that describes `config`, the controller a run uses: the
    /// mode, the model and the active mode's gains from `config`; the other
    /// modes' tables kept from `previous` (so a later switch finds them).
    /// The window shows and saves this, so that what it shows is what runs.
    pub fn describing(config: &ControllerConfig, previous: &ControllerSection) -> Self {
        let mut s = previous.clone();
        s.mode = config.mode.name().into();
        s.model = match config.model {
            ModelKind::Full => "full",
            ModelKind::Simplified => "simplified",
        }
        .into();
        s.attitude = Some(AttitudeSection::from(&config.attitude));
        match &config.mode {
            Mode::Taut(g) => s.taut = Some(g.into()),
            Mode::Flexible(g) => s.flexible = Some(g.into()),
            Mode::OpenLoop(o) => {
                s.open_loop = Some(OpenLoopSection {
                    thrust: Some([o.thrust.x, o.thrust.y, o.thrust.z]),
                    f: Some(o.f),
                    moment: Some([o.moment.x, o.moment.y, o.moment.z]),
                });
            }
            Mode::None => {}
        }
        s
    }
}
