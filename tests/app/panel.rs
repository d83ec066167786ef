//! The panel's controls (egui_kittest) reach the physics thread: gains, tether,
//! mode, files, the environment, the timeline's buttons.

use super::*;

#[test]
fn a_gain_slider_changes_how_the_physics_converges() {
    // Fig. 2 with kq = 4, kw = 4: link poles at -2 (double), e_q < 0.02
    // after 3.7 s. With kq = 0.2 the slow pole of s² + kw s + kq is at
    // -0.05 1/s: e_q barely decays over 5 s.
    let sc = shipped(0);
    let mut e_q_at_5 = Vec::new();
    for kq in [0.2, 4.0] {
        let mut h = harness(&sc);
        h.run();
        if kq != taut(&sc.controller).kq {
            h.get_by_role_and_label(Role::Slider, "kq")
                .set_value_accesskit(kq);
            h.run();
        }
        let actions = take_actions(&mut h);
        assert_eq!(actions.len(), usize::from(kq != 4.0), "{actions:?}");
        let (physics, s0) = paused_physics(&sc);
        send(&physics, actions);
        let s = wait_for(&physics, "the new gain", |s| taut(&s.controller).kq == kq);
        assert_eq!(s.steps, s0.steps, "paused");
        let (points, _) = run_to(&physics, 5.0);
        // The same run outside the app: the gain set after the same steps.
        let mut sim = simulation_after(&sc, s0.steps);
        let (model, state) = (sim.model.clone(), sim.state.clone());
        let mut cfg = sc.controller;
        if let Mode::Taut(g) = &mut cfg.mode {
            g.kq = kq;
        }
        sim.controller
            .set_config(cfg, &model, &state, sim.t)
            .unwrap();
        while sim.t < 5.0 - 1e-9 {
            sim.step().unwrap();
        }
        let p = at(&points, 5.0);
        assert_eq!(p.e_q, sim.sample().control.e_q, "kq = {kq}");
        e_q_at_5.push((at(&points, 0.5).e_q, p.e_q));
    }
    let [(slow_05, slow_5), (fast_05, fast_5)] = e_q_at_5[..] else {
        unreachable!()
    };
    eprintln!(
        "e_q at 0.5 s, 5 s: kq = 0.2: {slow_05:.3e}, {slow_5:.3e}; kq = 4: {fast_05:.3e}, {fast_5:.3e}"
    );
    // The slow loop keeps most of its error (exp(-0.05 * 4.5) = 0.8); the
    // fast one has settled.
    assert!(slow_5 > 0.5 * slow_05, "kq = 0.2 must decay slowly");
    assert!(
        fast_5 < 0.02 && fast_5 < 0.05 * fast_05,
        "kq = 4 must settle"
    );
    assert!(slow_5 > 10.0 * fast_5);
}

