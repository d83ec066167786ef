//! `tetherquad plot`: valid PNG and SVG of the expected size, and a known
//! constant signal drawn where it must be.

use std::process::Command;
use tetherquad::cli::plot::{PlotArgs, PlotPanel, plot};

const BIN: &str = env!("CARGO_BIN_EXE_tetherquad");

fn short_scenario(dir: &std::path::Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("duration = 10.0", "duration = 1.0");
    let p = dir.join("short.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn plot_writes_png_and_svg_of_the_expected_size() {
    let dir = tempfile::tempdir().unwrap();
    let sc = short_scenario(dir.path());
    let png = dir.path().join("f.png");
    let o = Command::new(BIN)
        .arg("plot")
        .arg(&sc)
        .arg("--out")
        .arg(&png)
        .args([
            "--width",
            "900",
            "--panel-height",
            "250",
            "--snapshots",
            "0,0.5,1",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&png).unwrap();
    // snapshots + 6 charts in 2 columns: 1 + 3 rows.
    assert_eq!((img.width(), img.height()), (900, 4 * 250));
    let svg = dir.path().join("f.svg");
    let o = Command::new(BIN)
        .arg("plot")
        .arg(&sc)
        .arg("--out")
        .arg(&svg)
        .args(["--panels", "eq,tension"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg")
            && text.contains("width=\"1400\"")
            && text.contains("height=\"330\""),
        "{}",
        &text[..200.min(text.len())]
    );
    assert!(text.contains("Tension") && text.trim_end().ends_with("</svg>"));
    // Bad requests are one-line errors, and leave nothing.
    let bad = dir.path().join("g.jpg");
    let o = Command::new(BIN)
        .arg("plot")
        .arg(&sc)
        .arg("--out")
        .arg(&bad)
        .output()
        .unwrap();
    assert!(!o.status.success() && !bad.exists());
    let o = Command::new(BIN)
        .arg("plot")
        .arg(&sc)
        .arg("--out")
        .arg(&png)
        .args(["--panels", "eq,nope"])
        .output()
        .unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("nope"));
}

#[test]
fn a_constant_signal_is_drawn_where_expected() {
    // A CSV with e_q ≡ 0.6 over 0..2 s.
    let dir = tempfile::tempdir().unwrap();
    let mut csv = tetherquad::csv::header(1);
    for k in 0..=200 {
        let t = k as f64 * 0.01;
        let mut row = vec![0.0f64; 29];
        row[0] = t;
        row[7] = 0.6;
        row[11] = 5.0;
        let mut line: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        line.extend([
            "1".into(),
            "0".into(),
            "0".into(),
            "0".into(),
            "0".into(),
            "0".into(),
            "5".into(),
            "0".into(),
        ]);
        // anchor, wind, drag, thrust and anchor power (SPEC §6).
        line.extend(std::iter::repeat_n("0".to_string(), 9));
        // SPEC §8: length 1 m, then reel speed, winch tension, the three
        // powers, the anchor force and link 1's stretch, all 0.
        line.push("1".into());
        line.extend(std::iter::repeat_n("0".to_string(), 9));
        csv.push_str(&line.join(","));
        csv.push('\n');
    }
    let input = dir.path().join("const.csv");
    std::fs::write(&input, csv).unwrap();
    let out = dir.path().join("const.png");
    let layouts = plot(&PlotArgs {
        inputs: vec![input],
        out: out.clone(),
        panels: vec![PlotPanel::Eq, PlotPanel::Tension],
        snapshots: vec![],
        width: 1000,
        panel_height: 400,
    })
    .unwrap();
    let img = image::open(&out).unwrap().to_rgb8();
    let l = layouts.iter().find(|l| l.panel == PlotPanel::Eq).unwrap();
    let (left, top, right, bottom) = l.area;
    let (y0, y1) = l.y_range;
    assert_eq!(y0, 0.0, "errors start at 0");
    let row = top as f64 + (y1 - 0.6) / (y1 - y0) * (bottom - top) as f64;
    let x = (left + right) / 2;
    // The line is blue (first palette colour), within a pixel or two of the expected row.
    let hit = (row.round() as i32 - 2..=row.round() as i32 + 2).any(|y| {
        let p = img.get_pixel(x as u32, y as u32);
        p[2] > 150 && p[0] < 90
    });
    assert!(hit, "no line at row {row:.1} (x = {x})");
    // And nothing of it far from there.
    let far = img.get_pixel(x as u32, ((top + bottom) / 2 + (bottom - top) / 4) as u32);
    assert!(
        !(far[2] > 150 && far[0] < 90),
        "line found away from its value"
    );
}

#[test]
fn malformed_csv_is_a_one_line_error_and_draws_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let header = tetherquad::csv::header(1);
    let good_row = |t: f64| {
        let n = header.trim_end().split(',').count();
        let mut v = vec!["0".to_string(); n];
        v[0] = t.to_string();
        v.join(",")
    };
    let without_tension = header
        .trim_end()
        .split(',')
        .filter(|c| *c != "tension")
        .collect::<Vec<_>>()
        .join(",");
    let mut not_a_number = good_row(0.1);
    not_a_number.replace_range(0..3, "abc");
    let short = good_row(0.0).rsplit_once(',').unwrap().0.to_string();
    let cases: [(&str, String, &str); 6] = [
        ("empty file", String::new(), "empty"),
        ("header only, no rows", header.clone(), "no rows"),
        (
            "missing column",
            format!("{without_tension}\n{}\n", good_row(0.0)),
            "tension",
        ),
        (
            "not a number",
            format!("{header}{}\n{not_a_number}\n", good_row(0.0)),
            "abc",
        ),
        ("short row", format!("{header}{short}\n"), "line 2"),
        ("not a csv", "hello world\n".into(), "column \"t\""),
    ];
    for (what, text, needle) in cases {
        let input = dir.path().join("in.csv");
        std::fs::write(&input, &text).unwrap();
        let out = dir.path().join("out.png");
        let o = Command::new(BIN)
            .arg("plot")
            .arg(&input)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{what}: accepted");
        assert_eq!(e.lines().count(), 1, "{what}: {e}");
        assert!(e.contains("in.csv"), "{what}: file not named: {e}");
        assert!(
            e.to_lowercase().contains(needle),
            "{what}: {needle:?} not in {e}"
        );
        assert!(!out.exists(), "{what}: an image was written");
        let files: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|f| f.file_name())
            .collect();
        assert_eq!(files.len(), 1, "{what}: stray files {files:?}");
    }
}

