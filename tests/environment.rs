//! SPEC §6: wind, gusts, drag on the tether and the vehicle, a moving
//! ground station. Each test compares against a computation of its own (a
//! static balance solved here, a Galilean or rotated frame, the energy
//! balance, the Dryden spectrum), so that a wrong sign or factor fails.

use tetherquad::csv;
use tetherquad::physics::controller::{Controller, ControllerConfig, Mode, ModelKind, OpenLoop};
use tetherquad::physics::environment::{Anchor, AnchorHarmonic, Environment, Gusts, Wind};
use tetherquad::physics::model::Model;
use tetherquad::physics::run::run;
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::{Sample, Simulation};
use tetherquad::physics::so3::{E3, M3, V3, exp_so3};
use tetherquad::physics::state::State;

fn shipped(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/assets/scenarios/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// Inserts `lines` right after the `[table]` header line of `text` (appends
/// the table when it is missing).
fn add(text: &str, table: &str, lines: &str) -> String {
    let header = format!("[{table}]\n");
    if text.contains(&header) {
        text.replacen(&header, &format!("{header}{lines}\n"), 1)
    } else {
        format!("{text}\n{header}{lines}\n")
    }
}

fn set(text: &str, key: &str, value: &str) -> String {
    let mut done = false;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if !done && l.split('=').next().map(str::trim) == Some(key) {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "{key} not found");
    out.join("\n") + "\n"
}

/// Air of density `rho` in a uniform wind `wind`, a tether of diameter `d`
/// and drag coefficient `cd`, a vehicle of drag area `cda`, a fixed anchor.
fn uniform_wind(rho: f64, cd: f64, d: f64, cda: f64, wind: V3) -> Environment {
    Environment {
        air_density: rho,
        wind: Wind {
            mean: wind,
            reference_height: 10.0,
            shear_exponent: 0.0,
            gusts: None,
        },
        tether_diameter: d,
        tether_cd: cd,
        vehicle_drag_area: cda,
        anchor: Anchor::default(),
        ground: None,
    }
}

fn samples(text: &str, every: u64) -> Vec<Sample> {
    let s = Scenario::from_toml(text).unwrap_or_else(|e| panic!("{e}"));
    let mut out = Vec::new();
    let diverged = run::<anyhow::Error>(&s, every, |x| {
        out.push(x.clone());
        Ok(())
    })
    .unwrap();
    assert!(diverged.is_none(), "{diverged:?}");
    out
}

fn csv_of(text: &str) -> String {
    csv_every(text, 10)
}

fn csv_every(text: &str, every: u64) -> String {
    let s = Scenario::from_toml(text).unwrap();
    let mut out = csv::header(s.model.n());
    run::<anyhow::Error>(&s, every, |x| {
        csv::row(x, &mut out);
        Ok(())
    })
    .unwrap();
    out
}

#[test]
fn a_still_environment_changes_no_bit_of_the_csv() {
    for name in ["fig3-taut-n5-T10.toml", "fig5-flexible-n5.toml"] {
        let base = set(&shipped(name), "duration", "4.0");
        let still = add(
            &add(&base, "tether", "diameter = 0.0\ndrag_coefficient = 1.2"),
            "quadrotor",
            "drag_area = 0.0",
        ) + "\n[environment]\nair_density = 1.225\n[environment.wind]\nmean = [0.0, 0.0, 0.0]\n\
               turbulence = \"none\"\n[anchor]\nvelocity = [0.0, 0.0, 0.0]\n";
        assert!(Scenario::from_toml(&still).unwrap().environment.is_still());
        let (a, b) = (csv_of(&base), csv_of(&still));
        assert_eq!(a.len(), b.len(), "{name}");
        assert!(a == b, "{name}: the CSVs differ");
        // The environment columns are there, all zero.
        let header = a.lines().next().unwrap();
        assert!(header.contains(
            "anchor_x,anchor_y,anchor_z,wind_x,wind_y,wind_z,drag_power,thrust_power,anchor_power,length,"
        ));
        // Wind with nothing to drag changes the dynamics in no bit, and is
        // reported at the vehicle.
        let windy = base.clone() + "\n[environment.wind]\nmean = [5.0, 0.0, 0.0]\n";
        let w = samples(&windy, 100);
        let plain = samples(&base, 100);
        for (p, q) in plain.iter().zip(&w) {
            assert_eq!(p.link_ends, q.link_ends);
            assert_eq!(q.wind, V3::new(5.0, 0.0, 0.0));
            assert_eq!(q.drag_power, 0.0);
        }
    }
}

/// The static balance of a chain in a uniform wind, solved link by link
/// from the top: the vehicle hands `P = u + m g e3 + D_v` to link n; a link
/// in equilibrium points along `P + W/2` (moments about its lower joint,
/// `W` = its weight plus its drag `½ ρ C_d d l ‖w⊥‖ w⊥` at the midpoint) and
/// hands `P + W` down. Fixed-point iteration per link, since `w⊥` depends on
/// the link's direction.
fn crosswind_balance(model: &Model, u: &V3, wind: &V3, cl: f64, cv: f64) -> Vec<V3> {
    let n = model.n();
    let mut q = vec![V3::zeros(); n];
    let mut p = u + E3 * (model.m * model.g) + wind * (cv * wind.norm());
    for i in (0..n).rev() {
        let (mi, li) = (model.link_mass[i], model.link_len[i]);
        let mut qi = p.normalize();
        for _ in 0..200 {
            let wn = wind - qi * qi.dot(wind);
            let w = E3 * (mi * model.g) + wn * (cl * li * wn.norm());
            qi = (p + w * 0.5).normalize();
        }
        let wn = wind - qi * qi.dot(wind);
        p += E3 * (mi * model.g) + wn * (cl * li * wn.norm());
        q[i] = qi;
    }
    q
}

#[test]
fn a_chain_started_in_its_crosswind_balance_stays_there() {
    let (rho, cd, d, cda) = (1.225, 1.2, 0.01, 0.02);
    let wind = V3::new(8.0, 0.0, 0.0);
    let u = V3::new(1.5, -0.5, -16.0);
    for n in [1, 3, 8] {
        let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
        let q = crosswind_balance(&model, &u, &wind, 0.5 * rho * cd * d, 0.5 * rho * cda);
        // The drag visibly bends the chain: it is no straight line.
        assert!(q[0].x > q[n - 1].x + 0.01 || n == 1, "{q:?}");
        let mut state = State::upright(n);
        state.q = q;
        let mut config = ControllerConfig::new(
            Mode::OpenLoop(OpenLoop {
                thrust: u,
                f: 0.0,
                moment: V3::zeros(),
            }),
            ModelKind::Simplified,
        );
        config.limits = Default::default();
        let controller = Controller::new(config, &model, &state).unwrap();
        let mut sim = Simulation::new(model.clone(), controller, state.clone(), 1e-3);
        sim.set_environment(uniform_wind(rho, cd, d, cda, wind));
        let start = sim.sample().link_ends;
        let mut worst = 0.0f64;
        for _ in 0..5000 {
            sim.step().unwrap();
            let now = sim.sample().link_ends;
            for (a, b) in start.iter().zip(&now) {
                worst = worst.max((a - b).norm());
            }
        }
        println!("n = {n}: drifted {worst:.2e} m from the balance in 5 s");
        assert!(worst < 1e-6, "n = {n}: {worst:e} m");
        // Without the drag the same start does move (the balance is real).
        let mut still = sim.clone();
        still.set_environment(Environment::default());
        still.state = state;
        still.t = 0.0;
        for _ in 0..500 {
            still.step().unwrap();
        }
        let moved = (still.sample().link_ends[n - 1] - start[n - 1]).norm();
        assert!(moved > 1e-3, "n = {n}: {moved}");
    }
}

/// Positions relative to the anchor, per recorded sample.
fn relative(s: &[Sample]) -> Vec<Vec<V3>> {
    s.iter()
        .map(|x| x.link_ends.iter().map(|p| p - x.anchor).collect())
        .collect()
}

fn worst_gap(a: &[Vec<V3>], b: &[Vec<V3>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).norm()))
        .fold(0.0, f64::max)
}

