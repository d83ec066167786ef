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

#[test]
fn switching_on_the_elastic_tether_restarts_the_run_at_a_stable_step() {
    let sc = shipped(1); // Fig. 3: rigid, dt = 1 ms
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Winch").click();
    h.run();
    assert!(
        h.query_by_label("the winch needs the elastic tether")
            .is_some()
    );
    h.get_by_label("elastic tether (stretch and slack)").click();
    h.run();
    let resets: Vec<Scenario> = take_actions(&mut h)
        .into_iter()
        .filter_map(|a| match a {
            Action::Physics(Command::Reset(s)) => Some(*s),
            _ => None,
        })
        .collect();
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
