//! The controllers in the loop: the attitude feedforward along the actual
//! closed loop, the once-per-step switch of the flexible controller, live
//! changes of its gains. No GPU.

use tetherquad::physics::controller::{Controller, ControllerConfig, Mode};
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::{Sample, Simulation};
use tetherquad::physics::so3::{M3, V3, vee};

fn shipped_text(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/assets/scenarios/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// A shipped scenario with some `key = value` lines replaced (the key must exist).
fn edited(name: &str, edits: &[(&str, &str)]) -> Scenario {
    let mut text = shipped_text(name);
    for (key, value) in edits {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{key} =")))
            .unwrap_or_else(|| panic!("{name} has no line `{key} = …`"))
            .to_owned();
        text = text.replacen(&line, &format!("{key} = {value}"), 1);
    }
    Scenario::from_toml(&text).unwrap()
}

fn simulation(s: &Scenario) -> Simulation {
    Simulation::from_scenario(s).unwrap()
}

/// Runs `s` for `duration` s, calling `each` on every step's sample.
fn run(s: &Scenario, duration: f64, mut each: impl FnMut(&Sample)) -> Sample {
    let mut sim = simulation(s);
    let mut sample = sim.sample();
    each(&sample);
    let steps = (duration / s.dt).round() as u64;
    for _ in 0..steps {
        sim.step().unwrap();
        sim.sample_into(&mut sample);
        each(&sample);
    }
    sample
}

#[test]
fn the_section_iv_switch_happens_once_at_a_step_boundary() {
    for switch in [1.5, 3.0, 10.0] {
        let s = edited(
            "fig5-flexible-n5.toml",
            &[("switch_time", &format!("{switch:?}"))],
        );
        let (mut max_m, mut max_ew, mut max_m_switch) = (0.0f64, 0.0f64, 0.0f64);
        let mut f = Vec::new();
        run(&s, switch + 2.0, |smp| {
            let c = &smp.control;
            max_m = max_m.max(c.moment.norm());
            if (smp.t - switch).abs() < 0.05 {
                max_m_switch = max_m_switch.max(c.moment.norm());
            }
            max_ew = max_ew.max(c.e_big_omega);
            // The law of the step that starts at t.
            assert_eq!(
                c.stabilizing,
                smp.t >= switch,
                "switch {switch}: mode at t = {}",
                smp.t
            );
            f.push((smp.t, c.f));
        });
        // Before the fix, ‖M‖ reached 949 N m at the switch (Ω_c ≈ 88 rad/s).
        assert!(
            max_m_switch <= 5.0,
            "switch {switch}: ‖M‖ = {max_m_switch} N m at the switch"
        );
        // Switching at 1.5 s, with the vehicle still 1.4 m below x_d, the
        // LQR overshoots and the tether snaps taut at t ≈ 2.33 s (T: 3 → 23
        // N in 50 ms); R_c turns fast there and tracking it (e_R ≈ 2e-6)
        // takes 6.6 N m. That is the demand of the closed loop, not a fling.
        let bound = if switch < 2.0 { 7.0 } else { 5.0 };
        assert!(max_m <= bound, "switch {switch}: max ‖M‖ = {max_m} N m");
        assert!(max_ew <= 10.0, "switch {switch}: max e_Ω = {max_ew} rad/s");
        // f jumps once, at the first step of the stabilizer: a jump is a
        // change over one step that is 5x larger than over the steps beside
        // it (f also moves fast where it is smooth, up to 1.3 N/ms while the
        // linearizing law holds a nearly straight tether at switch 10 s).
        let d: Vec<f64> = f.windows(2).map(|w| (w[1].1 - w[0].1).abs()).collect();
        let jumps: Vec<f64> = (1..d.len() - 1)
            .filter(|&k| d[k] > 0.1 && d[k] > 5.0 * d[k - 1].max(d[k + 1]))
            .map(|k| f[k + 1].0)
            .collect();
        assert_eq!(jumps.len(), 1, "switch {switch}: f jumps at {jumps:?}");
        assert!((jumps[0] - switch).abs() < 1e-9, "jump at {}", jumps[0]);
        eprintln!(
            "switch {switch}: max ‖M‖ {max_m:.2} N m ({max_m_switch:.2} at the switch), max e_Ω {max_ew:.2} rad/s, jump of f {:.2} N",
            d.iter().fold(0.0f64, |a, b| a.max(*b))
        );
    }
}

#[test]
fn attitude_error_converges_for_the_flexible_tether_figures() {
    for (name, bound) in [
        // 6–11× what is measured (3.2e-11, 2.4e-11, 1.3e-11).
        ("fig3-taut-n5-T10.toml", 2e-10),
        ("fig4-taut-n5-T20.toml", 3e-10),
        ("fig2-taut-n1.toml", 1.5e-10),
    ] {
        let s = edited(name, &[]);
        let last = run(&s, 10.0, |_| {});
        eprintln!("{name}: e_R(10 s) = {:.2e}", last.control.e_r);
        assert!(
            last.control.e_r < bound,
            "{name}: e_R(10 s) = {:e}",
            last.control.e_r
        );
    }
}

#[test]
fn attitude_error_vanishes_for_a_fixed_direction_with_three_links() {
    let mut text = shipped_text("fig3-taut-n5-T10.toml")
        .replace("links = 5", "links = 3")
        .replace(
            "trajectory = \"figure-eight\"",
            "direction = [0.5, 0.0, -0.8660254037844386]",
        );
    // Start from a tilted, straight tether.
    let start = text.find("[initial]").unwrap();
    let end = start + text[start..].find("\n[").unwrap();
    text.replace_range(
        start..end,
        "[initial]\ndirections = [[0.0, 0.6, -0.8], [0.0, 0.6, -0.8], [0.0, 0.6, -0.8]]\n",
    );
    let s = Scenario::from_toml(&text).unwrap();
    let last = run(&s, 6.0, |_| {});
    eprintln!(
        "n = 3, fixed direction: e_R(6 s) = {:.2e}",
        last.control.e_r
    );
    // 3.2e-12 measured (the second differences of the old feedforward
    // floored it near 4e-8).
    assert!(
        last.control.e_r < 3e-11,
        "e_R(6 s) = {:e}",
        last.control.e_r
    );
}

/// The controller's `Ω_c` against `R_c` recorded along the run at dt = 1e-4
/// and differenced: `Ω_c ≈ (R_cᵀ Ṙ_c)^∨` with `Ṙ_c` from the five-point
/// stencil (error O(dt⁴)).
fn check_omega_c(s: &Scenario, duration: f64) -> f64 {
    let mut s = s.clone();
    s.dt = 1e-4;
    let mut rc: Vec<M3> = Vec::new();
    let mut oc: Vec<V3> = Vec::new();
    run(&s, duration, |smp| {
        rc.push(smp.control.r_c.unwrap());
        oc.push(smp.control.omega_c.unwrap());
    });
    let scale = oc.iter().map(|w| w.norm()).fold(0.0, f64::max);
    assert!(scale > 0.03, "the run barely turns: max |Ω_c| = {scale}");
    let mut worst = 0.0f64;
    for k in 2..rc.len() - 2 {
        // Fourth-order central difference of the recorded R_c.
        let rc_dot = (rc[k - 2] - rc[k - 1] * 8.0 + rc[k + 1] * 8.0 - rc[k + 2]) / (12.0 * s.dt);
        let fd = vee(&(rc[k].transpose() * rc_dot));
        let rel = (fd - oc[k]).norm() / oc[k].norm().max(0.01 * scale);
        worst = worst.max(rel);
    }
    worst
}

#[test]
fn omega_c_matches_the_recorded_commanded_attitude() {
    // Fig. 3 with n links, all starting horizontal along e1.
    let taut = |n: usize| {
        let dirs = vec!["[1.0, 0.0, 0.0]"; n].join(", ");
        let zeros = vec!["[0.0, 0.0, 0.0]"; n].join(", ");
        edited(
            "fig3-taut-n5-T10.toml",
            &[
                ("links", &n.to_string()),
                ("directions", &format!("[{dirs}]")),
                ("angular_velocities", &format!("[{zeros}]")),
            ],
        )
    };
    // Bounds about 10× what is measured (1.1e-8, 1.3e-7, 1.3e-7, 2.6e-6,
    // 5.4e-6): the five-point stencil at dt = 1e-4 is the limit here.
    let mut cases = vec![
        (
            "taut n = 1".to_string(),
            edited("fig2-taut-n1.toml", &[]),
            1.5,
            1.2e-7,
        ),
        ("taut n = 3".into(), taut(3), 1.5, 1.5e-6),
        ("taut n = 5".into(), taut(5), 1.5, 1.5e-6),
    ];
    for (n, bound) in [(3usize, 3e-5), (5, 6e-5)] {
        cases.push((
            format!("flexible n = {n}"),
            edited("fig5-flexible-n5.toml", &[("links", &n.to_string())]),
            1.5,
            bound,
        ));
    }
    for (what, s, duration, bound) in &cases {
        let worst = check_omega_c(s, *duration);
        eprintln!("{what}: Ω_c agrees to {worst:.1e} relative");
        assert!(worst < *bound, "{what}: Ω_c off by {worst:e} relative");
    }
}

#[test]
fn switching_into_flexible_mid_run_starts_y_d_where_the_vehicle_is() {
    // Fig. 5's hanging chain held by a constant thrust for 2 s, then the
    // flexible controller takes over (as from the window's mode selector).
    let s = edited("fig5-flexible-n5.toml", &[("mode", "\"open-loop\"")]);
    let mut sim = simulation(&s);
    let hover = tetherquad::physics::controller::OpenLoop {
        thrust: V3::zeros(),
        f: (s.model.m + 0.5 * s.model.tether_mass()) * s.model.g,
        moment: V3::zeros(),
    };
    let (model, state) = (sim.model.clone(), sim.state.clone());
    let open = ControllerConfig {
        mode: Mode::OpenLoop(hover),
        ..*sim.controller.config()
    };
    sim.controller
        .set_config(open, &model, &state, 0.0)
        .unwrap();
    for _ in 0..2000 {
        sim.step().unwrap();
    }
    let x_now = sim.state.position(&sim.model.link_len);
    let flexible = ControllerConfig {
        mode: Mode::Flexible(Default::default()),
        ..*sim.controller.config()
    };
    let (model, state, t) = (sim.model.clone(), sim.state.clone(), sim.t);
    sim.controller
        .set_config(flexible, &model, &state, t)
        .unwrap();
    let smp = sim.sample();
    assert!(
        (smp.control.x_d.unwrap() - x_now).norm() < 1e-12,
        "y_d(t0) = {} but x = {x_now}",
        smp.control.x_d.unwrap()
    );
    // switch_time (3 s) counts from the switch at t = 2 s.
    assert!(!smp.control.stabilizing);
    for _ in 0..2999 {
        sim.step().unwrap();
    }
    let smp = sim.sample();
    assert!(!smp.control.stabilizing, "t = {}", sim.t);
    // It tracked: at the end of the manoeuvre x is within 4 cm of y_d (it
    // started with the hover's velocity, not ẏ_d: 0.038 m measured).
    let e_x = (smp.x - smp.control.x_d.unwrap()).norm();
    assert!(e_x < 0.05, "|x − y_d| = {e_x} m at t = {}", smp.t);
    sim.step().unwrap();
    assert!(sim.sample().control.stabilizing, "t = {}", sim.t);
}

#[test]
fn a_live_change_of_the_lqr_weights_recomputes_the_gain() {
    let s = edited("fig5-flexible-n5.toml", &[("switch_time", "0.0")]);
    // A perturbed upright chain, where (eqn uLC) acts.
    let mut state = s.initial.clone();
    for (i, q) in state.q.iter_mut().enumerate() {
        *q = V3::new(0.05 * (i as f64 + 1.0), -0.02, -1.0).normalize();
    }
    let thrust = |c: &mut Controller| {
        c.begin_step(1.0);
        let out = c.evaluate(&s.model, 1.0, &state);
        assert!(out.stabilizing);
        out.u_cmd
    };
    let gains = |lqr_q: f64| {
        let Mode::Flexible(g) = s.controller.mode else {
            unreachable!()
        };
        ControllerConfig {
            mode: Mode::Flexible(tetherquad::physics::controller::FlexibleGains { lqr_q, ..g }),
            ..s.controller
        }
    };
    let mut live = Controller::new(gains(1.0), &s.model, &state).unwrap();
    let before = thrust(&mut live);
    live.set_config(gains(100.0), &s.model, &state, 1.0)
        .unwrap();
    let after = thrust(&mut live);
    let fresh = thrust(&mut Controller::new(gains(100.0), &s.model, &state).unwrap());
    assert!(
        (after - before).norm() > 0.1,
        "Q = 100 I must act harder than Q = I: {before} vs {after}"
    );
    assert_eq!(
        after, fresh,
        "the live gain is the one a new controller computes"
    );
}

#[test]
fn a_live_gain_change_keeps_the_flexible_reference() {
    // Changing kx during Fig. 5's tracking keeps y_d (it started at t = 0
    // from x(0)); only switching *into* flexible starts a new one.
    let s = edited("fig5-flexible-n5.toml", &[]);
    let mut sim = simulation(&s);
    for _ in 0..1000 {
        sim.step().unwrap();
    }
    let before = sim.sample().control.x_d.unwrap();
    let Mode::Flexible(g) = s.controller.mode else {
        unreachable!()
    };
    let stiffer = ControllerConfig {
        mode: Mode::Flexible(tetherquad::physics::controller::FlexibleGains { kx: 9.0, ..g }),
        ..s.controller
    };
    let (model, state, t) = (sim.model.clone(), sim.state.clone(), sim.t);
    sim.controller
        .set_config(stiffer, &model, &state, t)
        .unwrap();
    let after = sim.sample().control.x_d.unwrap();
    assert_eq!(before, after, "y_d(1 s) moved with a gain change");
    // Flexible needs two links: n = 2 is accepted, n = 1 refused.
    for (n, ok) in [(1usize, false), (2, true)] {
        let m = tetherquad::physics::model::Model::uniform(
            0.755,
            [0.0043, 0.0043, 0.0103],
            n,
            0.3,
            5.0,
        )
        .unwrap();
        let st = tetherquad::physics::state::State::upright(n);
        assert_eq!(
            Controller::new(s.controller, &m, &st).is_ok(),
            ok,
            "n = {n}"
        );
    }
}

#[test]
fn the_feedforward_sweep_is_the_one_the_integrator_needs() {
    // What the integrator reuses is ω̇ of the chain under exactly the
    // applied thrust: the same as a sweep of its own.
    let s = edited("fig3-taut-n5-T10.toml", &[]);
    let mut c = Controller::new(s.controller, &s.model, &s.initial).unwrap();
    let out = c.evaluate(&s.model, 0.3, &s.initial);
    let cached = c
        .omega_dot_for(&out.u)
        .expect("the full model sweeps for its feedforward");
    let mut own = vec![V3::zeros(); s.model.n()];
    tetherquad::physics::dynamics::Dynamics::new(s.model.n()).omega_dot(
        &s.model,
        &s.initial.q,
        &s.initial.omega,
        &out.u,
        &mut own,
    );
    assert_eq!(cached, &own[..]);
    // Another force is not served from it.
    assert!(c.omega_dot_for(&(out.u + V3::x())).is_none());
}

/// The controller's `Ω̇_c` against a five-point difference of its own
/// recorded `Ω_c` at dt = 1e-5 (error O(dt⁴)): the second feedforward of
/// (eqn Mi), on Figs. 3 and 5.
fn check_omega_c_dot(s: &Scenario, duration: f64) -> f64 {
    let mut s = s.clone();
    s.dt = 1e-5;
    let (mut oc, mut ocd): (Vec<V3>, Vec<V3>) = (Vec::new(), Vec::new());
    run(&s, duration, |smp| {
        oc.push(smp.control.omega_c.unwrap());
        ocd.push(smp.control.omega_c_dot.unwrap());
    });
    let scale = ocd.iter().map(|w| w.norm()).fold(0.0, f64::max);
    assert!(scale > 0.1, "Ω_c barely changes: max |Ω̇_c| = {scale}");
    let mut worst = 0.0f64;
    for k in 2..oc.len() - 2 {
        let fd = (oc[k - 2] - oc[k - 1] * 8.0 + oc[k + 1] * 8.0 - oc[k + 2]) / (12.0 * s.dt);
        let rel = (fd - ocd[k]).norm() / ocd[k].norm().max(0.01 * scale);
        worst = worst.max(rel);
    }
    worst
}

#[test]
fn omega_c_dot_matches_the_recorded_omega_c() {
    for (name, duration) in [
        ("fig3-taut-n5-T10.toml", 0.2),
        ("fig5-flexible-n5.toml", 0.2),
    ] {
        let worst = check_omega_c_dot(&edited(name, &[]), duration);
        eprintln!("{name}: Ω̇_c agrees to {worst:.1e} relative");
        assert!(worst < 1e-4, "{name}: Ω̇_c off by {worst:e} relative");
    }
}

/// A deck heaving ±0.5 m every 2 s (snap 0.5 (2π/2)⁴ ≈ 49 m/s⁴): the
/// feedforward's predictions at t ± h carry the apparent gravity to second
/// order, so `Ω̇_c` has the snap and `e_R` still converges (8.8e-6 at 8 s
/// with the gravity's rate alone; 4.7e-11 measured with its second rate).
#[test]
fn a_fast_heave_does_not_floor_the_attitude_error() {
    let mut text = shipped_text("ship-flexible-n5.toml")
        .replace("period = 8.0", "period = 2.0")
        .replace("diameter = 0.004", "diameter = 0.0");
    text = text.replace("duration = 20.0", "duration = 8.0");
    let s = Scenario::from_toml(&text).unwrap();
    assert!(
        !s.environment.drags(),
        "no drag: the controller knows every load"
    );
    let last = run(&s, 8.0, |_| {});
    eprintln!("heave 0.5 m / 2 s: e_R(8 s) = {:.2e}", last.control.e_r);
    assert!(
        last.control.e_r < 5e-10,
        "e_R(8 s) = {:e}",
        last.control.e_r
    );
}

// ---- Integral action (SPEC §9, beyond the paper) ----

/// `|x − x_d|` over a run of `s` (every step), and the simulation at its end.
fn position_errors(s: &Scenario) -> (Vec<f64>, Simulation) {
    let mut sim = simulation(s);
    let mut e = Vec::new();
    let mut sample = sim.sample();
    let steps = (s.duration / s.dt).round() as u64;
    for _ in 0..steps {
        sim.step().unwrap();
        sim.sample_into(&mut sample);
        e.push((sample.x - sample.control.x_d.unwrap()).norm());
    }
    (e, sim)
}

fn with_integral(name: &str, k_i: &str, edits: &[(&str, &str)]) -> Scenario {
    let mut text =
        shipped_text(name).replace("lqr_r = 1.0\n", &format!("lqr_r = 1.0\nintegral = {k_i}\n"));
    for (key, value) in edits {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{key} =")))
            .unwrap()
            .to_owned();
        text = text.replacen(&line, &format!("{key} = {value}"), 1);
    }
    assert!(text.contains("integral ="), "{name}");
    Scenario::from_toml(&text).unwrap()
}

#[test]
fn integral_action_removes_the_steady_wind_offset() {
    // Fig. 5 in a steady 8 m/s crosswind (the gusts off): Section IV as
    // published settles 2.2 m off x_d (downwind and sagging); with k_I = 0.5
    // the horizontal offset goes and 0.03 m is left, the height a tether
    // bowed by the wind cannot climb (measured: 2.16 m → 0.030 m at 20 s).
    let steady = [("intensity", "0.0")];
    let (paper, _) = position_errors(&with_integral("wind-flexible-n5.toml", "0.0", &steady));
    let (integral, sim) = position_errors(&with_integral("wind-flexible-n5.toml", "0.5", &steady));
    let (p, i) = (*paper.last().unwrap(), *integral.last().unwrap());
    eprintln!("steady wind, final |x − x_d|: {p:.3} m without, {i:.4} m with integral action");
    assert!(p > 2.0, "{p}");
    assert!(i < 0.06, "{i}");
    // It is horizontal where it matters: what is left is below x_d.
    let x = sim.state.position(&sim.model.link_len);
    let xd = tetherquad::physics::so3::E3 * -sim.model.tether_length();
    assert!((x - xd).xy().norm() < 0.02, "{:?}", x - xd);
}

#[test]
fn integral_action_holds_the_gusty_wind_scenario_near_x_d() {
    // The shipped wind-integral-n5 (k_I = 0.5, the stabilizer an LQI with
    // lqr_integral = 30) against wind-flexible-n5 (same gusts, Section IV as
    // published) and against the same integral without lqr_integral (the
    // LQI at the default weight, whose integral gain is k_I m_T). Measured:
    // final 2.73 m / 0.060 m / 0.209 m; mean over 10–20 s 2.90 / 0.107 /
    // 0.192 m (the goal: within 0.1 m at the end).
    let mean_tail = |e: &[f64]| e[e.len() / 2..].iter().sum::<f64>() / (e.len() / 2) as f64;
    let (paper, _) = position_errors(&edited("wind-flexible-n5.toml", &[]));
    let (lqi, _) = position_errors(&edited("wind-integral-n5.toml", &[]));
    let text = shipped_text("wind-integral-n5.toml");
    let line = text
        .lines()
        .find(|l| l.starts_with("lqr_integral ="))
        .unwrap();
    let default_weight = Scenario::from_toml(&text.replace(line, "")).unwrap();
    let (added, _) = position_errors(&default_weight);
    let (p, i, a) = (mean_tail(&paper), mean_tail(&lqi), mean_tail(&added));
    let (pf, lf, af) = (
        paper[paper.len() - 1],
        lqi[lqi.len() - 1],
        added[added.len() - 1],
    );
    eprintln!(
        "gusty wind, |x − x_d| at 20 s: {pf:.3} m without, {lf:.3} m with the LQI, {af:.3} m at its default weight; mean over 10–20 s: {p:.3}, {i:.3}, {a:.3} m"
    );
    assert!(pf > 2.5 && p > 2.5, "{pf} {p}");
    assert!(lf < 0.1, "final {lf}");
    assert!(i < 0.15, "mean {i}");
    assert!(af > 0.15 && a > 0.15, "the weight matters: {af} {a}");
}

#[test]
fn the_integral_force_carries_over_the_switch() {
    // One horizontal integral gain for both phases (the LQI's k_s / m_T):
    // the moment at the switch (3 s) is the law's own jump, not the
    // integral's. Measured: 1.20 N m; with the tracking phase on k_I and
    // the LQI's k_s after, 5.44 N m (the Section IV law alone: 0.20 N m).
    let s = edited("wind-integral-n5.toml", &[("duration", "3.3")]);
    let mut sim = simulation(&s);
    let mut sample = sim.sample();
    let mut peak: f64 = 0.0;
    while sim.t < s.duration - 1e-9 {
        sim.step().unwrap();
        sim.sample_into(&mut sample);
        if sim.t > 2.9 {
            peak = peak.max(sample.control.moment.norm());
        }
    }
    eprintln!("largest moment over 2.9–3.3 s: {peak:.3} N m");
    assert!(peak < 2.0, "{peak}");
}

#[test]
fn integral_action_leaves_fig5_in_still_air_where_it_was() {
    // Fig. 5 without wind: e_x is a transient, so its integral nudges the
    // end by well under a millimetre (measured 3.4e-6 m → 5.5e-4 m).
    let (paper, _) = position_errors(&edited("fig5-flexible-n5.toml", &[]));
    let (integral, _) = position_errors(&with_integral("fig5-flexible-n5.toml", "0.5", &[]));
    let change = (paper.last().unwrap() - integral.last().unwrap()).abs();
    eprintln!("Fig. 5, final error changed by {change:.2e} m");
    assert!(change < 1e-3 && change > 1e-5, "{change}");
    // integral = 0 written out is the paper's law, bit for bit.
    let (zero, _) = position_errors(&with_integral("fig5-flexible-n5.toml", "0.0", &[]));
    assert_eq!(zero, paper);
}

#[test]
fn the_integral_state_is_the_integral_of_the_recorded_error() {
    // ∫e_x dt by the trapezoid rule over every recorded step (error O(dt²))
    // against the increments of the state's integral, which RK4 carries:
    // the rate's sign and its reference (y_d while tracking, x_d after the
    // switch at 3 s). The one step that ends at the switch is left out
    // (its sample at 3 s reports x_d, its stages integrated x − y_d).
    // Nothing is clipped here (|k_I ∫e_x| stays far below g/2).
    let s = with_integral("wind-flexible-n5.toml", "0.5", &[("duration", "6.0")]);
    let mut sim = simulation(&s);
    let mut sample = sim.sample();
    let e = |smp: &Sample| smp.x - smp.control.x_d.unwrap();
    let (mut prev, mut prev_integral) = (e(&sample), sim.state.integral);
    let (mut trapezoid, mut carried) = (V3::zeros(), V3::zeros());
    let steps = (s.duration / s.dt).round() as u64;
    for _ in 0..steps {
        let switching = sim.t < 3.0 && sim.t + s.dt > 3.0 - 1e-9;
        sim.step().unwrap();
        sim.sample_into(&mut sample);
        let now = e(&sample);
        if !switching {
            trapezoid += (prev + now) * (0.5 * s.dt);
            carried += sim.state.integral - prev_integral;
        }
        prev = now;
        prev_integral = sim.state.integral;
    }
    eprintln!("∫e_x: state {carried:?}, trapezoid {trapezoid:?}");
    assert!(carried.norm() > 1.0, "{carried:?}");
    let gap = (carried - trapezoid).norm();
    assert!(gap < 1e-6 * carried.norm(), "{gap:e}");
}

#[test]
fn the_integral_action_is_clipped_and_stops_winding_up() {
    use tetherquad::physics::controller::flexible::{MAX_INTEGRAL_ACCEL_G, integral_action};
    let g = 9.81;
    let k = &V3::repeat(0.5);
    // Inside the clip: −k_I ∫e and the rate e_x itself.
    let (a, rate) = integral_action(k, g, &V3::new(1.0, -2.0, 0.5), &V3::new(0.3, 0.1, -0.2));
    assert_eq!(a, V3::new(-0.5, 1.0, -0.25));
    assert_eq!(rate, V3::new(0.3, 0.1, -0.2));
    // Beyond it: |a| = g/2 along −∫e, and no growth along ∫e.
    let big = V3::new(30.0, 40.0, 0.0);
    let e = V3::new(1.0, 1.0, 0.5);
    let (a, rate) = integral_action(k, g, &big, &e);
    assert!((a.norm() - MAX_INTEGRAL_ACCEL_G * g).abs() < 1e-12);
    assert!((a.normalize() + big.normalize()).norm() < 1e-12);
    assert!(rate.dot(&big).abs() < 1e-12);
    assert!((rate - (e - big * (e.dot(&big) / big.norm_squared()))).norm() < 1e-15);
    // An error that unwinds it is integrated as it is.
    let (_, rate) = integral_action(k, g, &big, &-e);
    assert_eq!(rate, -e);
    // Gains per axis (the stabilizer's LQI horizontally, k_I vertically):
    // a = −k ∘ ∫e inside the clip; beyond it |a| = g/2 and the rate keeps
    // |k ∘ ∫e| where it is (its derivative 2 (k∘∫e)·(k∘rate) vanishes).
    let k3 = V3::new(3.0, 3.0, 0.5);
    let (a, rate) = integral_action(&k3, g, &V3::new(0.1, -0.2, 0.5), &e);
    assert_eq!(a, V3::new(-0.30000000000000004, 0.6000000000000001, -0.25));
    assert_eq!(rate, e);
    let big3 = V3::new(3.0, 4.0, 8.0);
    let (a, rate) = integral_action(&k3, g, &big3, &e);
    assert!((a.norm() - MAX_INTEGRAL_ACCEL_G * g).abs() < 1e-12);
    assert!((a.normalize() + big3.component_mul(&k3).normalize()).norm() < 1e-12);
    let growth = big3.component_mul(&k3).dot(&rate.component_mul(&k3));
    assert!(growth.abs() < 1e-12, "{growth}");
    assert!(rate.dot(&big3).abs() > 1e-3, "not the isotropic projection");
}

#[test]
fn the_feedforward_carries_the_integral() {
    // Fig. 5 with the integral state started at (1, 0.5, 0) m s: the term
    // −k_I ∫e_x moves the vehicle off y_d, e_x grows, and Ω_c, Ω̇_c must
    // include d/dt(−k_I ∫e_x) = −k_I e_x (the predictions at t ± h carry
    // ∫e_x to second order).
    let mut s = with_integral("fig5-flexible-n5.toml", "2.0", &[]);
    let oc = |s: &Scenario, dt: f64, duration: f64| {
        let mut s = s.clone();
        s.dt = dt;
        let mut sim = simulation(&s);
        sim.state.integral = V3::new(1.0, 0.5, 0.0);
        let mut sample = sim.sample();
        let mut out = vec![(
            sample.control.r_c.unwrap(),
            sample.control.omega_c.unwrap(),
            sample.control.omega_c_dot.unwrap(),
        )];
        for _ in 0..(duration / dt).round() as u64 {
            sim.step().unwrap();
            sim.sample_into(&mut sample);
            out.push((
                sample.control.r_c.unwrap(),
                sample.control.omega_c.unwrap(),
                sample.control.omega_c_dot.unwrap(),
            ));
        }
        out
    };
    s.duration = 0.5;
    let dt = 1e-4;
    let rec = oc(&s, dt, 0.5);
    let scale = rec.iter().map(|r| r.1.norm()).fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for k in 2..rec.len() - 2 {
        let rc_dot =
            (rec[k - 2].0 - rec[k - 1].0 * 8.0 + rec[k + 1].0 * 8.0 - rec[k + 2].0) / (12.0 * dt);
        let fd = vee(&(rec[k].0.transpose() * rc_dot));
        worst = worst.max((fd - rec[k].1).norm() / rec[k].1.norm().max(0.01 * scale));
    }
    eprintln!("Ω_c with integral action: {worst:.1e} relative (max |Ω_c| {scale:.3})");
    assert!(scale > 0.03 && worst < 6e-5, "{worst:e}");
    let dt = 1e-5;
    let rec = oc(&s, dt, 0.05);
    let scale = rec.iter().map(|r| r.2.norm()).fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for k in 2..rec.len() - 2 {
        let fd =
            (rec[k - 2].1 - rec[k - 1].1 * 8.0 + rec[k + 1].1 * 8.0 - rec[k + 2].1) / (12.0 * dt);
        worst = worst.max((fd - rec[k].2).norm() / rec[k].2.norm().max(0.01 * scale));
    }
    eprintln!("Ω̇_c with integral action: {worst:.1e} relative");
    assert!(scale > 0.1 && worst < 1e-4, "{worst:e}");
}

/// Beyond the paper, labelled in the CSV: with integral action the file
/// carries `integral_x..z`, the very `∫e_x dt` the run integrates, row by
/// row; with `integral = 0` (the paper's law) the columns are not there.
#[test]
fn the_csv_carries_the_integral_state_only_with_integral_action() {
    use tetherquad::csv;
    let s = with_integral("wind-flexible-n5.toml", "0.5", &[("duration", "4.0")]);
    let mut text = csv::header_with(s.model.n(), csv::Optional::of(&s));
    tetherquad::physics::run::run::<anyhow::Error>(&s, 50, |x| {
        csv::row(x, &mut text);
        Ok(())
    })
    .unwrap();
    let t = csv::Table::parse(&text).unwrap();
    let cols: Vec<usize> = csv::INTEGRAL_COLUMNS
        .iter()
        .map(|c| t.column(c).unwrap())
        .collect();
    assert_eq!(*cols.last().unwrap(), t.columns.len() - 1, "last");
    // The same run stepped here, its state read at the recorded steps.
    let mut sim = simulation(&s);
    let mut rows = t.rows.iter();
    let steps = (s.duration / s.dt).round() as u64;
    for k in 0..=steps {
        if k % 50 == 0 || k == steps {
            let r = rows.next().unwrap();
            let i = sim.state.integral;
            assert_eq!(
                [r[cols[0]], r[cols[1]], r[cols[2]]],
                [i.x, i.y, i.z],
                "step {k}"
            );
        }
        if k < steps {
            sim.step().unwrap();
        }
    }
    assert!(sim.state.integral.norm() > 0.1, "{:?}", sim.state.integral);
    let paper = with_integral("wind-flexible-n5.toml", "0.0", &[]);
    let header = csv::header_with(paper.model.n(), csv::Optional::of(&paper));
    assert!(!header.contains("integral"), "{header}");
}

/// SPEC §8: Section IV's LQR gain scheduled over the length a winch pays
/// out. Fig. 5 on a rigid drum paying out 0.2 m/s from 3.5 s (after the
/// switch to the stabilizer) for 5 s: 5 → 6 m. The gain is recomputed at a
/// step's start each time L leaves ±5 % of the length it was computed for
/// (5.25, then 5.5125 …: the last at 5.788 m), and it is then the LQR of
/// the chain of equal links of that length, computed here from a model
/// built from scratch (Model::uniform: its masses and lengths rounded
/// otherwise, so not the controller's cached solve).
#[test]
fn the_flexible_laws_gain_is_scheduled_over_the_winchs_length() {
    let text = shipped_text("fig5-flexible-n5.toml").replace("duration = 20.0", "duration = 10.0")
        + "\n[winch]\nmode = \"speed\"\nspeed = [[3.5, 0.0], [3.6, 0.2], [8.5, 0.2], [8.6, 0.0]]\nmax_length = 20.0\n";
    let s = Scenario::from_toml(&text).unwrap();
    let mut sim = simulation(&s);
    let law = |sim: &Simulation| sim.controller.flexible_law().unwrap().gain_length();
    assert_eq!(law(&sim), 5.0);
    let mut points = vec![5.0];
    for _ in 0..(s.duration / s.dt).round() as u64 {
        let before = sim.model.nominal_length;
        sim.step().unwrap();
        let g = law(&sim);
        if g != *points.last().unwrap() {
            // Rescheduled at the start of the step just taken, at its length.
            assert_eq!(g, before, "at t = {}", sim.t);
            assert!((g / points.last().unwrap() - 1.0).abs() > 0.05);
            points.push(g);
        }
    }
    let l = sim.model.nominal_length;
    eprintln!("L {l:.4} m; the gain at {points:?}");
    assert!((l - 6.0).abs() < 0.01, "{l}");
    assert_eq!(points.len(), 4, "{points:?}");
    assert!((points[3] - 5.788).abs() < 0.01, "{points:?}");
    let g = points[3];
    let m = &s.model;
    // (A length a few ulps off: another cache key, so a Riccati solve of
    // its own.)
    let fresh = tetherquad::physics::model::Model::uniform(
        m.m,
        [m.j[(0, 0)], m.j[(1, 1)], m.j[(2, 2)]],
        5,
        0.3 / 5.0 * g,
        g * (1.0 + 4.0 * f64::EPSILON),
    )
    .unwrap();
    assert!(!tetherquad::physics::linearization::lqr_cached(
        &fresh, 1.0, 1.0
    ));
    let k = tetherquad::physics::linearization::lqr_gain(&fresh, 1.0, 1.0).unwrap();
    let (kx, kv) = sim.controller.flexible_law().unwrap().gain_blocks();
    let mut worst = 0.0f64;
    for i in 0..5 {
        for r in 0..3 {
            for c in 0..2 {
                worst = worst.max((kx[i][(r, c)] - k[(r, 2 * i + c)]).abs());
                worst = worst.max((kv[i][(r, c)] - k[(r, 10 + 2 * i + c)]).abs());
            }
        }
    }
    eprintln!("scheduled gain against a fresh LQR at {g:.4} m: {worst:.1e}");
    assert!(worst < 1e-8 * k.amax(), "{worst}");
    // And it is not the first one (the test would see a gain left alone).
    let first = tetherquad::physics::linearization::lqr_gain(m, 1.0, 1.0).unwrap();
    let moved = (&*first - &*k).amax();
    assert!(moved > 1e-2 * k.amax(), "{moved} of {}", k.amax());
}