#[test]
fn an_anchor_at_constant_velocity_is_a_galilean_frame() {
    let base = set(&shipped("fig3-taut-n5-T10.toml"), "duration", "5.0");
    let truck = base.clone() + "\n[anchor]\nvelocity = [8.0, -1.0, 0.0]\n";
    let (a, b) = (samples(&base, 50), samples(&truck, 50));
    let gap = worst_gap(&relative(&a), &relative(&b));
    println!("still air: relative motion differs by {gap:.2e} m");
    assert!(gap < 1e-9, "{gap:e}");
    // The anchor really moves: p0(5 s) = 5 v.
    let last = b.last().unwrap();
    assert!((last.anchor - V3::new(40.0, -5.0, 0.0)).norm() < 1e-9);
    assert!((last.x - last.anchor - a.last().unwrap().x).norm() < 1e-9);
    // With drag, the relative air speed is what counts: a truck at V in a
    // wind W is a fixed anchor in the wind W − V.
    let drag = add(&base, "tether", "diameter = 0.01") + "\n[environment]\nair_density = 1.225\n";
    let moving = drag.clone()
        + "[environment.wind]\nmean = [3.0, 2.0, 0.0]\n[anchor]\nvelocity = [8.0, -1.0, 0.0]\n";
    let fixed = drag + "[environment.wind]\nmean = [-5.0, 3.0, 0.0]\n";
    let (m, f) = (samples(&moving, 50), samples(&fixed, 50));
    let gap = worst_gap(&relative(&m), &relative(&f));
    println!("with drag: relative motion differs by {gap:.2e} m");
    assert!(gap < 1e-9, "{gap:e}");
    // … and the drag did change the motion.
    let effect = worst_gap(&relative(&f), &relative(&a));
    assert!(effect > 1e-2, "{effect}");
}