/// The sweep figure's legend sits beside the points, never over them: every
/// point's circle keeps its curve's colour at the pixel where the layout
/// maps it, even for points at the top left, where a legend inside the
/// plot would lie.
#[test]
fn the_sweep_legend_hides_no_point() {
    use tetherquad::cli::sweep_plot::{PANELS, plot_sweeps};
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("grid.csv");
    // Six curves (the second key), each highest at the smallest x.
    let mut text = String::from(
        "controller.taut.tension,controller.taut.kq,final_eq,final_eR,final_tension_error,max_tension,rms_lateral_x1,rms_lateral_x3,max_lateral,final_position_error,status,tension_range\n",
    );
    for kq in 1..=6 {
        for td in [5.0, 10.0, 20.0] {
            let y = 1.0 / td + 0.01 * kq as f64;
            text += &format!("{td},{kq},0,0,0,0,{y},{y},0,0,ok,{y}\n");
        }
    }
    std::fs::write(&csv, text).unwrap();
    let png = dir.path().join("s.png");
    let layouts = plot_sweeps(std::slice::from_ref(&csv), &png, 900, 300).unwrap();
    assert_eq!(layouts.len(), PANELS.len());
    let img = image::open(&png).unwrap().to_rgb8();
    let palette = tetherquad::cli::sweep_plot::PALETTE;
    for l in &layouts {
        let (left, top, right, bottom) = l.area;
        for kq in 1..=6usize {
            for td in [5.0, 10.0, 20.0] {
                let y = 1.0 / td + 0.01 * kq as f64;
                let px = left as f64
                    + (td - l.x_range.0) / (l.x_range.1 - l.x_range.0) * (right - left) as f64;
                let py = bottom as f64
                    - (y - l.y_range.0) / (l.y_range.1 - l.y_range.0) * (bottom - top) as f64;
                let c = palette[(kq - 1) % palette.len()];
                let p = img.get_pixel(px.round() as u32, py.round() as u32).0;
                let d: i32 = (0..3)
                    .map(|k| (p[k] as i32 - [c.0, c.1, c.2][k] as i32).abs())
                    .sum();
                assert!(
                    d < 60,
                    "kq = {kq}, T_d = {td}: pixel {p:?}, not the curve's {c:?}"
                );
            }
        }
    }
}