#[test]
fn reset_gains_returns_to_the_scenario_files_gains() {
    let path = format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let fresh = Scenario::load(std::path::Path::new(&path)).unwrap();
    let sc = shipped(0);
    let mut h = harness(&sc);
    h.run();
    h.get_by_role_and_label(Role::Slider, "kq")
        .set_value_accesskit(9.0);
    h.run();
    h.get_by_role_and_label(Role::Slider, "kR")
        .set_value_accesskit(0.8);
    h.run();
    assert_ne!(h.state().0.file.controller, fresh.file.controller);
    h.get_by_label("reset gains").click();
    h.run();
    assert_eq!(h.state().0.file.controller, fresh.file.controller);
    let actions = take_actions(&mut h);
    let configs: Vec<ControllerConfig> = actions
        .iter()
        .map(|a| match a {
            Action::Physics(Command::SetController(c)) => *c,
            a => panic!("{a:?}"),
        })
        .collect();
    assert_eq!(configs.len(), 3);
    assert_eq!(taut(&configs[1]).kq, 9.0);
    assert_eq!(configs[2], fresh.controller);

    // The physics runs on the edited gains, then on the file's again: after
    // the reset it follows the file's run, not the edited one.
    let (physics, s0) = paused_physics(&sc);
    send(&physics, actions[..2].to_vec());
    wait_for(&physics, "the edited gains", |s| {
        taut(&s.controller).kq == 9.0
    });
    let (_, s1) = run_to(&physics, 0.5);
    assert!(s1.error.is_none(), "{:?}", s1.error);
    send(&physics, actions[2..].to_vec());
    let s = wait_for(&physics, "the file's gains", |s| {
        s.controller == fresh.controller
    });
    assert_eq!(s.steps, s1.steps);
    let (points, _) = run_to(&physics, 3.0);
    let mut sim = simulation_after(&sc, s0.steps);
    let (model, state) = (sim.model.clone(), sim.state.clone());
    sim.controller
        .set_config(configs[0], &model, &state, sim.t)
        .unwrap();
    sim.controller
        .set_config(configs[1], &model, &state, sim.t)
        .unwrap();
    let mut edited = Simulation::from_scenario(&sc).unwrap();
    edited
        .controller
        .set_config(configs[1], &model, &state, 0.0)
        .unwrap();
    while sim.steps < s1.steps {
        sim.step().unwrap();
    }
    let (model, state) = (sim.model.clone(), sim.state.clone());
    sim.controller
        .set_config(fresh.controller, &model, &state, sim.t)
        .unwrap();
    let mut reset_path = std::collections::HashMap::new();
    while sim.t < 3.0 - 1e-9 {
        sim.step().unwrap();
        reset_path.insert(sim.steps, sim.state.position(&model.link_len));
    }
    let p = at(&points, 3.0);
    assert_eq!(p.x, <[f64; 3]>::from(sim.sample().x));
    // And that run differs from keeping kq = 9, kR = 0.8 (most while the
    // gains act differently; by 3 s both have nearly converged).
    let mut gap = 0.0f64;
    while edited.t < 3.0 - 1e-9 {
        edited.step().unwrap();
        if let Some(x) = reset_path.get(&edited.steps) {
            gap = gap.max((edited.state.position(&model.link_len) - x).norm());
        }
    }
    eprintln!("reset vs edited gains: largest gap {gap:.3e} m");
    assert!(
        gap > 1e-3,
        "the reset run stays within {gap} m of the edited one"
    );
}

#[test]
fn tether_sliders_restart_the_run_with_the_new_tether() {
    // Fig. 2 with the link straight up and at rest: the energy at t = 0 is
    // the potential m_t g L/2 + m g L alone.
    let text = SHIPPED[0].1.replace(
        "directions = [[1.0, 0.0, 0.0]]",
        "directions = [[0.0, 0.0, -1.0]]",
    );
    let sc = Scenario::from_toml(&text).unwrap();
    let (physics, _) = paused_physics(&sc);
    run_to(&physics, 0.5);
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Tether").click();
    h.run();
    let m = sc.model.m;
    let g = 9.81;
    let cases: [(&str, f64, usize, f64, f64); 3] = [
        ("links n", 3.0, 3, 0.3, 5.0),
        ("tether mass, kg", 0.6, 3, 0.6, 5.0),
        ("tether length, m", 7.0, 3, 0.6, 7.0),
    ];
    for (generation, (slider, value, n, mass, length)) in (1..).zip(cases) {
        h.get_by_role_and_label(Role::Slider, slider)
            .set_value_accesskit(value);
        h.run();
        let actions = take_actions(&mut h);
        let mut shown = None;
        assert!(
            matches!(actions[..], [Action::Physics(Command::Reset(_))]),
            "{actions:?}"
        );
        dispatch(actions, &physics, |s| shown = Some(s.model.n()), || {});
        assert_eq!(shown, Some(n), "the view gets the new scenario");
        let s = wait_for(&physics, slider, |s| s.generation == generation);
        assert_eq!((s.sample.t, s.steps), (0.0, 0), "{slider}: time back to 0");
        assert_eq!(s.sample.q.len(), n, "{slider}");
        let ends = &s.sample.link_ends;
        let mut total = 0.0;
        let mut prev = V3::zeros();
        for e in ends {
            let l = (e - prev).norm();
            assert!(
                (l - length / n as f64).abs() < 1e-12,
                "{slider}: equal links"
            );
            total += l;
            prev = *e;
        }
        assert!((total - length).abs() < 1e-12, "{slider}: length {total}");
        let potential = g * (mass * length / 2.0 + m * length);
        assert!(
            (s.sample.energy - potential).abs() < 1e-9 * potential,
            "{slider}: energy {} against m_t = {mass}: {potential}",
            s.sample.energy
        );
        run_to(&physics, 0.2);
    }
}

