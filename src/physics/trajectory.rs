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
            DirectionTrajectory::FigureEight => EightAngles::at(t).direction(),
        }
    }
}

/// The figure-eight's `θ = a sin(w_a t)`, `φ = b sin(w_b t) + π/2`.
const EIGHT_A: f64 = PI / 6.0;
const EIGHT_WA: f64 = 0.2 * PI;
const EIGHT_B: f64 = PI / 18.0;
const EIGHT_WB: f64 = 0.4 * PI;

/// The sines and cosines the figure-eight at `t` is made of: of `w_a t`,
/// `w_b t`, `θ` and `φ`. [`DirectionTrajectory::at`] takes them from
/// `sin_cos`; [`EightAngles::shifted`] from those at a nearby time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct EightAngles {
    sa: f64,
    ca: f64,
    sb: f64,
    cb: f64,
    st: f64,
    ct: f64,
    sp: f64,
    cp: f64,
}

/// `(sin x, cos x)` for `|x| ≤` [`SMALL`] by their series, exact to
/// rounding there (the first term left out is below 1e-20 of the result).
fn sin_cos_small(x: f64) -> (f64, f64) {
    let x2 = x * x;
    (
        x - x * x2 * (1.0 / 6.0) + x * x2 * x2 * (1.0 / 120.0),
        1.0 - x2 * 0.5 + x2 * x2 * (1.0 / 24.0),
    )
}

/// The largest angle step [`EightAngles::shifted`] takes.
const SMALL: f64 = 1e-3;

impl EightAngles {
    fn at(t: f64) -> Self {
        let (sa, ca) = (EIGHT_WA * t).sin_cos();
        let (sb, cb) = (EIGHT_WB * t).sin_cos();
        let th = EIGHT_A * sa;
        let ph = EIGHT_B * sb + PI / 2.0;
        let (st, ct) = th.sin_cos();
        let (sp, cp) = ph.sin_cos();
        Self {
            sa,
            ca,
            sb,
            cb,
            st,
            ct,
            sp,
            cp,
        }
    }

    /// The angles at `t + tau` from these at `t`, by the addition theorems
    /// with the small steps' sines and cosines from their series: no
    /// `sin_cos` (the feedforward asks for `t ± h`, h = 30 µs, beside every
    /// `t`). The same numbers as [`EightAngles::at`] to rounding (a few
    /// ulp); `None` where a step exceeds [`SMALL`].
    fn shifted(&self, tau: f64) -> Option<Self> {
        let (x, y) = (EIGHT_WA * tau, EIGHT_WB * tau);
        if !(x.abs() <= SMALL && y.abs() <= SMALL) {
            return None;
        }
        let (sx, cx) = sin_cos_small(x);
        let (sy, cy) = sin_cos_small(y);
        let sa = self.sa * cx + self.ca * sx;
        let ca = self.ca * cx - self.sa * sx;
        let sb = self.sb * cy + self.cb * sy;
        let cb = self.cb * cy - self.sb * sy;
        // θ and φ move by d and e (differences of the rounded angles).
        let d = EIGHT_A * sa - EIGHT_A * self.sa;
        let e = EIGHT_B * sb - EIGHT_B * self.sb;
        if !(d.abs() <= SMALL && e.abs() <= SMALL) {
            return None;
        }
        let (sd, cd) = sin_cos_small(d);
        let (se, ce) = sin_cos_small(e);
        Some(Self {
            sa,
            ca,
            sb,
            cb,
            st: self.st * cd + self.ct * sd,
            ct: self.ct * cd - self.st * sd,
            sp: self.sp * ce + self.cp * se,
            cp: self.cp * ce - self.sp * se,
        })
    }

