//! SPEC §9's `[quadrotor.rotors]`: its keys, defaults and validation into a
//! [`Rotors`] model.

use super::{ScenarioError, ScenarioFile, err, positive};
use crate::physics::controller::ModelKind;
use crate::physics::rotors::{COUNT, Rotors};
use serde::{Deserialize, Serialize};

/// `[quadrotor.rotors]`: the plus configuration's geometry and motors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorsSection {
    pub arm: f64,
    pub thrust_coefficient: f64,
    pub torque_coefficient: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_constant: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
}

/// RK4 on `ω̇ = −ω/τ` is stable for `dt/τ` up to 2.785; this keeps a
/// margin (the step's own error is then a few per cent of the lag).
pub const MAX_DT_OVER_TAU: f64 = 2.0;

/// The rotors a scenario puts between its controller and the vehicle, or
/// `None` (the paper's `f` and `M`, applied directly).
pub fn rotors(
    file: &ScenarioFile,
    model: ModelKind,
    dt: f64,
    weight: f64,
    warnings: &mut Vec<String>,
) -> Result<Option<Rotors>, ScenarioError> {
    let Some(r) = &file.quadrotor.rotors else {
        return Ok(None);
    };
    const T: &str = "[quadrotor.rotors]";
    if model != ModelKind::Full {
        return err(
            &format!("{T} arm"),
            "rotors need [controller] model = \"full\" (the simplified model has no attitude for them to turn)",
        );
    }
    let time_constant = match r.time_constant {
        None => 0.0,
        Some(v) if v.is_finite() && v >= 0.0 => v,
        Some(v) => {
            return err(
                &format!("{T} time_constant"),
                format!("must be ≥ 0, got {v}"),
            );
        }
    };
    if time_constant > 0.0 && dt > MAX_DT_OVER_TAU * time_constant {
        return err(
            "[simulation] dt",
            format!(
                "= {dt} s is too large for rotors that lag by time_constant = {time_constant} s: RK4 needs dt ≤ {MAX_DT_OVER_TAU} τ = {} s",
                MAX_DT_OVER_TAU * time_constant
            ),
        );
    }
    let rotors = Rotors {
        arm: positive(&format!("{T} arm"), r.arm)?,
        thrust_coefficient: positive(&format!("{T} thrust_coefficient"), r.thrust_coefficient)?,
        torque_coefficient: positive(&format!("{T} torque_coefficient"), r.torque_coefficient)?,
        time_constant,
        max_speed: match r.max_speed {
            None => f64::INFINITY,
            Some(v) => positive(&format!("{T} max_speed"), v)?,
        },
    };
    let most = COUNT as f64 * rotors.max_thrust();
    if most < weight {
        warnings.push(format!(
            "{T}: four rotors at max_speed make {most:.3} N, less than the weight they carry ({weight:.3} N): the vehicle cannot hover"
        ));
    }
    Ok(Some(rotors))
}
