//! The app without a window: the panel (egui_kittest) and the physics thread.

mod common;
use common::{shipped, wait_for};

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::time::Duration;
use tetherquad::app::panel::{Action, Panel, SHIPPED};
use tetherquad::app::physics_thread::{Command, PhysicsThread, Rate};
use tetherquad::physics::controller::Mode;
use tetherquad::physics::scenario::Scenario;

type State = (Panel, Vec<Action>);

fn harness(scenario: &Scenario) -> Harness<'static, State> {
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

#[test]
fn moving_a_gain_slider_changes_the_gain_the_physics_uses() {
    let sc = shipped(0);
    let mut h = harness(&sc);
    h.run();
    h.get_by_role_and_label(Role::Slider, "kq")
        .set_value_accesskit(9.0);
    h.run();
    let cfg = h
        .state()
        .1
        .iter()
        .find_map(|a| match a {
            Action::Physics(Command::SetController(c)) => Some(*c),
            _ => None,
        })
        .expect("an Apply action");
    let Mode::Taut(g) = cfg.mode else {
        panic!("taut expected")
    };
    assert_eq!(g.kq, 9.0);

    let physics = PhysicsThread::spawn(sc, Rate::Max).unwrap();
    physics.send(Command::SetController(cfg));
    let snap = wait_for(
        &physics,
        "the new gain",
        |s| matches!(s.controller.mode, Mode::Taut(g) if g.kq == 9.0),
    );
    assert!(snap.error.is_none());
}

#[test]
fn mode_switch_is_applied_or_refused_with_a_message() {
    // Fig. 2 has n = 1: "flexible" is refused, the run keeps its controller.
    let mut h = harness(&shipped(0));
    h.run();
    h.get_by_label("flexible").click();
    h.run();
    assert!(
        !h.state()
            .1
            .iter()
            .any(|a| matches!(a, Action::Physics(Command::SetController(_)))),
        "flexible with n = 1 must not be applied"
    );
    let (msg, is_err) = h.state().0.message.clone().expect("an error message");
    assert!(is_err && msg.contains("links"), "{msg}");
    // Fig. 5 (n = 5): switching to taut applies live.
    let mut h = harness(&shipped(3));
    h.run();
    h.get_by_label("taut").click();
    h.run();
    assert!(
        h.state()
            .1
            .iter()
            .any(|a| matches!(a, Action::Physics(Command::SetController(c)) if matches!(c.mode, Mode::Taut(_))))
    );
}

#[test]
fn pause_and_single_step() {
    let sc = shipped(0);
    let dt = sc.dt;
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("pause").click();
    h.run();
    assert!(
        h.state()
            .1
            .iter()
            .any(|a| matches!(a, Action::Physics(Command::Pause(true))))
    );
    h.get_by_label("step").click();
    h.run();
    assert!(
        h.state()
            .1
            .iter()
            .any(|a| matches!(a, Action::Physics(Command::Step)))
    );

    let physics = PhysicsThread::spawn(sc, Rate::Factor(1.0)).unwrap();
    physics.send(Command::Pause(true));
    let a = wait_for(&physics, "pause", |s| s.paused);
    std::thread::sleep(Duration::from_millis(50));
    let b = wait_for(&physics, "a paused snapshot", |s| s.paused);
    assert_eq!(a.steps, b.steps, "paused physics must not advance");
    physics.send(Command::Step);
    let c = wait_for(&physics, "one step", |s| s.steps == b.steps + 1);
    assert!((c.sample.t - (b.sample.t + dt)).abs() < 1e-12);
}

#[test]
fn an_invalid_scenario_file_shows_an_error_and_keeps_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, SHIPPED[0].1.replace("mass = 0.755", "mass = -2.0")).unwrap();
    let sc = shipped(0);
    let mut h = harness(&sc);
    h.state_mut().0.open_path = bad.display().to_string();
    h.run();
    h.get_by_label("open").click();
    h.run();
    let (msg, is_err) = h.state().0.message.clone().expect("an error message");
    assert!(
        is_err && msg.contains("[quadrotor] mass") && msg.contains("bad.toml"),
        "{msg}"
    );
    assert!(
        !h.state()
            .1
            .iter()
            .any(|a| matches!(a, Action::Physics(Command::Reset(_)))),
        "the run must be kept"
    );
    assert_eq!(h.state().0.file, sc.file);
}

#[test]
fn saved_scenarios_load_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("saved.toml");
    let mut panel = Panel::new(&shipped(3));
    panel.save_path = path.display().to_string();
    panel.save();
    let back = Scenario::load(&path).unwrap();
    assert_eq!(back.file, shipped(3).file);
}

#[test]
fn window_physics_matches_simulate() {
    let sc = shipped(1);
    let physics = PhysicsThread::spawn(sc.clone(), Rate::Max).unwrap();
    wait_for(&physics, "2 s of simulated time", |s| s.sample.t >= 2.0);
    physics.send(Command::Pause(true));
    let points: Vec<_> = physics.drain_plots().collect();
    assert!(points.len() > 150);
    let mut reference = Vec::new();
    tetherquad::physics::run::run::<anyhow::Error>(&sc, 10, |s| {
        reference.push((s.t, s.x));
        Ok(())
    })
    .unwrap();
    for p in points.iter().filter(|p| p.t <= 2.0) {
        let k = (p.t / 0.01).round() as usize;
        let (t, x) = reference[k];
        assert_eq!(t, p.t);
        assert_eq!(
            [x.x, x.y, x.z],
            p.x,
            "t = {t}: the window's trajectory must equal simulate's"
        );
    }
}

#[test]
fn a_diverging_run_stops_with_a_reason_and_can_reset() {
    let text = SHIPPED[0]
        .1
        .replace("kR = 0.5", "kR = 1.0")
        .replace("kOmega = 0.12", "kOmega = 1.0")
        .replace("eps = 0.2", "eps = 0.05");
    let bad = Scenario::from_toml(&text).unwrap();
    let physics = PhysicsThread::spawn(bad, Rate::Max).unwrap();
    let s = wait_for(&physics, "divergence", |s| s.error.is_some());
    assert!(
        s.paused && s.error.as_deref().unwrap().contains("diverged"),
        "{:?}",
        s.error
    );
    physics.send(Command::Reset(Box::new(shipped(0))));
    let s = wait_for(&physics, "the reset run", |s| {
        s.error.is_none() && s.generation == 1 && s.sample.t > 0.1
    });
    assert!(s.sample.t.is_finite());
}

#[test]
fn a_crashed_physics_thread_is_reported_in_the_panel() {
    let mut h = harness(&shipped(0));
    h.run();
    assert!(h.query_by_label_contains("crashed").is_none());
    h.state_mut().0.physics_failure = Some("index out of bounds".into());
    h.run();
    h.get_by_label_contains("the physics thread crashed: index out of bounds");
}
