//! Helpers shared by the tests that drive the physics thread.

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
