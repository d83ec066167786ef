//! Scenario files (SPEC §3): TOML parsed into a [`ScenarioFile`] (the
//! editable form, written back by "save scenario") and validated into a
//! [`Scenario`]. Parse, don't validate: a `Scenario` that exists is valid.
//!
//! Defaults of the optional keys (also in the README):
//! `name = ""`; `[initial]`: all links straight up (`q_i = −e3`), `ω_i = 0`,
//! identity attitude, `Ω = 0`; `[controller] model = "full"`;
//! `[controller.taut]` `kq = 4, kw = 4, tension = 5, trajectory = "figure-eight"`;
//! `[controller.attitude]` `kR = 0.5, kOmega = 0.12, eps = 0.2, b1d = [0, 1, 0]`;
//! `[controller.flexible]` `kx = 4, kv = 4, delta = 0.01, gamma = 1,
//! switch_time = 3, lqr_q = 1, lqr_r = 1`; `[controller.open_loop]`
//! `thrust = −m_T g e3`, `f = m_T g`, `moment = 0`; `[quadrotor]`
//! `min_thrust = 0` (f ≥ 0), no upper actuator limits.

use super::controller::{
    AttitudeGains, ControllerConfig, FlexibleGains, Limits, Mode, ModelKind, OpenLoop, TautGains,
};
use super::environment::Environment;
use super::hanging::{HangingError, hanging_directions};
use super::model::Model;
use super::so3::{V3, rotation_from_quaternion};
use super::state::State;
use super::trajectory::DirectionTrajectory;
use serde::{Deserialize, Serialize};
use std::path::Path;

mod describe;
mod environment;
use environment::environment;
pub mod cable;
mod controller;
use controller::{attitude_warning, controller};
mod reference;
mod rotors;
mod sensors;
mod view;
pub use cable::{
    CableConfig, DEFAULT_MAX_ACCELERATION, DEFAULT_MAX_LENGTH, DEFAULT_MAX_SPEED,
    DEFAULT_MIN_LENGTH, SpeedSchedule, WinchSection,
};
pub use environment::{
    AnchorSection, DEFAULT_AIR_DENSITY, DEFAULT_GROUND, DEFAULT_GUST_INTENSITY,
    DEFAULT_GUST_LENGTH, DEFAULT_REFERENCE_HEIGHT, DEFAULT_TETHER_CD, EnvironmentSection,
    GroundSection, HarmonicSection, WindSection,
};
pub use reference::ReferenceSection;
pub use rotors::RotorsSection;
pub use sensors::SensorsSection;
pub use view::{ViewConfig, ViewSection};

/// The most links a scenario may ask for.
pub const MAX_LINKS: usize = 100_000;

/// A scenario file as written (SPEC §3). Every table rejects unknown keys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    pub quadrotor: QuadrotorSection,
    pub tether: TetherSection,
    #[serde(default)]
    pub initial: InitialSection,
    pub controller: ControllerSection,
    pub simulation: SimulationSection,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment: Option<EnvironmentSection>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anchor: Option<AnchorSection>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundSection>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub winch: Option<WinchSection>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view: Option<ViewSection>,
    /// SPEC §9's sensors (default: none, the controller reads the state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<sensors::SensorsSection>,
    /// SPEC §9's own reference (default: the mode's built-in one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<reference::ReferenceSection>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadrotorSection {
    pub mass: f64,
    pub inertia: [f64; 3],
    /// Lower bound on f, N (default 0: rotors push, they cannot pull).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_thrust: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_thrust: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_moment: Option<f64>,
    /// `C_d A`, m² (SPEC §6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag_area: Option<f64>,
    /// SPEC §9's rotors (default: none, `f` and `M` applied directly).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotors: Option<rotors::RotorsSection>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TetherSection {
    pub links: i64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_masses: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_lengths: Option<Vec<f64>>,
    /// m (SPEC §6); 0 = no tether drag.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag_coefficient: Option<f64>,
    /// SPEC §8: "rigid" (the paper's links, default) or "elastic".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// EA, N (elastic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axial_stiffness: Option<f64>,
    /// c_A, N s (elastic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axial_damping: Option<f64>,
    /// "lumped" (default) or "uniform" (elastic): where a segment's mass
    /// sits, at its ends or along it as the paper's links.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_distribution: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub directions: Option<Vec<[f64; 3]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocities: Option<Vec<[f64; 3]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hanging: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<[f64; 4]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_rate: Option<[f64; 3]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSection {
    pub mode: String,
    #[serde(default = "default_model")]
    pub model: String,
    // In the shipped files' order (a saved file keeps it): the mode's
    // table, then the attitude's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub taut: Option<TautSection>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flexible: Option<FlexibleSection>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub open_loop: Option<OpenLoopSection>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<AttitudeSection>,
    /// Beyond the paper: the rotors stop at touchdown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub landing: Option<LandingSection>,
}

