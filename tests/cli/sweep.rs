//! `sweep`: the grid's product and order, array values, real changes of n, its
//! numbers' spelling, unknown keys, and `plot` of a sweep.

use super::*;

/// A sweep's CSV, rows as text (the status column is text).
fn swept(scenario: &Path, sets: &[&str], out: &Path) -> Vec<Vec<String>> {
    let mut c = Command::new(BIN);
    c.arg("sweep").arg(scenario);
    for s in sets {
        c.args(["--set", s]);
    }
    let o = c.arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn sweep_writes_one_row_per_grid_point_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let sc = format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let out = dir.path().join("sweep.csv");
    let o = Command::new(BIN)
        .args([
            "sweep",
            &sc,
            "--set",
            "simulation.duration=7",
            "--set",
            "controller.taut.tension=10,20",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "{text}");
    let c = rows[0].iter().position(|h| *h == "rms_lateral_x1").unwrap();
    assert_eq!(rows[1][1], "10");
    assert_eq!(rows[2][1], "20");
    let (a, b): (f64, f64) = (rows[1][c].parse().unwrap(), rows[2][c].parse().unwrap());
    assert!(b < a && b > 0.0, "more tension, less vibration: {a} vs {b}");
    // A bad value is rejected before anything runs, naming the key.
    let o = Command::new(BIN)
        .args([
            "sweep",
            &sc,
            "--set",
            "controller.taut.tension=10,-1",
            "--out",
        ])
        .arg(dir.path().join("bad.csv"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("tension"));
    assert!(!dir.path().join("bad.csv").exists());
}

#[test]
fn sweep_takes_array_values_and_plot_draws_the_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let sc = format!(
        "{}/assets/scenarios/wind-taut-n5.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let out = dir.path().join("wind.csv");
    let o = Command::new(BIN)
        .args([
            "sweep",
            &sc,
            "--set",
            "environment.wind.speed=0,12",
            "--set",
            "environment.wind.direction=[0.0, 1.0, 0.0],[1.0, 0.0, 0.0]",
            "--set",
            "simulation.duration=6",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 5, "{text}");
    assert!(
        lines[0].ends_with(",status,tension_range,max_moment"),
        "{}",
        lines[0]
    );
    // The array value is one quoted CSV field.
    assert!(
        lines[1].starts_with("0,\"[0.0, 1.0, 0.0]\",6,"),
        "{}",
        lines[1]
    );
    assert!(
        lines[4].starts_with("12,\"[1.0, 0.0, 0.0]\",6,"),
        "{}",
        lines[4]
    );
    // More wind, more deviation (12 m/s crosswind against still air).
    let lateral = |l: &str| -> f64 {
        let f: Vec<&str> = l.rsplitn(10, ',').collect();
        // …, rms_lateral_x1, rms_lateral_x3, max_lateral, final_position_error, status, tension_range
        f[4].parse().unwrap()
    };
    assert!(lateral(lines[3]) > lateral(lines[1]), "{text}");
    let fig = dir.path().join("wind.png");
    let o = Command::new(BIN)
        .args(["plot"])
        .arg(&out)
        .arg("--out")
        .arg(&fig)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&fig).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1400, 3 * 330));
    // Two curves (the two directions), drawn in the palette's first two colours.
    let has = |c: [u8; 3]| img.pixels().filter(|p| p.0 == c).count();
    assert!(has([31, 119, 180]) > 100 && has([214, 39, 40]) > 100);
    // Runs and sweeps are not mixed.
    let o = Command::new(BIN)
        .args(["plot"])
        .arg(&out)
        .arg(&sc)
        .arg("--out")
        .arg(dir.path().join("mixed.png"))
        .output()
        .unwrap();
    assert!(!o.status.success());
}

