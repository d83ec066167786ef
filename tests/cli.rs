//! The command line's contract (SPEC §3, §4): bad input gives exit ≠ 0, one
//! line naming the file, the key and the reason, and no output file.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_tetherquad");

fn base() -> String {
    std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

use common::with_key as with;

/// Fig. 5: flexible, n = 5, hanging start.
fn flexible() -> String {
    std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig5-flexible-n5.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn simulate(dir: &Path, scenario: &str) -> (i32, String, PathBuf) {
    let sc = dir.join("s.toml");
    std::fs::write(&sc, scenario).unwrap();
    let out = dir.join("out.csv");
    let o = Command::new(BIN)
        .args(["simulate"])
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    (o.status.code().unwrap_or(-1), stderr, out)
}

#[test]
fn bad_scenarios_are_rejected_with_the_key_named() {
    // The table the Python package's tests read too (tests/data/).
    let cases: Vec<(String, String, String)> = common::bad_scenarios()
        .into_iter()
        .map(|c| (c.what, c.text, c.needle))
        .collect();
    assert!(cases.len() >= 76, "{} cases", cases.len());
    let dir = tempfile::tempdir().unwrap();
    for (what, text, needle) in &cases {
        let (code, stderr, out) = simulate(dir.path(), text);
        assert_ne!(code, 0, "{what}: should fail");
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.contains("warning:")).collect();
        assert_eq!(lines.len(), 1, "{what}: one line expected, got {stderr:?}");
        assert!(
            lines[0].contains("s.toml"),
            "{what}: file not named in {:?}",
            lines[0]
        );
        assert!(
            lines[0].contains(needle),
            "{what}: {needle:?} not named in {:?}",
            lines[0]
        );
        assert!(!out.exists(), "{what}: an output file was left behind");
        let leftovers: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(leftovers.len(), 1, "{what}: stray files {leftovers:?}");
    }
    println!("{} bad scenario files rejected", cases.len());
}

#[test]
fn simulate_writes_the_contract_columns() {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&base(), "simulation", "duration", Some("0.1"));
    let (code, stderr, out) = simulate(dir.path(), &text);
    assert_eq!(code, 0, "{stderr}");
    let csv = std::fs::read_to_string(out).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with(
        "t,x,y,z,vx,vy,vz,eq,ew,eR,eW,tension,f,ux,uy,uz,m1,m2,m3,energy,r11,r12,r13,r21,r22,r23,r31,r32,r33,link1_x,link1_y,link1_z"
    ));
    // 100 steps + the initial row.
    assert_eq!(lines.count(), 101);
}

#[test]
fn missing_file_and_bad_flags_are_one_line_errors() {
    let o = Command::new(BIN)
        .args(["simulate", "/nonexistent/s.toml", "--out", "/tmp/x.csv"])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("/nonexistent/s.toml"));
    let o = Command::new(BIN)
        .args(["simulate", "x.toml", "--out", "y.csv", "--frobnicate"])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    let o = Command::new(BIN)
        .args([
            "simulate",
            "x.toml",
            "--out",
            "y.csv",
            "--record-every",
            "0",
        ])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
}

#[test]
fn unwritable_output_is_an_error() {
    let sc = format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let o = Command::new(BIN)
        .args(["simulate", &sc, "--out", "/nonexistent-dir/out.csv"])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.lines().filter(|l| !l.contains("warning")).count() == 1
            && e.contains("/nonexistent-dir/out.csv"),
        "{e}"
    );
}

