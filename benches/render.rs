//! Offscreen render + readback, without and with PNG encoding, on whatever
//! adapter `pick_adapter` chooses (the software one on CI machines).
//! `cargo bench --bench render`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::path::Path;
use tetherquad::physics::scenario::Scenario;
use tetherquad::render::offscreen::{Offscreen, OffscreenOptions};
use tetherquad::view::{ScenarioView, Trail, ViewOptions};

fn render(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/fig3-taut-n5-T10.toml");
    let sc = Scenario::load(&path).unwrap();
    let mut sim = tetherquad::physics::sim::Simulation::from_scenario(&sc).unwrap();
    for _ in 0..1500 {
        sim.step().unwrap();
    }
    let sample = sim.sample();
    let view = ScenarioView::new(&sc);
    let mut trail = Trail::new(600);
    for k in 0..600 {
        trail.push(glam::Vec3::new(
            5.0 * (k as f32 * 0.01).cos(),
            5.0 * (k as f32 * 0.01).sin(),
            -2.0,
        ));
    }
    let scene = view.scene(
        &sample,
        &trail,
        0.3,
        &ViewOptions::default(),
        view.default_camera(),
    );
    let overlay = view.overlay(&sample, &ViewOptions::default(), view.default_camera());
    let mut g = c.benchmark_group("offscreen");
    g.sample_size(10);
    for (w, h) in [(1280u32, 720u32), (640, 360)] {
        // What each part costs: without MSAA, without the egui overlay.
        let mut plain = Offscreen::new(OffscreenOptions {
            width: w,
            height: h,
            prefer_software: false,
            msaa: tetherquad::render::gpu::Msaa::Off,
        })
        .unwrap();
        g.bench_function(format!("no-msaa render+readback {w}x{h}"), |b| {
            b.iter(|| plain.render(&scene, Some(&overlay)).unwrap())
        });
        g.bench_function(format!("no-msaa no-overlay render+readback {w}x{h}"), |b| {
            b.iter(|| plain.render(&scene, None).unwrap())
        });
        let mut r = Offscreen::new(OffscreenOptions {
            width: w,
            height: h,
            prefer_software: false,
            msaa: tetherquad::render::gpu::Msaa::On,
        })
        .unwrap();
        eprintln!("adapter: {} (MSAA {}×)", r.adapter_info(), r.samples());
        g.bench_function(format!("render+readback {w}x{h}"), |b| {
            b.iter(|| r.render(&scene, Some(&overlay)).unwrap())
        });
        g.bench_function(format!("no-overlay render+readback {w}x{h}"), |b| {
            b.iter(|| r.render(&scene, None).unwrap())
        });
        g.bench_function(format!("render+readback+png {w}x{h}"), |b| {
            b.iter(|| {
                tetherquad::io::encode_png(&r.render(&scene, Some(&overlay)).unwrap()).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, render);
criterion_main!(benches);