#[test]
fn a_constant_acceleration_anchor_is_a_fixed_one_under_tilted_scaled_gravity() {
    let n = 4;
    let accel = V3::new(1.5, -0.8, 2.0);
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let mut s = State::upright(n);
    for i in 0..n {
        s.q[i] = V3::new(0.3 * i as f64, 0.2, -1.0).normalize();
        s.omega[i] = V3::new(0.1, -0.4, 0.2 * i as f64).cross(&s.q[i]);
    }
    s.r = exp_so3(&V3::new(0.1, 0.2, -0.3));
    s.big_omega = V3::new(0.5, -0.2, 0.1);
    let open = ControllerConfig::new(
        Mode::OpenLoop(OpenLoop {
            thrust: V3::zeros(),
            f: 12.0,
            moment: V3::new(0.001, -0.002, 0.0005),
        }),
        ModelKind::Full,
    );
    // Run A: g e3 and the anchor accelerating at `accel`.
    let controller = Controller::new(open, &model, &s).unwrap();
    let mut a = Simulation::new(model.clone(), controller.clone(), s.clone(), 1e-3);
    a.set_environment(Environment {
        anchor: Anchor {
            acceleration: accel,
            ..Anchor::default()
        },
        ..Environment::default()
    });
    // Run B: a fixed anchor, the whole problem turned by Q so that the
    // apparent gravity g e3 − a points along e3, with its magnitude.
    let apparent = E3 * model.g - accel;
    let axis = apparent.cross(&E3);
    let angle = axis.norm().atan2(apparent.dot(&E3));
    let rot: M3 = exp_so3(&(axis.normalize() * angle));
    assert!((rot * apparent - E3 * apparent.norm()).norm() < 1e-12);
    let mut turned = model.clone();
    turned.g = apparent.norm();
    let mut sb = s.clone();
    for i in 0..n {
        sb.q[i] = rot * s.q[i];
        sb.omega[i] = rot * s.omega[i];
    }
    sb.r = rot * s.r;
    let mut b = Simulation::new(
        turned.clone(),
        Controller::new(open, &turned, &sb).unwrap(),
        sb,
        1e-3,
    );
    let mut worst = 0.0f64;
    for _ in 0..2500 {
        a.step().unwrap();
        b.step().unwrap();
        for i in 0..n {
            worst = worst.max((rot * a.state.q[i] - b.state.q[i]).norm());
        }
        worst = worst.max((rot * a.state.r - b.state.r).norm());
    }
    println!("rotated frame: directions differ by {worst:.2e}");
    assert!(worst < 1e-9, "{worst:e}");
    // The anchor moved by ½ a t² at 2.5 s, and the vehicle's inertial
    // velocity carries the anchor's a t.
    let sa = a.sample();
    assert!((sa.anchor - accel * 3.125).norm() < 1e-9, "{}", sa.anchor);
    let v_rel = a.state.velocity(&model.link_len);
    assert!((sa.v - v_rel - accel * 2.5).norm() < 1e-9, "{}", sa.v);
    // And the tilt mattered: without it the chain goes elsewhere.
    let mut c = Simulation::new(model.clone(), controller, s, 1e-3);
    for _ in 0..2500 {
        c.step().unwrap();
    }
    assert!((c.state.q[n - 1] - a.state.q[n - 1]).norm() > 1e-2);
}

