//! SPEC §8's winch at the anchor: it pays the tether out and reels it in,
//! on a speed schedule or under a tension loop, within its speed,
//! acceleration and length limits.
//!
//! The drum is a state `(L, L̇)` (the length paid out and the reel-out
//! speed) plus the tension loop's integral, integrated by the same RK4 as
//! the tether. The drum follows a reel-speed command `s_c` with
//! `L̈ = clamp(ṡ_c + (s_c − L̇)/τ, ±max_acceleration)`, `τ` =
//! [`DRUM_TIME_CONSTANT`]: a feasible speed schedule (slopes within the
//! acceleration limit) is then followed exactly, `L̈ = ṡ_c`, so that the
//! length is the schedule's integral; the PI loop's command is followed
//! with the drum's lag.

/// The drum's speed loop, s: how fast it takes up a change of the
/// commanded reel speed (a geared electric drive; 50 ms).
pub const DRUM_TIME_CONSTANT: f64 = 0.05;

/// What the winch is told to do.
#[derive(Clone, Debug, PartialEq)]
pub enum WinchMode {
    /// A piecewise-linear reel-out speed `(t, m/s)` (held before the
    /// first and after the last point).
    Speed(Vec<(f64, f64)>),
    /// Hold `tension` where the tether leaves the drum by a PI loop on the
    /// reel speed: `s_c = k_p (T_w − T_set) + k_i ∫ (T_w − T_set) dt`
    /// (pays out when the tether pulls harder than the set point).
    Tension { tension: f64, kp: f64, ki: f64 },
}

/// A winch: its command and its limits. A `Winch` that exists is valid
/// (limits > 0, `min_length < max_length`, a schedule sorted in time).
#[derive(Clone, Debug, PartialEq)]
pub struct Winch {
    pub mode: WinchMode,
    /// m/s, both directions.
    pub max_speed: f64,
    /// m/s².
    pub max_acceleration: f64,
    /// m: below it the winch stops reeling in.
    pub min_length: f64,
    /// m: above it the winch stops paying out.
    pub max_length: f64,
}

/// The drum's state.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct WinchState {
    /// Unstretched length paid out, m.
    pub length: f64,
    /// Reel-out speed `L̇`, m/s (> 0 paying out).
    pub speed: f64,
    /// `∫ (T_w − T_set) dt` of the tension loop, N s.
    pub integral: f64,
}

/// The time derivative of a [`WinchState`], and the command behind it.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct WinchRate {
    pub length: f64,
    pub speed: f64,
    pub integral: f64,
}

impl WinchState {
    pub fn add(&self, k: &WinchRate, h: f64) -> Self {
        Self {
            length: self.length + k.length * h,
            speed: self.speed + k.speed * h,
            integral: self.integral + k.integral * h,
        }
    }
}

impl Winch {
    /// The schedule's speed and its slope at `t` (right-sided at a point).
    pub fn schedule_at(points: &[(f64, f64)], t: f64) -> (f64, f64) {
        match points {
            [] => (0.0, 0.0),
            [(_, s)] => (*s, 0.0),
            _ => {
                if t < points[0].0 {
                    return (points[0].1, 0.0);
                }
                for w in points.windows(2) {
                    let ((t0, s0), (t1, s1)) = (w[0], w[1]);
                    if t < t1 && t1 > t0 {
                        let slope = (s1 - s0) / (t1 - t0);
                        return (s0 + slope * (t - t0), slope);
                    }
                }
                (points[points.len() - 1].1, 0.0)
            }
        }
    }

    /// The reel speed the drum is told at `t` with tension `tension` at the
    /// drum, and its known rate of change: the schedule or the PI loop,
    /// within `max_speed` and slowed so that the drum can stop, at
    /// `max_acceleration`, before the length limits.
    pub fn command(&self, t: f64, s: &WinchState, tension: f64) -> (f64, f64) {
        let (raw, slope) = match &self.mode {
            WinchMode::Speed(points) => Self::schedule_at(points, t),
            WinchMode::Tension {
                tension: set,
                kp,
                ki,
            } => (kp * (tension - set) + ki * s.integral, 0.0),
        };
        // The room left to brake in, less what the drum covers while it
        // takes up the command (its lag τ at the present speed).
        let lag = s.speed.abs() * DRUM_TIME_CONSTANT;
        let room = |d: f64| (2.0 * self.max_acceleration * (d - lag).max(0.0)).sqrt();
        let out_room = room(self.max_length - s.length);
        let in_room = room(s.length - self.min_length);
        let hi = self.max_speed.min(out_room);
        let lo = -self.max_speed.min(in_room);
        if raw > hi {
            (hi, 0.0)
        } else if raw < lo {
            (lo, 0.0)
        } else {
            (raw, slope)
        }
    }

