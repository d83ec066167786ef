//! SPEC §8's tether keys: `[tether] model`, `axial_stiffness`,
//! `axial_damping` and `[winch]`, their defaults and their validation into
//! a [`CableConfig`].

use super::{ScenarioError, ScenarioFile, err, positive};
use crate::physics::elastic::{DEFAULT_ELASTIC, Elastic, MassDistribution};
use crate::physics::model::Model;
use crate::physics::winch::{Winch, WinchMode};
use serde::{Deserialize, Serialize};

/// `[winch] speed`: one number or `(t, m/s)` points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SpeedSchedule {
    Constant(f64),
    Points(Vec<[f64; 2]>),
}

/// `[winch]` (SPEC §8): every key optional but `mode`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WinchSection {
    pub mode: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<SpeedSchedule>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tension: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_acceleration: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_length: Option<f64>,
}

/// SPEC §8's defaults for the winch's limits and the tension loop.
pub const DEFAULT_MAX_SPEED: f64 = 3.0;
pub const DEFAULT_MAX_ACCELERATION: f64 = 5.0;
pub const DEFAULT_MIN_LENGTH: f64 = 0.5;
pub const DEFAULT_MAX_LENGTH: f64 = 100.0;
pub const DEFAULT_WINCH_GAINS: [f64; 2] = [2.0, 0.5];

/// The elastic tether and its winch, as a run builds them.
#[derive(Clone, Debug, PartialEq)]
pub struct CableConfig {
    pub elastic: Elastic,
    pub winch: Option<Winch>,
    /// The shortest rest length of a segment the run can reach, m (the
    /// stable step is checked there).
    pub shortest_segment: f64,
    /// The longest tether the run can pay out, m (what the picture frames).
    pub longest: f64,
}

fn non_negative(key: &str, v: f64) -> Result<f64, ScenarioError> {
    if !v.is_finite() || v < 0.0 {
        return err(key, format!("must be a finite number ≥ 0, got {v}"));
    }
    Ok(v)
}

/// `[winch]` on the paper's rigid chain (SPEC §8, [`crate::physics::reel`]):
/// either mode, in wind, over the ground and on a moving ground station,
/// or `None` without a winch or with the elastic tether.
pub fn reel(file: &ScenarioFile, model: &Model) -> Result<Option<Winch>, ScenarioError> {
    let Some(w) = &file.winch else {
        return Ok(None);
    };
    if file.tether.model.as_deref().unwrap_or("rigid") != "rigid" {
        return Ok(None);
    }
    let uniform = |v: &[f64]| v.iter().all(|x| (x - v[0]).abs() <= 1e-12 * v[0].abs());
    if !uniform(&model.link_len) || !uniform(&model.link_mass) {
        return err(
            "[winch]",
            "takes equal links (give [tether] mass and length, not link_masses or link_lengths)",
        );
    }
    winch(w, model.tether_length()).map(Some)
}

