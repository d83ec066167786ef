//! SPEC §8's ground: the contact of the tether's nodes and the vehicle
//! with a horizontal plane (a spring-damper normal force, regularized
//! Coulomb friction), and the friction moment on a vehicle resting on it.

use super::so3::{E3, V3};

/// `[ground]` (SPEC §8): a horizontal plane `height` above the anchor's
/// mean position ([`crate::physics::environment::Anchor::datum`]: a fixed datum, so a heaving deck's
/// ground is the sea, not the deck), pushing back on the tether's joints
/// and the vehicle that go below it with a spring-damper, and holding them
/// with regularized Coulomb friction. Contact is at the nodes (the joints
/// and the vehicle), not along the links: a link's mass is at its two
/// ends for the contact as it is for the joint forces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    /// m, along −e3 from the anchor's mean position.
    pub height: f64,
    /// N/m per metre of tether at a joint (half of each adjacent link),
    /// and N/m at the vehicle.
    pub stiffness: f64,
    /// N s/m, per metre of tether as `stiffness`.
    pub damping: f64,
    /// Coulomb coefficient μ.
    pub friction: f64,
}

impl Ground {
    /// The speed below which Coulomb friction is regularized (linear in
    /// the slip), m/s: friction is continuous and the step stays explicit.
    pub const SLIP: f64 = 0.01;

    /// The contact force on a node at `x` moving at `v` (inertial) over the
    /// ground at `z = z_ground` (e3 down), for a node standing for `share`
    /// metres of tether (1 for the vehicle): the normal force
    /// `max(0, share (k δ + c ż))` with δ the depth below the ground, and
    /// friction `−μ N v_t / √(|v_t|² + SLIP²)`; zero above the ground.
    pub fn contact(&self, z_ground: f64, x: &V3, v: &V3, share: f64) -> V3 {
        let depth = x.z - z_ground;
        if depth <= 0.0 {
            return V3::zeros();
        }
        let normal = (share * (self.stiffness * depth + self.damping * v.z)).max(0.0);
        let slip = V3::new(v.x, v.y, 0.0);
        let friction = slip
            * (-self.friction * normal / (slip.norm_squared() + Self::SLIP * Self::SLIP).sqrt());
        friction - E3 * normal
    }

    /// The radius of the vehicle's footprint on the ground, m (its legs or
    /// arms: where friction acts against its turning).
    pub const FOOTPRINT: f64 = 0.15;

    /// The friction moment on a vehicle pressed onto the ground with
    /// `normal` N (the normal part of [`Ground::contact`]) while it turns at
    /// `Ω` (body): regularized Coulomb friction at its footprint,
    /// `−μ N r Ω / √(|Ω|² + (SLIP/r)²)`, so that a vehicle down with its
    /// rotors off stops turning instead of spinning on forever (the contact
    /// is at its centre, so the contact force alone has no moment). Its
    /// power `M·Ω ≤ 0` is part of `ground_power`.
    pub fn moment(&self, normal: f64, big_omega: &V3) -> V3 {
        if normal <= 0.0 {
            return V3::zeros();
        }
        let r = Self::FOOTPRINT;
        let slip = Self::SLIP / r;
        big_omega * (-self.friction * normal * r / (big_omega.norm_squared() + slip * slip).sqrt())
    }
}
