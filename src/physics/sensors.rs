//! What the controllers see (SPEC §9, `[sensors]`): the plant's state as a
//! sensor suite measures it, with seeded noise, a latency and a controller
//! rate. The plant itself stays exact. Beyond the paper, whose laws read
//! the exact state.
//!
//! **Noise** is a deterministic function of `(seed, channel, t)`: a
//! SplitMix64 hash of the three (t in whole nanoseconds) turned into a
//! standard normal by Box–Muller. So the same seed gives the same noise at
//! the same instant whatever `dt` is, in every front end. Channels: the
//! attitude (`R exp(n^)`, `n ~ N(0, σ² I)`), the gyro (`Ω + n`), each link's
//! direction (`exp(n^) q_i`, its `ω_i` turned with it so that it stays
//! normal to `q_i`) and each link's rate (`ω_i + n`, then projected normal
//! to the measured `q_i`).
//!
//! **Timing.** Without `rate` and `delay` the controller runs at every RK4
//! stage on the stage's state measured at that instant: with every noise 0
//! this is the plain run, bit for bit. With a `rate` (or a `delay`, which
//! then runs it once a step) the controller runs at the update instants
//! `t_k = k / rate`, on the state of `t_k − delay` measured at `t_k`, and
//! its command is held (zero-order hold) until the next update; the thrust
//! then acts along the vehicle's actual `−R e3`. `1/rate` and `delay` are
//! whole numbers of steps (checked when the scenario loads), so the delayed
//! state is an exact past state, not an interpolation.

use super::controller::{ControlOutput, Controller, ModelKind};
use super::environment::SplitMix64;
use super::model::Model;
use super::sim::InputHook;
use super::so3::{E3, V3, exp_so3};
use super::state::State;
use std::collections::VecDeque;

/// SPEC §9's `[sensors]`, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensors {
    pub seed: u64,
    /// σ of the attitude's rotation error per axis, rad.
    pub attitude_noise: f64,
    /// σ of the body-rate error per axis, rad/s.
    pub gyro_noise: f64,
    /// σ of each link direction's rotation error per axis, rad.
    pub link_noise: f64,
    /// σ of each link rate's error per axis, rad/s.
    pub link_rate_noise: f64,
    /// Latency, s (a whole number of steps).
    pub delay: f64,
    /// The controller's rate, Hz (`None`: every evaluation, or every step
    /// with a delay).
    pub rate: Option<f64>,
}

/// The channel numbers of [`gaussian`]: three per 3-vector.
const ATTITUDE: u64 = 0;
const GYRO: u64 = 3;
const LINKS: u64 = 6;

impl Sensors {
    /// Whether the controller runs at update instants and holds its command.
    pub fn discrete(&self) -> bool {
        self.rate.is_some() || self.delay > 0.0
    }

    /// Steps between controller updates at step `dt` (at least 1).
    pub fn period_steps(&self, dt: f64) -> u64 {
        self.rate
            .map_or(1, |r| ((1.0 / (r * dt)).round() as u64).max(1))
    }

    /// The delay in steps at step `dt`.
    pub fn delay_steps(&self, dt: f64) -> u64 {
        (self.delay / dt).round() as u64
    }

    /// The state `truth` as measured at `t`, into `out`.
    pub fn measure(&self, t: f64, truth: &State, out: &mut State) {
        out.clone_from(truth);
        let seed = self.seed;
        let noise = |channel: u64, sigma: f64| {
            V3::new(
                gaussian(seed, channel, t),
                gaussian(seed, channel + 1, t),
                gaussian(seed, channel + 2, t),
            ) * sigma
        };
        for i in 0..out.n() {
            let base = LINKS + 6 * i as u64;
            if self.link_noise > 0.0 {
                let turn = exp_so3(&noise(base, self.link_noise));
                out.q[i] = (turn * out.q[i]).normalize();
                out.omega[i] = turn * out.omega[i];
            }
            if self.link_rate_noise > 0.0 {
                let w = out.omega[i] + noise(base + 3, self.link_rate_noise);
                out.omega[i] = w - out.q[i] * w.dot(&out.q[i]);
            }
        }
        if self.attitude_noise > 0.0 {
            out.r *= exp_so3(&noise(ATTITUDE, self.attitude_noise));
        }
        if self.gyro_noise > 0.0 {
            out.big_omega += noise(GYRO, self.gyro_noise);
        }
    }
}

/// The sensors of a running simulation: the states a delay needs, the last
/// measurement and, for a controller at its own rate, the command it holds.
#[derive(Clone, Debug)]
pub struct SensorRun {
    pub sensors: Sensors,
    period: u64,
    delay: u64,
    /// Step-start states, newest last, `delay + 1` at most.
    history: VecDeque<State>,
    pushed_at: Option<u64>,
    /// What the controller saw last.
    pub measured: State,
    /// The held command of a controller at its own rate, and the step of
    /// the update that made it.
    pub held: Option<ControlOutput>,
    updated_at: Option<u64>,
}

