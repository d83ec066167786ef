//! The panel as a researcher meets it (issue 21): it shows the controller
//! that runs, its number fields apply on Enter, its status keeps its width,
//! every control explains itself, and the keys and the help overlay work.

mod common;

use common::panel::*;
use common::shipped;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use std::time::Duration;
use tetherquad::app::panel::{Action, Panel};
use tetherquad::app::physics_thread::{Command, Snapshot};
use tetherquad::physics::scenario::Scenario;

/// Issue 21, item 2: T_d 10 → 20 at 1 s, scrub back to 0.5 s, "resume
/// here": the branch runs at 10 N and the panel says so (and saves it);
/// pinned, a kq change runs as a ghost at the T_d that runs; unpinned, the
/// panel shows the live run's gains again.
#[test]
fn the_panel_shows_the_controller_that_runs_after_scrub_resume_pin_and_unpin() {
    let sc = shipped(1);
    let (physics, _) = paused_physics(&sc);
    run_to(&physics, 1.0);
    let mut h = live_harness(&sc, physics);
    frames_until(&mut h, "a snapshot", |s| s.2.is_some());
    h.get_by_role_and_label(Role::Slider, "T_d, N")
        .set_value_accesskit(20.0);
    frames_until(&mut h, "T_d = 20 runs", |s| {
        s.2.as_ref()
            .is_some_and(|s| taut(&s.controller).tension == 20.0)
    });
    assert_eq!(panel_taut(&h.state().0).1, 20.0);
    run_to(&h.state().1, 2.0);
    h.state().1.send(Command::Scrub(0.5));
    frames_until(&mut h, "the scrubbed instant", |s| {
        s.2.as_ref()
            .is_some_and(|s| s.timeline.and_then(|i| i.shown) == Some(0.5))
    });
    // While scrubbed, the panel shows what ran then.
    assert_eq!(panel_taut(&h.state().0), (4.0, 10.0));
    h.state().1.send(Command::ResumeHere);
    h.state().1.send(Command::Pause(true));
    frames_until(&mut h, "the branch", |s| {
        s.2.as_ref()
            .is_some_and(|s| s.branched_from == Some(0.5) && s.paused)
    });
    let snap = h.state().2.clone().unwrap();
    assert_eq!(taut(&snap.controller).tension, 10.0, "the branch runs 10 N");
    assert_eq!(
        panel_taut(&h.state().0),
        (4.0, 10.0),
        "and the panel shows it"
    );
    // Save writes what runs.
    let saved = Scenario::from_toml(&toml::to_string(&h.state().0.file).unwrap()).unwrap();
    assert_eq!(saved.controller, snap.controller);
    // Pinned: a kq change starts a ghost at the T_d that runs.
    h.state().1.send(Command::Pin(true));
    frames_until(&mut h, "pinned", |s| s.0.pinned);
    h.get_by_role_and_label(Role::Slider, "kq")
        .set_value_accesskit(9.0);
    frames_until(&mut h, "the ghost", |s| {
        s.2.as_ref().and_then(|s| s.ghost.as_ref()).is_some()
    });
    let ghost = h.state().2.as_ref().unwrap().ghost.clone().unwrap();
    assert_eq!(
        (taut(&ghost.controller).kq, taut(&ghost.controller).tension),
        (9.0, 10.0)
    );
    assert_eq!(
        panel_taut(&h.state().0),
        (9.0, 10.0),
        "the gains being tried"
    );
    let live = h.state().2.as_ref().unwrap().controller;
    assert_eq!(taut(&live).kq, 4.0, "the live run keeps its gains");
    // Unpinned: back to the live run's gains.
    h.state().1.send(Command::Pin(false));
    frames_until(&mut h, "unpinned", |s| {
        s.2.as_ref().is_some_and(|s| !s.pinned && s.ghost.is_none())
    });
    frames_until(&mut h, "the live gains shown", |s| {
        panel_taut(&s.0) == (4.0, 10.0)
    });
}

