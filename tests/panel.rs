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
                    "Winch",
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

/// The View section's picture toggles (SPEC §10) are what the frames use
/// (`panel.view`), go into `[view]` on "save scenario" and come back on
/// load; a file's `[view]` sets them.
#[test]
fn view_toggles_save_into_view_and_load_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("view.toml");
    let sc = shipped(1);
    let mut h = harness(&sc);
    h.run();
    assert!(h.state().0.view.shadows && h.state().0.view.vehicle_scale == 1.0);
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("shadows").click();
    h.run();
    h.get_by_label("3×").click();
    h.run();
    h.get_by_label("scale bar").click();
    h.run();
    let v = h.state().0.view.clone();
    assert!(!v.shadows && !v.scale_bar && v.gizmo && v.vehicle_scale == 3.0);
    h.state_mut().0.save_path = path.display().to_string();
    h.get_by_label("save scenario").click();
    h.run();
    let (msg, err) = h.state().0.message.clone().unwrap();
    assert!(!err, "{msg}");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("[view]"), "{text}");
    let back = Scenario::load(&path).unwrap();
    assert_eq!(
        back.view,
        tetherquad::physics::scenario::ViewConfig {
            shadows: false,
            vehicle_scale: 3.0,
            axes: true,
            scale_bar: false,
        }
    );
    // A file with another [view]: loading it sets the toggles.
    let other = text.replace("vehicle_scale = 3.0", "vehicle_scale = 10.0");
    let mut out = Vec::new();
    h.state_mut().0.load(&other, "other.toml", &mut out);
    assert_eq!(h.state().0.view.vehicle_scale, 10.0);
    assert!(!h.state().0.view.shadows);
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

/// What the 3D view's harness holds: the camera, the grab, the snapshot,
/// the view and the last pull asked for.
type ViewState = (
    tetherquad::app::camera::OrbitCamera,
    Option<tetherquad::app::pick::Grab>,
    Box<Snapshot>,
    tetherquad::view::ScenarioView,
    Vec<Option<tetherquad::physics::sim::Pull>>,
);

/// Ctrl+drag on the tether, as a gesture through egui: the press on link
/// 3's far end grabs that link there, the drag moves the spring's target
/// with the pointer, the release lets go; a plain drag orbits the camera
/// and grabs nothing.
#[test]
fn ctrl_drag_pulls_the_tether_and_a_plain_drag_orbits() {
    use tetherquad::app::camera::OrbitCamera;
    use tetherquad::render::renderer::SceneRenderer;
    let sc = shipped(1);
    let (physics, snap) = paused_physics(&sc);
    drop(physics);
    let view = tetherquad::view::ScenarioView::new(&sc);
    let size = egui::vec2(600.0, 500.0);
    let camera = OrbitCamera::new(view.default_camera_for(size.x / size.y));
    let mut h = Harness::builder().with_size(size).build_ui_state(
        |ui, s: &mut ViewState| {
            egui::CentralPanel::no_frame().show(ui, |ui| {
                let r = tetherquad::app::view_input::view_ui(
                    ui,
                    &mut s.0,
                    &mut s.1,
                    Some(&s.2),
                    &s.3,
                    &tetherquad::view::ViewOptions::default(),
                    false,
                );
                if let Some(p) = r.pull {
                    s.4.push(p);
                }
            });
        },
        (camera, None, snap.clone(), view, Vec::new()),
    );
    h.run();
    // Where link 3's far end is on screen (the view is drawn relative to
    // the ground station, at the origin here).
    let end = snap.sample.link_ends[2];
    let p = glam::Vec3::new(end.x as f32, end.y as f32, end.z as f32);
    let mut scene = tetherquad::render::scene::Scene::empty(tetherquad::view::UP);
    scene.camera = h.state().0.camera();
    let ndc = SceneRenderer::view_proj(&scene, size.x / size.y).project_point3(p);
    let at = egui::pos2((ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y);
    let ctrl = egui::Modifiers::CTRL;
    let press = |h: &mut Harness<'static, ViewState>,
                 pos: egui::Pos2,
                 pressed: bool,
                 m: egui::Modifiers| {
        h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: m,
        });
    };
    // Ctrl held from here to the release (kittest's own event for it).
    h.event(egui::Event::ModifiersChanged(ctrl));
    h.event(egui::Event::PointerMoved(at));
    h.run();
    press(&mut h, at, true, ctrl);
    h.run();
    let to = at + egui::vec2(40.0, -30.0);
    for k in 1..=8 {
        h.event(egui::Event::PointerMoved(at + (to - at) * (k as f32 / 8.0)));
        h.run();
    }
    let grab = h.state().1.expect("Ctrl+press on a link end grabs it");
    assert_eq!(grab.link, 2, "{grab:?}");
    let pulls: Vec<_> = h.state().4.iter().flatten().copied().collect();
    assert!(!pulls.is_empty(), "the drag asks for a pull");
    let last = pulls.last().unwrap();
    assert_eq!(last.link, 2);
    // The target follows the pointer: it projects back onto the pointer.
    let t = glam::Vec3::new(
        last.target.x as f32,
        last.target.y as f32,
        last.target.z as f32,
    );
    let ndc = SceneRenderer::view_proj(&scene, size.x / size.y).project_point3(t);
    let seen = egui::pos2((ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y);
    // (egui reports the pointer of the last event it saw: within a step of 6 px.)
    assert!(
        (seen - to).length() < 6.0,
        "target at {seen:?}, pointer at {to:?}"
    );
    press(&mut h, to, false, ctrl);
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    h.run();
    h.run();
    assert_eq!(h.state().4.last(), Some(&None), "the release lets go");
    assert!(h.state().1.is_none());
    // A plain drag: the camera orbits, nothing is grabbed.
    let before = h.state().0.camera().eye;
    h.state_mut().4.clear();
    h.event(egui::Event::PointerMoved(at));
    press(&mut h, at, true, egui::Modifiers::NONE);
    h.run();
    for k in 1..=8 {
        h.event(egui::Event::PointerMoved(
            at + egui::vec2(10.0 * k as f32, 0.0),
        ));
        h.run();
    }
    press(
        &mut h,
        at + egui::vec2(80.0, 0.0),
        false,
        egui::Modifiers::NONE,
    );
    h.run();
    assert!(h.state().1.is_none() && h.state().4.iter().all(|p| p.is_none()));
    for _ in 0..30 {
        h.state_mut().0.update(0.05);
    }
    assert!(
        (h.state().0.camera().eye - before).length() > 0.1,
        "the camera orbited"
    );
}

