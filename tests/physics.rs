//! Physics tests: no GPU. Each would fail if a sign or a factor of the
//! equation it covers were wrong.

use nalgebra::Vector3;
use tetherquad::physics::controller::{Controller, ControllerConfig, Mode, ModelKind, TautGains};
use tetherquad::physics::dynamics::{
    ChainAccel, Dynamics, LinkLoads, dense_omega_dot, dense_omega_dot_loaded,
};
use tetherquad::physics::energy::{total_energy, total_energy_paper};
use tetherquad::physics::model::Model;
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::Simulation;
use tetherquad::physics::so3::{E3, V3, orthogonality_error};
use tetherquad::physics::state::State;
use tetherquad::physics::trajectory::DirectionTrajectory;

fn scenario(name: &str) -> Scenario {
    Scenario::load(std::path::Path::new(&format!(
        "{}/assets/scenarios/{name}",
        env!("CARGO_MANIFEST_DIR")
    )))
    .unwrap()
}

/// A small deterministic generator (no dependency needed for this).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn v3(&mut self) -> V3 {
        Vector3::new(self.next(), self.next(), self.next())
    }
}

fn random_state(n: usize, rng: &mut Lcg) -> State {
    let mut s = State::upright(n);
    for i in 0..n {
        s.q[i] = rng.v3().normalize();
        s.omega[i] = rng.v3() * 2.0;
    }
    s.project();
    s
}

/// The paper's vehicle on n links of random masses and lengths.
fn random_model(n: usize, rng: &mut Lcg) -> Model {
    Model::new(
        0.755,
        [0.0043, 0.0043, 0.0103],
        (0..n).map(|_| 0.05 + 0.1 * rng.next().abs()).collect(),
        (0..n).map(|_| 0.2 + rng.next().abs()).collect(),
    )
    .unwrap()
}

/// Fig. 5's final e_ω, bound at about 10× its measured value (1.2e-4).
const FIG5_EW_BOUND: f64 = 1.2e-3;

fn paper_model(n: usize) -> Model {
    Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap()
}

#[test]
fn fast_solve_matches_dense_lu() {
    let mut rng = Lcg(7);
    for n in [1usize, 2, 3, 5, 20] {
        let model = random_model(n, &mut rng);
        let mut dynamics = Dynamics::new(n);
        let mut acc = ChainAccel::new(n);
        for _ in 0..20 {
            let s = random_state(n, &mut rng);
            let u = rng.v3() * 20.0;
            dynamics.chain(&model, &s.q, &s.omega, &u, &mut acc);
            let dense = dense_omega_dot(&model, &s.q, &s.omega, &u);
            let scale = 1.0 + dense.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (i, d) in dense.iter().enumerate() {
                let err = (acc.omega_dot[i] - d).norm();
                assert!(
                    err < 1e-10 * scale,
                    "n={n} link {i}: fast {} vs dense {d} (err {err:e})",
                    acc.omega_dot[i]
                );
                assert!(
                    acc.omega_dot[i].dot(&s.q[i]).abs() < 1e-10 * scale,
                    "ω̇_i ⊥ q_i"
                );
            }
        }
    }
}

#[test]
fn every_sweep_gives_the_pivot_force_of_the_sweep_that_keeps_joint_forces() {
    // The rigid winch's tension loop reads G_0 from the sweep without
    // joint forces (and from the controller's feedforward): it must be the
    // force sweep's G_0 bit for bit, with and without a stretch.
    let mut rng = Lcg(13);
    for n in [1usize, 5, 20] {
        let mut model = random_model(n, &mut rng);
        let mut dynamics = Dynamics::new(n);
        let mut acc = ChainAccel::new(n);
        let mut w = vec![V3::zeros(); n];
        for stretch in [0.0, 0.37] {
            model.stretch_accel = stretch;
            let s = random_state(n, &mut rng);
            let u = rng.v3() * 20.0;
            dynamics.chain_loaded(&model, &s.q, &s.omega, &u, None, &mut acc);
            let kept = acc.joint_force[0];
            assert_eq!(dynamics.pivot_force(), kept);
            dynamics.omega_dot_loaded(&model, &s.q, &s.omega, &u, None, &mut w);
            assert_eq!(dynamics.pivot_force(), kept, "n = {n}");
            assert_eq!(w, acc.omega_dot);
        }
    }
}

