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

/// Below this `‖b1d − b3c (b3c·b1d)‖` (the sine of the angle between
/// `b3c` and `b1d`), `b1c` blends towards a fixed axis normal to `b1d`.
pub const B1_BLEND_START: f64 = 1e-3;
/// Below this, `b1c` is that axis's projection alone.
pub const B1_BLEND_END: f64 = 1e-4;

/// (eqn b3i), (eqn Rc): the commanded attitude for thrust `u`.
///
/// Singular cases, handled without NaN and without a jump: if `‖u‖ < 1e-9`
/// the body axis is kept (`b3c = fallback_b3`, the current `R e3`). As
/// `b3c` comes within [`B1_BLEND_START`] (sine of the angle) of `±b1d`,
/// where (eqn Rc) is undefined, `b1c` is the normalized projection of
/// `b1d + w c` onto the plane normal to `b3c`, with `c` a fixed unit axis
/// normal to `b1d` and `w` a smoothstep from 0 (at the start) to 1 (at
/// [`B1_BLEND_END`]), then held at 1: `b1c` is continuous in `u` across
/// both thresholds (a snap to a world axis would make one RK4 stage see
/// `Ω_c ≈ 1/2h`). No tangent field on the sphere is continuous everywhere
/// (the hairy-ball theorem): the points where `b1d + w c` is parallel to
/// `b3c` (one near each of `±b1d`) lie within `B1_BLEND_START` of them, as
/// the paper's own singularities do.
pub fn commanded_attitude(u: &V3, b1d: &V3, fallback_b3: &V3) -> M3 {
    let nu = u.norm();
    let b3 = if nu > 1e-9 { -u / nu } else { *fallback_b3 };
    // −b̂3² b1d is the projection of b1d onto the plane normal to b3.
    let project = |v: &V3| v - b3 * b3.dot(v);
    let mut b1 = project(b1d);
    let s = b1.norm();
    if s < B1_BLEND_START {
        let x = ((B1_BLEND_START - s) / (B1_BLEND_START - B1_BLEND_END)).min(1.0);
        let w = x * x * (3.0 - 2.0 * x);
        let c = fixed_normal(b1d);
        b1 = project(&(b1d + c * w));
        if b1.norm() < 1e-12 {
            // A point of the hairy-ball theorem (b1d + w c ∥ b3c): there
            // b3c is near b1d, so c, normal to b1d, is far from b3c.
            b1 = project(&c);
        }
    }
    let b1 = b1 / b1.norm();
    let b2 = b3.cross(&b1);
    M3::from_columns(&[b1, b2, b3])
}

/// A unit axis normal to `v`, fixed for a given `v`: `v × e_k` for the
/// world axis `e_k` least aligned with it.
fn fixed_normal(v: &V3) -> V3 {
    let k = (0..3)
        .min_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
        .unwrap_or(0);
    let mut e = V3::zeros();
    e[k] = 1.0;
    let c = v.cross(&e);
    c / c.norm()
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
    pub omega_c_dot: V3,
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
        omega_c_dot,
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

    /// `b3c` at angle `asin(sine)` from `b1d = e2`, turned about `e2` by `phi`.
    fn thrust_near_b1d(sine: f64, phi: f64) -> V3 {
        let c = (1.0 - sine * sine).sqrt();
        let b3 = V3::new(sine * phi.cos(), c, sine * phi.sin());
        -b3 * 7.0
    }

    #[test]
    fn b1c_is_continuous_across_the_blend_thresholds() {
        let d = 1e-7;
        for phi in [0.0, 0.4, 1.3, 2.0, 3.0, 4.4, 5.9] {
            for s in [B1_BLEND_START, B1_BLEND_END] {
                let (a, b) = (
                    commanded_attitude(&thrust_near_b1d(s - d, phi), &V3::y(), &E3),
                    commanded_attitude(&thrust_near_b1d(s + d, phi), &V3::y(), &E3),
                );
                // The paper's own rate near the singularity: b1c turns by
                // about δ/s for a step δ in the sine; a snap is O(1).
                let jump = (a.column(0) - b.column(0)).norm();
                assert!(jump < 50.0 * d / s, "φ {phi}, s {s}: b1c jumps by {jump}");
                assert!(orthogonality_error(&a) < 1e-12 && (a.determinant() - 1.0).abs() < 1e-12);
            }
            // Far from b1d, (eqn Rc) itself: b1c is b1d projected.
            let u = thrust_near_b1d(0.01, phi);
            let r = commanded_attitude(&u, &V3::y(), &E3);
            let b3 = -u.normalize();
            let p = V3::y() - b3 * b3.dot(&V3::y());
            assert!((r.column(0) - p.normalize()).norm() < 1e-14);
            // Inside the blend's end, b1c no longer turns with φ on the
            // tiny circle around b1d: it is the fixed axis, projected.
            let near = |phi: f64| commanded_attitude(&thrust_near_b1d(1e-9, phi), &V3::y(), &E3);
            let r = near(phi);
            assert!(orthogonality_error(&r) < 1e-12);
            assert!((r.column(0) - near(0.0).column(0)).norm() < 1e-8, "φ {phi}");
        }
        // Along a path straight through b1d, b1c changes smoothly: no step
        // of 1e-7 in the sine moves it by more than the paper's own rate.
        let mut last = commanded_attitude(&thrust_near_b1d(2e-3, 0.7), &V3::y(), &E3);
        let mut worst = 0.0f64;
        for k in 1..=20_000 {
            let s = 2e-3 - k as f64 * 1e-7;
            let r = commanded_attitude(&thrust_near_b1d(s.max(0.0), 0.7), &V3::y(), &E3);
            worst = worst.max((r.column(0) - last.column(0)).norm());
            last = r;
        }
        assert!(worst < 5e-2, "largest step of b1c: {worst}");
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
