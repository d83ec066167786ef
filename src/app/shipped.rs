//! The scenario files built into the window's "load…" menu.

/// The shipped scenarios, built into the binary: the paper's four, then
/// the environment's (SPEC §6) and the elastic tether's (SPEC §8), in
/// the "load…" menu in this order.
pub const SHIPPED: [(&str, &str); 14] = [
    (
        "Fig. 2 — taut, n = 1",
        include_str!("../../assets/scenarios/fig2-taut-n1.toml"),
    ),
    (
        "Fig. 3 — taut, n = 5, T_d = 10 N",
        include_str!("../../assets/scenarios/fig3-taut-n5-T10.toml"),
    ),
    (
        "Fig. 4 — taut, n = 5, T_d = 20 N",
        include_str!("../../assets/scenarios/fig4-taut-n5-T20.toml"),
    ),
    (
        "Fig. 5 — flexible, n = 5",
        include_str!("../../assets/scenarios/fig5-flexible-n5.toml"),
    ),
    (
        "Fig. 3 in an 8 m/s crosswind with gusts",
        include_str!("../../assets/scenarios/wind-taut-n5.toml"),
    ),
    (
        "Fig. 5 in an 8 m/s crosswind with gusts",
        include_str!("../../assets/scenarios/wind-flexible-n5.toml"),
    ),
    (
        "… with integral action (beyond the paper)",
        include_str!("../../assets/scenarios/wind-integral-n5.toml"),
    ),
    (
        "Fig. 5 on measured states at 200 Hz, rotors that lag",
        include_str!("../../assets/scenarios/noisy-flexible-n5.toml"),
    ),
    (
        "waypoints: a taut survey at changing T_d, n = 5",
        include_str!("../../assets/scenarios/waypoints-taut-n5.toml"),
    ),
    (
        "truck at 8 m/s — taut, n = 10",
        include_str!("../../assets/scenarios/truck-taut-n10.toml"),
    ),
    (
        "ship heaving ±0.5 m — flexible, n = 5",
        include_str!("../../assets/scenarios/ship-flexible-n5.toml"),
    ),
    (
        "take-off from the ground, the winch pays out — elastic, n = 10",
        include_str!("../../assets/scenarios/takeoff-winch-n10.toml"),
    ),
    (
        "winch under tension in 10 m/s gusts — elastic, n = 10",
        include_str!("../../assets/scenarios/winch-wind-n10.toml"),
    ),
    (
        "elastic tether, slack on the ground, winch — n = 20",
        include_str!("../../assets/scenarios/slack-elastic-n20.toml"),
    ),
];
