//! The window's Ctrl+drag as physics: a spring on a point of the chain.

use super::model::Model;
use super::so3::V3;
use super::state::State;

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
