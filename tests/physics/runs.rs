//! Runs: the same bits every time, record_every, sweep metrics, divergence
//! named, the samples' columns.

use super::*;

#[test]
fn runs_are_bit_identical_and_record_every_shares_rows() {
    let sc = scenario("fig3-taut-n5-T10.toml");
    let mut short = sc.clone();
    short.duration = 1.0;
    let run = |k: u64| {
        let mut text = String::new();
        tetherquad::physics::run::run::<anyhow::Error>(&short, k, |s| {
            tetherquad::csv::row(s, &mut text);
            Ok(())
        })
        .unwrap();
        text
    };
    let (a, b) = (run(1), run(1));
    assert_eq!(a, b);
    let every10 = run(10);
    let rows1: Vec<&str> = a.lines().collect();
    for (j, row) in every10.lines().enumerate() {
        assert_eq!(row, rows1[j * 10], "row {j} of --record-every 10");
    }
}

/// The window's n = 100 benchmark scenario stays a valid scenario that runs.
#[test]
fn benchmark_scenario_loads() {
    let path = format!("{}/bench/taut-n100.toml", env!("CARGO_MANIFEST_DIR"));
    let sc = Scenario::load(std::path::Path::new(&path)).expect("bench/taut-n100.toml");
    assert_eq!(sc.model.n(), 100);
    let mut sim = Simulation::from_scenario(&sc).unwrap();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    assert!(sim.state.is_finite());
}

/// `sweep`'s metrics against a recomputation from the run's own samples
/// (every 10th step, as `summarize` samples): the tension range, the RMS
/// and largest lateral deviation relative to a moving anchor, the final
/// position error; and x_3's deviation is NaN where x_3 is the vehicle.
#[test]
fn sweep_metrics_are_those_of_the_recorded_run() {
    use tetherquad::physics::run::run;
    use tetherquad::sweep::summarize;
    let truck = scenario("truck-taut-n10.toml");
    let mut three = scenario("fig3-taut-n5-T10.toml");
    three.file.tether.links = 3;
    three.file.initial.directions = Some(vec![[1.0, 0.0, 0.0]; 3]);
    three.file.initial.angular_velocities = Some(vec![[0.0; 3]; 3]);
    three.file.simulation.duration = 6.0;
    let three = Scenario::from_file(three.file.clone()).unwrap();
    for s in [&truck, &three] {
        let n = s.model.n();
        let mut rows = Vec::new();
        run::<anyhow::Error>(s, 10, |x| {
            rows.push(x.clone());
            Ok(())
        })
        .unwrap();
        let late: Vec<_> = rows.iter().filter(|r| r.t >= 5.0 - 1e-9).collect();
        let (lo, hi) = late.iter().fold((f64::MAX, f64::MIN), |(a, b), r| {
            (a.min(r.tension), b.max(r.tension))
        });
        let lateral = |r: &tetherquad::physics::sim::Sample, p: &V3| {
            let (p, x) = (p - r.anchor, r.x - r.anchor);
            let d = x / x.norm();
            (p - d * p.dot(&d)).norm()
        };
        let rms = |k: usize| {
            (late
                .iter()
                .map(|r| lateral(r, &r.link_ends[k]).powi(2))
                .sum::<f64>()
                / late.len() as f64)
                .sqrt()
        };
        let max_lat = late
            .iter()
            .flat_map(|r| r.link_ends[..n - 1].iter().map(move |p| lateral(r, p)))
            .fold(0.0, f64::max);
        let last = rows.last().unwrap();
        let x_d = last.control.x_d.unwrap();
        let got = summarize(s).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
        assert!(
            close(got.tension_range, hi - lo),
            "{} vs {}",
            got.tension_range,
            hi - lo
        );
        assert!(
            close(got.max_lateral, max_lat),
            "{} vs {max_lat}",
            got.max_lateral
        );
        assert!(
            close(got.lateral_rms.0, rms(0)),
            "{:?} vs {}",
            got.lateral_rms,
            rms(0)
        );
        assert!(close(got.position_error, (last.x - x_d).norm()));
        if n >= 4 {
            assert!(close(got.lateral_rms.1, rms(2)) && got.lateral_rms.1 > 1e-3);
        } else {
            // x_3 is the vehicle: on the line by construction.
            assert!(got.lateral_rms.1.is_nan(), "{:?}", got.lateral_rms);
            assert!(rms(2) < 1e-12);
        }
    }
}

