//! SPEC §8's elastic tether and winch, against computations of their own:
//! the elastic catenary solved by Newton from Irvine's closed form, a
//! static balance on the ground done by hand, the schedule's integral, the
//! energy balance closed from the CSV, the stable step's bound, and the
//! stiff limit against the paper's rigid chain.

mod common;

use tetherquad::csv;
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::{Pull, Simulation};
use tetherquad::physics::so3::V3;

/// A scenario of `links` elastic segments of the paper's tether (5 m,
/// 0.3 kg) with `extra` TOML appended (tables after `[simulation]`).
fn elastic(links: usize, tether: &str, controller: &str, sim: &str, extra: &str) -> String {
    format!(
        r#"
[quadrotor]
mass = 0.755
inertia = [0.0043, 0.0043, 0.0103]

[tether]
links = {links}
mass = 0.3
length = 5.0
model = "elastic"
{tether}

{controller}

[simulation]
{sim}

{extra}
"#
    )
}

fn table_of(s: &Scenario) -> csv::Table {
    common::csv_of(s, 1)
}

/// Irvine's elastic catenary from the anchor (s = 0) to the point
/// `(span, rise)` (horizontal, up) for an unstretched length `l0`, weight
/// `w` per unstretched metre and stiffness `ea`: the horizontal tension H
/// and the anchor's vertical component V0 by Newton, then the point at
/// arc length s (unstretched).
struct Catenary {
    h: f64,
    v0: f64,
    w: f64,
    ea: f64,
}

impl Catenary {
    fn at(&self, s: f64) -> (f64, f64) {
        let (h, v0, w, ea) = (self.h, self.v0, self.w, self.ea);
        let v = v0 + w * s;
        let x = h * s / ea + h / w * ((v / h).asinh() - (v0 / h).asinh());
        let y = (v0 * s + w * s * s / 2.0) / ea
            + ((h * h + v * v).sqrt() - (h * h + v0 * v0).sqrt()) / w;
        (x, y)
    }

    fn solve(span: f64, rise: f64, l0: f64, w: f64, ea: f64) -> Self {
        let mut c = Catenary {
            h: 1.0,
            v0: 0.0,
            w,
            ea,
        };
        for _ in 0..100 {
            let (x, y) = c.at(l0);
            let (fx, fy) = (x - span, y - rise);
            if fx.abs() + fy.abs() < 1e-13 {
                break;
            }
            let d = 1e-7;
            let mut ch = Catenary { h: c.h + d, ..c };
            let (xh, yh) = ch.at(l0);
            ch = Catenary { v0: c.v0 + d, ..c };
            let (xv, yv) = ch.at(l0);
            let (a, b, cc, dd) = ((xh - x) / d, (xv - x) / d, (yh - y) / d, (yv - y) / d);
            let det = a * dd - b * cc;
            c.h -= (dd * fx - b * fy) / det;
            c.v0 -= (-cc * fx + a * fy) / det;
            c.h = c.h.max(1e-6);
        }
        c
    }
}

