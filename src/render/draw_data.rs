//! What a [`Scene`] becomes before it is uploaded: instances of four meshes
//! (the joints, the vehicle's parts, arrows), the tether and the lines as
//! screen-space quads, and which of them cast shadows. Plain data: tests
//! check it without a GPU.

use super::scene::{Color, Scene};
use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};

/// One instance of a mesh: its model matrix (mesh → world) and colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Instance {
    pub model: [[f32; 4]; 4],
    pub color: [f32; 4],
}

/// One segment drawn as a screen-space quad (two triangles the vertex
/// shader spans around `a`–`b`), with an anti-aliased edge: coverage falls
/// from 1 to 0 over the outermost pixel, so lines are smooth on a software
/// adapter, which has no MSAA.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct WideLine {
    /// xyz: one end; w: the width (pixels for [`WideLine::FLAT`], the
    /// radius in metres, at least [`WideLine::MIN_TUBE_PX`] wide, for the others).
    pub a: [f32; 4],
    /// xyz: the other end; w: the kind ([`WideLine::FLAT`], [`WideLine::TUBE`],
    /// [`WideLine::SHADOW`]) + 4 if the quad extends past `a` (a cap) + 8
    /// past `b`: the pieces a segment is cut into meet without overlapping.
    pub b: [f32; 4],
    pub color_a: [f32; 4],
    pub color_b: [f32; 4],
}

impl WideLine {
    /// A line of constant colour per end, `a.w` pixels wide.
    pub const FLAT: f32 = 0.0;
    /// A rod of radius `a.w` metres, shaded as a cylinder across its width.
    pub const TUBE: f32 = 1.0;
    /// A rod's shadow: flattened onto the ground, the ground's colour darkened.
    pub const SHADOW: f32 = 2.0;
    /// The narrowest a tube is drawn, pixels: a 5 m tether seen whole is
    /// thinner than a pixel at its true radius.
    pub const MIN_TUBE_PX: f32 = 1.6;

    /// The kind, without the caps.
    pub fn kind(&self) -> f32 {
        self.b[3] % 4.0
    }

    /// Whether the quad extends past `a`, past `b`.
    pub fn caps(&self) -> (bool, bool) {
        let c = (self.b[3] / 4.0).floor() as u32;
        (c & 1 == 1, c & 2 == 2)
    }
}

/// Where the picture is seen from: the eye and the focal length in pixels,
/// to merge a polyline's short segments ([`MIN_PIECE_PX`]).
#[derive(Clone, Copy)]
struct Eye {
    at: Vec3,
    focal: f32,
}

/// Pushes the segment `a`–`b` onto `out`, capped at both ends.
fn push_wide(
    out: &mut Vec<WideLine>,
    a: Vec3,
    b: Vec3,
    width: f32,
    kind: f32,
    ca: Color,
    cb: Color,
) {
    out.push(WideLine {
        a: a.extend(width).into(),
        b: b.extend(kind + 12.0).into(),
        color_a: ca,
        color_b: cb,
    });
}

/// The shortest a polyline's quad is drawn, about, pixels: shorter
/// segments are merged (a software rasterizer pays per primitive: the 600
/// points of a trail seen whole are a few pixels apart). The first and the
/// last point are kept.
pub const MIN_PIECE_PX: f32 = 5.0;

/// A vertex of the background (the sky dome, the ground's mesh): its
/// position and its colour in linear light.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ColorVertex {
    pub position: [f32; 3],
    pub color: [f32; 4],
}