/// `[controller.landing]` (beyond the paper; [`crate::physics::controller::Landing`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandingSection {
    /// s: from this time on a touchdown stops the rotors.
    pub after: f64,
    /// m above `[ground]`: touchdown (default [`DEFAULT_TOUCHDOWN_HEIGHT`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
}

/// `[controller.landing] height`'s default, m: a few times the static
/// penetration of a vehicle resting on the default ground (0.755 kg on
/// 2e3 N/m: 3.7 mm), so that the last centimetres are a drop with the
/// rotors off, as a real landing's are.
pub const DEFAULT_TOUCHDOWN_HEIGHT: f64 = 0.02;

fn default_model() -> String {
    "full".into()
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TautSection {
    pub kq: f64,
    pub kw: f64,
    pub tension: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AttitudeSection {
    #[serde(rename = "kR")]
    pub k_r: f64,
    #[serde(rename = "kOmega")]
    pub k_omega: f64,
    pub eps: f64,
    pub b1d: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlexibleSection {
    pub kx: f64,
    pub kv: f64,
    pub delta: f64,
    pub gamma: f64,
    pub switch_time: f64,
    pub lqr_q: f64,
    pub lqr_r: f64,
    /// `k_I` (1/s³), beyond the paper: integral action on `e_x` (SPEC §9);
    /// written only when on, so a saved paper scenario stays as it was.
    #[serde(skip_serializing_if = "is_zero")]
    pub integral: f64,
    /// With `integral > 0`, the stabilizer's weight of `∫e_x` (an LQI,
    /// beyond the paper); absent: `lqr_r (k_I m_T)²`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lqr_integral: Option<f64>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenLoopSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment: Option<[f64; 3]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    pub dt: f64,
    pub duration: f64,
}

// The defaults of the gain tables are the controllers' own defaults
// ([`TautGains::default`] and the others): one source for the scenario, the
// bench and the tests. serde fills omitted keys from these impls.
impl Default for TautSection {
    /// The gains' defaults; no trajectory key (the figure-eight is the
    /// default of `[controller.taut]`, not a key written for it).
    fn default() -> Self {
        let mut s = TautSection::from(&TautGains::default());
        s.trajectory = None;
        s
    }
}
impl Default for AttitudeSection {
    fn default() -> Self {
        Self::from(&AttitudeGains::default())
    }
}
impl Default for FlexibleSection {
    fn default() -> Self {
        Self::from(&FlexibleGains::default())
    }
}

/// A bad scenario: which key, and why. Displays as `[table] key: reason`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {reason}")]
pub struct ScenarioError {
    pub key: String,
    pub reason: String,
}

fn err<T>(key: &str, reason: impl Into<String>) -> Result<T, ScenarioError> {
    Err(ScenarioError {
        key: key.into(),
        reason: reason.into(),
    })
}

fn positive(key: &str, v: f64) -> Result<f64, ScenarioError> {
    if !v.is_finite() {
        return err(key, format!("must be a finite number, got {v}"));
    }
    if v <= 0.0 {
        return err(key, format!("must be > 0, got {v}"));
    }
    Ok(v)
}

fn finite3(key: &str, v: &[f64; 3]) -> Result<V3, ScenarioError> {
    if v.iter().any(|x| !x.is_finite()) {
        return err(key, format!("must be finite, got {v:?}"));
    }
    Ok(V3::new(v[0], v[1], v[2]))
}

fn unit3(key: &str, v: &[f64; 3]) -> Result<V3, ScenarioError> {
    let x = finite3(key, v)?;
    let n = x.norm();
    if n < 1e-12 {
        return err(key, "is a zero vector; a direction is needed");
    }
    Ok(x / n)
}

/// A validated scenario, ready to run.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    pub model: Model,
    pub initial: State,
    pub controller: ControllerConfig,
    pub dt: f64,
    pub duration: f64,
    /// The file it came from, for editing and saving.
    pub file: ScenarioFile,
    /// Allowed, but likely to go wrong (e.g. attitude poles past RK4's
    /// stability bound at this dt): printed by every command.
    pub warnings: Vec<String>,
    /// Wind, drag and the ground station (SPEC §6).
    pub environment: Environment,
    /// Facts worth a `--verbose` line, not a warning (the paper's own `J`
    /// violates the rigid-body triangle inequality: accepted, SPEC §1).
    pub notes: Vec<String>,
    /// What the picture shows (SPEC §10).
    pub view: ViewConfig,
    /// SPEC §8's elastic tether and winch (`None`: the paper's rigid links
    /// of fixed length).
    pub cable: Option<CableConfig>,
    /// SPEC §9's rotors (`None`: `f` and `M` act directly).
    pub rotors: Option<crate::physics::rotors::Rotors>,
    /// SPEC §9's sensors (`None`: the controller reads the exact state).
    pub sensors: Option<crate::physics::sensors::Sensors>,
    /// SPEC §9's own reference (`None`: the mode's built-in one).
    pub reference: Option<std::sync::Arc<crate::physics::reference::Reference>>,
    /// SPEC §8's winch on the paper's rigid chain (`None`: fixed length, or
    /// the winch is the elastic tether's, in `cable`).
    pub reel: Option<crate::physics::winch::Winch>,
    /// Beyond the paper: the rotors stop at touchdown (`None`: never).
    pub landing: Option<crate::physics::controller::Landing>,
}

/// Loading a scenario file failed.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: cannot read: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{path}: {cause}")]
    Invalid { path: String, cause: ScenarioError },
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, LoadError> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|cause| LoadError::Io {
            path: shown.clone(),
            cause,
        })?;
        let text = String::from_utf8(bytes).map_err(|_| LoadError::Parse {
            path: shown.clone(),
            message: "is not UTF-8 text".into(),
        })?;
        let base = path.parent();
        let parsed: Result<Self, FromTomlError> = toml::from_str::<ScenarioFile>(&text)
            .map_err(|e| FromTomlError::Parse(one_line_toml_error(&text, &e)))
            .and_then(|file| Self::from_file_in(file, base).map_err(FromTomlError::Invalid));
        parsed.map_err(|e| match e {
            FromTomlError::Parse(message) => LoadError::Parse {
                path: shown,
                message,
            },
            FromTomlError::Invalid(cause) => LoadError::Invalid { path: shown, cause },
        })
    }

    /// Parses and validates TOML text.
    pub fn from_toml(text: &str) -> Result<Self, FromTomlError> {
        let file: ScenarioFile = toml::from_str(text)
            .map_err(|e| FromTomlError::Parse(one_line_toml_error(text, &e)))?;
        Self::from_file(file).map_err(FromTomlError::Invalid)
    }

    /// Validates the parsed form, section by section (in the order of the
    /// file, so the first error reported is the first in the file). A
    /// relative path in it (`[reference] file`) is read from the working
    /// directory.
    pub fn from_file(file: ScenarioFile) -> Result<Self, ScenarioError> {
        Self::from_file_in(file, None)
    }

    /// [`Scenario::from_file`] with relative paths read from `base` (the
    /// folder of the file it came from).
    pub fn from_file_in(file: ScenarioFile, base: Option<&Path>) -> Result<Self, ScenarioError> {
        let mut notes = Vec::new();
        let (m, inertia, limits) = quadrotor(&file.quadrotor, &mut notes)?;
        let model = tether(&file.tether, m, inertia)?;
        let initial = initial_state(&file.initial, &model)?;
        let controller = controller(&file.controller, &model, limits)?;
        let mut warnings: Vec<String> = attitude_warning(&controller, &inertia, file.simulation.dt)
            .into_iter()
            .collect();
        let (dt, duration) = simulation(&file.simulation)?;
        let weight = model.total_mass() * model.g;
        let rotors = rotors::rotors(&file, controller.model, dt, weight, &mut warnings)?;
        let sensors = sensors::sensors(&file, dt)?;
        let reference =
            reference::reference(&file, &controller.mode, base)?.map(std::sync::Arc::new);
        let environment = environment(&file, model.tether_length())?;
        let cable = cable::cable(&file, &model, dt, duration)?;
        let reel = cable::reel(&file, &model)?;
        let landing = landing(&file)?;
        let view = view::view(file.view.as_ref())?;
        Ok(Self {
            name: file.name.clone(),
            model,
            initial,
            controller,
            dt,
            duration,
            environment,
            file,
            warnings,
            notes,
            view,
            cable,
            rotors,
            sensors,
            reference,
            reel,
            landing,
        })
    }

    /// Number of fixed steps to cover the duration.
    pub fn steps(&self) -> u64 {
        (self.duration / self.dt - 1e-9).ceil() as u64
    }

    /// The scenario as TOML text, as `simulate` and `render` accept it.
    pub fn to_toml(file: &ScenarioFile) -> String {
        // Not `to_string_pretty`: it writes every array one element a line,
        // where the shipped files keep `inertia = [0.0043, 0.0043, 0.0103]`.
        toml::to_string(file).unwrap_or_default()
    }
}

