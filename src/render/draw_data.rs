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
    /// [`WideLine::SHADOW`]).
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

    fn new(a: Vec3, b: Vec3, width: f32, kind: f32, ca: Color, cb: Color) -> Self {
        Self {
            a: a.extend(width).into(),
            b: b.extend(kind).into(),
            color_a: ca,
            color_b: cb,
        }
    }
}

/// The draw data of a scene, kept between frames so that its allocations
/// are reused ([`DrawData::rebuild`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawData {
    /// Instances of each mesh kind, indexed by [`CYLINDER`], [`SPHERE`],
    /// [`CUBE`], [`CONE`].
    pub instances: [Vec<Instance>; 4],
    /// How many instances at the start of each kind cast a shadow (the
    /// joints, the pivot, the vehicle; not the arrows).
    pub casters: [usize; 4],
    /// The tether's links, shaded rods.
    pub tubes: Vec<WideLine>,
    /// Their shadows (when the scene has shadows).
    pub tube_shadows: Vec<WideLine>,
    /// The polylines, one quad per segment.
    pub lines: Vec<WideLine>,
}

/// Index of the cylinder instances in [`DrawData::instances`] (arms, shafts).
pub const CYLINDER: usize = 0;
/// Index of the sphere instances (joints, the pivot, targets).
pub const SPHERE: usize = 1;
/// Index of the box instances (the body, the blades).
pub const CUBE: usize = 2;
/// Index of the cone instances (arrow heads).
pub const CONE: usize = 3;

/// The draw data of `scene`: what the renderer uploads.
pub fn instances(scene: &Scene) -> DrawData {
    let mut d = DrawData::default();
    d.rebuild(scene);
    d
}

impl DrawData {
    /// Replaces the contents with the draw data of `scene` (keeping the
    /// allocations).
    pub fn rebuild(&mut self, scene: &Scene) {
        for m in &mut self.instances {
            m.clear();
        }
        self.tubes.clear();
        self.tube_shadows.clear();
        self.lines.clear();
        let shadows = scene.shadows && scene.ground.is_some();

        for s in &scene.segments {
            if (s.b - s.a).length_squared() < 1e-12 {
                continue;
            }
            self.tubes.push(WideLine::new(
                s.a,
                s.b,
                s.radius,
                WideLine::TUBE,
                s.color,
                s.color,
            ));
            if shadows {
                let c = [0.0; 4];
                self.tube_shadows
                    .push(WideLine::new(s.a, s.b, s.radius, WideLine::SHADOW, c, c));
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
        if let Some(v) = scene.vehicle {
            self.vehicle(&v);
        }
        self.casters = self.instances.each_ref().map(Vec::len);
        if !shadows {
            self.casters = [0; 4];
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
            for k in 1..n {
                let (mut ca, mut cb) = (pl.color, pl.color);
                if pl.fade {
                    ca[3] *= (k - 1) as f32 / (n - 1) as f32;
                    cb[3] *= k as f32 / (n - 1) as f32;
                }
                self.lines.push(WideLine::new(
                    pl.points[k - 1],
                    pl.points[k],
                    pl.width,
                    WideLine::FLAT,
                    ca,
                    cb,
                ));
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
        // The links are tubes from a to b with their radius.
        assert_eq!(d.tubes.len(), 2);
        assert_eq!(d.tubes[1].a, [0.0, 0.0, 1.0, 0.1]);
        assert_eq!(d.tubes[1].b, [1.0, 0.0, 1.0, WideLine::TUBE]);
        // A ball: scaled by its radius, at its centre.
        let ball = d.instances[SPHERE][0].model;
        assert_eq!((ball[0][0], ball[1][1], ball[2][2]), (0.5, 0.5, 0.5));
        assert_eq!(ball[3], [1.0, 2.0, 3.0, 1.0]);
        // A faded polyline of 3 points: 2 quads, alpha 0 → 0.8, 2 px wide.
        assert_eq!(d.lines.len(), 2);
        assert_eq!(d.lines[0].color_a[3], 0.0);
        assert!((d.lines[1].color_b[3] - 0.8).abs() < 1e-6);
        assert_eq!(d.lines[1].b, [0.0, 1.0, 0.0, WideLine::FLAT]);
        assert_eq!(d.lines[1].a[3], 2.0);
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
        // and 4 blades; the arrow's head. The ground is drawn per pixel.
        assert_eq!(d.instances.each_ref().map(Vec::len), [9, 1, 5, 1]);
        assert!(d.casters == [0; 4] && d.tube_shadows.is_empty());
        s.shadows = true;
        let d = instances(&s);
        // Every link, joint and vehicle part casts a shadow; the arrow not.
        assert_eq!(d.casters, [8, 1, 5, 0]);
        assert_eq!(d.tube_shadows.len(), 2);
        assert_eq!(d.tube_shadows[0].b[3], WideLine::SHADOW);
        if let Some(v) = &mut s.vehicle {
            v.show_axes = true;
        }
        assert_eq!(instances(&s).instances[CYLINDER].len(), 9 + 3);
        // Rebuilding replaces, it does not append.
        let mut again = d.clone();
        again.rebuild(&scene());
        assert_eq!(again, instances(&scene()));
    }
}
