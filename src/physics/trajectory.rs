//! Desired trajectories: the paper's figure-eight on the sphere
//! (Section III-D), a fixed direction, and `y_d(t)` of Section IV-A.

use super::so3::V3;
use std::f64::consts::PI;

/// A desired link direction with its analytic derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionRef {
    /// `q_d ∈ S²`.
    pub q: V3,
    /// `ω_d` with `q̇_d = ω_d × q_d`, `ω_d · q_d = 0`.
    pub omega: V3,
    /// `ω̇_d`.
    pub omega_dot: V3,
}

/// A desired direction `q_d(t)` for the taut controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DirectionTrajectory {
    /// `q_d = [cosθ cosφ, sinθ, −cosθ sinφ]`, `θ = π/6 sin 0.2πt`,
    /// `φ = π/18 sin 0.4πt + π/2`.
    FigureEight,
    /// A constant unit direction.
    Fixed(V3),
}

impl DirectionTrajectory {
    /// `q_d`, `ω_d = q_d × q̇_d` and `ω̇_d = q_d × q̈_d`, in closed form.
    pub fn at(&self, t: f64) -> DirectionRef {
        match *self {
            DirectionTrajectory::Fixed(q) => DirectionRef {
                q,
                omega: V3::zeros(),
                omega_dot: V3::zeros(),
            },
            DirectionTrajectory::FigureEight => {
                let (a, wa) = (PI / 6.0, 0.2 * PI);
                let (b, wb) = (PI / 18.0, 0.4 * PI);
                let th = a * (wa * t).sin();
                let th_d = a * wa * (wa * t).cos();
                let th_dd = -a * wa * wa * (wa * t).sin();
                let ph = b * (wb * t).sin() + PI / 2.0;
                let ph_d = b * wb * (wb * t).cos();
                let ph_dd = -b * wb * wb * (wb * t).sin();
                let (st, ct, sp, cp) = (th.sin(), th.cos(), ph.sin(), ph.cos());
                let q = V3::new(ct * cp, st, -ct * sp);
                let q_th = V3::new(-st * cp, ct, st * sp);
                let q_ph = V3::new(-ct * sp, 0.0, -ct * cp);
                let q_thth = V3::new(-ct * cp, -st, ct * sp);
                let q_thph = V3::new(st * sp, 0.0, st * cp);
                let q_phph = V3::new(-ct * cp, 0.0, ct * sp);
                let q_d = q_th * th_d + q_ph * ph_d;
                let q_dd = q_th * th_dd
                    + q_ph * ph_dd
                    + q_thth * (th_d * th_d)
                    + q_thph * (2.0 * th_d * ph_d)
                    + q_phph * (ph_d * ph_d);
                DirectionRef {
                    q,
                    omega: q.cross(&q_d),
                    omega_dot: q.cross(&q_dd),
                }
            }
        }
    }
}

/// The last few [`DirectionTrajectory::at`] of a controller, by the exact
/// time: an RK4 step asks for the figure-eight at `t`, `t + dt/2` (twice)
/// and `t + dt`, each also at `± h` for the feedforward, and the next step
/// starts at this one's `t + dt`, so half of them were computed already
/// (four `sin_cos` each). The same numbers, bit for bit.
#[derive(Clone, Debug, Default)]
pub struct DirectionCache {
    entries: [(u64, DirectionTrajectory, DirectionRef); 4],
    next: usize,
}

impl Default for DirectionRef {
    fn default() -> Self {
        DirectionRef {
            q: V3::zeros(),
            omega: V3::zeros(),
            omega_dot: V3::zeros(),
        }
    }
}

impl Default for DirectionTrajectory {
    fn default() -> Self {
        DirectionTrajectory::Fixed(V3::zeros())
    }
}