#[test]
fn affine_map_of_eqn_xddotft_matches_the_solver() {
    let mut rng = Lcg(11);
    let model = paper_model(5);
    let mut dynamics = Dynamics::new(5);
    let mut acc = ChainAccel::new(5);
    let s = random_state(5, &mut rng);
    let (x0, b) = dynamics.x_ddot_affine(&model, &s.q, &s.omega);
    for _ in 0..5 {
        let u = rng.v3() * 10.0;
        dynamics.chain(&model, &s.q, &s.omega, &u, &mut acc);
        assert!((acc.x_ddot - (x0 + b * u)).norm() < 1e-10 * (1.0 + acc.x_ddot.norm()));
    }
}

#[test]
fn tension_matches_eqn_t_for_one_link() {
    // (eqn T): T = m g q·e3 + m l ‖ω‖² + q·u (SPEC erratum E1: with the mass).
    let mut rng = Lcg(3);
    let model = paper_model(1);
    let mut dynamics = Dynamics::new(1);
    let mut acc = ChainAccel::new(1);
    for _ in 0..20 {
        let s = random_state(1, &mut rng);
        let u = rng.v3() * 15.0;
        dynamics.chain(&model, &s.q, &s.omega, &u, &mut acc);
        let (q, w) = (s.q[0], s.omega[0]);
        let t = model.m * model.g * q.dot(&E3) + model.m * 5.0 * w.norm_squared() + q.dot(&u);
        assert!((acc.tension(&s.q) - t).abs() < 1e-10 * (1.0 + t.abs()));
        // λ = m ẍ − u − m g e3 is the force of the tether on the quadrotor.
        let lambda = acc.x_ddot * model.m - u - E3 * (model.m * model.g);
        assert!((acc.tension(&s.q) + lambda.dot(&q)).abs() < 1e-10 * (1.0 + t.abs()));
    }
}

/// Loads on the links (forces anywhere along them, a tilted and scaled
/// gravity, a force on the vehicle) through the O(n) sweep against the dense
/// system with the generalized forces from virtual work.
#[test]
fn loaded_sweep_matches_the_dense_solve() {
    let mut rng = Lcg(11);
    for n in [1usize, 2, 5, 20] {
        let model = random_model(n, &mut rng);
        let mut dynamics = Dynamics::new(n);
        let mut acc = ChainAccel::new(n);
        for _ in 0..10 {
            let s = random_state(n, &mut rng);
            let u = rng.v3() * 20.0;
            let g = E3 * 9.81 + rng.v3() * 3.0;
            let mut loads = LinkLoads::weights(&model, &g);
            for i in 0..n {
                loads.add_force(i, &(rng.v3() * 2.0), rng.next().abs());
            }
            loads.vehicle += rng.v3();
            dynamics.chain_loaded(&model, &s.q, &s.omega, &u, Some(&loads), &mut acc);
            let dense = dense_omega_dot_loaded(&model, &s.q, &s.omega, &u, Some(&loads));
            let scale = 1.0 + dense.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (i, d) in dense.iter().enumerate() {
                let err = (acc.omega_dot[i] - d).norm();
                assert!(
                    err < 1e-10 * scale,
                    "n={n} link {i}: {} vs {d}",
                    acc.omega_dot[i]
                );
            }
            // The loads matter: without them the answer is another one.
            let plain = dense_omega_dot(&model, &s.q, &s.omega, &u);
            assert!((0..n).any(|i| (plain[i] - dense[i]).norm() > 1e-3 * scale));
        }
        // The weights in g e3 alone are the plain chain.
        let s = random_state(n, &mut rng);
        let u = rng.v3() * 20.0;
        let w = LinkLoads::weights(&model, &(E3 * model.g));
        let mut wd = vec![V3::zeros(); n];
        dynamics.omega_dot_loaded(&model, &s.q, &s.omega, &u, Some(&w), &mut wd);
        let mut plain = vec![V3::zeros(); n];
        dynamics.omega_dot(&model, &s.q, &s.omega, &u, &mut plain);
        for i in 0..n {
            assert!((wd[i] - plain[i]).norm() < 1e-12 * (1.0 + plain[i].norm()));
        }
    }
}

