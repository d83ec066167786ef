//! Four rotors in the plus configuration (SPEC §9, `[quadrotor.rotors]`):
//! what turns the controller's `(f, M)` into forces a real vehicle can
//! make. Beyond the paper, which applies `f` and `M` directly.
//!
//! Rotor k sits at `d b_k` in the body frame (1: `+b1`, 2: `+b2`, 3: `−b1`,
//! 4: `−b2`) and pushes `T_k = k_f ω_k²` along `−b3` (up: `e3` points
//! down); rotors 1 and 3 spin so that their drag torque `k_m ω_k²` acts
//! along `+b3`, 2 and 4 along `−b3`. Hence, with `c = k_m / k_f`,
//!
//! ```text
//! f  = T1 + T2 + T3 + T4
//! M1 = d (T4 − T2)        (r × F for r = ±d b2, F = −T b3)
//! M2 = d (T1 − T3)
//! M3 = c (T1 − T2 + T3 − T4)
//! ```
//!
//! **Limits and their priority.** Each `T_k` lies in `[0, k_f ω_max²]`: a
//! rotor cannot push down, nor spin past its top speed. When the demand
//! does not fit, the collective thrust `f` is kept first (clipped only to
//! `[0, 4 T_max]`), then roll and pitch `(M1, M2)` are scaled down together
//! as far as needed, then yaw `M3`: holding altitude and attitude matters
//! more than holding the heading. `saturated` says that any of these bit.
//!
//! **Motor lag.** With `time_constant = τ > 0` each rotor speed is a
//! state, `ω̇_k = (ω_cmd,k − ω_k)/τ`, `ω_cmd,k = √(T_k/k_f)`, and the
//! vehicle feels the thrusts of the speeds it has; `τ = 0` applies the
//! commanded thrusts at once.

use super::controller::ControlOutput;
use super::so3::{E3, V3};
use super::state::State;

/// Rotor count (plus configuration).
pub const COUNT: usize = 4;

/// The rotors of SPEC §9.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotors {
    /// `d`, m: from the body's centre to each rotor.
    pub arm: f64,
    /// `k_f`, N s²: `T = k_f ω²`.
    pub thrust_coefficient: f64,
    /// `k_m`, N m s²: drag torque `k_m ω²`.
    pub torque_coefficient: f64,
    /// `τ`, s (0: no lag).
    pub time_constant: f64,
    /// `ω_max`, rad/s (`∞`: no upper limit).
    pub max_speed: f64,
}

impl Rotors {
    /// `T_max = k_f ω_max²` of one rotor, N.
    pub fn max_thrust(&self) -> f64 {
        self.thrust_coefficient * self.max_speed * self.max_speed
    }

    fn yaw_arm(&self) -> f64 {
        self.torque_coefficient / self.thrust_coefficient
    }

    /// `(f, M)` of the rotor thrusts `t`.
    pub fn wrench(&self, t: &[f64; COUNT]) -> (f64, V3) {
        let (d, c) = (self.arm, self.yaw_arm());
        let f = t[0] + t[1] + t[2] + t[3];
        let m = V3::new(
            d * (t[3] - t[1]),
            d * (t[0] - t[2]),
            c * (t[0] - t[1] + t[2] - t[3]),
        );
        (f, m)
    }

    /// The thrusts that make `(f, M)` exactly, limits ignored: the inverse
    /// of [`Rotors::wrench`].
    pub fn allocate(&self, f: f64, m: &V3) -> [f64; COUNT] {
        let (d, c) = (self.arm, self.yaw_arm());
        let (q, rp, y) = (0.25 * f, 0.5 / d, 0.25 / c);
        [
            q + m.y * rp + m.z * y,
            q - m.x * rp - m.z * y,
            q - m.y * rp + m.z * y,
            q + m.x * rp - m.z * y,
        ]
    }