#[test]
fn a_held_elastic_tether_relaxes_to_the_elastic_catenary() {
    // A soft line (EA = 60 N: about 5 % stretch) so that the elastic and
    // the inextensible catenaries differ by several cm; tether drag damps
    // the swinging.
    let (n, span, rise) = (50, 3.0, 2.0);
    let text = elastic(
        n,
        "axial_stiffness = 60.0\naxial_damping = 0.5\ndiameter = 0.05\ndrag_coefficient = 1.2",
        "[initial]\nhanging = [3.0, 0.0, -2.0]\n\n[controller]\nmode = \"none\"",
        "dt = 5e-4\nduration = 40.0",
        "[environment]\nair_density = 1.225",
    );
    let s = Scenario::from_toml(&text).unwrap();
    let mut sim = Simulation::from_scenario(&s).unwrap();
    let target = V3::new(span, 0.0, -rise);
    sim.set_pull(Some(Pull {
        link: n,
        arm: 1.0,
        target,
        stiffness: 1e6,
        damping: 1e3,
    }));
    let steps = (s.duration / s.dt) as usize;
    let mut mean = vec![V3::zeros(); n];
    let window = 20_000; // the last 10 s, averaged
    for k in 0..steps {
        sim.step().unwrap();
        if k >= steps - window {
            for (m, x) in mean.iter_mut().zip(&sim.cable().unwrap().nodes.x) {
                *m += x / window as f64;
            }
        }
    }
    let cat = Catenary::solve(span, rise, 5.0, 0.06 * 9.81, 60.0);
    let rigid = Catenary::solve(span, rise, 5.0, 0.06 * 9.81, 1e12);
    // The sag: the largest distance of the curve below the chord.
    let chord = V3::new(span, 0.0, -rise).normalize();
    let below = |x: f64, y: f64| {
        let p = V3::new(x, 0.0, -y);
        (p - chord * p.dot(&chord)).norm()
    };
    let sag = (1..n)
        .map(|i| {
            let (x, y) = cat.at(i as f64 * 0.1);
            below(x, y)
        })
        .fold(0.0, f64::max);
    let (mut worst, mut rigid_gap) = (0.0f64, 0.0f64);
    for i in 1..n {
        let (x, y) = cat.at(i as f64 * 0.1);
        let (xr, yr) = rigid.at(i as f64 * 0.1);
        let got = mean[i - 1];
        worst = worst.max((got - V3::new(x, 0.0, -y)).norm());
        rigid_gap = rigid_gap.max((V3::new(xr, 0.0, -yr) - V3::new(x, 0.0, -y)).norm());
    }
    assert!(sag > 0.5, "a deep catenary: sag {sag}");
    assert!(
        rigid_gap > 0.03 * sag,
        "the stretch matters: {rigid_gap} of {sag}"
    );
    assert!(
        worst < 0.01 * sag,
        "nodes off the elastic catenary by {worst} m (sag {sag} m)"
    );
    // Segment 1 carries the catenary's tension at its middle, s = l0/2
    // (the anchor's half segment rests on the station).
    let sample = sim.sample();
    let v = cat.v0 + cat.w * 0.05;
    let t0 = (cat.h * cat.h + v * v).sqrt();
    assert!(
        (sample.anchor_tension - t0).abs() < 0.01 * t0,
        "{} vs {t0}",
        sample.anchor_tension
    );
}

/// The taut law of Fig. 3 (T_d = 10 N) towards a fixed direction.
const TAUT: &str = r#"[initial]
directions = [[0.6, 0.0, -0.8]]

[controller]
mode = "taut"
model = "full"

[controller.taut]
kq = 4.0
kw = 4.0
tension = 10.0
direction = [0.6, 0.0, -0.8]

[controller.attitude]
kR = 0.5
kOmega = 0.12
eps = 0.2
b1d = [0.0, 1.0, 0.0]"#;

/// `TAUT` with its initial direction repeated for n links.
fn taut(n: usize) -> String {
    let dirs = vec!["[0.6, 0.0, -0.8]"; n].join(", ");
    TAUT.replace(
        "directions = [[0.6, 0.0, -0.8]]",
        &format!("directions = [{dirs}]"),
    )
}

#[test]
fn the_energy_balance_closes_from_the_csv_with_a_winch_the_ground_wind_and_a_heaving_anchor() {
    energy_balance_closes("lumped", 2e-5);
}

/// Uniform segments: a tridiagonal mass matrix, the anchor's end of
/// segment 1 moving with the heaving deck and in the energy, its inertia in
/// the station's force and power.
#[test]
fn with_uniform_segments_the_energy_balance_closes_from_the_csv_too() {
    // Measured 1.6e-5 (lumped 6.0e-6). Both gaps shrink as O(h) with the
    // step (1.0e-5 and 4.7e-6 at h/2 and h/4): the dampers' force jumps
    // when a slack segment comes taut, and RK4 meets each jump within a step.
    energy_balance_closes("uniform", 1.6e-4);
}

