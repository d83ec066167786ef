//! The benchmarks of `bench/before-after.sh`: the full-model RK4 step
//! (no controller, taut, flexible) at n = 5 and 100 and one controller
//! evaluation, as `benches/physics.rs` has them, on the API that this
//! checkout and the revisions before the exact attitude feedforward share,
//! so that the same file builds against both (the script copies it over
//! the old revision's `benches/physics.rs`). Keep it building against
//! `1c7599a`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;
use tetherquad::physics::controller::{
    Controller, ControllerConfig, FlexibleGains, Mode, ModelKind, OpenLoop, TautGains,
};
use tetherquad::physics::hanging::hanging_directions;
use tetherquad::physics::model::Model;
use tetherquad::physics::sim::Simulation;
use tetherquad::physics::state::State;

fn config(mode: Mode) -> ControllerConfig {
    ControllerConfig::new(mode, ModelKind::Full)
}

fn taut() -> Mode {
    Mode::Taut(TautGains::default())
}

fn flexible() -> Mode {
    Mode::Flexible(FlexibleGains::default())
}

/// A straight tether, tilted: every controller can hold it. (A zig-zag
/// start, used before, diverges within 0.05 s at n = 100 under the taut
/// controller, which the old benchmark hid by silently restarting.)
fn state(n: usize) -> State {
    let mut s = State::upright(n);
    for q in s.q.iter_mut() {
        *q = Vector3::new(1.0, 0.2, -0.5).normalize();
    }
    s
}

fn sim(n: usize, mode: Mode) -> Simulation {
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let mut s = state(n);
    if let Mode::Flexible(_) = mode {
        // Output-feedback linearization needs a sagging chain (𝓑 loses rank
        // on a straight one): Fig. 5's hanging start.
        s.q = hanging_directions(&model, &Vector3::new(2.46, 0.0, -0.43)).unwrap();
    }
    let c = Controller::new(config(mode), &model, &s).unwrap();
    // 1 ms, 0.1 ms for the long chain, whose free whip diverges at 1 ms
    // within the 2 s checked: `physics::sim::stable_dt`, which chooses
    // the step today, is newer than the revisions this file is built
    // against. The cost of a step does not depend on it.
    Simulation::new(model, c, s, if n >= 100 { 1e-4 } else { 1e-3 })
}

/// Simulated steps between restarts from the initial state: the free chain
/// whips and, at a coarse step, diverges after some seconds; the window
/// stays well inside the time it runs cleanly.
const WINDOW: u32 = 200;

/// Simulated time every setup must run without diverging before it is
/// timed (also in `cargo test --all-targets`, which runs each benchmark
/// once: CI checks the setups, not only that they compile).
const CHECKED: f64 = 2.0;

/// Runs a copy of `sim` for [`CHECKED`] seconds; a divergence fails the
/// benchmark with the setup's name and the time.
fn checked(name: &str, sim: &Simulation) {
    let mut s = sim.clone();
    while s.t < CHECKED - 1e-9 {
        if let Err(e) = s.step() {
            panic!("{name}: the setup diverges within {CHECKED} s: {e}");
        }
    }
    let q_ok = s.state.q.iter().all(|q| (q.norm() - 1.0).abs() < 1e-9);
    assert!(q_ok, "{name}: the links left the sphere");
}

/// Times `sim.step()`. A diverged step fails the benchmark: a run that only
/// measured how fast NaN propagates would be a lie.
fn bench_steps(b: &mut criterion::Bencher, sim: Simulation) {
    let start = sim.clone();
    let mut s = sim;
    let mut k = 0;
    b.iter(|| {
        if k == WINDOW {
            s = start.clone();
            k = 0;
        }
        k += 1;
        if let Err(e) = s.step() {
            panic!("the benchmark's run diverged: {e}");
        }
    });
}

fn steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("rk4_step_full_model");
    for n in [5usize, 100] {
        g.bench_with_input(BenchmarkId::new("none", n), &n, |b, &n| {
            let s = sim(n, Mode::None);
            checked(&format!("none/{n}"), &s);
            bench_steps(b, s)
        });
        if n <= 100 {
            g.bench_with_input(BenchmarkId::new("taut", n), &n, |b, &n| {
                let s = sim(n, taut());
                checked(&format!("taut/{n}"), &s);
                bench_steps(b, s)
            });
        }
        if (5..=100).contains(&n) {
            g.bench_with_input(BenchmarkId::new("flexible", n), &n, |b, &n| {
                let s = sim(n, flexible());
                checked(&format!("flexible/{n}"), &s);
                bench_steps(b, s)
            });
        }
    }
    g.finish();
}

fn controllers(c: &mut Criterion) {
    let mut g = c.benchmark_group("controller_eval_full_model");
    let n = 5;
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let s = state(n);
    let open = Mode::OpenLoop(OpenLoop {
        thrust: Vector3::new(0.0, 0.0, -10.0),
        f: 10.0,
        moment: Vector3::zeros(),
    });
    for (name, mode) in [
        ("taut", taut()),
        ("flexible", flexible()),
        ("open-loop", open),
        ("none", Mode::None),
    ] {
        let mut ctrl = Controller::new(config(mode), &model, &s).unwrap();
        g.bench_function(BenchmarkId::new(name, n), |b| {
            b.iter(|| black_box(ctrl.evaluate(&model, black_box(1.0), &s)))
        });
    }
    g.finish();
}

criterion_group!(benches, steps, controllers);
criterion_main!(benches);
