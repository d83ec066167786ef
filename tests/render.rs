//! Render tests on the software adapter: real pixels of real frames.

use glam::Vec3;
use tetherquad::physics::controller::{Controller, ControllerConfig, Mode, ModelKind, OpenLoop};
use tetherquad::physics::model::Model;
use tetherquad::physics::sim::{Sample, Simulation};
use tetherquad::physics::state::State;
use tetherquad::render::offscreen::{Frame, Offscreen, OffscreenOptions};
use tetherquad::render::renderer::SceneRenderer;
use tetherquad::render::scene::{Camera, Scene};
use tetherquad::view::{ScenarioView, Trail, UP, ViewOptions, tension_color};

const W: u32 = 200;
const H: u32 = 150;

fn offscreen() -> Offscreen {
    Offscreen::new(OffscreenOptions {
        width: W,
        height: H,
        prefer_software: true,
        msaa: tetherquad::render::gpu::Msaa::On,
    })
    .expect("a software adapter (mesa-vulkan-drivers or Mesa's EGL) must be installed")
}

/// An upright 3-link chain (q_i = −e3, R = I) under a constant thrust.
fn upright_sample(thrust_up: f64) -> (Sample, ScenarioView) {
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 3, 0.3, 5.0).unwrap();
    let s = State::upright(3);
    let config = ControllerConfig::new(
        Mode::OpenLoop(OpenLoop {
            thrust: nalgebra::Vector3::new(0.0, 0.0, -thrust_up),
            f: 0.0,
            moment: nalgebra::Vector3::zeros(),
        }),
        ModelKind::Simplified,
    );
    let controller = Controller::new(config, &model, &s).unwrap();
    let mut sim = Simulation::new(model, controller, s, 1e-3);
    let sample = sim.sample();
    let view = ScenarioView {
        length: 5.0,
        path: Vec::new(),
        target: None,
        tension_ref: 5.0,
        mode: "open-loop",
    };
    (sample, view)
}

/// A camera looking at the chain's middle from the side, level.
fn side_camera() -> Camera {
    let target = Vec3::new(0.0, 0.0, -3.5);
    Camera {
        eye: target + Vec3::new(0.0, -6.0, 0.0),
        target,
        up: UP,
        fov_y: 0.8,
    }
}

fn project(scene: &Scene, p: Vec3) -> (u32, u32) {
    let vp = SceneRenderer::view_proj(scene, W as f32 / H as f32);
    let c = vp * p.extend(1.0);
    let ndc = c.truncate() / c.w;
    let x = ((ndc.x + 1.0) * 0.5 * W as f32) as u32;
    let y = ((1.0 - ndc.y) * 0.5 * H as f32) as u32;
    (x.min(W - 1), y.min(H - 1))
}

fn frame_of(sample: &Sample, view: &ScenarioView, camera: Camera) -> (Frame, Scene) {
    let opts = ViewOptions {
        show_axes: false,
        show_path: false,
        show_trail: false,
        show_thrust: false,
    };
    let scene = view.scene(sample, &Trail::new(2), 0.0, &opts, camera);
    let mut r = offscreen();
    (r.render(&scene, None).unwrap(), scene)
}

fn dist(a: [u8; 4], b: [u8; 3]) -> f32 {
    ((a[0] as f32 - b[0] as f32).powi(2)
        + (a[1] as f32 - b[1] as f32).powi(2)
        + (a[2] as f32 - b[2] as f32).powi(2))
    .sqrt()
}

#[test]
fn known_pose_puts_vehicle_tether_and_background_where_expected() {
    let (sample, view) = upright_sample(30.0);
    let (frame, scene) = frame_of(&sample, &view, side_camera());
    let bg = [
        (scene.background[0] * 255.0) as u8,
        (scene.background[1] * 255.0) as u8,
        (scene.background[2] * 255.0) as u8,
    ];
    // The vehicle's centre: its light grey body.
    let (vx, vy) = project(&scene, Vec3::new(0.0, 0.0, -5.0));
    let pv = frame.pixel(vx, vy);
    assert!(
        pv[0] > 120 && pv[1] > 120 && pv[2] > 120,
        "vehicle pixel {pv:?} at ({vx},{vy})"
    );
    // The tether's midpoint: the link colour (a taut tether, T > 0: green-to-red, not blue).
    let (tx, ty) = project(&scene, Vec3::new(0.0, 0.0, -2.5));
    let pt = frame.pixel(tx, ty);
    assert!(dist(pt, bg) > 60.0, "tether pixel {pt:?} is background");
    assert!(
        pt[1] > pt[2] || pt[0] > pt[2],
        "taut tether should not be blue: {pt:?}"
    );
    // Far from both: background.
    let far = frame.pixel(5, 5);
    assert!(dist(far, bg) < 6.0, "corner {far:?} vs background {bg:?}");
}

#[test]
fn slack_and_taut_tethers_have_different_colors() {
    let (taut, view) = upright_sample(30.0);
    let (slack, _) = upright_sample(0.0);
    assert!(taut.link_tension[1] > 0.0 && slack.link_tension[1] < 0.0);
    let (ft, scene) = frame_of(&taut, &view, side_camera());
    let (fs, _) = frame_of(&slack, &view, side_camera());
    let (x, y) = project(&scene, Vec3::new(0.0, 0.0, -2.5));
    let (a, b) = (ft.pixel(x, y), fs.pixel(x, y));
    assert!(
        dist(a, [b[0], b[1], b[2]]) > 60.0,
        "taut {a:?} vs slack {b:?}"
    );
    assert!(b[2] > b[0] && b[2] > b[1], "slack tether is blue: {b:?}");
    // The scale itself: blue at T ≤ 0, green at T_d, red at 2 T_d.
    assert_eq!(tension_color(-1.0, 5.0)[2], 1.0);
    let g = tension_color(5.0, 5.0);
    assert!(g[1] > g[0] && g[1] > g[2]);
    let r = tension_color(10.0, 5.0);
    assert!(r[0] > r[1] && r[0] > r[2]);
}

