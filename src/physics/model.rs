//! Physical parameters of the tethered quadrotor and the fixed inertia terms
//! `M_ij`, `M_gi` of Section II-A.

use super::so3::{M3, V3};
use nalgebra::Matrix3;

/// Standard gravity, m/s² (SPEC §1).
pub const GRAVITY: f64 = 9.81;

/// Mass properties of the quadrotor and of the n links. A `Model` that exists
/// is a valid one: every mass and length is finite and > 0, n ≥ 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Quadrotor mass `m`, kg.
    pub m: f64,
    /// Quadrotor inertia `J` (body frame), kg m².
    pub j: M3,
    /// `J⁻¹`, kept to avoid a solve per step.
    pub j_inv: M3,
    /// Link masses `m_i`, kg (index 0 = link 1, at the ground).
    pub link_mass: Vec<f64>,
    /// Link lengths `l_i`, m.
    pub link_len: Vec<f64>,
    /// Gravity `g`, m/s², acting along `+e3`.
    pub g: f64,
    /// `M_gi = m + m_i/2 + Σ_{p>i} m_p` (eqn U).
    pub m_g: Vec<f64>,
    /// `l̈_i / l_i`, the same for every link: 0 for links of fixed length;
    /// a winch paying the rigid chain out or in (SPEC §8) sets it at every
    /// evaluation. The O(n) sweep reads `‖ω_i‖² − l̈_i/l_i` where the fixed
    /// chain has `‖ω_i‖²` (see [`crate::physics::dynamics`]).
    pub stretch_accel: f64,
    /// `l̇_i / l_i`, likewise (0 for links of fixed length): the joints'
    /// velocities carry `l̇ q` (the drag's and the ground's points).
    pub stretch_rate: f64,
    /// The tether's unstretched length paid out, m: `Σ l_i` of the paper's
    /// links, the drum's `L` on a winch, an elastic tether's rest length
    /// (whose `link_len` are its segments' current, stretched lengths).
    /// What a controller schedules on (SPEC §8's LQR over `L`).
    pub nominal_length: f64,
}

/// Why a set of parameters cannot describe a tethered quadrotor.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("the tether needs at least one link")]
    NoLinks,
    #[error("link_masses and link_lengths have different lengths ({0} vs {1})")]
    LengthMismatch(usize, usize),
    #[error("{what} must be finite and > 0, got {value}")]
    NonPositive { what: String, value: f64 },
    #[error("the inertia matrix must be symmetric positive definite")]
    BadInertia,
    #[error("masses and lengths this large overflow (m_T g L = {0:e})")]
    TooLarge(f64),
}

fn positive(what: impl Into<String>, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::NonPositive {
            what: what.into(),
            value,
        })
    }
}

impl Model {
    /// Builds a model; the inertia is given as its diagonal (principal axes).
    pub fn new(
        m: f64,
        inertia_diag: [f64; 3],
        link_mass: Vec<f64>,
        link_len: Vec<f64>,
    ) -> Result<Self, ModelError> {
        positive("quadrotor mass", m)?;
        for (k, v) in inertia_diag.iter().enumerate() {
            positive(format!("inertia[{k}]"), *v)?;
        }
        if link_mass.is_empty() {
            return Err(ModelError::NoLinks);
        }
        if link_mass.len() != link_len.len() {
            return Err(ModelError::LengthMismatch(link_mass.len(), link_len.len()));
        }
        for (i, (mi, li)) in link_mass.iter().zip(&link_len).enumerate() {
            positive(format!("mass of link {}", i + 1), *mi)?;
            positive(format!("length of link {}", i + 1), *li)?;
        }
        // Every term of the dynamics is a product of a few of these: keep
        // the largest such scale (and its square, in the LQR) finite.
        let scale = (m + link_mass.iter().sum::<f64>()) * GRAVITY * link_len.iter().sum::<f64>();
        if !(scale * scale).is_finite() {
            return Err(ModelError::TooLarge(scale));
        }
        let j = Matrix3::from_diagonal(&V3::new(inertia_diag[0], inertia_diag[1], inertia_diag[2]));
        let j_inv = j.try_inverse().ok_or(ModelError::BadInertia)?;
        let n = link_mass.len();
        let mut m_g = vec![0.0; n];
        let mut above = 0.0; // Σ_{p>i} m_p
        for i in (0..n).rev() {
            m_g[i] = m + 0.5 * link_mass[i] + above;
            above += link_mass[i];
        }
        Ok(Self {
            m,
            j,
            j_inv,
            link_mass,
            g: GRAVITY,
            m_g,
            stretch_accel: 0.0,
            stretch_rate: 0.0,
            nominal_length: link_len.iter().sum(),
            link_len,
        })
    }

