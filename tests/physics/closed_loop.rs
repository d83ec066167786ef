//! The paper's controllers on the paper's scenarios: exact tension,
//! convergence, long runs on the manifolds, vibration against tension.

use super::*;

#[test]
fn simplified_taut_tension_is_exact_and_errors_vanish() {
    let model = paper_model(1);
    let mut s = State::upright(1);
    s.q[0] = Vector3::x();
    let config = ControllerConfig {
        mode: Mode::Taut(TautGains {
            kq: 4.0,
            kw: 4.0,
            tension: 5.0,
            trajectory: DirectionTrajectory::FigureEight,
        }),
        model: ModelKind::Simplified,
        ..free_config()
    };
    let controller = Controller::new(config, &model, &s).unwrap();
    let mut sim = Simulation::new(model, controller, s, 1e-3);
    let mut worst: f64 = 0.0;
    for _ in 0..15000 {
        let sample = sim.sample();
        worst = worst.max((sample.tension - 5.0).abs());
        sim.step().unwrap();
    }
    let last = sim.sample();
    assert!(worst < 1e-9, "|T − T_d| reached {worst:e}");
    assert!(
        last.control.e_q < 1e-6 && last.control.e_w < 1e-6,
        "e_q {} e_ω {}",
        last.control.e_q,
        last.control.e_w
    );
}

#[test]
fn fig2_full_model_converges() {
    let sc = scenario("fig2-taut-n1.toml");
    let mut sim = Simulation::from_scenario(&sc).unwrap();
    for _ in 0..sc.steps() {
        sim.step().unwrap();
    }
    let s = sim.sample();
    assert!((s.t - 10.0).abs() < 1e-9);
    let e_x = (s.x - s.control.x_d.unwrap()).norm();
    println!(
        "Fig. 2 at 10 s: e_q {:.2e}, e_R {:.2e}, |T − T_d| {:.2e}, |x − x_d| {e_x:.2e}",
        s.control.e_q,
        s.control.e_r,
        (s.tension - 5.0).abs()
    );
    // About 10× what is measured (1.9e-7, 1.4e-11, 9e-16 N, 9.3e-7 m).
    assert!(s.control.e_q < 2e-6, "e_q = {}", s.control.e_q);
    assert!(s.control.e_r < 1.5e-10, "e_R = {}", s.control.e_r);
    assert!((s.tension - 5.0).abs() < 1e-14, "T = {}", s.tension);
    // The quadrotor is on the figure-eight: x = l q_d.
    assert!(e_x < 1e-5, "{e_x}");
}

#[test]
fn ten_minutes_stay_on_the_manifolds_and_keep_tracking() {
    let sc = scenario("fig2-taut-n1.toml");
    let mut sim = Simulation::from_scenario(&sc).unwrap();
    let (mut q_err, mut r_err): (f64, f64) = (0.0, 0.0);
    for k in 0..600_000u64 {
        sim.step().unwrap();
        if k % 1000 == 0 {
            q_err = q_err.max((sim.state.q[0].norm() - 1.0).abs());
            r_err = r_err.max(orthogonality_error(&sim.state.r));
        }
    }
    assert!(
        q_err < 1e-9 && r_err < 1e-9,
        "‖q‖−1 {q_err:e}, ‖RᵀR−I‖ {r_err:e}"
    );
    let s = sim.sample();
    assert!(s.control.e_q < 1e-3 && s.control.e_r < 1e-3 && (s.tension - 5.0).abs() < 1e-2);
}

fn lateral_rms_after(sc: &Scenario, t0: f64) -> (f64, f64) {
    let mut sim = Simulation::from_scenario(sc).unwrap();
    let (mut s1, mut s3, mut k) = (0.0, 0.0, 0usize);
    for step in 1..=sc.steps() {
        sim.step().unwrap();
        if sim.t >= t0 && step % 10 == 0 {
            let s = sim.sample();
            let dir = s.x.normalize();
            let lat = |p: &V3| (p - dir * p.dot(&dir)).norm();
            s1 += lat(&s.link_ends[0]).powi(2);
            s3 += lat(&s.link_ends[2]).powi(2);
            k += 1;
        }
    }
    ((s1 / k as f64).sqrt(), (s3 / k as f64).sqrt())
}

