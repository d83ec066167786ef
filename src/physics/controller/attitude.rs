//! The geometric attitude controller of Section III-C ((eqn b3i), (eqn Rc), (eqn fi), (eqn Mi)):
//! turns the desired thrust `u` of an outer loop into `(f, M)`.
//!
//! `Ω_c = (R_cᵀ Ṙ_c)^∨` and `Ω̇_c` are computed, not set to zero: the outer
//! loop's thrust is predicted at `t ± h` along the actual closed loop of the
//! chain ([`super::feedforward`]), `R_c` is formed at the three times, and
//! `Ṙ_c`, `R̈_c` are central differences: `Ω_c = (R_cᵀ (R_c⁺ − R_c⁻)/2h)^∨`,
//! `Ω̇_c = (R_cᵀ (R_c⁺ − 2R_c + R_c⁻)/h²)^∨` (the symmetric part of
//! `R_cᵀR̈_c` drops out under vee). Errors are O(h²); h = [`FEEDFORWARD_H`].

use crate::physics::model::Model;
use crate::physics::so3::{E3, M3, V3, hat, vee};

/// Time step of the feedforward differences, s.
pub const FEEDFORWARD_H: f64 = 3e-5;

/// Attitude gains: poles of `J s² + (k_Ω/ε) s + k_R/ε²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeGains {
    pub k_r: f64,
    pub k_omega: f64,
    pub eps: f64,
    /// Desired first body axis `b1d`.
    pub b1d: V3,
}

impl Default for AttitudeGains {
    /// Roll/pitch poles at −25 and −114 s⁻¹ for the paper's vehicle, well
    /// inside RK4's bound at dt = 1e-3; `b1d = e2` (see the README).
    fn default() -> Self {
        Self {
            k_r: 0.5,
            k_omega: 0.12,
            eps: 0.2,
            b1d: V3::y(),
        }
    }
}

impl AttitudeGains {
    /// The fastest pole of `j s² + (k_Ω/ε) s + k_R/ε²`, s⁻¹, for the
    /// smallest principal inertia `j` (the fastest axis).
    pub fn fastest_pole(&self, j: f64) -> f64 {
        let (kr, kw) = (self.k_r / (self.eps * self.eps), self.k_omega / self.eps);
        let disc = kw * kw - 4.0 * j * kr;
        if disc > 0.0 {
            (kw + disc.sqrt()) / (2.0 * j)
        } else {
            (kr / j).sqrt()
        }
    }
}

/// (eqn b3i), (eqn Rc): the commanded attitude for thrust `u`.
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

/// (eqn fi), (eqn Mi) for desired thrusts `[u(t − h), u(t), u(t + h)]`.
pub fn control(
    gains: &AttitudeGains,
    model: &Model,
    r: &M3,
    big_omega: &V3,
    thrusts: &[V3; 3],
    h: f64,
) -> AttitudeOutput {
    let [u_minus, u, u_plus] = thrusts;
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
    // (eqn fi).
    let f = -u.dot(&b3);
    // (eqn Mi).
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::so3::{exp_so3, orthogonality_error};

    #[test]
    fn commanded_attitude_is_a_rotation_with_b3_against_u() {
        let u = V3::new(1.0, -2.0, -9.0);
        let r = commanded_attitude(&u, &V3::y(), &E3);
        assert!(orthogonality_error(&r) < 1e-14 && (r.determinant() - 1.0).abs() < 1e-14);
        assert!(
            (r.column(2) + u.normalize()).norm() < 1e-14,
            "b3c = −u/‖u‖ (eqn b3i)"
        );
        // b1c is b1d projected on the plane normal to b3c.
        assert!(r.column(0).dot(&V3::y()) > 0.0 && r.column(0).dot(&r.column(2)).abs() < 1e-14);
    }

    #[test]
    fn singular_cases_give_no_nan() {
        // b1d ∥ b3c.
        let r = commanded_attitude(&V3::new(0.0, -5.0, 0.0), &V3::y(), &E3);
        assert!(r.iter().all(|v| v.is_finite()) && orthogonality_error(&r) < 1e-14);
        // ‖u‖ → 0: the current body axis is kept.
        let b3 = exp_so3(&V3::new(0.3, 0.1, 0.0)) * E3;
        let r = commanded_attitude(&V3::zeros(), &V3::y(), &b3);
        assert!((r.column(2) - b3).norm() < 1e-14);
    }

    #[test]
    fn feedforward_matches_a_rotating_command() {
        // u(t) = −f b3(t) with b3 turning about e2 at 0.7 rad/s: Ω_c = 0.7 e2 (body).
        let model = Model::uniform(1.0, [0.01, 0.01, 0.02], 1, 0.1, 1.0).unwrap();
        let gains = AttitudeGains {
            k_r: 1.0,
            k_omega: 1.0,
            eps: 1.0,
            b1d: V3::x(),
        };
        let w = 0.7;
        let h = FEEDFORWARD_H;
        let u_at = |t: f64| -(exp_so3(&(V3::y() * (w * t))) * E3) * 10.0;
        let out = control(
            &gains,
            &model,
            &M3::identity(),
            &V3::zeros(),
            &[u_at(-h), u_at(0.0), u_at(h)],
            h,
        );
        assert!(
            (out.omega_c - V3::y() * w).norm() < 1e-6,
            "Ω_c = {}",
            out.omega_c
        );
        assert!(out.e_r.norm() < 1e-12 && (out.f - 10.0).abs() < 1e-12);
    }
}