/// SPEC §9's integral action in the Controller section: the LQI weight
/// shows only with `integral > 0`, as the file says; switched off, the
/// controller that runs has its default weight and the file drops the key;
/// `integral` back to 0 drops it too (a file with it alone is refused).
#[test]
fn the_lqi_weight_follows_the_integral_action() {
    use tetherquad::physics::controller::Mode;
    let k = tetherquad::app::panel::SHIPPED
        .iter()
        .position(|(_, text)| text.contains("lqr_integral = 30.0"))
        .expect("wind-integral-n5 is shipped");
    let mut h = harness(&shipped(k));
    h.run();
    let label = "LQI weight of ∫e_x (lqr_integral)";
    assert!(h.query_by_label(label).is_some());
    let flexible =
        |h: &Harness<'static, State>| h.state().0.file.controller.flexible.clone().unwrap();
    assert_eq!(flexible(&h).lqr_integral, Some(30.0));
    h.get_by_role_and_label(Role::Slider, "lqr_integral")
        .set_value_accesskit(12.0);
    h.run();
    // A weight whose gain √(1000) / m_T = 30 1/s³ passes kx·kv = 16: not
    // applied, said, and the panel keeps what runs.
    h.get_by_role_and_label(Role::Slider, "lqr_integral")
        .set_value_accesskit(1000.0);
    h.run();
    let (msg, err) = h.state().0.message.clone().expect("a refusal");
    assert!(
        err && msg.contains("lqr_integral") && msg.contains("kx·kv"),
        "{msg}"
    );
    assert_eq!(flexible(&h).lqr_integral, Some(12.0));
    h.get_by_label(label).click();
    h.run();
    assert_eq!(flexible(&h).lqr_integral, None);
    assert!(
        h.query_by_label("lqr_integral").is_none(),
        "no slider while off"
    );
    let gains: Vec<_> = take_actions(&mut h)
        .into_iter()
        .filter_map(|a| match a {
            Action::Physics(Command::SetController(c)) => match c.mode {
                Mode::Flexible(g) => Some(g),
                _ => None,
            },
            _ => None,
        })
        .collect();
    let seen: Vec<_> = gains.iter().map(|g| g.lqr_integral).collect();
    assert_eq!(seen, [Some(12.0), None], "{gains:?}");
    h.get_by_label(label).click();
    h.run();
    assert_eq!(flexible(&h).lqr_integral, Some(10.0));
    h.get_by_role_and_label(Role::Slider, "integral k_I, 1/s³ (beyond the paper)")
        .set_value_accesskit(0.0);
    h.run();
    assert_eq!(flexible(&h).lqr_integral, None);
    assert!(h.query_by_label(label).is_none());
    // What the panel would save loads back.
    let text = toml::to_string(&h.state().0.file).unwrap();
    Scenario::from_toml(&text).unwrap();
}