#[test]
fn sweep_spells_nan_one_way_and_small_numbers_with_an_exponent() {
    let dir = tempfile::tempdir().unwrap();
    // n = 1: no lateral columns (NaN); eps = 0.005 puts the attitude poles
    // past RK4's bound: diverges (a NaN row).
    let text = with(&base(), "simulation", "duration", Some("1.0"));
    let sc = dir.path().join("s.toml");
    std::fs::write(&sc, &text).unwrap();
    let out = dir.path().join("sweep.csv");
    let o = Command::new(BIN)
        .arg("sweep")
        .arg(&sc)
        .args(["--set", "controller.attitude.eps=0.2,0.005", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "{text}");
    let status = rows[0].iter().position(|h| *h == "status").unwrap();
    assert_eq!(rows[1][status], "ok", "{text}");
    assert_ne!(rows[2][status], "ok", "{text}");
    let numbers: Vec<&str> = rows[1..]
        .iter()
        .flat_map(|r| r[2..status].iter().copied())
        .collect();
    assert!(numbers.contains(&"NaN"), "{text}");
    for v in &numbers {
        assert!(v.parse::<f64>().is_ok(), "{v}");
        assert!(!v.eq_ignore_ascii_case("nan") || *v == "NaN", "{text}");
        // Shortest round-trip form: no long runs of zeros.
        assert!(!v.contains("0.0000"), "{v} should have an exponent");
    }
}

#[test]
fn sweep_grid_is_the_product_in_flag_order_last_axis_fastest() {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&base(), "simulation", "duration", Some("0.5"));
    let sc = dir.path().join("base.toml");
    std::fs::write(&sc, &text).unwrap();
    let kq = ["1", "2"];
    let tension = ["4", "5", "6"];
    let rows = swept(
        &sc,
        &["controller.taut.kq=1,2", "controller.taut.tension=4,5,6"],
        &dir.path().join("sweep.csv"),
    );
    assert_eq!(
        rows[0][..2],
        ["controller.taut.kq", "controller.taut.tension"]
    );
    let final_eq = rows[0].iter().position(|h| h == "final_eq").unwrap();
    let final_te = rows[0]
        .iter()
        .position(|h| h == "final_tension_error")
        .unwrap();
    assert_eq!(rows.len(), 1 + kq.len() * tension.len());
    let mut k = 1;
    for a in kq {
        for t in tension {
            let row = &rows[k];
            assert_eq!(
                (
                    row[0].parse::<f64>().unwrap(),
                    row[1].parse::<f64>().unwrap()
                ),
                (a.parse().unwrap(), t.parse().unwrap()),
                "row {k}"
            );
            // The row's results are those of a run with these values.
            let one = with(&text, "controller.taut", "kq", Some(a));
            let one = with(&one, "controller.taut", "tension", Some(t));
            let (h, r) = simulated(dir.path(), &one, "1");
            let last = r.last().unwrap();
            assert_eq!(
                row[final_eq].parse::<f64>().unwrap(),
                last[col(&h, "eq")],
                "row {k}: final_eq"
            );
            let te = (last[col(&h, "tension")] - last[col(&h, "tension_d")]).abs();
            assert_eq!(row[final_te].parse::<f64>().unwrap(), te, "row {k}");
            k += 1;
        }
    }
}

#[test]
fn sweep_over_tether_links_really_changes_n() {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&flexible(), "simulation", "duration", Some("0.3"));
    let sc = dir.path().join("base.toml");
    std::fs::write(&sc, &text).unwrap();
    let rows = swept(&sc, &["tether.links=3,4"], &dir.path().join("sweep.csv"));
    assert_eq!(rows.len(), 3);
    assert_ne!(rows[1][1..], rows[2][1..], "the rows must differ");
    let final_eq = rows[0].iter().position(|h| h == "final_eq").unwrap();
    let max_t = rows[0].iter().position(|h| h == "max_tension").unwrap();
    for (row, n) in rows[1..].iter().zip([3, 4]) {
        assert_eq!(row[0], n.to_string());
        let (h, r) = simulated(
            dir.path(),
            &with(&text, "tether", "links", Some(&n.to_string())),
            "10",
        );
        // simulate of the same n: n link columns, and the same results.
        assert!(h.contains(&format!("link{n}_x")) && !h.contains(&format!("link{}_x", n + 1)));
        let last = r.last().unwrap();
        assert_eq!(row[final_eq].parse::<f64>().unwrap(), last[col(&h, "eq")]);
        let max = r
            .iter()
            .skip(1)
            .map(|v| v[col(&h, "tension")])
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(
            row[max_t].parse::<f64>().unwrap(),
            max,
            "n = {n}: max tension"
        );
    }
}

#[test]
fn sweep_names_an_unknown_key_in_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("base.toml");
    std::fs::write(&sc, base()).unwrap();
    // The message names the first part of the key that does not exist.
    for (key, leaf) in [
        ("controller.taut.bogus", "bogus"),
        ("tether.colour", "colour"),
        ("nonsense.key", "nonsense"),
    ] {
        let out = dir.path().join("sweep.csv");
        let o = Command::new(BIN)
            .arg("sweep")
            .arg(&sc)
            .args(["--set", &format!("{key}=1,2"), "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{key}");
        let lines: Vec<&str> = e.lines().filter(|l| !l.contains("warning:")).collect();
        assert_eq!(lines.len(), 1, "{key}: {e}");
        assert!(lines[0].contains(&format!("`{leaf}`")), "{key}: {e}");
        assert!(!out.exists(), "{key}");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "{key}: stray files"
        );
    }
}
