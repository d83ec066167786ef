//! Ctrl+drag in the 3D view pulls the chain with a spring, as MuJoCo's viewer
//! does: the mouse ray picks the nearest point of a link (or the vehicle),
//! and while the button is held the spring's other end follows the mouse on
//! the plane through the grabbed point facing the camera. Pure geometry here;
//! the physics is [`crate::physics::sim::Pull`].

use crate::render::renderer::SceneRenderer;
use crate::render::scene::Scene;
use glam::{Vec2, Vec3};

/// A ray from the eye through a pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

/// The ray through `pixel` (in the view's own coordinates, origin at its
/// top-left corner) of a view `size` pixels large showing `scene`.
pub fn ray_through(scene: &Scene, size: Vec2, pixel: Vec2) -> Ray {
    let inv = SceneRenderer::view_proj(scene, size.x / size.y.max(1.0)).inverse();
    let ndc = Vec2::new(2.0 * pixel.x / size.x - 1.0, 1.0 - 2.0 * pixel.y / size.y);
    // Depth 0 and 1 are the near and far planes (DirectX-style projection).
    let near = inv.project_point3(ndc.extend(0.0));
    let far = inv.project_point3(ndc.extend(1.0));
    Ray {
        origin: near,
        dir: (far - near).normalize_or_zero(),
    }
}

/// What a Ctrl+click took hold of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grab {
    /// Link index 0..n, or n for the vehicle.
    pub link: usize,
    /// Fraction along the link from its lower joint.
    pub arm: f32,
    /// The grabbed point when it was taken, on the drag plane.
    pub point: Vec3,
}

/// The closest approach of `ray` to the segment `a`–`b`: the fraction along
/// the segment and the distance between the two lines there.
fn closest(ray: &Ray, a: Vec3, b: Vec3) -> (f32, f32) {
    let u = b - a;
    let w0 = a - ray.origin;
    let (uu, ud) = (u.dot(u), u.dot(ray.dir));
    let (uw, dw) = (u.dot(w0), ray.dir.dot(w0));
    let den = uu - ud * ud;
    let s = if den.abs() < 1e-12 * uu.max(1e-12) {
        0.0
    } else {
        ((ud * dw - uw) / den).clamp(0.0, 1.0)
    };
    let p = a + u * s;
    let t = (p - ray.origin).dot(ray.dir).max(0.0);
    (s, (ray.origin + ray.dir * t - p).length())
}

/// The link point (or the vehicle) nearest to `ray`, if within `reach`
/// (world units) of it. `ends` are the link end points `x_1 … x_n` (the
/// pivot is at the origin); the vehicle at `x_n` wins within `reach`.
pub fn pick(ray: &Ray, ends: &[Vec3], reach: f32) -> Option<Grab> {
    let n = ends.len();
    let vehicle = *ends.last()?;
    let (_, dv) = closest(ray, vehicle, vehicle);
    if dv <= reach {
        return Some(Grab {
            link: n,
            arm: 0.0,
            point: vehicle,
        });
    }
    let mut best: Option<(f32, Grab)> = None;
    let mut a = Vec3::ZERO;
    for (i, &b) in ends.iter().enumerate() {
        let (s, d) = closest(ray, a, b);
        if d <= reach && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((
                d,
                Grab {
                    link: i,
                    arm: s,
                    point: a + (b - a) * s,
                },
            ));
        }
        a = b;
    }
    best.map(|(_, g)| g)
}

/// The point at fraction `arm` of link `link` (n: the vehicle) of a chain
/// with end points `ends` (the pivot at the origin).
pub fn point_of(ends: &[Vec3], link: usize, arm: f32) -> Vec3 {
    let a = if link == 0 {
        Vec3::ZERO
    } else {
        ends[link - 1]
    };
    match ends.get(link) {
        Some(&b) => a + (b - a) * arm,
        None => a,
    }
}

/// Spring stiffness of the mouse pull, N/m: 25 cm of drag pull with about
/// the weight of the paper's vehicle and tether.
pub const PULL_STIFFNESS: f64 = 40.0;
/// Damping of the pulled point's velocity, N s/m (keeps the pull from
/// ringing at the spring's own frequency).
pub const PULL_DAMPING: f64 = 4.0;

/// Where `ray` meets the plane through `point` facing `normal`; `point`
/// itself when the ray runs along the plane.
pub fn on_plane(ray: &Ray, point: Vec3, normal: Vec3) -> Vec3 {
    let den = ray.dir.dot(normal);
    if den.abs() < 1e-6 {
        return point;
    }
    let t = (point - ray.origin).dot(normal) / den;
    ray.origin + ray.dir * t.max(0.0)
}