impl DirectionCache {
    /// `trajectory.at(t)`, from the cache where it has it.
    pub fn at(&mut self, trajectory: &DirectionTrajectory, t: f64) -> DirectionRef {
        if let DirectionTrajectory::Fixed(_) = trajectory {
            return trajectory.at(t);
        }
        let key = t.to_bits();
        if let Some((_, _, r)) = self
            .entries
            .iter()
            .find(|(k, tr, _)| *k == key && tr == trajectory)
        {
            return *r;
        }
        let r = trajectory.at(t);
        self.entries[self.next] = (key, *trajectory, r);
        self.next = (self.next + 1) % self.entries.len();
        r
    }
}

/// `y_d(t) = x(0) e^{−γt} + (1−δ)(1−e^{−γt}) x_d` of Section IV-A, with its
/// first two derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionRef {
    pub x0: V3,
    pub x_d: V3,
    pub delta: f64,
    pub gamma: f64,
}

impl PositionRef {
    /// `(y_d, ẏ_d, ÿ_d)` at t.
    pub fn at(&self, t: f64) -> (V3, V3, V3) {
        let e = (-self.gamma * t).exp();
        let target = self.x_d * (1.0 - self.delta);
        let diff = self.x0 - target;
        (
            target + diff * e,
            diff * (-self.gamma * e),
            diff * (self.gamma * self.gamma * e),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cache_gives_the_trajectorys_own_bits_and_follows_a_change() {
        let mut cache = DirectionCache::default();
        let eight = DirectionTrajectory::FigureEight;
        let fixed = DirectionTrajectory::Fixed(V3::new(0.6, 0.0, -0.8));
        for k in 0..40 {
            // Times that repeat (an RK4 step's stages) and times that do not.
            let t = 0.001 * (k / 3) as f64 + if k % 3 == 2 { 0.0005 } else { 0.0 };
            assert_eq!(cache.at(&eight, t), eight.at(t));
            assert_eq!(cache.at(&fixed, t), fixed.at(t));
        }
        // A trajectory changed at a time already cached is not mistaken
        // for the old one.
        let t = 0.0123;
        let _ = cache.at(&eight, t);
        let other = DirectionTrajectory::Fixed(V3::new(0.0, 0.0, -1.0));
        assert_eq!(cache.at(&other, t), other.at(t));
    }

    #[test]
    fn figure_eight_derivatives_match_finite_differences() {
        let tr = DirectionTrajectory::FigureEight;
        for &t in &[0.0, 0.37, 1.9, 4.2, 7.7] {
            let h = 1e-5;
            let r = tr.at(t);
            assert!((r.q.norm() - 1.0).abs() < 1e-14);
            assert!(r.omega.dot(&r.q).abs() < 1e-12);
            let qd_fd = (tr.at(t + h).q - tr.at(t - h).q) / (2.0 * h);
            assert!((r.omega.cross(&r.q) - qd_fd).norm() < 1e-8, "q̇_d at t={t}");
            let wd_fd = (tr.at(t + h).omega - tr.at(t - h).omega) / (2.0 * h);
            assert!((r.omega_dot - wd_fd).norm() < 1e-7, "ω̇_d at t={t}");
        }
        // Starts straight up.
        assert!((tr.at(0.0).q - V3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
    }

    #[test]
    fn y_d_derivatives_and_limits() {
        let r = PositionRef {
            x0: V3::new(2.46, 0.0, -0.43),
            x_d: V3::new(0.0, 0.0, -5.0),
            delta: 0.01,
            gamma: 1.0,
        };
        assert!((r.at(0.0).0 - r.x0).norm() < 1e-15);
        assert!((r.at(60.0).0 - r.x_d * 0.99).norm() < 1e-12);
        let h = 1e-5;
        let t = 0.8;
        let fd1 = (r.at(t + h).0 - r.at(t - h).0) / (2.0 * h);
        let fd2 = (r.at(t + h).1 - r.at(t - h).1) / (2.0 * h);
        assert!((fd1 - r.at(t).1).norm() < 1e-8);
        assert!((fd2 - r.at(t).2).norm() < 1e-8);
    }
}
