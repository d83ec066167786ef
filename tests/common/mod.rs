//! Helpers shared by the test binaries (each uses some of them).
#![allow(dead_code)]

pub mod golden;
pub mod panel;

use std::time::{Duration, Instant};
use tetherquad::app::panel::SHIPPED;
use tetherquad::app::physics_thread::{PhysicsThread, Snapshot};
use tetherquad::physics::scenario::Scenario;

/// The CSV of a whole run of `s` (every `record_every`-th step), as
/// `simulate` writes it, read back; panics if the run stops early.
pub fn csv_of(s: &Scenario, record_every: u64) -> tetherquad::csv::Table {
    use tetherquad::csv;
    let mut out = csv::header_with(s.model.n(), csv::Optional::of(s));
    let stopped = tetherquad::physics::run::run::<anyhow::Error>(s, record_every, |x| {
        csv::row(x, &mut out);
        Ok(())
    })
    .unwrap();
    assert!(stopped.is_none(), "{stopped:?}");
    csv::Table::parse(&out).unwrap()
}

/// The energy balance from a CSV alone: `E(t) − E(0) − ∫ Σ powers dt`
/// by the trapezoid over every row. Returns its largest gap (J), the work
/// the powers moved, `∫ Σ |P| dt` (J), and each power's `∫ |P| dt`.
pub fn energy_gap(t: &tetherquad::csv::Table, powers: &[&str]) -> (f64, f64, Vec<f64>) {
    let (time, e) = (t.column("t").unwrap(), t.column("energy").unwrap());
    let cols: Vec<usize> = powers.iter().map(|c| t.column(c).unwrap()).collect();
    let (mut work, mut worst) = (0.0, 0.0f64);
    let mut each = vec![0.0f64; cols.len()];
    for r in t.rows.windows(2) {
        let h = r[1][time] - r[0][time];
        for (k, &c) in cols.iter().enumerate() {
            work += 0.5 * (r[0][c] + r[1][c]) * h;
            each[k] += 0.5 * (r[0][c].abs() + r[1][c].abs()) * h;
        }
        worst = worst.max((r[1][e] - t.rows[0][e] - work).abs());
    }
    (worst, each.iter().sum(), each)
}

/// The k-th built-in scenario (0 = Fig. 2 … 3 = Fig. 5).
pub fn shipped(k: usize) -> Scenario {
    Scenario::from_toml(SHIPPED[k].1).unwrap()
}

/// Waits (up to 20 s) for a snapshot satisfying `pred`.
pub fn wait_for(p: &PhysicsThread, what: &str, pred: impl Fn(&Snapshot) -> bool) -> Box<Snapshot> {
    let start = Instant::now();
    loop {
        if let Some(s) = p.take_snapshot()
            && pred(&s)
        {
            return s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// ffprobe's width, height and counted frames of the first video stream of
/// `path`: ffprobe, not our code, reads the file.
pub fn probe(path: &std::path::Path) -> (u32, u32, u32) {
    let o = std::process::Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-select_streams",
            "v:0",
            "-count_frames",
            "-show_entries",
            "stream=width,height,nb_read_frames",
            "-of",
            "default=noprint_wrappers=1",
        ])
        .arg(path)
        .output()
        .expect("ffprobe comes with ffmpeg (apt-get install ffmpeg)");
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let field = |k: &str| -> u32 {
        text.lines()
            .find_map(|l| l.strip_prefix(&format!("{k}=")))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("ffprobe gave no {k} for {}: {text}", path.display()))
    };
    (field("width"), field("height"), field("nb_read_frames"))
}

/// Replaces the first line `key = …` inside `[table]` (removes it when
/// `value` is None); panics when there is none to replace.
pub fn with_key(text: &str, table: &str, key: &str, value: Option<&str>) -> String {
    let mut out = Vec::new();
    let mut in_table = false;
    let mut done = false;
    for line in text.lines() {
        if line.starts_with('[') {
            in_table = line.trim() == format!("[{table}]");
        }
        if in_table && !done && line.split('=').next().map(str::trim) == Some(key) {
            done = true;
            if let Some(v) = value {
                out.push(format!("{key} = {v}"));
            }
            continue;
        }
        out.push(line.to_string());
    }
    assert!(done, "{table}.{key} not in the base scenario");
    out.join("\n") + "\n"
}

/// One bad scenario file of `tests/data/bad-scenarios.toml`: its name, its
/// text and what its one-line error must name.
pub struct BadCase {
    pub what: String,
    pub text: String,
    pub needle: String,
}

/// The bad scenario files that the CLI's tests and the Python package's
/// share (`tests/data/bad-scenarios.toml`, edits of shipped scenarios).
pub fn bad_scenarios() -> Vec<BadCase> {
    let root = env!("CARGO_MANIFEST_DIR");
    let table: toml::Table =
        std::fs::read_to_string(format!("{root}/tests/data/bad-scenarios.toml"))
            .unwrap()
            .parse()
            .unwrap();
    let strs = |v: &toml::Value| -> Vec<String> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap().to_string())
            .collect()
    };
    table["case"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let base = c
                .get("base")
                .and_then(|b| b.as_str())
                .unwrap_or("fig2-taut-n1.toml");
            let mut text =
                std::fs::read_to_string(format!("{root}/assets/scenarios/{base}")).unwrap();
            for edit in c["edits"].as_array().unwrap() {
                let (op, args) = edit.as_table().unwrap().iter().next().unwrap();
                let a = strs(args);
                text = match op.as_str() {
                    "set" => with_key(&text, &a[0], &a[1], Some(&a[2])),
                    "unset" => with_key(&text, &a[0], &a[1], None),
                    "add" => {
                        let header = format!("[{}]\n", a[0]);
                        assert!(text.contains(&header), "no [{}] to add to", a[0]);
                        text.replacen(&header, &format!("{header}{}\n", a[1]), 1)
                    }
                    "append" => text + &a[0],
                    "replace" => {
                        assert!(text.contains(&a[0]), "nothing to replace: {:?}", a[0]);
                        text.replacen(&a[0], &a[1], 1)
                    }
                    "text" => a[0].clone(),
                    other => panic!("unknown edit {other}"),
                };
            }
            BadCase {
                what: c["what"].as_str().unwrap().into(),
                text,
                needle: c["needle"].as_str().unwrap().into(),
            }
        })
        .collect()
}
