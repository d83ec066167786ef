//! The CSV of `tetherquad simulate` (SPEC §4): the column contract, one row
//! per recorded [`Sample`], numbers in Rust's shortest round-trip form (so
//! equal runs give byte-identical files), and the reader of such files
//! ([`Table`]), built from the same column names.

use crate::physics::sim::Sample;
use std::fmt::Write as _;

/// The fixed leading columns, in order (SPEC §4).
pub const COLUMNS: [&str; 29] = [
    "t", "x", "y", "z", "vx", "vy", "vz", "eq", "ew", "eR", "eW", "tension", "f", "ux", "uy", "uz",
    "m1", "m2", "m3", "energy", "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33",
];

/// Extra columns after the link end points (an extension; nothing renamed):
/// the desired position `x_d` (NaN-free: 0 where the mode has none), the
/// desired tension `T_d` (0 where none) and whether a limit clipped the input;
/// then SPEC §6's ground station `p0`, the wind at the vehicle and the power
/// of all drag forces (0 without an environment); then the power of the
/// thrust and moment and of the ground station, so that
/// `E(t) − E(0) = ∫ (thrust_power + drag_power + anchor_power) dt` closes
/// from the file alone (SPEC §6).
pub const EXTRA_COLUMNS: [&str; 14] = [
    "xd_x",
    "xd_y",
    "xd_z",
    "tension_d",
    "saturated",
    "anchor_x",
    "anchor_y",
    "anchor_z",
    "wind_x",
    "wind_y",
    "wind_z",
    "drag_power",
    "thrust_power",
    "anchor_power",
];

/// SPEC §8's columns, after [`EXTRA_COLUMNS`]: the tether's length and the
/// winch (its reel speed, the tension where the tether leaves it, its
/// power), the powers of the ground contact and of the axial dampers, and
/// the force of the tether on the anchor; then `stretch{i}` per link
/// ([`stretch_column`]). For the paper's rigid tether of fixed length:
/// `length` = L, `reel_speed` = `winch_power` = `damping_power` = 0 and
/// no stretch; for the elastic tether ([`crate::physics::elastic`]) the
/// drum's length and speed, its power (mass flux included), the dampers'
/// power and each segment's stretch. `ground_power` is the `[ground]`'s
/// contact power (0 without one); `winch_tension` (`G_0 · q_1`) and
/// `anchor_force_*` (`G_0`) are the loads a ground station must hold.
pub const TETHER_COLUMNS: [&str; 9] = [
    "length",
    "reel_speed",
    "winch_tension",
    "winch_power",
    "ground_power",
    "damping_power",
    "anchor_force_x",
    "anchor_force_y",
    "anchor_force_z",
];

/// The column of link `i`'s stretch (1-based, m; 0 for a rigid link).
pub fn stretch_column(i: usize) -> String {
    format!("stretch{i}")
}

/// The column of coordinate `axis` (0, 1, 2: x, y, z) of the end point of
/// link `i` (1-based): `link{i}_x` ….
pub fn link_column(i: usize, axis: usize) -> String {
    format!("link{i}_{}", ["x", "y", "z"][axis])
}

/// The column of rotor `k`'s speed (1-based, rad/s; SPEC §9, only with
/// `[quadrotor.rotors]`).
pub fn rotor_column(k: usize) -> String {
    format!("rotor{k}_speed")
}

/// SPEC §9's measurement errors, after the stretches, with `[sensors]` only:
/// what the controller saw against the truth.
pub const SENSOR_COLUMNS: [&str; 2] = ["meas_err_x", "meas_err_R"];

/// The optional columns of a run: SPEC §9's, present only with their keys.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Optional {
    /// `[sensors]`: [`SENSOR_COLUMNS`].
    pub sensors: bool,
    /// `[quadrotor.rotors]`: this many `rotor{k}_speed` columns.
    pub rotors: usize,
    /// `[controller.landing]`: `disarmed` (0/1), after the rotors.
    pub landing: bool,
    /// `[controller.flexible] integral > 0`: [`INTEGRAL_COLUMNS`], last.
    pub integral: bool,
}

