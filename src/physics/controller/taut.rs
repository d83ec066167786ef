//! Section III: tracking of the tether direction `q_d(t)` and the tension
//! `T_d` for a taut tether ((eqn uprl1), (eqn uperp1), (eqn u)).
//!
//! For n > 1 the tether is treated as one taut link of the total mass and
//! length (Section III-D): `q = x/‖x‖`, and the virtual link's angular
//! velocity is that of the quadrotor seen from the pivot,
//! `ω = q × ẋ / ‖x‖` (the component of `ẋ` normal to `q`, divided by the
//! radius). For n = 1 both are exact.

use crate::physics::model::Model;
use crate::physics::so3::{E3, V3};
use crate::physics::trajectory::{DirectionRef, DirectionTrajectory};

/// Gains and references of the taut controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TautGains {
    pub kq: f64,
    pub kw: f64,
    /// Desired tension `T_d`, N.
    pub tension: f64,
    pub trajectory: DirectionTrajectory,
}

impl Default for TautGains {
    /// The scenario defaults (SPEC §3): link poles at s = −2 (double), the
    /// paper's figure-eight, `T_d` = 5 N.
    fn default() -> Self {
        Self {
            kq: 4.0,
            kw: 4.0,
            tension: 5.0,
            trajectory: DirectionTrajectory::FigureEight,
        }
    }
}

/// The constants `α`, `β` of (eqn wdot0) for the (virtual) single link.
#[derive(Clone, Copy, Debug)]
pub struct LinkConstants {
    pub alpha: f64,
    pub beta: f64,
    /// Quadrotor mass `m`.
    pub m: f64,
    /// Link length `l` (total tether length).
    pub l: f64,
    /// The tether's mass `Σ m_i`.
    pub ml: f64,
    pub g: f64,
    /// `α / g`, for an apparent gravity other than `g e3`.
    pub alpha_per_g: f64,
}

impl LinkConstants {
    pub fn of(model: &Model) -> Self {
        let (m, ml, l) = (model.m, model.tether_mass(), model.tether_length());
        Self {
            alpha: (m + ml / 2.0) * model.g / ((m + ml / 3.0) * l),
            beta: 1.0 / ((m + ml / 3.0) * l),
            m,
            l,
            ml,
            g: model.g,
            alpha_per_g: (m + ml / 2.0) / ((m + ml / 3.0) * l),
        }
    }
}

/// The virtual link `(q, ω)` of the whole tether: `q = x/‖x‖`, `ω = q × ẋ/‖x‖`.
pub fn virtual_link(x: &V3, v: &V3) -> (V3, V3) {
    let r = x.norm().max(1e-12);
    let q = x / r;
    (q, q.cross(v) / r)
}

/// The (virtual) link the law acts on, from the chain state: for n = 1 the
/// link itself, else [`virtual_link`] of the quadrotor's position and velocity.
pub fn link_state(link_len: &[f64], q: &[V3], w: &[V3]) -> (V3, V3) {
    if q.len() == 1 {
        return (q[0], w[0]);
    }
    let (mut x, mut v) = (V3::zeros(), V3::zeros());
    for ((qi, wi), li) in q.iter().zip(w).zip(link_len) {
        x += qi * *li;
        v += wi.cross(qi) * *li;
    }
    virtual_link(&x, &v)
}

/// Errors `e_q = q_d × q`, `e_ω = ω + q̂² ω_d`.
pub fn errors(q: &V3, w: &V3, r: &DirectionRef) -> (V3, V3) {
    (r.q.cross(q), w + q.cross(&q.cross(&r.omega)))
}

/// (eqn dotwu): the closed-loop link acceleration that the controller
/// imposes on the simplified model.
pub fn closed_loop_omega_dot(g: &TautGains, q: &V3, w: &V3, r: &DirectionRef) -> V3 {
    let (e_q, e_w) = errors(q, w, r);
    let qdot = w.cross(q);
    -e_q * g.kq - e_w * g.kw - qdot * q.dot(&r.omega) - q.cross(&q.cross(&r.omega_dot))
}

/// (eqn u) = (eqn uprl1) + (eqn uperp1): the thrust for link state `(q, ω)` at t.
pub fn thrust(g: &TautGains, c: &LinkConstants, q: &V3, w: &V3, r: &DirectionRef) -> V3 {
    thrust_in(g, c, q, w, r, None)
}

/// [`thrust`] under the apparent gravity `gravity` of a moving anchor
/// (`g e3 − p̈0`, SPEC §6) in place of `g e3` (`None`: exactly [`thrust`]).
pub fn thrust_in(
    g: &TautGains,
    c: &LinkConstants,
    q: &V3,
    w: &V3,
    r: &DirectionRef,
    gravity: Option<&V3>,
) -> V3 {
    let Some(ga) = gravity else {
        return thrust_still(g, c, q, w, r);
    };
    let u_par = q * (g.tension - c.m * q.dot(ga) - c.m * c.l * w.norm_squared());
    let inner = closed_loop_omega_dot(g, q, w, r) - q.cross(ga) * c.alpha_per_g;
    let u_perp = -q.cross(&inner) / c.beta;
    u_par + u_perp
}

fn thrust_still(g: &TautGains, c: &LinkConstants, q: &V3, w: &V3, r: &DirectionRef) -> V3 {
    // (eqn uprl1): the parallel part makes (eqn T) give T = T_d exactly.
    let u_par = q * (g.tension - c.m * c.g * q.dot(&E3) - c.m * c.l * w.norm_squared());
    // (eqn uperp1): the normal part cancels gravity and imposes (eqn dotwu).
    let inner = closed_loop_omega_dot(g, q, w, r) - q.cross(&E3) * c.alpha;
    let u_perp = -q.cross(&inner) / c.beta;
    u_par + u_perp
}