const HEAVE: &str =
    "\n[anchor]\n[[anchor.harmonic]]\namplitude = [0.3, 0.0, 0.5]\nperiod = 4.0\nphase = 0.4\n";

#[test]
fn the_taut_law_keeps_t_d_exactly_on_a_heaving_ship() {
    // n = 1, simplified model: (eqn T) with the apparent gravity gives
    // T = T_d exactly when the controller knows p̈0 (SPEC §6).
    let text = set(&shipped("fig2-taut-n1.toml"), "model", "\"simplified\"");
    let text = set(&text, "duration", "6.0") + HEAVE;
    let s = samples(&text, 10);
    let worst = s
        .iter()
        .map(|x| (x.tension - x.control.tension_d.unwrap()).abs())
        .fold(0.0, f64::max);
    println!("heaving anchor: |T − T_d| ≤ {worst:.2e} N");
    assert!(worst < 1e-9, "{worst:e}");
    // The ship moves the anchor as SPEC §6 writes it, p0 = A sin(2πt/T + φ),
    // and the vehicle's inertial velocity carries ṗ0 = A (2π/T) cos(…).
    let w = std::f64::consts::TAU / 4.0;
    let amp = V3::new(0.3, 0.0, 0.5);
    let fixed = samples(&text.replace(HEAVE, ""), 10);
    for (a, b) in s.iter().zip(&fixed) {
        let p0 = amp * (w * a.t + 0.4).sin();
        assert!((a.anchor - p0).norm() < 1e-12, "t = {}: {}", a.t, a.anchor);
        let v0 = amp * (w * (w * a.t + 0.4).cos());
        assert!((a.v - b.v - v0).norm() < 1e-8, "t = {}", a.t);
    }
    // The law imposes (eqn dotwu) whatever the gravity: relative to the
    // ship, the link moves as on land.
    let same = s
        .iter()
        .zip(&fixed)
        .map(|(a, b)| (a.link_ends[0] - a.anchor - b.link_ends[0]).norm())
        .fold(0.0, f64::max);
    assert!(same < 1e-8, "{same:e}");
}

#[test]
fn output_feedback_linearization_cancels_the_heave() {
    // Simplified model, before the switch: ë_x = −k_x e_x − k_v ė_x whatever
    // the apparent gravity, so the vehicle's motion relative to the anchor
    // is the same on a heaving ship as on land.
    let text = set(&shipped("fig5-flexible-n5.toml"), "model", "\"simplified\"");
    let text = set(&set(&text, "duration", "2.5"), "switch_time", "3.0");
    let (ship, land) = (samples(&(text.clone() + HEAVE), 10), samples(&text, 10));
    let worst = ship
        .iter()
        .zip(&land)
        .map(|(a, b)| (a.x - a.anchor - b.x).norm())
        .fold(0.0, f64::max);
    println!("FL on a ship: vehicle relative path differs by {worst:.2e} m");
    assert!(worst < 1e-6, "{worst:e}");
    // The tether itself does feel the heave.
    let chain = ship
        .iter()
        .zip(&land)
        .map(|(a, b)| (a.link_ends[1] - a.anchor - b.link_ends[1]).norm())
        .fold(0.0, f64::max);
    assert!(chain > 1e-3, "{chain}");
}