fn scenario_frames(name: &str, times: &[f64]) -> Vec<Frame> {
    let path = format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    let sc = tetherquad::physics::scenario::Scenario::load(std::path::Path::new(&path)).unwrap();
    let mut sim = tetherquad::physics::sim::Simulation::from_scenario(&sc).unwrap();
    let view = ScenarioView::new(&sc);
    let mut r = offscreen();
    let mut out = Vec::new();
    for &t in times {
        while sim.t < t - 1e-9 {
            sim.step().unwrap();
        }
        let s = sim.sample();
        let scene = view.scene(
            &s,
            &Trail::new(2),
            0.0,
            &ViewOptions::default(),
            view.default_camera(),
        );
        out.push(r.render(&scene, Some(&view.overlay(&s))).unwrap());
    }
    out
}

#[test]
fn frames_differ_in_time_and_repeat_exactly() {
    let f = scenario_frames("fig2-taut-n1.toml", &[0.5, 0.5, 2.0]);
    let differing = |a: &Frame, b: &Frame| {
        a.rgba
            .chunks(4)
            .zip(b.rgba.chunks(4))
            .filter(|(p, q)| p != q)
            .count()
    };
    assert_eq!(
        differing(&f[0], &f[1]),
        0,
        "the same frame twice must be identical on one adapter"
    );
    let changed = differing(&f[0], &f[2]);
    assert!(
        changed > 200,
        "frames at t = 0.5 s and 2 s differ in only {changed} pixels"
    );
}

/// Mean per-pixel error (max over channels) and the count of pixels off by
/// more than 48 levels.
fn compare(golden: &image::RgbaImage, frame: &Frame) -> (f64, usize) {
    assert_eq!(
        (golden.width(), golden.height()),
        (frame.width, frame.height)
    );
    let mut sum = 0.0f64;
    let mut bad = 0usize;
    for (a, b) in golden.as_raw().chunks(4).zip(frame.rgba.chunks(4)) {
        let d = (0..3)
            .map(|k| (a[k] as f64 - b[k] as f64).abs())
            .fold(0.0, f64::max);
        sum += d;
        if d > 48.0 {
            bad += 1;
        }
    }
    (sum / (frame.width * frame.height) as f64, bad)
}

#[test]
fn golden_frame_matches_within_tolerance() {
    let frames = scenario_frames("fig2-taut-n1.toml", &[1.0, 3.0]);
    let frame = &frames[0];
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/fig2_t1.png");
    let update = std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1");
    if update || !path.exists() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        image::RgbaImage::from_raw(frame.width, frame.height, frame.rgba.clone())
            .unwrap()
            .save(&path)
            .unwrap();
        eprintln!(
            "golden image written to {} (it was {})",
            path.display(),
            if update {
                "updated: UPDATE_GOLDEN=1"
            } else {
                "missing"
            }
        );
        return;
    }
    let golden = image::open(&path).unwrap().to_rgba8();
    let n = (frame.width * frame.height) as f64;
    // Mean error threshold plus a failing-pixel budget (drivers differ in
    // rasterization and MSAA resolve; never byte equality).
    let (mean, bad) = compare(&golden, frame);
    assert!(
        mean < 0.8,
        "mean error {mean:.2} (rerun with UPDATE_GOLDEN=1 after an intended change)"
    );
    assert!(
        (bad as f64) < 0.003 * n,
        "{bad} pixels differ by > 48 levels"
    );
    // The comparison can fail: a later frame is outside the tolerance.
    let (mean2, bad2) = compare(&golden, &frames[1]);
    assert!(
        mean2 >= 0.8 || (bad2 as f64) >= 0.003 * n,
        "t = 3 s passes as t = 1 s ({mean2:.2}, {bad2})"
    );
}

/// Joint balls are wider than the rods, but at most a quarter of a link
/// long, and left out when that would not be wider than the rod: with many
/// short links they would hide the tension colours.
#[test]
fn joint_balls_never_hide_short_links() {
    for (n, expected) in [(3usize, 2usize), (5, 4), (20, 19), (100, 0)] {
        let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
        let s = State::upright(n);
        let config = ControllerConfig::new(Mode::None, ModelKind::Simplified);
        let controller = Controller::new(config, &model, &s).unwrap();
        let sample = Simulation::new(model, controller, s, 1e-3).sample();
        let (_, view) = upright_sample(0.0);
        let opts = ViewOptions {
            show_axes: false,
            show_path: false,
            show_trail: false,
            show_thrust: false,
        };
        let scene = view.scene(&sample, &Trail::new(2), 0.0, &opts, side_camera());
        let rod = scene.segments[0].radius;
        let joints: Vec<_> = scene
            .balls
            .iter()
            .filter(|b| b.center.length() > 1e-6)
            .collect();
        assert_eq!(joints.len(), expected, "n = {n}");
        for b in joints {
            assert!(
                b.radius > rod && b.radius <= 0.25 * 5.0 / n as f32 + 1e-6,
                "n = {n}"
            );
        }
    }
}
