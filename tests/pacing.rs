//! The physics thread's pacing against the wall clock, in a test binary of
//! its own: nothing else competes for the 2 cores while it measures.

mod common;
use common::{shipped, wait_for};

use std::time::{Duration, Instant};
use tetherquad::app::panel::SHIPPED;
use tetherquad::app::physics_thread::{PhysicsThread, Rate};

/// CPU seconds this process has used (all threads), from /proc (Linux).
fn process_cpu() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").expect("Linux's /proc");
    let rest: Vec<&str> = stat
        .rsplit_once(')')
        .unwrap()
        .1
        .split_whitespace()
        .collect();
    // After the name: state is field 3, utime 14, stime 15, in clock ticks
    // (100 a second on Linux).
    let ticks: f64 = rest[11].parse::<f64>().unwrap() + rest[12].parse::<f64>().unwrap();
    ticks / 100.0
}

/// Over 3 s of wall time at 1×: the simulated time advanced, and the CPU
/// time the process used.
fn measured(k: usize) -> (f64, f64) {
    let physics = PhysicsThread::spawn(shipped(k), Rate::Factor(1.0)).unwrap();
    let a = wait_for(&physics, "a first second", |s| s.sample.t > 0.5);
    let (t0, w0, c0) = (a.sample.t, Instant::now(), process_cpu());
    std::thread::sleep(Duration::from_secs(3));
    let b = wait_for(&physics, "a fresh snapshot", |_| true);
    let (wall, cpu) = (w0.elapsed().as_secs_f64(), process_cpu() - c0);
    assert!(b.error.is_none());
    ((b.sample.t - t0) / wall, cpu / wall)
}

/// At 1× the thread never runs ahead of the wall clock (a loaded machine
/// can only slow it, so this cannot flake), it sleeps between steps rather
/// than spinning (its CPU share is what the steps cost, far below a core,
/// which load does not raise either), and it is not stalled.
#[test]
fn physics_thread_keeps_real_time_at_1x() {
    for k in [0usize, 3] {
        let (rate, cpu) = measured(k);
        println!(
            "{}: real-time factor {rate:.4} at target 1×, {:.1} % of a core",
            SHIPPED[k].0,
            100.0 * cpu
        );
        assert!(rate < 1.01, "{}: ahead of the clock: {rate}", SHIPPED[k].0);
        assert!(
            cpu < 0.3,
            "{}: {:.0} % of a core: a busy wait?",
            SHIPPED[k].0,
            100.0 * cpu
        );
        assert!(rate > 0.5, "{}: stalled at {rate}", SHIPPED[k].0);
    }
}