/// `[quadrotor]`: mass, inertia (a note where it breaks the triangle
/// inequality) and actuator limits.
fn quadrotor(
    q: &QuadrotorSection,
    notes: &mut Vec<String>,
) -> Result<(f64, [f64; 3], Limits), ScenarioError> {
    let m = positive("[quadrotor] mass", q.mass)?;
    let mut inertia = [0.0; 3];
    for (k, (v, raw)) in inertia.iter_mut().zip(q.inertia).enumerate() {
        *v = positive(&format!("[quadrotor] inertia[{k}]"), raw)?;
    }
    for k in 0..3 {
        let (a, b, c) = (inertia[k], inertia[(k + 1) % 3], inertia[(k + 2) % 3]);
        if a > b + c + 1e-15 {
            notes.push(format!(
                "[quadrotor] inertia: J{0}{0} = {a} > J{1}{1} + J{2}{2} violates the rigid-body triangle inequality (accepted: Euler's equations do not need it)",
                k + 1,
                (k + 1) % 3 + 1,
                (k + 2) % 3 + 1
            ));
        }
    }
    let max_thrust = q
        .max_thrust
        .map(|v| positive("[quadrotor] max_thrust", v))
        .transpose()?;
    let min_thrust = match q.min_thrust {
        None => 0.0,
        Some(v) if !v.is_finite() => {
            return err(
                "[quadrotor] min_thrust",
                format!("must be a finite number, got {v}"),
            );
        }
        Some(v) => match max_thrust {
            Some(max) if v >= max => {
                return err(
                    "[quadrotor] min_thrust",
                    format!("must be < max_thrust = {max}, got {v}"),
                );
            }
            _ => v,
        },
    };
    let limits = Limits {
        min_thrust,
        max_thrust,
        max_moment: q
            .max_moment
            .map(|v| positive("[quadrotor] max_moment", v))
            .transpose()?,
    };
    Ok((m, inertia, limits))
}

