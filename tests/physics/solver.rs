//! The chain's O(n) sweep against dense solves of the same equations, and the
//! tension of eqn T.

use super::*;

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