    /// The thrusts for `(f, M)` within `[0, T_max]`, by the priority of the
    /// module's doc (f, then roll and pitch, then yaw), and whether a limit
    /// changed them.
    pub fn allocate_limited(&self, f: f64, m: &V3) -> ([f64; COUNT], bool) {
        let t_max = self.max_thrust();
        let f_ok = f.clamp(0.0, COUNT as f64 * t_max);
        let base = [0.25 * f_ok; COUNT];
        let roll_pitch = self.allocate(0.0, &V3::new(m.x, m.y, 0.0));
        let yaw = self.allocate(0.0, &V3::new(0.0, 0.0, m.z));
        let alpha = largest_fit(&base, &roll_pitch, t_max);
        let mid: [f64; COUNT] = std::array::from_fn(|k| base[k] + alpha * roll_pitch[k]);
        let beta = largest_fit(&mid, &yaw, t_max);
        let t = std::array::from_fn(|k| (mid[k] + beta * yaw[k]).clamp(0.0, t_max));
        (t, f_ok != f || alpha < 1.0 || beta < 1.0)
    }

    /// The rotor speeds that make the thrusts `t`, rad/s.
    pub fn speeds_for(&self, t: &[f64; COUNT]) -> [f64; COUNT] {
        t.map(|t| (t.max(0.0) / self.thrust_coefficient).sqrt())
    }

    /// The thrusts of the rotor speeds `w`, N.
    pub fn thrusts_of(&self, w: &[f64]) -> [f64; COUNT] {
        std::array::from_fn(|k| self.thrust_coefficient * w[k] * w[k])
    }

    /// Whether the rotor speeds are states (a motor lag).
    pub fn lags(&self) -> bool {
        self.time_constant > 0.0
    }

    /// The rotors between the controller's `(f, M)` in `c` and the vehicle
    /// in state `s`: `c.f`, `c.moment` and `c.u` become what the rotors
    /// make (lagging rotors: from the speeds they have, `s.rotors`),
    /// `c.saturated` counts their limits too; `rates` gets the lagging
    /// rotors' `ω̇_k` (left alone when it is not 4 long). Returns the
    /// rotor speeds.
    pub fn apply(&self, c: &mut ControlOutput, s: &State, rates: &mut [f64]) -> [f64; COUNT] {
        let (cmd, clipped) = self.allocate_limited(c.f, &c.moment);
        let want = self.speeds_for(&cmd);
        let (thrusts, speeds) = if self.lags() && s.rotors.len() == COUNT {
            if rates.len() == COUNT {
                for k in 0..COUNT {
                    rates[k] = (want[k] - s.rotors[k]) / self.time_constant;
                }
            }
            let w: [f64; COUNT] = std::array::from_fn(|k| s.rotors[k]);
            (self.thrusts_of(&w), w)
        } else {
            (cmd, want)
        };
        let (f, moment) = self.wrench(&thrusts);
        c.f = f;
        c.moment = moment;
        c.u = -(s.r * E3) * f;
        c.saturated |= clipped;
        speeds
    }
}

