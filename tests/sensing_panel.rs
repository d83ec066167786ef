//! The panel's "Sensors & rotors" section (SPEC §9) driven as the window
//! drives it: switching each on reaches the running simulation, whose
//! samples then carry the rotor speeds and the measurement error, and the
//! file the panel would save says what runs.

mod common;

use common::panel::{harness, send, take_actions};
use common::{shipped, wait_for};
use egui_kittest::kittest::Queryable;
use tetherquad::app::panel::Action;
use tetherquad::app::physics_thread::{Command, PhysicsThread, Rate};

#[test]
fn sensors_and_rotors_switched_on_in_the_panel_run_live() {
    let sc = shipped(3); // Fig. 5
    let p = PhysicsThread::spawn(sc.clone(), Rate::Factor(1.0)).unwrap();
    p.send(Command::Pause(true));
    let before = wait_for(&p, "pause", |s| s.paused);
    assert!(before.sample.rotor_speed.is_empty() && before.sample.measurement_error.is_none());
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Sensors & rotors").click();
    h.run();
    h.get_by_label("measured states (beyond the paper)").click();
    h.run();
    h.get_by_label("rotors that lag (beyond the paper)").click();
    h.run();
    let actions = take_actions(&mut h);
    let sensing: Vec<_> = actions
        .iter()
        .filter_map(|a| match a {
            Action::Physics(Command::SetSensing { sensors, rotors }) => Some((*sensors, *rotors)),
            _ => None,
        })
        .collect();
    assert_eq!(sensing.len(), 2, "{actions:?}");
    let (sensors, rotors) = sensing[1];
    let s = sensors.expect("sensors on");
    assert_eq!((s.link_noise, s.attitude_noise), (0.002, 0.002));
    let r = rotors.expect("rotors on");
    assert_eq!((r.arm, r.time_constant, r.max_speed), (0.17, 0.02, 1200.0));
    // The file the panel would save has both.
    let file = &h.state().0.file;
    assert!(file.sensors.is_some() && file.quadrotor.rotors.is_some());
    // Live: the next samples carry the rotors' speeds and what the
    // controller saw against the truth.
    send(&p, actions);
    let target = before.steps + 20;
    for _ in 0..20 {
        p.send(Command::Step);
    }
    let after = wait_for(&p, "the steps", |x| x.steps >= target);
    assert_eq!(after.sample.rotor_speed.len(), 4);
    assert!(
        after
            .sample
            .rotor_speed
            .iter()
            .all(|w| *w > 100.0 && *w < 1200.0),
        "{:?}",
        after.sample.rotor_speed
    );
    let [ex, er] = after.sample.measurement_error.expect("sensors report");
    assert!(ex > 0.0 && er > 0.0, "{ex} {er}");
}

#[test]
fn a_waypoint_added_from_the_view_is_flown() {
    // Fig. 3 (taut): a waypoint 40° from the vertical towards e2 added at
    // the start. The path starts from the law's q_d now and reaches the
    // waypoint 4 s later, where the running law's q_d is its direction.
    let sc = shipped(1);
    let (p, s0) = common::panel::paused_physics(&sc);
    let mut h = harness(&sc);
    h.run();
    let a = 40f64.to_radians();
    let w = tetherquad::physics::so3::V3::new(0.0, a.sin(), -a.cos()) * 5.0;
    let start = s0.sample.control.q_d.unwrap();
    let actions = h.state_mut().0.add_waypoint(w, start, s0.sample.t);
    let Some(Action::Physics(Command::SetReference(Some(r)))) = actions.first() else {
        panic!("{actions:?}")
    };
    let got = r.direction_at(s0.sample.t + 4.0).unwrap().q;
    assert!((got - w.normalize()).norm() < 1e-12, "{got:?}");
    assert!((r.direction_at(s0.sample.t).unwrap().q - start.normalize()).norm() < 1e-12);
    // The file the panel would save has the two waypoints.
    let file = &h.state().0.file;
    assert_eq!(
        file.reference
            .as_ref()
            .and_then(|r| r.points.as_ref())
            .map(Vec::len),
        Some(2)
    );
    send(&p, actions);
    let (_, s) = common::panel::run_to(&p, s0.sample.t + 4.0 + 0.01);
    let q_d = s.sample.control.q_d.unwrap();
    assert!((q_d - w.normalize()).norm() < 1e-6, "q_d {q_d:?}");
}