/// `[tether]`: n, the link masses and lengths, into the model.
fn tether(t: &TetherSection, m: f64, inertia: [f64; 3]) -> Result<Model, ScenarioError> {
    if t.links < 1 {
        return err("[tether] links", format!("must be ≥ 1, got {}", t.links));
    }
    if t.links as u64 > MAX_LINKS as u64 {
        return err(
            "[tether] links",
            format!("must be ≤ {MAX_LINKS}, got {}", t.links),
        );
    }
    let n = t.links as usize;
    let per_link = |total: Option<f64>,
                    list: &Option<Vec<f64>>,
                    what: &str|
     -> Result<Vec<f64>, ScenarioError> {
        let list_key = format!("[tether] link_{what}s");
        let total_key = format!("[tether] {what}");
        match (total, list) {
            (Some(_), Some(_)) => err(
                &total_key,
                format!("give either {what} or link_{what}s, not both"),
            ),
            (None, None) => err(
                &total_key,
                format!("is missing (give {what} or link_{what}s)"),
            ),
            (Some(v), None) => Ok(vec![positive(&total_key, v)? / n as f64; n]),
            (None, Some(l)) => {
                if l.len() != n {
                    return err(
                        &list_key,
                        format!("needs {n} values (one per link), got {}", l.len()),
                    );
                }
                l.iter()
                    .enumerate()
                    .map(|(i, v)| positive(&format!("{list_key}[{i}]"), *v))
                    .collect()
            }
        }
    };
    let link_mass = per_link(t.mass, &t.link_masses, "mass")?;
    let link_len = per_link(t.length, &t.link_lengths, "length")?;
    Model::new(m, inertia, link_mass, link_len).map_err(|e| ScenarioError {
        key: "[tether]".into(),
        reason: e.to_string(),
    })
}

