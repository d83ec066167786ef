//! The panel's Winch section (SPEC §8) driven as the window drives it: the
//! elastic tether switched on restarts the run at a stable step, and the
//! reel in / pay out buttons reach the running drum, which follows within
//! its acceleration limit; the saved file keeps what runs.

mod common;

use common::panel::{harness, send, take_actions};
use common::{shipped, wait_for};
use egui_kittest::kittest::Queryable;
use std::time::Duration;
use tetherquad::app::panel::Action;
use tetherquad::app::physics_thread::{Command, PhysicsThread, Rate, Snapshot};
use tetherquad::physics::scenario::Scenario;

/// The shipped elastic scenario (the last of the menu).
fn slack() -> Scenario {
    let k = tetherquad::app::panel::SHIPPED.len() - 1;
    let s = shipped(k);
    assert!(
        s.cable.is_some(),
        "the last shipped scenario is the elastic one"
    );
    s
}

/// The panel on `sc` with its Winch section open.
fn winch_section(sc: &Scenario) -> egui_kittest::Harness<'static, common::panel::State> {
    let mut h = harness(sc);
    h.run();
    h.get_by_label("Winch").click();
    h.run();
    h
}

/// The restarts the panel asked for since the last look.
fn resets(h: &mut egui_kittest::Harness<'static, common::panel::State>) -> Vec<Scenario> {
    take_actions(h)
        .into_iter()
        .filter_map(|a| match a {
            Action::Physics(Command::Reset(s)) => Some(*s),
            _ => None,
        })
        .collect()
}

#[test]
fn switching_on_the_elastic_tether_restarts_the_run_at_a_stable_step() {
    let sc = shipped(1); // Fig. 3: rigid, dt = 1 ms
    let mut h = winch_section(&sc);
    assert!(
        h.query_by_label("rigid links: the winch pays them out and in, L/n each")
            .is_some()
    );
    h.get_by_label("elastic tether (stretch and slack)").click();
    h.run();
    let resets = resets(&mut h);
    assert_eq!(resets.len(), 1, "one restart");
    let s = &resets[0];
    let cable = s.cable.as_ref().expect("the restarted run is elastic");
    // 1 m segments of 0.06 kg/m at EA = 6e5 N, c_A = 40 N s.
    let stable = cable.elastic.stable_dt(1.0, 0.06);
    assert!(
        s.dt <= stable && s.dt < 1e-3,
        "dt {} for a stable {stable}",
        s.dt
    );
    // The file the panel would save says the same.
    assert_eq!(h.state().0.file.tether.model.as_deref(), Some("elastic"));
}

#[test]
fn uniform_segments_restart_the_run_at_their_shorter_stable_step() {
    let sc = shipped(1); // Fig. 3: rigid, dt = 1 ms
    let mut h = winch_section(&sc);
    h.get_by_label("elastic tether (stretch and slack)").click();
    h.run();
    let lumped_dt = h.state().0.file.simulation.dt;
    take_actions(&mut h);
    h.get_by_label("uniform segments (the paper's rods; restarts)")
        .click();
    h.run();
    let resets = resets(&mut h);
    assert_eq!(resets.len(), 1, "one restart");
    let s = &resets[0];
    let cable = s.cable.as_ref().expect("the restarted run is elastic");
    assert_eq!(
        cable.elastic.mass,
        tetherquad::physics::elastic::MassDistribution::Uniform
    );
    // The zig-zag of uniform 1 m segments (0.06 kg/m, EA = 6e5 N, c_A =
    // 40 N s) needs a step √3 to 3× shorter than lumped ones, and the panel set
    // one below it.
    let stable = cable.elastic.stable_dt(1.0, 0.06);
    assert!(
        s.dt <= stable && stable < lumped_dt,
        "dt {} for a stable {stable} (lumped ran at {lumped_dt})",
        s.dt
    );
    assert_eq!(
        h.state().0.file.tether.mass_distribution.as_deref(),
        Some("uniform")
    );
}

/// Fig. 3's rigid chain with a stopped speed-mode winch in its file.
fn rigid_on_a_drum() -> Scenario {
    let mut file = shipped(1).file.clone();
    assert!(file.tether.model.is_none() && file.environment.is_none());
    file.winch = Some(tetherquad::physics::scenario::WinchSection {
        mode: "speed".into(),
        speed: Some(tetherquad::physics::scenario::SpeedSchedule::Constant(0.0)),
        ..Default::default()
    });
    Scenario::from_file(file).unwrap()
}

