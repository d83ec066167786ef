//! SPEC §8's winch on the paper's rigid chain: links of varying length.
//! Checked against an independent ODE of the variable-length pendulum
//! (same mass-flux assumption) and the energy balance closed from the CSV.

mod common;

use tetherquad::physics::run::run;
use tetherquad::physics::scenario::Scenario;

fn pendulum(theta0: f64, speed: &str, dt: f64, duration: f64, tether_mass: f64) -> Scenario {
    let (s, c) = theta0.sin_cos();
    Scenario::from_toml(&format!(
        r#"
[quadrotor]
mass = 0.755
inertia = [0.0043, 0.0043, 0.0103]

[tether]
links = 1
mass = {tether_mass}
length = 2.0

[initial]
directions = [[{s}, 0.0, {c}]]

[controller]
mode = "none"

[simulation]
dt = {dt}
duration = {duration}

[winch]
mode = "speed"
speed = {speed}
max_speed = 3.0
max_acceleration = 5.0
min_length = 0.5
max_length = 100.0
"#
    ))
    .unwrap()
}

/// θ̈ of a rod of mass μ l(t) (each element at a fixed fraction of it, the
/// mass joining at its element's velocity) with the vehicle at its end,
/// swinging in the x–z plane under gravity (e3 down, θ from the downward
/// vertical): moments about the pivot of the elements' accelerations
/// `s (l̈ q + 2 l̇ θ̇ q⊥ + l θ̈ q⊥ − l θ̇² q)` give
/// `(m_r/3 + m) l (l θ̈ + 2 l̇ θ̇) = −g l sin θ (m_r/2 + m)`.
fn theta_ddot(theta: f64, omega: f64, l: f64, l_dot: f64, mu: f64) -> f64 {
    let (m, g) = (0.755, 9.81);
    let mr = mu * l;
    -2.0 * l_dot / l * omega - g / l * theta.sin() * (mr / 2.0 + m) / (mr / 3.0 + m)
}

/// The sim's vehicle against the ODE's `l(t) q(θ(t))`, the test's own RK4
/// at the same step; returns the largest gap, m.
fn against_the_ode(
    s: &Scenario,
    dt: f64,
    l: impl Fn(f64) -> f64,
    l_dot: impl Fn(f64) -> f64,
) -> f64 {
    let mu = 0.3 / 2.0;
    let (mut th, mut w) = (40f64.to_radians(), 0.0);
    let mut worst = 0.0f64;
    let mut k = 0u64;
    let stopped = run::<anyhow::Error>(s, 1, |smp| {
        let t = k as f64 * dt;
        let want = tetherquad::physics::so3::V3::new(th.sin(), 0.0, th.cos()) * l(t);
        worst = worst.max((smp.x - want).norm());
        assert!(
            (smp.length - l(t)).abs() < 1e-10,
            "length {} at {t}",
            smp.length
        );
        assert!(
            (smp.reel_speed - l_dot(t)).abs() < 1e-10,
            "reel speed {} at {t}",
            smp.reel_speed
        );
        let f = |t: f64, th: f64, w: f64| (w, theta_ddot(th, w, l(t), l_dot(t), mu));
        let k1 = f(t, th, w);
        let k2 = f(t + dt / 2.0, th + k1.0 * dt / 2.0, w + k1.1 * dt / 2.0);
        let k3 = f(t + dt / 2.0, th + k2.0 * dt / 2.0, w + k2.1 * dt / 2.0);
        let k4 = f(t + dt, th + k3.0 * dt, w + k3.1 * dt);
        th += (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0) * dt / 6.0;
        w += (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1) * dt / 6.0;
        k += 1;
        Ok(())
    })
    .unwrap();
    assert!(stopped.is_none(), "{stopped:?}");
    worst
}

#[test]
fn a_pendulum_on_a_winch_swings_as_its_own_ode_says() {
    // Paying out from 2 m, the rod 0.3 kg on 2 m (μ = 0.15 kg/m), released
    // 40° from hanging, for 2 s: at a constant 0.5 m/s (the 2 l̇ θ̇ term),
    // and speeding up at 0.5 m/s² (l̈ in the tension, the mass joining
    // faster).
    let dt = 1e-4;
    let s = pendulum(40f64.to_radians(), "0.5", dt, 2.0, 0.3);
    let steady = against_the_ode(&s, dt, |t| 2.0 + 0.5 * t, |_| 0.5);
    let s = pendulum(40f64.to_radians(), "[[0.0, 0.0], [4.0, 2.0]]", dt, 2.0, 0.3);
    let ramp = against_the_ode(&s, dt, |t| 2.0 + 0.25 * t * t, |t| 0.5 * t);
    eprintln!(
        "variable-length pendulum: {steady:.1e} m (steady), {ramp:.1e} m (ramp) from its ODE over 2 s"
    );
    assert!(steady < 1e-9 && ramp < 1e-9, "{steady:e} {ramp:e}");
}