/// `plot SWEEP.csv --metrics …`: one panel per asked column; values over
/// four decades get a log axis, where each point lies at the pixel a log
/// mapping computed here puts it (a linear axis would put all but the
/// largest on its floor).
#[test]
fn the_sweep_metrics_are_chosen_and_a_wide_range_is_drawn_on_a_log_axis() {
    use tetherquad::cli::sweep_plot::plot_sweeps_of;
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("grid.csv");
    let mut text = String::from(
        "sensors.rate,final_eq,final_eR,final_tension_error,max_tension,rms_lateral_x1,rms_lateral_x3,max_lateral,final_position_error,status,tension_range,max_moment\n",
    );
    let points: [(f64, f64, f64); 4] = [
        (50.0, 8.0, 2.8),
        (100.0, 0.9, 2.6),
        (200.0, 0.005, 1.8),
        (500.0, 0.0008, 1.7),
    ];
    for (rate, err, m) in points {
        text += &format!("{rate},0,0,0,0,0,0,0,{err},ok,0,{m}\n");
    }
    std::fs::write(&csv, text).unwrap();
    let png = dir.path().join("s.png");
    let metrics = ["final_position_error".to_string(), "max_moment".to_string()];
    let layouts = plot_sweeps_of(std::slice::from_ref(&csv), &png, 900, 300, &metrics).unwrap();
    assert_eq!(layouts.len(), 2);
    assert!(layouts[0].log_y && !layouts[1].log_y);
    let img = image::open(&png).unwrap().to_rgb8();
    let c = tetherquad::cli::sweep_plot::PALETTE[0];
    for (k, l) in layouts.iter().enumerate() {
        let (left, top, right, bottom) = l.area;
        let (y0, y1) = l.y_range;
        for (rate, err, m) in points {
            let y: f64 = if k == 0 { err } else { m };
            let frac = if l.log_y {
                (y.ln() - y0.ln()) / (y1.ln() - y0.ln())
            } else {
                (y - y0) / (y1 - y0)
            };
            let px = left as f64
                + (rate - l.x_range.0) / (l.x_range.1 - l.x_range.0) * (right - left) as f64;
            let py = bottom as f64 - frac * (bottom - top) as f64;
            let p = img.get_pixel(px.round() as u32, py.round() as u32).0;
            let d: i32 = (0..3)
                .map(|i| (p[i] as i32 - [c.0, c.1, c.2][i] as i32).abs())
                .sum();
            assert!(
                d < 60,
                "panel {k}, rate {rate}: pixel {p:?} at ({px:.0}, {py:.0}), not the curve's"
            );
        }
    }
    // A key is not a metric; a column that is not there is named.
    let e = plot_sweeps_of(
        std::slice::from_ref(&csv),
        &png,
        900,
        300,
        &["sensors.rate".into()],
    )
    .unwrap_err();
    assert!(e.to_string().contains("is a key of the sweep"), "{e}");
    let e =
        plot_sweeps_of(std::slice::from_ref(&csv), &png, 900, 300, &["peak".into()]).unwrap_err();
    assert!(e.to_string().contains("no column \"peak\""), "{e}");
}

