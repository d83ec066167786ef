//! Unit tests of [`super::Dynamics`] and the sweep (kept apart: dynamics.rs has one job).

use super::*;

/// The residual is the sweep's own equations: for the sweep's `ω̇` it
/// vanishes; for another acceleration `a` it is the moment load that
/// makes `a` the answer, so the kept factors' response to it is exactly
/// `a − ω̇` (the sweep is linear in its loads). Plain weights, loads on
/// the links and the vehicle, and a link of varying length.
#[test]
fn the_moment_residual_is_what_the_sweep_answers_to() {
    let n = 17;
    let mut model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let q: Vec<V3> = (0..n)
        .map(|i| V3::new((1.1 * i as f64).sin(), (0.6 * i as f64).cos(), -0.8).normalize())
        .collect();
    let w: Vec<V3> = q
        .iter()
        .enumerate()
        .map(|(i, qi)| V3::new(0.5, 0.2 * i as f64, -0.3).cross(qi))
        .collect();
    let u = V3::new(0.8, -0.3, -12.0);
    let mut loads = LinkLoads::weights(&model, &V3::new(0.3, -0.2, 9.81));
    loads.add_force(4, &V3::new(0.0, 0.5, 0.1), 0.3);
    loads.vehicle += V3::new(0.4, 0.1, 0.0);
    for (l, stretch) in [(None, 0.0), (Some(&loads), 0.0), (None, 0.37)] {
        model.stretch_accel = stretch;
        let mut d = Dynamics::new(n);
        let mut w0 = vec![V3::zeros(); n];
        d.omega_dot_kept(&model, &q, &w, &u, l, &mut w0);
        let mut p = vec![V3::zeros(); n];
        Dynamics::moment_residual(&model, &q, &w, &w0, &u, l, &mut p);
        let scale = w0.iter().map(|x| x.norm()).fold(0.0, f64::max);
        let load = p.iter().map(|x| x.norm()).fold(0.0, f64::max);
        // Measured 2e-15 of the weights' moments (about 1 N).
        assert!(load < 1e-12, "the sweep's own ω̇ leaves {load:.2e}");
        let a: Vec<V3> = (0..n)
            .map(|i| w0[i] + q[i].cross(&V3::new(0.3, -0.1 * i as f64, 0.2)))
            .collect();
        Dynamics::moment_residual(&model, &q, &w, &a, &u, l, &mut p);
        let mut dw = vec![V3::zeros(); n];
        d.moment_response(&model, &q, &p, &mut dw);
        let mut worst = 0.0f64;
        for i in 0..n {
            worst = worst.max((w0[i] + dw[i] - a[i]).norm() / scale);
        }
        assert!(worst < 1e-12, "{worst:.2e} (stretch {stretch})");
    }
}

/// The residual's rate along the flow is its derivative: against
/// Richardson-extrapolated central differences of
/// [`Dynamics::moment_residual`] along `(ω × q, ω̇)` with the thrust and
/// the loads moving, for any held `ω̇` (not only the sweep's), links off
/// the unit sphere, loads on the links and a link of varying length.
#[test]
fn the_moment_residual_rate_is_its_derivative() {
    let n = 9;
    let mut model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let q: Vec<V3> = (0..n)
        .map(|i| {
            let d = V3::new((0.7 * i as f64).sin(), (1.3 * i as f64).cos(), -0.9).normalize();
            d * (1.0 + 1e-3 * i as f64)
        })
        .collect();
    let w: Vec<V3> = q
        .iter()
        .enumerate()
        .map(|(i, qi)| V3::new(0.6, -0.25 * i as f64, 0.4).cross(qi) + qi * 0.05)
        .collect();
    let a: Vec<V3> = (0..n)
        .map(|i| V3::new(1.5 - 0.3 * i as f64, 0.7, -0.2 * i as f64))
        .collect();
    let (u, u_dot) = (V3::new(0.8, -0.3, -12.0), V3::new(-2.0, 1.5, 4.0));
    let mut loads = LinkLoads::weights(&model, &V3::new(0.3, -0.2, 9.81));
    loads.add_force(4, &V3::new(0.0, 0.5, 0.1), 0.3);
    loads.vehicle += V3::new(0.4, 0.1, 0.0);
    let mut rate = LinkLoads::weights(&model, &V3::new(-1.2, 0.8, 0.5));
    rate.add_force(2, &V3::new(0.7, -0.4, 0.9), 0.6);
    rate.vehicle += V3::new(0.0, -0.6, 0.3);
    let along = |l: &LinkLoads, r: &LinkLoads, tau: f64| LinkLoads {
        force: (0..n).map(|i| l.force[i] + r.force[i] * tau).collect(),
        moment: (0..n).map(|i| l.moment[i] + r.moment[i] * tau).collect(),
        vehicle: l.vehicle + r.vehicle * tau,
    };
    for (with_loads, stretch) in [(false, 0.0), (true, 0.0), (false, 0.37)] {
        model.stretch_accel = stretch;
        let residual = |tau: f64| {
            let qt: Vec<V3> = (0..n).map(|i| q[i] + w[i].cross(&q[i]) * tau).collect();
            let wt: Vec<V3> = (0..n).map(|i| w[i] + a[i] * tau).collect();
            let lt = along(&loads, &rate, tau);
            let mut p = vec![V3::zeros(); n];
            let l = with_loads.then_some(&lt);
            Dynamics::moment_residual(&model, &qt, &wt, &a, &(u + u_dot * tau), l, &mut p);
            p
        };
        let central = |h: f64| {
            let (p, m) = (residual(h), residual(-h));
            (0..n)
                .map(|i| (p[i] - m[i]) / (2.0 * h))
                .collect::<Vec<V3>>()
        };
        let (c1, c2) = (central(2e-3), central(1e-3));
        let mut got = vec![V3::zeros(); n];
        let mut scratch = vec![[V3::zeros(); 5]; n];
        let l = with_loads.then_some((&loads, &rate));
        Dynamics::moment_residual_rate(&model, &q, &w, &a, &u, &u_dot, l, &mut scratch, &mut got);
        let scale = c2.iter().map(|x| x.norm()).fold(0.0, f64::max);
        assert!(scale > 1.0, "{scale}");
        let mut worst = 0.0f64;
        for i in 0..n {
            let want = (c2[i] * 4.0 - c1[i]) / 3.0;
            worst = worst.max((got[i] - want).norm() / scale);
        }
        // Measured: about 1e-11 (the extrapolation's O(h⁴) and rounding).
        assert!(
            worst < 1e-9,
            "{worst:.2e} (loads {with_loads}, stretch {stretch})"
        );
    }
}