#[test]
fn an_edited_panel_saves_and_loads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("saved.toml");
    let original = shipped(3);
    let mut h = harness(&original);
    h.run();
    h.get_by_role_and_label(Role::Slider, "kx")
        .set_value_accesskit(2.5);
    h.run();
    h.state_mut().0.save_path = path.display().to_string();
    h.run();
    h.get_by_label("save scenario").click();
    h.run();
    let (msg, is_err) = h.state().0.message.clone().unwrap();
    assert!(!is_err, "{msg}");
    let back = Scenario::load(&path).unwrap();
    let flexible = back.file.controller.flexible.clone().unwrap();
    assert_eq!(flexible.kx, 2.5);
    let mut restored = back.file.clone();
    restored.controller.flexible.as_mut().unwrap().kx =
        original.file.controller.flexible.as_ref().unwrap().kx;
    assert_eq!(restored, original.file, "everything else as loaded");
    let Mode::Flexible(g) = back.controller.mode else {
        panic!("flexible expected")
    };
    assert_eq!(g.kx, 2.5);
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
    // The panel shows what runs: taut, with its gains.
    assert_eq!(h.state().0.file.controller.mode, "taut");
    h.run();
    let selected = |h: &Harness<'static, State>, m: &str| {
        h.get_by_label(m).accesskit_node().toggled() == Some(egui::accesskit::Toggled::True)
    };
    assert!(selected(&h, "taut") && !selected(&h, "flexible"));
    h.get_by_role_and_label(Role::Slider, "kq");
    assert!(h.query_by_label("kx").is_none(), "flexible gains shown");
    // Plain words, every glyph in the font, no equation label.
    assert!(!msg.contains("(eqn") && msg.contains("taut"), "{msg}");
    let font = egui::FontId::proportional(14.0);
    let missing: Vec<char> = msg
        .chars()
        .filter(|&c| !h.ctx.fonts_mut(|f| f.has_glyph(&font, c)))
        .collect();
    assert!(missing.is_empty(), "no glyph for {missing:?} in {msg}");
    assert!(
        !h.ctx.fonts_mut(|f| f.has_glyph(&font, '𝓑')),
        "the check sees a missing glyph"
    );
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
fn a_40_px_drag_of_the_t_d_slider_moves_t_d_by_a_few_newtons() {
    let sc = shipped(0);
    let mut h = harness(&sc);
    h.run();
    let tension = |h: &Harness<'static, State>| {
        h.state()
            .0
            .file
            .controller
            .taut
            .as_ref()
            .map(|t| t.tension)
            .unwrap()
    };
    let rail = h.get_by_role_and_label(Role::Slider, "T_d, N").rect();
    assert!(rail.width() >= 150.0, "rail {rail:?}");
    // Press on the rail (the value jumps there), then drag 40 px right.
    let start = egui::pos2(rail.left() + 0.1 * rail.width(), rail.center().y);
    h.hover_at(start);
    h.run();
    h.drag_at(start);
    h.run();
    let before = tension(&h);
    for k in 1..=8 {
        h.hover_at(start + egui::vec2(5.0 * k as f32, 0.0));
        h.run();
    }
    h.drop_at(start + egui::vec2(40.0, 0.0));
    h.run();
    let after = tension(&h);
    eprintln!("T_d: {before} → {after} N over 40 px");
    assert!(after > before, "the drag moved nothing: {before} → {after}");
    assert!(
        after - before < 12.0,
        "40 px moved T_d from {before} to {after} N"
    );
    // And the value is applied live, in 0.1 N steps.
    assert!(((after * 10.0).round() - after * 10.0).abs() < 1e-9);
    let actions = take_actions(&mut h);
    let Some(Action::Physics(Command::SetController(c))) = actions.last() else {
        panic!("{actions:?}")
    };
    assert_eq!(taut(c).tension, after);
}

