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
    // Below 1e-3 rad `1 − cos θ` keeps only a few digits (at 1e-7 rad it is
    // 5e-15 ± 1e-16); the half-angle form `2 sin²(θ/2)` keeps them all.
    // Above, the original form is kept so that runs stay bit for bit.
    let c = if th < 1e-3 {
        let s = (0.5 * th).sin();
        2.0 * s * s / (th * th)
    } else {
        (1.0 - th.cos()) / (th * th)
    };
    M3::identity() + k * (th.sin() / th) + k * k * c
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

    /// The matrix exponential by its power series, summed until the terms
    /// vanish: an independent computation of `exp(hat(w))`.
    fn exp_series(w: &V3) -> M3 {
        let k = hat(w);
        let (mut term, mut sum) = (M3::identity(), M3::identity());
        for j in 1..60 {
            term = term * k / j as f64;
            sum += term;
        }
        sum
    }

    /// The quaternion of a rotation by `angle` about the unit `axis`.
    fn quat(angle: f64, axis: V3) -> [f64; 4] {
        let a = axis.normalize() * (0.5 * angle).sin();
        [(0.5 * angle).cos(), a.x, a.y, a.z]
    }

    fn same_up_to_sign(p: [f64; 4], q: [f64; 4], tol: f64) -> bool {
        let d = |s: f64| (0..4).map(|k| (p[k] - s * q[k]).abs()).fold(0.0, f64::max);
        d(1.0) < tol || d(-1.0) < tol
    }

    #[test]
    fn hat_vee_roundtrip_and_cross() {
        let a = V3::new(0.3, -1.2, 2.0);
        let b = V3::new(-0.7, 0.4, 0.1);
        assert!((hat(&a) * b - a.cross(&b)).norm() < 1e-15);
        assert!((vee(&hat(&a)) - a).norm() < 1e-15);
    }

    #[test]
    fn vee_reads_the_skew_part_only() {
        let a = V3::new(0.3, -1.2, 2.0);
        let sym = Matrix3::new(1.0, 0.5, -0.25, 0.5, 2.0, 0.75, -0.25, 0.75, -3.0);
        assert!((vee(&(hat(&a) + sym)) - a).norm() < 1e-15);
        // A matrix with no symmetric part hidden in one triangle: the upper
        // and lower entries each count half.
        let mut m = M3::zeros();
        m[(2, 1)] = 1.0;
        m[(0, 2)] = 2.0;
        m[(1, 0)] = 3.0;
        assert_eq!(vee(&m), V3::new(0.5, 1.0, 1.5));
    }

    #[test]
    fn exp_matches_the_power_series_at_any_angle() {
        for w in [
            V3::new(0.4, -2.5, 1.1),
            V3::new(1e-3, 2e-3, -5e-4),
            V3::new(3.0, 0.1, -0.2),
            V3::new(0.0, 0.0, std::f64::consts::PI),
        ] {
            let (r, s) = (exp_so3(&w), exp_series(&w));
            assert!((r - s).norm() < 1e-13, "{w:?}: {}", (r - s).norm());
        }
        assert_eq!(exp_so3(&V3::zeros()), M3::identity());
        // Below 1e-8 rad the second-order term is still there: R_xy =
        // −w_z + w_x w_y / 2 to the last digits (Rodrigues' 1 − cos θ would
        // round to 0 there and lose it).
        for w in [
            V3::new(3e-9, -4e-9, 2e-9),
            V3::new(6e-8, 5e-8, -7e-8),
            V3::new(2e-5, -3e-5, 1e-5),
        ] {
            let (r, s) = (exp_so3(&w), exp_series(&w));
            for (i, j) in [(0, 1), (0, 2), (1, 2), (1, 0)] {
                let rel = ((r[(i, j)] - s[(i, j)]) / s[(i, j)]).abs();
                assert!(rel < 1e-12, "{w:?} ({i},{j}): {rel:e}");
            }
            // The diagonal: 1 − (w_y² + w_z²)/2.
            let d = 1.0 - 0.5 * (w.y * w.y + w.z * w.z);
            assert!((r[(0, 0)] - d).abs() < 1e-20);
        }
    }

    #[test]
    fn rotation_from_quaternion_is_the_exponential() {
        for (angle, axis) in [
            (0.7, V3::new(1.0, 2.0, -0.5)),
            (2.9, V3::new(-0.3, 0.1, 1.0)),
            (-1.3, V3::new(0.2, -1.0, 0.4)),
        ] {
            let q = quat(angle, axis);
            let r = rotation_from_quaternion(q[0], q[1], q[2], q[3]);
            let e = exp_so3(&(axis.normalize() * angle));
            assert!((r - e).norm() < 1e-14, "{angle} {axis:?}");
        }
    }

    /// Each of Shepperd's four branches (trace > 0; then the largest
    /// diagonal entry x, y or z), against the quaternion the rotation was
    /// built from, up to its sign. The near-half-turns are chosen so that a
    /// wrong branch divides by a tiny `s` and loses digits: 1e-12 tells.
    #[test]
    fn quaternion_from_rotation_in_every_branch() {
        let pi = std::f64::consts::PI;
        let cases = [
            (0.7, V3::new(1.0, 2.0, -0.5)),
            // Near the identity only the trace branch keeps the digits.
            (1e-5, V3::new(1.0, 2.0, -0.5)),
            (-3e-6, V3::new(-0.2, 0.1, 1.0)),
            (pi - 0.1, V3::new(1.0, 1e-7, 2e-7)),
            (pi - 0.1, V3::new(2e-7, 1.0, -1e-7)),
            (pi - 0.1, V3::new(-1e-7, 2e-7, 1.0)),
            (pi, V3::new(1.0, 0.3, 0.0)),
            (pi, V3::new(0.0, 1.0, 0.3)),
            (pi, V3::new(1e-7, 0.0, 1.0)),
            (pi, V3::new(0.0, 1e-7, 1.0)),
            (-2.0, V3::new(0.5, -0.4, 0.3)),
        ];
        for (angle, axis) in cases {
            let q = quat(angle, axis);
            let r = exp_so3(&(axis.normalize() * angle));
            let got = quaternion_from_rotation(&r);
            assert!(
                same_up_to_sign(got, q, 1e-12),
                "{angle} {axis:?}: {got:?} vs {q:?}"
            );
            let n: f64 = got.iter().map(|c| c * c).sum();
            assert!((n - 1.0).abs() < 1e-15);
        }
        // A matrix off SO(3) by a common factor still gives a unit
        // quaternion, about the same axis, in every branch.
        for (angle, axis) in [
            (0.9, V3::new(0.2, 0.3, 1.0)),
            (pi - 0.1, V3::new(1.0, 0.1, 0.0)),
        ] {
            let q = quat(angle, axis);
            let r = rotation_from_quaternion(q[0], q[1], q[2], q[3]) * 1.1;
            let got = quaternion_from_rotation(&r);
            let n: f64 = got.iter().map(|c| c * c).sum();
            assert!((n - 1.0).abs() < 1e-15, "{n}");
            assert!(same_up_to_sign(got, q, 0.05), "{got:?} vs {q:?}");
        }
    }

    #[test]
    fn quaternion_roundtrip() {
        let r = exp_so3(&V3::new(0.4, -2.5, 1.1));
        let q = quaternion_from_rotation(&r);
        let r2 = rotation_from_quaternion(q[0], q[1], q[2], q[3]);
        assert!((r - r2).norm() < 1e-12);
        assert!(orthogonality_error(&r) < 1e-14);
    }

    /// Two Newton–Schulz steps against the polar factor `U Vᵀ` of an SVD.
    #[test]
    fn reorthonormalize_is_the_polar_factor() {
        let r = exp_so3(&V3::new(1.0, 0.2, -0.3));
        let mut noise = M3::zeros();
        for (k, v) in noise.iter_mut().enumerate() {
            *v = 1e-3 * ((k as f64 * 1.7).sin());
        }
        let a = r + noise;
        let svd = a.svd(true, true);
        let polar = svd.u.unwrap() * svd.v_t.unwrap();
        let p = reorthonormalize(&a);
        // Quadratic convergence: 1e-3 → 1e-6 → 1e-12.
        assert!((p - polar).norm() < 1e-10, "{:e}", (p - polar).norm());
        assert!(orthogonality_error(&p) < 1e-10);
    }

    #[test]
    fn orthogonality_error_is_the_frobenius_norm() {
        // RᵀR − I of diag(2, 1, 1) is diag(3, 0, 0).
        let r = Matrix3::from_diagonal(&V3::new(2.0, 1.0, 1.0));
        assert_eq!(orthogonality_error(&r), 3.0);
        let mut s = M3::identity();
        s[(0, 1)] = 1.0;
        // RᵀR − I = [[0, 1, 0], [1, 1, 0], [0, 0, 0]]: √3.
        assert!((orthogonality_error(&s) - 3f64.sqrt()).abs() < 1e-15);
    }
}
