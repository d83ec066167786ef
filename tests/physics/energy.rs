//! Energy: the two formulas agree, it is conserved with zero input and with a
//! spring pull.

use super::*;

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