#[test]
fn energy_formulas_agree() {
    let mut rng = Lcg(5);
    for n in [1usize, 4, 9] {
        let model = paper_model(n);
        let mut s = random_state(n, &mut rng);
        s.big_omega = rng.v3();
        let (a, b) = (total_energy(&model, &s), total_energy_paper(&model, &s));
        assert!((a - b).abs() < 1e-11 * (1.0 + a.abs()), "n={n}: {a} vs {b}");
    }
}

fn free_config() -> ControllerConfig {
    ControllerConfig::new(Mode::None, ModelKind::Full)
}

/// Energy drift of the chain released at rest from horizontal (q_i = e1),
/// u = 0, M = 0, relative to m_T g L.
fn energy_drift(n: usize, dt: f64, duration: f64) -> Result<f64, String> {
    let model = paper_model(n);
    let mut s = State::upright(n);
    for q in s.q.iter_mut() {
        *q = Vector3::x();
    }
    s.big_omega = Vector3::new(0.3, -0.2, 1.0); // the free rigid body spins too
    let controller = Controller::new(free_config(), &model, &s).unwrap();
    let mut sim = Simulation::new(model.clone(), controller, s, dt);
    let e0 = total_energy(&model, &sim.state);
    let steps = (duration / dt).round() as u64;
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        sim.step().map_err(|e| e.to_string())?;
        if k % 50 == 0 {
            worst = worst.max((total_energy(&model, &sim.state) - e0).abs());
        }
    }
    Ok(worst / (model.total_mass() * model.g * model.tether_length()))
}

#[test]
fn energy_is_conserved_with_zero_input() {
    // Bounds at about 10x what docs/physics.md reports (largest error over 20 s,
    // relative to m_T g L): a wrong sign or factor anywhere in the dynamics
    // or the energy is orders of magnitude above them.
    for (n, dt, measured) in [
        (1usize, 1e-4, 5.0e-14),
        (2, 1e-4, 8.8e-14),
        (5, 1e-4, 2.4e-8),
        (5, 1e-3, 1.3e-4),
        (20, 1e-4, 8.0e-5),
    ] {
        let d = energy_drift(n, dt, 20.0).unwrap();
        println!("energy drift n={n} dt={dt:e} over 20 s: {d:.3e} m_T g L");
        assert!(
            d < 10.0 * measured,
            "n={n} dt={dt}: relative energy drift {d:e} (docs/physics.md: {measured:e})"
        );
    }
    // n = 20 at dt = 1e-3 is too coarse for the whipping tip: the run must
    // be stopped and reported (at t ≈ 8.2 s), not produce NaN.
    let e = energy_drift(20, 1e-3, 20.0).expect_err("n = 20 at dt = 1e-3 diverges");
    println!("n=20 dt=1e-3: {e}");
    assert!(e.starts_with("simulation diverged at t = "), "{e}");
    let t: f64 = e["simulation diverged at t = ".len()..]
        .split(' ')
        .next()
        .and_then(|t| t.parse().ok())
        .unwrap();
    assert!((7.0..9.5).contains(&t), "diverged at t = {t}");
}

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

/// The vehicle's acceleration in state `s` under inertial thrust `u`, from
/// the dense solve (not the O(n) sweep the simulator uses).
fn dense_x_ddot(model: &Model, s: &State, u: &V3) -> V3 {
    let w_dot = dense_omega_dot(model, &s.q, &s.omega, u);
    (0..s.n())
        .map(|i| {
            let (q, w) = (s.q[i], s.omega[i]);
            (w_dot[i].cross(&q) + w.cross(&w.cross(&q))) * model.link_len[i]
        })
        .sum()
}