/// Simpson's rule over equally spaced samples (an even number of intervals).
fn simpson(y: &[f64], h: f64) -> f64 {
    assert!(y.len() % 2 == 1);
    let mut s = y[0] + y[y.len() - 1];
    for (k, v) in y.iter().enumerate().take(y.len() - 1).skip(1) {
        s += if k % 2 == 1 { 4.0 * v } else { 2.0 * v };
    }
    s * h / 3.0
}

const SWING: &str = r#"
[quadrotor]
mass = 0.755
inertia = [0.0043, 0.0043, 0.0103]
drag_area = 0.03

[tether]
links = 4
mass = 0.3
length = 5.0
diameter = 0.02

[initial]
directions = [[1.0, 0.0, 0.2], [1.0, 0.1, 0.0], [1.0, 0.0, -0.3], [0.8, 0.0, -0.5]]

[controller]
mode = "none"

[simulation]
dt = 0.001
duration = 4.0

[environment]
air_density = 1.225
"#;

#[test]
fn energy_changes_by_the_work_of_the_drag() {
    for wind in ["", "[environment.wind]\nmean = [4.0, -2.0, 0.0]\n"] {
        let s = samples(&(SWING.to_string() + wind), 1);
        let e0 = s[0].energy;
        let power: Vec<f64> = s.iter().map(|x| x.drag_power).collect();
        let work = simpson(&power, 1e-3);
        let change = s.last().unwrap().energy - e0;
        let rel = (change - work).abs() / work.abs();
        println!("wind {wind:?}: ΔE = {change:.6} J, ∫P dt = {work:.6} J, rel {rel:.1e}");
        assert!(work.abs() > 1.0, "the drag did little: {work}");
        assert!(rel < 1e-6, "{change} vs {work}: {rel:e}");
    }
}

#[test]
fn drag_in_still_air_only_takes_energy() {
    let s = samples(SWING, 1);
    let mut rises = 0.0f64;
    for w in s.windows(2) {
        rises = rises.max(w[1].energy - w[0].energy);
        assert!(w[1].drag_power <= 0.0);
    }
    let lost = s[0].energy - s.last().unwrap().energy;
    println!("still air: lost {lost:.3} J; largest one-step rise {rises:.1e} J");
    assert!(rises <= 0.0, "energy rose by {rises:e} J in a step");
    assert!(lost > 1.0, "{lost}");
}

