//! The geometric attitude controller of Section III-C (eqns b3i, Rc, fi, Mi):
//! turns the desired thrust `u` of an outer loop into `(f, M)`.
//!
//! `Ω_c = (R_cᵀ Ṙ_c)^∨` and `Ω̇_c` are computed, not set to zero: the outer
//! loop predicts its thrust at `t ± h` along its own reduced closed loop
//! (the simplified model, where the thrust is what it commands; one RK4 step
//! each way), `R_c` is formed at the three times, and `Ṙ_c`, `R̈_c` are central
//! differences: `Ω_c = (R_cᵀ (R_c⁺ − R_c⁻)/2h)^∨`,
//! `Ω̇_c = (R_cᵀ (R_c⁺ − 2R_c + R_c⁻)/h²)^∨` (the symmetric part of
//! `R_cᵀR̈_c` drops out under vee). Errors are O(h²); h = [`FEEDFORWARD_H`].

use crate::physics::model::Model;
use crate::physics::so3::{E3, M3, V3, hat, vee};

/// Time step of the feedforward differences, s.
pub const FEEDFORWARD_H: f64 = 1e-3;

/// Attitude gains: poles of `J s² + (k_Ω/ε) s + k_R/ε²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeGains {
    pub k_r: f64,
    pub k_omega: f64,
    pub eps: f64,
    /// Desired first body axis `b1d`.
    pub b1d: V3,
}

/// Eqns (b3i), (Rc): the commanded attitude for thrust `u`.
///
/// Singular cases, handled without NaN: if `‖u‖ < 1e-9` the body axis is
/// kept (`b3c = fallback_b3`, the current `R e3`); if `b3c ∥ b1d` (within
/// 1e-6) the world axis least aligned with `b3c` replaces `b1d`.
pub fn commanded_attitude(u: &V3, b1d: &V3, fallback_b3: &V3) -> M3 {
    let nu = u.norm();
    let b3 = if nu > 1e-9 { -u / nu } else { *fallback_b3 };
    // −b̂3² b1d is the projection of b1d onto the plane normal to b3.
    let mut b1 = b1d - b3 * b3.dot(b1d);
    if b1.norm() < 1e-6 {
        let k = (0..3)
            .min_by(|&a, &b| b3[a].abs().total_cmp(&b3[b].abs()))
            .unwrap_or(0);
        let mut e = V3::zeros();
        e[k] = 1.0;
        b1 = e - b3 * b3.dot(&e);
    }
    let b1 = b1 / b1.norm();
    let b2 = b3.cross(&b1);
    M3::from_columns(&[b1, b2, b3])
}

/// What the attitude controller computed.
#[derive(Clone, Copy, Debug)]
pub struct AttitudeOutput {
    pub f: f64,
    pub moment: V3,
    pub e_r: V3,
    pub e_omega: V3,
    pub r_c: M3,
    pub omega_c: V3,
}

/// Eqns (fi), (Mi) for desired thrusts `u(t − h), u(t), u(t + h)`.
pub fn control(
    gains: &AttitudeGains,
    model: &Model,
    r: &M3,
    big_omega: &V3,
    u_minus: &V3,
    u: &V3,
    u_plus: &V3,
    h: f64,
) -> AttitudeOutput {
    let b3 = r * E3;
    let rc_m = commanded_attitude(u_minus, &gains.b1d, &b3);
    let rc = commanded_attitude(u, &gains.b1d, &b3);
    let rc_p = commanded_attitude(u_plus, &gains.b1d, &b3);
    let rct = rc.transpose();
    let omega_c = vee(&(rct * (rc_p - rc_m) / (2.0 * h)));
    let omega_c_dot = vee(&(rct * (rc_p - rc * 2.0 + rc_m) / (h * h)));
    let e_r = vee(&(rct * r - r.transpose() * rc)) * 0.5;
    let rtrc = r.transpose() * rc;
    let e_omega = big_omega - rtrc * omega_c;
    // Eqn (fi).
    let f = -u.dot(&b3);
    // Eqn (Mi).
    let j = &model.j;
    let moment = -e_r * (gains.k_r / (gains.eps * gains.eps))
        - e_omega * (gains.k_omega / gains.eps)
        + big_omega.cross(&(j * big_omega))
        - j * (hat(big_omega) * rtrc * omega_c - rtrc * omega_c_dot);
    AttitudeOutput {
        f,
        moment,
        e_r,
        e_omega,
        r_c: rc,
        omega_c,
    }
}
