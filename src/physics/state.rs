//! The state on (S²)ⁿ × SO(3) and its tangent: `(q_i, ω_i, R, Ω)`.

use super::so3::{M3, V3, reorthonormalize};

/// Configuration and velocity of the tethered quadrotor.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Link directions `q_i ∈ S²`, ground → quadrotor (index 0 = link 1).
    pub q: Vec<V3>,
    /// Link angular velocities `ω_i` (inertial), `ω_i · q_i = 0`.
    pub omega: Vec<V3>,
    /// Attitude `R` (body → inertial): `world_from_body`.
    pub r: M3,
    /// Body rate `Ω` (body frame).
    pub big_omega: V3,
    /// `∫ e_x dt` of the flexible law's integral action (beyond the paper,
    /// `[controller.flexible] integral`): a controller state, integrated by
    /// the same RK4 steps as the plant so that it is exact at any `dt` and
    /// restored with the state. Zero, and never changed, without it.
    pub integral: V3,
    /// Rotor speeds `ω_k`, rad/s, while the rotors lag their commands
    /// (`[quadrotor.rotors] time_constant > 0`, [`crate::physics::rotors`]);
    /// empty otherwise.
    pub rotors: Vec<f64>,
}

impl State {
    /// n links straight up (`q_i = −e3`), at rest, level attitude.
    pub fn upright(n: usize) -> Self {
        Self {
            q: vec![V3::new(0.0, 0.0, -1.0); n],
            omega: vec![V3::zeros(); n],
            r: M3::identity(),
            big_omega: V3::zeros(),
            integral: V3::zeros(),
            rotors: Vec::new(),
        }
    }

    pub fn n(&self) -> usize {
        self.q.len()
    }

    /// Puts the state back on the manifold: `‖q_i‖ = 1`, `ω_i ⊥ q_i`,
    /// `RᵀR = I`. The exact flow keeps all three; RK4 leaves them off by
    /// its local error, which this removes every step so that nothing drifts.
    pub fn project(&mut self) {
        for (q, w) in self.q.iter_mut().zip(self.omega.iter_mut()) {
            *q /= q.norm();
            *w -= *q * w.dot(q);
        }
        self.r = reorthonormalize(&self.r);
    }

    /// Copies `other` into `self` without reallocating (same n).
    pub fn copy_from(&mut self, other: &State) {
        self.q.copy_from_slice(&other.q);
        self.omega.copy_from_slice(&other.omega);
        self.r = other.r;
        self.big_omega = other.big_omega;
        self.integral = other.integral;
        self.rotors.clone_from(&other.rotors);
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.q
            .iter()
            .chain(self.omega.iter())
            .all(|v| v.iter().all(|x| x.is_finite()))
            && self.r.iter().all(|x| x.is_finite())
            && self.big_omega.iter().all(|x| x.is_finite())
            && self.integral.iter().all(|x| x.is_finite())
            && self.rotors.iter().all(|x| x.is_finite())
    }

    /// Link end points `x_i = Σ_{j≤i} l_j q_j` (eqn xi) into `out`.
    pub fn link_ends(&self, link_len: &[f64], out: &mut Vec<V3>) {
        out.clear();
        let mut x = V3::zeros();
        for (q, l) in self.q.iter().zip(link_len) {
            x += q * *l;
            out.push(x);
        }
    }

    /// Quadrotor position `x = x_n`.
    pub fn position(&self, link_len: &[f64]) -> V3 {
        self.q.iter().zip(link_len).map(|(q, l)| q * *l).sum()
    }

    /// Quadrotor velocity `ẋ = Σ l_j q̇_j`, `q̇_j = ω_j × q_j`.
    pub fn velocity(&self, link_len: &[f64]) -> V3 {
        self.q
            .iter()
            .zip(&self.omega)
            .zip(link_len)
            .map(|((q, w), l)| w.cross(q) * *l)
            .sum()
    }
}