#[test]
fn the_energy_balance_closes_through_the_winch() {
    // Fig. 3's vehicle, 5 rigid links, the taut law (full model), the winch
    // speeding up to 0.5 m/s, holding it, and stopping (L̈ ≠ 0 on the ramps):
    // E(t) − E(0) = ∫ (thrust_power + winch_power) dt from the CSV alone, at
    // dt = 0.25 ms.
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("duration = 10.0", "duration = 8.0")
    .replace("dt = 0.001", "dt = 0.00025")
        + "\n[winch]\nmode = \"speed\"\nspeed = [[0.0, 0.0], [2.0, 0.5], [5.0, 0.5], [7.0, 0.0]]\nmax_speed = 1.0\nmax_acceleration = 2.0\nmax_length = 20.0\n";
    let s = Scenario::from_toml(&text).unwrap();
    let t = common::csv_of(&s, 1);
    let col = |c: &str| t.column(c).unwrap();
    let (time, e, pt, pw, len) = (
        col("t"),
        col("energy"),
        col("thrust_power"),
        col("winch_power"),
        col("length"),
    );
    let (mut work, mut winch, mut scale) = (0.0, 0.0, 0.0f64);
    for r in t.rows.windows(2) {
        let h = r[1][time] - r[0][time];
        work += 0.5 * (r[0][pt] + r[1][pt] + r[0][pw] + r[1][pw]) * h;
        winch += 0.5 * (r[0][pw] + r[1][pw]) * h;
        scale = scale.max(work.abs());
    }
    let last = t.rows.last().unwrap();
    let de = last[e] - t.rows[0][e];
    eprintln!(
        "ΔE = {de:.6} J, ∫P = {work:.6} J (winch {winch:.4} J), L = {:.4} m",
        last[len]
    );
    // Paid out: ∫ speed = 0.5 (2/2 + 3 + 2/2) = 2.5 m.
    assert!((last[len] - 7.5).abs() < 1e-3, "length {}", last[len]);
    assert!(
        winch < -0.1,
        "paying out under tension takes work from the tether: {winch}"
    );
    // The gap is the trapezoid's, not the model's: 1.5e-3, 4.0e-4, 1.1e-4 J
    // at dt = 1, 0.5, 0.25 ms (O(h²); the winch power jumps where the
    // schedule's slope does, which leaves an O(h) part of 1e-5 J).
    assert!(
        (de - work).abs() < 1.5e-5 * scale,
        "{} of {scale}",
        (de - work).abs()
    );
}

#[test]
fn the_rigid_winch_refuses_unequal_links() {
    let base = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("length = 5.0", "link_lengths = [0.5, 1.0, 1.0, 1.0, 1.5]");
    let e = Scenario::from_toml(&format!("{base}\n[winch]\nmode = \"speed\"\nspeed = 0.2\n"))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("[winch]") && e.contains("equal links"), "{e}");
}

#[test]
fn the_energy_balance_closes_through_the_rigid_winch_on_a_moving_station() {
    // Fig. 3's vehicle on 5 links from a ground station that drives at
    // 1 m/s and heaves 0.2 m every 3 s (SPEC §6), the winch paying out and
    // reeling in: E (inertial) − E(0) = ∫ (thrust + anchor + winch) dt,
    // the joining mass's energy taken at its inertial velocity and height.
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("duration = 10.0", "duration = 6.0")
    .replace("dt = 0.001", "dt = 0.00025")
        + r#"
[winch]
mode = "speed"
speed = [[0.0, 0.0], [1.0, 0.5], [3.0, 0.5], [4.0, -0.3]]
max_speed = 1.0
max_acceleration = 2.0
max_length = 20.0

[anchor]
velocity = [1.0, 0.0, 0.0]

[[anchor.harmonic]]
amplitude = [0.0, 0.0, 0.2]
period = 3.0
phase = 0.0
"#;
    let s = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.reel.is_some());
    let t = common::csv_of(&s, 1);
    let col = |c: &str| t.column(c).unwrap();
    let names = ["thrust_power", "anchor_power", "winch_power"];
    let (worst, moved, each) = common::energy_gap(&t, &names);
    eprintln!(
        "rigid winch on a moving station: gap {worst:.2e} J of {moved:.2} J moved; each {each:?}"
    );
    for (name, w) in names.iter().zip(each) {
        assert!(w > 1.0, "{name} does no work here ({w} J)");
    }
    assert!(worst < 3e-6 * moved, "{worst} of {moved}");
    // The vehicle rides along: x_d is the anchor plus L q_d (inertial).
    let last = t.rows.last().unwrap();
    assert!((last[col("anchor_x")] - 6.0).abs() < 1e-9);
}

