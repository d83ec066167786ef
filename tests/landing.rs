//! Take-off and landing (SPEC §8): the shipped take-off climbs up the line
//! and lands at the station, the landing rule stops the rotors on the
//! ground, and the ground's friction moment stops a vehicle turning, each
//! against a balance or an estimate done by hand.

mod common;

use tetherquad::physics::scenario::Scenario;

#[test]
fn the_take_off_climbs_up_the_line_as_the_winch_pays_out_and_comes_back_down() {
    // takeoff-winch-n10 (shipped): landed 2 m out, then the taut law along
    // q_d at 60° with x_d = L q_d for the current L, the winch paying out;
    // from 18 s its [reference] lowers T_d below the winch's set point and
    // q_d to the ground, and the winch reels the vehicle back in to the
    // station; from 40 s [controller.landing] stops the rotors of the
    // vehicle on the ground.
    let path = format!(
        "{}/assets/scenarios/takeoff-winch-n10.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let s = Scenario::load(std::path::Path::new(&path)).unwrap();
    let t = common::csv_of(&s, 100);
    let col = |c: &str| t.column(c).unwrap();
    let (time, x, z, l, v, tw, tension) = (
        col("t"),
        col("x"),
        col("z"),
        col("length"),
        col("reel_speed"),
        col("winch_tension"),
        col("tension"),
    );
    let first = &t.rows[0];
    let at = |s: f64| t.rows.iter().find(|r| r[time] >= s - 1e-9).unwrap();
    // Landed: on the ground plane (z = 0, e3 down), 2 m of tether out.
    assert!(first[z].abs() < 1e-9 && (first[l] - 2.0).abs() < 1e-12);
    // Up the line: 20 m paid out at 18 s, the vehicle on q_d at the
    // stretched length, 20 (1 + ε) sin 60°, ε ≈ T/EA · n-fold of a
    // segment's 1e-4.
    let top = at(18.0);
    assert!((top[l] - 20.0).abs() < 1e-6, "length {}", top[l]);
    let height = -top[z];
    let expected = 20.0 * 60f64.to_radians().sin();
    assert!(
        (height - expected).abs() < 0.02 * expected,
        "{height} m up, q_d at 20 m says {expected}"
    );
    // Back on the ground within 0.2 m of the station (the issue's ask),
    // the tether in to min_length = 0.2 m, the rotors off: the vehicle's
    // node (0.755 kg and half a 2 cm segment of 20 g/m) rests on the
    // ground's 2e3 N/m at its static depth m g / k, the tether slack.
    let last = t.rows.last().unwrap();
    assert!((last[l] - 0.2).abs() < 1e-6, "length {}", last[l]);
    let depth = (0.755 + 0.5 * 0.02 * 0.02) * 9.81 / 2.0e3;
    let out = (last[x] * last[x] + last[col("y")] * last[col("y")]).sqrt();
    assert!(
        (last[z] - depth).abs() < 1e-9 && out <= 0.2,
        "{out} m from the station, z = {} (static depth {depth})",
        last[z]
    );
    // Nothing left pulling: the vehicle slid in past the drum's 0.2 m.
    assert!(
        last[col("tension")].abs() < 1e-8,
        "{} N with the rotors off",
        last[col("tension")]
    );
    // Disarmed exactly where the rule says, by the test's own reading of
    // the rows (t ≥ 40 s and the vehicle within 2 cm of the ground, h = −z),
    // and then no thrust and no moment at all.
    let (disarmed, f) = (col("disarmed"), col("f"));
    let mut down = 0;
    for r in &t.rows {
        let rule = r[time] >= 40.0 - 1e-9 && -r[z] <= 0.02;
        assert_eq!(
            r[disarmed] == 1.0,
            rule,
            "disarmed {} at {}",
            r[disarmed],
            r[time]
        );
        if rule {
            down += 1;
            for c in [f, col("m1"), col("m2"), col("m3"), col("ux"), col("uz")] {
                assert_eq!(r[c], 0.0, "{} at {}", t.columns[c], r[time]);
            }
        }
    }
    assert!(down > 50, "{down} rows down");
    // The ground's friction stops the vehicle turning (its contact is at
    // the centre: without the friction moment the rotors' last Ω would
    // spin it on forever): the attitude at 43 s is the attitude at 48 s.
    let attitude = |r: &Vec<f64>| -> Vec<f64> {
        (1..=3)
            .flat_map(|i| (1..=3).map(move |j| format!("r{i}{j}")))
            .map(|c| r[t.column(&c).unwrap()])
            .collect()
    };
    let (a, b) = (attitude(at(43.0)), attitude(last));
    assert!(
        a.iter().zip(&b).all(|(p, q)| (p - q).abs() < 1e-9),
        "{a:?} → {b:?}"
    );
    // Within the winch's limits throughout. The tether's pull: bounded by
    // T_d = 8 N and its swings on the way up; on the way down the tether
    // slackens when the vehicle lags the drum and snatches taut again
    // (measured: 20.6 N at the vehicle, 20.8 N at the drum).
    for r in &t.rows {
        assert!(r[v].abs() <= 1.5 + 1e-9, "reel speed {}", r[v]);
        let climbing = r[time] <= 18.0;
        let bound = if climbing { 2.0 * 8.0 } else { 25.0 };
        assert!(
            r[tw] >= 0.0 && r[tw] < bound,
            "winch tension {} at {}",
            r[tw],
            r[time]
        );
        assert!(
            r[tension] < bound,
            "tension at the vehicle {} at {}",
            r[tension],
            r[time]
        );
    }
}

/// A vehicle with its rotors off, spinning at 4 rad/s about its axis on
/// the ground at the end of a tether lying there (rigid links or elastic
/// segments): the ground's friction moment `μ N r` (r = 0.15 m) stops it,
/// about `J Ω / (μ m g r)` = 0.0103 · 4 / (0.5 · 0.755 · 9.81 · 0.15) =
/// 0.074 s, and the energy balance closes with that moment's work in
/// `ground_power` (the spin's ½ J Ω² = 0.082 J is most of what goes).
#[test]
fn a_vehicle_spinning_on_the_ground_stops_and_its_energy_goes_to_the_ground() {
    for model in ["rigid", "elastic"] {
        let tether = if model == "rigid" {
            ""
        } else {
            "model = \"elastic\"\naxial_stiffness = 2.0e3\naxial_damping = 5.0"
        };
        let text = format!(
            r#"
[quadrotor]
mass = 0.755
inertia = [0.0043, 0.0043, 0.0103]

[tether]
links = 2
mass = 0.1
length = 2.0
{tether}

[initial]
directions = [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
body_rate = [0.0, 0.0, 4.0]

[controller]
mode = "open-loop"

[controller.open_loop]
f = 0.0
moment = [0.0, 0.0, 0.0]

[simulation]
dt = 1.0e-4
duration = 0.5

[ground]
height = 0.0
"#
        );
        let s = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{model}: {e}"));
        let t = common::csv_of(&s, 1);
        let col = |c: &str| t.column(c).unwrap();
        let (time, e, gp) = (col("t"), col("energy"), col("ground_power"));
        let names = [
            "thrust_power",
            "drag_power",
            "anchor_power",
            "winch_power",
            "damping_power",
        ];
        let others: Vec<usize> = names.iter().map(|c| col(c)).collect();
        let p = |r: &Vec<f64>| r[gp] + others.iter().map(|&k| r[k]).sum::<f64>();
        let (mut work, mut worst) = (0.0, 0.0f64);
        for w in t.rows.windows(2) {
            work += 0.5 * (p(&w[0]) + p(&w[1])) * (w[1][time] - w[0][time]);
            worst = worst.max((w[1][e] - t.rows[0][e] - work).abs());
        }
        let spin = 0.5 * 0.0103 * 16.0;
        let lost = t.rows[0][e] - t.rows.last().unwrap()[e];
        eprintln!("{model}: lost {lost:.4} J (spin {spin:.4} J), gap {worst:.2e} J");
        assert!(
            lost > spin,
            "{model}: lost {lost} J, the spin alone is {spin} J"
        );
        assert!(worst < 1e-5 * spin, "{model}: gap {worst} J");
        // Stopped: the heading (r11, r21) no longer turns over the last 0.2 s.
        let heading = |r: &Vec<f64>| (r[col("r11")], r[col("r21")]);
        let stop = t.rows.iter().find(|r| r[time] >= 0.3 - 1e-9).unwrap();
        let (a, b) = (heading(stop), heading(t.rows.last().unwrap()));
        assert!(
            (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9,
            "{model}: still turning, {a:?} → {b:?}"
        );
        // …and it turned about as far as the hand estimate says: 4 rad/s
        // braked at μ m g r / J = 54 rad/s² turns Ω²/2a = 0.148 rad (the
        // normal force settles on the way, so within 25 %).
        let turned = b.1.atan2(b.0);
        let hand = 16.0 / (2.0 * 0.5 * 0.755 * 9.81 * 0.15 / 0.0103);
        assert!(
            (turned - hand).abs() < 0.25 * hand,
            "{model}: turned {turned} rad, by hand {hand}"
        );
    }
}

/// `[controller.landing]` says what is wrong with it, in one line.
#[test]
fn a_landing_rule_without_ground_or_with_a_bad_height_is_refused() {
    let path = format!(
        "{}/assets/scenarios/takeoff-winch-n10.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    assert!(Scenario::from_toml(&text).is_ok());
    let cases = [
        (
            "[ground]\nheight = 0.0\n",
            "",
            "[controller.landing]: needs [ground]",
        ),
        (
            "after = 40.0\n",
            "after = 40.0\nheight = -0.1\n",
            "[controller.landing] height: must be a finite height ≥ 0 m, got -0.1",
        ),
        (
            "after = 40.0\n",
            "after = -1.0\n",
            "[controller.landing] after: must be a time ≥ 0 s, got -1",
        ),
    ];
    for (from, to, message) in cases {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        let e = Scenario::from_toml(&text.replace(from, to))
            .unwrap_err()
            .to_string();
        assert!(e.contains(message), "{e}");
        assert!(!e.contains('\n'), "{e}");
    }
}