/// Every power of SPEC §8 at work: the drum pays out and reels in under
/// tension, the tether starts on the ground and lifts off, wind drags on
/// it and on the vehicle, the deck heaves.
fn energy_balance_closes(mass: &str, bound: f64) {
    let text = elastic(
        10,
        &format!(
            "axial_stiffness = 6.0e4\naxial_damping = 4.0\ndiameter = 0.004\nmass_distribution = \"{mass}\""
        ),
        &taut(10).replace(
            &format!("[{}]", ["[0.6, 0.0, -0.8]"; 10].join(", ")),
            &format!(
                "[{}, {}]",
                ["[1.0, 0.0, 0.0]"; 5].join(", "),
                ["[0.6, 0.0, -0.8]"; 5].join(", ")
            ),
        ),
        "dt = 2e-4\nduration = 4.0",
        "",
    ) + r#"
[environment]
air_density = 1.225

[environment.wind]
mean = [0.0, 4.0, 0.0]

[anchor]
velocity = [0.0, 0.0, 0.0]

[[anchor.harmonic]]
amplitude = [0.0, 0.0, 0.2]
period = 3.0
phase = 0.0

[ground]
height = 0.0

[winch]
mode = "speed"
speed = [[0.0, 0.0], [0.5, 1.0], [1.5, 1.0], [2.5, -1.0], [3.5, -1.0], [4.0, 0.0]]
"#;
    let s = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let table = table_of(&s);
    let col = |c: &str| table.column(c).unwrap();
    let (t, e) = (col("t"), col("energy"));
    let names = [
        "thrust_power",
        "drag_power",
        "anchor_power",
        "winch_power",
        "ground_power",
        "damping_power",
    ];
    let powers: Vec<usize> = names.iter().map(|c| col(c)).collect();
    let p = |r: &Vec<f64>| powers.iter().map(|&k| r[k]).sum::<f64>();
    let (mut work, mut moved, mut worst) = (0.0, 0.0f64, 0.0f64);
    let mut each = [0.0f64; 6];
    for w in table.rows.windows(2) {
        let h = w[1][t] - w[0][t];
        work += 0.5 * (p(&w[0]) + p(&w[1])) * h;
        for (k, &c) in powers.iter().enumerate() {
            each[k] += 0.5 * (w[0][c].abs() + w[1][c].abs()) * h;
        }
        moved = moved.max(each.iter().sum());
        worst = worst.max((w[1][e] - table.rows[0][e] - work).abs());
    }
    for (name, w) in names.iter().zip(each) {
        assert!(
            w > 1e-3,
            "{name} does no work here ({w} J): the test would not see it"
        );
    }
    let rel = worst / moved;
    eprintln!("{mass}: energy gap {worst:.3e} J of {moved:.3} J moved ({rel:.2e})");
    assert!(
        rel < bound,
        "E(t) − E(0) − ∫ P dt reaches {worst} J of {moved} J"
    );
    // The ground station holds segment 1's pull, along it: |G_0| is the
    // tension at the drum. On the heaving deck x_d is inertial: the anchor
    // plus L q_d for the current, stretched L = Σ (l0 + stretch_i).
    let (fx, fy, fz, tw) = (
        col("anchor_force_x"),
        col("anchor_force_y"),
        col("anchor_force_z"),
        col("winch_tension"),
    );
    let (ax, az, xdx, xdz) = (col("anchor_x"), col("anchor_z"), col("xd_x"), col("xd_z"));
    let stretches: Vec<usize> = (1..=10).map(|i| col(&format!("stretch{i}"))).collect();
    let mut pulled = 0;
    for r in &table.rows {
        let f = (r[fx] * r[fx] + r[fy] * r[fy] + r[fz] * r[fz]).sqrt();
        // (A uniform segment's end also carries its inertia and weight.)
        assert!(
            mass == "uniform" || (f - r[tw]).abs() <= 1e-12 * (1.0 + f),
            "|G_0| {f} vs {}",
            r[tw]
        );
        pulled += usize::from(r[tw] > 0.1);
        let l0 = r[col("length")] / 10.0;
        if stretches.iter().all(|&k| r[k] > -0.9 * l0) {
            let l: f64 = stretches.iter().map(|&k| l0 + r[k]).sum();
            assert!(
                (r[xdx] - r[ax] - 0.6 * l).abs() < 1e-9,
                "x_d x at t = {}",
                r[t]
            );
            assert!(
                (r[xdz] - r[az] + 0.8 * l).abs() < 1e-9,
                "x_d z at t = {}",
                r[t]
            );
        }
    }
    assert!(
        pulled > table.rows.len() / 2,
        "the drum pulls in {pulled} rows"
    );
    // The length is the schedule's integral: +0.25 + 1 + 0 − 1 − 0.25 = 0.
    let (l, v) = (col("length"), col("reel_speed"));
    let mut integral = 5.0;
    for w in table.rows.windows(2) {
        let h = w[1][t] - w[0][t];
        integral += 0.5 * (w[0][v] + w[1][v]) * h;
        assert!(
            (w[1][l] - integral).abs() < 1e-7,
            "length {} vs ∫ speed {integral}",
            w[1][l]
        );
    }
    let at = |time: f64| {
        let r = table.rows.iter().find(|r| r[t] >= time - 1e-9).unwrap();
        (r[l], r[v])
    };
    // Hand-integrated schedule: 5 + 0.25 (ramp) + 1 (cruise) at 1.5 s;
    // back to 5 at the end; the speed as scheduled.
    // (RK4 meets each kink within a step: 3e-6 m, 7e-5 m/s measured.)
    assert!((at(1.5).0 - 6.25).abs() < 1e-5, "{:?}", at(1.5));
    assert!((at(2.0).1 - 0.0).abs() < 2e-4, "{:?}", at(2.0));
    assert!((at(3.0).1 + 1.0).abs() < 2e-4, "{:?}", at(3.0));
    assert!((at(4.0).0 - 5.0).abs() < 1e-5, "{:?}", at(4.0));
}