impl SensorRun {
    pub fn new(sensors: Sensors, dt: f64, state: &State) -> Self {
        Self {
            sensors,
            period: sensors.period_steps(dt),
            delay: sensors.delay_steps(dt),
            history: VecDeque::new(),
            pushed_at: None,
            measured: state.clone(),
            held: None,
            updated_at: None,
        }
    }

    /// A new step `dt`: the timing in steps follows; the states kept for the
    /// delay were at the old step and are dropped (the delay restarts from
    /// the current state).
    pub fn set_dt(&mut self, dt: f64) {
        self.period = self.sensors.period_steps(dt);
        self.delay = self.sensors.delay_steps(dt);
        self.history.clear();
        self.pushed_at = None;
        self.updated_at = None;
    }

    /// Records the state at the start of step `step` (once per step).
    pub fn record(&mut self, step: u64, state: &State) {
        if self.pushed_at == Some(step) {
            return;
        }
        if self.history.len() > self.delay as usize {
            let mut old = self.history.pop_front().expect("non-empty");
            old.clone_from(state);
            self.history.push_back(old);
        } else {
            self.history.push_back(state.clone());
        }
        self.pushed_at = Some(step);
    }

    /// Whether the controller updates at step `step` (and has not yet).
    pub fn update_due(&self, step: u64) -> bool {
        self.update_instant(step) && self.updated_at != Some(step)
    }

    /// Whether step `step` starts with an update of the controller.
    pub fn update_instant(&self, step: u64) -> bool {
        self.sensors.discrete() && step.is_multiple_of(self.period)
    }

    /// Measures, at `t`, the state of `delay` steps ago (the oldest kept:
    /// the run's first state until the delay has passed).
    pub fn measure_delayed(&mut self, t: f64) {
        if let Some(past) = self.history.front() {
            self.sensors.measure(t, past, &mut self.measured);
        }
    }

    /// Holds `c` as the command of the update at step `step`.
    pub fn hold(&mut self, step: u64, c: ControlOutput) {
        self.held = Some(c);
        self.updated_at = Some(step);
    }
}

/// Before a step (or a sample) at step `step`, time `t`, of a run whose
/// state (the controllers' view of it) is `s`: records it for the delay
/// and, when a controller at its own rate is due, measures and runs it
/// once, holding its command. A sample (`again`) runs it again at an
/// update instant, with its own hook: the step that follows then holds
/// what the sample saw (a simulation sampled first without the hook, as
/// the Python package's is when it is built, must not keep that command).
/// The rigid chain's and the elastic tether's steps share it.
#[allow(clippy::too_many_arguments)]
pub fn sense(
    sr: &mut SensorRun,
    controller: &mut Controller,
    model: &Model,
    step: u64,
    t: f64,
    s: &State,
    hook: &mut impl InputHook,
    again: bool,
) {
    sr.record(step, s);
    let nothing_held = sr.sensors.discrete() && sr.held.is_none();
    if sr.update_due(step) || (again && sr.update_instant(step)) || nothing_held {
        sr.measure_delayed(t);
        let mut c = controller.evaluate(model, t, &sr.measured);
        hook(t, model, &sr.measured, &mut c);
        sr.hold(step, c);
    }
}

/// The controller's output at `t` for the state (or stage) `s`: from `s`
/// itself without sensors, from its measurement, or the command held since
/// the last update of a controller at its own rate (its thrust along the
/// actual `−R e3`). Rotors not applied yet.
pub fn control(
    sensors: Option<&mut SensorRun>,
    controller: &mut Controller,
    model: &Model,
    t: f64,
    s: &State,
    hook: &mut impl InputHook,
) -> ControlOutput {
    match sensors {
        None => {
            let mut c = controller.evaluate(model, t, s);
            hook(t, model, s, &mut c);
            c
        }
        Some(sr) if sr.sensors.discrete() => {
            let mut c = sr.held.unwrap_or_else(ControlOutput::zero);
            if controller.config().model == ModelKind::Full {
                c.u = -(s.r * E3) * c.f;
            }
            c
        }
        Some(sr) => {
            sr.sensors.measure(t, s, &mut sr.measured);
            let mut c = controller.evaluate(model, t, &sr.measured);
            hook(t, model, &sr.measured, &mut c);
            c
        }
    }
}

