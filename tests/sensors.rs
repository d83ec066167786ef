//! SPEC §9's sensors: the controller on measured states, at its own rate,
//! with a latency; the plant exact. Each test checks against a computation
//! apart from the sensors' own: the plain run, a fresh controller on the
//! recorded true states, the noise recovered from the measured attitude.
//! No GPU.

use tetherquad::physics::controller::Controller;
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::{Sample, Simulation};
use tetherquad::physics::so3::vee;
use tetherquad::physics::state::State;

fn shipped_text(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/assets/scenarios/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn with_sensors(name: &str, keys: &str) -> Scenario {
    let text = format!("{}\n[sensors]\n{keys}\n", shipped_text(name));
    Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e}"))
}

fn run(s: &Scenario, duration: f64, mut each: impl FnMut(&Simulation, &Sample)) {
    let mut sim = Simulation::from_scenario(s).unwrap();
    let mut sample = sim.sample();
    each(&sim, &sample);
    for _ in 0..(duration / s.dt).round() as u64 {
        sim.step().unwrap();
        sim.sample_into(&mut sample);
        each(&sim, &sample);
    }
}

#[test]
fn quiet_sensors_without_a_rate_are_the_plain_run_bit_for_bit() {
    for name in ["fig3-taut-n5-T10.toml", "fig5-flexible-n5.toml"] {
        let plain = Scenario::from_toml(&shipped_text(name)).unwrap();
        let quiet = with_sensors(
            name,
            "seed = 3\nlink_noise = 0.0\nattitude_noise = 0.0\ndelay = 0.0",
        );
        let (mut a, mut b) = (Vec::new(), Vec::new());
        run(&plain, 3.5, |_, s| a.push(s.clone()));
        run(&quiet, 3.5, |_, s| b.push(s.clone()));
        for (x, y) in a.iter().zip(&b) {
            let mut y = y.clone();
            assert_eq!(y.measurement_error, Some([0.0, 0.0]), "{name}");
            y.measurement_error = None;
            let (mut vx, mut vy) = (Vec::new(), Vec::new());
            tetherquad::csv::values(x, &mut vx);
            tetherquad::csv::values(&y, &mut vy);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&vx), bits(&vy), "{name} at t = {}", x.t);
        }
    }
}

#[test]
fn a_controller_at_its_rate_holds_the_command_of_the_delayed_state() {
    // 200 Hz (every 5 steps) and a 5 ms latency, no noise: at each update
    // t_k the command is what a fresh controller makes of the true state of
    // t_k − 5 ms; between updates it is held. (At 100 Hz and 20 ms Fig. 3's
    // attitude loop, tuned for the exact state, diverges in 0.23 s.) Fig. 3 is stateless between
    // calls, so the fresh controller is an independent computation.
    let s = with_sensors("fig3-taut-n5-T10.toml", "rate = 200.0\ndelay = 0.005");
    let mut fresh = Controller::new(s.controller, &s.model, &s.initial).unwrap();
    let mut truth: Vec<State> = Vec::new();
    let mut held = None;
    let mut updates = 0;
    run(&s, 1.0, |sim, smp| {
        truth.push(sim.state.clone());
        let k = truth.len() - 1;
        if k.is_multiple_of(5) {
            let past = &truth[k.saturating_sub(5)];
            assert_eq!(sim.sensors().unwrap().measured, *past, "step {k}");
            fresh.begin_step(smp.t);
            let c = fresh.evaluate(&s.model, smp.t, past);
            assert_eq!(
                (smp.control.f, smp.control.moment),
                (c.f, c.moment),
                "step {k}"
            );
            held = Some((c.f, c.moment));
            updates += 1;
        } else {
            assert_eq!(Some((smp.control.f, smp.control.moment)), held, "step {k}");
        }
        // The thrust acts along the vehicle's actual −R e3.
        let b3 = sim.state.r * tetherquad::physics::so3::E3;
        assert!((smp.control.u + b3 * smp.control.f).norm() < 1e-12);
    });
    assert_eq!(updates, 201);
}

