//! From a physics snapshot to the renderer's [`Scene`]: the only place where
//! the two meet. f64 → f32, colors for tension, the desired path, the trail,
//! the default camera that frames the whole tether whatever n and L are.

use crate::physics::controller::{ControllerConfig, Mode};
use crate::physics::scenario::Scenario;
use crate::physics::sim::Sample;
use crate::physics::so3::V3;
use crate::physics::trajectory::{DirectionTrajectory, PositionRef};
use crate::render::overlay::{ColorBar, Mark, Overlay};
use crate::render::scene::{Arrow, Ball, Camera, Color, Ground, Polyline, Scene, Segment, Vehicle};
use glam::{Mat3, Vec3};

/// World "up" in the renderer: `−e3` (e3 points down).
pub const UP: Vec3 = Vec3::new(0.0, 0.0, -1.0);

pub fn v(x: &V3) -> Vec3 {
    Vec3::new(x.x as f32, x.y as f32, x.z as f32)
}

/// The fixed tension colour scale: `T ≤ 0` (slack or compressed) dark
/// blue, `T = T_ref` green, `T ≥ 2 T_ref` amber, linear in between. Its
/// luminance rises all the way, so a greyscale print still orders the
/// tensions (`tests/render.rs` checks it). `T_ref` is `T_d` where the mode
/// has one, else the quadrotor's weight `m g`.
pub fn tension_color(t: f64, t_ref: f64) -> Color {
    let s = (t / t_ref.max(1e-9)) as f32;
    let blue = [0.16, 0.30, 0.85];
    let green = [0.15, 0.75, 0.35];
    let amber = [1.00, 0.80, 0.32];
    let mix = |a: [f32; 3], b: [f32; 3], k: f32| {
        [
            a[0] + (b[0] - a[0]) * k,
            a[1] + (b[1] - a[1]) * k,
            a[2] + (b[2] - a[2]) * k,
        ]
    };
    let c = if s <= 0.0 {
        blue
    } else if s <= 1.0 {
        mix(blue, green, s)
    } else {
        mix(green, amber, (s - 1.0).min(1.0))
    };
    [c[0], c[1], c[2], 1.0]
}

/// The colour of a slack segment of the elastic tether (SPEC §8): a pale
/// grey outside the tension scale, so that "carries nothing" does not read
/// as "carries little".
pub const SLACK_COLOR: Color = [0.70, 0.68, 0.74, 1.0];

/// Segment i's colour: [`SLACK_COLOR`] when it is an elastic segment not
/// stretched (it carries exactly 0), else its [`tension_color`].
pub fn link_color(s: &Sample, i: usize, t_ref: f64) -> Color {
    match s.stretch.get(i) {
        Some(x) if *x <= 0.0 => SLACK_COLOR,
        _ => tension_color(s.link_tension.get(i).copied().unwrap_or(0.0), t_ref),
    }
}

mod playback;
pub use playback::{Playback, Trail};

mod options;
pub use options::{
    DRAG_ARROW_SCALE, MEASURED_COLOR, VEHICLE_ARM, ViewOptions, scale_bar, scale_bar_length,
};

/// The static parts of the view of a scenario: its desired path and scale.
/// The path, the target and the tension colour's `T_ref` follow the
/// controller that runs ([`ScenarioView::follow`]), not the loaded file.
#[derive(Clone, Debug)]
pub struct ScenarioView {
    pub length: f64,
    /// The quadrotor's weight `m g`, N: `T_ref` of the modes without `T_d`.
    pub weight: f64,
    pub path: Vec<Vec3>,
    pub target: Option<Vec3>,
    pub tension_ref: f64,
    pub mode: &'static str,
    /// SPEC §9's own reference, drawn instead of the mode's built-in path.
    pub reference: Option<std::sync::Arc<crate::physics::reference::Reference>>,
    /// Its waypoints where it has them (drawn as markers), m.
    pub waypoints: Vec<Vec3>,
}

