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

/// A polyline; alpha fades linearly from `fade_from` (first point) to the
/// colour's alpha (last point) when `fade` is set: a trail.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    pub points: Vec<Vec3>,
    pub color: Color,
    pub fade: bool,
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

/// The ground grid: a square of `half_size` around the origin in the plane
/// normal to `up` through the origin, lines every `spacing`, shifted by
/// `-shift` (modulo `spacing`, in the plane): a view that follows a moving
/// ground station sets `shift` to the station's position, so the grid stays
/// where the ground is and scrolls by.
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
    pub background: Color,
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
        }
    }
}
