//! Bad input and interruptions: one line naming what is wrong, exit != 0, no
//! output file (or the partial file a divergence leaves).

use super::*;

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