/// `[initial]`: directions or a hanging point, angular velocities,
/// attitude, body rate.
fn initial_state(init: &InitialSection, model: &Model) -> Result<State, ScenarioError> {
    let n = model.n();
    let mut state = State::upright(n);
    match (&init.directions, &init.hanging) {
        (Some(_), Some(_)) => {
            return err(
                "[initial] hanging",
                "give either directions or hanging, not both",
            );
        }
        (Some(d), None) => {
            if d.len() != n {
                return err(
                    "[initial] directions",
                    format!("needs {n} entries (one per link), got {}", d.len()),
                );
            }
            for (i, v) in d.iter().enumerate() {
                state.q[i] = unit3(&format!("[initial] directions[{i}]"), v)?;
            }
        }
        (None, Some(h)) => {
            let x = finite3("[initial] hanging", h)?;
            state.q = hanging_directions(model, &x).map_err(|e| ScenarioError {
                key: "[initial] hanging".into(),
                reason: match e {
                    HangingError::OutOfReach(..) => format!(
                        "the point {h:?} is outside the tether's reach: |x| = {:.4} m must be < the tether length {:.4} m",
                        x.norm(),
                        model.tether_length()
                    ),
                    other => other.to_string(),
                },
            })?;
        }
        (None, None) => {}
    }
    if let Some(w) = &init.angular_velocities {
        if w.len() != n {
            return err(
                "[initial] angular_velocities",
                format!("needs {n} entries (one per link), got {}", w.len()),
            );
        }
        for (i, v) in w.iter().enumerate() {
            let w = finite3(&format!("[initial] angular_velocities[{i}]"), v)?;
            // ω_i · q_i = 0 by convention: the spin about the link is dropped.
            state.omega[i] = w - state.q[i] * w.dot(&state.q[i]);
        }
    }
    if let Some(a) = init.attitude {
        if a.iter().any(|x| !x.is_finite()) {
            return err("[initial] attitude", format!("must be finite, got {a:?}"));
        }
        let norm = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return err(
                "[initial] attitude",
                format!("must be a unit quaternion [w, x, y, z], its norm is {norm}"),
            );
        }
        state.r = rotation_from_quaternion(a[0] / norm, a[1] / norm, a[2] / norm, a[3] / norm);
    }
    if let Some(b) = init.body_rate {
        state.big_omega = finite3("[initial] body_rate", &b)?;
    }
    state.project();
    Ok(state)
}