#[test]
fn the_energy_balance_closes_through_the_rigid_winch_in_wind_over_the_ground() {
    // Fig. 3 from its start (the chain lying on the ground, z = 0), the
    // winch paying out at up to 0.5 m/s in an 8 m/s gusty crosswind with
    // tether and vehicle drag: the joints' velocities carry l̇ q, which the
    // drag's and the ground's powers must see for the balance to close.
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("duration = 10.0", "duration = 6.0")
    .replace("dt = 0.001", "dt = 0.00025")
    .replace("[quadrotor]\n", "[quadrotor]\ndrag_area = 0.05\n")
    .replace(
        "[tether]\n",
        "[tether]\ndiameter = 0.004\ndrag_coefficient = 1.2\n",
    ) + r#"
[winch]
mode = "speed"
speed = [[0.0, 0.0], [1.0, 0.5], [4.0, 0.5], [5.0, -0.3]]
max_speed = 1.0
max_acceleration = 2.0
max_length = 20.0

[ground]
height = 0.0

[environment]
air_density = 1.225

[environment.wind]
speed = 8.0
direction = [0.0, 1.0, 0.0]
turbulence = "dryden"
intensity = 1.0
length_scale = 20.0
seed = 3
"#;
    let s = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.reel.is_some());
    let t = common::csv_of(&s, 1);
    let names = ["thrust_power", "drag_power", "winch_power", "ground_power"];
    let (worst, moved, each) = common::energy_gap(&t, &names);
    eprintln!(
        "rigid winch in wind over the ground: gap {worst:.2e} J of {moved:.2} J moved; each {each:?}"
    );
    for (name, w) in names.iter().zip(each) {
        assert!(w > 5e-3, "{name} does no work here ({w} J)");
    }
    // Measured: 1.4e-4 J (1.0e-6 of the work moved; the same at dt = 0.5
    // and 0.125 ms to 10 %). Without the ground's contact in the winch's
    // axial work, 3.0e-3 J; without l̇ q in the joints' velocities, 2.5 J.
    assert!(worst < 3e-6 * moved, "{worst} of {moved}");
}

/// Fig. 3's vehicle (the taut law holding 10 N at the vehicle) on 5 rigid
/// links, its drum holding `set` N where the tether leaves it; with
/// `hover`, q_d fixed at 60° elevation instead of the figure-eight.
fn fig3_on_a_tension_drum(set: f64, gains: &str, duration: f64, dt: &str) -> Scenario {
    on_a_tension_drum(set, gains, duration, dt, false)
}

fn on_a_tension_drum(set: f64, gains: &str, duration: f64, dt: &str, hover: bool) -> Scenario {
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(
        "trajectory = \"figure-eight\"",
        if hover {
            "direction = [0.5, 0.0, -0.8660254037844386]"
        } else {
            "trajectory = \"figure-eight\""
        },
    )
    .replace("duration = 10.0", &format!("duration = {duration}"))
    .replace("dt = 0.001", &format!("dt = {dt}"))
        + &format!(
            "\n[winch]\nmode = \"tension\"\ntension = {set}\ngains = {gains}\nmax_speed = 1.0\nmax_acceleration = 2.0\nmin_length = 1.0\nmax_length = 20.0\n"
        );
    Scenario::from_toml(&text).unwrap()
}