/// The draw data of a scene, kept between frames so that its allocations
/// are reused ([`DrawData::rebuild`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawData {
    /// Instances of each mesh kind, indexed by [`CYLINDER`], [`SPHERE`],
    /// [`CUBE`], [`CONE`].
    pub instances: [Vec<Instance>; 4],
    /// How many instances at the start of each kind cast a shadow (the
    /// vehicle's arms, discs and body; not the joints, whose shadows lie in
    /// their links', nor the arrows).
    pub casters: [usize; 4],
    /// The tether's links, shaded rods.
    pub tubes: Vec<WideLine>,
    /// Their shadows (when the scene has shadows).
    pub tube_shadows: Vec<WideLine>,
    /// The polylines, one quad per segment (short ones merged).
    pub lines: Vec<WideLine>,
    /// The sky dome around the eye and the ground's mesh (triangles).
    pub background: Vec<ColorVertex>,
    /// The ground's grid, drawn over the ground and under the shadows.
    pub grid: Vec<WideLine>,
}

/// The ground's colour (linear light) at distance `r` from the origin in
/// its plane, for a ground of half size `half`: darker away from the
/// origin, fading into the horizon's colour between 1.2 and 4 `half`. The
/// shader's `ground_color` is the same formula (for the shadows).
pub fn ground_color(scene: &Scene, half: f32, r: f32) -> [f32; 3] {
    let g = linear(Scene::GROUND);
    let h = linear(scene.horizon());
    let base = 1.0 - 0.35 * smoothstep(0.0, 2.0 * half, r);
    let fade = smoothstep(1.2 * half, 4.0 * half, r);
    [0, 1, 2].map(|k| g[k] * base * (1.0 - fade) + h[k] * fade)
}

/// The sky's colour (linear light) for a direction of elevation `e` =
/// `dir · up`: the horizon's at 0, the zenith's (`scene.background`) at 1.
pub fn sky_color(scene: &Scene, e: f32) -> [f32; 3] {
    let h = linear(scene.horizon());
    let top = linear(scene.background);
    let k = e.clamp(0.0, 1.0).sqrt();
    [0, 1, 2].map(|i| h[i] + (top[i] - h[i]) * k)
}

fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// An sRGB colour in linear light (alpha kept).
pub fn linear(c: Color) -> [f32; 4] {
    let f = |c: f32| {
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(c[0]), f(c[1]), f(c[2]), c[3]]
}

/// Cells of the ground's mesh per side, and rings and sectors of the sky
/// dome: enough for the colours' gradients, few enough to cost nothing.
const GROUND_CELLS: usize = 16;
const SKY_RINGS: usize = 6;
const SKY_SECTORS: usize = 24;
/// Pieces each grid line is cut into, so that its fade follows the ground.
const GRID_PIECES: usize = 4;

/// Index of the cylinder instances in [`DrawData::instances`] (arms, shafts).
pub const CYLINDER: usize = 0;
/// Index of the sphere instances (joints, the pivot, targets).
pub const SPHERE: usize = 1;
/// Index of the box instances (the body, the blades).
pub const CUBE: usize = 2;
/// Index of the cone instances (arrow heads).
pub const CONE: usize = 3;

/// The draw data of `scene` for a picture 540 pixels tall.
pub fn instances(scene: &Scene) -> DrawData {
    let mut d = DrawData::default();
    d.rebuild(scene, 540.0);
    d
}

