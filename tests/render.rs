//! Render tests on the software adapter: real pixels of real frames.

mod common;

use common::golden::{compare, compare_in, golden};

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
    sized(W, H)
}

/// A `w × h` software renderer with MSAA.
fn sized(w: u32, h: u32) -> Offscreen {
    Offscreen::new(OffscreenOptions {
        width: w,
        height: h,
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
        weight: 0.755 * 9.81,
        path: Vec::new(),
        target: None,
        tension_ref: 5.0,
        mode: "open-loop",
        reference: None,
        waypoints: Vec::new(),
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

fn frame_of(sample: &Sample, view: &ScenarioView, camera: Camera) -> (Frame, Scene) {
    frame_sized(sample, view, camera, W, H)
}

fn frame_sized(
    sample: &Sample,
    view: &ScenarioView,
    camera: Camera,
    w: u32,
    h: u32,
) -> (Frame, Scene) {
    let opts = ViewOptions::bare();
    let scene = view.scene(sample, &Trail::new(2), 0.0, &opts, camera);
    (sized(w, h).render(&scene, None).unwrap(), scene)
}

/// `scene` with nothing in it but its sky and ground, rendered.
fn background_of(scene: &Scene, w: u32, h: u32) -> Frame {
    let mut empty = Scene::empty(scene.up);
    empty.camera = scene.camera;
    empty.ground = scene.ground;
    empty.background = scene.background;
    sized(w, h).render(&empty, None).unwrap()
}

fn dist(a: [u8; 4], b: [u8; 3]) -> f32 {
    ((a[0] as f32 - b[0] as f32).powi(2)
        + (a[1] as f32 - b[1] as f32).powi(2)
        + (a[2] as f32 - b[2] as f32).powi(2))
    .sqrt()
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Whether `pixel` is `base` (an sRGB colour) lit by some shade: in linear
/// light `pixel = k base + s` with `k` in the shader's band [ambient, 1] and
/// a small white highlight `s`. Returns `(k, s, residual)` of the fit.
fn shade_fit(pixel: [u8; 4], base: [f32; 4]) -> (f32, f32, f32) {
    let p: Vec<f32> = (0..3)
        .map(|i| srgb_to_linear(pixel[i] as f32 / 255.0))
        .collect();
    let b: Vec<f32> = (0..3).map(|i| srgb_to_linear(base[i])).collect();
    // Least squares for p = k b + s·1.
    let (sb, sbb, sp, sbp) = (
        b.iter().sum::<f32>(),
        b.iter().map(|v| v * v).sum::<f32>(),
        p.iter().sum::<f32>(),
        b.iter().zip(&p).map(|(x, y)| x * y).sum::<f32>(),
    );
    let det = 3.0 * sbb - sb * sb;
    let k = (3.0 * sbp - sb * sp) / det;
    let s = (sp - k * sb) / 3.0;
    let res = (0..3)
        .map(|i| (p[i] - k * b[i] - s).abs())
        .fold(0.0, f32::max);
    (k, s, res)
}

/// Pixel positions worked out by hand, not with the renderer's matrix: a
/// level camera `d` in front of the vehicle and aimed at it puts the vehicle
/// at the image centre, and a point `Δ` straight below it at
/// `Δ f / d` pixels under the centre, `f = (H/2) / tan(fov/2)`. The tether
/// pixel there has the colour `tension_color` gives its link, shaded.
#[test]
fn hand_computed_pixels_show_vehicle_tether_colour_and_background() {
    let (w, h) = (400u32, 300u32);
    let (d, fov) = (8.0f32, 0.8f32);
    let (sample, view) = upright_sample(30.0);
    // Upright 3-link chain of 5 m: the vehicle at x = (0, 0, −5).
    assert!((sample.x - nalgebra::Vector3::new(0.0, 0.0, -5.0)).norm() < 1e-12);
    let vehicle = Vec3::new(0.0, 0.0, -5.0);
    let camera = Camera {
        eye: vehicle + Vec3::new(0.0, -d, 0.0),
        target: vehicle,
        up: UP,
        fov_y: fov,
    };
    let (frame, scene) = frame_sized(&sample, &view, camera, w, h);
    let f = (h as f32 / 2.0) / (fov / 2.0).tan();
    // The background (sky and ground) at a pixel: the same scene emptied.
    let empty = background_of(&scene, w, h);
    let bg_at = |x: u32, y: u32| {
        let p = empty.pixel(x, y);
        [p[0], p[1], p[2]]
    };
    let bg = bg_at(w / 2, (h as f32 / 2.0 + 2.5 * f / d) as u32);
    // The vehicle's centre: its light grey body.
    let pv = frame.pixel(w / 2, h / 2);
    assert!(
        pv[0] > 120 && pv[1] > 120 && pv[2] > 120,
        "vehicle pixel {pv:?} at the centre"
    );
    // Link 2's middle, 2.5 m below the vehicle: on the centre column.
    let y = (h as f32 / 2.0 + 2.5 * f / d) as u32;
    let pt = frame.pixel(w / 2, y);
    assert!(
        dist(pt, bg) > 60.0,
        "tether pixel {pt:?} at (200, {y}) is background"
    );
    let colour = tension_color(sample.link_tension[1], view.tension_ref);
    let (k, s, res) = shade_fit(pt, colour);
    assert!(
        res < 0.03 && (0.3..=1.05).contains(&k) && (-0.02..0.3).contains(&s),
        "pixel {pt:?} is not tension_color {colour:?} shaded: k = {k}, s = {s}, residual {res}"
    );
    // The fit tells colours apart: the slack colour does not fit there.
    let (_, _, res_blue) = shade_fit(pt, tension_color(-1.0, view.tension_ref));
    assert!(res_blue > 0.1, "the slack colour fits too ({res_blue})");
    // Half a metre to the side of the tether: background.
    let xs = w / 2 + (0.5 * f / d) as u32;
    let side = frame.pixel(xs, y);
    assert!(
        dist(side, bg_at(xs, y)) < 6.0,
        "{side:?} beside the tether vs background {:?}",
        bg_at(xs, y)
    );
    // Far from both: background.
    let far = frame.pixel(5, 5);
    assert!(
        dist(far, bg_at(5, 5)) < 6.0,
        "corner {far:?} vs background {:?}",
        bg_at(5, 5)
    );
}

#[test]
fn slack_and_taut_tethers_have_different_colors() {
    let (taut, view) = upright_sample(30.0);
    let (slack, _) = upright_sample(0.0);
    assert!(taut.link_tension[1] > 0.0 && slack.link_tension[1] < 0.0);
    let (ft, scene) = frame_of(&taut, &view, side_camera());
    let (fs, _) = frame_of(&slack, &view, side_camera());
    // The side camera looks level at z = −3.5 from 6 m: z = −2.5 is 1 m
    // below the centre, f/6 pixels lower.
    let f = (H as f32 / 2.0) / (scene.camera.fov_y / 2.0).tan();
    let (x, y) = (W / 2, (H as f32 / 2.0 + f / 6.0) as u32);
    let (a, b) = (ft.pixel(x, y), fs.pixel(x, y));
    assert!(
        dist(a, [b[0], b[1], b[2]]) > 60.0,
        "taut {a:?} vs slack {b:?}"
    );
    let (_, _, res) = shade_fit(b, tension_color(slack.link_tension[1], view.tension_ref));
    assert!(
        res < 0.03 && b[2] > b[0] && b[2] > b[1],
        "slack tether is blue: {b:?}"
    );
    // The scale itself: blue at T ≤ 0, green at T_d, amber at 2 T_d.
    let b = tension_color(-1.0, 5.0);
    assert!(b[2] > 2.0 * b[0] && b[2] > 2.0 * b[1], "{b:?}");
    let g = tension_color(5.0, 5.0);
    assert!(g[1] > g[0] && g[1] > g[2]);
    let r = tension_color(10.0, 5.0);
    assert!(r[0] > r[1] && r[1] > r[2] && r[0] > 1.5 * r[2], "{r:?}");
}

/// Relative luminance (Rec. 709, linear light) of an sRGB colour.
fn luminance(c: [f32; 4]) -> f32 {
    0.2126 * srgb_to_linear(c[0]) + 0.7152 * srgb_to_linear(c[1]) + 0.0722 * srgb_to_linear(c[2])
}

/// Printed in greyscale, the tension colours still order the tensions:
/// the luminance rises along the whole scale, by at least 0.008 from one
/// tenth of `T_ref` to the next, and the ends are far apart (0.54).
#[test]
fn the_tension_colours_stay_distinguishable_in_greyscale() {
    let t_ref = 10.0;
    let lum: Vec<f32> = (0..=20)
        .map(|k| luminance(tension_color(k as f64, t_ref)))
        .collect();
    for (k, w) in lum.windows(2).enumerate() {
        assert!(
            w[1] > w[0] + 0.008,
            "luminance {:.3} → {:.3} from T = {k} to {} N",
            w[0],
            w[1],
            k + 1
        );
    }
    assert!(lum[20] - lum[0] > 0.45, "{lum:?}");
    // The colours before the change (blue, green, red) failed here: red
    // was as dark as blue.
    let old_red = [1.00, 0.20, 0.15, 1.0];
    let old_blue = [0.20, 0.45, 1.00, 1.0];
    assert!((luminance(old_red) - luminance(old_blue)).abs() < 0.05);
}

/// A shipped scenario by file name.
fn shipped_scenario(name: &str) -> tetherquad::physics::scenario::Scenario {
    let path = format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    tetherquad::physics::scenario::Scenario::load(std::path::Path::new(&path)).unwrap()
}

/// The scene of `s` as a still: the default camera and view options, no
/// trail, rotors at rest.
fn still_scene(view: &ScenarioView, s: &Sample) -> Scene {
    view.scene(
        s,
        &Trail::new(2),
        0.0,
        &ViewOptions::default(),
        view.default_camera(),
    )
}

/// The overlay of [`still_scene`]'s frame.
fn still_overlay(view: &ScenarioView, s: &Sample) -> tetherquad::render::overlay::Overlay {
    view.overlay(s, &ViewOptions::default(), view.default_camera())
}

fn scenario_frames(name: &str, times: &[f64]) -> Vec<Frame> {
    let sc = shipped_scenario(name);
    let mut sim = tetherquad::physics::sim::Simulation::from_scenario(&sc).unwrap();
    let view = ScenarioView::new(&sc);
    let mut r = offscreen();
    let mut out = Vec::new();
    for &t in times {
        while sim.t < t - 1e-9 {
            sim.step().unwrap();
        }
        let s = sim.sample();
        out.push(
            r.render(&still_scene(&view, &s), Some(&still_overlay(&view, &s)))
                .unwrap(),
        );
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

#[test]
fn golden_frame_matches_within_tolerance() {
    let frames = scenario_frames("fig2-taut-n1.toml", &[1.0, 3.0]);
    let frame = &frames[0];
    let golden = golden("fig2_t1.png", frame);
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

/// Distance from pixel `p` to the segment `a`–`b` (pixels).
fn to_segment(p: (f32, f32), a: (f32, f32), b: (f32, f32)) -> f32 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = (dx * dx + dy * dy).max(1e-6);
    let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0);
    ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
}

/// Fig. 5 (n = 5, a sagging chain whose links are coloured by their
/// tension, joint balls, the overlay), with tight budgets where it matters:
/// on the tether and in the overlay's text.
#[test]
fn golden_fig5_frame_matches_on_the_tether_and_the_overlay() {
    let sc = shipped_scenario("fig5-flexible-n5.toml");
    let mut sim = Simulation::from_scenario(&sc).unwrap();
    while sim.t < 1.0 - 1e-9 {
        sim.step().unwrap();
    }
    let s = sim.sample();
    // Tensions along the chain differ: the frame shows several colours.
    let colours: Vec<_> = s
        .link_tension
        .iter()
        .map(|&t| tension_color(t, ScenarioView::new(&sc).tension_ref))
        .collect();
    assert!(
        colours.windows(2).any(|w| w[0] != w[1]),
        "{:?}",
        s.link_tension
    );
    let view = ScenarioView::new(&sc);
    let scene = still_scene(&view, &s);
    let (w, h) = (320u32, 240u32);
    let mut r = Offscreen::new(OffscreenOptions {
        width: w,
        height: h,
        prefer_software: true,
        msaa: tetherquad::render::gpu::Msaa::On,
    })
    .unwrap();
    let frame = r.render(&scene, Some(&still_overlay(&view, &s))).unwrap();
    let golden = golden("fig5_t1.png", &frame);
    assert_eq!((golden.width(), golden.height()), (w, h));
    // The tether: within 4 px of a projected link (the renderer's matrix
    // only picks the region; what is in it is compared with the golden).
    let vp = SceneRenderer::view_proj(&scene, w as f32 / h as f32);
    let px = |p: Vec3| {
        let c = vp * p.extend(1.0);
        let ndc = c.truncate() / c.w;
        (
            (ndc.x + 1.0) * 0.5 * w as f32,
            (1.0 - ndc.y) * 0.5 * h as f32,
        )
    };
    let segs: Vec<_> = scene.segments.iter().map(|g| (px(g.a), px(g.b))).collect();
    let on_tether = |x: u32, y: u32| {
        let p = (x as f32 + 0.5, y as f32 + 0.5);
        y > 70 && segs.iter().any(|&(a, b)| to_segment(p, a, b) < 4.0)
    };
    let (mean, bad, count) = compare_in(&golden, &frame, on_tether);
    assert!(count > 300, "only {count} tether pixels");
    assert!(
        mean < 1.0 && (bad as f64) < 0.005 * count as f64,
        "tether: mean error {mean:.2}, {bad} of {count} pixels off by > 48"
    );
    // The overlay's text box in the top-left corner.
    let (mean, bad, count) = compare_in(&golden, &frame, |x, y| x < 260 && y < 64);
    assert!(
        mean < 1.0 && (bad as f64) < 0.005 * count as f64,
        "overlay: mean error {mean:.2}, {bad} of {count} pixels off by > 48"
    );
    // And it can fail: the frame 1 s later differs on the tether.
    for _ in 0..1000 {
        sim.step().unwrap();
    }
    let s2 = sim.sample();
    let later = r
        .render(&still_scene(&view, &s2), Some(&still_overlay(&view, &s2)))
        .unwrap();
    let (mean2, bad2, count2) = compare_in(&golden, &later, on_tether);
    assert!(
        mean2 >= 1.0 || (bad2 as f64) >= 0.005 * count2 as f64,
        "t = 2 s passes as t = 1 s on the tether ({mean2:.2}, {bad2})"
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
        let opts = ViewOptions::bare();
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

/// `tetherquad render`'s frame k is the scenario at t = k/fps: rendered here
/// offscreen from a simulation stepped by hand, with the trail and rotor
/// angle the README describes (a trail point every 20 ms of simulated time;
/// rotors turning 3 rad/s per newton of thrust between frames).
#[test]
fn render_frame_k_is_the_scenario_at_k_over_fps() {
    let (w, h, fps) = (160u32, 120u32, 10.0);
    let dir = tempfile::tempdir().unwrap();
    let path = format!(
        "{}/assets/scenarios/fig3-taut-n5-T10.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_tetherquad"))
        .args([
            "render", &path, "--fps", "10", "--frames", "6", "--size", "160x120", "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let sc = shipped_scenario("fig3-taut-n5-T10.toml");
    let view = ScenarioView::new(&sc);
    let mut sim = Simulation::from_scenario(&sc).unwrap();
    // The same adapter choice and MSAA as the command (auto: none on software).
    let mut r = Offscreen::new(OffscreenOptions {
        width: w,
        height: h,
        prefer_software: false,
        msaa: tetherquad::render::gpu::Msaa::Auto,
    })
    .unwrap();
    let mut trail = Trail::new(600);
    let (mut rotor, mut t_prev) = (0.0f64, 0.0f64);
    let mut trail_t = 0.0;
    let mut first = None;
    for k in 0..6u32 {
        let t = k as f64 / fps;
        loop {
            if sim.t + 1e-9 >= trail_t {
                trail.push(tetherquad::view::v(
                    &sim.state.position(&sim.model.link_len),
                ));
                trail_t += 0.02;
            }
            if sim.t >= t - 1e-9 {
                break;
            }
            sim.step().unwrap();
        }
        let s = sim.sample();
        assert!((s.t - t).abs() < 1e-9);
        rotor += s.control.f.abs() * 3.0 * (t - t_prev);
        t_prev = t;
        let scene = view.scene(
            &s,
            &trail,
            rotor as f32,
            &ViewOptions::default(),
            view.default_camera_for(w as f32 / h as f32),
        );
        let expected = r
            .render(
                &scene,
                Some(&view.overlay(&s, &ViewOptions::default(), scene.camera)),
            )
            .unwrap();
        let file = dir.path().join(format!("frame_{k:05}.png"));
        let got = image::open(&file).unwrap().to_rgba8();
        let (mean, bad) = compare(&got, &expected);
        assert!(
            mean < 0.5 && bad < 20,
            "frame {k}: mean error {mean:.2}, {bad} pixels off by > 48"
        );
        if k == 0 {
            first = Some(expected);
        }
    }
    // The comparison can fail: frame 5 is not the scenario at t = 0.
    let last = image::open(dir.path().join("frame_00005.png"))
        .unwrap()
        .to_rgba8();
    let (mean, bad) = compare(&last, first.as_ref().unwrap());
    assert!(mean >= 0.5 || bad >= 20, "frame 5 passes as t = 0");
}

/// A live T_d change recolours the tether: after the T_d slider goes from
/// 5 N to 55 N and the run settles at T = T_d, the link is drawn green
/// (`tension_color(T_d, T_d)`), not the red of T = 11 T_ref that the
/// loaded file's T_d = 5 N would give. (T = T_d holds at the quadrotor; the
/// link's colour is its mid-length force, about 53.7 N: 2 % off green.)
#[test]
fn a_live_t_d_change_recolours_the_tether() {
    use egui_kittest::kittest::Queryable;
    use tetherquad::app::panel::{Action, Panel};
    use tetherquad::app::physics_thread::{PhysicsThread, Rate};
    use tetherquad::app::window::{ViewSync, dispatch};
    let sc = common::shipped(0);
    let physics = PhysicsThread::spawn(sc.clone(), Rate::Max).unwrap();
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(360.0, 1400.0))
        .build_ui_state(
            |ui, state: &mut (Panel, Vec<Action>)| {
                let a = state.0.ui(ui, None, 16.0);
                state.1.extend(a);
            },
            (Panel::new(&sc), Vec::new()),
        );
    h.run();
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "T_d, N")
        .set_value_accesskit(55.0);
    h.run();
    let actions = std::mem::take(&mut h.state_mut().1);
    dispatch(actions, &physics, |_| {}, || {});
    let s = common::wait_for(&physics, "T = T_d = 55 N", |s| {
        s.sample.control.tension_d == Some(55.0)
            && (s.sample.tension - 55.0).abs() < 1e-6
            && s.sample.t > 0.5
    });
    let mut view = ScenarioView::new(&sc);
    assert_eq!(view.tension_ref, 5.0, "the file's T_d");
    ViewSync::default().apply(&mut view, &s);
    // A camera 3 m from the link's middle, normal to the link.
    let mid = tetherquad::view::v(&(s.sample.x * 0.5));
    let q = tetherquad::view::v(&s.sample.q[0]);
    let side = q.cross(UP).normalize();
    let camera = Camera {
        eye: mid + side * 3.0,
        target: mid,
        up: UP,
        fov_y: 0.8,
    };
    let opts = ViewOptions::bare();
    let scene = view.scene(&s.sample, &Trail::new(2), 0.0, &opts, camera);
    let frame = offscreen().render(&scene, None).unwrap();
    let p = frame.pixel(W / 2, H / 2);
    let green = tension_color(55.0, 55.0);
    let (k, _, res) = shade_fit(p, green);
    assert!(
        res < 0.03 && (0.3..=1.05).contains(&k),
        "the tether at T = T_d is {p:?}, not green {green:?} shaded (k = {k}, residual {res})"
    );
    let (_, _, res_red) = shade_fit(p, tension_color(55.0, 5.0));
    assert!(res_red > 0.1, "red fits too ({res_red})");
}

/// The default camera shows the quadrotor where it starts and the whole
/// reach of the tether (the hemisphere of radius L above the pivot), with a
/// margin, for every shipped scenario, in a 16:9 picture and in the
/// window's 3D view between its two panels (0.78:1 at the default size).
#[test]
fn the_default_camera_shows_the_start_and_the_whole_reach() {
    let window = tetherquad::app::window::default_view_aspect((1280, 800));
    assert!((window - 620.0 / 800.0).abs() < 1e-6, "{window}");
    for (name, text) in tetherquad::app::panel::SHIPPED {
        let sc = tetherquad::physics::scenario::Scenario::from_toml(text).unwrap();
        let view = ScenarioView::new(&sc);
        let l = view.length as f32;
        for aspect in [16.0 / 9.0, 4.0 / 3.0, window, 0.5] {
            let mut scene = Scene::empty(UP);
            scene.camera = view.default_camera_for(aspect);
            let vp = SceneRenderer::view_proj(&scene, aspect);
            let ndc = |p: Vec3| {
                let c = vp * p.extend(1.0);
                assert!(c.w > 0.0, "{name}: {p:?} behind the camera");
                (c.truncate() / c.w).truncate()
            };
            let x0 = tetherquad::view::v(&sc.initial.position(&sc.model.link_len));
            let n = ndc(x0);
            assert!(
                n.x.abs() < 0.9 && n.y.abs() < 0.9,
                "{name}, aspect {aspect}: the quadrotor starts at {x0:?}, NDC {n:?}"
            );
            for k in 0..72 {
                for j in 0..=9 {
                    let az = k as f32 / 72.0 * std::f32::consts::TAU;
                    let el = j as f32 / 9.0 * std::f32::consts::FRAC_PI_2;
                    let p = Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), -el.sin()) * l;
                    let n = ndc(p);
                    assert!(
                        n.x.abs() < 0.97 && n.y.abs() < 0.97,
                        "{name}, aspect {aspect}: the reach at {p:?} is at NDC {n:?}"
                    );
                }
            }
        }
    }
    // The check can fail: the old camera (2.3 L from 0.5 L up) left Fig. 2's
    // start off the window's view.
    let sc =
        tetherquad::physics::scenario::Scenario::from_toml(tetherquad::app::panel::SHIPPED[0].1)
            .unwrap();
    let target = UP * 2.5;
    let mut scene = Scene::empty(UP);
    scene.camera = Camera {
        eye: target + Vec3::new(0.95, -1.35, -0.55).normalize() * 11.5,
        target,
        up: UP,
        fov_y: 0.8,
    };
    let c = SceneRenderer::view_proj(&scene, window)
        * tetherquad::view::v(&sc.initial.position(&sc.model.link_len)).extend(1.0);
    assert!((c.x / c.w).abs() > 1.0, "the old camera showed it");
}

/// The tension colour bar in an offscreen frame of 640 × 540 (1 point =
/// 1 pixel): at the right edge, 16 px in and 30 px down, 14 × 160 px, one
/// band per pixel row from 0 N (bottom) to 2 T_d = 20 N (top) for Fig. 3.
/// Row y holds band 189 − y, the tension (band + ½)/160 · 20 N, and the
/// colour of `tension_color` there: blue → green up to T_d, green → red
/// beyond.
#[test]
fn the_tension_colour_bar_shows_the_colour_map_with_its_scale() {
    let (w, h) = (640, 540);
    let mut r = Offscreen::new(OffscreenOptions {
        width: w,
        height: h,
        prefer_software: true,
        msaa: tetherquad::render::gpu::Msaa::Off,
    })
    .unwrap();
    let view = ScenarioView::new(&shipped_scenario("fig3-taut-n5-T10.toml"));
    assert_eq!(view.tension_ref, 10.0);
    let bar = view.tension_bar();
    assert_eq!(bar.colors.len(), 160);
    assert!(bar.labels.iter().any(|(f, t)| *f == 0.5 && t == "10.0 N"));
    assert!(
        bar.labels
            .iter()
            .any(|(f, t)| *f == 1.0 && t.contains("20.0 N"))
    );
    let overlay = tetherquad::render::overlay::Overlay {
        bar: Some(bar),
        ..Default::default()
    };
    let frame = r.render(&Scene::empty(UP), Some(&overlay)).unwrap();
    let x = w - 16 - 7;
    let byte = |c: f32| (c * 255.0) as u8;
    // By hand: the bottom band (0.0625 N) is blue, the band at 9.94 N
    // nearly green, the top band (19.94 N) nearly amber.
    let hand: [(u32, [f32; 3]); 3] = [
        (189, [0.16, 0.30, 0.85]),
        (110, [0.15, 0.75, 0.35]),
        (30, [1.00, 0.80, 0.32]),
    ];
    for (y, c) in hand {
        let p = frame.pixel(x, y);
        let want = [byte(c[0]), byte(c[1]), byte(c[2])];
        assert!(dist(p, want) < 8.0, "row {y}: {p:?} against {want:?}");
    }
    for y in [30, 31, 60, 100, 109, 110, 111, 150, 188, 189] {
        let tension = (189 - y) as f64 + 0.5;
        let c = tension_color(tension / 160.0 * 20.0, 10.0);
        let want = [byte(c[0]), byte(c[1]), byte(c[2])];
        let p = frame.pixel(x, y);
        assert!(dist(p, want) <= 2.0, "row {y}: {p:?} against {want:?}");
    }
    // Outside the bar: its dark frame, then the background.
    let bg = frame.pixel(w - 80, 300);
    assert!(dist(frame.pixel(x, 300), [bg[0], bg[1], bg[2]]) < 3.0);
}