/// Radix-2 power spectrum by rustfft, Hann window; returns one-sided band
/// powers so that Σ over all bands = the record's variance.
fn band_power(x: &[f64], dt: f64, lo: f64, hi: f64) -> f64 {
    use rustfft::{FftPlanner, num_complex::Complex};
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|k| 0.5 - 0.5 * (std::f64::consts::TAU * k as f64 / n as f64).cos())
        .collect();
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .zip(&w)
        .map(|(v, w)| Complex::new((v - mean) * w, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let norm = 2.0 / (n as f64 * w.iter().map(|w| w * w).sum::<f64>());
    let dw = std::f64::consts::TAU / (n as f64 * dt);
    (1..n / 2)
        .filter(|k| (lo..hi).contains(&(*k as f64 * dw)))
        .map(|k| buf[k].norm_sqr() * norm)
        .sum()
}

#[test]
fn gusts_have_the_dryden_spectrum_per_octave() {
    let mean = V3::new(8.0, 0.0, 0.0);
    let g = Gusts::dryden(1.3, 50.0, &mean, 8.0, 11);
    let corner = 8.0 / 50.0;
    // dt within Nyquist of the high tail's harmonic (≤ 128 ω_c = 20.5 rad/s).
    let (dt, n) = (0.1, 1 << 18);
    for axis in 0..3 {
        let x: Vec<f64> = (0..n).map(|k| g.component(axis, k as f64 * dt)).collect();
        // The Dryden spectrum, written out here, integrated per octave by
        // the trapezoid rule in log ω.
        let dryden = |w: f64| {
            let (l, v, s2) = (50.0, 8.0, 1.3f64 * 1.3);
            let a = l * w / v;
            if axis == 0 {
                s2 * 2.0 * l / (std::f64::consts::PI * v) / (1.0 + a * a)
            } else {
                s2 * l / (std::f64::consts::PI * v) * (1.0 + 3.0 * a * a) / (1.0 + a * a).powi(2)
            }
        };
        for octave in -4..5 {
            let lo = corner * 2f64.powi(octave);
            let hi = 2.0 * lo;
            let steps = 1000;
            let expected: f64 = (0..steps)
                .map(|k| {
                    let (a, b) = (
                        lo * 2f64.powf(k as f64 / steps as f64),
                        lo * 2f64.powf((k + 1) as f64 / steps as f64),
                    );
                    0.5 * (dryden(a) + dryden(b)) * (b - a)
                })
                .sum();
            let got = band_power(&x, dt, lo, hi);
            let ratio = got / expected;
            println!("axis {axis}, octave {octave:+}: sample/Dryden = {ratio:.3}");
            assert!(
                (ratio - 1.0).abs() < 0.1,
                "axis {axis} octave {octave}: {ratio}"
            );
        }
    }
}

#[test]
fn gusts_are_a_function_of_time_not_of_the_step() {
    let text = set(&shipped("fig3-taut-n5-T10.toml"), "duration", "3.0");
    let text = add(&text, "tether", "diameter = 0.005")
        + "\n[environment.wind]\nmean = [6.0, 0.0, 0.0]\nturbulence = \"dryden\"\nintensity = 1.5\nseed = 7\n";
    let coarse = samples(&text, 10);
    let fine = samples(&set(&text, "dt", "0.0005"), 20);
    assert_eq!(coarse.len(), fine.len());
    let mut worst = 0.0f64;
    for (a, b) in coarse.iter().zip(&fine) {
        assert!((a.t - b.t).abs() < 1e-12);
        worst = worst.max((a.wind - b.wind).norm());
    }
    println!("gusts at dt = 1e-3 and 5e-4 differ by {worst:.1e} m/s");
    assert!(worst < 1e-12, "{worst:e}");
    // They are gusts: the wind at the vehicle wanders by ~σ.
    let xs: Vec<f64> = coarse.iter().map(|s| s.wind.x).collect();
    let spread =
        xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 0.5, "{spread}");
    // Another seed, other gusts.
    let other = samples(&set(&text, "seed", "8"), 10);
    assert!((other[100].wind - coarse[100].wind).norm() > 1e-3);
}

#[test]
fn tether_drag_at_rest_in_uniform_wind_is_the_midpoint_formula() {
    // One link at rest across a uniform wind: the force and its moment.
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 1, 0.3, 5.0).unwrap();
    let mut s = State::upright(1);
    s.q[0] = V3::new(0.6, 0.0, -0.8);
    let wind = V3::new(7.0, 2.0, 0.0);
    let mut env = uniform_wind(1.2, 1.1, 0.01, 0.0, wind);
    let mut loads = Default::default();
    env.loads(&model, &s, 0.0, &mut loads);
    let q = s.q[0];
    let wn = wind - q * q.dot(&wind);
    let drag = wn * (0.5 * 1.2 * 1.1 * 0.01 * 5.0 * wn.norm());
    let weight = E3 * (0.3 * model.g);
    assert!((loads.force[0] - (weight + drag)).norm() < 1e-12);
    assert!((loads.moment[0] - (weight + drag) * 0.5).norm() < 1e-12);
    // A harmonic anchor: the weights are those of g e3 − p̈0.
    env.anchor = Anchor {
        harmonics: vec![AnchorHarmonic {
            amplitude: V3::new(0.0, 0.0, 0.5),
            period: 8.0,
            phase: 0.0,
        }],
        ..Anchor::default()
    };
    let t = 2.0; // sin(π/2) = 1: p̈0 = −0.5 (2π/8)² e3.
    env.loads(&model, &s, t, &mut loads);
    let a = -0.5 * (std::f64::consts::TAU / 8.0).powi(2);
    assert!((loads.vehicle - E3 * (0.755 * (model.g - a))).norm() < 1e-12);
}

