//! Helpers shared by the test binaries (each uses some of them).
#![allow(dead_code)]

use std::time::{Duration, Instant};
use tetherquad::app::panel::SHIPPED;
use tetherquad::app::physics_thread::{PhysicsThread, Snapshot};
use tetherquad::physics::scenario::Scenario;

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
