//! The command line's contract (SPEC §3, §4): bad input gives exit ≠ 0, one
//! line naming the file, the key and the reason, and no output file.
//!
//! One binary, its tests by command: bad input and interruptions, simulate and
//! summary, render, sweep, and what the README promises.

#[path = "../common/mod.rs"]
mod common;

mod bad_input;
mod readme;
mod render;
mod simulate_and_summary;
mod sweep;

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

fn run(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(BIN).args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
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
