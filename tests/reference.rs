//! SPEC §9's own references in the loop: waypoints and CSV trajectories
//! through the spline, and a T_d schedule. Checked against computations
//! apart from the reference code: the tension the simplified model's
//! dynamics produce, the linear error dynamics (eqn uFT) imposes, and the
//! built-in figure-eight run. No GPU.

use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::{Sample, Simulation};

fn shipped_text(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/assets/scenarios/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn run(s: &Scenario, duration: f64, mut each: impl FnMut(&Sample)) {
    let mut sim = Simulation::from_scenario(s).unwrap();
    let mut sample = sim.sample();
    each(&sample);
    for _ in 0..(duration / s.dt).round() as u64 {
        sim.step().unwrap();
        sim.sample_into(&mut sample);
        each(&sample);
    }
}

#[test]
fn the_taut_law_holds_a_tension_schedule_exactly() {
    // Fig. 2 on the simplified model, where the taut law makes T = T_d at
    // every instant (the link's tension is what the dynamics produce):
    // T_d ramps 5 → 15 N over 2–6 s, then holds.
    let text = shipped_text("fig2-taut-n1.toml")
        .replace("model = \"full\"", "model = \"simplified\"")
        + "\n[reference]\ntension = [[2.0, 5.0], [6.0, 15.0]]\n";
    let s = Scenario::from_toml(&text).unwrap();
    let mut worst = 0.0f64;
    let mut count = 0;
    run(&s, 8.0, |smp| {
        let want = if smp.t <= 2.0 {
            5.0
        } else if smp.t >= 6.0 {
            15.0
        } else {
            5.0 + 2.5 * (smp.t - 2.0)
        };
        let td = smp.control.tension_d.unwrap();
        assert!(
            (td - want).abs() < 1e-12,
            "t = {}: T_d {td} vs {want}",
            smp.t
        );
        worst = worst.max((smp.tension - want).abs());
        count += 1;
    });
    eprintln!("|T − T_d(t)| ≤ {worst:.1e} N over {count} samples");
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn the_flexible_law_tracks_waypoints_with_the_error_dynamics_it_imposes() {
    // Fig. 5 on the simplified model, tracking waypoints for the whole run
    // (switch_time beyond it): (eqn uFT) makes ë + k_v ė + k_x e = 0 for
    // e = x − x_d(t), so with k_x = k_v = 4 (a double pole at −2) the error
    // is (e0 + (ė0 + 2 e0) t) e^(−2t) whatever the waypoints do.
    let text = shipped_text("fig5-flexible-n5.toml")
        .replace("model = \"full\"", "model = \"simplified\"")
        .replace("switch_time = 3.0", "switch_time = 100.0")
        + "\n[reference]\nkind = \"waypoints\"\npoints = [[0.0, 2.0, 0.0, -1.0], [2.0, 1.5, 0.5, -2.5], [4.0, 0.0, 1.0, -4.0], [6.0, -1.0, 0.0, -4.5]]\n";
    let s = Scenario::from_toml(&text).unwrap();
    let reference = s.reference.clone().unwrap();
    let (mut e0, mut de0) = (None, None);
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    run(&s, 6.0, |smp| {
        let (xd, vd, _) = reference.position_at(smp.t).unwrap();
        assert!((smp.control.x_d.unwrap() - xd).norm() < 1e-15);
        let (e, de) = (smp.x - xd, smp.v - vd);
        let (e0, de0) = (*e0.get_or_insert(e), *de0.get_or_insert(de));
        let want = (e0 + (de0 + e0 * 2.0) * smp.t) * (-2.0 * smp.t).exp();
        worst = worst.max((e - want).norm());
        scale = scale.max(e.norm());
    });
    eprintln!("tracking error against its closed form: {worst:.1e} m (of {scale:.2} m)");
    assert!(scale > 0.3, "{scale}");
    assert!(worst < 1e-6, "{worst:e}");
}

/// `[reference]` of a CSV of the figure-eight's `q_d` sampled every
/// millisecond, in a folder of its own.
fn figure_eight_csv(dir: &std::path::Path, base: &str) -> Scenario {
    let csv = dir.join("eight.csv");
    let mut text = String::from("t,qd_x,qd_y,qd_z\n");
    let eight = tetherquad::physics::trajectory::DirectionTrajectory::FigureEight;
    for k in 0..=10_500 {
        let t = k as f64 * 1e-3;
        let q = eight.at(t).q;
        text += &format!("{t:?},{:?},{:?},{:?}\n", q.x, q.y, q.z);
    }
    std::fs::write(&csv, text).unwrap();
    let scenario = dir.join("eight.toml");
    std::fs::write(
        &scenario,
        format!("{base}\n[reference]\nkind = \"csv\"\nfile = \"eight.csv\"\n"),
    )
    .unwrap();
    // The file is read relative to the scenario's folder.
    Scenario::load(&scenario).unwrap()
}

fn worst_gap(a: &Scenario, b: &Scenario, duration: f64) -> f64 {
    let (mut xa, mut xb) = (Vec::new(), Vec::new());
    run(a, duration, |s| xa.push(s.x));
    run(b, duration, |s| xb.push(s.x));
    xa.iter()
        .zip(&xb)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
}

#[test]
fn a_csv_sampled_from_the_figure_eight_flies_the_figure_eight() {
    // Fig. 3 on the simplified model (the law reads q_d, ω_d, ω̇_d: the
    // spline's p, ṗ, p̈, good to O(h²) of its 1 ms knots): the run on the
    // CSV is the built-in figure-eight's to 1e-6 m over 10 s.
    let dir = tempfile::tempdir().unwrap();
    let simplified =
        shipped_text("fig3-taut-n5-T10.toml").replace("model = \"full\"", "model = \"simplified\"");
    let gap = worst_gap(
        &Scenario::from_toml(&simplified).unwrap(),
        &figure_eight_csv(dir.path(), &simplified),
        10.0,
    );
    eprintln!("figure-eight from a CSV, simplified model: {gap:.1e} m from the built-in run");
    assert!(gap < 1e-6 && gap > 0.0, "{gap:e}");
    // The full model's attitude feedforward also reads the jerk, which a
    // cubic holds piecewise constant: 1.6e-4 m there (4.8e-3 m before the
    // predictions kept to the piece of their instant).
    let full = shipped_text("fig3-taut-n5-T10.toml");
    let gap = worst_gap(
        &Scenario::from_toml(&full).unwrap(),
        &figure_eight_csv(dir.path(), &full),
        10.0,
    );
    eprintln!("full model: {gap:.1e} m");
    assert!(gap < 5e-4, "{gap:e}");
}

#[test]
fn bad_references_are_named() {
    let fig3 = shipped_text("fig3-taut-n5-T10.toml");
    let fig5 = shipped_text("fig5-flexible-n5.toml");
    for (base, section, want) in [
        (
            &fig3,
            "kind = \"spline\"\npoints = [[0.0, 0.0, 0.0, -1.0], [1.0, 1.0, 0.0, -1.0]]",
            "[reference] kind: must be \"waypoints\" or \"csv\"",
        ),
        (
            &fig3,
            "points = [[0.0, 0.0, 0.0, -1.0]]",
            "[reference] points: needs at least 2 points",
        ),
        (
            &fig3,
            "points = [[0.0, 0.0, 0.0, -1.0], [0.0, 1.0, 0.0, -1.0]]",
            "times must increase",
        ),
        (
            &fig3,
            "points = [[0.0, 0.0, 0.0, -1.0], [1.0, 0.0, 0.0, 0.0]]",
            "a direction at t = 1 is zero",
        ),
        (
            &fig3,
            "points = [[0.0, 0.0, 0.0, -1.0], [1.0, 1.0, 0.0, -1.0]]\ninterpolation = \"spline\"",
            "[reference] interpolation",
        ),
        (
            &fig3,
            "kind = \"csv\"\nfile = \"/nonexistent/traj.csv\"",
            "cannot read",
        ),
        (&fig3, "tension = [[0.0, 10.0], [1.0, -2.0]]", "T_d > 0"),
        (&fig5, "tension = [[0.0, 10.0]]", "no tension set point"),
    ] {
        let text = format!("{base}\n[reference]\n{section}\n");
        let e = Scenario::from_toml(&text)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains(want), "{section}: {e}");
    }
    // A CSV of positions for the taut law, and its columns.
    let dir = tempfile::tempdir().unwrap();
    for (body, want) in [
        ("t,xd_x,xd_y,xd_z\n0,0,0,-5\n1,1,0,-5\n", "gives positions"),
        ("t,x,y,z\n0,0,0,-5\n", "has neither"),
        (
            "t,qd_x,qd_y,qd_z\n0,0,0,-1\n1,abc,0,-1\n",
            "line 3: \"abc\" is not a number",
        ),
    ] {
        let f = dir.path().join("r.csv");
        std::fs::write(&f, body).unwrap();
        let text = format!(
            "{fig3}\n[reference]\nkind = \"csv\"\nfile = {:?}\n",
            f.display().to_string()
        );
        let e = Scenario::from_toml(&text)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains(want), "{body}: {e}");
    }
}
