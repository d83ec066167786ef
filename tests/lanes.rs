//! Scenarios in SIMD lanes (issue 23): every lane of a batch is its single
//! run, bit for bit, for chains that differ in everything but n; a lane
//! that diverges stops alone with its single run's error; what cannot go in
//! lanes runs alone with the same results.

use tetherquad::csv;
use tetherquad::physics::run::{self, lane_groups, lanes_fit, run_group};
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::{LaneError, Lanes, SimError, Simulation, WIDTH};

/// A chain of `n` links released from a tilted, bent line, with the
/// controller section `controller` (TOML), masses, lengths and rates that
/// vary with `k`.
fn chain(n: usize, k: usize, controller: &str, dt: f64, duration: f64) -> Scenario {
    let text = chain_text(n, k, controller, dt, duration);
    Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn chain_text(n: usize, k: usize, controller: &str, dt: f64, duration: f64) -> String {
    let f = |i: usize, s: f64| 1.0 + s * (((i * 7 + k * 3) % 5) as f64);
    let dirs: Vec<String> = (0..n)
        .map(|i| {
            format!(
                "[{}, {}, 1.0]",
                0.1 * f(i, 0.5),
                -0.05 * (i as f64) + 0.02 * k as f64
            )
        })
        .collect();
    let rates: Vec<String> = (0..n)
        .map(|i| format!("[{}, {}, 0.0]", 0.3 * f(i, 0.2) - 0.4, 0.1 * k as f64))
        .collect();
    let masses: Vec<String> = (0..n).map(|i| format!("{}", 0.06 * f(i, 0.3))).collect();
    let lengths: Vec<String> = (0..n).map(|i| format!("{}", 1.0 * f(i, 0.1))).collect();
    format!(
        r#"[quadrotor]
mass = {}
inertia = [0.0043, 0.0045, 0.0080]
[tether]
links = {n}
link_masses = [{}]
link_lengths = [{}]
[initial]
directions = [{}]
angular_velocities = [{}]
attitude = [0.9, 0.3, -0.3, 0.1]
body_rate = [0.3, -0.2, {}]
{controller}
[simulation]
dt = {dt}
duration = {duration}
"#,
        0.755 + 0.05 * k as f64,
        masses.join(", "),
        lengths.join(", "),
        dirs.join(", "),
        rates.join(", "),
        0.1 * k as f64,
    )
}

fn shipped(name: &str) -> Scenario {
    Scenario::load(std::path::Path::new(&format!(
        "assets/scenarios/{name}.toml"
    )))
    .unwrap()
}

const NONE_FULL: &str = "[controller]\nmode = \"none\"\nmodel = \"full\"";
const NONE_SIMPLE: &str = "[controller]\nmode = \"none\"\nmodel = \"simplified\"";
const OPEN_FULL: &str = "[controller]\nmode = \"open-loop\"\nmodel = \"full\"\n[controller.open_loop]\nf = 11.0\nmoment = [0.001, -0.002, 0.0005]";
const OPEN_SIMPLE: &str = "[controller]\nmode = \"open-loop\"\nmodel = \"simplified\"\n[controller.open_loop]\nthrust = [0.5, -0.3, -10.3]";

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every recorded row of each scenario, as `run` records it alone.
fn single(s: &Scenario, every: u64) -> (Vec<Vec<u64>>, Option<SimError>) {
    let mut rows = Vec::new();
    let mut v = Vec::new();
    let end = run::run::<tetherquad::physics::controller::ControllerError>(s, every, |smp| {
        csv::values(smp, &mut v);
        rows.push(bits(&v));
        Ok(())
    })
    .unwrap();
    (rows, end)
}

fn grouped(group: &[&Scenario], every: u64) -> (Vec<Vec<Vec<u64>>>, Vec<Option<SimError>>) {
    let mut rows = vec![Vec::new(); group.len()];
    let mut v = Vec::new();
    let ends =
        run_group::<tetherquad::physics::controller::ControllerError>(group, every, |k, smp| {
            csv::values(smp, &mut v);
            rows[k].push(bits(&v));
            Ok(())
        });
    (rows, ends.into_iter().map(|e| e.unwrap()).collect())
}

#[test]
fn every_lane_is_its_single_run_bit_for_bit() {
    for n in [1usize, 3, 8] {
        // A lane group (four chains, eight in a build for AVX-512 or with
        // `--features lanes8`) that shares only n: masses, lengths,
        // vehicle, shape, rates, controller mode and model, and the time
        // step. Lane 1's limits clip its thrust and moment.
        let limited = chain_text(n, 1, OPEN_FULL, 2e-3, 1.0).replace(
            "[quadrotor]\n",
            "[quadrotor]\nmax_thrust = 10.5\nmax_moment = 0.0015\n",
        );
        let mut scs = vec![
            chain(n, 0, NONE_FULL, 1e-3, 0.5),
            Scenario::from_toml(&limited).unwrap(),
            chain(n, 2, NONE_SIMPLE, 1e-3, 0.5),
            chain(n, 3, OPEN_SIMPLE, 5e-4, 0.25),
        ];
        let modes = [OPEN_FULL, NONE_FULL, OPEN_SIMPLE, NONE_SIMPLE];
        scs.extend((4..WIDTH).map(|k| chain(n, k, modes[k % 4], 1e-3, 0.5)));
        assert_eq!(scs.len(), WIDTH);
        assert!(scs.iter().all(lanes_fit));
        let refs: Vec<&Scenario> = scs.iter().collect();
        assert!(run::in_lanes(&refs).is_some(), "they go in lanes");
        assert_eq!(lane_groups(&refs, 1), vec![(0..WIDTH).collect::<Vec<_>>()]);
        let (rows, ends) = grouped(&refs, 7);
        for (k, s) in scs.iter().enumerate() {
            let (want, end) = single(s, 7);
            assert_eq!(end, None);
            assert_eq!(ends[k], None);
            assert_eq!(
                want.len(),
                73,
                "500 steps: the initial row, 71 every 7th, the last"
            );
            assert_eq!(rows[k].len(), want.len(), "n = {n}, lane {k}");
            for (r, (a, b)) in rows[k].iter().zip(&want).enumerate() {
                assert_eq!(a, b, "n = {n}, lane {k}, row {r}");
            }
        }
    }
}

#[test]
fn the_lanes_state_is_the_single_step_s_after_every_step() {
    let scs: Vec<Scenario> = [NONE_FULL, OPEN_FULL, OPEN_SIMPLE]
        .iter()
        .enumerate()
        .map(|(k, c)| chain(5, k, c, 1e-3, 1.0))
        .collect();
    let mut alone: Vec<Simulation> = scs
        .iter()
        .map(|s| Simulation::from_scenario(s).unwrap())
        .collect();
    let mut sims = alone.clone();
    let mut lanes = Lanes::new(&sims).unwrap();
    for _ in 0..300 {
        let errs = lanes.step(&mut sims);
        lanes.sync(&mut sims);
        for (k, (a, b)) in alone.iter_mut().zip(&sims).enumerate() {
            a.step().unwrap();
            assert!(errs[k].is_none());
            assert_eq!(a.steps, b.steps);
            assert_eq!(a.t.to_bits(), b.t.to_bits());
            let s = |sim: &Simulation| {
                let st = &sim.state;
                let mut v: Vec<f64> =
                    st.q.iter()
                        .chain(&st.omega)
                        .flat_map(|x| x.iter().copied())
                        .collect();
                v.extend(st.r.iter());
                v.extend(st.big_omega.iter());
                bits(&v)
            };
            assert_eq!(s(a), s(b), "lane {k} after step {}", a.steps);
        }
    }
    // The run moved: a chain released bent swings (not a test of nothing).
    let q0 = &scs[0].initial.q;
    assert!((sims[0].state.q[0] - q0[0]).norm() > 1e-2);
}

#[test]
fn a_diverging_lane_stops_alone_with_its_single_run_s_error() {
    // dt = 0.2 s is far past RK4's stable step for 1 m links (the lane
    // blows up); the same 50 steps as the others.
    let scs = [
        chain(4, 0, NONE_FULL, 1e-3, 0.05),
        chain(4, 1, NONE_FULL, 0.2, 10.0),
        chain(4, 2, OPEN_FULL, 1e-3, 0.05),
    ];
    let refs: Vec<&Scenario> = scs.iter().collect();
    assert!(run::in_lanes(&refs).is_some(), "they go in lanes");
    let (rows, ends) = grouped(&refs, 1);
    let (want, end) = single(&scs[1], 1);
    let Some(SimError::Diverged { t, reason }) = end else {
        panic!("the premise: dt = 0.2 s diverges alone");
    };
    assert!(want.len() < 51, "it stopped before its end");
    assert_eq!(ends[1], Some(SimError::Diverged { t, reason }));
    assert_eq!(rows[1], want, "the diverging lane's rows up to its stop");
    for k in [0, 2] {
        let (want, end) = single(&scs[k], 1);
        assert_eq!((end, &ends[k]), (None, &None));
        assert_eq!(rows[k].len(), 51);
        assert_eq!(rows[k], want, "lane {k} went on as alone");
    }
}

#[test]
fn what_cannot_share_lanes_runs_alone_with_the_same_results() {
    let taut = shipped("fig3-taut-n5-T10");
    assert!(!lanes_fit(&taut), "a taut controller does not go in lanes");
    // The ground's contact: alone.
    let text = chain_text(3, 1, NONE_FULL, 1e-3, 0.2);
    let grounded = Scenario::from_toml(
        &(text + "[ground]\nheight = 3.0\nstiffness = 2.0e3\ndamping = 20.0\nfriction = 0.5\n"),
    )
    .unwrap();
    assert!(!lanes_fit(&grounded));
    let plain = chain(3, 0, NONE_FULL, 1e-3, 0.2);
    // Different n, different step counts, a closed loop: each alone.
    let other_n = chain(4, 0, NONE_FULL, 1e-3, 0.2);
    let other_steps = chain(3, 2, NONE_FULL, 1e-3, 0.3);
    for group in [
        vec![&plain, &other_n],
        vec![&plain, &other_steps],
        vec![&plain, &taut],
        vec![&plain, &grounded],
    ] {
        assert!(run::in_lanes(&group).is_none());
        let (rows, ends) = grouped(&group, 10);
        for (k, s) in group.iter().enumerate() {
            let (want, end) = single(s, 10);
            assert_eq!(ends[k], end);
            assert_eq!(rows[k], want);
        }
    }
    let sims: Vec<Simulation> = [&plain, &other_n]
        .iter()
        .map(|s| Simulation::from_scenario(s).unwrap())
        .collect();
    assert_eq!(Lanes::new(&sims).err(), Some(LaneError::Links(3, 4)));
    assert_eq!(Lanes::new(&[]).err(), Some(LaneError::Count(0)));
    let taut3 = chain(
        3,
        0,
        "[controller]\nmode = \"taut\"\nmodel = \"full\"\n[controller.taut]\ndirection = [0.0, 0.0, -1.0]",
        1e-3,
        0.2,
    );
    let sims = vec![
        Simulation::from_scenario(&plain).unwrap(),
        Simulation::from_scenario(&taut3).unwrap(),
    ];
    assert_eq!(Lanes::new(&sims).err(), Some(LaneError::NotReady(1)));
}

#[test]
fn groups_take_same_n_runs_that_fit_a_lane_width_at_a_time() {
    let a: Vec<Scenario> = (0..6).map(|k| chain(3, k, NONE_FULL, 1e-3, 0.1)).collect();
    let b = chain(5, 0, NONE_FULL, 1e-3, 0.1);
    let taut = shipped("fig3-taut-n5-T10");
    let mut refs: Vec<&Scenario> = a.iter().collect();
    refs.insert(2, &b);
    refs.insert(4, &taut);
    // 0,1,3,5,6,7 are the n = 3 chains; 2 the n = 5 one; 4 the taut run.
    let groups = lane_groups(&refs, 1);
    let want = if WIDTH == 4 {
        vec![vec![0, 1, 3, 5], vec![2], vec![4], vec![6, 7]]
    } else {
        vec![vec![0, 1, 3, 5, 6, 7], vec![2], vec![4]]
    };
    assert_eq!(groups, want, "{WIDTH} lanes");
    // With more threads than full groups and the taut run would feed:
    // smaller groups, as many as the threads the taut run leaves (3).
    let groups = lane_groups(&refs, 4);
    assert_eq!(groups, vec![vec![0, 1, 3], vec![2], vec![4], vec![5, 6, 7]]);
    // Eight threads for seven runs that fit: each alone.
    assert_eq!(lane_groups(&refs, 8).len(), 8);
    // Every index once.
    let mut all: Vec<usize> = lane_groups(&refs, 3).concat();
    all.sort();
    assert_eq!(all, (0..8).collect::<Vec<_>>());
}

#[test]
fn a_sweep_s_summaries_in_lanes_are_those_of_single_runs() {
    use tetherquad::sweep::{Summary, summarize, summarize_group};
    fn fields(s: &Summary) -> (Vec<u64>, Option<SimError>) {
        let v = [
            s.e_q,
            s.e_r,
            s.tension_error,
            s.max_tension,
            s.lateral_rms.0,
            s.lateral_rms.1,
            s.settling_time,
            s.max_lateral,
            s.tension_range,
            s.max_moment,
            s.position_error,
            s.simulated_seconds,
        ];
        (bits(&v), s.diverged.clone())
    }
    // Past 5 s, where the lateral statistics start; the second diverges.
    let scs = [
        chain(4, 0, OPEN_FULL, 2e-3, 5.5),
        chain(4, 1, NONE_FULL, 0.2, 550.0),
        chain(4, 2, OPEN_SIMPLE, 2e-3, 5.5),
        chain(4, 3, NONE_SIMPLE, 2e-3, 5.5),
    ];
    let refs: Vec<&Scenario> = scs.iter().collect();
    assert!(run::in_lanes(&refs).is_some(), "they go in lanes");
    let together = summarize_group(&refs);
    for (k, s) in scs.iter().enumerate() {
        let alone = summarize(s).unwrap();
        let got = together[k].as_ref().unwrap();
        assert_eq!(fields(got), fields(&alone), "lane {k}");
        assert_eq!(alone.diverged.is_some(), k == 1);
        assert!(
            alone.lateral_rms.1.is_finite() || k == 1,
            "lane {k} gathered after 5 s"
        );
    }
}

/// What lets the lanes (and a single open-loop step) skip `evaluate`: its
/// output is `open_loop_output`'s, bit for bit, for both modes, both
/// models, any attitude, with and without limits that clip.
#[test]
fn an_open_loop_s_output_is_evaluate_s_bit_for_bit() {
    use tetherquad::physics::controller::{
        Controller, ControllerConfig, Limits, Mode, ModelKind, OpenLoop,
    };
    use tetherquad::physics::model::Model;
    use tetherquad::physics::so3::{V3, exp_so3};
    use tetherquad::physics::state::State;
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 3, 0.3, 5.0).unwrap();
    let open = OpenLoop {
        thrust: V3::new(0.4, -0.2, -12.0),
        f: 12.5,
        moment: V3::new(0.02, -0.01, 0.005),
    };
    let limits = [
        Limits::default(),
        Limits {
            min_thrust: 1.0,
            max_thrust: Some(11.0),
            max_moment: Some(0.01),
        },
        Limits {
            min_thrust: -5.0,
            max_thrust: Some(20.0),
            max_moment: None,
        },
    ];
    let mut checked = 0;
    for mode in [Mode::None, Mode::OpenLoop(open)] {
        for kind in [ModelKind::Full, ModelKind::Simplified] {
            for lim in limits {
                let mut cfg = ControllerConfig::new(mode, kind);
                cfg.limits = lim;
                let mut state = State::upright(3);
                let mut c = Controller::new(cfg, &model, &state).unwrap();
                assert!(c.is_open_loop());
                for k in 0..10 {
                    let w = V3::new(0.3 * k as f64, -0.7 + 0.2 * k as f64, 0.1 * (k % 3) as f64);
                    state.r = exp_so3(&w);
                    let t = 0.01 * k as f64;
                    c.begin_step(t);
                    let a = c.evaluate(&model, t, &state);
                    let b = c.open_loop_output(&state.r);
                    assert_eq!(a, b);
                    assert_eq!(a.u.map(f64::to_bits), b.u.map(f64::to_bits));
                    assert_eq!(a.moment.map(f64::to_bits), b.moment.map(f64::to_bits));
                    assert_eq!(a.f.to_bits(), b.f.to_bits());
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 120);
}

/// A run switched from a closed loop to an open one mid-run steps as a run
/// that had the open loop from there: the closed loop's last sweep (its
/// feedforward's, which the integrator reuses) is forgotten, though an
/// open loop never evaluates again to forget it itself.
#[test]
fn a_switch_to_an_open_loop_forgets_the_closed_loop_s_sweep() {
    use tetherquad::physics::controller::{Controller, ControllerConfig, Mode};
    let fig3 = shipped("fig3-taut-n5-T10");
    let mut switched = Simulation::from_scenario(&fig3).unwrap();
    for _ in 0..100 {
        switched.step().unwrap();
    }
    let cfg = ControllerConfig::new(Mode::None, fig3.controller.model);
    let (model, state) = (switched.model.clone(), switched.state.clone());
    switched
        .controller
        .set_config(cfg, &model, &state, switched.t)
        .unwrap();
    let c = Controller::new(cfg, &model, &state).unwrap();
    let mut fresh = Simulation::new(model, c, state, switched.dt);
    for k in 0..50 {
        switched.step().unwrap();
        fresh.step().unwrap();
        let bits = |s: &Simulation| -> Vec<u64> {
            let st = &s.state;
            st.q.iter()
                .chain(&st.omega)
                .flat_map(|v| v.iter().map(|x| x.to_bits()))
                .collect()
        };
        assert_eq!(bits(&switched), bits(&fresh), "step {k} after the switch");
    }
    // And it may go in lanes, with the same steps.
    assert!(switched.lane_ready());
}

/// Wind (steady and Dryden gusts of different seeds), drag on the links and
/// the vehicle, and moving anchors (a truck, a heaving deck) in one batch:
/// each lane's loads are its own, computed at its own stage states, and
/// every row is its single run's, bit for bit.
#[test]
fn wind_gusts_and_moving_anchors_in_one_batch_are_each_lane_s_single_run() {
    let with = |k: usize, controller: &str, tether: &str, quad: &str, extra: &str| {
        let text = chain_text(4, k, controller, 1e-3, 0.4)
            .replace("[tether]\n", &format!("[tether]\n{tether}"))
            .replace("[quadrotor]\n", &format!("[quadrotor]\n{quad}"))
            + extra;
        Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
    };
    let drag = "diameter = 0.004\ndrag_coefficient = 1.2\n";
    let scs = [
        // A truck without drag: no loads (its lane takes the plain terms
        // in the loaded sweep), positions relative to a moving anchor.
        with(
            0,
            NONE_FULL,
            "",
            "",
            "[anchor]\nvelocity = [0.8, 0.0, 0.0]\n",
        ),
        with(
            1,
            OPEN_FULL,
            drag,
            "drag_area = 0.05\n",
            "[environment.wind]\nmean = [6.0, 1.0, 0.0]\n",
        ),
        with(
            2,
            NONE_SIMPLE,
            drag,
            "",
            "[environment.wind]\nmean = [4.0, 0.0, 0.0]\nturbulence = \"dryden\"\nintensity = 1.5\nseed = 3\n",
        ),
        with(
            3,
            NONE_FULL,
            drag,
            "",
            "[environment.wind]\nmean = [3.0, 0.0, 0.0]\nturbulence = \"dryden\"\nseed = 11\n\
             [anchor]\nvelocity = [0.8, 0.0, 0.0]\n[[anchor.harmonic]]\namplitude = [0.0, 0.0, 0.5]\nperiod = 2.0\n",
        ),
    ];
    assert!(scs.iter().all(lanes_fit));
    let refs: Vec<&Scenario> = scs.iter().collect();
    let (sims, _, _) = run::in_lanes(&refs).expect("they go in lanes");
    assert_eq!(
        sims.iter().map(|s| s.lane_ready()).collect::<Vec<_>>(),
        [true; 4]
    );
    let (rows, ends) = grouped(&refs, 5);
    for (k, s) in scs.iter().enumerate() {
        let (want, end) = single(s, 5);
        assert_eq!((end, &ends[k]), (None, &None));
        assert_eq!(rows[k].len(), want.len());
        for (r, (a, b)) in rows[k].iter().zip(&want).enumerate() {
            assert_eq!(a, b, "lane {k}, row {r}");
        }
    }
    // The loads act: lane 1 without its wind ends elsewhere.
    let still = chain(4, 1, OPEN_FULL, 1e-3, 0.4);
    let (calm, _) = single(&still, 5);
    let x = |row: &Vec<u64>| f64::from_bits(row[1]);
    assert!((x(rows[1].last().unwrap()) - x(calm.last().unwrap())).abs() > 1e-3);
}

/// `lanes_fit` (judged from the scenario, to group runs before they are
/// built) and `Simulation::lane_ready` (judged from the built run) agree
/// on every shipped scenario under the open loop `none`: a scenario that
/// fits but whose run is not ready would fall back silently, one that is
/// ready but does not fit would lose the lanes.
#[test]
fn the_scenario_s_and_the_run_s_test_for_lanes_agree() {
    let (mut fit, mut not) = (0, 0);
    for entry in std::fs::read_dir("assets/scenarios").unwrap() {
        let path = entry.unwrap().path();
        let sc = Scenario::load(&path).unwrap();
        let none = tetherquad::sweep::with_values(
            &sc.file,
            &[("controller.mode", toml::Value::String("none".into()))],
        );
        let Ok(none) = none else {
            continue;
        };
        for s in [&sc, &none] {
            let ready = Simulation::from_scenario(s).unwrap().lane_ready();
            assert_eq!(lanes_fit(s), ready, "{}", path.display());
            if ready {
                fit += 1;
            } else {
                not += 1;
            }
        }
    }
    assert!(
        fit >= 3 && not >= 3,
        "both kinds among the shipped: {fit} fit, {not} do not"
    );
}

/// `stop` (a front end's Ctrl+C) ends a run, alone or in lanes, right
/// before the step at which it first says yes: asked every `STOP_EVERY`
/// steps, yes at its third question, so each run ends after step
/// `3 STOP_EVERY − 1`, its rows the full run's up to there, bit for bit.
#[test]
fn stop_ends_runs_alone_and_in_lanes_after_the_last_whole_step() {
    use std::cell::Cell;
    type E = tetherquad::physics::controller::ControllerError;
    let every = run::STOP_EVERY;
    let last = 3 * every - 1;
    let scenarios: Vec<Scenario> = (0..WIDTH)
        .map(|k| chain(5, k, NONE_FULL, 1e-3, 2.0))
        .collect();
    let group: Vec<&Scenario> = scenarios.iter().collect();
    assert!(group[0].steps() > 3 * every);
    let (full, _) = grouped(&group, 1);
    let third = |asked: &Cell<u64>| {
        asked.set(asked.get() + 1);
        asked.get() >= 3
    };
    // In lanes: one question every STOP_EVERY steps for the whole group.
    let asked = Cell::new(0);
    let mut rows = vec![Vec::new(); group.len()];
    let mut v = Vec::new();
    let ends = run::run_group_until::<E>(
        &group,
        1,
        |k, smp| {
            csv::values(smp, &mut v);
            rows[k].push(bits(&v));
            Ok(())
        },
        &|| third(&asked),
    );
    assert_eq!(asked.get(), 3);
    for (k, (r, end)) in rows.iter().zip(ends).enumerate() {
        assert!(matches!(end, Ok(None)), "lane {k}");
        assert_eq!(
            r.len() as u64,
            last + 1,
            "lane {k}: the initial row and {last} steps"
        );
        assert_eq!(r[..], full[k][..r.len()], "lane {k}");
    }
    // Alone: the same for one run.
    let asked = Cell::new(0);
    let mut alone = Vec::new();
    let end = run::run_until::<E>(
        group[1],
        1,
        |smp| {
            csv::values(smp, &mut v);
            alone.push(bits(&v));
            Ok(())
        },
        &|| third(&asked),
    );
    assert!(matches!(end, Ok(None)) && asked.get() == 3);
    assert_eq!(alone[..], full[1][..(last + 1) as usize]);
}