impl ScenarioView {
    pub fn new(s: &Scenario) -> Self {
        // The flexible law starts y_d at the initial position, at t = 0.
        let flexible = match s.controller.mode {
            Mode::Flexible(g) => Some(PositionRef {
                x0: s.initial.position(&s.model.link_len),
                x_d: -crate::physics::so3::E3 * s.model.tether_length(),
                delta: g.delta,
                gamma: g.gamma,
            }),
            _ => None,
        };
        let mut view = Self {
            // Framed for the longest tether the winch pays out (SPEC §8).
            length: s.cable.as_ref().map_or(s.model.tether_length(), |c| {
                c.longest.max(s.model.tether_length())
            }),
            weight: s.model.m * s.model.g,
            path: Vec::new(),
            target: None,
            tension_ref: s.model.m * s.model.g,
            mode: s.controller.mode.name(),
            reference: s.reference.clone(),
            waypoints: Vec::new(),
        };
        view.follow(&s.controller, flexible.as_ref());
        view
    }

    /// Shows what `config` does: its desired path (for flexible, the law's
    /// `y_d` as it tracks it, `flexible`), its target and `T_ref`.
    pub fn follow(&mut self, config: &ControllerConfig, flexible: Option<&PositionRef>) {
        let l = self.length;
        self.path.clear();
        self.target = None;
        self.waypoints.clear();
        self.tension_ref = self.weight;
        self.mode = config.mode.name();
        if let Some(r) = &self.reference
            && let Some(spline) = &r.path
            && matches!(config.mode, Mode::Taut(_) | Mode::Flexible(_))
        {
            // The own reference over its span: directions times L (taut)
            // or positions (flexible); its last point is the target.
            let taut = matches!(config.mode, Mode::Taut(_));
            let to_world = |p: &crate::physics::so3::V3| {
                if taut { v(&(p.normalize() * l)) } else { v(p) }
            };
            let (t0, t1) = spline.span();
            self.path = (0..=400)
                .map(|k| to_world(&spline.at(t0 + (t1 - t0) * k as f64 / 400.0).0))
                .collect();
            self.waypoints = spline.points().map(|(_, p)| to_world(&p)).collect();
            self.target = self.path.last().copied();
            if let Mode::Taut(g) = config.mode {
                self.tension_ref = r.tension_at(0.0).unwrap_or(g.tension);
            }
            return;
        }
        match config.mode {
            Mode::Taut(g) => {
                self.tension_ref = g.tension;
                match g.trajectory {
                    // The figure-eight repeats every 10 s.
                    DirectionTrajectory::FigureEight => {
                        self.path = (0..=400)
                            .map(|k| v(&(g.trajectory.at(k as f64 * 0.025).q * l)))
                            .collect();
                    }
                    DirectionTrajectory::Fixed(q) => self.target = Some(v(&(q * l))),
                }
            }
            Mode::Flexible(_) => {
                if let Some(r) = flexible {
                    self.path = (0..=100).map(|k| v(&r.at(k as f64 * 0.08).0)).collect();
                    self.target = Some(v(&r.x_d));
                }
            }
            _ => {}
        }
    }

    /// A camera that frames the reach of the tether for a 16:9 picture
    /// ([`ScenarioView::default_camera_for`]).
    pub fn default_camera(&self) -> Camera {
        self.default_camera_for(16.0 / 9.0)
    }

    /// A camera that frames the whole reach of the tether (the hemisphere
    /// of radius L above the pivot, with the sag below it) in a picture of
    /// `aspect` = width / height: the reach's bounding sphere (centre 0.35 L
    /// above the pivot, radius √(1 + 0.35²) L, which holds the ground circle
    /// of radius L) fits the narrower of the two fields of view with 5 %
    /// to spare. Every position the quadrotor can take is on screen, the
    /// initial one included.
    pub fn default_camera_for(&self, aspect: f32) -> Camera {
        let l = self.length as f32;
        let fov_y = 0.8f32;
        let target = UP * (0.35 * l);
        let radius = (1.0f32 + 0.35 * 0.35).sqrt() * l;
        let half_x = ((fov_y / 2.0).tan() * aspect.max(0.05)).atan();
        let half = half_x.min(fov_y / 2.0);
        let distance = 1.05 * radius / half.sin();
        let dir = Vec3::new(0.95, -1.35, -0.55).normalize();
        Camera {
            eye: target + dir * distance,
            target,
            up: UP,
            fov_y,
        }
    }

