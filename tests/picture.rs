//! The picture's cues (SPEC §10), on the software adapter: shadows where
//! the hand-projected chain falls on the ground, the vehicle's scale, the
//! axes gizmo, the scale bar, anti-aliased lines, and golden frames of
//! Fig. 3 and of the ship. Positions are projected by hand (a pinhole
//! camera built here), not with the renderer's matrix.

mod common;

use common::golden::{compare, golden};
use glam::{Vec2, Vec3};
use tetherquad::physics::sim::{Sample, Simulation};
use tetherquad::render::offscreen::{Frame, Offscreen, OffscreenOptions};
use tetherquad::render::overlay::{GIZMO_MARGIN, Gizmo, Overlay};
use tetherquad::render::scene::{Camera, Scene, Segment};
use tetherquad::view::{ScenarioView, Trail, UP, ViewOptions, foot, scale_bar, scale_bar_length};

fn offscreen(w: u32, h: u32, msaa: tetherquad::render::gpu::Msaa) -> Offscreen {
    Offscreen::new(OffscreenOptions {
        width: w,
        height: h,
        prefer_software: true,
        msaa,
    })
    .expect("a software adapter (mesa-vulkan-drivers or Mesa's EGL) must be installed")
}

/// Where a pinhole camera puts `p` in a `w × h` picture (pixels from the
/// top-left corner): the camera's right, up and forward axes from its eye,
/// target and up, and `f = (h/2) / tan(fov/2)`.
fn by_hand(c: &Camera, p: Vec3, w: u32, h: u32) -> Vec2 {
    let fwd = (c.target - c.eye).normalize();
    let right = fwd.cross(c.up).normalize();
    let up = right.cross(fwd);
    let d = p - c.eye;
    let (x, y, z) = (d.dot(right), d.dot(up), d.dot(fwd));
    let f = 0.5 * h as f32 / (0.5 * c.fov_y).tan();
    Vec2::new(0.5 * w as f32 + f * x / z, 0.5 * h as f32 - f * y / z)
}

fn to_segment(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-9)).clamp(0.0, 1.0);
    (p - a - ab * t).length()
}

fn shipped(name: &str) -> tetherquad::physics::scenario::Scenario {
    let path = format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    tetherquad::physics::scenario::Scenario::load(std::path::Path::new(&path)).unwrap()
}

fn sample_at(name: &str, t: f64) -> (Sample, ScenarioView) {
    let sc = shipped(name);
    let mut sim = Simulation::from_scenario(&sc).unwrap();
    while sim.t < t - 1e-9 {
        sim.step().unwrap();
    }
    (sim.sample(), ScenarioView::new(&sc))
}

fn level(p: [u8; 4]) -> i32 {
    p[0] as i32 + p[1] as i32 + p[2] as i32
}