/// A controller the physics refuses (here the flexible law on one link,
/// sent past the panel's own check) leaves the run going with the
/// controller it had, and the panel undoes the edit with the reason.
#[test]
fn a_controller_the_physics_refuses_is_undone_in_the_panel() {
    let sc = shipped(0);
    let flexible = shipped(3).controller;
    let (physics, s0) = paused_physics(&sc);
    physics.send(Command::SetController(flexible));
    let s = wait_for(&physics, "the refusal", |s| s.refusals == 1);
    assert_eq!(s.controller, sc.controller);
    assert!(s.error.is_none());
    let msg = s.refusal.clone().unwrap();
    assert!(msg.contains("at least 2 links"), "{msg}");
    physics.send(Command::Step);
    wait_for(&physics, "a step", |s| s.steps == s0.steps + 1);
    // The panel: kq edited to 9 and sent, then refused.
    let mut panel = Panel::new(&sc);
    let mut out = Vec::new();
    panel.load(SHIPPED[0].1, "fig2", &mut out);
    panel.file.controller.taut.as_mut().unwrap().kq = 9.0;
    let mut h = Harness::builder()
        .with_size(egui::vec2(360.0, 1400.0))
        .build_ui_state(
            move |ui, state: &mut State| {
                let a = state.0.ui(ui, Some(&s), 16.0);
                state.1.extend(a);
            },
            (panel, Vec::new()),
        );
    h.run();
    let p = &h.state().0;
    assert_eq!(p.file.controller.taut.as_ref().unwrap().kq, 4.0, "undone");
    let (m, err) = p.message.clone().unwrap();
    assert!(err && m.contains("not applied"), "{m}");
}