#[test]
fn the_same_seed_gives_the_same_noise_at_the_same_instants_at_any_dt() {
    // The attitude noise recovered from what the controller saw,
    // n = log(Rᵀ R_meas), at the 100 Hz updates of runs at dt = 1 ms and
    // 0.5 ms: the same vectors, though the runs themselves differ.
    let noise_at = |dt: &str| {
        let text =
            shipped_text("fig3-taut-n5-T10.toml").replace("dt = 0.001", &format!("dt = {dt}"));
        let text = format!("{text}\n[sensors]\nseed = 11\nattitude_noise = 0.01\nrate = 100.0\n");
        let s = Scenario::from_toml(&text).unwrap();
        let mut out = Vec::new();
        let every = (0.01 / s.dt).round() as usize;
        let mut k = 0usize;
        run(&s, 0.5, |sim, _| {
            if k.is_multiple_of(every) {
                let m = &sim.sensors().unwrap().measured;
                let e = sim.state.r.transpose() * m.r;
                // log of a small rotation: the skew part, to O(θ³).
                let theta = ((e.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
                out.push(vee(&e) * (theta / theta.sin()));
            }
            k += 1;
        });
        out
    };
    let (a, b) = (noise_at("0.001"), noise_at("0.0005"));
    assert_eq!(a.len(), 51);
    assert_eq!(a.len(), b.len());
    let mut sum2 = 0.0;
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).norm() < 1e-12, "{x:?} vs {y:?}");
        sum2 += x.norm_squared();
    }
    // And it is noise of the asked size: E|n|² = 3σ² (51 samples: ±20 %).
    let ratio = sum2 / a.len() as f64 / (3.0 * 1e-4);
    assert!((ratio - 1.0).abs() < 0.4, "{ratio}");
}

#[test]
fn the_csv_reports_the_measurement_error() {
    // meas_err_R: the angle of R_measᵀ R, whose mean square is 3σ² for
    // σ per axis (10⁴ samples: within 5 %); meas_err_x from the links'
    // noise, of order L σ_q.
    let s = with_sensors(
        "fig3-taut-n5-T10.toml",
        "seed = 5\nattitude_noise = 0.004\nlink_noise = 0.002",
    );
    let mut csv = tetherquad::csv::header_with(s.model.n(), tetherquad::csv::Optional::of(&s));
    run(&s, 10.0, |_, smp| tetherquad::csv::row(smp, &mut csv));
    let t = tetherquad::csv::Table::parse(&csv).unwrap();
    let (ex, er) = (
        t.column("meas_err_x").unwrap(),
        t.column("meas_err_R").unwrap(),
    );
    let ms = t.rows.iter().map(|r| r[er] * r[er]).sum::<f64>() / t.rows.len() as f64;
    let ratio = ms / (3.0 * 0.004f64.powi(2));
    eprintln!("mean square of meas_err_R / 3σ² = {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.05, "{ratio}");
    let mean_x = t.rows.iter().map(|r| r[ex]).sum::<f64>() / t.rows.len() as f64;
    assert!(
        mean_x > 0.2 * 5.0 * 0.002 && mean_x < 5.0 * 5.0 * 0.002,
        "{mean_x}"
    );
    assert_eq!(t.columns.last().map(String::as_str), Some("meas_err_R"));
}

#[test]
fn bad_sensor_keys_are_named() {
    for (keys, want) in [
        (
            "delay = 0.0015",
            "[sensors] delay: = 0.0015 s must be a whole number of steps",
        ),
        (
            "rate = 300.0",
            "[sensors] rate: = 300 Hz: its period 1/rate must be a whole number of steps",
        ),
        ("rate = 2000.0", "[sensors] rate"),
        ("rate = -1.0", "[sensors] rate: must be > 0"),
        ("link_noise = -0.1", "[sensors] link_noise: must be ≥ 0"),
        (
            "position_noise = 0.01",
            "[sensors] position_noise: is not built yet",
        ),
        ("gyro = 0.1", "unknown field `gyro`"),
    ] {
        let text = format!(
            "{}\n[sensors]\n{keys}\n",
            shipped_text("fig3-taut-n5-T10.toml")
        );
        let e = Scenario::from_toml(&text)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains(want), "{keys}: {e}");
    }
}