#[test]
fn the_winch_holds_its_tension_where_the_tether_weighs_it_down_to_the_set_point() {
    // T_d = 10 N at the vehicle, 8 N at the drum: the winch reels in until
    // the tether's weight between them is 2 N, L ≈ 2/(μ g sin 53°) = 4.2 m
    // (the catenary's sag makes it a little longer).
    let text = elastic(
        10,
        "axial_stiffness = 6.0e4\naxial_damping = 4.0",
        &taut(10),
        "dt = 2e-4\nduration = 30.0",
        "[winch]\nmode = \"tension\"\ntension = 8.0\ngains = [0.5, 0.5]\nmax_speed = 1.0\nmax_acceleration = 2.0\nmin_length = 3.0",
    );
    let s = Scenario::from_toml(&text).unwrap();
    let table = table_of(&s);
    let col = |c: &str| table.column(c).unwrap();
    let (tw, v, l, t) = (
        col("winch_tension"),
        col("reel_speed"),
        col("length"),
        col("t"),
    );
    let last = table.rows.last().unwrap();
    assert!(
        (last[tw] - 8.0).abs() < 0.02 * 8.0,
        "winch tension {} after 30 s",
        last[tw]
    );
    assert!(last[l] < 4.8 && last[l] > 3.5, "length {}", last[l]);
    // Within its limits all along: speed ≤ 1 m/s, |L̈| ≤ 2 m/s².
    let mut reeled_in = false;
    for w in table.rows.windows(2) {
        assert!(w[1][v].abs() <= 1.0 + 1e-9, "speed {}", w[1][v]);
        let acc = (w[1][v] - w[0][v]) / (w[1][t] - w[0][t]);
        assert!(acc.abs() <= 2.0 + 1e-6, "acceleration {acc}");
        reeled_in |= w[1][v] < -0.1;
    }
    eprintln!("final: T_w {} N, L {} m", last[tw], last[l]);
    assert!(reeled_in, "the winch did reel in");
}

