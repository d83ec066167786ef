//! SPEC §9's rotors in the loop: four rotors in the plus configuration
//! between the controller's `(f, M)` and the vehicle. Each test compares
//! against something computed apart from the code under test: the direct
//! `(f, M)` run, the first-order lag's closed form, the rotor speeds'
//! own wrench recomputed from the CSV, the energy balance. No GPU.

mod common;

use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::{Sample, Simulation};

fn shipped_text(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/assets/scenarios/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// SPEC §9's rotors, with `extra` lines, appended to a shipped scenario's
/// `[quadrotor]` table.
fn with_rotors(name: &str, extra: &str) -> String {
    shipped_text(name).replacen(
        "[tether]",
        &format!(
            "[quadrotor.rotors]\narm = 0.17\nthrust_coefficient = 1.0e-5\ntorque_coefficient = 1.6e-7\n{extra}\n\n[tether]"
        ),
        1,
    )
}

fn samples(s: &Scenario, duration: f64, prepare: impl FnOnce(&mut Simulation)) -> Vec<Sample> {
    let mut sim = Simulation::from_scenario(s).unwrap();
    prepare(&mut sim);
    let mut out = vec![sim.sample()];
    for _ in 0..(duration / s.dt).round() as u64 {
        sim.step().unwrap();
        out.push(sim.sample());
    }
    out
}

#[test]
fn instant_rotors_within_their_limits_are_the_direct_inputs() {
    // τ = 0 and no limit active: the rotors make exactly the commanded
    // (f, M), to rounding, and the run is the direct one's. Fig. 3 from
    // 3 s on (before, its attitude transient asks for moments that rotors
    // which cannot pull would clip: 1617 of the first 1669 rows).
    let direct = Scenario::from_toml(&shipped_text("fig3-taut-n5-T10.toml")).unwrap();
    let rotors =
        Scenario::from_toml(&with_rotors("fig3-taut-n5-T10.toml", "max_speed = 5000.0")).unwrap();
    let mut a = Simulation::from_scenario(&direct).unwrap();
    for _ in 0..3000 {
        a.step().unwrap();
    }
    let mut b = a.clone();
    b.set_rotors(rotors.rotors);
    // Every step's input through the rotors, from the direct run's state.
    let (mut worst_f, mut worst_m) = (0.0f64, 0.0f64);
    let mut differs = false;
    for _ in 0..1000 {
        a.step().unwrap();
        b.state.clone_from(&a.state);
        b.t = a.t;
        let (sa, sb) = (a.sample(), b.sample());
        worst_f = worst_f.max((sa.control.f - sb.control.f).abs());
        worst_m = worst_m.max((sa.control.moment - sb.control.moment).norm());
        differs |= sa.control.f != sb.control.f;
        assert!(!sb.control.saturated, "t = {}", sb.t);
        assert_eq!(sb.rotor_speed.len(), 4);
    }
    // And a stretch of run of its own: 0.1 s apart from the direct one.
    let mut b = a.clone();
    b.set_rotors(rotors.rotors);
    let mut worst_x = 0.0f64;
    for _ in 0..100 {
        a.step().unwrap();
        b.step().unwrap();
        worst_x = worst_x.max(
            (a.state.position(&a.model.link_len) - b.state.position(&b.model.link_len)).norm(),
        );
    }
    eprintln!("f {worst_f:.1e} N, M {worst_m:.1e} N m; x over 0.1 s {worst_x:.1e} m");
    assert!(
        worst_f < 1e-12 && worst_m < 1e-12 && worst_x < 1e-10,
        "{worst_f:e} {worst_m:e} {worst_x:e}"
    );
    assert!(differs, "not even rounding: were the rotors applied?");
}

#[test]
fn a_lagging_rotor_reaches_63_percent_in_one_time_constant() {
    // Open loop, f = m_T g and M = 0 held; the rotors start at rest. Each
    // speed is ω_cmd (1 − e^(−t/τ)): 63.2 % at t = τ (RK4 at dt = 1 ms on
    // τ = 30 ms: to 1e-7 of it).
    let text = with_rotors(
        "fig2-taut-n1.toml",
        "time_constant = 0.03\nmax_speed = 1200.0",
    )
    .replace("mode = \"taut\"", "mode = \"open-loop\"");
    let s = Scenario::from_toml(&text).unwrap();
    let run = samples(&s, 0.06, |sim| {
        sim.state.rotors.iter_mut().for_each(|w| *w = 0.0)
    });
    let weight: f64 = 9.81 * (0.755 + 0.3);
    let w_cmd = (weight / 4.0 / 1e-5).sqrt();
    for k in [30usize, 60] {
        let t = run[k].t;
        let want = w_cmd * (1.0 - (-t / 0.03).exp());
        for w in &run[k].rotor_speed {
            assert!((w - want).abs() < 1e-7 * w_cmd, "t = {t}: {w} vs {want}");
        }
    }
    let at_tau = run[30].rotor_speed[0] / w_cmd;
    eprintln!(
        "ω(τ)/ω_cmd = {at_tau:.6}; thrust {:.4} of f",
        run[30].control.f / weight
    );
    assert!((at_tau - 0.632_120_6).abs() < 1e-6);
    // The thrust is k_f ω²: (1 − 1/e)² of the command at τ.
    assert!((run[30].control.f / weight - at_tau * at_tau).abs() < 1e-12);
}

#[test]
fn the_csv_s_thrust_and_moment_are_the_rotor_speeds_wrench() {
    // Fig. 3 with lagging rotors limited to 800 rad/s (6.4 N each: 25.6 N
    // in all for a 10.3 N vehicle pulling a 10 N tether): the rows' f, M
    // recomputed from their own rotor{k}_speed columns by the plus
    // configuration, and the limits held.
    let text = with_rotors(
        "fig3-taut-n5-T10.toml",
        "time_constant = 0.03\nmax_speed = 800.0",
    );
    let s = Scenario::from_toml(&text).unwrap();
    let mut sim = Simulation::from_scenario(&s).unwrap();
    let mut csv = tetherquad::csv::header_with(s.model.n(), tetherquad::csv::Optional::of(&s));
    let mut sample = sim.sample();
    tetherquad::csv::row(&sample, &mut csv);
    for _ in 0..2000 {
        sim.step().unwrap();
        sim.sample_into(&mut sample);
        tetherquad::csv::row(&sample, &mut csv);
    }
    let table = tetherquad::csv::Table::parse(&csv).unwrap();
    let col = |name: &str| table.column(name).unwrap();
    let w: Vec<usize> = (1..=4).map(|k| col(&format!("rotor{k}_speed"))).collect();
    let (kf, km, d) = (1e-5, 1.6e-7, 0.17);
    let mut saturated = 0;
    for r in &table.rows {
        let t: Vec<f64> = w.iter().map(|&c| kf * r[c] * r[c]).collect();
        assert!(w.iter().all(|&c| r[c] >= 0.0 && r[c] <= 800.0 + 1e-9));
        let f = t.iter().sum::<f64>();
        let m = [
            d * (t[3] - t[1]),
            d * (t[0] - t[2]),
            km / kf * (t[0] - t[1] + t[2] - t[3]),
        ];
        assert!((r[col("f")] - f).abs() < 1e-12 * f.max(1.0));
        for (k, name) in ["m1", "m2", "m3"].iter().enumerate() {
            assert!(
                (r[col(name)] - m[k]).abs() < 1e-12,
                "{name}: {} vs {}",
                r[col(name)],
                m[k]
            );
        }
        saturated += r[col("saturated")] as usize;
    }
    eprintln!("{saturated} of {} rows saturated", table.rows.len());
    assert!(
        saturated > 0,
        "the limit never bit: the test would not see it"
    );
}

#[test]
fn the_energy_balance_closes_through_lagging_rotors() {
    // E(t) − E(0) = ∫ thrust_power dt (no wind, fixed anchor): the force and
    // moment the CSV reports are those the dynamics applied. Trapezoid over
    // every step of Fig. 3 with τ = 30 ms rotors.
    let text = with_rotors(
        "fig3-taut-n5-T10.toml",
        "time_constant = 0.03\nmax_speed = 1200.0",
    );
    let s = Scenario::from_toml(&text).unwrap();
    let run = samples(&s, 2.0, |_| ());
    let mut work = 0.0;
    let mut scale = 0.0f64;
    for p in run.windows(2) {
        work += 0.5 * (p[0].thrust_power + p[1].thrust_power) * s.dt;
        scale = scale.max(work.abs());
    }
    let de = run.last().unwrap().energy - run[0].energy;
    eprintln!("ΔE = {de:.6} J, ∫P = {work:.6} J");
    assert!(scale > 1.0, "{scale}");
    assert!(
        (de - work).abs() < 2e-5 * scale,
        "{} of {scale}",
        (de - work).abs()
    );
}

#[test]
fn bad_rotor_keys_are_named() {
    for (extra, edit, want) in [
        (
            "time_constant = 0.0004",
            None,
            "[simulation] dt: = 0.001 s is too large for rotors that lag by time_constant = 0.0004 s: RK4 needs dt ≤ 2 τ = 0.0008 s",
        ),
        (
            "time_constant = -1.0",
            None,
            "[quadrotor.rotors] time_constant: must be ≥ 0, got -1",
        ),
        ("max_speed = 0.0", None, "[quadrotor.rotors] max_speed"),
        (
            "",
            Some(("model = \"full\"", "model = \"simplified\"")),
            "model = \"full\"",
        ),
    ] {
        let mut text = with_rotors("fig3-taut-n5-T10.toml", extra);
        if let Some((a, b)) = edit {
            text = text.replacen(a, b, 1);
        }
        let e = Scenario::from_toml(&text)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains(want), "{extra} {edit:?}: {e}");
    }
    let weak = with_rotors("fig3-taut-n5-T10.toml", "max_speed = 400.0");
    let s = Scenario::from_toml(&weak).unwrap();
    assert!(
        s.warnings.iter().any(|w| w.contains("cannot hover")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn rotors_on_the_elastic_tether_are_the_direct_inputs_and_close_the_energy() {
    // winch-wind-n10 (SPEC §8): instant rotors within their limits fly
    // it as the direct (f, M) do, to rounding, over 1 s (nothing clips
    // there: checked); lagging ones (τ = 30 ms) close the energy balance
    // with all of SPEC §8's powers, from the CSV.
    let direct = Scenario::from_toml(&shipped_text("winch-wind-n10.toml")).unwrap();
    let instant =
        Scenario::from_toml(&with_rotors("winch-wind-n10.toml", "max_speed = 5000.0")).unwrap();
    assert!(instant.cable.is_some() && instant.rotors.is_some());
    // From 3 s on (its start asks for moments that rotors which cannot
    // pull would clip), the same run through the rotors for 1 s.
    let mut a = Simulation::from_scenario(&direct).unwrap();
    for _ in 0..(3.0 / direct.dt).round() as u64 {
        a.step().unwrap();
    }
    let mut b = a.clone();
    b.set_rotors(instant.rotors);
    let (mut worst, mut differs) = (0.0f64, false);
    for _ in 0..(1.0 / direct.dt).round() as u64 {
        a.step().unwrap();
        b.step().unwrap();
        let (x, y) = (a.sample(), b.sample());
        assert!(!y.control.saturated, "t = {}", y.t);
        assert_eq!(y.rotor_speed.len(), 4);
        worst = worst.max((x.x - y.x).norm());
        differs |= x.control.f != y.control.f;
    }
    eprintln!("elastic, instant rotors: {worst:.1e} m from the direct run over 1 s");
    assert!(worst < 1e-9 && differs, "{worst:e} {differs}");
    let lagging = Scenario::from_toml(&with_rotors(
        "winch-wind-n10.toml",
        "time_constant = 0.03\nmax_speed = 1200.0",
    ))
    .unwrap();
    let mut text =
        tetherquad::csv::header_with(lagging.model.n(), tetherquad::csv::Optional::of(&lagging));
    let short = Scenario::from_file({
        // At dt = 1 ms the trapezoid leaves 2.3e-3 J; 1.4e-4 at 0.5 ms and
        // 1.4e-5 J at 0.25 ms (O(h²) and better: the model closes).
        let mut f = lagging.file.clone();
        f.simulation.duration = 3.0;
        f.simulation.dt = 2.5e-4;
        f
    })
    .unwrap();
    tetherquad::physics::run::run::<anyhow::Error>(&short, 1, |x| {
        tetherquad::csv::row(x, &mut text);
        Ok(())
    })
    .unwrap();
    let t = tetherquad::csv::Table::parse(&text).unwrap();
    let col = |c: &str| t.column(c).unwrap();
    let names = [
        "thrust_power",
        "drag_power",
        "anchor_power",
        "winch_power",
        "ground_power",
        "damping_power",
    ];
    let (worst, moved, _) = common::energy_gap(&t, &names);
    let speeds = col("rotor1_speed");
    assert!(t.rows.iter().all(|r| r[speeds] > 0.0));
    eprintln!("elastic, lagging rotors: gap {worst:.2e} J of {moved:.2} J moved");
    assert!(worst < 5e-6 * moved, "{worst} of {moved}");
}
