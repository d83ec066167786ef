//! Sweeps (the grid of `tetherquad sweep --set KEY=V1,V2,…`) and the
//! summary of one run, below every front end: the CLI's `sweep` and
//! `summary`, and the Python package's `tetherquad.sweep` (local or as Ray
//! tasks) all build the same grid, validate it the same way and format the
//! same rows here, so their CSVs are equal byte for byte.
//!
//! KEY is a dotted TOML path into the scenario file, e.g.
//! `controller.taut.tension` or `tether.links`; values are TOML scalars.

use crate::physics::controller::{ControllerError, Mode};
use crate::physics::scenario::{Scenario, ScenarioError, ScenarioFile};
use crate::physics::sim::{Sample, SimError, Simulation};
use crate::physics::so3::{E3, V3};
use std::time::Instant;

/// One `--set` axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub key: String,
    pub values: Vec<toml::Value>,
}

/// Splits `V1,V2,…` at the commas outside brackets, so that a value may be
/// a TOML array: `[0.0, 1.0, 0.0],[1.0, 0.0, 0.0]`.
fn split_values(s: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0i32, 0);
    for (k, ch) in s.char_indices() {
        match ch {
            '[' => depth += 1,
            ']' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&s[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

/// Parses `KEY=V1,V2,…` (values are TOML values: 10, 2.5, "full", [0, 1, 0]).
pub fn parse_axis(s: &str) -> Result<Axis, String> {
    let (key, vals) = s
        .split_once('=')
        .ok_or_else(|| format!("--set needs KEY=V1,V2,…, got {s:?}"))?;
    let key = key.trim();
    check_key(key).map_err(|_| format!("--set: bad key {key:?}"))?;
    let values = split_values(vals)
        .into_iter()
        .map(|v| {
            let v = v.trim();
            toml_value(v).ok_or_else(|| format!("--set {key}: {v:?} is not a TOML value"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if values.is_empty() {
        return Err(format!("--set {key}: no values"));
    }
    Ok(Axis {
        key: key.into(),
        values,
    })
}

/// A dotted key has no empty part (`a..b`, `.a` and `` are refused).
fn check_key(key: &str) -> Result<(), String> {
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(format!("bad key {key:?}"));
    }
    Ok(())
}

/// One TOML value written as text (`10`, `2.5`, `"full"`, `[1.0, 0.0, 0.0]`).
pub fn toml_value(text: &str) -> Option<toml::Value> {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
}

/// Sets the dotted `key` of `root` to `v`, making the tables on the way.
/// The error names the part of the key that is not a table.
pub fn set_value(root: &mut toml::Table, key: &str, v: toml::Value) -> Result<(), String> {
    check_key(key)?;
    let parts: Vec<&str> = key.split('.').collect();
    let mut t = root;
    for p in &parts[..parts.len() - 1] {
        t = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(Default::default()))
            .as_table_mut()
            .ok_or_else(|| format!("{key}: {p} is not a table"))?;
    }
    t.insert(parts[parts.len() - 1].to_string(), v);
    Ok(())
}

/// Changing a scenario's file by dotted keys failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WithValuesError {
    /// A key runs through something that is not a table.
    #[error("{0}")]
    Key(String),
    /// The changed file does not parse (unknown key, wrong type).
    #[error("{0}")]
    Parse(String),
    /// The changed file parses but is not a valid scenario.
    #[error("{0}")]
    Invalid(ScenarioError),
}

/// `file` with each dotted key set to its value, validated: what a sweep
/// runs at one grid point and what Python's `Scenario.with_values` returns.
pub fn with_values(
    file: &ScenarioFile,
    values: &[(&str, toml::Value)],
) -> Result<Scenario, WithValuesError> {
    let mut t = toml::Table::try_from(file).map_err(|e| WithValuesError::Parse(e.to_string()))?;
    for (k, v) in values {
        set_value(&mut t, k, v.clone()).map_err(WithValuesError::Key)?;
    }
    let file: ScenarioFile = toml::Value::Table(t)
        .try_into()
        .map_err(|e: toml::de::Error| WithValuesError::Parse(e.message().trim().to_string()))?;
    Scenario::from_file(file).map_err(WithValuesError::Invalid)
}

/// A value as a sweep row shows it: strings bare, everything else as TOML.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        // An array has commas: quoted, as CSV wants.
        toml::Value::Array(_) => format!("\"{v}\""),
        other => other.to_string(),
    }
}

/// A number as the CSV of `simulate` writes it: Rust's shortest round-trip
/// form, an exponent for very small or large values, `NaN` where none.
pub fn number(v: f64) -> String {
    format!("{v:?}")
}

/// Number of points of the grid (the Cartesian product of the axes).
pub fn grid_len(axes: &[Axis]) -> usize {
    axes.iter().map(|a| a.values.len()).product()
}

/// The value index on each axis of grid point `k`, in the grid's order:
/// the first axis varies slowest, the last fastest.
pub fn grid_point(axes: &[Axis], mut k: usize) -> Vec<usize> {
    let mut idx = vec![0; axes.len()];
    for (i, a) in axes.iter().enumerate().rev() {
        idx[i] = k % a.values.len();
        k /= a.values.len();
    }
    idx
}

/// One grid point: the values as the row shows them, and its scenario.
#[derive(Clone, Debug)]
pub struct Point {
    pub labels: Vec<String>,
    pub scenario: Scenario,
}

/// Grid point `k` of `base` (the file that `shown` names in errors),
/// validated. Errors are the CLI's one-line messages.
pub fn point(base: &ScenarioFile, shown: &str, axes: &[Axis], k: usize) -> Result<Point, String> {
    let g = grid_point(axes, k);
    let values: Vec<(&str, toml::Value)> = axes
        .iter()
        .zip(&g)
        .map(|(a, &i)| (a.key.as_str(), a.values[i].clone()))
        .collect();
    let labels: Vec<String> = values.iter().map(|(_, v)| value_text(v)).collect();
    let scenario = with_values(base, &values).map_err(|e| match e {
        WithValuesError::Key(m) => format!("--set {m}"),
        WithValuesError::Parse(m) => format!("{shown}: {m}"),
        WithValuesError::Invalid(e) => {
            let point: Vec<String> = axes
                .iter()
                .zip(&labels)
                .map(|(a, l)| format!("{}={l}", a.key))
                .collect();
            format!("{shown} with {}: {e}", point.join(", "))
        }
    })?;
    Ok(Point { labels, scenario })
}

/// The metric columns of a sweep row, after the axis values.
pub const METRICS: [&str; 11] = [
    "final_eq",
    "final_eR",
    "final_tension_error",
    "max_tension",
    "rms_lateral_x1",
    "rms_lateral_x3",
    "max_lateral",
    "final_position_error",
    "status",
    "tension_range",
    "max_moment",
];

/// The sweep CSV's header line (without the newline).
pub fn header(axes: &[Axis]) -> String {
    let mut h: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
    h.extend(METRICS);
    h.join(",")
}

/// Runs one grid point: its summary, or why it stopped (diverged, or no
/// controller could be built) as the row's status says it.
pub fn run_point(s: &Scenario) -> Result<Summary, String> {
    run_point_until(s, &|| false)
}

/// [`run_point`] that asks `stop` as [`crate::physics::run::run_until`]
/// does (the summary is then of the run up to there).
pub fn run_point_until(s: &Scenario, stop: &dyn Fn() -> bool) -> Result<Summary, String> {
    point_result(summarize_until(s, stop))
}

/// A summary as a row has it: a diverged run's reason is its status.
fn point_result(r: Result<Summary, ControllerError>) -> Result<Summary, String> {
    match r {
        Ok(s) => match &s.diverged {
            Some(e) => Err(e.to_string()),
            None => Ok(s),
        },
        Err(e) => Err(e.to_string()),
    }
}

/// [`run_point`] of each of `group`, in SIMD lanes where they can go
/// together ([`summarize_group`]).
pub fn run_points(group: &[&Scenario]) -> Vec<Result<Summary, String>> {
    run_points_until(group, &|| false)
}

/// [`run_points`] that asks `stop` as [`crate::physics::run::run_until`] does.
pub fn run_points_until(
    group: &[&Scenario],
    stop: &dyn Fn() -> bool,
) -> Vec<Result<Summary, String>> {
    summarize_group_until(group, stop)
        .into_iter()
        .map(point_result)
        .collect()
}

/// One sweep row (without the newline): the values, the metrics, `ok` or
/// the quoted reason the run stopped (its metrics NaN).
pub fn row(labels: &[String], result: &Result<Summary, String>) -> String {
    let mut row: Vec<String> = labels.to_vec();
    match result {
        Ok(s) => {
            row.extend(
                [
                    s.e_q,
                    s.e_r,
                    s.tension_error,
                    s.max_tension,
                    s.lateral_rms.0,
                    s.lateral_rms.1,
                    s.max_lateral,
                    s.position_error,
                ]
                .map(number),
            );
            row.push("ok".into());
            row.push(number(s.tension_range));
            row.push(number(s.max_moment));
        }
        Err(e) => {
            row.extend(std::iter::repeat_n(number(f64::NAN), 8));
            row.push(format!("\"{}\"", e.replace('"', "'")));
            row.push(number(f64::NAN));
            row.push(number(f64::NAN));
        }
    }
    row.join(",")
}

/// What one run produced.
#[derive(Clone, Debug)]
pub struct Summary {
    pub name: String,
    pub e_q: f64,
    pub e_r: f64,
    /// `|T − T_d|` at the end (taut), else NaN.
    pub tension_error: f64,
    pub max_tension: f64,
    /// RMS lateral deviation of x_1, x_3 from the line pivot → quadrotor
    /// after 5 s: NaN where that point is the vehicle or absent (x_1 needs
    /// n ≥ 2, x_3 n ≥ 4), since the vehicle is on the line by construction.
    pub lateral_rms: (f64, f64),
    /// Last time e_q was above 0.02 (settling time of the tether direction), s.
    pub settling_time: f64,
    /// Largest lateral deviation of any joint after 5 s (m).
    pub max_lateral: f64,
    /// Largest minus smallest tension after 5 s (N; NaN for shorter runs).
    pub tension_range: f64,
    /// Largest `‖M‖` of the body moment over the run (every tenth step), N m.
    pub max_moment: f64,
    /// `‖x − x_d‖` at the end (flexible: `x_d = −L e3`; taut: `L q_d`).
    pub position_error: f64,
    pub wall_seconds: f64,
    pub simulated_seconds: f64,
    /// Why the run stopped before its end, if it diverged: the other
    /// fields then describe the run up to its last good step.
    pub diverged: Option<SimError>,
}

/// Runs `s` to its end (or until it diverges) and summarises it.
pub fn summarize(s: &Scenario) -> Result<Summary, ControllerError> {
    summarize_until(s, &|| false)
}

/// [`summarize`] that asks `stop` as [`crate::physics::run::run_until`] does.
pub fn summarize_until(s: &Scenario, stop: &dyn Fn() -> bool) -> Result<Summary, ControllerError> {
    let mut sim = Simulation::from_scenario(s)?;
    let start = Instant::now();
    let mut gather = Gather::new(s.model.n());
    let mut diverged = None;
    for step in 1..=s.steps() {
        if step % crate::physics::run::STOP_EVERY == 0 && stop() {
            break;
        }
        if let Err(e) = sim.step() {
            diverged = Some(e);
            break;
        }
        if step % GATHER_EVERY == 0 {
            gather.take(&sim.sample());
        }
    }
    let wall = start.elapsed().as_secs_f64();
    Ok(gather.finish(s, &sim.sample(), wall, diverged))
}

/// [`summarize`] of each of `group`: in SIMD lanes
/// ([`crate::physics::run::in_lanes`]) when they can go together, else one
/// by one; the same summaries either way, bit for bit, but for
/// `wall_seconds` (in lanes: each run's share of the group's time).
pub fn summarize_group(group: &[&Scenario]) -> Vec<Result<Summary, ControllerError>> {
    summarize_group_until(group, &|| false)
}

/// [`summarize_group`] that asks `stop` as [`crate::physics::run::run_until`] does.
pub fn summarize_group_until(
    group: &[&Scenario],
    stop: &dyn Fn() -> bool,
) -> Vec<Result<Summary, ControllerError>> {
    let Some((mut sims, mut lanes, steps)) = crate::physics::run::in_lanes(group) else {
        return group.iter().map(|s| summarize_until(s, stop)).collect();
    };
    let start = Instant::now();
    let mut gathers: Vec<Gather> = group.iter().map(|s| Gather::new(s.model.n())).collect();
    let ends = crate::physics::run::drive_lanes(
        &mut sims,
        &mut lanes,
        steps,
        GATHER_EVERY,
        stop,
        |k, sim, step| {
            // The last step, when it is not a tenth, is not gathered.
            if step % GATHER_EVERY == 0 {
                gathers[k].take(&sim.sample());
            }
            true
        },
    );
    let wall = start.elapsed().as_secs_f64() / group.len() as f64;
    group
        .iter()
        .zip(gathers)
        .zip(sims.iter_mut().zip(ends))
        .map(|((s, g), (sim, diverged))| Ok(g.finish(s, &sim.sample(), wall, diverged)))
        .collect()
}

/// A sweep row's statistics are taken every this many steps.
const GATHER_EVERY: u64 = 10;

/// The statistics of a run's samples (every [`GATHER_EVERY`]-th step)
/// that a [`Summary`] reports.
struct Gather {
    n: usize,
    s1: f64,
    s3: f64,
    k: usize,
    max_t: f64,
    max_m: f64,
    max_lat: f64,
    t_lo: f64,
    t_hi: f64,
    settle: f64,
}

impl Gather {
    fn new(n: usize) -> Self {
        Self {
            n,
            s1: 0.0,
            s3: 0.0,
            k: 0,
            max_t: f64::NEG_INFINITY,
            max_m: 0.0,
            max_lat: 0.0,
            t_lo: f64::INFINITY,
            t_hi: f64::NEG_INFINITY,
            settle: 0.0,
        }
    }

    fn take(&mut self, smp: &Sample) {
        let n = self.n;
        self.max_t = self.max_t.max(smp.tension);
        self.max_m = self.max_m.max(smp.control.moment.norm());
        if smp.control.e_q > 0.02 {
            self.settle = smp.t;
        }
        if smp.t >= 5.0 {
            self.t_lo = self.t_lo.min(smp.tension);
            self.t_hi = self.t_hi.max(smp.tension);
        }
        if smp.t >= 5.0 && n >= 2 {
            // Relative to the ground station (SPEC §6: positions are inertial).
            let a = smp.anchor;
            let dir = (smp.x - a).normalize();
            let lat = |p: &V3| {
                let p = p - a;
                (p - dir * p.dot(&dir)).norm()
            };
            self.s1 += lat(&smp.link_ends[0]).powi(2);
            if n >= 4 {
                self.s3 += lat(&smp.link_ends[2]).powi(2);
            }
            self.k += 1;
            // The joints; the vehicle's own end is on the line.
            self.max_lat = smp.link_ends[..n - 1]
                .iter()
                .map(lat)
                .fold(self.max_lat, f64::max);
        }
    }

    /// The summary, from the statistics and the run's `last` sample.
    fn finish(self, s: &Scenario, last: &Sample, wall: f64, diverged: Option<SimError>) -> Summary {
        let (n, k) = (self.n, self.k);
        // x_d of the samples is inertial; the flexible goal is relative.
        let x_d = match s.controller.mode {
            Mode::Flexible(_) => Some(-E3 * s.model.tether_length() + last.anchor),
            _ => last.control.x_d,
        };
        Summary {
            name: s.name.clone(),
            e_q: last.control.e_q,
            e_r: last.control.e_r,
            tension_error: last
                .control
                .tension_d
                .map(|td| (last.tension - td).abs())
                .unwrap_or(f64::NAN),
            max_tension: self.max_t,
            lateral_rms: if k > 0 {
                let x3 = if n >= 4 {
                    (self.s3 / k as f64).sqrt()
                } else {
                    f64::NAN
                };
                ((self.s1 / k as f64).sqrt(), x3)
            } else {
                (f64::NAN, f64::NAN)
            },
            settling_time: self.settle,
            max_lateral: if k > 0 { self.max_lat } else { f64::NAN },
            tension_range: if self.t_hi >= self.t_lo {
                self.t_hi - self.t_lo
            } else {
                f64::NAN
            },
            max_moment: self.max_m,
            position_error: x_d.map(|xd| (last.x - xd).norm()).unwrap_or(f64::NAN),
            wall_seconds: wall,
            simulated_seconds: last.t,
            diverged,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(s: &str) -> Axis {
        parse_axis(s).unwrap()
    }

    #[test]
    fn grid_points_run_the_last_axis_fastest() {
        let axes = [axis("a=1,2"), axis("b=10,20,30")];
        assert_eq!(grid_len(&axes), 6);
        let got: Vec<Vec<usize>> = (0..6).map(|k| grid_point(&axes, k)).collect();
        assert_eq!(
            got,
            [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]].map(|p| p.to_vec())
        );
    }

    #[test]
    fn a_dotted_key_sets_a_nested_value_or_names_what_is_not_a_table() {
        let text = include_str!("../assets/scenarios/fig3-taut-n5-T10.toml");
        let base = Scenario::from_toml(text).unwrap();
        let s = with_values(
            &base.file,
            &[("controller.taut.tension", toml::Value::Float(20.0))],
        )
        .unwrap();
        let Mode::Taut(g) = s.controller.mode else {
            panic!("taut expected")
        };
        assert_eq!(g.tension, 20.0);
        assert!(matches!(
            with_values(&base.file, &[("name.x", toml::Value::Float(1.0))]),
            Err(WithValuesError::Key(m)) if m == "name.x: name is not a table"
        ));
        assert!(matches!(
            with_values(&base.file, &[("tether.colour", toml::Value::Float(1.0))]),
            Err(WithValuesError::Parse(m)) if m.contains("colour")
        ));
        assert!(matches!(
            with_values(&base.file, &[("quadrotor.mass", toml::Value::Float(-1.0))]),
            Err(WithValuesError::Invalid(e)) if e.key == "[quadrotor] mass"
        ));
    }

    #[test]
    fn a_failed_row_keeps_its_values_and_quotes_its_reason() {
        let r = row(&["5".into()], &Err("it \"blew\" up".into()));
        assert_eq!(
            r,
            "5,NaN,NaN,NaN,NaN,NaN,NaN,NaN,NaN,\"it 'blew' up\",NaN,NaN"
        );
        assert_eq!(r.split(',').count(), 1 + METRICS.len());
    }
}
