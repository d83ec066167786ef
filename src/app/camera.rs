//! The orbit camera of the window: orbit (drag), zoom (wheel), pan (right or
//! middle drag), follow the quadrotor, reset; every change eases in.

use crate::render::scene::Camera;
use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose {
    target: Vec3,
    yaw: f32,
    pitch: f32,
    distance: f32,
}

/// Orbit about a target with world up `−e3`.
#[derive(Clone, Debug)]
pub struct OrbitCamera {
    current: Pose,
    goal: Pose,
    home: Pose,
    up: Vec3,
    fov_y: f32,
}

impl OrbitCamera {
    pub fn new(c: Camera) -> Self {
        let d = c.eye - c.target;
        let distance = d.length().max(1e-3);
        let up = c.up.normalize();
        // Horizontal basis with x = e1, y = e2 (up = −e3).
        let pitch = (d.dot(up) / distance).clamp(-1.0, 1.0).asin();
        let yaw = d.y.atan2(d.x);
        let home = Pose {
            target: c.target,
            yaw,
            pitch,
            distance,
        };
        Self {
            current: home,
            goal: home,
            home,
            up,
            fov_y: c.fov_y,
        }
    }

    fn eye_of(&self, p: &Pose) -> Vec3 {
        let (cp, sp) = (p.pitch.cos(), p.pitch.sin());
        p.target + (Vec3::new(cp * p.yaw.cos(), cp * p.yaw.sin(), 0.0) + self.up * sp) * p.distance
    }

    pub fn camera(&self) -> Camera {
        Camera {
            eye: self.eye_of(&self.current),
            target: self.current.target,
            up: self.up,
            fov_y: self.fov_y,
        }
    }

    /// Drag by `(dx, dy)` pixels: orbit.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.goal.yaw -= dx * 0.008;
        self.goal.pitch = (self.goal.pitch + dy * 0.008).clamp(-1.45, 1.45);
    }

    /// Pan by `(dx, dy)` pixels in the view plane.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let eye = self.eye_of(&self.goal);
        let fwd = (self.goal.target - eye).normalize();
        let right = fwd.cross(self.up).normalize_or_zero();
        let up = right.cross(fwd);
        let k = self.goal.distance * 0.0015;
        self.goal.target += (-right * dx + up * dy) * k;
    }

    /// Wheel: positive zooms in.
    pub fn zoom(&mut self, delta: f32) {
        self.goal.distance = (self.goal.distance * (-delta * 0.002).exp()).clamp(0.2, 500.0);
    }

    pub fn follow(&mut self, p: Vec3) {
        self.goal.target = p;
    }

    pub fn reset(&mut self) {
        self.goal = self.home;
    }

    /// Eases the view towards the goal over `dt` seconds (time constant 80 ms).
    pub fn update(&mut self, dt: f32) {
        let k = 1.0 - (-dt / 0.08).exp();
        let (c, g) = (&mut self.current, &self.goal);
        c.target += (g.target - c.target) * k;
        c.yaw += (g.yaw - c.yaw) * k;
        c.pitch += (g.pitch - c.pitch) * k;
        c.distance += (g.distance - c.distance) * k;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_camera_round_trips_and_eases() {
        let c = Camera {
            eye: Vec3::new(3.0, -4.0, -2.0),
            target: Vec3::new(0.0, 0.0, -1.0),
            up: Vec3::new(0.0, 0.0, -1.0),
            fov_y: 0.8,
        };
        let mut o = OrbitCamera::new(c);
        assert!((o.camera().eye - c.eye).length() < 1e-4);
        o.zoom(100.0);
        o.update(0.016);
        let d1 = (o.camera().eye - o.camera().target).length();
        assert!(d1 < (c.eye - c.target).length(), "zoom moves in");
        for _ in 0..200 {
            o.update(0.016);
        }
        o.reset();
        for _ in 0..200 {
            o.update(0.016);
        }
        assert!((o.camera().eye - c.eye).length() < 1e-3);
    }
}