/// `[tether] model` and `[winch]` into the cable, or `None` for the paper's
/// rigid tether of fixed length. Checks `dt` against the elastic tether's
/// stable step at its shortest segment.
pub fn cable(
    file: &ScenarioFile,
    model: &Model,
    dt: f64,
    duration: f64,
) -> Result<Option<CableConfig>, ScenarioError> {
    let t = &file.tether;
    let elastic = match t.model.as_deref().unwrap_or("rigid") {
        "rigid" => {
            for (key, given, why) in [
                (
                    "axial_stiffness",
                    t.axial_stiffness.is_some(),
                    "rigid links do not stretch",
                ),
                (
                    "axial_damping",
                    t.axial_damping.is_some(),
                    "rigid links do not stretch",
                ),
                (
                    "mass_distribution",
                    t.mass_distribution.is_some(),
                    "the rigid links are uniform rods already",
                ),
            ] {
                if given {
                    return err(
                        &format!("[tether] {key}"),
                        format!("applies to model = \"elastic\" only ({why})"),
                    );
                }
            }
            // A winch on the rigid chain: see [`reel`].
            return Ok(None);
        }
        "elastic" => Elastic {
            axial_stiffness: t
                .axial_stiffness
                .map(|v| positive("[tether] axial_stiffness", v))
                .transpose()?
                .unwrap_or(DEFAULT_ELASTIC.axial_stiffness),
            axial_damping: t
                .axial_damping
                .map(|v| non_negative("[tether] axial_damping", v))
                .transpose()?
                .unwrap_or(DEFAULT_ELASTIC.axial_damping),
            mass: mass_distribution(t.mass_distribution.as_deref())?,
        },
        other => {
            return err(
                "[tether] model",
                format!("must be \"rigid\" or \"elastic\", got {other:?}"),
            );
        }
    };
    let n = model.n();
    let length = model.tether_length();
    let uniform = |v: &[f64]| v.iter().all(|x| (x - v[0]).abs() <= 1e-12 * v[0].abs());
    if !uniform(&model.link_len) || !uniform(&model.link_mass) {
        return err(
            "[tether] model",
            "\"elastic\" takes equal segments (give mass and length, not link_masses or link_lengths)",
        );
    }
    let winch = file.winch.as_ref().map(|w| winch(w, length)).transpose()?;
    let (shortest, longest) = match &winch {
        Some(w) => reach(w, length, duration),
        None => (length, length),
    };
    let shortest = shortest / n as f64;
    let mu = model.tether_mass() / length;
    let stable = elastic.stable_dt(shortest, mu);
    if dt > stable {
        return err(
            "[simulation] dt",
            format!(
                "= {dt:e} s is above the largest step RK4 is stable at for the elastic tether's {}{}segments ({shortest:.3} m, EA = {:e} N, c_A = {} N s): {stable:.2e} s",
                if winch.is_some() { "shortest " } else { "" },
                match elastic.mass {
                    MassDistribution::Lumped => "",
                    MassDistribution::Uniform => "uniform ",
                },
                elastic.axial_stiffness,
                elastic.axial_damping
            ),
        );
    }
    Ok(Some(CableConfig {
        elastic,
        winch,
        shortest_segment: shortest,
        longest,
    }))
}

/// `[tether] mass_distribution`: "lumped" (default) or "uniform".
pub fn mass_distribution(key: Option<&str>) -> Result<MassDistribution, ScenarioError> {
    match key.unwrap_or("lumped") {
        "lumped" => Ok(MassDistribution::Lumped),
        "uniform" => Ok(MassDistribution::Uniform),
        other => err(
            "[tether] mass_distribution",
            format!("must be \"lumped\" or \"uniform\", got {other:?}"),
        ),
    }
}

/// The shortest and the longest length the winch reaches over
/// `duration`: the speed schedule's integral (piecewise quadratic: its
/// extremes are at a point of the schedule or where the speed crosses 0),
/// within the length limits; `min_length` and `max_length` for the
/// tension loop.
fn reach(w: &Winch, length: f64, duration: f64) -> (f64, f64) {
    let WinchMode::Speed(points) = &w.mode else {
        return (length.min(w.min_length), length.max(w.max_length));
    };
    let mut times: Vec<f64> = points.iter().map(|p| p.0).collect();
    for p in points.windows(2) {
        let ((t0, s0), (t1, s1)) = (p[0], p[1]);
        if s0 * s1 < 0.0 {
            times.push(t0 + (t1 - t0) * s0 / (s0 - s1));
        }
    }
    times.push(0.0);
    times.push(duration);
    times.retain(|t| (0.0..=duration).contains(t));
    times.sort_by(f64::total_cmp);
    // The schedule's integral from 0 (trapezoids between its kinks are
    // exact for a piecewise-linear speed).
    let mut l = length;
    let (mut shortest, mut longest) = (length, length);
    let mut prev = 0.0;
    for &t in &times {
        let (a, _) = Winch::schedule_at(points, prev);
        let (b, _) = Winch::schedule_at(points, t - 1e-12 * (1.0 + t.abs()));
        l += 0.5 * (a + b) * (t - prev);
        shortest = shortest.min(l);
        longest = longest.max(l);
        prev = t;
    }
    (
        shortest.max(w.min_length.min(length)),
        longest.min(w.max_length.max(length)),
    )
}

