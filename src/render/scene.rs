//! The renderer's input: a small, plain description of what to draw. It is
//! built from a physics snapshot elsewhere (`crate::view`); the renderer
//! never sees physics types. f32 and glam only.

use glam::{Mat3, Vec3};

/// An sRGB colour with alpha, components in [0, 1].
pub type Color = [f32; 4];

/// One tether link: a capsule-like cylinder from `a` to `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub a: Vec3,
    pub b: Vec3,
    pub radius: f32,
    pub color: Color,
}

/// The quadrotor: position, attitude (`world_from_body`), size and rotor phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vehicle {
    pub position: Vec3,
    pub world_from_body: Mat3,
    /// Distance from the centre to a rotor axis, m.
    pub arm_length: f32,
    /// Rotor angle, rad (advanced with the thrust by the caller).
    pub rotor_angle: f32,
    pub body_color: Color,
    pub rotor_color: Color,
    /// Draw the body axes b1 (red), b2 (green), b3 (blue).
    pub show_axes: bool,
}

/// A polyline `width` pixels wide, drawn as screen-space quads with an
/// anti-aliased edge (a software adapter has no MSAA); alpha fades linearly
/// from 0 (first point) to the colour's alpha (last point) when `fade` is
/// set: a trail.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    pub points: Vec<Vec3>,
    pub color: Color,
    pub fade: bool,
    pub width: f32,
}

impl Polyline {
    /// Width of the thin lines (path, trail, streaks), pixels.
    pub const THIN: f32 = 1.5;
}

/// An arrow from `from` to `to` (shaft and head).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    pub from: Vec3,
    pub to: Vec3,
    pub radius: f32,
    pub color: Color,
}

/// A marker sphere (joints, the pivot, a target point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    pub center: Vec3,
    pub radius: f32,
    pub color: Color,
}

/// A perspective camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view, rad.
    pub fov_y: f32,
}

impl Camera {
    /// Projection × view for a target of `aspect` = width / height (depth
    /// 0 at the near plane, 1 at the far one).
    pub fn view_proj(&self, aspect: f32) -> glam::Mat4 {
        let dist = (self.eye - self.target).length().max(1e-3);
        let proj = glam::camera::rh::proj::directx::perspective(
            self.fov_y,
            aspect.max(1e-3),
            dist * 0.01,
            dist * 20.0,
        );
        proj * self.view()
    }

    /// The view matrix (world → camera, looking down −z).
    pub fn view(&self) -> glam::Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// Where `p` lands in a `size` = (width, height) picture, from its
    /// top-left corner, in the picture's units; `None` behind the camera.
    pub fn project(&self, p: Vec3, size: glam::Vec2) -> Option<glam::Vec2> {
        let c = self.view_proj(size.x / size.y.max(1e-6)) * p.extend(1.0);
        (c.w > 1e-6).then(|| {
            glam::Vec2::new(
                (c.x / c.w + 1.0) * 0.5 * size.x,
                (1.0 - c.y / c.w) * 0.5 * size.y,
            )
        })
    }

    /// Pixels per metre at unit distance in a picture `height` tall.
    pub fn focal(&self, height: f32) -> f32 {
        0.5 * height / (0.5 * self.fov_y).tan()
    }
}

/// The ground: the plane normal to `up` through the origin, shaded and
/// fading into the sky with distance, with a grid (colour `color`) on a
/// square of `half_size` around the origin, lines every `spacing`, shifted
/// by `-shift` (modulo `spacing`, in the plane): a view that follows a
/// moving ground station sets `shift` to the station's position, so the
/// grid stays where the ground is and scrolls by. Drawn per pixel with
/// anti-aliased lines (no line geometry).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    pub half_size: f32,
    pub spacing: f32,
    pub color: Color,
    pub shift: Vec3,
}

/// Everything one frame shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub segments: Vec<Segment>,
    pub balls: Vec<Ball>,
    pub vehicle: Option<Vehicle>,
    pub lines: Vec<Polyline>,
    pub arrows: Vec<Arrow>,
    pub ground: Option<Ground>,
    pub camera: Camera,
    /// World "up" (lighting and the ground use it).
    pub up: Vec3,
    /// The sky at the zenith; the horizon is [`Scene::horizon`].
    pub background: Color,
    /// The tether, its joints and the vehicle projected straight down onto
    /// the ground plane, darker than the ground (the ground must be set).
    pub shadows: bool,
}

impl Scene {
    /// An empty scene looking at the origin.
    pub fn empty(up: Vec3) -> Self {
        Self {
            segments: Vec::new(),
            balls: Vec::new(),
            vehicle: None,
            lines: Vec::new(),
            arrows: Vec::new(),
            ground: None,
            camera: Camera {
                eye: Vec3::new(5.0, -8.0, 0.0) + up * 3.0,
                target: Vec3::ZERO,
                up,
                fov_y: 0.8,
            },
            up,
            background: [0.09, 0.10, 0.13, 1.0],
            shadows: false,
        }
    }

    /// The sky's colour at the horizon (and where the ground fades to).
    pub fn horizon(&self) -> Color {
        let b = self.background;
        [
            b[0] * 0.55 + 0.45 * 0.36,
            b[1] * 0.55 + 0.45 * 0.40,
            b[2] * 0.55 + 0.45 * 0.47,
            b[3],
        ]
    }

    /// The ground's own colour, near the origin.
    pub const GROUND: Color = [0.27, 0.29, 0.28, 1.0];
    /// What a shadow does to the ground under it (linear light).
    pub const SHADOW: f32 = 0.35;
}
