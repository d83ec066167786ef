//! Property tests of the scenario parser: it never panics, whatever it is
//! fed, and a file it accepts is fully valid ("parse, don't validate").

use proptest::prelude::*;
use tetherquad::physics::controller::{Controller, Mode};
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::Simulation;

/// Every shipped scenario, so that every section's keys get mutated: the
/// environment's (`[environment]`, `[environment.wind]`, the drag keys,
/// `[anchor]`, `[[anchor.harmonic]]`) through the four after Fig. 5 and the
/// n = 100 bench, `[ground]` (SPEC §8) and `[view]` (SPEC §10) through the
/// last.
const BASES: [&str; 10] = [
    include_str!("../assets/scenarios/fig2-taut-n1.toml"),
    include_str!("../assets/scenarios/fig3-taut-n5-T10.toml"),
    include_str!("../assets/scenarios/fig4-taut-n5-T20.toml"),
    include_str!("../assets/scenarios/fig5-flexible-n5.toml"),
    include_str!("../bench/taut-n100.toml"),
    include_str!("../assets/scenarios/wind-taut-n5.toml"),
    include_str!("../assets/scenarios/wind-flexible-n5.toml"),
    include_str!("../assets/scenarios/truck-taut-n10.toml"),
    include_str!("../assets/scenarios/ship-flexible-n5.toml"),
    concat!(
        include_str!("../assets/scenarios/fig3-taut-n5-T10.toml"),
        "\n[ground]\nheight = 0.0\nstiffness = 2000.0\ndamping = 20.0\nfriction = 0.5\n",
        "\n[view]\nshadows = false\nvehicle_scale = 3.0\naxes = true\nscale_bar = false\n"
    ),
];

/// The `key = value` lines of a file (comments and section headers are not
/// mutated: they would mostly test the TOML crate).
fn value_lines(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        if !t.starts_with('#') && !t.starts_with('[') && t.contains('=') {
            out.push((start, start + line.trim_end_matches('\n').len()));
        }
        start += line.len();
    }
    out
}