#[test]
fn the_reel_buttons_reach_the_rigid_chains_drum() {
    let sc = rigid_on_a_drum();
    assert!(sc.cable.is_none() && sc.reel.is_some());
    let p = PhysicsThread::spawn(sc.clone(), Rate::Factor(1.0)).unwrap();
    p.send(Command::Pause(true));
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Winch").click();
    h.run();
    h.get_by_label("pay out").click();
    h.run();
    send(&p, take_actions(&mut h));
    // dt = 1 ms: from rest at most 5 m/s² (0.5 m/s after 0.1 s); the last
    // 0.25 m/s goes with the drum's lag τ = 50 ms (within 1e-3 after 0.9 s).
    let l0 = sc.model.tether_length();
    let s = reel_speed(&p, 100);
    assert!(
        s.sample.reel_speed > 0.3 && s.sample.reel_speed <= 0.5 + 1e-9,
        "{}",
        s.sample.reel_speed
    );
    let s = reel_speed(&p, 900);
    assert!(
        (s.sample.reel_speed - 1.0).abs() < 1e-3,
        "{}",
        s.sample.reel_speed
    );
    // Paid out: at least the 0.9 s at ≥ 0.5 m/s.
    assert!(s.sample.length > l0 + 0.45, "{} from {l0}", s.sample.length);
    // "stop" brakes the drum within its acceleration limit, never at once
    // (a rigid chain's reel speed cannot jump).
    h.get_by_label("stop").click();
    h.run();
    send(&p, take_actions(&mut h));
    let s = reel_speed(&p, 100);
    assert!(
        s.sample.reel_speed >= 0.5 - 1e-6 && s.sample.reel_speed < 0.8,
        "{}",
        s.sample.reel_speed
    );
    let s = reel_speed(&p, 900);
    assert!(s.sample.reel_speed.abs() < 1e-3, "{}", s.sample.reel_speed);
    p.send(Command::Quit);
    std::thread::sleep(Duration::from_millis(10));
}

#[test]
fn a_winch_the_rigid_chain_refuses_is_not_applied_and_not_shown() {
    // Unequal links: the rigid chain's winch needs L/n each.
    let mut file = shipped(1).file.clone();
    file.tether.length = None;
    file.tether.link_lengths = Some(vec![0.5, 1.0, 1.0, 1.0, 1.5]);
    let sc = Scenario::from_file(file).unwrap();
    assert!(sc.cable.is_none() && sc.file.winch.is_none());
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Winch").click();
    h.run();
    h.get_by_label("winch").click();
    h.run();
    h.get_by_label("speed").click();
    h.run();
    h.run();
    let actions = take_actions(&mut h);
    assert!(
        !actions
            .iter()
            .any(|a| matches!(a, Action::Physics(Command::SetWinch(_)))),
        "nothing sent"
    );
    let panel = &h.state().0;
    assert!(panel.file.winch.is_none(), "the file keeps what runs");
    let m = panel
        .message
        .as_ref()
        .map(|m| m.0.clone())
        .unwrap_or_default();
    assert!(
        m.starts_with("winch not applied: ") && m.contains("equal links"),
        "{m}"
    );
}

fn reel_speed(p: &PhysicsThread, steps: u64) -> Box<Snapshot> {
    let s = wait_for(p, "pause", |s| s.paused);
    for _ in 0..steps {
        p.send(Command::Step);
    }
    let target = s.steps + steps;
    wait_for(p, "the steps", |x| x.steps >= target)
}

#[test]
fn the_reel_buttons_reach_the_running_drum() {
    let sc = slack();
    let p = PhysicsThread::spawn(sc.clone(), Rate::Factor(1.0)).unwrap();
    p.send(Command::Pause(true));
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Winch").click();
    h.run();
    h.get_by_label("pay out").click();
    h.run();
    let actions = take_actions(&mut h);
    assert!(
        actions
            .iter()
            .any(|a| matches!(a, Action::Physics(Command::SetWinch(Some(_))))),
        "pay out sends the winch"
    );
    send(&p, actions);
    // From rest (the file's schedule is at 0 before 1 s) the drum speeds up
    // at most at max_acceleration = 5 m/s²: 0.1 s (400 steps) later it
    // turns at most 0.5 m/s; it takes up the last 0.25 m/s with its lag τ =
    // 50 ms, so 0.5 s after the click it is within 0.25 e^-7 of 1 m/s.
    let s = reel_speed(&p, 400);
    assert!(
        s.sample.reel_speed > 0.3 && s.sample.reel_speed <= 0.5 + 1e-9,
        "{}",
        s.sample.reel_speed
    );
    let s = reel_speed(&p, 1600);
    assert!(
        (s.sample.reel_speed - 1.0).abs() < 1e-3,
        "{}",
        s.sample.reel_speed
    );
    assert!(s.sample.length > sc.model.tether_length() + 0.1);
    h.get_by_label("reel in").click();
    h.run();
    send(&p, take_actions(&mut h));
    let s = reel_speed(&p, 3000);
    assert!(
        (s.sample.reel_speed + 1.0).abs() < 1e-3,
        "{}",
        s.sample.reel_speed
    );
    // The panel shows the drum and would save what runs.
    h.run();
    let saved = Scenario::to_toml(&h.state().0.file);
    assert!(saved.contains("speed = -1.0"), "{saved}");
    p.send(Command::Quit);
    std::thread::sleep(Duration::from_millis(10));
}
