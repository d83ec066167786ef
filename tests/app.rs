//! The app without a window: the panel (egui_kittest) and the physics thread.

mod common;
use common::panel::*;
use common::{probe, shipped, wait_for};

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use std::time::Duration;
use tetherquad::app::panel::{Action, Panel, SHIPPED};
use tetherquad::app::physics_thread::{Command, PhysicsThread, PlotPoint, Rate};
use tetherquad::app::plots::History;
use tetherquad::app::window::{ViewSync, dispatch, pull_plots};
use tetherquad::physics::controller::{ControllerConfig, Mode};
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::Simulation;
use tetherquad::physics::so3::V3;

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

/// Presses a disturbance button at t ≈ 2 s of Fig. 2 (n = 1), steps the
/// paused physics one step at a time beside an undisturbed copy, and
/// checks the quadrotor's acceleration against the force: it jumps by
/// `P F / (m + m_t/3)` (P: projection normal to the link, which takes the
/// radial part; m_t/3: the rod's inertia at its end) when the force starts
/// and by the opposite when it ends, `duration` later, and by nothing in
/// between or after. Then the controller brings the trajectory back.
fn disturbance_acts_for_its_duration(button: &str, force: V3, duration: f64) {
    let sc = shipped(0);
    let (physics, _) = paused_physics(&sc);
    let (_, s0) = run_to(&physics, 2.0);
    let mut reference = simulation_after(&sc, s0.steps);
    assert_eq!(reference.sample().x, s0.sample.x);

    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Disturbance").click();
    h.run();
    h.state_mut().0.gust_duration = duration;
    h.get_by_label(button).click();
    h.run();
    let actions = take_actions(&mut h);
    assert_eq!(actions.len(), 1, "{actions:?}");
    send(&physics, actions);

    let dt = sc.dt;
    let m_eff = sc.model.m + sc.model.link_mass[0] / 3.0;
    let expected = |q: &V3| (force - q * q.dot(&force)) / m_eff;
    let k_end = (duration / dt).round() as usize;
    let steps = k_end + 30;
    // Δv_k: the velocity difference after k steps.
    let mut dv = vec![V3::zeros()];
    let mut q = vec![s0.sample.q[0]];
    let mut max_dx: f64 = 0.0;
    for k in 1..=steps as u64 {
        physics.send(Command::Step);
        let s = wait_for(&physics, "a step", |s| s.steps == s0.steps + k);
        reference.step().unwrap();
        let r = reference.sample();
        assert_eq!(s.sample.t, r.t);
        dv.push(s.sample.v - r.v);
        q.push(s.sample.q[0]);
        max_dx = max_dx.max((s.sample.x - r.x).norm());
    }
    // Mean acceleration difference over step k.
    let a = |k: usize| (dv[k] - dv[k - 1]) / dt;
    // The jump over three steps around step k (the force switches at a
    // step boundary or inside a step, which spreads it over two).
    let jump = |k: usize| a(k + 1) - a(k - 2);
    let on = a(1);
    let want = expected(&q[0]);
    assert!(
        (on - want).norm() < 0.02 * want.norm(),
        "first step: Δa = {on:?}, expected P F / m = {want:?}"
    );
    let off = jump(k_end);
    let want = -expected(&q[k_end]);
    assert!(
        (off - want).norm() < 0.05 * want.norm(),
        "at the end of the force: jump {off:?}, expected {want:?}"
    );
    for k in (3..steps - 1).filter(|k| k.abs_diff(k_end) > 2) {
        assert!(
            jump(k).norm() < 0.05 * want.norm(),
            "step {k}: the acceleration jumped by {:?} while the force did not change",
            jump(k)
        );
    }
    assert!(max_dx > 1e-3, "the trajectory must depart: {max_dx}");
    // The loop settles the deviation again (poles at -2).
    let (points, s) = run_to(&physics, s0.sample.t + duration + 8.0);
    let t_end = (s.sample.t * 100.0).floor() / 100.0;
    let p = at(&points, t_end);
    let mut r = simulation_after(&sc, 0);
    while r.t < t_end - 1e-9 {
        r.step().unwrap();
    }
    let x = r.sample().x;
    let dx_end = (V3::new(p.x[0], p.x[1], p.x[2]) - x).norm();
    eprintln!("{button}: max |Δx| {max_dx:.3e} m, after 8 s {dx_end:.3e} m");
    assert!(
        dx_end < 0.05 * max_dx,
        "the deviation must die out: {dx_end}"
    );
}

#[test]
fn the_impulse_pushes_the_quadrotor_for_its_duration() {
    disturbance_acts_for_its_duration("impulse (2 N·s along e1)", V3::new(40.0, 0.0, 0.0), 0.05);
}

