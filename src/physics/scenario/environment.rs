//! The environment's keys (SPEC §6): `[environment]`, `[environment.wind]`,
//! the drag keys of `[tether]` and `[quadrotor]`, and `[anchor]`, their
//! defaults and their validation into an [`Environment`].

use super::{ScenarioError, ScenarioFile, err, finite3, positive, unit3};
use crate::physics::environment::{Anchor, AnchorHarmonic, Environment, Ground, Gusts, Wind};
use crate::physics::so3::V3;
use serde::{Deserialize, Serialize};

/// `[environment]` (SPEC §6).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub air_density: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindSection>,
}

/// `[environment.wind]` (SPEC §6).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<[f64; 3]>,
    /// An extension of SPEC §6, so that `sweep` can vary one number: the
    /// mean wind as `speed · direction/‖direction‖` (instead of `mean`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_height: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_exponent: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turbulence: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intensity: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_scale: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<i64>,
}

/// `[ground]` (SPEC §8): every key optional.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
}

/// SPEC §8's defaults: a ground 2e3 N/m per metre of tether, 20 N s/m,
/// μ = 0.5, through the anchor's mean position.
pub const DEFAULT_GROUND: Ground = Ground {
    height: 0.0,
    stiffness: 2.0e3,
    damping: 20.0,
    friction: 0.5,
};

/// `[anchor]` (SPEC §6; `acceleration` is an extension).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnchorSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub harmonic: Vec<HarmonicSection>,
}

/// `[[anchor.harmonic]]`: `p0 += amplitude·sin(2πt/period + phase)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmonicSection {
    pub amplitude: [f64; 3],
    pub period: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<f64>,
}

/// Defaults of SPEC §6 for omitted keys.
pub const DEFAULT_AIR_DENSITY: f64 = 1.225;
pub const DEFAULT_REFERENCE_HEIGHT: f64 = 10.0;
pub const DEFAULT_GUST_INTENSITY: f64 = 1.0;
pub const DEFAULT_GUST_LENGTH: f64 = 50.0;
pub const DEFAULT_TETHER_CD: f64 = 1.2;

/// A number ≥ 0 (a density, a diameter, an intensity).
fn non_negative(key: &str, v: f64) -> Result<f64, ScenarioError> {
    if !v.is_finite() {
        return err(key, format!("must be a finite number, got {v}"));
    }
    if v < 0.0 {
        return err(key, format!("must be ≥ 0, got {v}"));
    }
    Ok(v)
}

/// `[environment]`, `[environment.wind]`, the drag keys of `[tether]` and
/// `[quadrotor]`, and `[anchor]` (SPEC §6), in the order of the file.
/// `height`: where the gusts' corner takes the local mean speed (the
/// tether's length: see [`Gusts`]).
pub(super) fn environment(file: &ScenarioFile, height: f64) -> Result<Environment, ScenarioError> {
    let drag_area = file
        .quadrotor
        .drag_area
        .map(|v| non_negative("[quadrotor] drag_area", v))
        .transpose()?
        .unwrap_or(0.0);
    let diameter = file
        .tether
        .diameter
        .map(|v| non_negative("[tether] diameter", v))
        .transpose()?
        .unwrap_or(0.0);
    let cd = file
        .tether
        .drag_coefficient
        .map(|v| non_negative("[tether] drag_coefficient", v))
        .transpose()?
        .unwrap_or(DEFAULT_TETHER_CD);
    let section = file.environment.clone().unwrap_or_default();
    let air_density = section
        .air_density
        .map(|v| non_negative("[environment] air_density", v))
        .transpose()?
        .unwrap_or(DEFAULT_AIR_DENSITY);
    let wind = wind(&section.wind.unwrap_or_default(), height)?;
    let anchor = anchor(&file.anchor.clone().unwrap_or_default())?;
    let ground = file.ground.as_ref().map(ground).transpose()?;
    Ok(Environment {
        air_density,
        wind,
        tether_diameter: diameter,
        tether_cd: cd,
        vehicle_drag_area: drag_area,
        anchor,
        ground,
    })
}

/// `[ground]`: a finite height, a positive stiffness, damping and friction
/// ≥ 0.
fn ground(g: &GroundSection) -> Result<Ground, ScenarioError> {
    let d = DEFAULT_GROUND;
    let height = match g.height {
        Some(h) if !h.is_finite() => {
            return err("[ground] height", format!("must be finite, got {h}"));
        }
        Some(h) => h,
        None => d.height,
    };
    Ok(Ground {
        height,
        stiffness: g
            .stiffness
            .map(|v| positive("[ground] stiffness", v))
            .transpose()?
            .unwrap_or(d.stiffness),
        damping: g
            .damping
            .map(|v| non_negative("[ground] damping", v))
            .transpose()?
            .unwrap_or(d.damping),
        friction: g
            .friction
            .map(|v| non_negative("[ground] friction", v))
            .transpose()?
            .unwrap_or(d.friction),
    })
}

