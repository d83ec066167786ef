//! The step RK4 runs the rigid chain at stably: the chain's fastest mode
//! and the attitude poles against RK4's stability bound. The window steps
//! at the smaller of this and the scenario's dt; a diverged run says which
//! step would have done.

use super::controller::{ControllerConfig, Mode, ModelKind};
use super::model::Model;

/// RK4's stability bound on `|λ| dt` (SPEC §1; 2.83 on the imaginary axis,
/// 2.78 on the real one).
pub const RK4_BOUND: f64 = 2.78;

/// The most `λ dt` that [`stable_dt`] allows for the chain's fastest mode
/// `λ` as it estimates it: a tenth of [`RK4_BOUND`], measured, not derived.
/// The linear estimate is not the whole story: the tension swings past it
/// (to 44 N in Fig. 2 at n = 100, against 31 N expected) and the taut law's
/// attitude feedforward couples the chain's fast modes into the moment.
/// Fig. 2 at n = 100 diverges at 9.8 s with `λ dt` = 1.4 and runs 20 s at
/// 0.32; at n = 200 it diverges at 0.7 and runs at 0.35.
pub const CHAIN_STEP_FRACTION: f64 = 0.1;

/// The fraction of [`RK4_BOUND`] allowed for the attitude poles (linear, so
/// the bound holds as it is; half of it leaves room for the gains' margin).
pub const ATTITUDE_STEP_FRACTION: f64 = 0.5;

/// The largest tension the chain is expected to see, N: three times the
/// largest of T_d, the whole system's weight, an open-loop thrust and the
/// thrust limit (the tension of Fig. 3 swings to 2.1 T_d).
pub fn expected_max_tension(model: &Model, config: &ControllerConfig) -> f64 {
    let weight = model.total_mass() * model.g;
    let commanded = match config.mode {
        Mode::Taut(g) => g.tension,
        Mode::OpenLoop(o) => o.f.abs().max(o.thrust.norm()),
        Mode::Flexible(_) | Mode::None => 0.0,
    };
    let limit = config.limits.max_thrust.unwrap_or(0.0);
    3.0 * weight.max(commanded).max(limit)
}

/// The fastest mode of the chain, s⁻¹: the zig-zag of a link of mass `m_i`
/// and length `l_i` between its neighbours under tension `T`. The link turns
/// about its middle (kinetic energy `(m_i/3) ẏ²/2` for a joint offset `y`)
/// and the tension pulls it straight (stiffness `4 T/l_i`), so
/// `ω_i = √(12 T/(m_i l_i))`, with `T` from [`expected_max_tension`]. It
/// grows like n: about 3150 s⁻¹ for 200 links of Fig. 3's tether.
pub fn fastest_chain_mode(model: &Model, config: &ControllerConfig) -> f64 {
    let tension = expected_max_tension(model, config);
    model
        .link_mass
        .iter()
        .zip(&model.link_len)
        .map(|(m, l)| (12.0 * tension / (m * l)).sqrt())
        .fold(0.0, f64::max)
}

/// A step at which RK4 runs `model` under `config` stably: the chain's
/// fastest mode ([`fastest_chain_mode`]) times `dt` within
/// [`CHAIN_STEP_FRACTION`] of [`RK4_BOUND`], and the attitude poles (full
/// model with an attitude loop) within [`ATTITUDE_STEP_FRACTION`] of it.
/// The window steps at the smaller of this and the scenario's dt;
/// `simulate` keeps the scenario's dt exactly.
pub fn stable_dt(model: &Model, config: &ControllerConfig) -> f64 {
    let chain = CHAIN_STEP_FRACTION * RK4_BOUND / fastest_chain_mode(model, config).max(1e-12);
    let attitude = if config.model == ModelKind::Full
        && matches!(config.mode, Mode::Taut(_) | Mode::Flexible(_))
    {
        let j = model.j.diagonal().min();
        ATTITUDE_STEP_FRACTION * RK4_BOUND / config.attitude.fastest_pole(j).max(1e-12)
    } else {
        f64::INFINITY
    };
    chain.min(attitude)
}

/// `x` rounded down to one significant digit (a step to suggest).
pub(crate) fn round_down_1(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    (x / p).floor() * p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::controller::{AttitudeGains, TautGains};
    use crate::physics::trajectory::DirectionTrajectory;

    fn taut(tension: f64, attitude: AttitudeGains) -> ControllerConfig {
        let mut c = ControllerConfig::new(
            Mode::Taut(TautGains {
                kq: 4.0,
                kw: 4.0,
                tension,
                trajectory: DirectionTrajectory::FigureEight,
            }),
            ModelKind::Full,
        );
        c.attitude = attitude;
        c
    }

    fn model(n: usize) -> Model {
        Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap()
    }

    #[test]
    fn stable_dt_follows_the_shortest_link_and_the_attitude_poles() {
        let c = taut(10.0, AttitudeGains::default());
        // Fig. 3's tether: T = 3 m_T g = 31.0 N (the weight beats T_d = 10).
        let m5 = model(5);
        let t = expected_max_tension(&m5, &c);
        assert!((t - 3.0 * 1.055 * 9.81).abs() < 1e-12, "{t}");
        // Five links of 0.06 kg, 1 m: ω = √(12 T/(m l)).
        let w = (12.0 * t / 0.06).sqrt();
        assert!((fastest_chain_mode(&m5, &c) - w).abs() < 1e-9 * w);
        // The attitude poles (-25, -114 1/s) allow 0.5 · 2.78/114 = 12 ms;
        // the chain 0.278/78.7 = 3.5 ms: the chain decides.
        let dt5 = stable_dt(&m5, &c);
        assert!((dt5 - 0.278 / w).abs() < 1e-12, "{dt5}");
        assert!(dt5 > 1e-3, "the shipped n = 5 keeps its 1 ms step");
        // Twice the links, half as long and heavy: twice the frequency.
        let r = stable_dt(&model(100), &c) / stable_dt(&model(200), &c);
        assert!((r - 2.0).abs() < 1e-9, "{r}");
        // At n = 200 (Fig. 2 diverges at 1 ms and at 0.22 ms): 88 µs.
        let dt200 = stable_dt(&model(200), &c);
        assert!((8.7e-5..8.9e-5).contains(&dt200), "{dt200}");
        // T_d above the weight raises the tension that counts.
        assert!(stable_dt(&m5, &taut(100.0, AttitudeGains::default())) < dt5 / 2.0);
        // Fast attitude gains decide once their pole is the fastest:
        // kR/ε² = 1e4, kΩ/ε = 20, J = 0.0043: pole at (20 + √228)/0.0086 = 4081 1/s.
        let stiff = AttitudeGains {
            k_r: 1.0,
            k_omega: 0.2,
            eps: 0.01,
            ..AttitudeGains::default()
        };
        let pole = stiff.fastest_pole(0.0043);
        assert!((4080.0..4082.0).contains(&pole), "{pole}");
        let dt = stable_dt(&m5, &taut(10.0, stiff));
        assert!((dt - 0.5 * 2.78 / pole).abs() < 1e-12, "{dt}");
        // No attitude loop (simplified model): the chain alone.
        let mut simple = c;
        simple.model = ModelKind::Simplified;
        assert_eq!(stable_dt(&m5, &simple), dt5);
    }
}