    /// The scene of one instant.
    pub fn scene(
        &self,
        s: &Sample,
        trail: &Trail,
        rotor_angle: f32,
        opts: &ViewOptions,
        camera: Camera,
    ) -> Scene {
        let l = self.length as f32;
        let mut scene = Scene::empty(UP);
        scene.camera = camera;
        // The view follows the ground station: everything is drawn relative
        // to the anchor p0 (0 for a fixed one), the ground grid scrolls by.
        let origin = v(&s.anchor);
        let moving = s.anchor != V3::zeros();
        scene.ground = Some(Ground {
            half_size: 1.1 * l,
            spacing: l / 10.0,
            color: [0.55, 0.58, 0.62, 0.35],
            shift: origin,
        });
        scene.shadows = opts.shadows;
        let radius = 0.007 * l;
        let mut prev = Vec3::ZERO;
        for (i, end) in s.link_ends.iter().enumerate() {
            let b = v(end) - origin;
            scene.segments.push(Segment {
                a: prev,
                b,
                radius,
                color: link_color(s, i, self.tension_ref),
            });
            // A joint ball wider than the rod, but never so wide that the
            // balls of short links hide the rods' tension colours: with many
            // links the joints are left out.
            let joint = (radius * 1.5).min(0.25 * (b - prev).length());
            if i + 1 < s.link_ends.len() && joint > radius * 1.2 {
                scene.balls.push(Ball {
                    center: b,
                    radius: joint,
                    color: [0.8, 0.8, 0.85, 1.0],
                });
            }
            prev = b;
        }
        scene.balls.push(Ball {
            center: Vec3::ZERO,
            radius: radius * 3.0,
            color: [0.95, 0.75, 0.2, 1.0],
        });
        if moving {
            platform(&mut scene, 0.08 * l, radius);
        }
        if !s.stretch.is_empty() {
            drum(&mut scene, 0.03 * l);
        }
        if s.wind != V3::zeros() {
            wind_streaks(&mut scene, s, l);
        }
        let r = &s.r;
        let rot = Mat3::from_cols_array(&[
            r[(0, 0)] as f32,
            r[(1, 0)] as f32,
            r[(2, 0)] as f32,
            r[(0, 1)] as f32,
            r[(1, 1)] as f32,
            r[(2, 1)] as f32,
            r[(0, 2)] as f32,
            r[(1, 2)] as f32,
            r[(2, 2)] as f32,
        ]);
        let x = v(&s.x) - origin;
        scene.vehicle = Some(Vehicle {
            position: x,
            world_from_body: rot,
            arm_length: VEHICLE_ARM * opts.vehicle_scale,
            rotor_angle,
            body_color: [0.92, 0.92, 0.95, 1.0],
            rotor_color: [0.75, 0.8, 0.9, 1.0],
            show_axes: opts.show_axes,
        });
        if opts.show_measured && !s.measured_ends.is_empty() {
            // What the controller saw (SPEC §9): a thin magenta chain from the
            // anchor and a ball at its vehicle, beside the true one.
            let mut points = vec![Vec3::ZERO];
            points.extend(s.measured_ends.iter().map(|e| v(e) - origin));
            let tip = *points.last().expect("non-empty");
            scene.lines.push(Polyline {
                points,
                color: MEASURED_COLOR,
                fade: false,
                width: Polyline::THIN,
            });
            scene.balls.push(Ball {
                center: tip,
                radius: radius * 2.0,
                color: MEASURED_COLOR,
            });
        }
        if opts.show_path && self.path.len() > 1 {
            scene.lines.push(Polyline {
                points: self.path.clone(),
                color: [1.0, 0.35, 0.35, 0.8],
                fade: false,
                width: Polyline::THIN,
            });
            // The own reference's waypoints (SPEC §9), smaller than the target.
            for w in &self.waypoints {
                scene.balls.push(Ball {
                    center: *w,
                    radius: radius * 1.6,
                    color: [1.0, 0.55, 0.35, 1.0],
                });
            }
        }
        if let Some(t) = self.target {
            scene.balls.push(Ball {
                center: t,
                radius: radius * 2.5,
                color: [1.0, 0.35, 0.35, 1.0],
            });
        }
        if opts.show_trail && trail.len() > 1 {
            scene.lines.push(Polyline {
                points: trail.items().iter().map(|p| *p - origin).collect(),
                color: [0.4, 0.8, 1.0, 0.9],
                fade: true,
                width: Polyline::THIN,
            });
        }
        if opts.shadows {
            // The drop line: straight down to the vehicle's shadow.
            scene.lines.push(Polyline {
                points: vec![x, foot(x)],
                color: [0.9, 0.92, 0.95, 0.55],
                fade: false,
                width: 1.2,
            });
        }
        if opts.scale_bar {
            let (a, b, _) = scale_bar(l);
            let tick = Vec3::new(0.0, 0.02 * l, 0.0);
            let white = [0.95, 0.95, 0.95, 0.95];
            for points in [
                vec![a, b],
                vec![a - tick, a + tick],
                vec![b - tick, b + tick],
            ] {
                scene.lines.push(Polyline {
                    points,
                    color: white,
                    fade: false,
                    width: 2.0,
                });
            }
        }
        if opts.show_drag {
            let mut prev = Vec3::ZERO;
            for (end, f) in s.link_ends.iter().zip(&s.link_drag) {
                let b = v(end) - origin;
                let mid = 0.5 * (prev + b);
                let d = v(f) * (DRAG_ARROW_SCALE * l);
                if d.length() > 1e-4 * l {
                    scene.arrows.push(Arrow {
                        from: mid,
                        to: mid + d,
                        radius: radius * 0.6,
                        color: [0.9, 0.5, 1.0, 1.0],
                    });
                }
                prev = b;
            }
        }
        if opts.show_thrust {
            let u = v(&s.control.u);
            if u.length() > 1e-6 {
                scene.arrows.push(Arrow {
                    from: x,
                    to: x + u * (0.01 * l),
                    radius: radius * 0.8,
                    color: [1.0, 0.8, 0.2, 1.0],
                });
            }
        }
        scene
    }