/// Where `ray` first meets the sphere of `radius` about the origin on its
/// half towards `up` (above the ground station), if it does: where a
/// Shift+click puts a taut reference's waypoint, at the tether's reach.
pub fn on_upper_sphere(ray: &Ray, radius: f32, up: Vec3) -> Option<Vec3> {
    // |o + t d|² = r²: t² + 2 (o·d) t + |o|² − r² = 0 (|d| = 1).
    let b = ray.origin.dot(ray.dir);
    let c = ray.origin.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    [-b - root, -b + root]
        .into_iter()
        .filter(|t| *t >= 0.0)
        .map(|t| ray.origin + ray.dir * t)
        .find(|p| p.dot(up) >= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::Camera;

    #[test]
    fn a_ray_meets_the_upper_sphere_where_the_algebra_says() {
        // From (10, 0, 3) towards −e1: the sphere of radius 5 at
        // x = √(25 − 9) = 4, the near side.
        let r = Ray {
            origin: Vec3::new(10.0, 0.0, 3.0),
            dir: Vec3::new(-1.0, 0.0, 0.0),
        };
        let p = on_upper_sphere(&r, 5.0, Vec3::Z).unwrap();
        assert!((p - Vec3::new(4.0, 0.0, 3.0)).length() < 1e-5, "{p:?}");
        // Below the ground station only: no waypoint there.
        let low = Ray {
            origin: Vec3::new(10.0, 0.0, -3.0),
            dir: Vec3::new(-1.0, 0.0, 0.0),
        };
        assert_eq!(on_upper_sphere(&low, 5.0, Vec3::Z), None);
        // A ray that misses.
        let miss = Ray {
            origin: Vec3::new(10.0, 0.0, 6.0),
            dir: Vec3::new(-1.0, 0.0, 0.0),
        };
        assert_eq!(on_upper_sphere(&miss, 5.0, Vec3::Z), None);
        // From inside (the camera within reach): the far side, ahead.
        let inside = Ray {
            origin: Vec3::new(0.0, 0.0, 1.0),
            dir: Vec3::new(0.0, 1.0, 0.0),
        };
        let p = on_upper_sphere(&inside, 5.0, Vec3::Z).unwrap();
        assert!(
            (p - Vec3::new(0.0, 24f32.sqrt(), 1.0)).length() < 1e-5,
            "{p:?}"
        );
    }
    use crate::view::UP;

    fn scene() -> Scene {
        let mut s = Scene::empty(UP);
        s.camera = Camera {
            eye: Vec3::new(0.0, -8.0, -2.5),
            target: Vec3::new(0.0, 0.0, -2.5),
            up: UP,
            fov_y: 0.8,
        };
        s
    }

    #[test]
    fn the_centre_pixel_looks_along_the_view() {
        let s = scene();
        let r = ray_through(&s, Vec2::new(400.0, 300.0), Vec2::new(200.0, 150.0));
        assert!((r.dir - Vec3::Y).length() < 1e-5, "{:?}", r.dir);
        // A pixel f·tan-offset below the centre looks at a point 1 m lower
        // at the target's depth: f = (H/2)/tan(fov/2).
        let f = 150.0 / (0.4f32).tan();
        let r = ray_through(
            &s,
            Vec2::new(400.0, 300.0),
            Vec2::new(200.0, 150.0 + f / 8.0),
        );
        let p = on_plane(&r, Vec3::new(0.0, 0.0, -2.5), Vec3::Y);
        assert!((p - Vec3::new(0.0, 0.0, -1.5)).length() < 1e-3, "{p:?}");
    }

    #[test]
    fn picks_the_link_under_the_mouse_and_the_vehicle_first() {
        let s = scene();
        let size = Vec2::new(400.0, 300.0);
        // An upright chain of 3 links of 5/3 m: x_i = −(5i/3) e3.
        let ends: Vec<Vec3> = (1..=3)
            .map(|i| Vec3::new(0.0, 0.0, -5.0 * i as f32 / 3.0))
            .collect();
        let f = 150.0 / (0.4f32).tan();
        // The pixel at z = −2.5 (link 2's middle): 0 m off the view's centre.
        let g = pick(&ray_through(&s, size, Vec2::new(200.0, 150.0)), &ends, 0.1).unwrap();
        assert_eq!(g.link, 1);
        assert!(
            (g.arm - 0.5).abs() < 1e-3 && (g.point.z + 2.5).abs() < 1e-3,
            "{g:?}"
        );
        // At the vehicle (z = −5, 2.5 m up): the vehicle.
        let up = Vec2::new(200.0, 150.0 - 2.5 * f / 8.0);
        assert_eq!(
            pick(&ray_through(&s, size, up), &ends, 0.1).unwrap().link,
            3
        );
        // Half a metre to the side of the chain: nothing.
        let side = Vec2::new(200.0 + 0.5 * f / 8.0, 150.0);
        assert_eq!(pick(&ray_through(&s, size, side), &ends, 0.1), None);
        // The grabbed point is found again from the chain.
        assert_eq!(point_of(&ends, 1, 0.5), Vec3::new(0.0, 0.0, -2.5));
        assert_eq!(point_of(&ends, 3, 0.0), ends[2]);
    }
}
