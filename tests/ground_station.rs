//! The loads on the ground station (SPEC §8's columns for the paper's rigid
//! tether of fixed length): `anchor_force_*` is the force of the tether on
//! the anchor and `winch_tension` its tension there, checked against the
//! momentum balance of the whole system computed from the CSV's own
//! columns (second differences of the link ends and the vehicle, the
//! thrust `u`, the weights): `Σ m a = Σ m g e3 + u − F_anchor`.

use tetherquad::csv;
use tetherquad::physics::run::run;
use tetherquad::physics::scenario::Scenario;

fn shipped(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/assets/scenarios/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// `text` with `duration = secs`.
fn lasting(text: &str, secs: f64) -> String {
    text.lines()
        .map(|l| {
            if l.starts_with("duration") {
                format!("duration = {secs:?}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn table_of(text: &str) -> (Scenario, csv::Table) {
    let s = Scenario::from_toml(text).unwrap();
    let mut out = csv::header(s.model.n());
    run::<anyhow::Error>(&s, 1, |x| {
        csv::row(x, &mut out);
        Ok(())
    })
    .unwrap();
    (s.clone(), csv::Table::parse(&out).unwrap())
}

/// The worst gap between `anchor_force` and the momentum balance over the
/// rows, and the largest force (N).
fn balance(text: &str) -> (f64, f64) {
    let (s, t) = table_of(text);
    let n = s.model.n();
    let col = |c: &str| t.column(c).unwrap();
    let g = s.model.g;
    let (m, links) = (s.model.m, &s.model.link_mass);
    let end = |r: &Vec<f64>, i: usize, k: usize| -> f64 {
        if i == 0 {
            r[col(["anchor_x", "anchor_y", "anchor_z"][k])]
        } else {
            r[col(&csv::link_column(i, k))]
        }
    };
    let dt = t.rows[1][col("t")] - t.rows[0][col("t")];
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    for w in t.rows.windows(3) {
        let (a, b, c) = (&w[0], &w[1], &w[2]);
        for k in 0..3 {
            let acc = |i: usize| (end(a, i, k) - 2.0 * end(b, i, k) + end(c, i, k)) / (dt * dt);
            // Link i's centre is the middle of its ends; the vehicle is x_n.
            let mut ma = m * acc(n);
            for (i, mi) in links.iter().enumerate() {
                ma += mi * 0.5 * (acc(i) + acc(i + 1));
            }
            let weight = if k == 2 {
                (m + links.iter().sum::<f64>()) * g
            } else {
                0.0
            };
            let u = b[col(["ux", "uy", "uz"][k])];
            let expected = weight + u - ma;
            let got = b[col(["anchor_force_x", "anchor_force_y", "anchor_force_z"][k])];
            worst = worst.max((got - expected).abs());
            largest = largest.max(got.abs());
        }
        // The tension where the tether leaves the anchor: F · q_1.
        let q1: Vec<f64> = (0..3).map(|k| end(b, 1, k) - end(b, 0, k)).collect();
        let l1 = q1.iter().map(|v| v * v).sum::<f64>().sqrt();
        let f: Vec<f64> = ["anchor_force_x", "anchor_force_y", "anchor_force_z"]
            .iter()
            .map(|c| b[col(c)])
            .collect();
        let tension = (0..3).map(|k| f[k] * q1[k] / l1).sum::<f64>();
        assert!((b[col("winch_tension")] - tension).abs() < 1e-9 * (1.0 + tension.abs()));
        assert_eq!(b[col("length")], s.model.tether_length());
    }
    (worst, largest)
}

#[test]
fn the_force_on_the_anchor_is_the_momentum_balance_of_the_system() {
    // A fixed anchor (Fig. 3, taut; Fig. 5, a sagging chain) and an anchor
    // that heaves 0.5 m every 2 s (its acceleration is in the link ends'
    // second differences). Bounds about 10× the gaps measured (2.5e-3,
    // 1.1e-3, 2.1e-3 N: the second differences' error, O(dt²) of the
    // fourth derivative).
    let heave = shipped("fig3-taut-n5-T10.toml")
        + "\n[anchor]\n[[anchor.harmonic]]\namplitude = [0.0, 0.0, 0.5]\nperiod = 2.0\n";
    for (name, text, bound) in [
        ("fig3", shipped("fig3-taut-n5-T10.toml"), 2.5e-2),
        ("fig5", shipped("fig5-flexible-n5.toml"), 1.2e-2),
        ("fig3 on a heaving anchor", heave, 2e-2),
    ] {
        let (worst, largest) = balance(&lasting(&text, 2.0));
        println!("{name}: worst gap {worst:.2e} N of forces up to {largest:.2} N");
        assert!(largest > 1.0, "{name}: no load on the anchor ({largest} N)");
        assert!(
            worst < bound,
            "{name}: the anchor's force is off by {worst} N"
        );
    }
}

/// The stretch of a rigid link is 0, the winch's speed and power, the
/// ground's and the dampers' too: no winch, ground or elastic tether yet.
#[test]
fn a_rigid_tether_of_fixed_length_has_no_stretch_winch_or_ground_terms() {
    let (s, t) = table_of(&lasting(&shipped("fig5-flexible-n5.toml"), 0.5));
    let n = s.model.n();
    let mut zero: Vec<String> = ["reel_speed", "winch_power", "ground_power", "damping_power"]
        .iter()
        .map(|c| c.to_string())
        .collect();
    zero.extend((1..=n).map(csv::stretch_column));
    for c in &zero {
        let k = t.column(c).unwrap();
        assert!(t.rows.iter().all(|r| r[k] == 0.0), "{c}");
    }
    // The header ends with them, in SPEC §8's order.
    let header = csv::header(n);
    let tail: Vec<&str> = header.trim_end().split(',').rev().take(9 + n).collect();
    assert_eq!(
        tail[n..].iter().rev().copied().collect::<Vec<_>>(),
        csv::TETHER_COLUMNS
    );
}

/// One rod of 5 m on a ground through the anchor, no control (f = 0):
/// `extra` goes into `[ground]`, `omega` is the rod's initial rate.
fn on_the_ground(extra: &str, omega: [f64; 3], secs: f64) -> String {
    format!(
        "[quadrotor]\nmass = 0.755\ninertia = [0.0043, 0.0043, 0.0103]\n\
         [tether]\nlinks = 1\nmass = 0.3\nlength = 5.0\n\
         [initial]\ndirections = [[1.0, 0.0, 0.0]]\nangular_velocities = [{omega:?}]\n\
         [controller]\nmode = \"none\"\n\
         [simulation]\ndt = 0.001\nduration = {secs:?}\n\
         [ground]\n{extra}\n"
    )
}

/// `E(t) − E(0) − ∫ Σ powers dt` at the last row against `∫ |Σ powers| dt`
/// (trapezoid over every row), and the last row.
fn energy_gap(t: &csv::Table) -> (f64, f64, Vec<f64>) {
    let col = |c: &str| t.column(c).unwrap();
    let powers: Vec<usize> = [
        "thrust_power",
        "drag_power",
        "anchor_power",
        "winch_power",
        "ground_power",
        "damping_power",
    ]
    .iter()
    .map(|c| col(c))
    .collect();
    let p = |r: &Vec<f64>| powers.iter().map(|&k| r[k]).sum::<f64>();
    let (mut work, mut moved) = (0.0, 0.0);
    for w in t.rows.windows(2) {
        let h = w[1][col("t")] - w[0][col("t")];
        work += 0.5 * h * (p(&w[0]) + p(&w[1]));
        moved += 0.5 * h * (p(&w[0]).abs() + p(&w[1]).abs());
    }
    let last = t.rows.last().unwrap().clone();
    let change = last[col("energy")] - t.rows[0][col("energy")];
    ((change - work).abs(), moved, last)
}

/// SPEC §8's ground, by a static balance done by hand: a horizontal rod
/// lying on it comes to rest with the vehicle's end pushed `N / k` into the
/// ground, where `N = (m + m_1/2) g` (moments about the pivot: the rod's
/// weight acts at its middle), and the anchor holds the other `m_1 g / 2`;
/// the energy the ground's damper takes is `ground_power`'s.
#[test]
fn a_rod_on_the_ground_rests_on_it_as_a_static_balance_says() {
    let text = on_the_ground("", [0.0, 0.0, 0.0], 4.0);
    let (s, t) = table_of(&text);
    let g = s.model.g;
    let k = tetherquad::physics::scenario::DEFAULT_GROUND.stiffness;
    let col = |c: &str| t.column(c).unwrap();
    let (gap, moved, last) = energy_gap(&t);
    let normal = (0.755 + 0.15) * g;
    let depth = last[col("z")];
    assert!(
        (depth - normal / k).abs() < 1e-6 * normal / k + 1e-12,
        "the vehicle rests {depth} m into the ground, {} by hand",
        normal / k
    );
    let fz = last[col("anchor_force_z")];
    assert!(
        (fz - 0.15 * g).abs() < 1e-6,
        "the anchor holds {fz} N, {} by hand",
        0.15 * g
    );
    assert!(last[col("vz")].abs() < 1e-9 && last[col("ground_power")].abs() < 1e-9);
    // It fell 4.4 mm onto a damped spring: the damper took the energy.
    assert!(moved > 1e-3, "∫|P| dt = {moved}");
    // 1.7e-6 of the work measured (RK4 across the contact's onset, the
    // trapezoid over 1 ms rows): a bound 10× that.
    assert!(
        gap < 2e-5 * moved,
        "the energy balance is off by {gap} J of {moved}"
    );
}

/// Coulomb friction stops a rod swept over the ground at 1 rad/s (μ N ≈
/// 4.4 N at its far end against an inertia of 21 kg m² about the pivot:
/// about a second); without friction it keeps turning. Either way the
/// energy balance closes with `ground_power`.
#[test]
fn friction_stops_a_rod_swept_over_the_ground() {
    let speed = |text: &str| {
        let (_, t) = table_of(text);
        let (gap, moved, last) = energy_gap(&t);
        let col = |c: &str| t.column(c).unwrap();
        let v = (last[col("vx")].powi(2) + last[col("vy")].powi(2)).sqrt();
        (v, gap, moved)
    };
    let (stopped, gap, moved) = speed(&on_the_ground("friction = 0.5", [0.0, 0.0, 1.0], 3.0));
    println!("friction: {stopped:.2e} m/s at 3 s, gap {gap:.2e} J of {moved:.3} J");
    assert!(stopped < 1e-3, "the vehicle still slides at {stopped} m/s");
    assert!(moved > 5.0, "friction took {moved} J");
    assert!(
        // 4.1e-6 of the work measured: a bound 10× that.
        gap < 4e-5 * moved,
        "the energy balance is off by {gap} J of {moved}"
    );
    let (sliding, gap, moved) = speed(&on_the_ground("friction = 0.0", [0.0, 0.0, 1.0], 3.0));
    println!("no friction: {sliding:.4} m/s at 3 s, gap {gap:.2e} J of {moved:.3} J");
    assert!(
        (sliding - 5.0).abs() < 0.05,
        "without friction it slides at {sliding} m/s, not 5"
    );
    assert!(
        // 1.7e-6 of the work measured: a bound 10× that.
        gap < 2e-5 * moved,
        "the energy balance is off by {gap} J of {moved}"
    );
}

/// `[ground]` is validated like the rest: one line naming the key.
#[test]
fn bad_ground_keys_are_one_line_errors_naming_the_key() {
    for (line, key) in [
        ("stiffness = 0.0", "[ground] stiffness"),
        ("damping = -1.0", "[ground] damping"),
        ("friction = nan", "[ground] friction"),
        ("height = inf", "[ground] height"),
        ("stifness = 3.0", "stifness"),
    ] {
        let e = Scenario::from_toml(&on_the_ground(line, [0.0; 3], 1.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains(key) && !e.contains('\n'), "{line}: {e}");
    }
}
