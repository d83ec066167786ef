//! Every link count the panel offers, at the step the window picks for it.

use super::*;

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