#[test]
fn a_slack_segment_carries_exactly_zero_and_a_tether_on_the_ground_rests_at_its_static_depth() {
    // The vehicle held 1 m up, 3 m out on a 5 m tether: most of it lies on
    // the ground, slack, without friction to keep it from relaxing.
    let n = 20;
    let text = elastic(
        n,
        "axial_stiffness = 6.0e4\naxial_damping = 4.0",
        "[initial]\nhanging = [3.0, 0.0, -1.0]\n\n[controller]\nmode = \"none\"",
        "dt = 2e-4\nduration = 8.0",
        "[ground]\nheight = 0.0\nstiffness = 2.0e3\ndamping = 20.0\nfriction = 0.5",
    );
    let s = Scenario::from_toml(&text).unwrap();
    let mut sim = Simulation::from_scenario(&s).unwrap();
    sim.set_pull(Some(Pull {
        link: n,
        arm: 1.0,
        target: V3::new(3.0, 0.0, -1.0),
        stiffness: 1e5,
        damping: 500.0,
    }));
    for _ in 0..40_000 {
        sim.step().unwrap();
    }
    let sample = sim.sample();
    let (mut slack, mut lying) = (0, 0);
    for (i, (stretch, tension)) in sample.stretch.iter().zip(&sample.link_tension).enumerate() {
        if *stretch <= 0.0 {
            slack += 1;
            assert_eq!(*tension, 0.0, "slack segment {} carries {tension} N", i + 1);
        }
    }
    assert!(slack >= 3, "{slack} slack segments: {:?}", sample.stretch);
    // A node lying on the ground between two slack segments carries its
    // own weight μ l0 g on the contact's stiffness k l0: N/(k l0) = μ g/k.
    let depth = 0.06 * 9.81 / 2.0e3;
    for i in 1..n - 1 {
        let z = sample.link_ends[i - 1].z;
        if sample.stretch[i - 1] <= 0.0 && sample.stretch[i] <= 0.0 && z > 0.0 {
            lying += 1;
            assert!(
                (z - depth).abs() < 0.02 * depth,
                "node {i} rests {z} m deep, the static balance says {depth}"
            );
        }
    }
    assert!(
        lying >= 2,
        "{lying} nodes lie on the ground between slack segments"
    );
}

/// The largest stable step a `dt` error ends with (`…: 3.18e-4 s`).
fn printed_step(e: &str) -> f64 {
    e.rsplit(": ")
        .next()
        .unwrap()
        .trim_end_matches(" s")
        .parse()
        .unwrap_or_else(|_| panic!("{e}"))
}

#[test]
fn a_step_above_the_elastic_tethers_stable_step_is_refused_with_the_largest_stable_one() {
    let text = elastic(10, "", &taut(10), "dt = 1e-3\nduration = 1.0", "");
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    // 0.5 m segments of 0.03 kg at EA = 6e5 N, c_A = 40 N s: k = 1.2e6 N/m,
    // c = 80 N s/m; the zig-zag's λ² + (4c/m) λ + 4k/m = 0 by hand.
    let (k, c, m) = (1.2e6f64, 80.0f64, 0.03f64);
    let (b, k4) = (4.0 * c / m, 4.0 * k / m);
    let (re, im) = (-b / 2.0, (k4 - b * b / 4.0).sqrt());
    let modulus = (re * re + im * im).sqrt();
    assert!(e.contains("[simulation] dt"), "{e}");
    assert!(e.contains("1e-3") || e.contains("0.001"), "{e}");
    // The step printed is inside RK4's region for that λ: below 2√2/|λ|
    // and above the real axis' 2.785/|λ| less a margin.
    let stable = printed_step(&e);
    assert!(
        stable < 8f64.sqrt() / modulus && stable > 2.5 / modulus,
        "{stable} for |λ| = {modulus}: {e}"
    );
    let ok = text.replace("dt = 1e-3", &format!("dt = {:e}", stable * 0.99));
    assert!(Scenario::from_toml(&ok).is_ok());
    // Uniform segments at that step: refused, the message says why (their
    // zig-zag: λ² + (12c/m) λ + 12k/m = 0, every term 3× the lumped one's).
    let uniform = ok.replacen(
        "model = \"elastic\"\n",
        "model = \"elastic\"\nmass_distribution = \"uniform\"\n",
        1,
    );
    let e = Scenario::from_toml(&uniform).unwrap_err().to_string();
    assert!(e.contains("uniform segments"), "{e}");
    let shorter = printed_step(&e);
    let (b, k12) = (12.0 * c / m, 12.0 * k / m);
    let modulus = (b * b / 4.0 + (k12 - b * b / 4.0).max(0.0)).sqrt();
    assert!(
        shorter < 8f64.sqrt() / modulus && shorter > 2.5 / modulus && shorter < stable,
        "{shorter} for |λ| = {modulus}: {e}"
    );
}