/// Fig. 3 at 1.5 s (the tether leans away from the anchor) seen from
/// above: with shadows, the frame differs from the one without only where
/// the chain and the vehicle, flattened straight down onto the ground,
/// land (within 3 px of a hand-projected link or of the vehicle's
/// footprint), or on the drop line from the vehicle to its shadow; on the
/// flattened links, away from the drop line, it is darker.
#[test]
fn shadows_darken_the_ground_below_the_chain_and_nothing_else() {
    let (w, h) = (480u32, 360u32);
    let (s, view) = sample_at("fig3-taut-n5-T10.toml", 1.5);
    let camera = Camera {
        eye: Vec3::new(4.0, -7.0, -9.0),
        target: Vec3::new(0.0, 0.0, -1.0),
        up: UP,
        fov_y: 0.8,
    };
    let plain = ViewOptions {
        vehicle_scale: 3.0,
        ..ViewOptions::bare()
    };
    let shadowed = ViewOptions {
        shadows: true,
        ..plain.clone()
    };
    let mut r = offscreen(w, h, tetherquad::render::gpu::Msaa::Off);
    let scene0 = view.scene(&s, &Trail::new(2), 0.0, &plain, camera);
    let scene1 = view.scene(&s, &Trail::new(2), 0.0, &shadowed, camera);
    assert!(scene1.shadows && !scene0.shadows);
    let (f0, f1) = (
        r.render(&scene0, None).unwrap(),
        r.render(&scene1, None).unwrap(),
    );
    let px = |p: Vec3| by_hand(&camera, p, w, h);
    let links: Vec<(Vec2, Vec2, f32)> = scene0
        .segments
        .iter()
        .map(|g| {
            let (a, b) = (px(foot(g.a)), px(foot(g.b)));
            // The rod's half width on screen, at least the renderer's floor.
            let dist = (foot(g.a) - camera.eye).length();
            let half = (g.radius * 0.5 * h as f32 / 0.4f32.tan() / dist).max(0.8);
            (a, b, half)
        })
        .collect();
    let v = scene0.vehicle.unwrap();
    let x = v.position;
    let vehicle_foot = px(foot(x));
    let reach = {
        // The footprint's radius on screen: the arm plus the rotor disc.
        let edge = px(foot(x) + Vec3::X * (v.arm_length * 1.45));
        (edge - vehicle_foot)
            .length()
            .max((px(foot(x) + Vec3::Y * (v.arm_length * 1.45)) - vehicle_foot).length())
    };
    let drop = (px(x), vehicle_foot);
    let (mut changed, mut darker, mut on_links) = (0, 0, 0);
    for yy in 0..h {
        for xx in 0..w {
            let (a, b) = (f0.pixel(xx, yy), f1.pixel(xx, yy));
            if (0..3).all(|k| (a[k] as i32 - b[k] as i32).abs() <= 3) {
                continue;
            }
            changed += 1;
            let p = Vec2::new(xx as f32 + 0.5, yy as f32 + 0.5);
            let near_link = links
                .iter()
                .any(|&(la, lb, half)| to_segment(p, la, lb) < half + 3.0);
            let near_vehicle = (p - vehicle_foot).length() < reach + 3.0;
            let near_drop = to_segment(p, drop.0, drop.1) < 3.0;
            assert!(
                near_link || near_vehicle || near_drop,
                "pixel ({xx}, {yy}) changed ({a:?} → {b:?}) away from every shadow"
            );
            if near_link && !near_drop && !near_vehicle {
                on_links += 1;
                darker += usize::from(level(b) < level(a));
            }
        }
    }
    assert!(changed > 150, "only {changed} pixels show a shadow");
    assert!(on_links > 60, "only {on_links} pixels of link shadows");
    assert_eq!(darker, on_links, "shadow pixels that are not darker");
}