/// Beyond the paper, with `[controller.flexible] integral > 0` only: the
/// integral action's state `∫e_x dt` (m s), so that a file says it ran a
/// law the paper does not have.
pub const INTEGRAL_COLUMNS: [&str; 3] = ["integral_x", "integral_y", "integral_z"];

/// Whether the flexible law of `mode` has integral action.
fn integral_in(mode: &crate::physics::controller::Mode) -> bool {
    matches!(mode, crate::physics::controller::Mode::Flexible(g) if g.integral > 0.0)
}

impl Optional {
    /// The optional columns a run of `s` writes.
    pub fn of(s: &crate::physics::scenario::Scenario) -> Self {
        Self {
            sensors: s.sensors.is_some(),
            rotors: s.rotors.map_or(0, |_| crate::physics::rotors::COUNT),
            landing: s.landing.is_some(),
            integral: integral_in(&s.controller.mode),
        }
    }

    /// Those of a running simulation.
    pub fn of_sim(s: &crate::physics::sim::Simulation) -> Self {
        Self {
            sensors: s.sensors().is_some(),
            rotors: s.rotors().map_or(0, |_| crate::physics::rotors::COUNT),
            landing: s.controller.landing().is_some(),
            integral: integral_in(&s.controller.config().mode),
        }
    }
}

/// The header line for n links and none of the optional columns (with the
/// trailing newline).
pub fn header(n: usize) -> String {
    header_with(n, Optional::default())
}

/// The header line for n links and the `optional` columns.
pub fn header_with(n: usize, optional: Optional) -> String {
    let mut h = COLUMNS.join(",");
    for i in 1..=n {
        for axis in 0..3 {
            h.push(',');
            h.push_str(&link_column(i, axis));
        }
    }
    for c in EXTRA_COLUMNS.iter().chain(&TETHER_COLUMNS) {
        h.push(',');
        h.push_str(c);
    }
    for i in 1..=n {
        h.push(',');
        h.push_str(&stretch_column(i));
    }
    if optional.sensors {
        for c in SENSOR_COLUMNS {
            h.push(',');
            h.push_str(c);
        }
    }
    for k in 1..=optional.rotors {
        h.push(',');
        h.push_str(&rotor_column(k));
    }
    if optional.landing {
        h.push_str(",disarmed");
    }
    if optional.integral {
        for c in INTEGRAL_COLUMNS {
            h.push(',');
            h.push_str(c);
        }
    }
    h.push('\n');
    h
}

/// The values of one row for `s`, in the order of [`header`], into `out`
/// (cleared first): the one list of what the CSV holds, so that the text
/// of [`row`] and the arrays of the Python package (`tetherquad.simulate`)
/// come from the very same numbers.
pub fn values(s: &Sample, out: &mut Vec<f64>) {
    let c = &s.control;
    out.clear();
    out.push(s.t);
    out.extend_from_slice(s.x.as_slice());
    out.extend_from_slice(s.v.as_slice());
    out.extend([c.e_q, c.e_w, c.e_r, c.e_big_omega, s.tension, c.f]);
    out.extend_from_slice(c.u.as_slice());
    out.extend_from_slice(c.moment.as_slice());
    out.push(s.energy);
    for r in 0..3 {
        for col in 0..3 {
            out.push(s.r[(r, col)]);
        }
    }
    for p in &s.link_ends {
        out.extend([p.x, p.y, p.z]);
    }
    let xd = c.x_d.unwrap_or_default();
    out.extend([
        xd.x,
        xd.y,
        xd.z,
        c.tension_d.unwrap_or(0.0),
        f64::from(u8::from(c.saturated)),
    ]);
    let (p, w) = (&s.anchor, &s.wind);
    out.extend([p.x, p.y, p.z, w.x, w.y, w.z, s.drag_power]);
    out.extend([s.thrust_power, s.anchor_power]);
    let f = &s.anchor_force;
    out.extend([
        s.length,
        s.reel_speed,
        s.anchor_tension,
        s.winch_power,
        s.ground_power,
        s.damping_power,
        f.x,
        f.y,
        f.z,
    ]);
    // Rigid links do not stretch.
    if s.stretch.len() == s.link_ends.len() {
        out.extend_from_slice(&s.stretch);
    } else {
        out.extend(std::iter::repeat_n(0.0, s.link_ends.len()));
    }
    if let Some(e) = s.measurement_error {
        out.extend(e);
    }
    out.extend_from_slice(&s.rotor_speed);
    if s.landing {
        out.push(f64::from(u8::from(s.control.disarmed)));
    }
    if let Some(i) = s.integral {
        out.extend_from_slice(i.as_slice());
    }
}

