//! The runs `plot` draws: read from a CSV written by `simulate`, or run
//! here from a scenario file, into one [`Series`] each.

use crate::physics::scenario::Scenario;
use anyhow::{Context, Result, bail};
use std::path::Path;

/// One recorded run.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub label: String,
    pub t: Vec<f64>,
    pub x: Vec<[f64; 3]>,
    pub x_d: Vec<[f64; 3]>,
    pub e_q: Vec<f64>,
    pub e_r: Vec<f64>,
    pub tension: Vec<f64>,
    /// NaN where the mode has no T_d.
    pub tension_d: Vec<f64>,
    /// End points of every link, per sample (inertial).
    pub links: Vec<Vec<[f64; 3]>>,
    /// The ground station `p0` (SPEC §6; zeros in a CSV without it).
    pub anchor: Vec<[f64; 3]>,
    /// The wind at the vehicle and the power of the drag forces.
    pub wind: Vec<[f64; 3]>,
    pub drag_power: Vec<f64>,
    /// SPEC §8: the tether's length, the reel speed, the winch tension and
    /// the anchor force's magnitude (NaN in a CSV without them).
    pub winch: Vec<[f64; 4]>,
    /// The scenario, when the input was one (snapshots need it).
    pub scenario: Option<Scenario>,
}

/// Reads a CSV written by `simulate`.
pub fn read_csv(path: &Path) -> Result<Series> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let table = crate::csv::Table::parse(&text).with_context(|| format!("{}", path.display()))?;
    let c = |n: &str| table.column(n);
    let (ct, cx, cy, cz, ceq, cer, cten) = (
        c("t")?,
        c("x")?,
        c("y")?,
        c("z")?,
        c("eq")?,
        c("eR")?,
        c("tension")?,
    );
    let xd = (c("xd_x").ok(), c("xd_y").ok(), c("xd_z").ok());
    let ctd = c("tension_d").ok();
    let link_cols = table.link_columns();
    // SPEC §6's columns; a CSV of an older version has none (a fixed
    // anchor in still air).
    let triple = |a: &str, b: &str, d: &str| match (c(a), c(b), c(d)) {
        (Ok(a), Ok(b), Ok(d)) => Some([a, b, d]),
        _ => None,
    };
    let anchor_cols = triple("anchor_x", "anchor_y", "anchor_z");
    let wind_cols = triple("wind_x", "wind_y", "wind_z");
    let power_col = c("drag_power").ok();
    let winch_cols = [
        c("length").ok(),
        c("reel_speed").ok(),
        c("winch_tension").ok(),
    ];
    let force_cols = triple("anchor_force_x", "anchor_force_y", "anchor_force_z");
    let mut s = Series {
        label: path
            .file_stem()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default(),
        ..Default::default()
    };
    for v in &table.rows {
        s.t.push(v[ct]);
        s.x.push([v[cx], v[cy], v[cz]]);
        s.x_d.push(match xd {
            (Some(a), Some(b), Some(d)) => [v[a], v[b], v[d]],
            _ => [f64::NAN; 3],
        });
        s.e_q.push(v[ceq]);
        s.e_r.push(v[cer]);
        s.tension.push(v[cten]);
        s.tension_d.push(
            ctd.map(|i| if v[i] > 0.0 { v[i] } else { f64::NAN })
                .unwrap_or(f64::NAN),
        );
        s.links.push(
            link_cols
                .iter()
                .map(|c| [v[c[0]], v[c[1]], v[c[2]]])
                .collect(),
        );
        let at = |cols: Option<[usize; 3]>| cols.map_or([0.0; 3], |c| [v[c[0]], v[c[1]], v[c[2]]]);
        s.anchor.push(at(anchor_cols));
        s.wind.push(at(wind_cols));
        s.drag_power.push(power_col.map_or(0.0, |c| v[c]));
        let [l, r, w] = winch_cols.map(|c| c.map_or(f64::NAN, |c| v[c]));
        let f = force_cols.map_or(f64::NAN, |c| {
            (v[c[0]] * v[c[0]] + v[c[1]] * v[c[1]] + v[c[2]] * v[c[2]]).sqrt()
        });
        s.winch.push([l, r, w, f]);
    }
    Ok(s)
}

/// Runs a scenario, recording every 10 ms of simulated time.
pub fn run_scenario(path: &Path) -> Result<Series> {
    let sc = Scenario::load(path)?;
    let every = ((0.01 / sc.dt).round() as u64).max(1);
    let mut s = Series {
        label: if sc.name.is_empty() {
            path.file_stem()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
        } else {
            sc.name.clone()
        },
        ..Default::default()
    };
    let diverged = crate::physics::run::run::<anyhow::Error>(&sc, every, |smp| {
        s.t.push(smp.t);
        s.x.push([smp.x.x, smp.x.y, smp.x.z]);
        let xd = smp
            .control
            .x_d
            .map(|v| [v.x, v.y, v.z])
            .unwrap_or([f64::NAN; 3]);
        s.x_d.push(xd);
        s.e_q.push(smp.control.e_q);
        s.e_r.push(smp.control.e_r);
        s.tension.push(smp.tension);
        s.tension_d.push(smp.control.tension_d.unwrap_or(f64::NAN));
        s.links
            .push(smp.link_ends.iter().map(|p| [p.x, p.y, p.z]).collect());
        s.anchor.push([smp.anchor.x, smp.anchor.y, smp.anchor.z]);
        s.wind.push([smp.wind.x, smp.wind.y, smp.wind.z]);
        s.drag_power.push(smp.drag_power);
        s.winch.push([
            smp.length,
            smp.reel_speed,
            smp.anchor_tension,
            smp.anchor_force.norm(),
        ]);
        Ok(())
    })?;
    if let Some(e) = diverged {
        bail!("{}: {e}", path.display());
    }
    s.scenario = Some(sc);
    Ok(s)
}

/// Reads an input: `.csv` as written by `simulate`, anything else as a scenario.
pub fn load_input(path: &Path) -> Result<Series> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        read_csv(path)
    } else {
        run_scenario(path)
    }
}