#[test]
fn a_vertical_elastic_tether_under_constant_thrust_settles_to_its_static_stretch() {
    // 10 segments of 0.5 m (node mass μ l0 = 0.03 kg, EA = 200 N) under the
    // vehicle, whose node carries half a segment more, pulled up by a
    // constant 14 N (open loop, simplified model). At rest, by hand: the top
    // segment holds f − (m + μ l0/2) g, each one below the weight of one
    // node less, and stretches by T_i l0 / EA; the nodes' heights are the
    // running sums.
    let text = elastic(
        10,
        "axial_stiffness = 200.0\naxial_damping = 30.0",
        "[controller]\nmode = \"open-loop\"\nmodel = \"simplified\"\n\n[controller.open_loop]\nthrust = [0.0, 0.0, -14.0]",
        "dt = 2.5e-4\nduration = 8.0",
        "",
    );
    let s = Scenario::from_toml(&text).unwrap();
    let t = table_of(&s);
    let last = t.rows.last().unwrap();
    let (g, node, l0, ea, f) = (9.81, 0.3 / 5.0 * 0.5, 0.5, 200.0, 14.0);
    let mut tension = [0.0; 11];
    tension[10] = f - (0.755 + 0.5 * node) * g;
    for i in (1..10).rev() {
        tension[i] = tension[i + 1] - node * g;
    }
    let mut height = 0.0;
    let mut worst = 0.0f64;
    for i in 1..=10 {
        height += l0 + tension[i] * l0 / ea;
        let got = -last[t.column(&format!("link{i}_z")).unwrap()];
        worst = worst.max((got - height).abs());
        let stretch = last[t.column(&format!("stretch{i}")).unwrap()];
        assert!(
            (stretch - tension[i] * l0 / ea).abs() < 1e-9,
            "segment {i}: {stretch}"
        );
    }
    eprintln!("static stretch: nodes within {worst:.1e} m of the hand balance");
    assert!(worst < 1e-9, "{worst:e}");
    // Least at the ground, most under the vehicle.
    assert!(
        tension[1] < tension[10] && (last[t.column("tension").unwrap()] - tension[10]).abs() < 1e-9
    );
}

#[test]
fn an_elastic_run_whose_body_rate_runs_away_is_stopped_and_says_so() {
    // The segments' rates are not a measure of divergence on an elastic
    // tether (a slack one folds up), but the vehicle's body rate is.
    let text = elastic(
        5,
        "",
        "[initial]\nhanging = [2.46, 0.0, -0.43]\nbody_rate = [2.0e4, 0.0, 0.0]\n\n[controller]\nmode = \"none\"",
        "dt = 2e-4\nduration = 0.01",
        "",
    );
    let s = Scenario::from_toml(&text).unwrap();
    let mut sim = Simulation::from_scenario(&s).unwrap();
    let e = sim.step().unwrap_err().to_string();
    assert!(e.contains("body rate") && e.contains("2.000e4"), "{e}");
}