impl DrawData {
    /// Replaces the contents with the draw data of `scene` seen in a
    /// picture `height` pixels tall (keeping the allocations).
    pub fn rebuild(&mut self, scene: &Scene, height: f32) {
        for m in &mut self.instances {
            m.clear();
        }
        self.tubes.clear();
        self.tube_shadows.clear();
        self.lines.clear();
        self.background.clear();
        self.grid.clear();
        self.sky(scene);
        if let Some(g) = scene.ground {
            self.ground(scene, &g, height);
        }
        let shadows = scene.shadows && scene.ground.is_some();
        let eye = Eye {
            at: scene.camera.eye,
            focal: scene.camera.focal(height),
        };
        let up = scene.up.normalize_or(Vec3::Z);
        for s in &scene.segments {
            if (s.b - s.a).length_squared() < 1e-12 {
                continue;
            }
            let (r, c) = (s.radius, s.color);
            push_wide(&mut self.tubes, s.a, s.b, r, WideLine::TUBE, c, c);
            if shadows {
                // As they lie on the ground (the shader would flatten them).
                let flat = |p: Vec3| p - up * p.dot(up);
                let n = [0.0; 4];
                let shadow = &mut self.tube_shadows;
                push_wide(shadow, flat(s.a), flat(s.b), r, WideLine::SHADOW, n, n);
            }
        }
        for b in &scene.balls {
            self.push(
                SPHERE,
                Mat4::from_scale_rotation_translation(
                    Vec3::splat(b.radius),
                    glam::Quat::IDENTITY,
                    b.center,
                ),
                b.color,
            );
        }
        // The vehicle's shadow: its arms and rotor discs (and the body axes
        // when shown) and its body, not the blades; the joints' shadows lie
        // within their links' (a software rasterizer pays per draw and per
        // triangle: a flattened sphere is 320 triangles on a few pixels).
        self.casters = [0; 4];
        if let Some(v) = scene.vehicle {
            let first = self.instances.each_ref().map(Vec::len);
            self.vehicle(&v);
            if shadows {
                self.casters[CYLINDER] = self.instances[CYLINDER].len();
                self.casters[CUBE] = first[CUBE] + 1;
            }
        }
        for a in &scene.arrows {
            let d = a.to - a.from;
            let len = d.length();
            if len < 1e-6 {
                continue;
            }
            let dir = d / len;
            let head = (a.radius * 5.0).min(len * 0.5);
            let neck = a.to - dir * head;
            self.cylinder(a.from, neck, a.radius, a.color);
            let z = dir * head;
            let x = dir.any_orthonormal_vector() * a.radius * 2.5;
            let y = dir.cross(x.normalize()) * a.radius * 2.5;
            self.push(
                CONE,
                Mat4::from_cols(
                    x.extend(0.0),
                    y.extend(0.0),
                    z.extend(0.0),
                    neck.extend(1.0),
                ),
                a.color,
            );
        }
        for pl in &scene.lines {
            let n = pl.points.len();
            let alpha = |k: usize| {
                let mut c = pl.color;
                if pl.fade {
                    c[3] *= k as f32 / (n - 1) as f32;
                }
                c
            };
            let mut from = 0;
            for k in 1..n {
                let (a, b) = (pl.points[from], pl.points[k]);
                let near = (a - eye.at).length().min((b - eye.at).length()).max(1e-6);
                if k + 1 < n && (b - a).length() * eye.focal / near < MIN_PIECE_PX {
                    continue;
                }
                push_wide(
                    &mut self.lines,
                    a,
                    b,
                    pl.width,
                    WideLine::FLAT,
                    alpha(from),
                    alpha(k),
                );
                from = k;
            }
        }
    }