fn finite_positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// What "valid" means for a scenario that exists: every number finite,
/// every physical quantity positive, the state on (S²)ⁿ × SO(3), gains
/// positive; and it builds a controller and runs without panicking (a run
/// may diverge: that is reported, not a crash).
fn assert_fully_valid(s: &Scenario) -> Result<(), TestCaseError> {
    let m = &s.model;
    prop_assert!(finite_positive(s.dt) && finite_positive(s.duration));
    prop_assert!(finite_positive(m.m) && m.n() >= 1);
    prop_assert!(
        m.link_mass
            .iter()
            .chain(&m.link_len)
            .all(|&v| finite_positive(v))
    );
    prop_assert!((0..3).all(|k| finite_positive(m.j[(k, k)])));
    prop_assert!(m.j_inv.iter().all(|v| v.is_finite()));
    prop_assert_eq!(s.initial.n(), m.n());
    prop_assert!(s.initial.is_finite());
    for (q, w) in s.initial.q.iter().zip(&s.initial.omega) {
        prop_assert!((q.norm() - 1.0).abs() < 1e-12 && w.dot(q).abs() < 1e-9 * (1.0 + w.norm()));
    }
    let r = s.initial.r;
    prop_assert!((r.transpose() * r - nalgebra::Matrix3::identity()).norm() < 1e-12);
    let a = &s.controller.attitude;
    prop_assert!(finite_positive(a.k_r) && finite_positive(a.k_omega) && finite_positive(a.eps));
    prop_assert!((a.b1d.norm() - 1.0).abs() < 1e-12);
    match s.controller.mode {
        Mode::Taut(g) => {
            prop_assert!(finite_positive(g.kq) && finite_positive(g.kw));
            prop_assert!(g.tension.is_finite());
        }
        Mode::Flexible(g) => {
            prop_assert!(finite_positive(g.kx) && finite_positive(g.kv));
            prop_assert!(finite_positive(g.lqr_q) && finite_positive(g.lqr_r));
            prop_assert!(g.delta.is_finite() && g.gamma.is_finite());
            prop_assert!(g.switch_time.is_finite() && g.switch_time >= 0.0);
        }
        Mode::OpenLoop(o) => {
            prop_assert!(
                o.thrust
                    .iter()
                    .chain(o.moment.iter())
                    .all(|v| v.is_finite())
            );
            prop_assert!(o.f.is_finite());
        }
        Mode::None => {}
    }
    let limits = &s.controller.limits;
    prop_assert!(limits.min_thrust.is_finite());
    prop_assert!(
        limits
            .max_thrust
            .is_none_or(|m| finite_positive(m) && m > limits.min_thrust)
    );
    prop_assert!(limits.max_moment.is_none_or(finite_positive));
    // The environment (SPEC §6): densities, diameters, drag areas ≥ 0 and
    // finite; the wind and the anchor finite; periods positive; gusts that
    // carry a positive, finite variance at a positive speed.
    let env = &s.environment;
    for v in [
        env.air_density,
        env.tether_diameter,
        env.tether_cd,
        env.vehicle_drag_area,
    ] {
        prop_assert!(v.is_finite() && v >= 0.0, "{}", v);
    }
    let w = &env.wind;
    prop_assert!(w.mean.iter().all(|v| v.is_finite()));
    prop_assert!(finite_positive(w.reference_height));
    prop_assert!(w.shear_exponent.is_finite() && w.shear_exponent >= 0.0);
    if let Some(g) = &w.gusts {
        prop_assert!(finite_positive(g.sigma) && finite_positive(g.length_scale));
        prop_assert!(finite_positive(g.speed));
        prop_assert!(
            g.components
                .iter()
                .flatten()
                .all(|h| h.amplitude.is_finite() && h.omega.is_finite() && h.phase.is_finite())
        );
    }
    let a = &env.anchor;
    prop_assert!(
        a.velocity
            .iter()
            .chain(a.acceleration.iter())
            .all(|v| v.is_finite())
    );
    for h in &a.harmonics {
        prop_assert!(finite_positive(h.period) && h.phase.is_finite());
        prop_assert!(h.amplitude.iter().all(|v| v.is_finite()));
    }
    // The ground (SPEC §8): a finite height, a positive stiffness, damping
    // and friction ≥ 0.
    if let Some(g) = &env.ground {
        prop_assert!(g.height.is_finite() && finite_positive(g.stiffness));
        prop_assert!(g.damping.is_finite() && g.damping >= 0.0);
        prop_assert!(g.friction.is_finite() && g.friction >= 0.0);
    }
    // The picture (SPEC §10): the vehicle's scale in [1, 50].
    prop_assert!(
        tetherquad::physics::scenario::ViewConfig::SCALE_RANGE.contains(&s.view.vehicle_scale),
        "{}",
        s.view.vehicle_scale
    );
    // A controller that cannot be built (e.g. an LQR that fails) is an
    // error the front ends report; a panic here is a bug.
    if let Ok(c) = Controller::new(s.controller, m, &s.initial) {
        let mut sim = Simulation::new(m.clone(), c, s.initial.clone(), s.dt);
        sim.set_environment(env.clone());
        for _ in 0..5 {
            if sim.step().is_err() {
                break;
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Scenario::from_toml(&text);
    }

    #[test]
    fn mutated_values_are_rejected_or_fully_valid(
        base in 0usize..BASES.len(),
        line in any::<prop::sample::Index>(),
        value in prop_oneof![
            Just("nan".to_string()), Just("-inf".to_string()), Just("0".to_string()),
            Just("-1e308".to_string()), Just("1e308".to_string()), Just("\"x\"".to_string()),
            Just("[]".to_string()), Just("[[1.0]]".to_string()), Just("[0.0, 0.0, 0.0]".to_string()),
            Just("-1".to_string()), Just("1e-300".to_string()), Just("true".to_string()),
            any::<f64>().prop_map(|v| format!("{v:?}")), any::<i64>().prop_map(|v| v.to_string()),
            (-100.0f64..100.0).prop_map(|v| format!("{v:?}")),
        ],
    ) {
        let text = BASES[base];
        let lines = value_lines(text);
        let (start, end) = lines[line.index(lines.len())];
        let key = text[start..end].split_once('=').map(|(k, _)| k).unwrap_or_default();
        let mutated = format!("{}{key}= {value}{}", &text[..start], &text[end..]);
        match Scenario::from_toml(&mutated) {
            Ok(s) => assert_fully_valid(&s)?,
            // One line that names the key (SPEC §3).
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(!msg.contains('\n'), "{}", msg);
                // It names the key, or the derived quantity that the new
                // value makes impossible (the hanging shape of a chain).
                prop_assert!(
                    msg.contains(key.trim()) || msg.starts_with("[initial] hanging"),
                    "{} does not name `{}`", msg, key.trim()
                );
            }
        }
    }

    #[test]
    fn truncated_files_never_panic(base in 0usize..BASES.len(), cut in any::<prop::sample::Index>()) {
        let text = BASES[base];
        if let Some(head) = text.get(..cut.index(text.len()))
            && let Ok(s) = Scenario::from_toml(head)
        {
            assert_fully_valid(&s)?;
        }
    }
}