#[test]
fn the_rigid_drum_in_tension_mode_settles_on_its_set_point() {
    // Hovering on q_d at 60°: the tether's weight (0.06 kg/m) makes the
    // drum's tension less than the vehicle's 10 N, by about μ g L sin 60°
    // (0.51 N/m): the drum reels in or pays out until it holds 8 N.
    let s = on_a_tension_drum(8.0, "[0.5, 0.2]", 60.0, "0.001", true);
    let t = common::csv_of(&s, 10);
    let col = |c: &str| t.column(c).unwrap();
    let (time, tw, v, l) = (
        col("t"),
        col("winch_tension"),
        col("reel_speed"),
        col("length"),
    );
    let last = t.rows.last().unwrap();
    eprintln!(
        "drum {:.4} N (set 8), reel {:.2e} m/s, L = {:.3} m",
        last[tw], last[v], last[l]
    );
    assert!((last[tw] - 8.0).abs() < 0.02 * 8.0, "{}", last[tw]);
    assert!(last[v].abs() < 1e-3, "{}", last[v]);
    assert!(
        last[l] > 1.5 && last[l] < 19.0,
        "not at a limit: {}",
        last[l]
    );
    // By hand, the straight line's balance: 10 − μ g L sin 60° = 8 at
    // L = 3.93 m (the chain sags a little off the line).
    let hand = 2.0 / (0.06 * 9.81 * 60f64.to_radians().sin());
    assert!(
        (last[l] - hand).abs() < 0.05 * hand,
        "L {} by hand {hand}",
        last[l]
    );
    for r in &t.rows {
        assert!(r[v].abs() <= 1.0 + 1e-9, "{} at {}", r[v], r[time]);
    }
}

#[test]
fn the_rigid_drums_acceleration_is_its_loop_of_the_tension_it_makes() {
    // k_i = 0: the command is k_p (T − T_set) and the drum's
    // L̈ = (command − L̇)/τ (τ = 50 ms) wherever no limit holds. The
    // reported tension comes from the same sweep as the drum's L̈, so the
    // loop closes on the rows: the central difference of reel_speed (the
    // test's own) against the law applied to winch_tension. Solving with the
    // tension at L̈ = 0 instead (no algebraic loop) misses by about
    // k_p T₁ / τ ≈ 8 of L̈.
    let (set, kp) = (9.0, 0.5);
    let s = fig3_on_a_tension_drum(set, "[0.5, 0.0]", 4.0, "0.0005");
    let t = common::csv_of(&s, 1);
    let col = |c: &str| t.column(c).unwrap();
    let (time, tw, v) = (col("t"), col("winch_tension"), col("reel_speed"));
    let tau = tetherquad::physics::winch::DRUM_TIME_CONSTANT;
    let (mut worst, mut scale, mut checked) = (0.0f64, 0.0f64, 0);
    for w in t.rows.windows(3) {
        let h = w[2][time] - w[1][time];
        let measured = (w[2][v] - w[0][v]) / (2.0 * h);
        let law = (kp * (w[1][tw] - set) - w[1][v]) / tau;
        if law.abs() < 1.9 && (kp * (w[1][tw] - set)).abs() < 0.9 {
            worst = worst.max((measured - law).abs());
            scale = scale.max(law.abs());
            checked += 1;
        }
    }
    eprintln!("L̈: the loop on the rows within {worst:.2e} m/s² of {scale:.2} ({checked} rows)");
    assert!(checked > 1000 && scale > 0.5, "{checked} {scale}");
    assert!(worst < 1e-3 * scale, "{worst} of {scale}");
}

#[test]
fn the_energy_balance_closes_through_the_rigid_drum_in_tension_mode() {
    let s = fig3_on_a_tension_drum(8.0, "[0.5, 0.2]", 8.0, "0.00025");
    let t = common::csv_of(&s, 1);
    let col = |c: &str| t.column(c).unwrap();
    let (time, e, pt, pw) = (
        col("t"),
        col("energy"),
        col("thrust_power"),
        col("winch_power"),
    );
    let (mut work, mut winch, mut worst, mut scale) = (0.0, 0.0, 0.0f64, 0.0f64);
    for r in t.rows.windows(2) {
        let h = r[1][time] - r[0][time];
        work += 0.5 * (r[0][pt] + r[1][pt] + r[0][pw] + r[1][pw]) * h;
        winch += 0.5 * (r[0][pw].abs() + r[1][pw].abs()) * h;
        scale = scale.max(work.abs());
        worst = worst.max((r[1][e] - t.rows[0][e] - work).abs());
    }
    eprintln!("tension mode: gap {worst:.2e} J, |winch work| {winch:.3} J, scale {scale:.2} J");
    assert!(winch > 0.5, "the drum works: {winch}");
    assert!(worst < 1e-5 * scale, "{worst} of {scale}");
}