/// `[simulation]`: dt and duration.
fn simulation(sim: &SimulationSection) -> Result<(f64, f64), ScenarioError> {
    let dt = positive("[simulation] dt", sim.dt)?;
    let duration = positive("[simulation] duration", sim.duration)?;
    if duration / dt > 1e10 {
        return err(
            "[simulation] duration",
            format!("needs {:.1e} steps of dt = {dt}: too many", duration / dt),
        );
    }
    Ok((dt, duration))
}

/// Parsing TOML text failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FromTomlError {
    #[error("{0}")]
    Parse(String),
    #[error("{0}")]
    Invalid(ScenarioError),
}

/// toml's messages span several lines with a source excerpt; SPEC §4 wants
/// one line naming the key: "line L: [table] key: reason".
fn one_line_toml_error(text: &str, e: &toml::de::Error) -> String {
    let msg = e
        .message()
        .trim()
        .replace('\n', " ")
        .replace("expected f64", "expected a number")
        .replace("expected i64", "expected an integer");
    let Some(span) = e.span() else { return msg };
    let start = span.start.min(text.len());
    let line_no = text[..start].matches('\n').count() + 1;
    let line_start = text[..start].rfind('\n').map(|p| p + 1).unwrap_or(0);
    let line = text[line_start..].lines().next().unwrap_or("").trim();
    let table = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.split('#').next().unwrap_or(l).trim().to_string());
    let key = line
        .split('=')
        .next()
        .map(str::trim)
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    match (table, key, line.contains('=')) {
        (Some(t), Some(k), true) => format!("line {line_no}: {t} {k}: {msg}"),
        (None, Some(k), true) => format!("line {line_no}: {k}: {msg}"),
        (Some(_), _, _) if line.starts_with('[') => format!("line {line_no}: {line}: {msg}"),
        (Some(t), _, _) => format!("line {line_no}: {t}: {msg}"),
        _ => format!("line {line_no}: {msg}"),
    }
}

/// `[controller.landing]`: needs `[ground]` over a fixed ground station.
fn landing(
    file: &ScenarioFile,
) -> Result<Option<crate::physics::controller::Landing>, ScenarioError> {
    let Some(l) = &file.controller.landing else {
        return Ok(None);
    };
    let Some(ground) = &file.ground else {
        return err(
            "[controller.landing]",
            "needs [ground] (a touchdown is on the ground)",
        );
    };
    if file.anchor.is_some() {
        return err(
            "[controller.landing]",
            "with a moving ground station ([anchor]) is not built yet",
        );
    }
    if !l.after.is_finite() || l.after < 0.0 {
        return err(
            "[controller.landing] after",
            format!("must be a time ≥ 0 s, got {}", l.after),
        );
    }
    let height = l.height.unwrap_or(DEFAULT_TOUCHDOWN_HEIGHT);
    if !height.is_finite() || height < 0.0 {
        return err(
            "[controller.landing] height",
            format!("must be a finite height ≥ 0 m, got {height}"),
        );
    }
    Ok(Some(crate::physics::controller::Landing {
        after: l.after,
        height,
        ground_z: -ground.height.unwrap_or(0.0),
    }))
}