    /// The overlay of a frame: its text (time, mode, tension, errors, the
    /// environment, the vehicle's scale when not 1) and, for `camera`, the
    /// labels on the scene (the anchor, the vehicle's height above its
    /// shadow, the scale bar's length) and the axes gizmo.
    pub fn overlay(&self, s: &Sample, opts: &ViewOptions, camera: Camera) -> Overlay {
        let white = [0.95, 0.95, 0.95, 1.0];
        // Beyond the paper: [controller.landing] stopped the rotors.
        let off = if s.control.disarmed {
            ", rotors off"
        } else {
            ""
        };
        let mut lines = vec![(
            format!("t = {:7.3} s   mode: {}{off}", s.t, self.mode),
            white,
        )];
        let tension = match s.control.tension_d {
            Some(td) => format!("T = {:7.3} N   T_d = {td:.3} N", s.tension),
            None => format!("T = {:7.3} N", s.tension),
        };
        lines.push((tension, tension_color(s.tension, self.tension_ref)));
        lines.push((
            format!("e_q = {:.2e}   e_R = {:.2e}", s.control.e_q, s.control.e_r),
            white,
        ));
        if s.wind != V3::zeros() || s.anchor != V3::zeros() || s.drag_power != 0.0 {
            lines.push((
                format!(
                    "wind {:5.2} m/s   drag {:7.3} W   anchor {:6.2} {:6.2} {:6.2} m",
                    s.wind.norm(),
                    s.drag_power,
                    s.anchor.x,
                    s.anchor.y,
                    s.anchor.z
                ),
                white,
            ));
        }
        if opts.vehicle_scale != 1.0 {
            lines.push((format!("vehicle ×{}", opts.vehicle_scale), white));
        }
        let l = self.length as f32;
        let grey = [0.85, 0.87, 0.9, 1.0];
        let mut marks = vec![Mark {
            at: Vec3::ZERO,
            text: "anchor".into(),
            color: [0.95, 0.75, 0.2, 1.0],
        }];
        if opts.shadows {
            let x = v(&s.x) - v(&s.anchor);
            marks.push(Mark {
                at: 0.5 * (x + foot(x)),
                // Rounded first, so that a vehicle on the ground reads 0.00,
                // not −0.00.
                text: format!("{:.2} m", (x.dot(UP) * 100.0).round() / 100.0 + 0.0),
                color: grey,
            });
        }
        if opts.scale_bar {
            let (a, b, text) = scale_bar(l);
            marks.push(Mark {
                at: 0.5 * (a + b) - Vec3::new(0.0, 0.05 * l, 0.0),
                text,
                color: white,
            });
        }
        Overlay {
            lines,
            bar: None,
            marks,
            gizmo: opts
                .gizmo
                .then_some(crate::render::overlay::Gizmo::world(UP)),
            camera: Some(camera),
        }
    }