/// `plot --panels wind` from a run in a steady 6 m/s wind along e2: the
/// w_y curve lies at 6 on the panel's axis, in w_y's colour, and w_x at 0.
#[test]
fn the_wind_panel_draws_the_wind_at_the_vehicle() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("duration = 10.0", "duration = 2.0")
        + "\n[environment.wind]\nmean = [0.0, 6.0, 0.0]\n";
    let sc = dir.path().join("wind.toml");
    std::fs::write(&sc, text).unwrap();
    let out = dir.path().join("wind.png");
    let layouts = plot(&PlotArgs {
        inputs: vec![sc],
        out: out.clone(),
        panels: vec![PlotPanel::Wind],
        snapshots: vec![],
        width: 1000,
        panel_height: 400,
    })
    .unwrap();
    let img = image::open(&out).unwrap().to_rgb8();
    let l = layouts.iter().find(|l| l.panel == PlotPanel::Wind).unwrap();
    let (left, top, right, bottom) = l.area;
    let (y0, y1) = l.y_range;
    let row = |v: f64| top as f64 + (y1 - v) / (y1 - y0) * (bottom - top) as f64;
    let x = (left + 2 * right) / 3;
    let near = |v: f64, want: [u8; 3]| {
        let r = row(v).round() as i32;
        (r - 2..=r + 2).any(|y| {
            let p = img.get_pixel(x as u32, y as u32).0;
            (0..3)
                .map(|k| (p[k] as i32 - want[k] as i32).abs())
                .sum::<i32>()
                < 90
        })
    };
    let [_, g, _] = tetherquad::cli::plot::COMPONENT;
    assert!(
        near(6.0, [g.0, g.1, g.2]),
        "no w_y line at 6 m/s (row {:.1})",
        row(6.0)
    );
    assert!(!near(3.0, [g.0, g.1, g.2]), "w_y drawn away from its value");
}

/// `plot --panels winch` from Fig. 3 on an elastic tether whose winch pays
/// out at 0.5 m/s: the length curve lies at L = 5 + 0.5 t, in its colour.
#[test]
fn the_winch_panel_draws_the_length_paid_out() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("duration = 10.0", "duration = 2.0")
    .replace("dt = 0.001", "dt = 2.5e-4")
    .replace("length = 5.0", "length = 5.0\nmodel = \"elastic\"")
        + "\n[winch]\nmode = \"speed\"\nspeed = 0.5\n";
    let sc = dir.path().join("winch.toml");
    std::fs::write(&sc, text).unwrap();
    let out = dir.path().join("winch.png");
    let layouts = plot(&PlotArgs {
        inputs: vec![sc],
        out: out.clone(),
        panels: vec![PlotPanel::Winch],
        snapshots: vec![],
        width: 1000,
        panel_height: 400,
    })
    .unwrap();
    let img = image::open(&out).unwrap().to_rgb8();
    let l = layouts
        .iter()
        .find(|l| l.panel == PlotPanel::Winch)
        .unwrap();
    let (left, top, right, bottom) = l.area;
    let ((t0, t1), (y0, y1)) = (l.x_range, l.y_range);
    let row = |v: f64| top as f64 + (y1 - v) / (y1 - y0) * (bottom - top) as f64;
    // Where L = 5 + 0.5 t says, at twenty times across the run, the L line
    // in its colour, never 2 m below; skipped where the tension curves,
    // drawn after it, cover that row (where they cross L depends on the
    // slack cable's snaps, not on the winch).
    let close = |x: i32, v: f64, want: [u8; 3], reach: i32| {
        let r = row(v).round() as i32;
        (r - reach..=r + reach).any(|y| {
            let p = img.get_pixel(x as u32, y as u32).0;
            (0..3)
                .map(|k| (p[k] as i32 - want[k] as i32).abs())
                .sum::<i32>()
                < 90
        })
    };
    let rgb = |k: usize| {
        let c = tetherquad::cli::plot::PALETTE[k];
        [c.0, c.1, c.2]
    };
    let (blue, green, orange) = (rgb(0), rgb(2), rgb(3));
    let mut checked = 0;
    for k in 1..=20 {
        let x = left + (right - left) * k / 21;
        let t = t0 + (x - left) as f64 / (right - left) as f64 * (t1 - t0);
        let length = 5.0 + 0.5 * t;
        if close(x, length, green, 4) || close(x, length, orange, 4) {
            continue;
        }
        checked += 1;
        assert!(
            close(x, length, blue, 2),
            "no L line at t = {t:.3} s, L = {length:.3} m (row {:.1})",
            row(length)
        );
        assert!(
            !close(x, length - 2.0, blue, 2),
            "L drawn away from its value at t = {t:.3} s"
        );
    }
    assert!(
        checked >= 10,
        "the tension curves cover the L line at {} of 20 times",
        20 - checked
    );
}