/// SPEC §6 and §8: `E(t) − E(0) = ∫ (thrust_power + drag_power +
/// anchor_power + winch_power + ground_power + damping_power) dt`
/// from the CSV's own columns alone (trapezoid over every row), on a truck
/// (the ground station does work on link 1), a heaving deck and in gusty
/// wind: the worst gap over the run, against the total work done.
#[test]
fn the_energy_balance_closes_from_the_csv_alone() {
    // About 10× the gaps measured (2.8e-7, 5.5e-6, 2.9e-5 of ∫|P| dt): the
    // trapezoid rule's error over 1 ms rows of a controlled, gusty run.
    for (name, bound) in [
        ("truck-taut-n10.toml", 3e-6),
        ("ship-flexible-n5.toml", 6e-5),
        ("wind-taut-n5.toml", 3e-4),
    ] {
        let text = set(&shipped(name), "duration", "4.0");
        let table = csv::Table::parse(&csv_every(&text, 1)).unwrap();
        let col = |c: &str| table.column(c).unwrap();
        let (t, e) = (col("t"), col("energy"));
        // SPEC §8's winch, ground and damper powers are 0 here (a rigid
        // tether of fixed length in the air) and in the sum all the same.
        let powers = [
            col("thrust_power"),
            col("drag_power"),
            col("anchor_power"),
            col("winch_power"),
            col("ground_power"),
            col("damping_power"),
        ];
        let p = |r: &Vec<f64>| powers.iter().map(|&k| r[k]).sum::<f64>();
        let (mut work, mut moved, mut worst) = (0.0, 0.0f64, 0.0f64);
        let mut anchor_work = 0.0f64;
        for w in table.rows.windows(2) {
            let h = w[1][t] - w[0][t];
            work += 0.5 * h * (p(&w[0]) + p(&w[1]));
            let a = |r: &Vec<f64>| powers.iter().map(|&k| r[k].abs()).sum::<f64>();
            moved += 0.5 * h * (a(&w[0]) + a(&w[1]));
            anchor_work += 0.5 * h * (w[0][powers[2]] + w[1][powers[2]]);
            let change = w[1][e] - table.rows[0][e];
            worst = worst.max((change - work).abs());
        }
        let rel = worst / moved;
        println!(
            "{name}: ∫|P| dt = {moved:.3} J, anchor's work {anchor_work:.3} J, worst |ΔE − W| = {worst:.2e} J ({rel:.1e})"
        );
        assert!(moved > 1.0, "{name}: little work was done: {moved}");
        assert!(
            rel < bound,
            "{name}: the balance is off by {rel:e} of the work"
        );
        if name.starts_with("truck") || name.starts_with("ship") {
            // Without the ground station's power the balance would not close.
            assert!(anchor_work.abs() > 1e3 * worst, "{name}: {anchor_work}");
        }
    }
}