/// The sweep is affine in the thrust: the kept factors' answer to an
/// extra vehicle force is the difference of two whole sweeps, `ω̇` and
/// `G_0` both.
#[test]
fn the_force_response_is_the_difference_of_two_sweeps() {
    let n = 19;
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let q: Vec<V3> = (0..n)
        .map(|i| V3::new((0.9 * i as f64).cos(), (0.4 * i as f64).sin(), -0.7).normalize())
        .collect();
    let w: Vec<V3> = q
        .iter()
        .map(|qi| V3::new(-0.2, 0.6, 0.1).cross(qi))
        .collect();
    let u = V3::new(0.5, 0.2, -11.0);
    let du = V3::new(-1.3, 0.4, 2.1);
    let mut loads = LinkLoads::weights(&model, &V3::new(0.1, 0.0, 9.81));
    loads.add_force(7, &V3::new(0.2, -0.5, 0.0), 0.5);
    for l in [None, Some(&loads)] {
        let mut d = Dynamics::new(n);
        let (mut w0, mut w1, mut dw) = (
            vec![V3::zeros(); n],
            vec![V3::zeros(); n],
            vec![V3::zeros(); n],
        );
        d.omega_dot_loaded(&model, &q, &w, &(u + du), l, &mut w1);
        let g1 = d.pivot_force();
        d.omega_dot_kept(&model, &q, &w, &u, l, &mut w0);
        let g0 = d.pivot_force();
        let dg = d.force_response(&model, &q, &du, &mut dw);
        let scale = w1.iter().map(|x| x.norm()).fold(0.0, f64::max);
        let worst = (0..n)
            .map(|i| (w0[i] + dw[i] - w1[i]).norm())
            .fold(0.0, f64::max)
            / scale;
        let gap = (g0 + dg - g1).norm() / g1.norm();
        assert!(worst < 1e-13 && gap < 1e-14, "ω̇ {worst:.2e}, G_0 {gap:.2e}");
        assert!(dw.iter().map(|x| x.norm()).fold(0.0, f64::max) > 1e-2 * scale);
    }
}

/// The stretch sensitivity on kept factors against two whole sweeps at
/// `l̈/l = 0` and `= a`, whose difference it must be (the sweep is
/// affine in `l̈/l`); with loads on the links too. A kept sweep gives
/// the plain one's bits, and a later sweep leaves the factors alone.
#[test]
fn the_stretch_sensitivity_on_kept_factors_is_the_difference_of_two_sweeps() {
    let n = 23;
    let mut model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let q: Vec<V3> = (0..n)
        .map(|i| V3::new((1.3 * i as f64).sin(), (0.7 * i as f64).cos(), -0.6).normalize())
        .collect();
    let w: Vec<V3> = q
        .iter()
        .map(|qi| V3::new(0.5, 0.2, -0.3).cross(qi))
        .collect();
    let u = V3::new(0.8, -0.3, -12.0);
    let mut loads = LinkLoads::weights(&model, &V3::new(0.3, 0.0, 9.81));
    loads.add_force(4, &V3::new(0.0, 0.5, 0.1), 0.3);
    for l in [None, Some(&loads)] {
        let mut d = Dynamics::new(n);
        let (mut w0, mut wk, mut wa, mut dw) = (
            vec![V3::zeros(); n],
            vec![V3::zeros(); n],
            vec![V3::zeros(); n],
            vec![V3::zeros(); n],
        );
        model.stretch_accel = 0.0;
        d.omega_dot_loaded(&model, &q, &w, &u, l, &mut w0);
        let g0 = d.pivot_force();
        d.omega_dot_kept(&model, &q, &w, &u, l, &mut wk);
        assert_eq!(w0, wk);
        assert_eq!(g0, d.pivot_force());
        let a = 0.37;
        model.stretch_accel = a;
        d.omega_dot_loaded(&model, &q, &w, &u, l, &mut wa);
        let ga = d.pivot_force();
        model.stretch_accel = 0.0;
        let dg = d.stretch_sensitivity(&model, &q, &mut dw);
        let scale = wa.iter().map(|x| x.norm()).fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for i in 0..n {
            worst = worst.max((w0[i] + dw[i] * a - wa[i]).norm() / scale);
        }
        let gap = (g0 + dg * a - ga).norm() / ga.norm();
        // Measured 1.9e-14 and 6.1e-16.
        assert!(worst < 2e-13 && gap < 1e-14, "ω̇ {worst:.2e}, G_0 {gap:.2e}");
        // A unit of l̈/l moves the pivot force by more than rounding:
        // the test sees it.
        assert!((dg * a).norm() > 1e-3 * ga.norm(), "{dg}");
    }
}