/// The index in [`values`] of the flag column `saturated`, written as an
/// integer (`0`/`1`), not as a float.
fn saturated_index(n: usize) -> usize {
    let extra = EXTRA_COLUMNS.iter().position(|c| *c == "saturated");
    COLUMNS.len() + 3 * n + extra.unwrap_or(usize::MAX - COLUMNS.len() - 3 * n)
}

/// Appends one row for `s` (with the trailing newline) to `out`.
pub fn row(s: &Sample, out: &mut String) {
    VALUES.with_borrow_mut(|vals| {
        values(s, vals);
        let flag = saturated_index(s.link_ends.len());
        // `disarmed`, an integer like `saturated`.
        let disarmed = s
            .landing
            .then(|| vals.len() - 1 - if s.integral.is_some() { 3 } else { 0 });
        for (k, v) in vals.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            if k == flag || Some(k) == disarmed {
                let _ = write!(out, "{}", *v as u8);
            } else {
                let _ = write!(out, "{v:?}");
            }
        }
    });
    out.push('\n');
}

thread_local! {
    /// [`row`]'s scratch, so that writing a row allocates nothing.
    static VALUES: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Reading a CSV failed; the caller names the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CsvError {
    #[error("empty CSV")]
    Empty,
    #[error("not a CSV written by `simulate`: it has no column {0:?}")]
    MissingColumn(String),
    #[error("line {line}: {value:?} is not a number")]
    NotANumber { line: usize, value: String },
    #[error("line {line}: {got} values for {want} columns")]
    WrongLength {
        line: usize,
        got: usize,
        want: usize,
    },
    #[error("the CSV has no rows")]
    NoRows,
}

/// A CSV written by [`header`] and [`row`], read back: its column names and
/// every row's values.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Parses the text of a CSV written by `simulate`: the header has every
    /// column of [`COLUMNS`]; each row has one number per column.
    pub fn parse(text: &str) -> Result<Self, CsvError> {
        let mut lines = text.lines();
        let columns: Vec<String> = lines
            .next()
            .ok_or(CsvError::Empty)?
            .split(',')
            .map(str::to_owned)
            .collect();
        let table = Self {
            columns,
            rows: Vec::new(),
        };
        for name in COLUMNS {
            table.column(name)?;
        }
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            let line_no = k + 2;
            let values = line
                .split(',')
                .map(|v| {
                    v.parse::<f64>().map_err(|_| CsvError::NotANumber {
                        line: line_no,
                        value: v.to_owned(),
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            if values.len() != table.columns.len() {
                return Err(CsvError::WrongLength {
                    line: line_no,
                    got: values.len(),
                    want: table.columns.len(),
                });
            }
            rows.push(values);
        }
        if rows.is_empty() {
            return Err(CsvError::NoRows);
        }
        Ok(Self { rows, ..table })
    }

    /// The index of the column `name`.
    pub fn column(&self, name: &str) -> Result<usize, CsvError> {
        self.columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| CsvError::MissingColumn(name.to_owned()))
    }

    /// The columns of the link end points, `[x, y, z]` per link, in order.
    pub fn link_columns(&self) -> Vec<[usize; 3]> {
        (1..)
            .map_while(|i| {
                let c = |axis| self.column(&link_column(i, axis)).ok();
                Some([c(0)?, c(1)?, c(2)?])
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::scenario::Scenario;

    #[test]
    fn the_reader_reads_what_the_writer_writes() {
        let text = include_str!("../assets/scenarios/fig3-taut-n5-T10.toml");
        let mut sc = Scenario::from_toml(text).unwrap();
        sc.duration = 0.01;
        let mut csv = header(sc.model.n());
        let mut samples = Vec::new();
        crate::physics::run::run::<crate::physics::controller::ControllerError>(&sc, 1, |s| {
            row(s, &mut csv);
            samples.push(s.clone());
            Ok(())
        })
        .unwrap();
        let table = Table::parse(&csv).unwrap();
        assert_eq!(table.rows.len(), samples.len());
        let links = table.link_columns();
        assert_eq!(links.len(), 5);
        let (t, z, tension) = (
            table.column("t").unwrap(),
            table.column("z").unwrap(),
            table.column("tension").unwrap(),
        );
        for (r, s) in table.rows.iter().zip(&samples) {
            assert_eq!(r[t], s.t);
            assert_eq!(r[z], s.x.z);
            assert_eq!(r[tension], s.tension);
            assert_eq!(r[links[4][1]], s.link_ends[4].y);
        }
    }

    #[test]
    fn values_are_the_numbers_of_the_row_one_per_header_column() {
        let text = include_str!("../assets/scenarios/fig5-flexible-n5.toml");
        let mut sc = Scenario::from_toml(text).unwrap();
        sc.duration = 0.05;
        let names = header(sc.model.n());
        let mut vals = Vec::new();
        crate::physics::run::run::<crate::physics::controller::ControllerError>(&sc, 1, |s| {
            let mut line = String::new();
            row(s, &mut line);
            values(s, &mut vals);
            assert_eq!(vals.len(), names.split(',').count());
            let parsed: Vec<f64> = line
                .trim_end()
                .split(',')
                .map(|v| v.parse().unwrap())
                .collect();
            for (k, (a, b)) in vals.iter().zip(&parsed).enumerate() {
                assert_eq!(a.to_bits(), b.to_bits(), "column {k}");
            }
            Ok(())
        })
        .unwrap();
        // The flag is written as an integer, as before `values` existed.
        let mut line = String::new();
        let mut sim = crate::physics::sim::Simulation::from_scenario(&sc).unwrap();
        row(&sim.sample(), &mut line);
        let flag = names.trim_end().split(',').position(|c| c == "saturated");
        let cells: Vec<&str> = line.trim_end().split(',').collect();
        assert_eq!(flag.map(|k| cells[k]), Some("0"), "{line}");
    }

    #[test]
    fn the_reader_names_what_is_wrong() {
        assert_eq!(Table::parse(""), Err(CsvError::Empty));
        assert_eq!(
            Table::parse("a,b\n1,2\n"),
            Err(CsvError::MissingColumn("t".into()))
        );
        let h = header(1);
        assert_eq!(Table::parse(&h), Err(CsvError::NoRows));
        let n = h.split(',').count();
        let bad = format!("{h}{}\n", vec!["1"; n - 1].join(","));
        assert_eq!(
            Table::parse(&bad),
            Err(CsvError::WrongLength {
                line: 2,
                got: n - 1,
                want: n
            })
        );
        let nan = format!("{h}x{}\n", ",1".repeat(n - 1));
        assert!(matches!(
            Table::parse(&nan),
            Err(CsvError::NotANumber { line: 2, .. })
        ));
    }
}
