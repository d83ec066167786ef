//! Small helpers on R³, S² and SO(3): the hat and vee maps of the paper and
//! the re-projections the integrator uses to stay on the manifolds.

use nalgebra::{Matrix3, Vector3};

pub type V3 = Vector3<f64>;
pub type M3 = Matrix3<f64>;

/// `e3`, which points *down* (gravity is `+g e3`).
pub const E3: V3 = Vector3::new(0.0, 0.0, 1.0);

/// The hat map: `hat(x) y = x × y`.
#[inline]
pub fn hat(x: &V3) -> M3 {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// The vee map, inverse of [`hat`] on so(3); reads the skew part only.
#[inline]
pub fn vee(s: &M3) -> V3 {
    Vector3::new(
        0.5 * (s[(2, 1)] - s[(1, 2)]),
        0.5 * (s[(0, 2)] - s[(2, 0)]),
        0.5 * (s[(1, 0)] - s[(0, 1)]),
    )
}

/// Closest rotation to a nearly orthogonal `r`: two Newton–Schulz steps of the
/// polar decomposition, `R ← R (3I − RᵀR) / 2`. An RK4 step leaves `r` off
/// SO(3) by ~1e-15, where one step already restores it to rounding; the second
/// makes larger excursions (a big dt) safe too.
pub fn reorthonormalize(r: &M3) -> M3 {
    let mut r = *r;
    for _ in 0..2 {
        let rtr = r.transpose() * r;
        r = r * (M3::identity() * 3.0 - rtr) * 0.5;
    }
    r
}

/// Distance from orthogonality, ‖RᵀR − I‖_F.
pub fn orthogonality_error(r: &M3) -> f64 {
    (r.transpose() * r - M3::identity()).norm()
}

/// Rodrigues' formula: `exp(hat(w))`.
pub fn exp_so3(w: &V3) -> M3 {
    let th = w.norm();
    let k = hat(w);
    if th < 1e-8 {
        return M3::identity() + k + k * k * 0.5;
    }
    M3::identity() + k * (th.sin() / th) + k * k * ((1.0 - th.cos()) / (th * th))
}

/// Rotation matrix (body → inertial) from a unit quaternion `w, x, y, z`.
pub fn rotation_from_quaternion(w: f64, x: f64, y: f64, z: f64) -> M3 {
    Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// Unit quaternion `[w, x, y, z]` of a rotation matrix (Shepperd's method).
pub fn quaternion_from_rotation(r: &M3) -> [f64; 4] {
    let tr = r.trace();
    let q = if tr > 0.0 {
        let s = (tr + 1.0).sqrt() * 2.0;
        [
            0.25 * s,
            (r[(2, 1)] - r[(1, 2)]) / s,
            (r[(0, 2)] - r[(2, 0)]) / s,
            (r[(1, 0)] - r[(0, 1)]) / s,
        ]
    } else if r[(0, 0)] > r[(1, 1)] && r[(0, 0)] > r[(2, 2)] {
        let s = (1.0 + r[(0, 0)] - r[(1, 1)] - r[(2, 2)]).sqrt() * 2.0;
        [
            (r[(2, 1)] - r[(1, 2)]) / s,
            0.25 * s,
            (r[(0, 1)] + r[(1, 0)]) / s,
            (r[(0, 2)] + r[(2, 0)]) / s,
        ]
    } else if r[(1, 1)] > r[(2, 2)] {
        let s = (1.0 + r[(1, 1)] - r[(0, 0)] - r[(2, 2)]).sqrt() * 2.0;
        [
            (r[(0, 2)] - r[(2, 0)]) / s,
            (r[(0, 1)] + r[(1, 0)]) / s,
            0.25 * s,
            (r[(1, 2)] + r[(2, 1)]) / s,
        ]
    } else {
        let s = (1.0 + r[(2, 2)] - r[(0, 0)] - r[(1, 1)]).sqrt() * 2.0;
        [
            (r[(1, 0)] - r[(0, 1)]) / s,
            (r[(0, 2)] + r[(2, 0)]) / s,
            (r[(1, 2)] + r[(2, 1)]) / s,
            0.25 * s,
        ]
    };
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hat_vee_roundtrip_and_cross() {
        let a = V3::new(0.3, -1.2, 2.0);
        let b = V3::new(-0.7, 0.4, 0.1);
        assert!((hat(&a) * b - a.cross(&b)).norm() < 1e-15);
        assert!((vee(&hat(&a)) - a).norm() < 1e-15);
    }

    #[test]
    fn quaternion_roundtrip() {
        let r = exp_so3(&V3::new(0.4, -2.5, 1.1));
        let q = quaternion_from_rotation(&r);
        let r2 = rotation_from_quaternion(q[0], q[1], q[2], q[3]);
        assert!((r - r2).norm() < 1e-12);
        assert!(orthogonality_error(&r) < 1e-14);
    }

    #[test]
    fn reorthonormalize_restores_so3() {
        let r = exp_so3(&V3::new(1.0, 0.2, -0.3)) + M3::from_element(1e-6);
        let p = reorthonormalize(&r);
        assert!(orthogonality_error(&p) < 1e-14);
        assert!((p - r).norm() < 1e-5);
    }
}