    /// Alpha of a ghost run's tether and vehicle.
    pub const GHOST_ALPHA: f32 = 0.35;

    /// Adds a second run's tether (its tension colours, translucent) and
    /// its vehicle (a translucent ball) to `scene`: the ghost comparison.
    pub fn add_ghost(&self, s: &Sample, scene: &mut Scene) {
        let l = self.length as f32;
        // Drawn relative to its ground station, as the live run is.
        let origin = v(&s.anchor);
        let mut prev = Vec3::ZERO;
        for (i, end) in s.link_ends.iter().enumerate() {
            let b = v(end) - origin;
            let mut color = link_color(s, i, self.tension_ref);
            color[3] = Self::GHOST_ALPHA;
            scene.segments.push(Segment {
                a: prev,
                b,
                radius: 0.007 * l,
                color,
            });
            prev = b;
        }
        scene.balls.push(Ball {
            center: v(&s.x) - origin,
            radius: 0.04 * l,
            color: [0.85, 0.85, 0.95, Self::GHOST_ALPHA],
        });
    }

    /// The legend of the tether's colours: [`tension_color`] over 0 to
    /// 2 `T_ref` (one band per point of the bar's height), with its scale in N.
    pub fn tension_bar(&self) -> ColorBar {
        let bands = crate::render::overlay::BAR_HEIGHT as usize;
        let top = 2.0 * self.tension_ref;
        let colors = (0..bands)
            .map(|k| tension_color((k as f64 + 0.5) / bands as f64 * top, self.tension_ref))
            .collect();
        let n = |t: f64| format!("{t:.1} N");
        ColorBar {
            title: "tension".into(),
            colors,
            labels: vec![
                (0.0, format!("≤ {}", n(0.0))),
                (0.5, n(self.tension_ref)),
                (1.0, format!("≥ {}", n(top))),
            ],
        }
    }
}

/// The point of the ground (the plane through the anchor normal to [`UP`])
/// straight below `x`: where its shadow falls.
pub fn foot(x: Vec3) -> Vec3 {
    x - UP * x.dot(UP)
}