#[test]
fn a_diverging_run_leaves_a_partial_file_only() {
    let dir = tempfile::tempdir().unwrap();
    // Attitude gains far past RK4's bound at dt = 1e-3 (SPEC §1): diverges.
    let text = with(&base(), "controller.attitude", "kR", Some("1.0"));
    let text = with(&text, "controller.attitude", "kOmega", Some("1.0"));
    let text = with(&text, "controller.attitude", "eps", Some("0.05"));
    let (code, stderr, out) = simulate(dir.path(), &text);
    assert_ne!(code, 0);
    assert!(stderr.contains("diverged"), "{stderr}");
    assert!(!out.exists());
    let partial = dir.path().join("out.partial.csv");
    assert!(partial.exists(), "{stderr}");
    assert!(std::fs::read_to_string(partial).unwrap().lines().count() >= 2);
    // The message names the step that would be stable, and that step runs.
    let dt = stderr
        .split("try [simulation] dt = ")
        .nth(1)
        .and_then(|r| r.split([' ', ';']).next())
        .unwrap_or_else(|| panic!("no dt suggested: {stderr}"));
    assert!(dt.parse::<f64>().unwrap() < 1e-3, "{dt}");
    let text = with(&text, "simulation", "dt", Some(dt));
    let (code, stderr, out) = simulate(dir.path(), &text);
    assert_eq!(code, 0, "the suggested dt = {dt}: {stderr}");
    assert!(out.exists());
}