/// The vehicle alone in the frame, seen from straight above: at
/// `vehicle_scale = 3` its footprint (pixels off the background) is 9 ±
/// 20 % times that at 1, centred on the same pixel.
#[test]
fn vehicle_scale_three_covers_nine_times_the_pixels_around_the_same_centre() {
    let (w, h) = (400u32, 300u32);
    let (s, view) = sample_at("fig3-taut-n5-T10.toml", 0.0);
    let x = tetherquad::view::v(&s.x);
    // Straight above the vehicle (R = I at the start: b3 points down), so
    // the rotors, which sit above the arms, do not shift the centroid.
    assert!((s.r - nalgebra::Matrix3::identity()).norm() < 1e-12);
    let camera = Camera {
        eye: x + UP * 2.6,
        target: x,
        up: Vec3::X,
        fov_y: 0.8,
    };
    let mut r = offscreen(w, h, tetherquad::render::gpu::Msaa::Off);
    let mut empty = Scene::empty(UP);
    empty.camera = camera;
    let bg = r.render(&empty, None).unwrap();
    let footprint = |scale: f32, r: &mut Offscreen| {
        let opts = ViewOptions {
            vehicle_scale: scale,
            ..ViewOptions::bare()
        };
        let full = view.scene(&s, &Trail::new(2), 0.0, &opts, camera);
        let mut only = empty.clone();
        only.vehicle = full.vehicle;
        let f = r.render(&only, None).unwrap();
        let (mut n, mut sum) = (0usize, Vec2::ZERO);
        for yy in 0..h {
            for xx in 0..w {
                let (a, b) = (f.pixel(xx, yy), bg.pixel(xx, yy));
                if (0..3).any(|k| (a[k] as i32 - b[k] as i32).abs() > 12) {
                    n += 1;
                    sum += Vec2::new(xx as f32, yy as f32);
                }
            }
        }
        (n, sum / n.max(1) as f32)
    };
    let (n1, c1) = footprint(1.0, &mut r);
    let (n3, c3) = footprint(3.0, &mut r);
    let ratio = n3 as f32 / n1 as f32;
    assert!(n1 > 150, "the true-size vehicle covers {n1} pixels");
    assert!((7.2..=10.8).contains(&ratio), "{n3} / {n1} = {ratio}");
    // Both centred where the vehicle's centre projects.
    let centre = by_hand(&camera, x, w, h);
    assert!((c1 - centre).length() < 1.5, "{c1} vs {centre}");
    assert!((c3 - c1).length() < 1.5, "{c3} vs {c1}");
    // The frame says so: "vehicle ×3" in the overlay, nothing at 1.
    let lines = |k: f32| {
        let opts = ViewOptions {
            vehicle_scale: k,
            ..ViewOptions::default()
        };
        view.overlay(&s, &opts, camera).lines
    };
    assert!(lines(3.0).iter().any(|(t, _)| t == "vehicle ×3"));
    assert!(!lines(1.0).iter().any(|(t, _)| t.contains("vehicle")));
}

/// Pixels of the gizmo's colour `c` (within 40 levels) in the bottom-left
/// corner: their centroid relative to the gizmo's centre, y down.
fn gizmo_arm(f: &Frame, c: [f32; 4]) -> Vec2 {
    let want = c.map(|x| (x * 255.0) as i32);
    let centre = Vec2::new(GIZMO_MARGIN, f.height as f32 - GIZMO_MARGIN);
    let (mut n, mut sum) = (0, Vec2::ZERO);
    for y in f.height - 100..f.height {
        for x in 0..100 {
            let p = f.pixel(x, y);
            if (0..3).all(|k| (p[k] as i32 - want[k]).abs() < 40) {
                n += 1;
                sum += Vec2::new(x as f32 + 0.5, y as f32 + 0.5) - centre;
            }
        }
    }
    assert!(n > 20, "{n} pixels of {c:?}");
    sum / n as f32
}

/// For a known camera, the gizmo's e1 arrow (and its "up" arrow) point
/// where e1 (−e3) lands when projected by hand: the camera's right and up
/// components, within 6°.
#[test]
fn the_gizmo_arrows_point_where_the_axes_project() {
    let (w, h) = (720u32, 540u32); // 1 point = 1 pixel
    let camera = Camera {
        eye: Vec3::new(6.0, -8.0, -5.0),
        target: Vec3::ZERO,
        up: UP,
        fov_y: 0.8,
    };
    let mut scene = Scene::empty(UP);
    scene.camera = camera;
    let gizmo = Gizmo::world(UP);
    let overlay = Overlay {
        gizmo: Some(gizmo.clone()),
        camera: Some(camera),
        ..Default::default()
    };
    let f = offscreen(w, h, tetherquad::render::gpu::Msaa::Off)
        .render(&scene, Some(&overlay))
        .unwrap();
    let fwd = (camera.target - camera.eye).normalize();
    let right = fwd.cross(camera.up).normalize();
    let up = right.cross(fwd);
    for (axis, _, color) in gizmo.axes.iter().filter(|a| a.1 != "e2") {
        let hand = Vec2::new(axis.dot(right), -axis.dot(up)).normalize();
        let got = gizmo_arm(&f, *color).normalize();
        let angle = hand.dot(got).clamp(-1.0, 1.0).acos().to_degrees();
        assert!(
            angle < 6.0,
            "{axis}: {got} against {hand} by hand ({angle:.1}°)"
        );
    }
    // And it can fail: e1 is not where e2 projects.
    let e2 = Vec2::new(Vec3::Y.dot(right), -Vec3::Y.dot(up)).normalize();
    let e1 = gizmo_arm(&f, gizmo.axes[0].2).normalize();
    assert!(e1.dot(e2) < 0.9, "e1 {e1} and e2 {e2} are told apart");
}