    /// `(L̇, L̈, d/dt ∫ e)` at `t` in state `s` with tension `tension` at the
    /// drum. The loop's integral stops while the command is limited
    /// (anti-windup).
    pub fn rate(&self, t: f64, s: &WinchState, tension: f64) -> WinchRate {
        let (cmd, slope) = self.command(t, s, tension);
        let a = self.max_acceleration;
        let accel = (slope + (cmd - s.speed) / DRUM_TIME_CONSTANT).clamp(-a, a);
        let integral = match &self.mode {
            WinchMode::Tension {
                tension: set,
                kp,
                ki,
            } => {
                let raw = kp * (tension - set) + ki * s.integral;
                if (raw - cmd).abs() > 1e-12 * (1.0 + raw.abs()) {
                    0.0
                } else {
                    tension - set
                }
            }
            WinchMode::Speed(_) => 0.0,
        };
        WinchRate {
            length: s.speed,
            speed: accel,
            integral,
        }
    }

    /// The speed the drum starts at: the schedule's first speed, or 0.
    pub fn initial_speed(&self, length: f64) -> f64 {
        let s = WinchState {
            length,
            ..WinchState::default()
        };
        match &self.mode {
            WinchMode::Speed(p) => self.command(p.first().map_or(0.0, |p| p.0), &s, 0.0).0,
            WinchMode::Tension { .. } => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn speed(points: Vec<(f64, f64)>) -> Winch {
        Winch {
            mode: WinchMode::Speed(points),
            max_speed: 3.0,
            max_acceleration: 5.0,
            min_length: 0.5,
            max_length: 100.0,
        }
    }

    #[test]
    fn the_schedule_is_piecewise_linear_and_held_at_its_ends() {
        let p = vec![(0.0, 0.0), (2.0, 1.0), (18.0, 1.0), (20.0, -1.0)];
        assert_eq!(Winch::schedule_at(&p, -1.0), (0.0, 0.0));
        assert_eq!(Winch::schedule_at(&p, 1.0), (0.5, 0.5));
        assert_eq!(Winch::schedule_at(&p, 10.0), (1.0, 0.0));
        assert_eq!(Winch::schedule_at(&p, 19.5), (-0.5, -1.0));
        assert_eq!(Winch::schedule_at(&p, 25.0), (-1.0, 0.0));
        assert_eq!(Winch::schedule_at(&[(0.0, 2.0)], 7.0), (2.0, 0.0));
    }

    #[test]
    fn a_feasible_schedule_is_followed_exactly() {
        let w = speed(vec![(0.0, 0.0), (2.0, 1.0)]);
        let s = WinchState {
            length: 5.0,
            speed: 0.5,
            integral: 0.0,
        };
        // On the schedule: L̈ is the schedule's slope.
        let r = w.rate(1.0, &s, 0.0);
        assert_eq!(r.length, 0.5);
        assert!((r.speed - 0.5).abs() < 1e-15, "{}", r.speed);
        // Off it by 0.1 m/s: pulled back with τ, within max_acceleration.
        let off = WinchState { speed: 0.4, ..s };
        let r = w.rate(1.0, &off, 0.0);
        assert!((r.speed - (0.5 + 0.1 / DRUM_TIME_CONSTANT)).abs() < 1e-12);
        let far = WinchState { speed: -2.0, ..s };
        assert_eq!(w.rate(1.0, &far, 0.0).speed, 5.0, "max_acceleration");
    }

    #[test]
    fn the_command_stays_within_the_speed_and_the_stopping_distance() {
        let w = speed(vec![(0.0, 10.0)]);
        let s = WinchState {
            length: 50.0,
            ..WinchState::default()
        };
        assert_eq!(w.command(0.0, &s, 0.0).0, 3.0);
        // 0.4 m before max_length: √(2 · 5 · 0.4) = 2 m/s.
        let near = WinchState {
            length: 99.6,
            ..WinchState::default()
        };
        assert!((w.command(0.0, &near, 0.0).0 - 2.0).abs() < 1e-12);
        let inward = speed(vec![(0.0, -10.0)]);
        let low = WinchState {
            length: 0.6,
            ..WinchState::default()
        };
        // 0.1 m above min_length: −√(2 · 5 · 0.1) = −1 m/s.
        assert!((inward.command(0.0, &low, 0.0).0 + 1.0).abs() < 1e-12);
        let at = WinchState {
            length: 0.5,
            ..WinchState::default()
        };
        assert_eq!(inward.command(0.0, &at, 0.0).0, 0.0);
    }

    #[test]
    fn the_tension_loop_pays_out_when_the_tether_pulls_harder() {
        let w = Winch {
            mode: WinchMode::Tension {
                tension: 6.0,
                kp: 2.0,
                ki: 0.5,
            },
            ..speed(vec![])
        };
        let s = WinchState {
            length: 10.0,
            speed: 0.0,
            integral: 1.0,
        };
        // s_c = 2 (7 − 6) + 0.5 · 1 = 2.5 m/s; the integral grows by e = 1.
        let (c, _) = w.command(0.0, &s, 7.0);
        assert!((c - 2.5).abs() < 1e-15);
        assert_eq!(w.rate(0.0, &s, 7.0).integral, 1.0);
        // Saturated at max_speed: the integral holds.
        let r = w.rate(0.0, &s, 9.0);
        assert_eq!(w.command(0.0, &s, 9.0).0, 3.0);
        assert_eq!(r.integral, 0.0);
        // Slack: reels in.
        assert!(w.command(0.0, &s, 0.0).0 < 0.0);
    }
}
