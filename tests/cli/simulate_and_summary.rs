//! `simulate` and `summary`: the contract's columns, the same bytes every run
//! and on stdout, summaries that are the runs' own.

use super::*;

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