    /// A tether of `n` equal links of total mass and length.
    pub fn uniform(
        m: f64,
        inertia_diag: [f64; 3],
        n: usize,
        tether_mass: f64,
        tether_len: f64,
    ) -> Result<Self, ModelError> {
        if n == 0 {
            return Err(ModelError::NoLinks);
        }
        Self::new(
            m,
            inertia_diag,
            vec![tether_mass / n as f64; n],
            vec![tether_len / n as f64; n],
        )
    }

    /// Sets every link's length from `lengths` and every link's mass to
    /// `mass`, with `M_gi` to match, in place (the elastic tether's rigid
    /// view at each evaluation: no allocation). Lengths and mass must be
    /// finite and > 0, as [`Model::new`] checks; the caller guarantees it.
    pub fn set_links(&mut self, lengths: impl Iterator<Item = f64>, mass: f64) {
        for (l, new) in self.link_len.iter_mut().zip(lengths) {
            *l = new;
        }
        let n = self.link_mass.len();
        let mut above = 0.0;
        for i in (0..n).rev() {
            self.link_mass[i] = mass;
            self.m_g[i] = self.m + 0.5 * mass + above;
            above += mass;
        }
    }

    /// Number of links n.
    pub fn n(&self) -> usize {
        self.link_mass.len()
    }

    /// Total tether mass `Σ m_i`.
    pub fn tether_mass(&self) -> f64 {
        self.link_mass.iter().sum()
    }

    /// Total mass `m_T = m + Σ m_i`.
    pub fn total_mass(&self) -> f64 {
        self.m + self.tether_mass()
    }

    /// Total tether length `Σ l_i`.
    pub fn tether_length(&self) -> f64 {
        self.link_len.iter().sum()
    }

    /// `M_ij` of (eqn KE) (i, j zero-based). O(n); used by tests and the
    /// linearization, never inside a step.
    pub fn m_ij(&self, i: usize, j: usize) -> f64 {
        let above: f64 = self.link_mass[i.max(j) + 1..].iter().sum();
        let k = i.max(j);
        if i == j {
            (self.m + self.link_mass[i] / 3.0 + above) * self.link_len[i] * self.link_len[i]
        } else {
            (self.m + 0.5 * self.link_mass[k] + above) * self.link_len[i] * self.link_len[j]
        }
    }

    /// The dense n × n matrix of the `M_ij` (reference computations only).
    pub fn inertia_matrix(&self) -> nalgebra::DMatrix<f64> {
        let n = self.n();
        nalgebra::DMatrix::from_fn(n, n, |i, j| self.m_ij(i, j))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn m_ij_matches_paper_for_one_link() {
        let m = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 1, 0.3, 5.0).unwrap();
        // M11 = (m + m1/3) l², Mg1 = m + m1/2.
        assert!((m.m_ij(0, 0) - (0.755 + 0.1) * 25.0).abs() < 1e-12);
        assert!((m.m_g[0] - (0.755 + 0.15)).abs() < 1e-12);
    }

    #[test]
    fn off_diagonal_uses_outer_link() {
        let m = Model::new(1.0, [1.0; 3], vec![0.1, 0.2, 0.3], vec![1.0, 2.0, 3.0]).unwrap();
        // M_21 = (m + m_2/2 + m_3) l_2 l_1
        assert!((m.m_ij(1, 0) - (1.0 + 0.1 + 0.3) * 2.0).abs() < 1e-12);
        assert_eq!(m.m_ij(0, 1), m.m_ij(1, 0));
        // M_g1 = m + m1/2 + m2 + m3
        assert!((m.m_g[0] - (1.0 + 0.05 + 0.5)).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_values() {
        assert!(Model::new(-1.0, [1.0; 3], vec![1.0], vec![1.0]).is_err());
        assert!(Model::new(1.0, [1.0; 3], vec![], vec![]).is_err());
        assert!(Model::new(1.0, [1.0, f64::NAN, 1.0], vec![1.0], vec![1.0]).is_err());
        assert!(Model::new(1.0, [1.0; 3], vec![1.0], vec![0.0]).is_err());
    }
}
