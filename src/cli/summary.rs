//! `tetherquad summary SCENARIO...`: runs each scenario and prints one
//! Markdown table row of what it produced (the README's table comes from
//! this command).

use crate::physics::controller::Mode;
use crate::physics::scenario::Scenario;
use crate::physics::sim::SimError;
use crate::physics::so3::{E3, V3};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What one run produced.
#[derive(Clone, Debug)]
pub struct Summary {
    pub name: String,
    pub e_q: f64,
    pub e_r: f64,
    /// `|T − T_d|` at the end (taut), else NaN.
    pub tension_error: f64,
    pub max_tension: f64,
    /// RMS lateral deviation of x_1, x_3 from the line pivot → quadrotor after 5 s.
    pub lateral_rms: (f64, f64),
    /// Last time e_q was above 0.02 (settling time of the tether direction), s.
    pub settling_time: f64,
    /// Largest lateral deviation of any joint after 5 s (m).
    pub max_lateral: f64,
    /// Largest minus smallest tension after 5 s (N; NaN for shorter runs).
    pub tension_range: f64,
    /// `‖x − x_d‖` at the end (flexible: `x_d = −L e3`; taut: `L q_d`).
    pub position_error: f64,
    pub wall_seconds: f64,
    pub simulated_seconds: f64,
    /// Why the run stopped before its end, if it diverged: the other
    /// fields then describe the run up to its last good step.
    pub diverged: Option<SimError>,
}

/// Runs `s` to its end (or until it diverges) and summarises it.
pub fn summarize(s: &Scenario) -> Result<Summary> {
    let mut sim = crate::physics::sim::Simulation::from_scenario(s)?;
    let start = Instant::now();
    let (mut s1, mut s3, mut k) = (0.0, 0.0, 0usize);
    let mut max_t = f64::NEG_INFINITY;
    let mut max_lat: f64 = 0.0;
    let (mut t_lo, mut t_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut settle = 0.0;
    let n = s.model.n();
    let mut diverged = None;
    for step in 1..=s.steps() {
        if let Err(e) = sim.step() {
            diverged = Some(e);
            break;
        }
        if step % 10 == 0 {
            let smp = sim.sample();
            max_t = max_t.max(smp.tension);
            if smp.control.e_q > 0.02 {
                settle = smp.t;
            }
            if smp.t >= 5.0 {
                t_lo = t_lo.min(smp.tension);
                t_hi = t_hi.max(smp.tension);
            }
            if smp.t >= 5.0 && n >= 3 {
                // Relative to the ground station (SPEC §6: positions are inertial).
                let a = smp.anchor;
                let dir = (smp.x - a).normalize();
                let lat = |p: &V3| {
                    let p = p - a;
                    (p - dir * p.dot(&dir)).norm()
                };
                s1 += lat(&smp.link_ends[0]).powi(2);
                s3 += lat(&smp.link_ends[2]).powi(2);
                k += 1;
                max_lat = smp.link_ends.iter().map(lat).fold(max_lat, f64::max);
            }
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let last = sim.sample();
    // x_d of the samples is inertial; the flexible goal is relative.
    let x_d = match s.controller.mode {
        Mode::Flexible(_) => Some(-E3 * s.model.tether_length() + last.anchor),
        _ => last.control.x_d,
    };
    Ok(Summary {
        name: s.name.clone(),
        e_q: last.control.e_q,
        e_r: last.control.e_r,
        tension_error: last
            .control
            .tension_d
            .map(|td| (last.tension - td).abs())
            .unwrap_or(f64::NAN),
        max_tension: max_t,
        lateral_rms: if k > 0 {
            ((s1 / k as f64).sqrt(), (s3 / k as f64).sqrt())
        } else {
            (f64::NAN, f64::NAN)
        },
        settling_time: settle,
        max_lateral: if k > 0 { max_lat } else { f64::NAN },
        tension_range: if t_hi >= t_lo { t_hi - t_lo } else { f64::NAN },
        position_error: x_d.map(|xd| (last.x - xd).norm()).unwrap_or(f64::NAN),
        wall_seconds: wall,
        simulated_seconds: last.t,
        diverged,
    })
}

fn fmt(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else {
        format!("{v:.2e}")
    }
}

/// Loads a summary input: a scenario file; a CSV of `simulate` is refused
/// with a word on what to give instead (a CSV holds no scenario to run).
fn load(p: &Path) -> Result<Scenario> {
    if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")) {
        anyhow::bail!(
            "{}: summary runs scenario files (TOML), not CSV files: give the scenario the CSV came from",
            p.display()
        );
    }
    Ok(Scenario::load(p)?)
}

/// One row of the table; a diverged run says so beside its name.
pub fn row(file: &str, r: &Summary) -> String {
    let name = match &r.diverged {
        None => format!("`{file}`"),
        Some(SimError::Diverged { t, .. }) => format!("`{file}` (diverged at t = {t:.3} s)"),
    };
    format!(
        "| {name} | {} | {} | {} | {:.2} | {} / {} | {} | {:.2} | {:.3} for {:.0} |",
        fmt(r.e_q),
        fmt(r.e_r),
        fmt(r.tension_error),
        r.max_tension,
        fmt(r.lateral_rms.0),
        fmt(r.lateral_rms.1),
        fmt(r.position_error),
        r.settling_time,
        r.wall_seconds,
        r.simulated_seconds
    )
}

/// The `summary` command: every input is loaded before anything runs; every
/// run is printed, a diverged one marked in its row (and named on stderr).
pub fn summary(paths: &[PathBuf]) -> Result<()> {
    let scenarios: Vec<Scenario> = paths.iter().map(|p| load(p)).collect::<Result<_>>()?;
    println!(
        "| scenario | final e_q | final e_R | final \\|T − T_d\\| (N) | max T (N) | RMS lateral x_1 / x_3 after 5 s (m) | final \\|x − x_d\\| (m) | e_q last above 0.02 at (s) | run time (s) for simulated (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (p, s) in paths.iter().zip(&scenarios) {
        let r = summarize(s).with_context(|| p.display().to_string())?;
        let file = p
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        println!("{}", row(&file, &r));
        if let Some(e) = &r.diverged {
            eprintln!("tetherquad: {}: {e}", p.display());
        }
    }
    Ok(())
}