#[test]
fn render_writes_the_expected_non_blank_frames_for_the_paper_scenarios() {
    for (name, duration) in [
        ("fig2-taut-n1.toml", 10.0),
        ("fig3-taut-n5-T10.toml", 10.0),
        ("fig4-taut-n5-T20.toml", 10.0),
        ("fig5-flexible-n5.toml", 20.0),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let sc = format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
        let o = Command::new(BIN)
            .args(["render", &sc, "--fps", "0.5", "--size", "96x64", "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let expected = (duration * 0.5) as usize + 1;
        let mut files: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .collect();
        files.sort();
        assert_eq!(files.len(), expected, "{name}: {files:?}");
        for (k, f) in files.iter().enumerate() {
            assert_eq!(
                f.file_name().unwrap().to_string_lossy(),
                format!("frame_{k:05}.png")
            );
            let img = image::open(f).unwrap().to_rgba8();
            assert_eq!((img.width(), img.height()), (96, 64));
            let bg = *img.get_pixel(95, 63);
            let drawn = img.pixels().filter(|p| **p != bg).count();
            assert!(
                drawn > 96 * 64 / 50,
                "{name} frame {k} is blank ({drawn} pixels drawn)"
            );
            // The grey grid alone would pass the check above: the tether
            // (tension colours) or the vehicle must be there too.
            let colored = img
                .pixels()
                .filter(|p| {
                    let (hi, lo) = (
                        p[0].max(p[1]).max(p[2]) as i32,
                        p[0].min(p[1]).min(p[2]) as i32,
                    );
                    hi - lo > 80 || lo > 180
                })
                .count();
            assert!(
                colored >= 8,
                "{name} frame {k}: no tether or vehicle ({colored} pixels)"
            );
        }
    }
}

#[test]
fn render_rejects_bad_options_in_one_line() {
    let sc = format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec!["--size", "0x0"],
        vec!["--size", "banana"],
        vec!["--fps", "0"],
        vec!["--fps", "-3"],
        vec!["--frames", "0"],
        vec!["--msaa", "bogus"],
        vec!["--msaa", ""],
    ] {
        let o = Command::new(BIN)
            .arg("render")
            .arg(&sc)
            .arg("--out")
            .arg(dir.path().join("o"))
            .args(&args)
            .output()
            .unwrap();
        assert_ne!(o.status.code(), Some(0), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(
            e.lines().filter(|l| !l.contains("warning")).count(),
            1,
            "{args:?}: {e}"
        );
        assert!(!dir.path().join("o").join("frame_00000.png").exists());
        if args[0] == "--msaa" {
            assert!(e.contains("msaa") && e.contains("auto"), "{e}");
        }
    }
    let o = Command::new(BIN)
        .args(["render", &sc, "--out", "/proc/tetherquad-no"])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/proc/tetherquad-no"));
}

/// Interrupts a long `simulate` with `signal` once its temporary output
/// file exists (polled, not a fixed sleep: the run is then writing), and
/// checks that nothing but the scenario is left.
fn interrupted_simulate_leaves_nothing(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&base(), "simulation", "duration", Some("100000.0"));
    let sc = dir.path().join("long.toml");
    std::fs::write(&sc, text).unwrap();
    let out = dir.path().join("out.csv");
    let mut child = Command::new(BIN)
        .args(["simulate"])
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .spawn()
        .unwrap();
    let entries = || -> Vec<std::ffi::OsString> {
        std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect()
    };
    let start = std::time::Instant::now();
    while entries().len() < 2 {
        assert!(
            start.elapsed().as_secs() < 30,
            "no temporary file appeared: {:?}",
            entries()
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // The signal through the shell's kill builtin: no extra dependency.
    let sent = Command::new("sh")
        .arg("-c")
        .arg(format!("kill -{signal} {}", child.id()))
        .status();
    if !sent.is_ok_and(|s| s.success()) {
        let _ = child.kill();
        panic!("could not send SIG{signal}");
    }
    let status = child.wait().unwrap();
    assert!(!status.success(), "SIG{signal}: {status}");
    let left = entries();
    assert_eq!(
        left.len(),
        1,
        "SIG{signal}: only the scenario may remain, found {left:?}"
    );
}

#[test]
fn sigterm_leaves_no_output_file() {
    interrupted_simulate_leaves_nothing("TERM");
}

#[test]
fn sigint_leaves_no_output_file() {
    interrupted_simulate_leaves_nothing("INT");
}

#[test]
fn two_simulate_runs_write_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let sc = format!(
        "{}/assets/scenarios/fig5-flexible-n5.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut outs = Vec::new();
    for k in 0..2 {
        let out = dir.path().join(format!("run{k}.csv"));
        let o = Command::new(BIN)
            .args(["simulate", &sc, "--record-every", "7", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success());
        outs.push(std::fs::read(&out).unwrap());
    }
    assert!(outs[0].len() > 1000);
    assert_eq!(
        outs[0], outs[1],
        "two runs must give bit-identical CSV files"
    );
}

/// `render --gif` of Fig. 2 with these options; the decoded GIF frames.
fn render_gif(dir: &Path, fps: &str, frames: &str, size: &str) -> Vec<image::Frame> {
    let sc = format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let gif = dir.join("run.gif");
    let o = Command::new(BIN)
        .args([
            "render", &sc, "--fps", fps, "--frames", frames, "--size", size, "--out",
        ])
        .arg(dir.join("frames"))
        .arg("--gif")
        .arg(&gif)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let decoder = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap();
    image::AnimationDecoder::into_frames(decoder)
        .collect_frames()
        .unwrap()
}

#[test]
fn render_writes_a_gif_and_streams_video_to_ffmpeg_when_present() {
    let dir = tempfile::tempdir().unwrap();
    let sc = format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let frames = render_gif(dir.path(), "2", "4", "64x48");
    assert_eq!(frames.len(), 4);

    let mp4 = dir.path().join("run.mp4");
    let o = Command::new(BIN)
        .args([
            "render", &sc, "--fps", "2", "--frames", "4", "--size", "64x48", "--out",
        ])
        .arg(dir.path().join("frames2"))
        .arg("--video")
        .arg(&mp4)
        .output()
        .unwrap();
    let has_ffmpeg = Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success());
    // .ci/run installs ffmpeg: there the video path always runs.
    assert!(
        has_ffmpeg || std::env::var_os("CI").is_none(),
        "CI must have ffmpeg (apt-get install ffmpeg)"
    );
    if has_ffmpeg {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // ffprobe, not our own code, counts the frames and reads the size.
        assert_eq!(common::probe(&mp4), (64, 48, 4));
    } else {
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && e.contains("ffmpeg") && e.lines().count() == 1,
            "{e}"
        );
        assert!(!mp4.exists());
    }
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
fn without_a_display_the_main_command_renders_headless() {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&base(), "simulation", "duration", Some("0.2"));
    let sc = dir.path().join("short.toml");
    std::fs::write(&sc, text).unwrap();
    let o = Command::new(BIN)
        .arg(&sc)
        .current_dir(dir.path())
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    let first = e.lines().next().unwrap_or("");
    assert!(
        first.contains("no display") && first.contains("tetherquad-frames"),
        "{e}"
    );
    let frames = std::fs::read_dir(dir.path().join("tetherquad-frames"))
        .unwrap()
        .count();
    assert_eq!(frames, 7, "0.2 s at 30 fps plus the first frame");
    // --screenshot cannot work without a display: a one-line error.
    let o = Command::new(BIN)
        .arg("--screenshot")
        .arg(dir.path().join("s.png"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
}

fn run(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(BIN).args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_mistyped_command_is_named_in_one_line() {
    let (code, _, e) = run(&["simulte", "x.toml", "--out", "a.csv"]);
    assert_eq!(code, 2);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("unknown command 'simulte' (did you mean 'simulate'?)"),
        "{e}"
    );
    // A scenario file still opens the window (here: its error, since the
    // file is missing), not "unknown command".
    let (code, _, e) = run(&["/nonexistent/s.toml"]);
    assert_ne!(code, 0);
    assert!(
        e.contains("/nonexistent/s.toml") && !e.contains("unknown command"),
        "{e}"
    );
}

#[test]
fn clap_errors_are_one_line_without_the_help_hint() {
    for args in [
        &["render", "s.toml", "--out", "d", "--fps", "abc"][..],
        &["simulate", "x.toml", "--out", "y.csv", "--frobnicate"],
        &["plot", "x.toml", "--out", "f.png", "--panels", "eq,nope"],
        &["plot", "x.toml", "--out", "f.png", "--snapshots", "1,-2"],
    ] {
        let (code, _, e) = run(args);
        assert_eq!(code, 2, "{args:?}");
        assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
        assert!(!e.contains("For more information"), "{args:?}: {e}");
    }
    let (_, _, e) = run(&["plot", "x.toml", "--out", "f.png", "--panels", "eq,nope"]);
    assert!(e.contains("unknown panel \"nope\""), "{e}");
    let (_, _, e) = run(&["plot", "x.toml", "--out", "f.png", "--snapshots", "1,-2"]);
    assert!(e.contains("times must be ≥ 0, got -2"), "{e}");
}

#[test]
fn summary_marks_a_diverged_run_and_prints_the_others() {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&base(), "simulation", "duration", Some("1.0"));
    let good = dir.path().join("good.toml");
    std::fs::write(&good, &text).unwrap();
    // Attitude gains far past RK4's bound at dt = 1e-3: diverges.
    let text = with(&text, "controller.attitude", "kR", Some("1.0"));
    let text = with(&text, "controller.attitude", "kOmega", Some("1.0"));
    let text = with(&text, "controller.attitude", "eps", Some("0.05"));
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, &text).unwrap();
    let o = Command::new(BIN)
        .arg("summary")
        .arg(&bad)
        .arg(&good)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows: Vec<&str> = out.lines().skip(2).collect();
    assert_eq!(rows.len(), 2, "{out}");
    assert!(
        rows[0].starts_with("| `bad.toml` (diverged at t = "),
        "{out}"
    );
    assert!(rows[1].starts_with("| `good.toml` |"), "{out}");
    // A CSV is not a scenario.
    let csv = dir.path().join("run.csv");
    std::fs::write(&csv, "t\n0\n").unwrap();
    let o = Command::new(BIN).arg("summary").arg(&csv).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.lines().count() == 1, "{e}");
    assert!(e.contains("run.csv") && e.contains("scenario files"), "{e}");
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
fn gif_frame_delays_average_exactly_one_over_fps() {
    let dir = tempfile::tempdir().unwrap();
    let frames = render_gif(dir.path(), "30", "6", "32x24");
    let delays_ms: Vec<u32> = frames
        .iter()
        .map(|f| {
            let (n, d) = f.delay().numer_denom_ms();
            n / d
        })
        .collect();
    // 6 frames at 30 fps: 200 ms, as 30, 40, 30, 30, 40, 30 ms.
    assert_eq!(delays_ms.iter().sum::<u32>(), 200, "{delays_ms:?}");
    assert!(
        delays_ms.iter().all(|d| *d == 30 || *d == 40),
        "{delays_ms:?}"
    );
}

#[test]
fn the_readmes_install_command_updates_the_package_lists_first() {
    let readme =
        std::fs::read_to_string(format!("{}/README.md", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let installs: Vec<&str> = readme
        .lines()
        .filter(|l| l.contains("apt-get install"))
        .collect();
    assert!(!installs.is_empty());
    for l in installs {
        let (update, install) = (l.find("apt-get update"), l.find("apt-get install"));
        assert!(
            update.is_some_and(|u| install.is_some_and(|i| u < i)),
            "a fresh Debian machine has no package lists: {l}"
        );
    }
}

/// The README's CSV table names every column of the header, in order (the
/// link columns as `link1_x` … `linkN_z`), so it cannot go stale.
#[test]
fn the_readme_lists_every_csv_column() {
    let readme =
        std::fs::read_to_string(format!("{}/README.md", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let table = readme
        .split("<!-- csv-columns")
        .nth(1)
        .and_then(|t| t.split("<!-- /csv-columns -->").next())
        .expect("the README's CSV table");
    let mut listed = Vec::new();
    for row in table.lines().filter(|l| l.starts_with("| `")) {
        let cell = row.split('|').nth(1).unwrap();
        let names: Vec<&str> = cell.split('`').skip(1).step_by(2).collect();
        match names[..] {
            ["r11", "r33"] => {
                listed.extend((1..=3).flat_map(|r| (1..=3).map(move |c| format!("r{r}{c}"))))
            }
            ["link1_x", "linkN_z"] => listed.push("LINKS".to_string()),
            ["stretch1", "stretchN"] => listed.push("STRETCH".to_string()),
            ["rotor1_speed", "rotor4_speed"] => listed.push("ROTORS".to_string()),
            _ => listed.extend(names.iter().map(|n| n.to_string())),
        }
    }
    let mut header: Vec<String> = tetherquad::csv::COLUMNS
        .iter()
        .map(|c| c.to_string())
        .collect();
    header.push("LINKS".into());
    header.extend(tetherquad::csv::EXTRA_COLUMNS.iter().map(|c| c.to_string()));
    header.extend(
        tetherquad::csv::TETHER_COLUMNS
            .iter()
            .map(|c| c.to_string()),
    );
    header.push("STRETCH".into());
    // The optional columns of SPEC §9, in the order they come.
    header.extend(
        tetherquad::csv::SENSOR_COLUMNS
            .iter()
            .map(|c| c.to_string()),
    );
    header.push("ROTORS".into());
    // Beyond the paper: the landing rule's flag, the integral action's state.
    header.push("disarmed".into());
    header.extend(
        tetherquad::csv::INTEGRAL_COLUMNS
            .iter()
            .map(|c| c.to_string()),
    );
    assert_eq!(listed, header);
    let all = tetherquad::csv::header_with(
        2,
        tetherquad::csv::Optional {
            sensors: true,
            rotors: 4,
            landing: true,
            integral: true,
        },
    );
    assert!(
        all.trim_end().ends_with(
            "stretch2,meas_err_x,meas_err_R,rotor1_speed,rotor2_speed,rotor3_speed,rotor4_speed,disarmed,integral_x,integral_y,integral_z"
        ),
        "{all}"
    );
}

/// A CSV as (header, rows of numbers).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// `simulate` of `text` (must succeed); the CSV's header and rows.
fn simulated(dir: &Path, text: &str, record_every: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let sc = dir.join("one.toml");
    std::fs::write(&sc, text).unwrap();
    let out = dir.join("one.csv");
    let o = Command::new(BIN)
        .arg("simulate")
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .args(["--record-every", record_every])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    read_csv(&out)
}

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

#[test]
fn summary_rows_equal_what_simulate_writes() {
    let dir = tempfile::tempdir().unwrap();
    let fig3 = std::fs::read_to_string(format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("duration = 10.0", "duration = 6.0");
    let fig2 = with(&base(), "simulation", "duration", Some("4.0"));
    let files = [("a.toml", fig2), ("b.toml", fig3)];
    for (name, text) in &files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let o = Command::new(BIN)
        .arg("summary")
        .args(files.iter().map(|(n, _)| dir.path().join(n)))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let rows: Vec<&str> = out.lines().skip(2).collect();
    assert_eq!(rows.len(), 2, "one row per scenario: {out}");
    let e = |v: f64| {
        if v.is_nan() {
            "–".to_string()
        } else {
            format!("{v:.2e}")
        }
    };
    for ((name, text), row) in files.iter().zip(rows) {
        // summary samples every 10th step: so does this simulate.
        let (h, r) = simulated(dir.path(), text, "10");
        let last = r.last().unwrap();
        let c = |k: &str| col(&h, k);
        let v = |k: &str| last[c(k)];
        let n = h
            .iter()
            .filter(|k| k.ends_with("_x") && k.starts_with("link"))
            .count();
        let max_t = r[1..]
            .iter()
            .map(|x| x[c("tension")])
            .fold(f64::NEG_INFINITY, f64::max);
        let settle = r[1..]
            .iter()
            .filter(|x| x[c("eq")] > 0.02)
            .map(|x| x[c("t")])
            .fold(0.0, f64::max);
        let lateral = |x: &[f64], i: usize| {
            let p = [
                x[c(&format!("link{i}_x"))],
                x[c(&format!("link{i}_y"))],
                x[c(&format!("link{i}_z"))],
            ];
            let q = [x[c("x")], x[c("y")], x[c("z")]];
            let nq = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
            let d = [q[0] / nq, q[1] / nq, q[2] / nq];
            let a = p[0] * d[0] + p[1] * d[1] + p[2] * d[2];
            let l = [p[0] - a * d[0], p[1] - a * d[1], p[2] - a * d[2]];
            l[0] * l[0] + l[1] * l[1] + l[2] * l[2]
        };
        let after5: Vec<&Vec<f64>> = r[1..].iter().filter(|x| x[c("t")] >= 5.0).collect();
        let rms = |i: usize| {
            if n < 3 || after5.is_empty() {
                f64::NAN
            } else {
                (after5.iter().map(|x| lateral(x, i)).sum::<f64>() / after5.len() as f64).sqrt()
            }
        };
        let dx = ((v("x") - v("xd_x")).powi(2)
            + (v("y") - v("xd_y")).powi(2)
            + (v("z") - v("xd_z")).powi(2))
        .sqrt();
        let want = format!(
            "| `{name}` | {} | {} | {} | {:.2} | {} / {} | {} | {:.2} |",
            e(v("eq")),
            e(v("eR")),
            e((v("tension") - v("tension_d")).abs()),
            max_t,
            e(rms(1)),
            e(rms(3)),
            e(dx),
            settle,
        );
        assert!(row.starts_with(&want), "\n got  {row}\n want {want}");
        assert!(row.ends_with(&format!(" for {:.0} |", v("t"))), "{row}");
    }
}

#[test]
fn an_unreachable_display_is_one_plain_line() {
    let o = std::process::Command::new(BIN)
        .env("DISPLAY", ":97")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("cannot open a window"), "{err}");
    assert!(
        !err.contains(".rs:") && !err.contains(".cargo") && !err.contains("os error at"),
        "winit's source path in: {err}"
    );
}

/// `simulate --out -` writes the very CSV to stdout that `--out FILE` writes
/// to the file, and nothing else there.
#[test]
fn simulate_to_stdout_writes_the_files_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&base(), "simulation", "duration", Some("0.2"));
    let (code, stderr, out) = simulate(dir.path(), &text);
    assert_eq!(code, 0, "{stderr}");
    let file = std::fs::read(&out).unwrap();
    let o = Command::new(BIN)
        .args(["simulate"])
        .arg(dir.path().join("s.toml"))
        .args(["--out", "-"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(file.len() > 1000);
    assert!(o.stdout == file, "stdout differs from the file");
}

/// Issue 21, item 3: a flexible chain past the LQR's limit is refused up
/// front, in one line naming the limit, before any work; a long one that
/// is accepted says on stderr that its gain is being computed, and when it
/// is ready (no silent minutes).
#[test]
fn a_long_flexible_chain_is_refused_up_front_or_announced() {
    use tetherquad::physics::controller::flexible::MAX_LINKS;
    let dir = tempfile::tempdir().unwrap();
    let long = |n: usize| {
        let s = with(&flexible(), "tether", "links", Some(&n.to_string()));
        with(&s, "simulation", "duration", Some("0.002"))
    };
    let t0 = std::time::Instant::now();
    let (code, err, out) = simulate(dir.path(), &long(MAX_LINKS + 1));
    assert_ne!(code, 0);
    assert!(!out.exists());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("[controller] mode") && err.contains(&format!("at most {MAX_LINKS} links")),
        "{err}"
    );
    assert!(t0.elapsed().as_secs_f64() < 2.0, "refused before any work");
    let (code, err, out) = simulate(dir.path(), &long(60));
    assert_eq!(code, 0, "{err}");
    assert!(out.exists());
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(lines[0].contains("LQR gain for 60 links"), "{err}");
    assert!(lines[1].starts_with("LQR gain ready in"), "{err}");
    // From 50 links on, and not below.
    let (code, err, _) = simulate(dir.path(), &long(50));
    assert_eq!(code, 0, "{err}");
    assert_eq!(err.lines().count(), 2, "50 links: {err}");
    let (code, err, _) = simulate(dir.path(), &long(49));
    assert_eq!((code, err.as_str()), (0, ""), "49 links");
    // A short chain says nothing.
    let (code, err, _) = simulate(dir.path(), &long(5));
    assert_eq!((code, err.as_str()), (0, ""));
}

/// An interrupted `render` keeps the frames it had finished (each a whole
/// PNG that decodes) and leaves no partial one.
#[test]
fn an_interrupted_render_keeps_its_finished_frames() {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&base(), "simulation", "duration", Some("1000.0"));
    let sc = dir.path().join("long.toml");
    std::fs::write(&sc, text).unwrap();
    let frames = dir.path().join("frames");
    let mut child = Command::new(BIN)
        .arg("render")
        .arg(&sc)
        .arg("--out")
        .arg(&frames)
        .args(["--size", "160x90", "--fps", "10"])
        .spawn()
        .unwrap();
    let pngs = || -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(&frames)
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        v.sort();
        v
    };
    let start = std::time::Instant::now();
    while pngs()
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .count()
        < 3
    {
        assert!(start.elapsed().as_secs() < 60, "no frames appeared");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let sent = Command::new("sh")
        .arg("-c")
        .arg(format!("kill -TERM {}", child.id()))
        .status();
    assert!(sent.is_ok_and(|s| s.success()));
    let status = child.wait().unwrap();
    assert!(!status.success());
    let left = pngs();
    assert!(left.len() >= 3, "{left:?}");
    for (k, p) in left.iter().enumerate() {
        assert_eq!(
            p.file_name().unwrap().to_string_lossy(),
            format!("frame_{k:05}.png"),
            "only finished frames, numbered from 0: {left:?}"
        );
        let img = image::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!((img.width(), img.height()), (160, 90));
    }
}