/// The inertial thrust that was applied, recovered from the motion alone:
/// `ẍ` by a central second difference of the recorded positions, inverted
/// through the dense solve's affine map `u ↦ ẍ` (invertible for n ≥ 2).
fn recovered_thrust(model: &Model, s: &State, x_ddot: &V3) -> V3 {
    let a0 = dense_x_ddot(model, s, &V3::zeros());
    let cols: Vec<V3> = (0..3)
        .map(|k| dense_x_ddot(model, s, &V3::ith(k, 1.0)) - a0)
        .collect();
    let a = nalgebra::Matrix3::from_columns(&cols);
    a.try_inverse().expect("𝓑 is invertible for n ≥ 2") * (x_ddot - a0)
}

/// Runs `sc` and returns, for every interior step, the thrust and moment
/// recovered from the recorded motion beside the controller's report.
fn applied_inputs(sc: &Scenario, steps: usize) -> Vec<(V3, V3, tetherquad::physics::sim::Sample)> {
    let mut sim = Simulation::from_scenario(sc).unwrap();
    let mut rec = vec![(sim.sample(), sim.state.clone())];
    for _ in 0..steps {
        sim.step().unwrap();
        rec.push((sim.sample(), sim.state.clone()));
    }
    let (dt, j) = (sc.dt, sc.model.j);
    rec.windows(3)
        .map(|w| {
            let x_ddot = (w[2].0.x - w[1].0.x * 2.0 + w[0].0.x) / (dt * dt);
            let u = recovered_thrust(&sc.model, &w[1].1, &x_ddot);
            let big_omega_dot = (w[2].1.big_omega - w[0].1.big_omega) / (2.0 * dt);
            let om = w[1].1.big_omega;
            let m = j * big_omega_dot + om.cross(&(j * om));
            (u, m, w[1].0.clone())
        })
        .collect()
}

#[test]
fn actuator_limits_are_applied_and_logged() {
    // Fig. 5: its hanging chain is curved, so 𝓑 is well conditioned and
    // the motion gives the thrust back (a straight chain's 𝓑 is singular).
    let mut sc = scenario("fig5-flexible-n5.toml");
    // Unlimited, it asks for up to 21 N and 2.8 N m.
    let (lim_f, lim_m) = (14.0, 0.5);
    sc.controller.limits.max_thrust = Some(lim_f);
    sc.controller.limits.max_moment = Some(lim_m);
    let got = applied_inputs(&sc, 3000);
    // How well the motion gives the input back, where no limit acts.
    let free: Vec<_> = got
        .iter()
        .filter(|(_, _, s)| !s.control.saturated)
        .collect();
    let err_f = free
        .iter()
        .map(|(u, _, s)| (u - s.control.u).norm())
        .fold(0.0, f64::max);
    let err_m = free
        .iter()
        .map(|(_, m, s)| (m - s.control.moment).norm())
        .fold(0.0, f64::max);
    let (max_f, max_m) = got.iter().fold((0.0f64, 0.0f64), |(a, b), (u, m, _)| {
        (a.max(u.norm()), b.max(m.norm()))
    });
    let saturated = got.iter().filter(|(_, _, s)| s.control.saturated).count();
    println!(
        "recovered from the motion: max f {max_f:.4} N (recovery error {err_f:.1e}), max ‖M‖ {max_m:.5} N m ({err_m:.1e}); {saturated} saturated steps"
    );
    assert!(saturated > 10, "the manoeuvre needs more than the limits");
    assert!(
        max_f <= lim_f + 3.0 * err_f && max_f > lim_f - 3.0 * err_f - 1e-3,
        "{max_f}"
    );
    assert!(
        max_m <= lim_m + 3.0 * err_m && max_m > lim_m - 3.0 * err_m - 1e-4,
        "{max_m}"
    );
    assert!(
        err_f < 0.05 && err_m < 5e-3,
        "the recovery itself: {err_f}, {err_m}"
    );
}

