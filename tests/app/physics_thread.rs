//! The physics thread: disturbances, pause and step, divergence and crashes,
//! the plots across resets, the mouse pull, off-thread LQR solves, pacing.

use super::*;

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
