//! The panel and the physics thread driven as the window drives them
//! (egui_kittest harnesses), for the test binaries of the app.
#![allow(dead_code)]

use super::wait_for;
use egui_kittest::Harness;
use std::time::Duration;
use tetherquad::app::panel::{Action, Panel};
use tetherquad::app::physics_thread::{Command, PhysicsThread, PlotPoint, Rate, Snapshot};
use tetherquad::app::window::dispatch;
use tetherquad::physics::controller::{ControllerConfig, Mode};
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::Simulation;

pub type State = (Panel, Vec<Action>);

pub fn harness(scenario: &Scenario) -> Harness<'static, State> {
    Harness::builder()
        .with_size(egui::vec2(360.0, 1400.0))
        .build_ui_state(
            |ui, state: &mut State| {
                let a = state.0.ui(ui, None, 16.0);
                state.1.extend(a);
            },
            (Panel::new(scenario), Vec::new()),
        )
}

/// The actions the panel produced since the last call.
pub fn take_actions(h: &mut Harness<'static, State>) -> Vec<Action> {
    std::mem::take(&mut h.state_mut().1)
}

/// Hands the actions to the physics thread the way the window does.
pub fn send(physics: &PhysicsThread, actions: Vec<Action>) {
    dispatch(actions, physics, |_| {}, || {});
}

/// A physics thread paused near t = 0 (it starts at 1×, so it has taken a
/// few steps at most), and its paused snapshot.
pub fn paused_physics(sc: &Scenario) -> (PhysicsThread, Box<Snapshot>) {
    let p = PhysicsThread::spawn(sc.clone(), Rate::Factor(1.0)).unwrap();
    p.send(Command::Pause(true));
    let s = wait_for(&p, "pause", |s| s.paused);
    (p, s)
}

/// Steps the paused physics (one `Step` command a step, so nothing races
/// the clock) up to the first step at or past `t_end`; returns the plot
/// points of the way and the paused snapshot there. The shipped scenarios
/// step at dt = 1 ms.
pub fn run_to(p: &PhysicsThread, t_end: f64) -> (Vec<PlotPoint>, Box<Snapshot>) {
    const DT: f64 = 1e-3;
    p.send(Command::Pause(true));
    let s = wait_for(p, "pause", |s| s.paused);
    let target = (t_end / DT - 1e-6).ceil() as u64;
    for _ in s.steps..target {
        p.send(Command::Step);
    }
    let start = std::time::Instant::now();
    let mut points = Vec::new();
    loop {
        points.extend(p.drain_plots());
        if let Some(s) = p.take_snapshot() {
            assert!(s.error.is_none(), "{:?}", s.error);
            if s.steps >= target {
                assert!((s.sample.t - s.steps as f64 * DT).abs() < 1e-9);
                std::thread::sleep(Duration::from_millis(20));
                points.extend(p.drain_plots());
                return (points, s);
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "timed out at {t_end} s"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// The plot point at time `t` (a multiple of the plot interval).
pub fn at(points: &[PlotPoint], t: f64) -> PlotPoint {
    *points
        .iter()
        .find(|p| (p.t - t).abs() < 1e-9)
        .unwrap_or_else(|| {
            let ts: Vec<f64> = points.iter().map(|p| p.t).collect();
            panic!(
                "no plot point at {t}: {} points, first {:?}, last {:?}",
                ts.len(),
                ts.first(),
                ts.last()
            )
        })
}

/// `steps` steps of the scenario, outside the app.
pub fn simulation_after(sc: &Scenario, steps: u64) -> Simulation {
    let mut sim = Simulation::from_scenario(sc).unwrap();
    while sim.steps < steps {
        sim.step().unwrap();
    }
    sim
}

/// The taut controller's gains in a config.
pub fn taut(c: &ControllerConfig) -> tetherquad::physics::controller::TautGains {
    match c.mode {
        Mode::Taut(g) => g,
        m => panic!("taut expected, got {m:?}"),
    }
}

/// The window in miniature: the panel drawn each frame with the newest
/// snapshot, its actions dispatched to the physics thread.
pub type Live = (Panel, PhysicsThread, Option<Box<Snapshot>>);

pub fn live_harness(sc: &Scenario, physics: PhysicsThread) -> Harness<'static, Live> {
    Harness::builder()
        .with_size(egui::vec2(360.0, 1400.0))
        .build_ui_state(
            |ui, state: &mut Live| {
                if let Some(s) = state.1.take_snapshot() {
                    state.2 = Some(s);
                }
                tetherquad::app::window::pull_failure(&mut state.0, &state.1);
                let actions = state.0.ui(ui, state.2.as_deref(), 16.0);
                dispatch(actions, &state.1, |_| {}, || {});
            },
            (Panel::new(sc), physics, None),
        )
}

/// Runs frames until `pred` holds for the panel and the newest snapshot.
pub fn frames_until(h: &mut Harness<'static, Live>, what: &str, pred: impl Fn(&Live) -> bool) {
    let start = std::time::Instant::now();
    loop {
        h.run();
        if pred(h.state()) {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "timed out: {what}"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

pub fn panel_taut(p: &Panel) -> (f64, f64) {
    let t = p.file.controller.taut.as_ref().unwrap();
    (t.kq, t.tension)
}