/// A rotor pushes, it cannot pull: an open-loop `f = −5 N` applies nothing
/// by default (the chain and vehicle fall freely), and −5 N with a
/// `min_thrust` that allows it.
#[test]
fn thrust_is_not_negative_unless_allowed() {
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig5-flexible-n5.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("mode = \"flexible\"", "mode = \"open-loop\"")
        + "\n[controller.open_loop]\nf = -5.0\nmoment = [0.0, 0.0, 0.0]\n";
    let sc = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e}"));
    for (min, want) in [(None, 0.0), (Some(-10.0), 5.0)] {
        let mut sc = sc.clone();
        if let Some(m) = min {
            sc.controller.limits.min_thrust = m;
        }
        let got = applied_inputs(&sc, 200);
        for (u, _, s) in &got {
            assert_eq!(s.control.saturated, min.is_none());
            // −f R e3 with f = −5: +5 along b3.
            let b3 = s.r.column(2).into_owned();
            assert!((u - b3 * want).norm() < 1e-3, "min {min:?}: applied {u:?}");
        }
    }
    let bad = text.replace(
        "[quadrotor]\n",
        "[quadrotor]\nmin_thrust = 20.0\nmax_thrust = 15.0\n",
    );
    let e = Scenario::from_toml(&bad).unwrap_err().to_string();
    assert!(e.contains("[quadrotor] min_thrust"), "{e}");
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

/// The spring pull (the window's Ctrl+drag) is part of the dynamics: with no
/// damping, the chain's energy plus the spring's is conserved; the pull
/// moves the chain; on release the chain's own energy is conserved again.
#[test]
fn a_spring_pull_conserves_energy_with_the_spring_and_ends_on_release() {
    use tetherquad::physics::sim::Pull;
    let n = 3;
    let model = paper_model(n);
    let mut s = State::upright(n);
    for q in s.q.iter_mut() {
        *q = Vector3::x();
    }
    let dt = 1e-4;
    let free = |s: &State| {
        let c = Controller::new(free_config(), &model, s).unwrap();
        Simulation::new(model.clone(), c, s.clone(), dt)
    };
    let (mut pulled, mut reference) = (free(&s), free(&s));
    for (link, arm) in [(1usize, 0.5), (3, 0.0)] {
        let pull = Pull {
            link,
            arm,
            target: Vector3::new(2.0, 1.0, -2.0),
            stiffness: 20.0,
            damping: 0.0,
        };
        pulled.set_pull(Some(pull));
        let spring = |sim: &Simulation| {
            let (p, _) = pull.point(&model, &sim.state);
            0.5 * pull.stiffness * (pull.target - p).norm_squared()
        };
        let e0 = total_energy(&model, &pulled.state) + spring(&pulled);
        let scale = model.total_mass() * model.g * model.tether_length();
        let mut worst = 0.0f64;
        for _ in 0..10_000 {
            pulled.step().unwrap();
            reference.step().unwrap();
            let e = total_energy(&model, &pulled.state) + spring(&pulled);
            worst = worst.max((e - e0).abs() / scale);
        }
        println!("pull on link {link}: energy + spring drift {worst:.2e} m_T g L");
        assert!(
            worst < 5e-9,
            "link {link}: drift {worst:e} (measured 5.4e-10 at most)"
        );
        // The pull moves the chain: away from the free run.
        let gap = (pulled.state.position(&model.link_len)
            - reference.state.position(&model.link_len))
        .norm();
        assert!(gap > 0.1, "link {link}: only {gap} m from the free run");
    }
    // Released: the chain's own energy is conserved again.
    pulled.set_pull(None);
    let e0 = total_energy(&model, &pulled.state);
    for _ in 0..10_000 {
        pulled.step().unwrap();
    }
    let drift = (total_energy(&model, &pulled.state) - e0).abs()
        / (model.total_mass() * model.g * model.tether_length());
    assert!(drift < 1e-9, "after release: drift {drift:e}");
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