#[test]
fn a_gust_pushes_the_quadrotor_for_its_duration() {
    disturbance_acts_for_its_duration("gust", V3::new(3.0, 0.0, 0.0), 0.2);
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
    // The fastest attitude pole is 4630 1/s: 4.6 at the scenario's 1 ms,
    // past RK4's 2.78. The window steps at 0.3 ms by itself, so its expert
    // control forces the scenario's 1 ms to make the run diverge.
    let dt = bad.dt;
    let physics = PhysicsThread::spawn(bad, Rate::Max).unwrap();
    let s = wait_for(&physics, "a snapshot", |_| true);
    assert!(
        (s.dt - 0.5 * 2.78 / 4630.0).abs() < 0.01 * s.dt,
        "the window's step {} for these gains",
        s.dt
    );
    physics.send(Command::SetDt(Some(dt)));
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
    let sc = shipped(0);
    let physics = PhysicsThread::spawn(sc.clone(), Rate::Factor(1.0)).unwrap();
    wait_for(&physics, "running", |s| s.steps > 0);
    let mut h = live_harness(&sc, physics);
    h.run();
    assert!(h.query_by_label_contains("crashed").is_none());
    // A real panic of the thread, not a flag set by hand.
    h.state()
        .1
        .send(Command::Crash("index out of bounds at t = 1.5".into()));
    frames_until(&mut h, "the crash in the panel", |s| {
        s.0.physics_failure.is_some()
    });
    h.run();
    h.get_by_label_contains("the physics thread crashed: index out of bounds at t = 1.5");
    // The window goes on drawing the last snapshot; commands go nowhere.
    h.state().1.send(Command::Step);
    h.run();
}