/// The ground station as a deck: a square of half-width `half` around the
/// anchor, drawn as four rods.
/// The elastic tether's winch drum at the anchor (SPEC §8): a dark
/// cylinder of radius `r` across e2, its flanges lighter, just below the
/// anchor's ball.
fn drum(scene: &mut Scene, r: f32) {
    let centre = UP * (-1.2 * r);
    let axis = Vec3::new(0.0, 1.2 * r, 0.0);
    scene.segments.push(Segment {
        a: centre - axis,
        b: centre + axis,
        radius: r,
        color: [0.22, 0.24, 0.28, 1.0],
    });
    for side in [-1.0, 1.0] {
        scene.segments.push(Segment {
            a: centre + axis * side,
            b: centre + axis * (side * 1.15),
            radius: 1.35 * r,
            color: [0.55, 0.57, 0.62, 1.0],
        });
    }
}

fn platform(scene: &mut Scene, half: f32, radius: f32) {
    let c = [0.45, 0.5, 0.6, 1.0];
    let corners = [
        Vec3::new(-half, -half, 0.0),
        Vec3::new(half, -half, 0.0),
        Vec3::new(half, half, 0.0),
        Vec3::new(-half, half, 0.0),
    ];
    for k in 0..4 {
        scene.segments.push(Segment {
            a: corners[k],
            b: corners[(k + 1) % 4],
            radius: radius * 1.5,
            color: c,
        });
    }
}