/// The scale bar of a 5 m tether is 1 m long on the ground; in the frame
/// its bright pixels span the hand-projected length of that metre along
/// the bar (± 2 px, the anti-aliased caps), ticks included.
#[test]
fn the_scale_bar_spans_its_metres_in_pixels() {
    assert_eq!(scale_bar_length(5.0), 1.0);
    assert_eq!(scale_bar_length(100.0), 20.0);
    assert_eq!(scale_bar_length(0.5), 0.1);
    assert_eq!(scale_bar_length(20.0), 5.0);
    let (w, h) = (480u32, 360u32);
    let (s, view) = sample_at("fig3-taut-n5-T10.toml", 0.0);
    let camera = Camera {
        eye: Vec3::new(1.5, -9.0, -6.0),
        target: Vec3::new(1.5, -4.0, 0.0),
        up: UP,
        fov_y: 0.8,
    };
    let opts = ViewOptions {
        scale_bar: true,
        ..ViewOptions::bare()
    };
    let mut scene = view.scene(&s, &Trail::new(2), 0.0, &opts, camera);
    // The bar alone: no ground (its grid is bright too), no tether.
    scene.ground = None;
    scene.segments.clear();
    scene.balls.clear();
    scene.vehicle = None;
    let f = offscreen(w, h, tetherquad::render::gpu::Msaa::Off)
        .render(&scene, None)
        .unwrap();
    let (a, b, label) = scale_bar(5.0);
    assert_eq!(label, "1 m");
    let (pa, pb) = (by_hand(&camera, a, w, h), by_hand(&camera, b, w, h));
    let dir = (pb - pa).normalize();
    let (mut lo, mut hi, mut n) = (f32::MAX, f32::MIN, 0);
    for y in 0..h {
        for x in 0..w {
            let p = f.pixel(x, y);
            if p[0] > 150 && p[1] > 150 && p[2] > 150 {
                let t = (Vec2::new(x as f32 + 0.5, y as f32 + 0.5) - pa).dot(dir);
                lo = lo.min(t);
                hi = hi.max(t);
                n += 1;
            }
        }
    }
    let hand = (pb - pa).length();
    assert!(n > 40 && hand > 40.0, "{n} bar pixels, {hand} px by hand");
    assert!(
        lo.abs() < 2.5,
        "the bar starts {lo} px from its hand-projected end"
    );
    assert!(
        (hi - lo - hand).abs() < 3.0,
        "bar {:.1} px long against {hand:.1} px by hand",
        hi - lo
    );
}