#[test]
fn a_state_set_from_outside_restarts_the_sensors_and_the_controller_updates_at_once() {
    // 200 Hz and 5 ms: stop between updates, put the state of step 502
    // back (as the window's "resume here" and Python's set_state do): the
    // controller runs at once on that state (no latency history yet), not
    // on the old run's held command, and keeps its rate afterwards.
    let s = with_sensors("fig3-taut-n5-T10.toml", "rate = 200.0\ndelay = 0.005");
    let mut sim = Simulation::from_scenario(&s).unwrap();
    for _ in 0..502 {
        sim.step().unwrap();
    }
    let at_502 = sim.state.clone();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    sim.state.clone_from(&at_502);
    sim.t = 0.502;
    sim.steps = 502;
    sim.reset_sensors();
    let smp = sim.sample();
    let mut fresh = Controller::new(s.controller, &s.model, &s.initial).unwrap();
    fresh.begin_step(0.502);
    let c = fresh.evaluate(&s.model, 0.502, &at_502);
    assert_eq!((smp.control.f, smp.control.moment), (c.f, c.moment));
    assert_eq!(sim.sensors().unwrap().measured, at_502);
    // Held until step 505, the next multiple of the period (not 507),
    // then updated and held again.
    let mut f = Vec::new();
    for _ in 0..4 {
        sim.step().unwrap();
        f.push(sim.sample().control.f);
    }
    assert_eq!(f[0], c.f, "503: the command of 502 held");
    assert_eq!(f[1], c.f, "504: still held");
    assert_ne!(f[2], c.f, "505: updated");
    assert_eq!(f[3], f[2], "506: held");
}

#[test]
fn sensors_on_the_elastic_tether_see_its_segments() {
    // slack-elastic-n20 (SPEC §8): quiet sensors without a rate are the
    // plain run bit for bit (the segments' directions and rates are what
    // the controller reads); noisy ones make the controller see something
    // else (meas_err > 0) while the CSV's tether is the true one; a
    // controller at 100 Hz holds its thrust between updates.
    let name = "slack-elastic-n20.toml";
    let plain = Scenario::from_toml(&shipped_text(name)).unwrap();
    let quiet = with_sensors(
        name,
        "seed = 3\nlink_noise = 0.0\nattitude_noise = 0.0\ndelay = 0.0",
    );
    assert!(quiet.cable.is_some() && quiet.sensors.is_some());
    let (mut a, mut b) = (Vec::new(), Vec::new());
    run(&plain, 1.0, |_, s| a.push(s.clone()));
    run(&quiet, 1.0, |_, s| b.push(s.clone()));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (x, y) in a.iter().zip(&b) {
        let mut y = y.clone();
        assert_eq!(y.measurement_error, Some([0.0, 0.0]));
        y.measurement_error = None;
        y.measured_ends.clear();
        let (mut vx, mut vy) = (Vec::new(), Vec::new());
        tetherquad::csv::values(x, &mut vx);
        tetherquad::csv::values(&y, &mut vy);
        assert_eq!(bits(&vx), bits(&vy), "at t = {}", x.t);
    }
    let noisy = with_sensors(name, "seed = 3\nlink_noise = 0.01\nattitude_noise = 0.002");
    let mut worst = 0.0f64;
    let mut last = None;
    run(&noisy, 1.0, |_, s| {
        worst = worst.max(s.measurement_error.unwrap()[0]);
        last = Some(s.clone());
    });
    let (last, clean) = (last.unwrap(), a.last().unwrap());
    eprintln!("elastic, noisy links: meas_err_x up to {worst:.3} m");
    assert!(worst > 0.01, "{worst}");
    assert!(
        (last.x - clean.x).norm() > 1e-6,
        "the noise changed nothing"
    );
    let held = with_sensors(name, "seed = 3\nrate = 100.0");
    let period = (0.01 / held.dt).round() as usize;
    let mut f = Vec::new();
    run(&held, 0.2, |_, s| f.push(s.control.f));
    for (k, w) in f.windows(2).enumerate() {
        if (k + 1) % period != 0 {
            assert_eq!(
                w[0], w[1],
                "step {k}: the held thrust changed between updates"
            );
        }
    }
    assert!(f.windows(2).any(|w| w[0] != w[1]), "never updated");
}
