//! Unit tests of [`super::Simulation`] (kept apart: sim.rs has one job).

use super::*;
use crate::physics::controller::{AttitudeGains, ControllerConfig, Mode, TautGains};
use crate::physics::trajectory::DirectionTrajectory;

fn taut(tension: f64, attitude: AttitudeGains) -> ControllerConfig {
    let mut c = ControllerConfig::new(
        Mode::Taut(TautGains {
            kq: 4.0,
            kw: 4.0,
            tension,
            trajectory: DirectionTrajectory::FigureEight,
        }),
        ModelKind::Full,
    );
    c.attitude = attitude;
    c
}

fn model(n: usize) -> Model {
    Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap()
}

#[test]
fn a_hook_that_zeroes_the_input_is_the_unforced_run() {
    // Taut controller with its input replaced by zeros, against mode
    // none: the same plant, to rounding (the integrator answers the hook's
    // force on the feedforward's kept factors, ω̇(u_a) + G (0 − u_a), where
    // mode none sweeps with 0 itself).
    let m = model(3);
    let mut s = State::upright(3);
    s.q[0] = V3::new(0.6, 0.0, -0.8);
    let run = |config: ControllerConfig, zero: bool| {
        let controller = Controller::new(config, &m, &s).unwrap();
        let mut sim = Simulation::new(m.clone(), controller, s.clone(), 1e-3);
        let mut calls = 0;
        let mut hook = |_: f64, _: &Model, _: &State, c: &mut ControlOutput| {
            calls += 1;
            if zero {
                c.f = 0.0;
                c.moment = V3::zeros();
                c.u = V3::zeros();
            }
        };
        for _ in 0..200 {
            sim.step_with(&mut hook).unwrap();
        }
        (sim.state, calls)
    };
    let (hooked, calls) = run(taut(10.0, AttitudeGains::default()), true);
    let (none, _) = run(ControllerConfig::new(Mode::None, ModelKind::Full), false);
    assert_eq!(calls, 4 * 200, "one call per RK4 stage");
    let gap = hooked
        .q
        .iter()
        .zip(&none.q)
        .chain(hooked.omega.iter().zip(&none.omega))
        .map(|(a, b)| (a - b).norm())
        .fold((hooked.r - none.r).norm(), f64::max);
    assert!(gap < 1e-12, "{gap:e}");
    let (taut_run, _) = run(taut(10.0, AttitudeGains::default()), false);
    assert_ne!(taut_run, none, "the taut controller does act");
}

#[test]
fn the_pull_set_is_the_pull_reported_until_it_is_let_go() {
    let m = model(2);
    let s = State::upright(2);
    let c = ControllerConfig::new(Mode::None, ModelKind::Simplified);
    let mut sim = Simulation::new(m.clone(), Controller::new(c, &m, &s).unwrap(), s, 1e-3);
    assert_eq!(sim.pull(), None);
    let p = Pull {
        link: 1,
        arm: 0.5,
        target: V3::new(1.0, 0.0, -2.0),
        stiffness: 50.0,
        damping: 2.0,
    };
    sim.set_pull(Some(p));
    assert_eq!(sim.pull(), Some(p));
    sim.set_pull(None);
    assert_eq!(sim.pull(), None);
}

#[test]
fn a_disturbance_is_the_same_force_added_to_the_thrust_until_it_ends() {
    // The impulse button's force F for 10.5 ms against the same F added
    // by a hook to u at every stage before 10.5 ms: the same bits. The
    // step from 10 ms has stages at 10, 10.5, 10.5 and 11 ms: the two at
    // 10.5 ms are past the end (t < until).
    let m = model(3);
    let mut s = State::upright(3);
    s.q[0] = V3::new(0.6, 0.0, -0.8);
    let f = V3::new(3.0, -1.0, 2.0);
    let until = 0.0105;
    let run = |disturbed: bool| {
        let c = ControllerConfig::new(Mode::None, ModelKind::Full);
        let controller = Controller::new(c, &m, &s).unwrap();
        let mut sim = Simulation::new(m.clone(), controller, s.clone(), 1e-3);
        if disturbed {
            sim.disturb(f, until);
        }
        let mut hook = |t: f64, _: &Model, _: &State, c: &mut ControlOutput| {
            if !disturbed && t < until {
                c.u += f;
            }
        };
        for _ in 0..20 {
            sim.step_with(&mut hook).unwrap();
        }
        sim.state
    };
    let (pushed, by_hand) = (run(true), run(false));
    assert_eq!(pushed, by_hand);
    let c = ControllerConfig::new(Mode::None, ModelKind::Full);
    let mut free = Simulation::new(
        m.clone(),
        Controller::new(c, &m, &s).unwrap(),
        s.clone(),
        1e-3,
    );
    for _ in 0..20 {
        free.step().unwrap();
    }
    assert_ne!(free.state, pushed, "the disturbance does act");
}

#[test]
fn a_new_step_keeps_time_going_on() {
    let m = model(2);
    let s = State::upright(2);
    let c = ControllerConfig::new(Mode::None, ModelKind::Simplified);
    let controller = Controller::new(c, &m, &s).unwrap();
    let mut sim = Simulation::new(m, controller, s, 1e-3);
    for _ in 0..10 {
        sim.step().unwrap();
    }
    assert_eq!(sim.t, 10.0 * 1e-3);
    sim.set_dt(2.5e-4);
    for _ in 0..4 {
        sim.step().unwrap();
    }
    assert!((sim.t - 0.011).abs() < 1e-15, "{}", sim.t);
    assert_eq!(sim.steps, 14);
}