/// A thin rod at a shallow angle, without MSAA (as on lavapipe): along
/// it, the edge pixels take intermediate intensities, not only the
/// background and the full colour.
#[test]
fn a_shallow_tether_line_has_anti_aliased_edges_without_msaa() {
    let (w, h) = (320u32, 240u32);
    let mut scene = Scene::empty(UP);
    scene.camera = Camera {
        eye: Vec3::new(0.0, -10.0, 0.0),
        target: Vec3::ZERO,
        up: UP,
        fov_y: 0.8,
    };
    scene.background = [0.0, 0.0, 0.0, 1.0];
    // From left to right, rising 0.4 m over 6 m: about 1 px in 9.
    scene.segments.push(Segment {
        a: Vec3::new(-3.0, 0.0, 0.2),
        b: Vec3::new(3.0, 0.0, -0.2),
        radius: 0.004,
        color: [1.0, 1.0, 1.0, 1.0],
    });
    let mut r = offscreen(w, h, tetherquad::render::gpu::Msaa::Off);
    assert_eq!(r.samples(), 1);
    let f = r.render(&scene, None).unwrap();
    let bg = r
        .render(
            &Scene {
                segments: Vec::new(),
                ..scene.clone()
            },
            None,
        )
        .unwrap();
    let (mut columns, mut partial, mut full) = (0, 0, 0);
    for x in 70..250 {
        // Intensity above the background in this column, 0..1.
        let cover: Vec<f32> = (0..h)
            .map(|y| (level(f.pixel(x, y)) - level(bg.pixel(x, y))) as f32 / (3.0 * 255.0))
            .collect();
        if cover.iter().any(|c| *c > 0.05) {
            columns += 1;
            partial += usize::from(cover.iter().any(|c| (0.12..0.7).contains(c)));
            full += usize::from(cover.iter().any(|c| *c > 0.75));
        }
    }
    assert!(columns > 170, "the line crosses {columns} columns");
    assert!(
        partial as f32 > 0.8 * columns as f32,
        "{partial} of {columns} columns have an edge pixel"
    );
    assert!(
        full as f32 > 0.5 * columns as f32,
        "{full} of {columns} reach the line's colour"
    );
}

/// Golden frames with every cue on: Fig. 3 at 1.5 s and the ship at 3 s
/// (vehicle ×3, the deck, wind streaks, the overlay, the gizmo, the scale
/// bar, the shadows). A missing golden fails; each can fail (a later
/// frame is outside the tolerance).
#[test]
fn golden_fig3_and_ship_frames() {
    for (name, t, later, file) in [
        ("fig3-taut-n5-T10.toml", 1.5, 3.0, "fig3_t1.5.png"),
        ("ship-flexible-n5.toml", 3.0, 5.0, "ship_t3.png"),
    ] {
        let render = |t: f64| {
            let (s, view) = sample_at(name, t);
            let opts = ViewOptions {
                vehicle_scale: if name.starts_with("ship") { 3.0 } else { 1.0 },
                ..ViewOptions::default()
            };
            let camera = view.default_camera_for(4.0 / 3.0);
            let scene = view.scene(&s, &Trail::new(2), 0.0, &opts, camera);
            offscreen(320, 240, tetherquad::render::gpu::Msaa::On)
                .render(&scene, Some(&view.overlay(&s, &opts, camera)))
                .unwrap()
        };
        let frame = render(t);
        let g = golden(file, &frame);
        let n = (frame.width * frame.height) as f64;
        let (mean, bad) = compare(&g, &frame);
        assert!(
            mean < 1.0 && (bad as f64) < 0.004 * n,
            "{file}: mean error {mean:.2}, {bad} pixels off by > 48"
        );
        let (mean2, bad2) = compare(&g, &render(later));
        assert!(
            mean2 >= 1.0 || (bad2 as f64) >= 0.004 * n,
            "{file}: t = {later} s passes as t = {t} s ({mean2:.2}, {bad2})"
        );
    }
}