/// The cross-flow drag of a link that spins in the wind (the integrand is
/// not a polynomial along it) against a 1000-point midpoint rule done here:
/// the 3-point Gauss rule is close, a 1-point (midpoint) rule is not.
#[test]
fn tether_drag_on_a_spinning_link_is_its_integral() {
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 1, 0.3, 5.0).unwrap();
    let mut s = State::upright(1);
    s.q[0] = V3::new(0.6, 0.0, -0.8);
    s.omega[0] = V3::new(0.3, 1.7, 0.225); // ω·q = 0
    assert!(s.omega[0].dot(&s.q[0]).abs() < 1e-15);
    let wind = V3::new(7.0, 2.0, 0.0);
    let (rho, cd, d, l) = (1.2, 1.1, 0.01, 5.0);
    let mut env = uniform_wind(rho, cd, d, 0.0, wind);
    let mut loads = Default::default();
    env.loads(&model, &s, 0.0, &mut loads);
    let (q, qdot) = (s.q[0], s.omega[0].cross(&s.q[0]));
    let per_length = |xi: f64| {
        let rel = wind - qdot * (xi * l);
        let n = rel - q * q.dot(&rel);
        n * (0.5 * rho * cd * d * n.norm())
    };
    let k = 1000;
    let (mut force, mut moment_arm) = (V3::zeros(), V3::zeros());
    for i in 0..k {
        let xi = (i as f64 + 0.5) / k as f64;
        let f = per_length(xi) * (l / k as f64);
        force += f;
        moment_arm += f * xi;
    }
    let weight = E3 * (0.3 * model.g);
    let gauss = loads.force[0] - weight;
    let one_point = per_length(0.5) * l;
    let (e3p, e1p) = ((gauss - force).norm(), (one_point - force).norm());
    println!(
        "drag {:.4} N: 3-point Gauss off by {e3p:.1e} N, 1-point by {e1p:.1e} N",
        force.norm()
    );
    assert!(
        e1p > 1e-2 * force.norm(),
        "the test needs a curved integrand: {e1p}"
    );
    assert!(e3p < 1e-5 * force.norm(), "{e3p}");
    let gauss_moment = loads.moment[0] - weight * 0.5;
    assert!((gauss_moment - moment_arm).norm() < 1e-5 * moment_arm.norm());
}

/// SPEC §6: the shear measures height from the anchor's mean position, so a
/// heaving deck does not heave the wind profile; a truck's drift carries it.
#[test]
fn shear_is_measured_from_the_anchors_mean_position() {
    let mut env = Environment {
        air_density: 1.2,
        wind: Wind {
            mean: V3::new(6.0, 0.0, 0.0),
            reference_height: 10.0,
            shear_exponent: 0.2,
            gusts: None,
        },
        anchor: Anchor {
            velocity: V3::new(3.0, 0.0, -0.5),
            acceleration: V3::zeros(),
            harmonics: vec![AnchorHarmonic {
                amplitude: V3::new(0.0, 0.0, 0.5),
                period: 8.0,
                phase: 0.0,
            }],
        },
        ..Environment::default()
    };
    // At t = 2 s the deck is 0.5 m down (sin(π/2) = 1, e3 down) and the
    // drift has climbed 1 m: a point 6 m above the inertial origin is 5 m
    // above the datum, whatever the heave.
    let x = V3::new(1.0, 0.0, -6.0);
    let w = env.wind_at(&x, 2.0);
    let expected = 6.0 * (5.0f64 / 10.0).powf(0.2);
    assert!((w.x - expected).abs() < 1e-12, "{} vs {expected}", w.x);
}

/// SPEC §6: the gusts' spectrum is that of the local mean speed at the
/// vehicle (at the height of an upright 5 m tether in a sheared wind given
/// at 10 m), not of the wind at the reference height.
#[test]
fn the_gust_corner_uses_the_local_mean_speed_at_the_vehicle() {
    let text = shipped("wind-taut-n5.toml")
        .replace("reference_height = 5.0", "reference_height = 10.0")
        .replace("shear_exponent = 0.0", "shear_exponent = 0.25");
    let s = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e}"));
    let g = s.environment.wind.gusts.as_ref().expect("gusts");
    let local = 8.0 * 0.5f64.powf(0.25);
    println!(
        "local mean at 5 m: {local:.3} m/s, at 10 m: 8 m/s; gusts carried at {:.3}",
        g.speed
    );
    assert!((g.speed - local).abs() < 1e-12, "{} vs {local}", g.speed);
}
