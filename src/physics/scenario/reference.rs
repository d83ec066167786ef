//! SPEC §9's `[reference]`: waypoints or a CSV trajectory and a `T_d`
//! schedule, validated into a [`Reference`].

use super::{ScenarioError, ScenarioFile, err};
use crate::physics::controller::Mode;
use crate::physics::reference::{Ends, Interpolation, Points, Reference, Spline};
use crate::physics::so3::V3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[reference]`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 4]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tension: Option<Vec<[f64; 2]>>,
}

const T: &str = "[reference]";

/// The reference a scenario's controller follows instead of its mode's own
/// (`None`: no `[reference]`). A relative `file` is read from `base`.
pub fn reference(
    file: &ScenarioFile,
    mode: &Mode,
    base: Option<&Path>,
) -> Result<Option<Reference>, ScenarioError> {
    let Some(r) = &file.reference else {
        return Ok(None);
    };
    let key = |k: &str| format!("{T} {k}");
    let interpolation = match r.interpolation.as_deref() {
        None | Some("cubic") => Interpolation::Cubic,
        Some("linear") => Interpolation::Linear,
        Some(other) => {
            return err(
                &key("interpolation"),
                format!("must be \"linear\" or \"cubic\", got \"{other}\""),
            );
        }
    };
    let (samples, points, ends) = match r.kind.as_deref() {
        None if r.points.is_none() && r.file.is_none() => (None, Points::Either, Ends::AtRest),
        None | Some("waypoints") => {
            if r.file.is_some() {
                return err(&key("file"), "belongs to kind = \"csv\"");
            }
            let Some(p) = &r.points else {
                return err(
                    &key("points"),
                    "is missing (kind = \"waypoints\": [[t, x, y, z], …])",
                );
            };
            let samples = p
                .iter()
                .map(|[t, x, y, z]| (*t, V3::new(*x, *y, *z)))
                .collect();
            (Some(samples), Points::Either, Ends::AtRest)
        }
        Some("csv") => {
            if r.points.is_some() {
                return err(&key("points"), "belongs to kind = \"waypoints\"");
            }
            let Some(f) = &r.file else {
                return err(&key("file"), "is missing (kind = \"csv\")");
            };
            let path = match base {
                Some(b) if Path::new(f).is_relative() => b.join(f),
                _ => Path::new(f).to_path_buf(),
            };
            let text = std::fs::read_to_string(&path).map_err(|e| ScenarioError {
                key: key("file"),
                reason: format!("{}: cannot read: {e}", path.display()),
            })?;
            let (samples, points) = read_csv(&text).map_err(|reason| ScenarioError {
                key: key("file"),
                reason: format!("{}: {reason}", path.display()),
            })?;
            (Some(samples), points, Ends::Estimated)
        }
        Some(other) => {
            return err(
                &key("kind"),
                format!("must be \"waypoints\" or \"csv\", got \"{other}\""),
            );
        }
    };
    let path = match samples {
        None => None,
        Some(s) => {
            let spline = Spline::new(&s, interpolation, ends).map_err(|reason| ScenarioError {
                key: key(if r.file.is_some() { "file" } else { "points" }),
                reason,
            })?;
            match (mode, points) {
                (Mode::Taut(_), Points::Positions) => {
                    return err(
                        &key("file"),
                        "gives positions (xd_x, xd_y, xd_z); the taut law follows a direction (qd_x, qd_y, qd_z)",
                    );
                }
                (Mode::Flexible(_), Points::Directions) => {
                    return err(
                        &key("file"),
                        "gives directions (qd_x, qd_y, qd_z); the flexible law tracks a position (xd_x, xd_y, xd_z)",
                    );
                }
                (Mode::Taut(_), _) => {
                    if let Some((t, _)) = s.iter().find(|(_, p)| p.norm() < 1e-9) {
                        return err(
                            &key("points"),
                            format!(
                                "a direction at t = {t} is zero (the taut law's points are directions q_d, normalized)"
                            ),
                        );
                    }
                }
                _ => {}
            }
            Some(spline)
        }
    };
    let mut tension = Vec::new();
    if let Some(schedule) = &r.tension {
        if !matches!(mode, Mode::Taut(_)) {
            return err(
                &key("tension"),
                "is the taut law's T_d(t); this controller has no tension set point",
            );
        }
        for (k, [t, v]) in schedule.iter().enumerate() {
            if !(t.is_finite() && v.is_finite() && *v > 0.0) {
                return err(
                    &key("tension"),
                    format!("point {k} must be finite with T_d > 0, got [{t}, {v}]"),
                );
            }
            if k > 0 && *t <= schedule[k - 1][0] {
                return err(
                    &key("tension"),
                    format!("times must increase: point {k} at t = {t}"),
                );
            }
            tension.push((*t, *v));
        }
        if tension.is_empty() {
            return err(&key("tension"), "is empty");
        }
    }
    if path.is_some() && !matches!(mode, Mode::Taut(_) | Mode::Flexible(_)) {
        return err(
            &key("points"),
            "a reference needs [controller] mode = \"taut\" or \"flexible\"",
        );
    }
    Ok(Some(Reference {
        path,
        points,
        tension,
    }))
}

/// A CSV trajectory: a header with `t` and `xd_x, xd_y, xd_z` or `qd_x,
/// qd_y, qd_z`, then one row of numbers per sample.
fn read_csv(text: &str) -> Result<(Vec<(f64, V3)>, Points), String> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .ok_or("is empty")?
        .split(',')
        .map(str::trim)
        .collect();
    let col = |name: &str| header.iter().position(|c| *c == name);
    let t = col("t").ok_or("has no column t")?;
    let (cols, points) = match (col("xd_x"), col("qd_x")) {
        (Some(_), Some(_)) => return Err("has both xd_* and qd_* columns: give one".into()),
        (Some(_), None) => (["xd_x", "xd_y", "xd_z"], Points::Positions),
        (None, Some(_)) => (["qd_x", "qd_y", "qd_z"], Points::Directions),
        (None, None) => return Err("has neither xd_x, xd_y, xd_z nor qd_x, qd_y, qd_z".into()),
    };
    let idx: Vec<usize> = cols
        .iter()
        .map(|c| col(c).ok_or_else(|| format!("has no column {c}")))
        .collect::<Result<_, _>>()?;
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        let v: Vec<&str> = line.split(',').map(str::trim).collect();
        if v.len() != header.len() {
            return Err(format!(
                "line {}: {} values for {} columns",
                k + 2,
                v.len(),
                header.len()
            ));
        }
        let num = |i: usize| {
            v[i].parse::<f64>()
                .map_err(|_| format!("line {}: {:?} is not a number", k + 2, v[i]))
        };
        out.push((num(t)?, V3::new(num(idx[0])?, num(idx[1])?, num(idx[2])?)));
    }
    Ok((out, points))
}