/// Issue 21, item 4: typing "20" into the links field restarts once, with
/// 20 links, on Enter — not with n = 2 at the first keystroke.
#[test]
fn a_typed_link_count_applies_on_enter_not_per_keystroke() {
    let sc = shipped(1);
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Tether").click();
    h.run();
    let rail = h.get_by_role_and_label(Role::Slider, "links n").rect();
    h.get_all_by_role(Role::SpinButton)
        .find(|n| (n.rect().center().y - rail.center().y).abs() < rail.height())
        .expect("the links slider's number field")
        .click();
    h.run();
    h.run();
    for key in ["2", "0"] {
        h.event(egui::Event::Text(key.into()));
        h.run();
        let actions = take_actions(&mut h);
        assert!(actions.is_empty(), "typing {key} applied: {actions:?}");
    }
    h.key_press(egui::Key::Enter);
    h.run();
    let actions = take_actions(&mut h);
    let resets: Vec<usize> = actions
        .iter()
        .filter_map(|a| match a {
            Action::Physics(Command::Reset(s)) => Some(s.model.n()),
            _ => None,
        })
        .collect();
    assert_eq!(resets, [20], "{actions:?}");
}

/// Issue 21, item 4: a diverged run's huge numbers neither print 90 digits
/// nor widen the control panel.
#[test]
fn huge_status_numbers_keep_their_width_and_the_panels() {
    use tetherquad::app::panel::bounded;
    assert_eq!(bounded(1.23456e90, 3), "1.23e90");
    assert_eq!(bounded(-2.5e-7, 3), "-2.50e-7");
    assert_eq!(bounded(12.3456, 3), "12.346");
    assert_eq!(bounded(0.0, 2), "0.00");
    assert_eq!(bounded(f64::NAN, 2), "NaN");
    let sc = shipped(1);
    let (physics, mut s) = paused_physics(&sc);
    drop(physics);
    s.sample.tension = 1.234e90;
    s.sample.t = 123456789.0;
    s.measured_rate = 3.0e200;
    s.error = Some("diverged: the state is not finite at t = 0.001 s".into());
    let widths = |snap: Box<Snapshot>| {
        let mut panel = Panel::new(&sc);
        let mut rects = None;
        let mut h = Harness::builder()
            .with_size(egui::vec2(1280.0, 800.0))
            .build_ui(|ui| {
                let r = tetherquad::app::window::side_panels(
                    ui,
                    |ui| {
                        panel.ui(ui, Some(&snap), 16.0);
                    },
                    |_| {},
                );
                rects = Some(r[0].rect.width());
            });
        h.run();
        drop(h);
        rects.unwrap()
    };
    let huge = widths(s.clone());
    s.sample.tension = 10.0;
    s.sample.t = 1.0;
    s.measured_rate = 1.0;
    let normal = widths(s);
    assert!(
        (huge - normal).abs() < 1.0,
        "the panel is {huge} px wide with huge numbers, {normal} px without"
    );
}

/// Opens every collapsed section of the panel.
fn open_all(h: &mut Harness<'static, State>) {
    for section in ["Tether", "Disturbance", "Environment", "View"] {
        h.get_by_label(section).click();
        h.run();
    }
}