/// The stiff limit: at EA = 1e9 N, uniform segments are the paper's rigid
/// links (same kinetic energy, eqn (T_i), same weight), so Fig. 3's run on
/// them follows the rigid chain's; lumped half-masses are a chain of point
/// masses instead and miss by centimetres.
/// 10× the 3.7e-3 N measured. The station's load of lumped segments
/// (their pull alone) would miss the rod's end by half a segment's weight,
/// about 0.3 N.
const STATION_BOUND: f64 = 4e-2;

#[test]
fn at_a_stiffness_of_1e9_uniform_segments_fly_figure_3_as_the_rigid_chain() {
    let fig3 = std::fs::read_to_string("assets/scenarios/fig3-taut-n5-T10.toml").unwrap();
    let fig3 = fig3.replace("duration = 10.0", "duration = 5.0");
    let stiff = |mass: &str, duration: &str| {
        let text = fig3
            .replacen(
                "length = 5.0\n",
                &format!(
                    "length = 5.0\nmodel = \"elastic\"\naxial_stiffness = 1.0e9\nmass_distribution = \"{mass}\"\n"
                ),
                1,
            )
            .replace("duration = 5.0", duration)
            // 0.8 of the stable step (6.3e-6 s for 1 m uniform segments).
            .replace("dt = 0.001", "dt = 5e-6");
        Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e}"))
    };
    let rigid = common::csv_of(&Scenario::from_toml(&fig3).unwrap(), 10);
    let uniform = common::csv_of(&stiff("uniform", "duration = 5.0"), 2000);
    let col = |t: &csv::Table, c: &str| t.column(c).unwrap();
    let at = |t: &csv::Table, time: f64| {
        t.rows
            .iter()
            .find(|r| (r[0] - time).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no row at {time}"))
            .clone()
    };
    let gap = |other: &csv::Table, until: f64| {
        let (mut pos, mut tension, mut station) = (0.0f64, 0.0f64, 0.0f64);
        let d = |a: &Vec<f64>, b: &Vec<f64>, c: &str| (a[col(&rigid, c)] - b[col(other, c)]).abs();
        for k in 1..=(until * 100.0).round() as usize {
            let time = k as f64 / 100.0;
            let (a, b) = (at(&rigid, time), at(other, time));
            for c in ["x", "y", "z"] {
                pos = pos.max(d(&a, &b, c));
            }
            tension = tension.max(d(&a, &b, "tension"));
            // The station's load: the rigid chain's G_0, and its part along
            // link 1 (what a drum would feel).
            for c in [
                "anchor_force_x",
                "anchor_force_y",
                "anchor_force_z",
                "winch_tension",
            ] {
                station = station.max(d(&a, &b, c));
            }
        }
        (pos, tension, station)
    };
    let (pos, tension, station) = gap(&uniform, 5.0);
    eprintln!(
        "uniform: position within {pos:.2e} m, tension at the vehicle within {tension:.2e} N, \
         the station's load within {station:.2e} N"
    );
    // Measured 1.6e-7 m and 1.8e-3 N; the issue asks 1e-4 m. The tension at
    // the vehicle is the segment's end force (its mean, the spring, is
    // 0.3 N lower: half the segment's weight).
    assert!(
        pos < 1e-6,
        "uniform segments leave the rigid chain by {pos} m"
    );
    assert!(tension < 2e-2, "tension at the vehicle off by {tension} N");
    assert!(
        station < STATION_BOUND,
        "the station's load off by {station} N"
    );
    let lumped = common::csv_of(&stiff("lumped", "duration = 1.0"), 2000);
    let (pos, _, _) = gap(&lumped, 1.0);
    eprintln!("lumped: {pos:.2e} m after 1 s");
    assert!(pos > 1e-3, "lumped masses follow the rods within {pos} m");
}
