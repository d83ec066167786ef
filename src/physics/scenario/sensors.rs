//! SPEC §9's `[sensors]`: its keys and their validation into [`Sensors`].

use super::{ScenarioError, ScenarioFile, err};
use crate::physics::sensors::Sensors;
use serde::{Deserialize, Serialize};

/// `[sensors]`: every key optional (0, none).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorsSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_noise: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_noise: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude_noise: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro_noise: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_noise: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_rate_noise: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tension_noise: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate: Option<f64>,
}

/// Whether `x` is a whole number of `dt` (to 1e-9 of a step).
fn whole_steps(x: f64, dt: f64) -> bool {
    let k = x / dt;
    (k - k.round()).abs() < 1e-9 * k.max(1.0)
}

/// The sensors a scenario puts between its state and its controller.
pub fn sensors(file: &ScenarioFile, dt: f64) -> Result<Option<Sensors>, ScenarioError> {
    let Some(s) = &file.sensors else {
        return Ok(None);
    };
    const T: &str = "[sensors]";
    let sigma = |key: &str, v: Option<f64>| -> Result<f64, ScenarioError> {
        match v {
            None => Ok(0.0),
            Some(v) if v.is_finite() && v >= 0.0 => Ok(v),
            Some(v) => err(&format!("{T} {key}"), format!("must be ≥ 0, got {v}")),
        }
    };
    // The paper's laws read the links and the attitude; the vehicle's
    // position and velocity follow from the links (x = Σ l_i q_i), and no
    // law reads a tension: noise on those would have nothing to act on.
    for (key, v) in [
        ("position_noise", s.position_noise),
        ("velocity_noise", s.velocity_noise),
        ("tension_noise", s.tension_noise),
    ] {
        if sigma(key, v)? > 0.0 {
            return err(
                &format!("{T} {key}"),
                "is not built yet: the paper's laws read the links (q_i, ω_i), from which x and v follow, and no tension; use link_noise and link_rate_noise",
            );
        }
    }
    let delay = sigma("delay", s.delay)?;
    if !whole_steps(delay, dt) {
        return err(
            &format!("{T} delay"),
            format!(
                "= {delay} s must be a whole number of steps of dt = {dt} s (the delayed state is a past step's, not an interpolation)"
            ),
        );
    }
    let rate = match s.rate {
        None => None,
        Some(r) if r.is_finite() && r > 0.0 => {
            if r * dt > 1.0 + 1e-12 || !whole_steps(1.0 / r, dt) {
                return err(
                    &format!("{T} rate"),
                    format!(
                        "= {r} Hz: its period 1/rate must be a whole number of steps of dt = {dt} s"
                    ),
                );
            }
            Some(r)
        }
        Some(r) => return err(&format!("{T} rate"), format!("must be > 0, got {r}")),
    };
    Ok(Some(Sensors {
        seed: s.seed.unwrap_or(0),
        attitude_noise: sigma("attitude_noise", s.attitude_noise)?,
        gyro_noise: sigma("gyro_noise", s.gyro_noise)?,
        link_noise: sigma("link_noise", s.link_noise)?,
        link_rate_noise: sigma("link_rate_noise", s.link_rate_noise)?,
        delay,
        rate,
    }))
}