/// `[winch]` into a [`Winch`] for a tether of `length` at t = 0.
fn winch(w: &WinchSection, length: f64) -> Result<Winch, ScenarioError> {
    let max_speed = w
        .max_speed
        .map(|v| positive("[winch] max_speed", v))
        .transpose()?
        .unwrap_or(DEFAULT_MAX_SPEED);
    let max_acceleration = w
        .max_acceleration
        .map(|v| positive("[winch] max_acceleration", v))
        .transpose()?
        .unwrap_or(DEFAULT_MAX_ACCELERATION);
    let min_length = w
        .min_length
        .map(|v| positive("[winch] min_length", v))
        .transpose()?
        .unwrap_or(DEFAULT_MIN_LENGTH.min(length));
    let max_length = w
        .max_length
        .map(|v| positive("[winch] max_length", v))
        .transpose()?
        .unwrap_or(DEFAULT_MAX_LENGTH.max(length));
    if min_length >= max_length {
        return err(
            "[winch] min_length",
            format!("= {min_length} m must be below max_length = {max_length} m"),
        );
    }
    if !(min_length..=max_length).contains(&length) {
        return err(
            "[tether] length",
            format!(
                "= {length} m is outside the winch's [min_length, max_length] = [{min_length}, {max_length}] m"
            ),
        );
    }
    let only = |key: &str, given: bool, mode: &str| {
        if given {
            err(
                &format!("[winch] {key}"),
                format!("applies to mode = \"{mode}\" only"),
            )
        } else {
            Ok(())
        }
    };
    let mode = match w.mode.as_str() {
        "speed" => {
            only("tension", w.tension.is_some(), "tension")?;
            only("gains", w.gains.is_some(), "tension")?;
            let points = match &w.speed {
                None => return err("[winch] speed", "is missing (mode = \"speed\")"),
                Some(SpeedSchedule::Constant(s)) => vec![(0.0, *s)],
                Some(SpeedSchedule::Points(p)) => p.iter().map(|p| (p[0], p[1])).collect(),
            };
            schedule(&points, max_speed, max_acceleration)?;
            WinchMode::Speed(points)
        }
        "tension" => {
            only("speed", w.speed.is_some(), "speed")?;
            let tension = positive(
                "[winch] tension",
                w.tension.ok_or_else(|| ScenarioError {
                    key: "[winch] tension".into(),
                    reason: "is missing (mode = \"tension\")".into(),
                })?,
            )?;
            let [kp, ki] = w.gains.unwrap_or(DEFAULT_WINCH_GAINS);
            non_negative("[winch] gains[0]", kp)?;
            non_negative("[winch] gains[1]", ki)?;
            if kp == 0.0 && ki == 0.0 {
                return err("[winch] gains", "are both 0: the winch would never move");
            }
            WinchMode::Tension { tension, kp, ki }
        }
        "none" => {
            return err(
                "[winch] mode",
                "= \"none\": leave [winch] out for a tether of fixed length",
            );
        }
        other => {
            return err(
                "[winch] mode",
                format!("must be \"speed\" or \"tension\", got {other:?}"),
            );
        }
    };
    Ok(Winch {
        mode,
        max_speed,
        max_acceleration,
        min_length,
        max_length,
    })
}

/// A speed schedule: finite, times increasing, within `max_speed`, its
/// slopes within `max_acceleration` (so that the drum follows it exactly).
fn schedule(points: &[(f64, f64)], max_speed: f64, max_acc: f64) -> Result<(), ScenarioError> {
    if points.is_empty() {
        return err("[winch] speed", "needs at least one (t, speed) point");
    }
    for (i, (t, s)) in points.iter().enumerate() {
        if !t.is_finite() || !s.is_finite() {
            return err(
                &format!("[winch] speed[{i}]"),
                format!("must be finite, got [{t}, {s}]"),
            );
        }
        if s.abs() > max_speed {
            return err(
                &format!("[winch] speed[{i}]"),
                format!("= {s} m/s is beyond max_speed = {max_speed} m/s"),
            );
        }
    }
    for (i, p) in points.windows(2).enumerate() {
        let ((t0, s0), (t1, s1)) = (p[0], p[1]);
        if t1 <= t0 {
            return err(
                &format!("[winch] speed[{}]", i + 1),
                format!("times must increase, got {t1} after {t0}"),
            );
        }
        let slope = (s1 - s0) / (t1 - t0);
        if slope.abs() > max_acc * (1.0 + 1e-12) {
            return err(
                &format!("[winch] speed[{}]", i + 1),
                format!(
                    "from t = {t0} to {t1} s the speed changes at {:.3} m/s², beyond max_acceleration = {max_acc} m/s²",
                    slope.abs()
                ),
            );
        }
    }
    Ok(())
}
