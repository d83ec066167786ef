//! The inputs the plant applies: thrust recovered from the motion, actuator
//! limits, thrust not negative.

use super::*;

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