/// SPEC §8: an elastic segment that is not stretched carries nothing and
/// is drawn in the slack colour, not as the bottom of the tension scale;
/// a stretched one keeps its tension colour. The slack-elastic scenario at
/// 5 s has both; the middle of the longest of each, projected by hand, is
/// nearer its own colour than the other's.
#[test]
fn slack_segments_show_the_slack_colour_and_stretched_ones_their_tension() {
    use tetherquad::view::{SLACK_COLOR, tension_color};
    let (w, h) = (480u32, 360u32);
    let (s, view) = sample_at("slack-elastic-n20.toml", 5.0);
    let camera = Camera {
        eye: Vec3::new(5.0, -6.0, -3.0),
        target: Vec3::new(0.0, 0.0, -1.5),
        up: UP,
        fov_y: 0.8,
    };
    let opts = ViewOptions::bare();
    let scene = view.scene(&s, &Trail::new(2), 0.0, &opts, camera);
    let mut r = offscreen(w, h, tetherquad::render::gpu::Msaa::Off);
    let frame = r.render(&scene, None).unwrap();
    let px = |p: Vec3| by_hand(&camera, p, w, h);
    // The tether's segments are the first n of the scene, in order.
    let n = s.link_ends.len();
    let longest = |slack: bool| {
        (0..n)
            .filter(|&i| (s.stretch[i] <= 0.0) == slack)
            .max_by(|&i, &j| {
                let len = |k: usize| (px(scene.segments[k].a) - px(scene.segments[k].b)).length();
                len(i).total_cmp(&len(j))
            })
            .unwrap_or_else(|| {
                panic!(
                    "no {} segment at 5 s",
                    if slack { "slack" } else { "stretched" }
                )
            })
    };
    let dist = |p: [u8; 4], c: [f32; 4]| -> f32 {
        (0..3).map(|k| (p[k] as f32 - 255.0 * c[k]).abs()).sum()
    };
    for slack in [true, false] {
        let i = longest(slack);
        let g = &scene.segments[i];
        let (a, b) = (px(g.a), px(g.b));
        assert!(
            (a - b).length() > 8.0,
            "segment {} is {} px long",
            i + 1,
            (a - b).length()
        );
        let mid = 0.5 * (a + b);
        let p = frame.pixel(mid.x.round() as u32, mid.y.round() as u32);
        let own = if slack {
            SLACK_COLOR
        } else {
            tension_color(s.link_tension[i], view.tension_ref)
        };
        let other = if slack {
            tension_color(0.0, view.tension_ref)
        } else {
            SLACK_COLOR
        };
        assert!(
            dist(p, own) < dist(p, other),
            "segment {} ({}): pixel {p:?} is nearer {other:?} than {own:?}",
            i + 1,
            if slack { "slack" } else { "stretched" }
        );
    }
}

/// With `[sensors]` and "show what the controller sees", the measured
/// chain is drawn beside the true one: magenta pixels at the hand-projected
/// position of the measured vehicle (made 0.5 m off by hand here, so that
/// it stands clear of the true one), none without the option.
#[test]
fn the_measured_chain_is_drawn_where_the_controller_saw_it() {
    let (w, h) = (480u32, 360u32);
    let (mut s, view) = sample_at("noisy-flexible-n5.toml", 0.5);
    assert_eq!(
        s.measured_ends.len(),
        5,
        "the sample carries what was measured"
    );
    let off = tetherquad::physics::so3::V3::new(0.0, 0.5, 0.0);
    for p in &mut s.measured_ends {
        *p += off;
    }
    let tip = tetherquad::view::v(s.measured_ends.last().unwrap());
    let camera = Camera {
        eye: tip + Vec3::new(6.0, 0.0, -1.0),
        target: tip,
        up: UP,
        fov_y: 0.8,
    };
    let mut r = offscreen(w, h, tetherquad::render::gpu::Msaa::Off);
    let magenta = |opts: &ViewOptions, r: &mut Offscreen| {
        let scene = view.scene(&s, &Trail::new(2), 0.0, opts, camera);
        let f = r.render(&scene, None).unwrap();
        let c = by_hand(&camera, tip, w, h);
        let mut hits = 0;
        for dy in -3i32..=3 {
            for dx in -3i32..=3 {
                let p = f.pixel((c.x as i32 + dx) as u32, (c.y as i32 + dy) as u32);
                // Magenta: red and blue well above green.
                if p[0] as i32 > p[1] as i32 + 80 && p[2] as i32 > p[1] as i32 + 80 {
                    hits += 1;
                }
            }
        }
        hits
    };
    let shown = ViewOptions {
        show_measured: true,
        ..ViewOptions::bare()
    };
    let seen = magenta(&shown, &mut r);
    let hidden = magenta(&ViewOptions::bare(), &mut r);
    assert!(
        seen >= 10,
        "{seen} magenta pixels where the measured vehicle projects"
    );
    assert_eq!(hidden, 0, "nothing drawn without the option");
}