/// The AVX2 lanes against the portable ones: the same operations in
/// the same order, so the same bits. Two different implementations in
/// every build (the AVX2 one is compiled for tests on any x86-64); on a
/// CPU without AVX2 the test says that it was skipped.
#[cfg(target_arch = "x86_64")]
#[test]
fn avx_and_portable_lanes_agree_bit_for_bit() {
    use crate::physics::lanes::avx::Avx;
    if !std::arch::is_x86_feature_detected!("avx2") {
        println!("skipped: this CPU has no AVX2, only the portable lanes run");
        return;
    }
    let n = 37;
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let q: Vec<V3> = (0..n)
        .map(|i| V3::new((1.7 * i as f64).sin(), (2.3 * i as f64).cos(), -0.4).normalize())
        .collect();
    let w: Vec<V3> = q
        .iter()
        .map(|qi| V3::new(0.3, -0.2, 0.5).cross(qi))
        .collect();
    let u = V3::new(0.4, -0.3, -9.0);
    let (mut s1, mut s2) = (ChainSolver::<1>::new(n), ChainSolver::<1>::new(n));
    let (mut a1, mut a2) = (ChainAccel::new(n), ChainAccel::new(n));
    let x1 = chain_with::<Avx, true, false>(
        &mut s1,
        &model,
        &q,
        &w,
        &u,
        None,
        &mut a1.omega_dot,
        &mut a1.joint_force,
    );
    let x2 = chain_with::<L4, true, false>(
        &mut s2,
        &model,
        &q,
        &w,
        &u,
        None,
        &mut a2.omega_dot,
        &mut a2.joint_force,
    );
    assert_eq!(a1.omega_dot, a2.omega_dot);
    assert_eq!(a1.joint_force, a2.joint_force);
    assert_eq!(x1, x2);
    // The build's lanes without the joint forces: the same accelerations.
    let mut wd = vec![V3::zeros(); n];
    let x3 = Dynamics::new(n).omega_dot(&model, &q, &w, &u, &mut wd);
    assert_eq!(wd, a1.omega_dot);
    assert_eq!(x3, x1);
    let (mut f1, mut f2) = (ChainSolver::<4>::new(n), ChainSolver::<4>::new(n));
    assert_eq!(
        affine_with::<Avx>(&mut f1, &model, &q, &w, None),
        affine_with::<L4>(&mut f2, &model, &q, &w, None)
    );
}

/// A vertical chain at rest under a thrust that holds the vehicle and
/// pulls with `T` (a static balance done by hand): nothing accelerates,
/// and the axial force at the middle of link i is `T` less the weight
/// of the links above it and half its own. `out` starts sized for
/// another n: the solver resizes it.
#[test]
fn a_vertical_chain_at_rest_carries_the_tension_of_a_static_balance() {
    let n = 4;
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let g = model.g;
    let t = 20.0;
    let q = vec![-crate::physics::so3::E3; n];
    let w = vec![V3::zeros(); n];
    let u = -crate::physics::so3::E3 * (model.m * g + t);
    let mut out = ChainAccel::new(1);
    Dynamics::new(n).chain_loaded(&model, &q, &w, &u, None, &mut out);
    assert!(out.x_ddot.norm() < 1e-12, "ẍ = {}", out.x_ddot);
    assert!(out.omega_dot.iter().all(|a| a.norm() < 1e-12));
    assert!((out.tension(&q) - t).abs() < 1e-12);
    for i in 0..n {
        let above: f64 = model.link_mass[i + 1..].iter().sum();
        let mid = t - g * (above + 0.5 * model.link_mass[i]);
        let got = out.link_tension(&q, i);
        assert!((got - mid).abs() < 1e-12, "link {i}: {got} against {mid}");
    }
}