    /// The sky: the upper half of a dome around the eye (well inside the
    /// far plane), its colour by elevation; below the horizon the target's
    /// clear colour (the horizon's) shows where the ground does not reach.
    fn sky(&mut self, scene: &Scene) {
        let c = &scene.camera;
        let radius = 10.0 * (c.eye - c.target).length().max(1e-3);
        let up = scene.up.normalize_or(Vec3::Z);
        let (u, w) = up.any_orthonormal_pair();
        let at = |i: usize, j: usize| {
            let el = std::f32::consts::FRAC_PI_2 * i as f32 / SKY_RINGS as f32;
            let az = std::f32::consts::TAU * j as f32 / SKY_SECTORS as f32;
            let dir = up * el.sin() + (u * az.cos() + w * az.sin()) * el.cos();
            let col = sky_color(scene, el.sin());
            ColorVertex {
                position: (c.eye + dir * radius).into(),
                color: [col[0], col[1], col[2], 1.0],
            }
        };
        for i in 0..SKY_RINGS {
            for j in 0..SKY_SECTORS {
                let (a, b, cc, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                self.background.extend([a, b, cc, a, cc, d]);
            }
        }
    }

    /// The ground: a square mesh of 4 `half_size` around the origin (its
    /// edge has the horizon's colour, so that it meets the sky without a
    /// seam), and the grid lines over it, fading with the ground and where
    /// a cell gets smaller than a few pixels (no moire).
    fn ground(&mut self, scene: &Scene, g: &super::scene::Ground, height: f32) {
        let up = scene.up.normalize_or(Vec3::Z);
        let (u, w) = up.any_orthonormal_pair();
        let half = g.half_size.max(1e-3);
        let extent = 4.0 * half;
        let at = |i: usize, j: usize| {
            let a = (i as f32 / GROUND_CELLS as f32 * 2.0 - 1.0) * extent;
            let b = (j as f32 / GROUND_CELLS as f32 * 2.0 - 1.0) * extent;
            let col = ground_color(scene, half, (a * a + b * b).sqrt());
            ColorVertex {
                position: (u * a + w * b).into(),
                color: [col[0], col[1], col[2], 1.0],
            }
        };
        for i in 0..GROUND_CELLS {
            for j in 0..GROUND_CELLS {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                self.background.extend([a, b, c, a, c, d]);
            }
        }
        let spacing = g.spacing.max(1e-4);
        let n = (half / spacing).floor() as i32;
        let su = g.shift.dot(u).rem_euclid(spacing);
        let sw = g.shift.dot(w).rem_euclid(spacing);
        let eye = scene.camera.eye;
        let focal = scene.camera.focal(height);
        let alpha = |p: Vec3, base: f32| {
            let fade = smoothstep(1.2 * half, 4.0 * half, p.length());
            let cell_px = spacing * focal / (p - eye).length().max(1e-6);
            base * (1.0 - fade) * smoothstep(2.5, 7.0, cell_px)
        };
        for k in -n..=n {
            let o = k as f32 * spacing;
            let mut base = g.color[3];
            if k == 0 && g.shift == Vec3::ZERO {
                base = (base * 1.8).min(1.0);
            }
            for (dir, across) in [(w, u * (o - su)), (u, w * (o - sw))] {
                // In pieces whose ends carry the fade.
                for piece in 0..GRID_PIECES {
                    let t = |k: usize| (k as f32 / GRID_PIECES as f32 * 2.0 - 1.0) * half;
                    let (a, b) = (across + dir * t(piece), across + dir * t(piece + 1));
                    let c = |p: Vec3| [g.color[0], g.color[1], g.color[2], alpha(p, base)];
                    push_wide(&mut self.grid, a, b, 1.0, WideLine::FLAT, c(a), c(b));
                }
            }
        }
    }

    /// The quadrotor in the "+" configuration: a body, four arms (the +b1
    /// one marked), four translucent rotor discs on the thrust side (−b3)
    /// with a two-bladed propeller each, turning in alternate directions;
    /// its body axes on request. Sized by `arm_length`.
    fn vehicle(&mut self, v: &super::scene::Vehicle) {
        let r = v.world_from_body;
        let s = v.arm_length / 0.25;
        let (b1, b2, b3) = (r.x_axis, r.y_axis, r.z_axis);
        self.cube(
            v.position,
            r,
            Vec3::new(0.07, 0.07, 0.035) * s,
            v.body_color,
        );
        for (k, arm) in [b1, b2, -b1, -b2].into_iter().enumerate() {
            let tip = v.position + arm * v.arm_length;
            let arm_color = if k == 0 {
                [0.95, 0.35, 0.2, 1.0]
            } else {
                v.body_color
            };
            self.cylinder(v.position, tip, 0.012 * s, arm_color);
            let hub = tip - b3 * (0.03 * s);
            self.cylinder(
                hub,
                hub - b3 * (0.004 * s),
                0.1 * s,
                [v.rotor_color[0], v.rotor_color[1], v.rotor_color[2], 0.55],
            );
            let dir = if k % 2 == 0 { 1.0 } else { -1.0 };
            let ang = v.rotor_angle * dir + k as f32 * 0.7;
            let blade = glam::Mat3::from_axis_angle(b3, ang) * b1;
            let rot = Mat3::from_cols(blade, b3.cross(blade), b3);
            self.cube(
                hub - b3 * (0.006 * s),
                rot,
                Vec3::new(0.095, 0.012, 0.003) * s,
                [0.15, 0.15, 0.17, 1.0],
            );
        }
        if v.show_axes {
            let l = v.arm_length * 1.6;
            let rad = 0.008 * s;
            self.cylinder(v.position, v.position + b1 * l, rad, [0.9, 0.2, 0.2, 1.0]);
            self.cylinder(v.position, v.position + b2 * l, rad, [0.2, 0.8, 0.2, 1.0]);
            self.cylinder(v.position, v.position + b3 * l, rad, [0.25, 0.4, 0.95, 1.0]);
        }
    }

    fn push(&mut self, kind: usize, model: Mat4, color: Color) {
        self.instances[kind].push(Instance {
            model: model.to_cols_array_2d(),
            color,
        });
    }

    fn cylinder(&mut self, a: Vec3, b: Vec3, radius: f32, color: Color) {
        let axis = b - a;
        if axis.length_squared() < 1e-12 {
            return;
        }
        let z = axis.normalize();
        let x = z.any_orthonormal_vector();
        let y = z.cross(x);
        let m = Mat4::from_cols(
            (x * radius).extend(0.0),
            (y * radius).extend(0.0),
            axis.extend(0.0),
            a.extend(1.0),
        );
        self.push(CYLINDER, m, color);
    }

    /// A box of half extents `half` at `center` with orientation `rot`.
    fn cube(&mut self, center: Vec3, rot: Mat3, half: Vec3, color: Color) {
        let m = Mat4::from_cols(
            (rot.x_axis * half.x).extend(0.0),
            (rot.y_axis * half.y).extend(0.0),
            (rot.z_axis * half.z).extend(0.0),
            center.extend(1.0),
        );
        self.push(CUBE, m, color);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::{Arrow, Ball, Ground, Polyline, Segment, Vehicle};

    const RED: Color = [1.0, 0.0, 0.0, 1.0];

    fn scene() -> Scene {
        let mut s = Scene::empty(Vec3::Z);
        s.segments = vec![
            Segment {
                a: Vec3::ZERO,
                b: Vec3::new(0.0, 0.0, 1.0),
                radius: 0.1,
                color: RED,
            },
            Segment {
                a: Vec3::new(0.0, 0.0, 1.0),
                b: Vec3::new(1.0, 0.0, 1.0),
                radius: 0.1,
                color: RED,
            },
        ];
        s.balls = vec![Ball {
            center: Vec3::new(1.0, 2.0, 3.0),
            radius: 0.5,
            color: RED,
        }];
        s.arrows = vec![Arrow {
            from: Vec3::ZERO,
            to: Vec3::new(0.0, 1.0, 0.0),
            radius: 0.01,
            color: RED,
        }];
        s.lines = vec![Polyline {
            points: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            color: [0.0, 0.0, 1.0, 0.8],
            fade: true,
            width: 2.0,
        }];
        s
    }

    #[test]
    fn each_scene_item_becomes_its_instances() {
        let d = instances(&scene());
        let counts = d.instances.each_ref().map(Vec::len);
        // 1 arrow shaft; 1 ball; no body; 1 arrow head.
        assert_eq!(counts, [1, 1, 0, 1]);
        // The links are tubes from a to b with their radius, capped.
        assert_eq!(d.tubes.len(), 2);
        assert_eq!(d.tubes[1].a, [0.0, 0.0, 1.0, 0.1]);
        assert_eq!(d.tubes[1].b[..3], [1.0, 0.0, 1.0]);
        assert_eq!(
            (d.tubes[1].kind(), d.tubes[1].caps()),
            (WideLine::TUBE, (true, true))
        );
        // A ball: scaled by its radius, at its centre.
        let ball = d.instances[SPHERE][0].model;
        assert_eq!((ball[0][0], ball[1][1], ball[2][2]), (0.5, 0.5, 0.5));
        assert_eq!(ball[3], [1.0, 2.0, 3.0, 1.0]);
        // A faded polyline of 3 points, 1 m apart ~9 m away (72 px): 2 quads,
        // alpha 0 → 0.8, 2 px wide.
        assert_eq!(d.lines.len(), 2);
        assert_eq!(d.lines[0].color_a[3], 0.0);
        assert!((d.lines[1].color_b[3] - 0.8).abs() < 1e-6);
        assert_eq!(d.lines[1].b[..3], [0.0, 1.0, 0.0]);
        assert_eq!(d.lines[1].kind(), WideLine::FLAT);
        assert_eq!(d.lines[1].a[3], 2.0);
        // 101 points over 1 m (0.7 px apart): merged into quads of at least
        // MIN_PIECE_PX but the last, from the first point to the last, the
        // fade following the points kept.
        let mut s = scene();
        s.lines[0].points = (0..=100).map(|k| Vec3::X * (k as f32 * 0.01)).collect();
        let d = instances(&s);
        let focal = Scene::empty(Vec3::Z).camera.focal(540.0);
        let eye = s.camera.eye;
        assert!(d.lines.len() < 20, "{} quads", d.lines.len());
        assert_eq!(d.lines[0].a[..3], [0.0, 0.0, 0.0]);
        assert_eq!(d.lines.last().unwrap().b[..3], [1.0, 0.0, 0.0]);
        for (k, l) in d.lines.iter().enumerate() {
            let (a, b) = (Vec3::from_slice(&l.a[..3]), Vec3::from_slice(&l.b[..3]));
            let near = (a - eye).length().min((b - eye).length());
            let px = (b - a).length() * focal / near;
            assert!(
                px >= MIN_PIECE_PX || k + 1 == d.lines.len(),
                "quad {k}: {px} px"
            );
            assert!((l.color_b[3] - 0.8 * b.x).abs() < 1e-5, "{l:?}");
        }
        for w in d.lines.windows(2) {
            assert_eq!(w[0].b[..3], w[1].a[..3]);
        }
        // No ground, so no shadows even when asked for.
        let mut s = scene();
        s.shadows = true;
        let d = instances(&s);
        assert!(d.tube_shadows.is_empty() && d.casters == [0; 4]);
    }

    #[test]
    fn the_vehicle_has_its_parts_and_the_shadows_their_casters() {
        let mut s = scene();
        s.vehicle = Some(Vehicle {
            position: Vec3::new(0.0, 0.0, 2.0),
            world_from_body: Mat3::IDENTITY,
            arm_length: 0.25,
            rotor_angle: 0.3,
            body_color: RED,
            rotor_color: RED,
            show_axes: false,
        });
        s.ground = Some(Ground {
            half_size: 1.0,
            spacing: 0.5,
            color: RED,
            shift: Vec3::ZERO,
        });
        let d = instances(&s);
        // 4 arms and 4 rotor discs (+ the arrow's shaft); the ball; a body
        // and 4 blades; the arrow's head.
        assert_eq!(d.instances.each_ref().map(Vec::len), [9, 1, 5, 1]);
        // The ground: lines at −1, −0.5, 0, 0.5, 1 in both directions, each
        // in its pieces (and those cut further); its mesh after the sky's.
        let across: std::collections::BTreeSet<i32> = d
            .grid
            .iter()
            .filter(|l| l.a[0] == l.b[0])
            .map(|l| (l.a[0] * 100.0).round() as i32)
            .collect();
        assert_eq!(across.len(), 5, "{across:?}");
        assert_eq!(d.grid.len(), 5 * 2 * GRID_PIECES);
        let sky = 6 * SKY_RINGS * SKY_SECTORS;
        assert_eq!(d.background.len(), sky + 6 * GROUND_CELLS * GROUND_CELLS);
        // The ground's edge has the horizon's colour; its centre its own.
        let h = linear(s.horizon());
        let edge = d.background[sky].color;
        assert!((0..3).all(|k| (edge[k] - h[k]).abs() < 1e-6), "{edge:?}");
        let g = ground_color(&s, 1.0, 0.0);
        assert!((0..3).all(|k| (g[k] - linear(Scene::GROUND)[k]).abs() < 1e-6));
        assert!(d.casters == [0; 4] && d.tube_shadows.is_empty());
        s.shadows = true;
        let d = instances(&s);
        // Every link, the vehicle's arms, discs and body cast a shadow; the
        // blades, the ball and the arrow not.
        assert_eq!(d.casters, [8, 0, 1, 0]);
        assert_eq!(d.tube_shadows.len(), 2);
        assert!(d.tube_shadows.iter().all(|t| t.kind() == WideLine::SHADOW));
        // As they lie on the ground: the vertical link's shadow is a point.
        assert!(
            d.tube_shadows
                .iter()
                .all(|t| t.a[2] == 0.0 && t.b[2] == 0.0)
        );
        if let Some(v) = &mut s.vehicle {
            v.show_axes = true;
        }
        assert_eq!(instances(&s).instances[CYLINDER].len(), 9 + 3);
        // Rebuilding replaces, it does not append.
        let mut again = d.clone();
        again.rebuild(&scene(), 540.0);
        assert_eq!(again, instances(&scene()));
    }

    /// The background's colours against values worked out by hand: sRGB
    /// 0.5 is 0.2140 in linear light (0.04 is 0.04/12.92, below the knee);
    /// the sky is the horizon's colour at elevation 0 and the zenith's at
    /// 1, halfway in between at e = 1/4 (√e); the ground is its own colour
    /// at the origin, 0.35 darker at 2 `half`, the horizon's from 4 `half`.
    #[test]
    fn the_background_colours_are_the_formulas_by_hand() {
        let l = linear([0.5, 0.04, 1.0, 0.3]);
        assert!((l[0] - 0.21404).abs() < 1e-4, "{l:?}");
        assert!((l[1] - 0.04 / 12.92).abs() < 1e-7 && l[2] == 1.0 && l[3] == 0.3);
        let s = Scene::empty(Vec3::Z);
        let (h, top) = (linear(s.horizon()), linear(s.background));
        let close = |a: [f32; 3], b: [f32; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-6);
        assert!(close(sky_color(&s, 0.0), [h[0], h[1], h[2]]));
        assert!(close(sky_color(&s, -0.3), [h[0], h[1], h[2]]));
        assert!(close(sky_color(&s, 1.0), [top[0], top[1], top[2]]));
        let mid = [0, 1, 2].map(|k| 0.5 * (h[k] + top[k]));
        assert!(close(sky_color(&s, 0.25), mid));
        let g = linear(Scene::GROUND);
        assert!(close(ground_color(&s, 2.0, 0.0), [g[0], g[1], g[2]]));
        // At 2 half = 4: fully darkened (0.65), the fade into the horizon
        // (from 1.2 half = 2.4 to 4 half = 8) at t = 1.6/5.6 = 0.2857 of
        // its way, 3t² − 2t³ = 0.1983.
        let t = 1.6f32 / 5.6;
        let f = t * t * (3.0 - 2.0 * t);
        assert!((f - 0.1983).abs() < 1e-4);
        let at4 = [0, 1, 2].map(|k| g[k] * 0.65 * (1.0 - f) + h[k] * f);
        assert!(
            close(ground_color(&s, 2.0, 4.0), at4),
            "{:?} {at4:?}",
            ground_color(&s, 2.0, 4.0)
        );
        assert!(close(ground_color(&s, 2.0, 8.0), [h[0], h[1], h[2]]));
        assert!(close(ground_color(&s, 2.0, 30.0), [h[0], h[1], h[2]]));
        assert_eq!(
            (smoothstep(1.0, 3.0, 0.0), smoothstep(1.0, 3.0, 2.0)),
            (0.0, 0.5)
        );
        assert_eq!(smoothstep(1.0, 3.0, 5.0), 1.0);
    }
}
