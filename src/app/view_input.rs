//! The 3D view's own input: drag to orbit, right or middle drag to pan, the
//! wheel to zoom, Ctrl+drag to pull the chain ([`super::pick`]); and what is
//! painted over the view (the tension colour bar, the overlay of `render`).
//! Apart from the window so that the tests drive the same gestures.

use super::camera::OrbitCamera;
use super::physics_thread::Snapshot;
use super::pick;
use crate::physics::sim::Pull;
use crate::view::{ScenarioView, v};

/// What the view's input asked for this frame.
pub struct ViewResponse {
    /// The view's rectangle, points.
    pub rect: egui::Rect,
    /// `Some(Some(p))`: pull the chain so; `Some(None)`: let go; `None`:
    /// nothing new.
    pub pull: Option<Option<Pull>>,
    /// A Shift+click's new waypoint for the own reference (SPEC §9),
    /// relative to the ground station, physics frame (e3 down): on the
    /// sphere of the tether's reach for the taut law (a direction), on the
    /// horizontal plane through the vehicle for the flexible law.
    pub waypoint: Option<crate::physics::so3::V3>,
}

/// The 3D view's input and overlays in `ui` (the window's central panel).
pub fn view_ui(
    ui: &mut egui::Ui,
    camera: &mut OrbitCamera,
    grab: &mut Option<pick::Grab>,
    snap: Option<&Snapshot>,
    view: &ScenarioView,
    opts: &crate::view::ViewOptions,
    show_legend: bool,
) -> ViewResponse {
    let rect = ui.max_rect();
    let mut pull = None;
    // What `render` writes on its frames: time, mode, tension, errors, the
    // wind, drag power and ground station; the labels on the scene, the
    // axes gizmo; the tension colour bar when asked for.
    if let Some(s) = snap {
        let mut ov = view.overlay(&s.sample, opts, camera.camera());
        if show_legend {
            ov.bar = Some(view.tension_bar());
        }
        let painter = ui.painter().with_clip_rect(rect);
        crate::render::overlay::paint_in(ui.ctx(), &painter, rect, &ov);
    } else if show_legend {
        crate::render::overlay::paint_bar(ui.painter(), rect, &view.tension_bar());
    }
    let resp = ui.allocate_rect(rect, egui::Sense::click_and_drag());
    let d = resp.drag_delta();
    let primary = egui::PointerButton::Primary;
    let ctrl = ui.input(|i| i.modifiers.ctrl || i.modifiers.command);
    let ray = resp.interact_pointer_pos().map(|p| {
        let mut scene = crate::render::scene::Scene::empty(crate::view::UP);
        scene.camera = camera.camera();
        let size = glam::Vec2::new(rect.width(), rect.height());
        pick::ray_through(
            &scene,
            size,
            glam::Vec2::new(p.x - rect.min.x, p.y - rect.min.y),
        )
    });
    let shift = ui.input(|i| i.modifiers.shift);
    let mut waypoint = None;
    if shift
        && resp.clicked()
        && let (Some(r), Some(s)) = (ray, snap)
    {
        let taut = matches!(s.controller.mode, crate::physics::controller::Mode::Taut(_));
        let hit = if taut {
            pick::on_upper_sphere(&r, view.length as f32, crate::view::UP)
        } else {
            let x = v(&s.sample.x) - v(&s.sample.anchor);
            let p = pick::on_plane(&r, x, crate::view::UP);
            (p != x || r.dir.dot(crate::view::UP).abs() > 1e-6).then_some(p)
        };
        // The view's coordinates are the physics frame's (e3 down).
        waypoint = hit.map(|p| crate::physics::so3::V3::new(p.x as f64, p.y as f64, p.z as f64));
    }
    if ctrl
        && resp.drag_started_by(primary)
        && let (Some(r), Some(s)) = (ray, snap)
    {
        // The view is drawn relative to the ground station.
        let origin = v(&s.sample.anchor);
        let ends: Vec<glam::Vec3> = s.sample.link_ends.iter().map(|e| v(e) - origin).collect();
        let reach = 0.04 * s.sample.link_ends.last().map_or(1.0, |x| x.norm()) as f32;
        *grab = pick::pick(&r, &ends, reach.max(0.05));
    }
    if let Some(g) = *grab {
        if resp.dragged_by(primary)
            && let Some(r) = ray
        {
            let cam = camera.camera();
            // The spring's end is inertial; the view is relative
            // to the ground station.
            let origin = snap.map_or(glam::Vec3::ZERO, |s| v(&s.sample.anchor));
            let target = pick::on_plane(&r, g.point, (cam.eye - cam.target).normalize()) + origin;
            pull = Some(Some(Pull {
                link: g.link,
                arm: g.arm as f64,
                target: crate::physics::so3::V3::new(
                    target.x as f64,
                    target.y as f64,
                    target.z as f64,
                ),
                stiffness: pick::PULL_STIFFNESS,
                damping: pick::PULL_DAMPING,
            }));
        } else {
            *grab = None;
            pull = Some(None);
        }
    } else if resp.dragged_by(primary) {
        camera.orbit(d.x, d.y);
    } else if resp.dragged_by(egui::PointerButton::Secondary)
        || resp.dragged_by(egui::PointerButton::Middle)
    {
        camera.pan(d.x, d.y);
    }
    if resp.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            camera.zoom(scroll);
        }
    }
    ViewResponse {
        rect,
        pull,
        waypoint,
    }
}

/// The scene the window shows for `s`: the run's, with the mouse's spring
/// (from the grabbed point to the pointer) and the ghost run, if any.
pub fn window_scene(
    playback: &crate::view::Playback,
    view: &ScenarioView,
    s: &Snapshot,
    opts: &crate::view::ViewOptions,
    camera: crate::render::scene::Camera,
) -> crate::render::scene::Scene {
    let mut scene = playback.scene(view, &s.sample, opts, camera);
    if let Some(p) = s.pull {
        let origin = v(&s.sample.anchor);
        let ends: Vec<glam::Vec3> = s.sample.link_ends.iter().map(|e| v(e) - origin).collect();
        scene.lines.push(crate::render::scene::Polyline {
            points: vec![
                pick::point_of(&ends, p.link, p.arm as f32),
                v(&p.target) - origin,
            ],
            color: [1.0, 0.85, 0.2, 1.0],
            fade: false,
            width: 2.0,
        });
    }
    if let Some(g) = &s.ghost {
        view.add_ghost(&g.sample, &mut scene);
    }
    scene
}
