//! What a run shown over time keeps besides its samples: the trail and
//! the rotors' angle.

use super::{ScenarioView, ViewOptions, v};
use crate::physics::sim::{Sample, SimError, Simulation};
use crate::render::scene::{Camera, Scene};
use glam::Vec3;

/// Recent quadrotor positions, bounded.
pub type Trail = crate::ring::Ring<Vec3>;

/// The bookkeeping of a run being shown, the same for the window, the
/// `render` command and the plot's snapshots: the trail (one point per
/// [`Playback::TRAIL_INTERVAL`] of simulated time, the last
/// [`Playback::TRAIL_POINTS`]) and the rotors' angle (visual only: they turn
/// with the thrust, [`Playback::ROTOR_RATE`]).
#[derive(Clone, Debug)]
pub struct Playback {
    trail: Trail,
    rotor_angle: f32,
    last_t: f64,
    next_trail_t: f64,
}

impl Default for Playback {
    fn default() -> Self {
        Self::new()
    }
}

impl Playback {
    /// Simulated time between two trail points, s.
    pub const TRAIL_INTERVAL: f64 = 0.02;
    /// Trail points kept: 12 s of flight.
    pub const TRAIL_POINTS: usize = 600;
    /// How fast the rotors turn per newton of thrust, rad/s/N.
    pub const ROTOR_RATE: f64 = 3.0;

    pub fn new() -> Self {
        Self {
            trail: Trail::new(Self::TRAIL_POINTS),
            rotor_angle: 0.0,
            last_t: 0.0,
            next_trail_t: 0.0,
        }
    }

    /// Forgets the run (a reset).
    pub fn clear(&mut self) {
        *self = Self::new();
    }

    pub fn trail(&self) -> &Trail {
        &self.trail
    }

    pub fn rotor_angle(&self) -> f32 {
        self.rotor_angle
    }

    /// A trail point at `x`, if `t` is past the next trail instant.
    fn trail_point(&mut self, t: f64, x: Vec3) {
        if t + 1e-9 >= self.next_trail_t {
            self.trail.push(x);
            self.next_trail_t =
                ((t / Self::TRAIL_INTERVAL + 1e-6).floor() + 1.0) * Self::TRAIL_INTERVAL;
        }
    }

    /// Steps `sim` up to simulated time `t`, laying the trail on the way
    /// (for front ends that show instants far apart).
    pub fn advance(&mut self, sim: &mut Simulation, t: f64) -> Result<(), SimError> {
        while sim.t < t - 1e-9 {
            sim.step()?;
            let x = v(&sim.state.position(&sim.model.link_len));
            self.trail_point(sim.t, x);
        }
        Ok(())
    }

    /// Takes in the instant shown next: trail, rotor angle. A sample earlier
    /// than the last one starts a new run.
    pub fn observe(&mut self, s: &Sample) {
        if s.t < self.last_t {
            self.clear();
        }
        self.trail_point(s.t, v(&s.x));
        self.rotor_angle += (s.control.f.abs() * Self::ROTOR_RATE * (s.t - self.last_t)) as f32;
        self.last_t = s.t;
    }

    /// The scene of `s` with this run's trail and rotor angle.
    pub fn scene(
        &self,
        view: &ScenarioView,
        s: &Sample,
        opts: &ViewOptions,
        camera: Camera,
    ) -> Scene {
        view.scene(s, &self.trail, self.rotor_angle, opts, camera)
    }
}
