//! The timeline: recorded instants resume exactly, scrubbing and branches, the
//! run saved as CSV, the pinned run's ghost.

use super::*;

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