/// The largest `s ∈ [0, 1]` with `base + s · dir` inside `[0, max]` for
/// every rotor (`base` is inside).
fn largest_fit(base: &[f64; COUNT], dir: &[f64; COUNT], max: f64) -> f64 {
    let mut s = 1.0f64;
    for (b, d) in base.iter().zip(dir) {
        if *d > 0.0 && b + d > max {
            s = s.min((max - b) / d);
        } else if *d < 0.0 && b + d < 0.0 {
            s = s.min(b / -d);
        }
    }
    s.max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> Rotors {
        Rotors {
            arm: 0.17,
            thrust_coefficient: 1e-5,
            torque_coefficient: 1.6e-7,
            time_constant: 0.03,
            max_speed: 1200.0,
        }
    }

    /// The moment of each rotor's force `−T b3` at its position, summed,
    /// plus the drag torques: the plus configuration from first principles.
    fn wrench_by_cross_products(r: &Rotors, t: &[f64; COUNT]) -> (f64, V3) {
        let d = r.arm;
        let pos = [
            V3::new(d, 0.0, 0.0),
            V3::new(0.0, d, 0.0),
            V3::new(-d, 0.0, 0.0),
            V3::new(0.0, -d, 0.0),
        ];
        let spin = [1.0, -1.0, 1.0, -1.0];
        let mut m = V3::zeros();
        for k in 0..COUNT {
            m += pos[k].cross(&V3::new(0.0, 0.0, -t[k]));
            m += V3::new(
                0.0,
                0.0,
                spin[k] * r.torque_coefficient * t[k] / r.thrust_coefficient,
            );
        }
        (t.iter().sum(), m)
    }

    #[test]
    fn the_wrench_is_the_sum_of_the_rotors_forces_and_torques() {
        let r = spec();
        let t = [3.0, 2.5, 1.0, 4.0];
        let (f, m) = r.wrench(&t);
        let (f2, m2) = wrench_by_cross_products(&r, &t);
        assert_eq!(f, f2);
        assert!((m - m2).norm() < 1e-15, "{m:?} vs {m2:?}");
    }

    #[test]
    fn allocation_inverts_the_wrench_when_no_limit_is_active() {
        let r = spec();
        for (f, m) in [
            (10.3, V3::new(0.05, -0.08, 0.01)),
            (20.0, V3::new(-0.3, 0.2, -0.02)),
        ] {
            let (t, sat) = r.allocate_limited(f, &m);
            assert!(!sat);
            assert!(t.iter().all(|t| *t > 0.0 && *t < r.max_thrust()));
            let (f2, m2) = r.wrench(&t);
            assert!((f2 - f).abs() < 1e-12 && (m2 - m).norm() < 1e-12);
            let w = r.speeds_for(&t);
            let back = r.thrusts_of(&w);
            assert!(t.iter().zip(&back).all(|(a, b)| (a - b).abs() < 1e-12));
        }
    }

    #[test]
    fn a_moment_beyond_the_limits_keeps_f_then_roll_and_pitch() {
        let r = spec();
        // Roll and pitch far beyond what 10 N of thrust can lean on: f is
        // kept (2.5 N a rotor), (M1, M2) scaled together until rotor 1
        // reaches 0 N: α = 2.5 / (4 · 0.5/d) = 0.2125; then yaw gets what
        // still fits, until rotor 2 (at 2.5 − 0.2125 · 3 · 0.5/d = 0.625 N)
        // reaches 0: β = 0.625 / (0.5 · 0.25/c) = 0.08 of it.
        let m = V3::new(3.0, -4.0, 0.5);
        let (t, sat) = r.allocate_limited(10.0, &m);
        assert!(sat);
        assert!(t.iter().all(|t| *t >= 0.0 && *t <= r.max_thrust()));
        let (f, got) = r.wrench(&t);
        assert!((f - 10.0).abs() < 1e-12, "{f}");
        let (alpha, beta) = (2.5 * 0.17 / 2.0, 0.625 / (0.5 * 0.25 / 0.016));
        assert!(
            (got.x - alpha * m.x).abs() < 1e-12 && (got.y - alpha * m.y).abs() < 1e-12,
            "{got:?}"
        );
        assert!((got.z - beta * m.z).abs() < 1e-12, "{got:?}");
        // Rotor 1 at 0 N after roll and pitch, rotor 2 after yaw.
        let want = [0.625, 0.0, 5.625, 3.75];
        assert!(
            t.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
            "{t:?}"
        );
        // A small yaw demand with room left is met in full.
        let (t, sat) = r.allocate_limited(10.0, &V3::new(0.0, 0.0, 0.01));
        assert!(!sat);
        assert!((r.wrench(&t).1.z - 0.01).abs() < 1e-12);
        // f beyond four rotors at full speed: 4 T_max, no moment room left.
        let (t, sat) = r.allocate_limited(100.0, &V3::new(0.1, 0.0, 0.0));
        assert!(sat);
        assert!(t.iter().all(|t| (*t - r.max_thrust()).abs() < 1e-12));
        // A negative f: every rotor at rest.
        let (t, sat) = r.allocate_limited(-1.0, &V3::zeros());
        assert!(sat && t == [0.0; COUNT]);
    }
}