/// A run that diverges says why, and names a step to try only when its
/// step is past the chain's stable one: Fig. 3 at n = 50 and dt = 1 ms (far
/// past it) gets the hint; a vehicle spun up to 2e4 rad/s at a stable step
/// (body rate past `MAX_RATE` while everything stays finite) does not.
#[test]
fn a_divergence_names_a_step_to_try_only_when_the_step_is_too_large() {
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("links = 1", "links = 60")
    .replace(
        "directions = [[1.0, 0.0, 0.0]]",
        "hanging = [2.0, 0.0, -1.0]",
    )
    .replace("angular_velocities = [[0.0, 0.0, 0.0]]\n", "");
    let s = Scenario::from_toml(&text).unwrap();
    let mut sim = Simulation::from_scenario(&s).unwrap();
    let e = (0..20000)
        .find_map(|_| sim.step().err())
        .expect("60 links at 1 ms diverge")
        .to_string();
    assert!(e.contains("try [simulation] dt"), "{e}");
    let spun = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("[initial]", "[initial]\nbody_rate = [0.0, 0.0, 2.0e4]")
    .replace("mode = \"taut\"", "mode = \"none\"");
    let s = Scenario::from_toml(&spun).unwrap();
    let mut sim = Simulation::from_scenario(&s).unwrap();
    let e = sim.step().unwrap_err().to_string();
    assert!(e.contains("the body rate reached 2.000e4 rad/s"), "{e}");
    assert!(!e.contains("try"), "{e}");
}

/// A link spun past `MAX_RATE` at a stable step stops the run and names
/// the link (its state still finite).
#[test]
fn a_link_spinning_past_the_bound_stops_the_run_and_is_named() {
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(
        "angular_velocities = [[0.0, 0.0, 0.0]]",
        "angular_velocities = [[0.0, 2.0e4, 0.0]]",
    )
    .replace("mode = \"taut\"", "mode = \"none\"");
    let s = Scenario::from_toml(&text).unwrap();
    let mut sim = Simulation::from_scenario(&s).unwrap();
    let e = sim.step().unwrap_err().to_string();
    assert!(e.contains("link 1 spins at 2.000e4 rad/s"), "{e}");
}

/// What a sample reports is what the step applies: during the window's
/// impulse (a force on the vehicle), the sample's tension is the sweep's
/// for the thrust plus that force; on a moving ground station its x_d is
/// inertial, the anchor plus the law's relative `L q_d`.
#[test]
fn a_sample_reports_the_disturbance_and_an_inertial_x_d() {
    let mut sim = Simulation::from_scenario(&scenario("fig3-taut-n5-T10.toml")).unwrap();
    for _ in 0..500 {
        sim.step().unwrap();
    }
    let push = V3::new(3.0, -2.0, 1.0);
    sim.disturb(push, 0.5);
    let smp = sim.sample();
    let mut d = Dynamics::new(sim.model.n());
    let mut acc = ChainAccel::new(sim.model.n());
    d.chain(
        &sim.model,
        &sim.state.q,
        &sim.state.omega,
        &(smp.control.u + push),
        &mut acc,
    );
    assert_eq!(smp.tension, acc.tension(&sim.state.q));
    let mut quiet = Dynamics::new(sim.model.n());
    quiet.chain(
        &sim.model,
        &sim.state.q,
        &sim.state.omega,
        &smp.control.u,
        &mut acc,
    );
    assert!(
        (smp.tension - acc.tension(&sim.state.q)).abs() > 0.1,
        "the push changes the tension"
    );
    // The truck: x_d − p0 is L q_d.
    let s = scenario("truck-taut-n10.toml");
    let mut sim = Simulation::from_scenario(&s).unwrap();
    for _ in 0..700 {
        sim.step().unwrap();
    }
    let smp = sim.sample();
    assert!(
        smp.anchor.norm() > 1.0,
        "the truck has moved: {:?}",
        smp.anchor
    );
    let rel = smp.control.x_d.unwrap() - smp.anchor;
    let want = smp.control.q_d.unwrap() * s.model.tether_length();
    assert!((rel - want).norm() < 1e-12, "{rel:?} vs {want:?}");
}

/// The drag arrows' forces a sample carries are the environment's own for
/// the state sampled (one per link), and none without tether drag.
#[test]
fn a_sample_carries_each_links_drag_when_the_tether_has_drag() {
    let s = scenario("wind-taut-n5.toml");
    let mut sim = Simulation::from_scenario(&s).unwrap();
    for _ in 0..300 {
        sim.step().unwrap();
    }
    let smp = sim.sample();
    let mut want = Vec::new();
    s.environment
        .clone()
        .link_drags(&sim.model, &sim.state, sim.t, &mut want);
    assert_eq!(smp.link_drag.len(), sim.model.n());
    assert_eq!(smp.link_drag, want);
    assert!(want.iter().all(|f| f.norm() > 1e-4), "{want:?}");
    let still = scenario("fig3-taut-n5-T10.toml");
    let mut sim = Simulation::from_scenario(&still).unwrap();
    sim.step().unwrap();
    assert!(sim.sample().link_drag.is_empty());
    // Wind on the vehicle, none on a tether of no diameter: no arrows.
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/wind-taut-n5.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("diameter = 0.004", "diameter = 0.0");
    let bare = Scenario::from_toml(&text).unwrap();
    let mut sim = Simulation::from_scenario(&bare).unwrap();
    sim.step().unwrap();
    let smp = sim.sample();
    assert!(
        smp.wind.norm() > 1.0 && smp.link_drag.is_empty(),
        "{:?}",
        smp.link_drag
    );
}