#[test]
fn figs_3_and_4_vibrate_less_with_more_tension_and_fig5_damps() {
    let (a1, a3) = lateral_rms_after(&scenario("fig3-taut-n5-T10.toml"), 5.0);
    let (b1, b3) = lateral_rms_after(&scenario("fig4-taut-n5-T20.toml"), 5.0);
    println!(
        "RMS lateral deviation after 5 s: T_d=10: x1 {a1:.4} x3 {a3:.4}; T_d=20: x1 {b1:.4} x3 {b3:.4}"
    );
    assert!(
        a1 > 1e-3 && a3 > 1e-3 && b1 > 1e-3 && b3 > 1e-3,
        "vibration persists in both"
    );
    assert!(b1 < a1 && b3 < a3, "more tension, less vibration");

    let sc = scenario("fig5-flexible-n5.toml");
    let mut sim = Simulation::from_scenario(&sc).unwrap();
    for _ in 0..sc.steps() {
        sim.step().unwrap();
    }
    let s = sim.sample();
    let x_d = -E3 * 5.0;
    println!(
        "Fig. 5 final |x − x_d| = {:.3e} m, e_q = {:.3e}, e_ω = {:.3e}",
        (s.x - x_d).norm(),
        s.control.e_q,
        s.control.e_w
    );
    // About 10× what is measured (3.4e-6 m, 2.6e-5).
    assert!((s.x - x_d).norm() < 4e-5);
    assert!(s.control.stabilizing);
    assert!(
        s.control.e_q < 3e-4 && s.control.e_w < FIG5_EW_BOUND,
        "tether vibration damped"
    );
    let lat = s
        .link_ends
        .iter()
        .map(|p| (p.x * p.x + p.y * p.y).sqrt())
        .fold(0.0, f64::max);
    assert!(
        lat < a1.min(b1) / 10.0,
        "Fig. 5's deviation {lat} is far below Figs. 3–4's"
    );
}

#[test]
fn fig5_scenario_starts_hanging() {
    let sc = scenario("fig5-flexible-n5.toml");
    let x = sc.initial.position(&sc.model.link_len);
    assert!((x - Vector3::new(2.46, 0.0, -0.43)).norm() < 1e-10);
}

#[test]
fn flexible_thrust_stays_finite_on_a_taut_tether() {
    // All q_i equal: 𝓑(q) loses rank along q (Assumption 1's boundary).
    let model = paper_model(5);
    let mut s = State::upright(5);
    for q in s.q.iter_mut() {
        *q = Vector3::new(1.0, 0.0, -1.0).normalize();
    }
    let config = ControllerConfig {
        mode: Mode::Flexible(tetherquad::physics::controller::FlexibleGains::default()),
        model: ModelKind::Full,
        ..free_config()
    };
    let mut c = Controller::new(config, &model, &s).unwrap();
    let out = c.evaluate(&model, 0.5, &s);
    assert!(out.u.iter().all(|v| v.is_finite()) && out.moment.iter().all(|v| v.is_finite()));
    assert!(out.u_cmd.iter().all(|v| v.is_finite()));
    // Measured: |u_cmd| = 14.5 N (the Tikhonov damping of B_DAMPING keeps
    // the thrust of the order of the weight, 10.3 N). The moment is finite
    // but not small (6.3e5 N m): the attitude feedforward differentiates a
    // command that is not smooth at this boundary of D_x.
    assert!(out.u_cmd.norm() < 145.0, "|u_cmd| = {}", out.u_cmd.norm());
    assert!(out.u_cmd.norm() > 1.0, "|u_cmd| = {}", out.u_cmd.norm());
}