/// Streaks carried by the wind at the vehicle `s.wind` (uniform in the
/// picture; the shear is not drawn): a fixed lattice of points in the
/// inertial frame, advected by `w t` and wrapped into a box around the
/// anchor, each drawn as the path it travels in 0.1 s. Cheap on a software
/// adapter: 64 two-point lines.
fn wind_streaks(scene: &mut Scene, s: &Sample, l: f32) {
    const PER_SIDE: usize = 4;
    let size = 2.2 * f64::from(l);
    let lo = V3::new(-0.5 * size, -0.5 * size, -size);
    let w = s.wind;
    for i in 0..PER_SIDE {
        for j in 0..PER_SIDE {
            for k in 0..PER_SIDE {
                // A jittered lattice, so the streaks do not line up.
                let jitter = |a: usize| ((a * 7919 + i * 31 + j * 17 + k * 13) % 97) as f64 / 97.0;
                let seed = V3::new(
                    (i as f64 + jitter(1)) / PER_SIDE as f64,
                    (j as f64 + jitter(2)) / PER_SIDE as f64,
                    (k as f64 + jitter(3)) / PER_SIDE as f64,
                ) * size;
                // Inertial position, relative to the anchor, wrapped.
                let p = seed + w * s.t - s.anchor;
                let wrapped = V3::new(
                    (p.x - lo.x).rem_euclid(size) + lo.x,
                    (p.y - lo.y).rem_euclid(size) + lo.y,
                    (p.z - lo.z).rem_euclid(size) + lo.z,
                );
                let a = v(&wrapped);
                scene.lines.push(Polyline {
                    points: vec![a, a + v(&(w * 0.1))],
                    color: [0.85, 0.9, 1.0, 0.55],
                    fade: false,
                    width: Polyline::THIN,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::sim::Simulation;

    fn scenario() -> Scenario {
        Scenario::from_toml(include_str!("../assets/scenarios/fig2-taut-n1.toml")).unwrap()
    }

    #[test]
    fn the_trail_gets_one_point_per_interval_whoever_steps() {
        let sc = scenario();
        // Stepped by the playback (render, plot) …
        let mut sim = Simulation::from_scenario(&sc).unwrap();
        let mut stepped = Playback::new();
        stepped.observe(&sim.sample());
        stepped.advance(&mut sim, 1.0).unwrap();
        // … or observed sample by sample (the window's snapshots).
        let mut sim = Simulation::from_scenario(&sc).unwrap();
        let mut observed = Playback::new();
        observed.observe(&sim.sample());
        while sim.t < 1.0 - 1e-9 {
            sim.step().unwrap();
            observed.observe(&sim.sample());
        }
        let n = (1.0 / Playback::TRAIL_INTERVAL) as usize + 1;
        assert_eq!(stepped.trail().len(), n);
        assert_eq!(observed.trail().len(), n);
        assert_eq!(stepped.trail().items(), observed.trail().items());
    }

    #[test]
    fn rotors_turn_with_the_thrust_and_a_reset_clears() {
        let sc = scenario();
        let mut sim = Simulation::from_scenario(&sc).unwrap();
        let mut p = Playback::new();
        let s0 = sim.sample();
        p.observe(&s0);
        sim.step().unwrap();
        let s1 = sim.sample();
        p.observe(&s1);
        let expected = (s1.control.f.abs() * Playback::ROTOR_RATE * s1.t) as f32;
        assert!((p.rotor_angle() - expected).abs() < 1e-6 && expected > 0.0);
        p.observe(&s0);
        assert_eq!((p.rotor_angle(), p.trail().len()), (0.0, 1));
    }

    #[test]
    fn a_moving_ground_station_is_followed_and_the_wind_carries_the_streaks() {
        let sc =
            Scenario::from_toml(include_str!("../assets/scenarios/truck-taut-n10.toml")).unwrap();
        let view = ScenarioView::new(&sc);
        let mut sim = Simulation::from_scenario(&sc).unwrap();
        for _ in 0..2000 {
            sim.step().unwrap();
        }
        let mut s = sim.sample();
        // 1 s at 8 m/s along e1.
        assert!((s.anchor - V3::new(8.0, 0.0, 0.0)).norm() < 1e-12);
        s.wind = V3::new(0.0, 6.0, 0.0);
        // Without the drop line and the scale bar: the 2-point lines are
        // the streaks.
        let opts = ViewOptions {
            shadows: false,
            scale_bar: false,
            ..ViewOptions::default()
        };
        let scene = view.scene(&s, &Trail::new(4), 0.0, &opts, view.default_camera());
        // Drawn relative to the anchor: the first rod starts at the origin
        // and ends at x_1 − p0; the vehicle sits at x − p0.
        let rel = v(&(s.link_ends[0] - s.anchor));
        assert_eq!(scene.segments[0].a, Vec3::ZERO);
        assert!((scene.segments[0].b - rel).length() < 1e-6);
        let x = scene.vehicle.unwrap().position;
        assert!((x - v(&(s.x - s.anchor))).length() < 1e-5);
        assert!(x.length() < 5.5, "the vehicle is in view: {x}");
        // The ground scrolls with the station; the deck is drawn (4 rods).
        assert_eq!(scene.ground.unwrap().shift, v(&s.anchor));
        assert_eq!(scene.segments.len(), s.link_ends.len() + 4);
        // 64 streaks, each the 0.1 s path of the wind; 0.05 s later each has
        // moved by w·0.05 − ṗ0·0.05 relative to the anchor (unless wrapped).
        let streaks: Vec<_> = scene.lines.iter().filter(|l| l.points.len() == 2).collect();
        assert_eq!(streaks.len(), 64);
        for l in &streaks {
            assert!((l.points[1] - l.points[0] - Vec3::new(0.0, 0.6, 0.0)).length() < 1e-5);
        }
        let mut later = s.clone();
        later.t += 0.05;
        later.anchor += V3::new(0.4, 0.0, 0.0);
        let scene2 = view.scene(&later, &Trail::new(4), 0.0, &opts, view.default_camera());
        let streaks2: Vec<_> = scene2
            .lines
            .iter()
            .filter(|l| l.points.len() == 2)
            .collect();
        let moved = streaks
            .iter()
            .zip(&streaks2)
            .filter(|(a, b)| {
                ((b.points[0] - a.points[0]) - Vec3::new(-0.4, 0.3, 0.0)).length() < 1e-4
            })
            .count();
        assert!(
            moved >= 56,
            "{moved} of 64 streaks moved with the relative wind"
        );
    }
}