/// A standard normal sample that is a function of `(seed, channel, t)`
/// alone (t rounded to whole nanoseconds): SplitMix64 of the three,
/// Box–Muller on two of its uniforms.
pub fn gaussian(seed: u64, channel: u64, t: f64) -> f64 {
    let ns = (t * 1e9).round() as i64 as u64;
    let mut rng = SplitMix64(
        seed ^ channel.wrapping_mul(0xd6e8_feb8_6659_fd93) ^ ns.wrapping_mul(0x9e37_79b9_7f4a_7c15),
    );
    // Two rounds first, so that neighbouring keys decorrelate fully.
    rng.next_u64();
    let u1 = 1.0 - rng.next_f64(); // (0, 1]
    let u2 = rng.next_f64();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// `‖x_meas − x‖` and the angle between `R_meas` and `R`, rad: SPEC §9's
/// `meas_err_x` and `meas_err_R`.
pub fn measurement_error(measured: &State, truth: &State, link_len: &[f64]) -> [f64; 2] {
    let dx = (measured.position(link_len) - truth.position(link_len)).norm();
    // atan2(sin θ, cos θ): exact at 0, where acos of the trace would give
    // 2e-8 for a rotation equal to the last bit.
    let e = measured.r.transpose() * truth.r;
    let (sin, cos) = (crate::physics::so3::vee(&e).norm(), (e.trace() - 1.0) / 2.0);
    [dx, sin.atan2(cos)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_is_standard_normal_per_channel() {
        // 10⁵ samples at 1 ms: mean within 4σ/√N, variance within 2 % of 1
        // (its own σ over 10⁵ samples is 0.45 %), and no correlation
        // between neighbouring channels or instants.
        let n = 100_000;
        for channel in [0u64, 4, 17] {
            let xs: Vec<f64> = (0..n)
                .map(|k| gaussian(7, channel, k as f64 * 1e-3))
                .collect();
            let mean = xs.iter().sum::<f64>() / n as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
            assert!(
                mean.abs() < 4.0 / (n as f64).sqrt(),
                "{channel}: mean {mean}"
            );
            assert!((var - 1.0).abs() < 0.02, "{channel}: variance {var}");
            let lag: f64 = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / n as f64;
            assert!(lag.abs() < 0.02, "{channel}: lag-1 correlation {lag}");
            let other: f64 = (0..n)
                .map(|k| xs[k] * gaussian(7, channel + 1, k as f64 * 1e-3))
                .sum::<f64>()
                / n as f64;
            assert!(other.abs() < 0.02, "{channel}: cross-channel {other}");
            // The fourth moment of a normal is 3 (a uniform's would be 1.8).
            let kurt = xs.iter().map(|x| x.powi(4)).sum::<f64>() / n as f64;
            assert!((kurt - 3.0).abs() < 0.1, "{channel}: kurtosis {kurt}");
        }
    }

    #[test]
    fn the_noise_depends_on_the_instant_not_on_the_step() {
        // t = k · 1e-3 and t = 2k · 5e-4 are the same instants.
        for k in [1u64, 37, 999, 12_345] {
            let a = gaussian(3, 5, k as f64 * 1e-3);
            let b = gaussian(3, 5, (2 * k) as f64 * 5e-4);
            assert_eq!(a, b);
        }
        assert_ne!(gaussian(3, 5, 0.001), gaussian(4, 5, 0.001));
        assert_ne!(gaussian(3, 5, 0.001), gaussian(3, 6, 0.001));
    }

    #[test]
    fn the_measured_state_stays_on_the_manifold_with_the_noise_asked_for() {
        let mut truth = State::upright(3);
        truth.omega[1] = V3::new(0.3, -0.2, 0.0);
        truth.big_omega = V3::new(0.1, 0.2, 0.3);
        let s = Sensors {
            seed: 1,
            attitude_noise: 0.01,
            gyro_noise: 0.02,
            link_noise: 0.005,
            link_rate_noise: 0.01,
            delay: 0.0,
            rate: None,
        };
        let mut m = State::upright(3);
        let (mut angle2, mut gyro2, mut count) = (0.0, 0.0, 0.0);
        for k in 0..20_000 {
            s.measure(k as f64 * 1e-3, &truth, &mut m);
            for i in 0..3 {
                assert!((m.q[i].norm() - 1.0).abs() < 1e-12);
                assert!(m.omega[i].dot(&m.q[i]).abs() < 1e-12);
            }
            assert!(crate::physics::so3::orthogonality_error(&m.r) < 1e-12);
            // The link's tilt: a rotation error of σ per axis tilts q by
            // σ per axis normal to it: E[θ²] = 2σ².
            angle2 += m.q[0].cross(&truth.q[0]).norm().asin().powi(2);
            gyro2 += (m.big_omega - truth.big_omega).norm_squared();
            count += 1.0;
        }
        let tilt = angle2 / count / (2.0 * 0.005f64.powi(2));
        let gyro = gyro2 / count / (3.0 * 0.02f64.powi(2));
        assert!((tilt - 1.0).abs() < 0.05, "{tilt}");
        assert!((gyro - 1.0).abs() < 0.05, "{gyro}");
        // All noise 0: the state itself, bit for bit.
        let quiet = Sensors {
            attitude_noise: 0.0,
            gyro_noise: 0.0,
            link_noise: 0.0,
            link_rate_noise: 0.0,
            ..s
        };
        quiet.measure(0.5, &truth, &mut m);
        assert_eq!(m, truth);
    }
}
