//! The physics thread's pacing against the wall clock, in a test binary of
//! its own: nothing else competes for the 2 cores while it measures.

mod common;
use common::{shipped, wait_for};

use std::time::{Duration, Instant};
use tetherquad::app::panel::SHIPPED;
use tetherquad::app::physics_thread::{PhysicsThread, Rate};

fn measured_rate(k: usize) -> f64 {
    let physics = PhysicsThread::spawn(shipped(k), Rate::Factor(1.0)).unwrap();
    let a = wait_for(&physics, "a first second", |s| s.sample.t > 0.5);
    let (t0, w0) = (a.sample.t, Instant::now());
    std::thread::sleep(Duration::from_secs(3));
    let b = wait_for(&physics, "a fresh snapshot", |_| true);
    let rate = (b.sample.t - t0) / w0.elapsed().as_secs_f64();
    assert!(b.error.is_none());
    rate
}

#[test]
fn physics_thread_keeps_real_time_at_1x() {
    for k in [0usize, 3] {
        let r = measured_rate(k);
        println!("{}: real-time factor {r:.4} at target 1×", SHIPPED[k].0);
        assert!((r - 1.0).abs() < 0.02, "{}: {r}", SHIPPED[k].0);
    }
}