/// The Environment section: its sliders and the ground-station preset reach
/// the physics live, as the environment the same keys in a file would give.
#[test]
fn the_environment_section_applies_wind_drag_and_the_ship_live() {
    let sc = shipped(1);
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Environment").click();
    h.run();
    h.get_by_role_and_label(Role::Slider, "wind speed, m/s")
        .set_value_accesskit(8.0);
    h.run();
    h.get_by_role_and_label(Role::Slider, "wind blows toward, °")
        .set_value_accesskit(90.0);
    h.run();
    h.get_by_role_and_label(Role::Slider, "tether diameter, mm (0: no drag)")
        .set_value_accesskit(4.0);
    h.run();
    h.get_by_label("ground station").click();
    h.run();
    h.get_by_label("ship heave ±0.5 m / 8 s").click();
    h.run();
    let actions = take_actions(&mut h);
    let envs: Vec<_> = actions
        .iter()
        .filter_map(|a| match a {
            Action::Physics(Command::SetEnvironment(e)) => Some(e.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(envs.len(), 4, "{actions:?}");
    // The same environment as these keys in a scenario file.
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("length = 5.0\n", "length = 5.0\ndiameter = 0.004\n")
        + "\n[environment.wind]\nmean = [0.0, 8.0, 0.0]\n[anchor]\n[[anchor.harmonic]]\namplitude = [0.0, 0.0, 0.5]\nperiod = 8.0\n";
    let want = Scenario::from_toml(&text).unwrap().environment;
    let got = envs.last().unwrap();
    assert!(
        (got.wind.mean - want.wind.mean).norm() < 1e-12,
        "{:?}",
        got.wind.mean
    );
    assert!((got.tether_diameter - want.tether_diameter).abs() < 1e-15);
    assert_eq!(got.anchor, want.anchor);
    // Through the physics thread: the run feels it from the next step.
    let (physics, _) = paused_physics(&sc);
    send(&physics, actions);
    let (_, s) = run_to(&physics, 2.0);
    let t = s.sample.t;
    let z = 0.5 * (std::f64::consts::TAU * t / 8.0).sin();
    assert!(
        (s.sample.anchor - V3::new(0.0, 0.0, z)).norm() < 1e-12,
        "{}",
        s.sample.anchor
    );
    assert!((s.sample.wind - V3::new(0.0, 8.0, 0.0)).norm() < 1e-9);
    assert!(s.sample.drag_power != 0.0);
    assert_eq!(s.sample.link_drag.len(), 5);
}

#[test]
fn the_load_menu_offers_every_shipped_scenario_and_loads_its_file() {
    // In menu order; every file of assets/scenarios is offered.
    let files = [
        "fig2-taut-n1",
        "fig3-taut-n5-T10",
        "fig4-taut-n5-T20",
        "fig5-flexible-n5",
        "wind-taut-n5",
        "wind-flexible-n5",
        "wind-integral-n5",
        "noisy-flexible-n5",
        "waypoints-taut-n5",
        "truck-taut-n10",
        "ship-flexible-n5",
        "takeoff-winch-n10",
        "winch-wind-n10",
        "slack-elastic-n20",
    ];
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let mut offered: Vec<String> = files.iter().map(|f| f.to_string()).collect();
    offered.sort();
    assert_eq!(on_disk, offered, "the menu and assets/scenarios");
    assert_eq!(SHIPPED.len(), files.len());
    let mut h = harness(&shipped(0));
    h.run();
    for ((name, _), file) in SHIPPED.iter().zip(files) {
        h.get_by_role_and_label(Role::ComboBox, "shipped").click();
        h.run();
        h.get_by_label(name).click();
        h.run();
        let actions = take_actions(&mut h);
        let [Action::Physics(Command::Reset(s))] = &actions[..] else {
            panic!("{name}: {actions:?}");
        };
        let expected = Scenario::load(&dir.join(format!("{file}.toml"))).unwrap();
        assert!(s.file == expected.file, "{name} is not {file}.toml");
    }
}

/// The panel's timeline while paused: the slider scrubs, "resume here"
/// asks for a branch once an instant is shown; "save run as CSV" asks the
/// physics for a new numbered file; "record view" asks the window.
#[test]
fn the_timeline_and_record_controls_send_their_commands() {
    let sc = shipped(1);
    let (physics, _) = paused_physics(&sc);
    let (_, s) = run_to(&physics, 0.5);
    physics.send(Command::Scrub(0.2));
    let shown = wait_for(&physics, "0.2 s", |s| {
        s.timeline.and_then(|i| i.shown) == Some(0.2)
    });
    for (snap, scrubbed) in [(s, false), (shown, true)] {
        let dir = tempfile::tempdir().unwrap();
        let mut panel = Panel::new(&sc);
        panel.out_dir = dir.path().to_path_buf();
        let mut h = Harness::builder()
            .with_size(egui::vec2(360.0, 1400.0))
            .build_ui_state(
                move |ui, state: &mut State| {
                    let a = state.0.ui(ui, Some(&snap), 16.0);
                    state.1.extend(a);
                },
                (panel, Vec::new()),
            );
        h.run();
        h.get_by_role_and_label(Role::Slider, "timeline, s")
            .set_value_accesskit(0.3);
        h.run();
        h.get_by_label("resume here").click();
        h.run();
        h.get_by_label("save run as CSV").click();
        h.run();
        h.get_by_label("record view").click();
        h.run();
        let actions = take_actions(&mut h);
        let scrubs: Vec<f64> = actions
            .iter()
            .filter_map(|a| match a {
                Action::Physics(Command::Scrub(t)) => Some(*t),
                _ => None,
            })
            .collect();
        assert_eq!(scrubs, vec![0.3], "{actions:?}");
        let resumed = actions
            .iter()
            .any(|a| matches!(a, Action::Physics(Command::ResumeHere)));
        assert_eq!(resumed, scrubbed, "resume here only from a shown instant");
        assert!(actions.iter().any(|a| matches!(
            a,
            Action::Physics(Command::SaveCsv(p)) if *p == dir.path().join("tetherquad-run-001.csv")
        )));
        assert!(actions.iter().any(|a| matches!(
            a,
            Action::Record(Some(tetherquad::app::record::Format::Mp4))
        )));
    }
}