    /// `q = [cosθ cosφ, sinθ, −cosθ sinφ]` with `ω_d`, `ω̇_d` from these.
    fn direction(&self) -> DirectionRef {
        let (a, wa) = (EIGHT_A, EIGHT_WA);
        let (b, wb) = (EIGHT_B, EIGHT_WB);
        let th_d = a * wa * self.ca;
        let th_dd = -a * wa * wa * self.sa;
        let ph_d = b * wb * self.cb;
        let ph_dd = -b * wb * wb * self.sb;
        let (st, ct, sp, cp) = (self.st, self.ct, self.sp, self.cp);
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

/// The last few [`DirectionTrajectory::at`] of a controller, by the exact
/// time: an RK4 step asks for the figure-eight at `t`, `t + dt/2` (twice)
/// and `t + dt`, each also at `± h` for the feedforward, and the next step
/// starts at this one's `t + dt`, so half of them were computed already
/// (four `sin_cos` each). Those at `t ± h` ([`DirectionCache::near`]) are
/// shifted from the angles at `t`, without a `sin_cos`.
#[derive(Clone, Debug, Default)]
pub struct DirectionCache {
    /// (time, the time its angles were shifted from (itself: computed
    /// afresh), trajectory, direction, angles).
    entries: [(u64, u64, DirectionTrajectory, DirectionRef, EightAngles); 4],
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
    /// `trajectory.at(t)` bit for bit, from the cache where it has it.
    pub fn at(&mut self, trajectory: &DirectionTrajectory, t: f64) -> DirectionRef {
        self.near(trajectory, t, t)
    }

    fn find(&self, trajectory: &DirectionTrajectory, base: f64, t: f64) -> Option<usize> {
        let key = (t.to_bits(), base.to_bits());
        self.entries
            .iter()
            .position(|(k, b, tr, _, _)| (*k, *b) == key && tr == trajectory)
    }

    /// `trajectory.at(t)` to rounding for a `t` near `base`: the angles at
    /// `base` (as [`DirectionCache::at`] has them) shifted by `t − base`
    /// ([`EightAngles::shifted`]; afresh if the step is too long), from the
    /// cache where it has them. So the answer is a function of `(base, t)`
    /// alone, whatever the cache held: a run replayed from a cloned
    /// controller, or sampled between steps, gets the same bits. `base ==
    /// t` is [`DirectionCache::at`].
    pub fn near(&mut self, trajectory: &DirectionTrajectory, base: f64, t: f64) -> DirectionRef {
        if let DirectionTrajectory::Fixed(_) = trajectory {
            return trajectory.at(t);
        }
        if let Some(k) = self.find(trajectory, base, t) {
            return self.entries[k].3;
        }
        let angles = if t == base {
            EightAngles::at(t)
        } else {
            let from = match self.find(trajectory, base, base) {
                Some(k) => self.entries[k].4,
                None => EightAngles::at(base),
            };
            // `t − base`: exact where |base| ≥ |t − base| (here h = 30 µs),
            // else rounded below 1e-20 s.
            from.shifted(t - base).unwrap_or_else(|| EightAngles::at(t))
        };
        let r = angles.direction();
        self.entries[self.next] = (t.to_bits(), base.to_bits(), *trajectory, r, angles);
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

    /// The angles shifted from a nearby time against `sin_cos` at that
    /// time: to a few ulp for the feedforward's ±h and for steps up to
    /// the largest taken, and refused beyond it.
    #[test]
    fn shifted_angles_are_the_direct_ones_to_rounding() {
        let eight = DirectionTrajectory::FigureEight;
        let mut worst = 0.0f64;
        for k in 0..400 {
            let t = -0.5 + 0.0371 * k as f64;
            let base = EightAngles::at(t);
            for tau in [3e-5, -3e-5, 1e-6, -2.5e-4, 7.9e-4, -7.9e-4] {
                let got = base.shifted(tau).expect("a small step").direction();
                // Against sin_cos at t + τ as rounded (the rounding of the
                // time is in the gap too; w t's own rounding grows it past
                // the bound beyond t ≈ 14 s).
                let want = eight.at(t + tau);
                assert_eq!(want, EightAngles::at(t + tau).direction());
                for (a, b) in [
                    (got.q, want.q),
                    (got.omega, want.omega),
                    (got.omega_dot, want.omega_dot),
                ] {
                    worst = worst.max((a - b).amax());
                }
            }
            assert_eq!(base.shifted(1e-2), None, "a step past SMALL");
        }
        // Measured: 7.8e-16 (the largest of the components of q_d, ω_d, ω̇_d).
        assert!(worst < 2e-15, "{worst:e}");
    }

    /// What the cache answers near a base is the base's angles shifted,
    /// whether or not it holds the base; asked again it is the same bits;
    /// for the base itself it is `at`.
    #[test]
    fn the_cache_shifts_from_the_base_it_holds() {
        let eight = DirectionTrajectory::FigureEight;
        let t = 1.234;
        let mut cache = DirectionCache::default();
        assert_eq!(cache.near(&eight, t, t), eight.at(t));
        let plus = cache.near(&eight, t, t + 3e-5);
        let want = EightAngles::at(t)
            .shifted((t + 3e-5) - t)
            .unwrap()
            .direction();
        assert_eq!(plus, want);
        assert_eq!(cache.near(&eight, t, t + 3e-5), plus);
        assert_eq!(
            cache.at(&eight, t + 3e-5),
            eight.at(t + 3e-5),
            "at is at's bits"
        );
        // Without the base in the cache: the same shift, not `at` afresh;
        // and `at` of that time is `at`'s bits, not the shifted ones.
        let mut fresh = DirectionCache::default();
        let minus = EightAngles::at(t)
            .shifted((t - 3e-5) - t)
            .unwrap()
            .direction();
        assert_eq!(fresh.near(&eight, t, t - 3e-5), minus);
        assert_ne!(minus, eight.at(t - 3e-5), "the two differ in rounding here");
        assert_eq!(fresh.at(&eight, t - 3e-5), eight.at(t - 3e-5));
        // A time reached from two bases gets each base's answer.
        let other = t - 6e-5;
        let from_other = EightAngles::at(other)
            .shifted((t - 3e-5) - other)
            .unwrap()
            .direction();
        assert_ne!(from_other, minus);
        assert_eq!(fresh.near(&eight, other, t - 3e-5), from_other);
        assert_eq!(fresh.near(&eight, t, t - 3e-5), minus);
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
