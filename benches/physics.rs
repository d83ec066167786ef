//! Criterion benchmarks of the physics: one full-model RK4 step against n,
//! and one controller evaluation per mode. `cargo bench --bench physics`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;
use tetherquad::physics::controller::{
    Controller, ControllerConfig, FlexibleGains, Mode, ModelKind, OpenLoop, TautGains,
};
use tetherquad::physics::elastic::{Cable, Elastic, MassDistribution};
use tetherquad::physics::environment::{Anchor, AnchorHarmonic, Environment, Gusts, Wind};
use tetherquad::physics::hanging::hanging_directions;
use tetherquad::physics::model::Model;
use tetherquad::physics::sim::{Lanes, Simulation, WIDTH};
use tetherquad::physics::state::State;
use tetherquad::physics::winch::{Winch, WinchMode};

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
    // At the step the window would take (1 ms, or less where the chain
    // needs it): the cost of a step does not depend on it, a divergence does.
    let dt = tetherquad::physics::sim::stable_dt(&model, c.config()).min(1e-3);
    Simulation::new(model, c, s, dt)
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
    for n in [1usize, 5, 20, 100, 1000] {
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

/// SPEC §6's worst case for the step: 8 m/s of wind with Dryden gusts,
/// drag on every link (3 Gauss points each) and on the vehicle, and a
/// heaving anchor (apparent gravity for the plant and the controller).
fn windy(n: usize) -> Simulation {
    let mut s = sim(n, taut());
    let mean = Vector3::new(0.0, 8.0, 0.0);
    s.set_environment(Environment {
        air_density: 1.225,
        wind: Wind {
            mean,
            reference_height: 10.0,
            shear_exponent: 0.0,
            gusts: Some(Gusts::dryden(1.5, 50.0, &mean, mean.norm(), 7)),
        },
        tether_diameter: 0.004,
        tether_cd: 1.2,
        vehicle_drag_area: 0.02,
        anchor: Anchor {
            harmonics: vec![AnchorHarmonic {
                amplitude: Vector3::new(0.0, 0.0, 0.5),
                period: 8.0,
                phase: 0.0,
            }],
            ..Anchor::default()
        },
        ground: None,
    });
    s
}

/// The taut step with and without the environment, side by side.
fn environment(c: &mut Criterion) {
    let mut g = c.benchmark_group("rk4_step_environment");
    for n in [5usize, 100] {
        g.bench_with_input(BenchmarkId::new("taut_still", n), &n, |b, &n| {
            let s = sim(n, taut());
            checked(&format!("taut_still/{n}"), &s);
            bench_steps(b, s)
        });
        g.bench_with_input(
            BenchmarkId::new("taut_wind_drag_gusts_heave", n),
            &n,
            |b, &n| {
                let s = windy(n);
                checked(&format!("taut_wind_drag_gusts_heave/{n}"), &s);
                bench_steps(b, s)
            },
        );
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

/// `sim(n, mode)` on SPEC §8's elastic tether (a soft line, EA = 6e4 N,
/// c_A = 0.4 N s, so that its stable step stays usable at n = 100), with or
/// without a winch paying out at 0.2 m/s, at 0.9 of its stable step;
/// lumped masses or uniform segments.
fn elastic(n: usize, mode: Mode, winch: bool) -> Simulation {
    elastic_with(n, mode, winch, MassDistribution::Lumped)
}

fn elastic_with(n: usize, mode: Mode, winch: bool, mass: MassDistribution) -> Simulation {
    let mut s = sim(n, mode);
    let e = Elastic {
        axial_stiffness: 6e4,
        axial_damping: 0.4,
        mass,
    };
    let w = winch.then(|| Winch {
        mode: WinchMode::Speed(vec![(0.0, 0.2)]),
        max_speed: 3.0,
        max_acceleration: 5.0,
        min_length: 0.5,
        max_length: 100.0,
    });
    let tension = s.sample().link_tension;
    let (model, state) = (s.model.clone(), s.state.clone());
    s.set_cable(Cable::new(e, w, &model, &state, &tension));
    s.set_dt(0.9 * e.stable_dt(5.0 / n as f64, 0.06).min(1e-3));
    s
}

/// Runs a copy of an elastic `sim` for 2000 steps (its step is short); a
/// divergence fails the benchmark.
fn checked_steps(name: &str, sim: &Simulation) {
    let mut s = sim.clone();
    for _ in 0..2000 {
        if let Err(e) = s.step() {
            panic!("{name}: the setup diverges: {e}");
        }
    }
}

/// The rigid links against the elastic segments (and with a winch), the
/// same n, mode and machine, side by side: SPEC §8's cost of the cable.
fn tether_models(c: &mut Criterion) {
    let mut g = c.benchmark_group("rk4_step_tether_model");
    for n in [10usize, 100] {
        for (name, mode) in [("none", Mode::None), ("taut", taut())] {
            g.bench_with_input(BenchmarkId::new(format!("rigid_{name}"), n), &n, |b, &n| {
                let s = sim(n, mode);
                checked(&format!("rigid_{name}/{n}"), &s);
                bench_steps(b, s)
            });
            g.bench_with_input(
                BenchmarkId::new(format!("elastic_{name}"), n),
                &n,
                |b, &n| {
                    let s = elastic(n, mode, false);
                    checked_steps(&format!("elastic_{name}/{n}"), &s);
                    bench_steps(b, s)
                },
            );
        }
        g.bench_with_input(BenchmarkId::new("elastic_taut_winch", n), &n, |b, &n| {
            let s = elastic(n, taut(), true);
            checked_steps(&format!("elastic_taut_winch/{n}"), &s);
            bench_steps(b, s)
        });
        // Uniform segments: the tridiagonal solve at every evaluation.
        g.bench_with_input(BenchmarkId::new("uniform_taut", n), &n, |b, &n| {
            let s = elastic_with(n, taut(), false, MassDistribution::Uniform);
            checked_steps(&format!("uniform_taut/{n}"), &s);
            bench_steps(b, s)
        });
    }
    g.finish();
}

/// Issue 23's lanes: a lane group of free chains ([`WIDTH`]: four, eight
/// in a build for AVX-512) stepped together ([`Lanes`], one chain per SIMD
/// lane) against the same chains stepped one by one; one iteration is a
/// step of all of them either way. They differ in their starting shape,
/// so no lane repeats another's numbers. (The group's name is from when
/// there were always four.)
fn lanes(c: &mut Criterion) {
    let mut g = c.benchmark_group("rk4_step_four_chains");
    for n in [1usize, 5, 20, 100] {
        let start: Vec<Simulation> = (0..WIDTH)
            .map(|k| {
                let mut s = sim(n, Mode::None);
                for q in s.state.q.iter_mut() {
                    *q = Vector3::new(1.0, 0.2 + 0.1 * k as f64, -0.5).normalize();
                }
                s
            })
            .collect();
        for s in &start {
            checked(&format!("lane group/{n}"), s);
        }
        g.bench_with_input(BenchmarkId::new("one_by_one", n), &n, |b, _| {
            let mut sims = start.clone();
            let mut k = 0;
            b.iter(|| {
                if k == WINDOW {
                    sims = start.clone();
                    k = 0;
                }
                k += 1;
                for s in sims.iter_mut() {
                    if let Err(e) = s.step() {
                        panic!("the benchmark's run diverged: {e}");
                    }
                }
            });
        });
        g.bench_with_input(BenchmarkId::new("lanes", n), &n, |b, _| {
            let mut sims = start.clone();
            let mut lanes = Lanes::new(&sims).unwrap();
            let mut k = 0;
            b.iter(|| {
                if k == WINDOW {
                    sims = start.clone();
                    lanes = Lanes::new(&sims).unwrap();
                    k = 0;
                }
                k += 1;
                if let Some(e) = lanes.step(&mut sims).into_iter().flatten().next() {
                    panic!("the benchmark's run diverged: {e}");
                }
            });
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    steps,
    environment,
    controllers,
    tether_models,
    lanes
);
criterion_main!(benches);
