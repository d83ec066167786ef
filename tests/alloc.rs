//! No heap allocation inside a physics step (a counting allocator).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Counts only on the test's own thread: the harness's threads allocate
    /// too (e.g. its "running for over 60 seconds" notice on a loaded machine).
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn physics_steps_do_not_allocate() {
    for name in [
        "fig2-taut-n1.toml",
        "fig3-taut-n5-T10.toml",
        "fig5-flexible-n5.toml",
    ] {
        let path = format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
        let sc =
            tetherquad::physics::scenario::Scenario::load(std::path::Path::new(&path)).unwrap();
        let mut sim = tetherquad::physics::sim::Simulation::from_scenario(&sc).unwrap();
        sim.step().unwrap();
        // Across the flexible controller's switch at 3 s too.
        let before = ALLOCS.load(Ordering::SeqCst);
        COUNTING.with(|c| c.set(true));
        for _ in 0..3500 {
            sim.step().unwrap();
        }
        COUNTING.with(|c| c.set(false));
        let after = ALLOCS.load(Ordering::SeqCst);
        assert_eq!(
            after - before,
            0,
            "{name}: {} allocations in 3500 steps",
            after - before
        );
    }
}