/// Pulls plot points into `history` the way the window does (the newest
/// snapshot's generation first) until `done` holds.
fn pull_until(
    physics: &PhysicsThread,
    history: &mut History,
    generation: &mut u64,
    what: &str,
    done: impl Fn(&History) -> bool,
) {
    let start = std::time::Instant::now();
    while !done(history) {
        if let Some(s) = physics.take_snapshot() {
            *generation = s.generation;
        }
        pull_plots(history, physics, *generation);
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// The history holds one run: `generation`'s, from t = 0 on, in time order.
fn assert_one_run(history: &History, generation: u64, after: &str) {
    let ts: Vec<(u64, f64)> = history.points().map(|p| (p.generation, p.t)).collect();
    assert!(
        ts.iter().all(|&(g, _)| g == generation),
        "{after}: points of another run in the history: {:?}",
        ts.iter().find(|&&(g, _)| g != generation)
    );
    assert_eq!(
        ts.first().map(|p| p.1),
        Some(0.0),
        "{after}: starts at t = 0"
    );
    assert!(
        ts.windows(2).all(|w| w[0].1 < w[1].1),
        "{after}: time goes back in the history"
    );
}

#[test]
fn reset_and_load_while_running_plot_only_the_new_run() {
    let sc = shipped(0);
    let physics = PhysicsThread::spawn(sc.clone(), Rate::Max).unwrap();
    let mut history = History::default();
    let mut generation = 0;
    pull_until(&physics, &mut history, &mut generation, "3 s", |h| {
        h.points().last().is_some_and(|p| p.t >= 3.0)
    });
    let mut h = harness(&sc);
    h.run();
    // Reset while running.
    h.get_by_label("reset").click();
    h.run();
    let actions = take_actions(&mut h);
    assert!(matches!(actions[..], [Action::Physics(Command::Reset(_))]));
    send(&physics, actions);
    pull_until(
        &physics,
        &mut history,
        &mut generation,
        "the reset run",
        |h| h.generation() == 1 && h.points().last().is_some_and(|p| p.t >= 1.0),
    );
    assert_one_run(&history, 1, "reset");
    // Load a shipped scenario while running.
    h.get_by_role_and_label(Role::ComboBox, "shipped").click();
    h.run();
    h.get_by_label(SHIPPED[1].0).click();
    h.run();
    let actions = take_actions(&mut h);
    assert!(matches!(actions[..], [Action::Physics(Command::Reset(_))]));
    send(&physics, actions);
    pull_until(
        &physics,
        &mut history,
        &mut generation,
        "the loaded run",
        |h| h.generation() == 2 && h.points().last().is_some_and(|p| p.t >= 1.0),
    );
    assert_one_run(&history, 2, "load");
    // And the loaded run is Fig. 3's: T_d = 10 N.
    assert!(history.points().all(|p| p.tension_d == 10.0));
}

#[test]
fn the_desired_path_follows_a_live_mode_switch() {
    // Fig. 3 runs taut (the figure-eight); at t = 1 s the panel switches to
    // flexible: the path drawn is y_d from where the quadrotor is then.
    let sc = shipped(1);
    let (physics, _) = paused_physics(&sc);
    let (_, s1) = run_to(&physics, 1.0);
    let mut view = tetherquad::view::ScenarioView::new(&sc);
    let figure_eight = view.path.clone();
    let mut sync = ViewSync::default();
    sync.apply(&mut view, &s1);
    assert_eq!(view.path, figure_eight);
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("flexible").click();
    h.run();
    send(&physics, take_actions(&mut h));
    let s = wait_for(&physics, "flexible", |s| {
        matches!(s.controller.mode, Mode::Flexible(_))
    });
    assert_eq!(s.steps, s1.steps, "paused");
    sync.apply(&mut view, &s);
    assert_eq!(view.mode, "flexible");
    let x = tetherquad::view::v(&s.sample.x);
    assert!(
        (view.path[0] - x).length() < 1e-5,
        "y_d starts at {:?}, the quadrotor was at {x:?}",
        view.path[0]
    );
    let end = *view.path.last().unwrap();
    assert!((end - glam::Vec3::new(0.0, 0.0, -5.0 * 0.99)).length() < 0.01);
    // Back to taut: the figure-eight again.
    h.get_by_label("taut").click();
    h.run();
    send(&physics, take_actions(&mut h));
    let s = wait_for(&physics, "taut", |s| {
        matches!(s.controller.mode, Mode::Taut(_))
    });
    sync.apply(&mut view, &s);
    assert_eq!(view.path, figure_eight);
}

/// Fig. 3 with `n` links, as the panel's tether slider makes it.
fn fig3_with_links(n: u32) -> Scenario {
    let mut file = shipped(1).file;
    tetherquad::app::panel::set_tether(&mut file, n, 0.3, 5.0);
    Scenario::from_file(file).unwrap()
}

/// Every n the panel offers runs 20 s of Fig. 3 at the step the window
/// picks for it. The whole list takes over a minute in a debug build
/// (n = 200 alone: 227 000 steps of 88 µs, 24 s), so a debug build runs
/// every third choice and 100 (n = 1, 4, 7, 10, 20, 40, 80, 100, 200: 35 s);
/// a release build (`cargo test --release`) runs all of them.
#[test]
fn every_offered_link_count_runs_fig3_for_20_s() {
    use tetherquad::app::panel::LINK_CHOICES;
    let choices: Vec<u32> = if cfg!(debug_assertions) {
        LINK_CHOICES
            .iter()
            .copied()
            .enumerate()
            .filter(|&(k, n)| k % 3 == 0 || n == 100)
            .map(|(_, n)| n)
            .collect()
    } else {
        LINK_CHOICES.to_vec()
    };
    for n in choices {
        let sc = fig3_with_links(n);
        assert_eq!(sc.model.n(), n as usize);
        let mut sim = Simulation::from_scenario(&sc).unwrap();
        let dt = tetherquad::app::physics_thread::window_dt(sc.dt, &sim, None);
        sim.set_dt(dt);
        let start = std::time::Instant::now();
        while sim.t < 20.0 - 1e-9 {
            if let Err(e) = sim.step() {
                panic!("n = {n} at dt = {dt:.3e}: {e}");
            }
        }
        let s = sim.sample();
        eprintln!(
            "n = {n}: dt = {dt:.3e} s, 20 s in {:.2} s, e_q {:.2e}, T {:.2} N",
            start.elapsed().as_secs_f64(),
            s.control.e_q,
            s.tension
        );
        // Measured at 20 s: e_q at most 2.2e-3 (n = 4; 1e-12 for n = 1), T
        // within 1.4 N of T_d = 10 N (the taut law on a flexible tether
        // leaves the chain vibrating: Fig. 3).
        assert!(s.control.e_q < 0.02, "n = {n}: e_q {}", s.control.e_q);
        assert!((s.tension - 10.0).abs() < 5.0, "n = {n}: T {}", s.tension);
    }
}

#[test]
fn the_links_slider_offers_its_choices_and_the_step_follows() {
    use tetherquad::app::panel::nearest_link_choice;
    assert_eq!(nearest_link_choice(7), 7);
    assert_eq!(nearest_link_choice(11), 12);
    assert_eq!(nearest_link_choice(13), 12);
    assert_eq!(nearest_link_choice(170), 150);
    assert_eq!(nearest_link_choice(190), 200);
    // The panel: n = 200 restarts with 200 links.
    let sc = shipped(1);
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Tether").click();
    h.run();
    h.get_by_role_and_label(Role::Slider, "links n")
        .set_value_accesskit(200.0);
    h.run();
    let actions = take_actions(&mut h);
    let Some(Action::Physics(Command::Reset(s200))) = actions.first() else {
        panic!("{actions:?}")
    };
    assert_eq!(s200.model.n(), 200);
    // The physics thread steps at the window's choice and says so.
    let (physics, _) = paused_physics(&sc);
    let s = wait_for(&physics, "a snapshot", |_| true);
    assert_eq!((s.dt, s.dt_by_hand), (1e-3, false), "n = 5 keeps 1 ms");
    send(&physics, actions);
    let s = wait_for(&physics, "200 links", |s| s.sample.q.len() == 200);
    let sim = Simulation::from_scenario(&fig3_with_links(200)).unwrap();
    let want = tetherquad::physics::sim::stable_dt(&sim.model, sim.controller.config());
    assert_eq!(s.dt, want);
    assert!(s.dt < 1e-4, "{}", s.dt);
    // The expert control overrides it, and lets go again.
    h.get_by_label("set the step by hand (expert)").click();
    h.run();
    h.get_by_role_and_label(Role::Slider, "step dt, ms")
        .set_value_accesskit(0.05);
    h.run();
    send(&physics, take_actions(&mut h));
    let s = wait_for(&physics, "the step by hand", |s| s.dt_by_hand);
    assert!((s.dt - 5e-5).abs() < 1e-15, "{}", s.dt);
    h.get_by_label("set the step by hand (expert)").click();
    h.run();
    send(&physics, take_actions(&mut h));
    let s = wait_for(&physics, "the window's step", |s| !s.dt_by_hand);
    assert_eq!(s.dt, want);
    // Steps go on from where time was.
    physics.send(Command::Step);
    let s2 = wait_for(&physics, "a step", |q| q.steps == s.steps + 1);
    assert!((s2.sample.t - s.sample.t - want).abs() < 1e-12);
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

#[test]
fn the_scenario_label_follows_n() {
    let sc = shipped(0);
    let mut h = harness(&sc);
    h.run();
    h.get_by_label("Fig. 2 — taut tether, n = 1, figure-eight");
    h.get_by_label("Tether").click();
    h.run();
    h.get_by_role_and_label(Role::Slider, "links n")
        .set_value_accesskit(3.0);
    h.run();
    h.get_by_label("Fig. 2 — taut tether, n = 3, figure-eight");
    assert!(h.query_by_label_contains("n = 1").is_none());
    // A saved file says so too; "n = 10" is not "n = 1" followed by a 0.
    let mut file = sc.file.clone();
    file.name = "n = 1 and n = 10".into();
    tetherquad::app::panel::set_tether(&mut file, 4, 0.3, 5.0);
    assert_eq!(file.name, "n = 4 and n = 10");
}

/// The Fig. 3 runs above pass at 1 ms too for many n; Fig. 2's T_d = 5 N
/// (below the tether's and vehicle's weight) is the harder case: with 100
/// links it diverges at the scenario's 1 ms step and runs 20 s at the
/// window's.
#[test]
fn fig2_with_100_links_diverges_at_1_ms_and_runs_at_the_windows_step() {
    let mut file = shipped(0).file;
    tetherquad::app::panel::set_tether(&mut file, 100, 0.3, 5.0);
    let sc = Scenario::from_file(file).unwrap();
    let mut fixed = Simulation::from_scenario(&sc).unwrap();
    let diverged = loop {
        if let Err(e) = fixed.step() {
            break Some(e);
        }
        if fixed.t >= 20.0 - 1e-9 {
            break None;
        }
    };
    assert!(diverged.is_some(), "n = 100 at 1 ms ran 20 s");
    let mut sim = Simulation::from_scenario(&sc).unwrap();
    let dt = tetherquad::app::physics_thread::window_dt(sc.dt, &sim, None);
    sim.set_dt(dt);
    while sim.t < 20.0 - 1e-9 {
        if let Err(e) = sim.step() {
            panic!("n = 100 at the window's dt = {dt:.3e}: {e}");
        }
    }
    eprintln!("1 ms: {diverged:?}; dt = {dt:.3e}: 20 s");
}

/// The 3D view's Ctrl+drag: the window sends `Command::Pull` through
/// `dispatch`; the physics thread runs the spring exactly as a simulation
/// with the same pull does, the chain moves away from the free run, and the
/// pull ends on release.
#[test]
fn a_mouse_pull_moves_the_chain_and_ends_on_release() {
    use tetherquad::physics::sim::Pull;
    let sc = shipped(0);
    let (physics, s0) = paused_physics(&sc);
    let n = sc.model.n();
    let pull = Pull {
        link: n,
        arm: 0.0,
        target: s0.sample.x + V3::new(0.0, 1.0, 0.0),
        stiffness: tetherquad::app::pick::PULL_STIFFNESS,
        damping: tetherquad::app::pick::PULL_DAMPING,
    };
    send(&physics, vec![Action::Physics(Command::Pull(Some(pull)))]);
    let (_, s1) = run_to(&physics, 1.0);
    assert_eq!(s1.pull, Some(pull));
    let mut outside = simulation_after(&sc, s0.steps);
    outside.set_pull(Some(pull));
    while outside.steps < s1.steps {
        outside.step().unwrap();
    }
    assert_eq!(
        s1.sample.x,
        outside.sample().x,
        "the window's pull is the simulation's"
    );
    let free = simulation_after(&sc, s1.steps).sample().x;
    let moved = (free - s1.sample.x).norm();
    assert!(moved > 0.05, "the pull moved the vehicle only {moved} m");
    // Let go: the run goes on without the spring.
    send(&physics, vec![Action::Physics(Command::Pull(None))]);
    let (_, s2) = run_to(&physics, 2.0);
    assert_eq!(s2.pull, None);
    outside.set_pull(None);
    while outside.steps < s2.steps {
        outside.step().unwrap();
    }
    assert_eq!(s2.sample.x, outside.sample().x);
}

/// Fig. 5 (flexible, switch at 3 s) with kx changed at 1 s: the latched
/// controller state (y_d's start, the switch) and a live gain change are
/// what a recorded instant must carry besides the physics state.
#[test]
fn a_recorded_instant_resumes_as_a_fresh_simulation_from_its_state() {
    use tetherquad::app::timeline::Timeline;
    let sc = shipped(3);
    let mut changed = sc.clone();
    if let Mode::Flexible(g) = &mut changed.controller.mode {
        g.kx *= 1.5;
    } else {
        panic!("Fig. 5 is flexible");
    }
    // The run as the physics thread records it: every 10 ms.
    let mut sim = Simulation::from_scenario(&sc).unwrap();
    let mut timeline = Timeline::new(sim.model.n());
    timeline.record(&sim, sc.dt, None);
    while sim.steps < 4000 {
        if sim.steps == 1000 {
            let (model, state) = (sim.model.clone(), sim.state.clone());
            sim.controller
                .set_config(changed.controller, &model, &state, sim.t)
                .unwrap();
            timeline.invalidate();
        }
        sim.step().unwrap();
        if sim.steps.is_multiple_of(10) {
            timeline.record(&sim, sc.dt, None);
        }
    }
    assert_eq!(timeline.len(), 401);
    // Between the gain change and the switch: kx acts (the stabilizer
    // after 3 s does not use it).
    let k = timeline.nearest(2.5).unwrap();
    let r = timeline.get(k).unwrap().clone();
    assert_eq!((r.steps, r.t), (2500, 2500.0 * sc.dt));
    // The recorded state is the run's at that step (an independent run).
    let mut straight = simulation_after(&sc, 1000);
    let (model, state) = (straight.model.clone(), straight.state.clone());
    straight
        .controller
        .set_config(changed.controller, &model, &state, straight.t)
        .unwrap();
    while straight.steps < 2500 {
        straight.step().unwrap();
    }
    assert_eq!(r.state, straight.state, "the record is the run's state");
    // Resumed from the record …
    let mut resumed = r.simulation();
    // … and a fresh simulation of the changed gains (x0 and t0 of y_d are
    // the initial ones either way) put at the recorded state and step.
    let mut fresh = Simulation::from_scenario(&changed).unwrap();
    fresh.state = r.state.clone();
    fresh.steps = r.steps;
    fresh.t = r.t;
    for step in 2501..=3600 {
        resumed.step().unwrap();
        fresh.step().unwrap();
        assert_eq!(resumed.state, fresh.state, "step {step}");
        assert_eq!(resumed.t, fresh.t);
        if step % 10 == 0 {
            // The replayed future is the recorded one, bit for bit.
            let later = timeline.get(k + (step - 2500) as usize / 10).unwrap();
            assert_eq!((later.steps, &later.state), (step, &resumed.state));
        }
    }
    assert!(resumed.sample().control.stabilizing, "past the switch");
    // A branch drops the later records; the next record follows on.
    timeline.truncate_after(k);
    assert_eq!(timeline.span(), Some((0.0, 2.5)));
}

/// The thread's timeline: scrub back (the view shows the recorded
/// instant, bit for bit), replay, then "resume here" with a new gain: the
/// run goes on as a fresh simulation from that instant with that gain, and
/// the plots keep the points before the branch and drop the ones after.
#[test]
fn scrub_shows_recorded_instants_and_resume_here_starts_a_branch() {
    let sc = shipped(1);
    let (physics, _) = paused_physics(&sc);
    let (first, s) = run_to(&physics, 2.0);
    let info = s.timeline.expect("a timeline");
    assert_eq!((info.start, info.shown), (0.0, None));
    assert!((info.end - 2.0).abs() < 1e-9, "{info:?}");
    physics.send(Command::Scrub(1.234));
    let shown = wait_for(&physics, "the scrubbed instant", |s| {
        s.timeline.is_some_and(|i| i.shown.is_some())
    });
    assert_eq!(shown.steps, 1230);
    let reference = simulation_after(&sc, 1230).sample();
    assert_eq!(shown.sample.t, reference.t);
    assert_eq!(shown.sample.link_ends, reference.link_ends);
    assert_eq!(shown.sample.link_tension, reference.link_tension);
    assert_eq!(shown.sample.r, reference.r);
    // Replay plays the recorded states on.
    physics.send(Command::Replay(true));
    let later = wait_for(&physics, "replay", |s| s.sample.t > 1.3);
    let k = (later.sample.t / 0.01).round() as u64 * 10;
    assert_eq!(later.sample.x, simulation_after(&sc, k).sample().x);
    // Resume at 1.0 s with kq = 9: a new branch.
    physics.send(Command::Scrub(1.0));
    wait_for(&physics, "1.0 s", |s| {
        s.timeline.and_then(|i| i.shown) == Some(1.0)
    });
    physics.send(Command::ResumeHere);
    physics.send(Command::Pause(true));
    let branched = wait_for(&physics, "the branch", |s| s.generation > shown.generation);
    assert_eq!(branched.branched_from, Some(1.0));
    let mut cfg = sc.controller;
    if let Mode::Taut(g) = &mut cfg.mode {
        g.kq = 9.0;
    }
    physics.send(Command::SetController(cfg));
    let (second, end) = run_to(&physics, 1.5);
    assert_eq!(end.steps, 1500);
    let mut fresh = simulation_after(&sc, 1000);
    let (model, state) = (fresh.model.clone(), fresh.state.clone());
    fresh
        .controller
        .set_config(cfg, &model, &state, fresh.t)
        .unwrap();
    while fresh.steps < 1500 {
        fresh.step().unwrap();
    }
    let f = fresh.sample();
    assert_eq!(
        end.sample.link_ends, f.link_ends,
        "resume + new gain = fresh run"
    );
    assert_ne!(
        end.sample.x,
        simulation_after(&sc, 1500).sample().x,
        "kq = 9 changes the run"
    );
    // The plots as the window keeps them.
    let mut h = History::default();
    for p in first.into_iter().chain(second) {
        h.push(p);
    }
    assert_eq!(h.generation(), branched.generation);
    let pts: Vec<_> = h.points().copied().collect();
    assert!(pts.windows(2).all(|w| w[1].t > w[0].t), "one time line");
    assert_eq!(pts.last().map(|p| p.t), Some(1.5));
    assert_eq!(at(&pts, 1.5).x, [f.x.x, f.x.y, f.x.z]);
    let before = simulation_after(&sc, 500).sample().x;
    assert_eq!(at(&pts, 0.5).x, [before.x, before.y, before.z], "kept");
}

/// "Save run as CSV" writes the recorded instants: the same rows as
/// `tetherquad simulate --record-every 10` over the same span.
#[test]
fn the_run_saved_as_csv_equals_simulate_over_the_same_span() {
    let sc = shipped(3);
    let dir = tempfile::tempdir().unwrap();
    let (physics, _) = paused_physics(&sc);
    run_to(&physics, 1.0);
    let path = dir.path().join("run.csv");
    physics.send(Command::SaveCsv(path.clone()));
    let s = wait_for(&physics, "the notice", |s| s.notice.is_some());
    let (msg, err) = s.notice.clone().unwrap();
    assert!(!err && msg.contains("101 rows"), "{msg}");
    let saved = std::fs::read_to_string(&path).unwrap();
    let toml = dir.path().join("fig5.toml");
    std::fs::write(&toml, SHIPPED[3].1).unwrap();
    let reference = dir.path().join("ref.csv");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_tetherquad"))
        .arg("simulate")
        .arg(&toml)
        .args(["--record-every", "10", "--out"])
        .arg(&reference)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let reference = std::fs::read_to_string(&reference).unwrap();
    let want: Vec<&str> = reference.lines().take(1 + 101).collect();
    let got: Vec<&str> = saved.lines().collect();
    assert_eq!(got.len(), want.len());
    for (k, (a, b)) in got.iter().zip(&want).enumerate() {
        assert_eq!(a, b, "line {k}");
    }
    // An unwritable place: one line in the panel, the run goes on.
    physics.send(Command::SaveCsv(dir.path().join("no/such/dir/run.csv")));
    let s = wait_for(&physics, "the error", |s| {
        s.notice.as_ref().is_some_and(|(_, e)| *e)
    });
    let (msg, _) = s.notice.unwrap();
    assert!(msg.contains("cannot write") && !msg.contains('\n'), "{msg}");
}

/// Pinned, a gain change starts a ghost from the initial state with the
/// new gain beside the live run, which keeps its gains: the ghost equals
/// `simulate` of the changed scenario, bit for bit.
#[test]
fn the_ghost_of_a_pinned_run_equals_simulate_of_the_changed_scenario() {
    let sc = shipped(1);
    let (physics, s0) = paused_physics(&sc);
    physics.send(Command::Pin(true));
    let mut changed = sc.clone();
    if let Mode::Taut(g) = &mut changed.controller.mode {
        g.kq = 9.0;
    }
    physics.send(Command::SetController(changed.controller));
    let (_, live) = run_to(&physics, 1.0);
    assert_eq!(
        live.controller, sc.controller,
        "the live run keeps its gains"
    );
    assert!(live.pinned);
    let s = wait_for(&physics, "the ghost at 1 s", |s| {
        s.ghost.as_ref().is_some_and(|g| g.sample.t >= 1.0 - 1e-9)
    });
    let g = s.ghost.unwrap();
    assert_eq!(g.controller, changed.controller);
    let mut reference = Vec::new();
    tetherquad::physics::run::run::<anyhow::Error>(&changed, 10, |s| {
        reference.push(s.clone());
        Ok(())
    })
    .unwrap();
    let r = &reference[100];
    assert_eq!(r.t, g.sample.t);
    assert_eq!(
        g.sample.link_ends, r.link_ends,
        "ghost = simulate, bit for bit"
    );
    assert_eq!(g.sample.tension, r.tension);
    let points: Vec<PlotPoint> = physics.drain_ghost_plots().collect();
    assert!(points.len() >= 100, "{}", points.len());
    for p in &points {
        let r = &reference[(p.t / 0.01).round() as usize];
        assert_eq!((p.t, p.x), (r.t, [r.x.x, r.x.y, r.x.z]));
    }
    // And the live run is the scenario's own.
    let own = simulation_after(&sc, live.steps).sample();
    assert_eq!(live.sample.link_ends, own.link_ends);
    assert!(s0.steps < 100);
    physics.send(Command::Pin(false));
    wait_for(&physics, "unpinned", |s| !s.pinned && s.ghost.is_none());
}

/// The record button's encoder: N frames make an MP4 of N frames of the
/// view's size (ffprobe, not our code, counts them) and a GIF of N frames;
/// nothing is under the final name before the end; a bad place is one line.
#[test]
fn recording_n_frames_writes_an_mp4_and_a_gif_of_n_frames() {
    use tetherquad::app::record::{Format, Recorder};
    use tetherquad::render::offscreen::Frame;
    let dir = tempfile::tempdir().unwrap();
    let (w, h, n) = (96u32, 64u32, 12u8);
    let frame = |k: u8| Frame {
        width: w,
        height: h,
        rgba: [k * 20, 255 - k * 20, 128, 255].repeat((w * h) as usize),
    };
    for format in [Format::Mp4, Format::Gif] {
        let path = dir.path().join(format!("view.{}", format.extension()));
        let mut r = Recorder::start(&path, format, (w, h), 25.0).unwrap();
        for k in 0..n {
            r.push(frame(k)).unwrap();
        }
        assert!(!path.exists(), "only complete files get the final name");
        assert_eq!(r.finish().unwrap(), u64::from(n));
        match format {
            Format::Mp4 => assert_eq!(probe(&path), (w, h, u32::from(n))),
            Format::Gif => {
                use image::AnimationDecoder;
                let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
                let frames = image::codecs::gif::GifDecoder::new(file)
                    .unwrap()
                    .into_frames()
                    .collect_frames()
                    .unwrap();
                assert_eq!(frames.len(), usize::from(n));
                assert_eq!(frames[0].buffer().dimensions(), (w, h));
            }
        }
    }
    let mut r = Recorder::start(&dir.path().join("v.mp4"), Format::Mp4, (w, h), 25.0).unwrap();
    let e = r.push(Frame {
        width: 2,
        height: 2,
        rgba: vec![0; 16],
    });
    assert!(e.is_err_and(|e| e.to_string().contains("changed size")));
    let bad = Recorder::start(&dir.path().join("no/such/v.gif"), Format::Gif, (w, h), 25.0)
        .and_then(|mut r| {
            r.push(frame(0))?;
            r.finish()
        });
    let msg = format!("{:#}", bad.unwrap_err());
    assert!(!msg.contains('\n') && msg.contains("v.gif"), "{msg}");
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

/// With wind, gusts and drag, and with a ship's heaving ground station
/// (SPEC §6), a recorded instant still resumes exactly, and the samples the
/// timeline gives back (what "save run as CSV" writes) are the run's own
/// rows, wind and anchor columns included.
#[test]
fn the_timeline_is_exact_in_wind_and_on_a_moving_ground_station() {
    use tetherquad::app::timeline::Timeline;
    for file in ["wind-flexible-n5.toml", "ship-flexible-n5.toml"] {
        let text = std::fs::read_to_string(format!(
            "{}/assets/scenarios/{file}",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        let sc = Scenario::from_toml(&text).unwrap();
        let mut sim = Simulation::from_scenario(&sc).unwrap();
        let mut timeline = Timeline::new(sim.model.n());
        let mut rows = Vec::new();
        let row = |sim: &mut Simulation| {
            let mut line = String::new();
            tetherquad::csv::row(&sim.sample(), &mut line);
            line
        };
        timeline.record(&sim, sc.dt, None);
        rows.push(row(&mut sim));
        while sim.steps < 2000 {
            sim.step().unwrap();
            if sim.steps.is_multiple_of(10) {
                timeline.record(&sim, sc.dt, None);
                rows.push(row(&mut sim));
            }
        }
        let mut replayed = Vec::new();
        timeline.for_each_sample(|s| {
            let mut line = String::new();
            tetherquad::csv::row(s, &mut line);
            replayed.push(line);
        });
        assert_eq!(replayed, rows, "{file}: the saved rows are the run's");
        let k = timeline.nearest(1.0).unwrap();
        let mut resumed = timeline.get(k).unwrap().simulation();
        while resumed.steps < 2000 {
            resumed.step().unwrap();
            if resumed.steps.is_multiple_of(10) {
                let r = timeline
                    .get(k + (resumed.steps - 1000) as usize / 10)
                    .unwrap();
                assert_eq!(r.state, resumed.state, "{file}: step {}", resumed.steps);
            }
        }
        assert_eq!(resumed.state, sim.state);
    }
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

/// A recording keeps the speed of the window: frames held while the
/// window is slower than the file's rate, dropped while it is faster
/// (ffprobe counts the file's frames: 1 s at 25 fps is 26 frames).
#[test]
fn a_recording_plays_at_the_speed_of_the_window() {
    use std::time::Duration;
    use tetherquad::app::record::{Format, Recorder};
    use tetherquad::render::offscreen::Frame;
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (64u32, 48u32);
    let frame = || Frame {
        width: w,
        height: h,
        rgba: [40, 200, 90, 255].repeat((w * h) as usize),
    };
    for (window_fps, seconds) in [(10.0, 1.0), (60.0, 1.0), (25.0, 2.0)] {
        let path = dir.path().join(format!("v{window_fps}.mp4"));
        let mut r = Recorder::start(&path, Format::Mp4, (w, h), 25.0).unwrap();
        let shown = (seconds * window_fps) as u32;
        let mut queued = 0;
        for k in 0..=shown {
            let at = Duration::from_secs_f64(f64::from(k) / window_fps);
            queued += r.push_at(frame(), at).unwrap();
        }
        let expected = (seconds * 25.0) as u64 + 1;
        assert_eq!(queued, expected, "window at {window_fps} fps");
        assert_eq!(r.finish().unwrap(), expected);
        assert_eq!(
            probe(&path),
            (w, h, expected as u32),
            "window at {window_fps} fps"
        );
    }
}

/// Issue 21, item 3: a flexible chain of 150 links is built off the physics
/// thread: meanwhile the snapshots keep coming, say what is computed and
/// claim no rate; then the run has 150 links. A later reset supersedes a
/// solve still under way.
#[test]
fn a_long_flexible_chain_computes_its_lqr_off_the_physics_thread() {
    let fig5 = shipped(3);
    let long = |n: usize, q: f64| {
        let mut f = fig5.file.clone();
        tetherquad::app::panel::set_tether(&mut f, n as u32, 0.3, 5.0);
        f.controller.flexible.as_mut().unwrap().lqr_q = q;
        Scenario::from_file(f).unwrap()
    };
    let physics = PhysicsThread::spawn(fig5.clone(), Rate::Factor(1.0)).unwrap();
    wait_for(&physics, "running", |s| s.steps > 0);
    physics.send(Command::Reset(Box::new(long(150, 1.5))));
    let s = wait_for(&physics, "the solve under way", |s| {
        s.computing.as_ref().is_some_and(|c| c.progress.is_some())
    });
    let c = s.computing.clone().unwrap();
    assert_eq!(c.links, 150);
    assert_eq!(s.sample.q.len(), 5, "the old run is shown meanwhile");
    let later = wait_for(&physics, "a second of it", |s| {
        s.computing.as_ref().is_some_and(|c| c.elapsed > 1.0)
    });
    assert_eq!(later.steps_per_second, 0.0, "no rate while nothing runs");
    assert_eq!(later.steps, s.steps, "and nothing runs");
    // Superseded: a reset to a short chain wins at once.
    physics.send(Command::Reset(Box::new(long(3, 1.5))));
    let s = wait_for(&physics, "3 links", |s| s.sample.q.len() == 3);
    assert!(s.computing.is_none());
    // And the superseded solve was cancelled, not left to finish: well past
    // the time a whole 150-link solve takes here (3.5 s in a debug build),
    // its gain never reached the cache.
    std::thread::sleep(Duration::from_secs_f64((7.0 - c.elapsed).max(0.0)));
    let superseded = long(150, 1.5);
    assert!(
        !tetherquad::physics::linearization::lqr_cached(&superseded.model, 1.5, 1.0),
        "the superseded solve ran to its end"
    );
    // Now one that completes (in debug builds a few seconds).
    physics.send(Command::Reset(Box::new(long(60, 2.5))));
    let s = wait_for(&physics, "60 links running", |s| {
        s.sample.q.len() == 60 && s.steps > 10
    });
    assert!(s.computing.is_none() && s.error.is_none(), "{:?}", s.error);
    assert_eq!(s.controller_commands, 3);
}

/// Wind set on a run, then pinned and a gain changed: the ghost runs the
/// changed gains in that wind from t = 0, bit for bit what `simulate` gives
/// for the scenario with both; the live run keeps its gains.
#[test]
fn the_ghost_runs_in_the_environment_set_before_it() {
    let sc = shipped(1);
    let (physics, _) = paused_physics(&sc);
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("length = 5.0\n", "length = 5.0\ndiameter = 0.004\n")
        + "\n[environment.wind]\nmean = [0.0, 6.0, 0.0]\n";
    let windy = Scenario::from_toml(&text).unwrap();
    physics.send(Command::SetEnvironment(Box::new(windy.environment.clone())));
    physics.send(Command::Pin(true));
    let mut changed = windy.clone();
    if let Mode::Taut(g) = &mut changed.controller.mode {
        g.kq = 9.0;
    }
    physics.send(Command::SetController(changed.controller));
    let (_, live) = run_to(&physics, 0.5);
    assert_eq!(
        live.controller, sc.controller,
        "the live run keeps its gains"
    );
    let s = wait_for(&physics, "the ghost at 0.5 s", |s| {
        s.ghost.as_ref().is_some_and(|g| g.sample.t >= 0.5 - 1e-9)
    });
    let g = s.ghost.unwrap();
    let mut reference = None;
    tetherquad::physics::run::run::<anyhow::Error>(&changed, 1, |s| {
        if (s.t - g.sample.t).abs() < 1e-12 {
            reference = Some(s.clone());
        }
        Ok(())
    })
    .unwrap();
    let r = reference.expect("the reference at the ghost's time");
    assert_eq!(
        g.sample.link_ends, r.link_ends,
        "ghost = simulate in the wind"
    );
    assert_eq!(g.sample.wind, r.wind);
    assert!((r.wind - V3::new(0.0, 6.0, 0.0)).norm() < 1e-12);
}

/// `SetRate` paces the run at the factor asked (simulated seconds per wall
/// second, measured by the thread over a second), `Max` runs faster than
/// that; `Live` leaves a scrubbed instant for the running one.
#[test]
fn set_rate_paces_the_run_and_live_leaves_the_scrub() {
    let sc = shipped(0);
    let physics = PhysicsThread::spawn(sc.clone(), Rate::Factor(1.0)).unwrap();
    physics.send(Command::SetRate(Rate::Factor(0.5)));
    let s = wait_for(&physics, "a measured rate at 0.5×", |s| {
        s.rate == Rate::Factor(0.5) && s.measured_rate > 0.0 && s.sample.t > 1.2
    });
    assert!(
        (s.measured_rate - 0.5).abs() < 0.1,
        "0.5× measured {}",
        s.measured_rate
    );
    physics.send(Command::SetRate(Rate::Max));
    let fast = wait_for(&physics, "a measured rate at max", |s| {
        s.rate == Rate::Max && s.measured_rate > 2.0
    });
    assert!(fast.measured_rate > 2.0);
    // Live: pause, scrub back, then back to the running instant.
    physics.send(Command::Pause(true));
    let paused = wait_for(&physics, "paused", |s| s.paused);
    // (At max rate the timeline keeps the recent span only.)
    let start = paused.timeline.unwrap().start;
    physics.send(Command::Scrub(start + 0.5));
    let scrubbed = wait_for(&physics, "scrubbed", |s| {
        s.timeline.and_then(|i| i.shown).is_some()
    });
    assert!(scrubbed.sample.t < paused.sample.t - 0.1);
    physics.send(Command::Live);
    let live = wait_for(&physics, "live again", |s| {
        s.timeline.is_some_and(|i| i.shown.is_none())
    });
    assert_eq!(
        live.sample.t, paused.sample.t,
        "the running instant, not the scrubbed one"
    );
}