/// Every control of the panel (in each controller mode, every section open)
/// has a tooltip: the labels of its sliders, buttons, check boxes and
/// menus all have one in `help::tip`, and resting the pointer on one shows
/// that text.
#[test]
fn every_control_of_the_panel_has_a_tooltip() {
    use tetherquad::app::help::tip;
    let mut missing = Vec::new();
    let mut seen = 0;
    // Fig. 3 (taut), Fig. 5 (flexible), and open loop through its button.
    for (k, mode) in [
        (1, None),
        (3, None),
        (1, Some("open-loop")),
        (1, Some("none")),
    ] {
        let sc = shipped(k);
        let mut h = harness(&sc);
        h.run();
        open_all(&mut h);
        if let Some(m) = mode {
            h.get_by_label(m).click();
            h.run();
        }
        // A wind for the gust controls.
        h.get_by_label("Dryden gusts").click();
        h.run();
        for role in [Role::Slider, Role::Button, Role::CheckBox, Role::ComboBox] {
            for n in h.get_all_by_role(role) {
                let Some(label) = n.accesskit_node().label() else {
                    continue;
                };
                // The section headers are not controls.
                if [
                    "Record",
                    "Scenario",
                    "Controller",
                    "Tether",
                    "Disturbance",
                    "Environment",
                    "View",
                ]
                .contains(&label.as_str())
                {
                    continue;
                }
                seen += 1;
                if tip(&label).is_none() {
                    missing.push(label);
                }
            }
        }
    }
    missing.sort();
    missing.dedup();
    assert!(
        missing.is_empty(),
        "controls without a tooltip: {missing:?}"
    );
    assert!(seen > 150, "only {seen} controls seen");
    // Resting on a control shows its text.
    let sc = shipped(3);
    let mut h = harness(&sc);
    h.run();
    h.get_by_role_and_label(Role::Slider, "lqr_q").hover();
    for _ in 0..40 {
        h.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    let want = tip("lqr_q").unwrap();
    assert!(
        h.query_by_label(want).is_some(),
        "hovering lqr_q shows no tooltip \"{want}\""
    );
}

/// space pauses and resumes, s steps while paused, r resets, h (or F1)
/// opens the help that lists them and Esc closes it; none of it while a
/// text field has the keyboard.
#[test]
fn the_keys_pause_step_reset_and_open_the_help() {
    let sc = shipped(1);
    let mut h = harness(&sc);
    h.run();
    let names = |a: &[Action]| -> Vec<String> {
        a.iter()
            .map(|a| match a {
                Action::Physics(Command::Pause(p)) => format!("pause {p}"),
                Action::Physics(Command::Step) => "step".into(),
                Action::Physics(Command::Reset(_)) => "reset".into(),
                other => format!("{other:?}"),
            })
            .collect()
    };
    h.key_press(egui::Key::S);
    h.run();
    assert!(take_actions(&mut h).is_empty(), "s steps only while paused");
    h.key_press(egui::Key::Space);
    h.run();
    assert_eq!(names(&take_actions(&mut h)), ["pause true"]);
    h.key_press(egui::Key::S);
    h.run();
    assert_eq!(names(&take_actions(&mut h)), ["step"]);
    h.key_press(egui::Key::R);
    h.run();
    assert_eq!(names(&take_actions(&mut h)), ["reset"]);
    h.key_press(egui::Key::Space);
    h.run();
    assert_eq!(names(&take_actions(&mut h)), ["pause false"]);
    assert!(h.query_by_label("help: keys and mouse").is_none());
    for open in [egui::Key::H, egui::Key::F1] {
        h.key_press(open);
        h.run();
        assert!(
            h.query_by_label("help: keys and mouse").is_some(),
            "{open:?}"
        );
        for (key, what) in tetherquad::app::help::SHORTCUTS {
            assert!(h.query_by_label(key).is_some() && h.query_by_label(what).is_some());
        }
        h.key_press(egui::Key::Escape);
        h.run();
        h.run();
        assert!(
            h.query_by_label("help: keys and mouse").is_none(),
            "Esc closes it"
        );
    }
    // Typing into the save path: the keys are text, not shortcuts.
    h.get_by_label("save as").click();
    h.run();
    h.event(egui::Event::Text("rs ".into()));
    h.key_press(egui::Key::Space);
    h.key_press(egui::Key::S);
    h.run();
    assert!(take_actions(&mut h).is_empty());
}

/// The status block and its messages do not scroll with the controls, and a
/// message does not move the controls.
#[test]
fn a_message_does_not_move_the_controls() {
    let sc = shipped(1);
    let (physics, s) = paused_physics(&sc);
    drop(physics);
    let y_of_pause = |snap: Box<Snapshot>, message: Option<&str>| {
        let mut panel = Panel::new(&sc);
        panel.message = message.map(|m| (m.to_string(), true));
        let mut h = Harness::builder()
            .with_size(egui::vec2(320.0, 900.0))
            .build_ui_state(
                move |ui, p: &mut Panel| {
                    p.ui(ui, Some(&snap), 16.0);
                },
                panel,
            );
        h.run();
        h.get_by_label("resume").rect().min.y
    };
    let quiet = y_of_pause(s.clone(), None);
    let long = "not applied: ".to_string() + &"a long reason ".repeat(30);
    let loud = y_of_pause(s.clone(), Some(&long));
    assert_eq!(quiet, loud, "a message moved the controls");
    let mut stopped = s;
    stopped.error =
        Some("simulation diverged at t = 0.0040 s: the body rate reached 2.3e4 rad/s".into());
    assert_eq!(quiet, y_of_pause(stopped, Some("and a message")));
}

/// Every control of the Environment section moved, then "save scenario"
/// and a load of that file: the loaded environment is, field for field, the
/// one the panel last sent the physics, and the one these keys give in a
/// hand-written file.
#[test]
fn environment_edits_save_and_load_back_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("env.toml");
    let sc = shipped(1);
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Environment").click();
    h.run();
    for (label, v) in [
        ("wind speed, m/s", 6.0),
        ("wind blows toward, °", 90.0),
        ("shear exponent α", 0.2),
        ("tether diameter, mm (0: no drag)", 3.0),
        ("vehicle C_d A, m²", 0.02),
    ] {
        h.get_by_role_and_label(Role::Slider, label)
            .set_value_accesskit(v);
        h.run();
    }
    h.get_by_label("Dryden gusts").click();
    h.run();
    h.get_by_role_and_label(Role::Slider, "gust σ, m/s")
        .set_value_accesskit(1.5);
    h.run();
    h.get_by_label("ground station").click();
    h.run();
    h.get_by_label("ship heave ±0.5 m / 8 s").click();
    h.run();
    let sent = take_actions(&mut h)
        .into_iter()
        .filter_map(|a| match a {
            Action::Physics(Command::SetEnvironment(e)) => Some(*e),
            _ => None,
        })
        .next_back()
        .expect("the panel sent an environment");
    h.state_mut().0.save_path = path.display().to_string();
    h.get_by_label("save scenario").click();
    h.run();
    let (msg, err) = h.state().0.message.clone().unwrap();
    assert!(!err, "{msg}");
    let back = Scenario::load(&path).unwrap();
    assert_eq!(back.environment, sent, "saved and loaded back");
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("length = 5.0\n", "length = 5.0\ndiameter = 0.003\n")
    .replace("[quadrotor]\n", "[quadrotor]\ndrag_area = 0.02\n")
        + "\n[environment.wind]\nspeed = 6.0\ndirection = [6.123233995736766e-17, 1.0, 0.0]\nshear_exponent = 0.2\nturbulence = \"dryden\"\nintensity = 1.5\n[anchor]\n[[anchor.harmonic]]\namplitude = [0.0, 0.0, 0.5]\nperiod = 8.0\n";
    let by_hand = Scenario::from_toml(&text).unwrap().environment;
    assert_eq!(back.environment, by_hand, "the keys a user would write");
}

/// The saved TOML keeps the shipped files' layout: their tables in their
/// order, every array on one line; and it loads back to the same file.
#[test]
fn a_saved_scenario_keeps_the_shipped_layout() {
    for (name, text) in tetherquad::app::panel::SHIPPED {
        let sc = Scenario::from_toml(text).unwrap();
        let saved = Scenario::to_toml(&sc.file);
        let headers = |t: &str| -> Vec<String> {
            t.lines()
                .filter(|l| l.starts_with('['))
                .map(|l| l.trim().to_string())
                .collect()
        };
        assert_eq!(headers(&saved), headers(text), "{name}");
        for l in saved.lines().filter(|l| l.contains("= [")) {
            let (open, close) = (l.matches('[').count(), l.matches(']').count());
            assert_eq!(open, close, "{name}: an array over several lines: {l}");
        }
        assert!(
            saved.contains("inertia = [0.0043, 0.0043, 0.0103]"),
            "{name}:\n{saved}"
        );
        assert_eq!(Scenario::from_toml(&saved).unwrap().file, sc.file, "{name}");
    }
}