/// `height`: where the gusts take the local mean speed (see [`Gusts`]).
fn wind(w: &WindSection, height: f64) -> Result<Wind, ScenarioError> {
    const T: &str = "[environment.wind]";
    let mean = match (w.mean, w.speed, w.direction) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return err(
                &format!("{T} mean"),
                "give either mean or speed (with direction), not both",
            );
        }
        (Some(v), None, None) => finite3(&format!("{T} mean"), &v)?,
        (None, speed, direction) => {
            let speed = speed
                .map(|v| non_negative(&format!("{T} speed"), v))
                .transpose()?
                .unwrap_or(0.0);
            let dir = direction
                .map(|d| unit3(&format!("{T} direction"), &d))
                .transpose()?
                .unwrap_or_else(V3::x);
            dir * speed
        }
    };
    if !mean.norm().is_finite() {
        let key = if w.mean.is_some() { "mean" } else { "speed" };
        return err(
            &format!("{T} {key}"),
            format!("must give a finite wind speed, got {}", mean.norm()),
        );
    }
    let reference_height = w
        .reference_height
        .map(|v| positive(&format!("{T} reference_height"), v))
        .transpose()?
        .unwrap_or(DEFAULT_REFERENCE_HEIGHT);
    let shear_exponent = w
        .shear_exponent
        .map(|v| non_negative(&format!("{T} shear_exponent"), v))
        .transpose()?
        .unwrap_or(0.0);
    let intensity = w
        .intensity
        .map(|v| non_negative(&format!("{T} intensity"), v))
        .transpose()?
        .unwrap_or(DEFAULT_GUST_INTENSITY);
    let length_scale = w
        .length_scale
        .map(|v| positive(&format!("{T} length_scale"), v))
        .transpose()?
        .unwrap_or(DEFAULT_GUST_LENGTH);
    let seed = match w.seed {
        Some(s) if s < 0 => return err(&format!("{T} seed"), format!("must be ≥ 0, got {s}")),
        Some(s) => s as u64,
        None => 0,
    };
    let mut wind = Wind {
        mean,
        reference_height,
        shear_exponent,
        gusts: None,
    };
    wind.gusts = match w.turbulence.as_deref() {
        None | Some("none") => None,
        Some("dryden") if intensity == 0.0 => None,
        // SPEC §6: the spectrum at the local mean speed at the vehicle.
        Some("dryden") => {
            let local = wind.mean_at(height).norm();
            let g = Gusts::dryden(intensity, length_scale, &mean, local, seed);
            // The band's frequencies scale with V/L and its amplitudes with
            // σ√(L/V): extreme values overflow f64 (a length scale of 1e-308
            // m gave infinite frequencies and a NaN state at the first step).
            let finite = g
                .components
                .iter()
                .flatten()
                .all(|h| h.amplitude.is_finite() && h.omega.is_finite() && h.phase.is_finite());
            if !finite {
                return err(
                    &format!("{T} length_scale"),
                    format!(
                        "= {length_scale:e} m with intensity {intensity} m/s gives gust frequencies or amplitudes beyond f64: use a physical scale (tens to hundreds of metres)"
                    ),
                );
            }
            Some(g)
        }
        Some(other) => {
            return err(
                &format!("{T} turbulence"),
                format!("must be \"none\" or \"dryden\", got \"{other}\""),
            );
        }
    };
    Ok(wind)
}

fn anchor(a: &AnchorSection) -> Result<Anchor, ScenarioError> {
    let velocity = a
        .velocity
        .map(|v| finite3("[anchor] velocity", &v))
        .transpose()?
        .unwrap_or_else(V3::zeros);
    let acceleration = a
        .acceleration
        .map(|v| finite3("[anchor] acceleration", &v))
        .transpose()?
        .unwrap_or_else(V3::zeros);
    let harmonics = a
        .harmonic
        .iter()
        .enumerate()
        .map(|(k, h)| {
            let key = |name: &str| format!("[[anchor.harmonic]] #{} {name}", k + 1);
            let phase = h.phase.unwrap_or(0.0);
            if !phase.is_finite() {
                return err(&key("phase"), format!("must be finite, got {phase}"));
            }
            Ok(AnchorHarmonic {
                amplitude: finite3(&key("amplitude"), &h.amplitude)?,
                period: positive(&key("period"), h.period)?,
                phase,
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(Anchor {
        velocity,
        acceleration,
        harmonics,
    })
}
