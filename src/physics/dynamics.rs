//! Equations of motion of the tethered quadrotor: eqns (qiddot_M) / (widot)
//! for the chain and (Wdot) for the attitude.
//!
//! The 3n × 3n system of eqn (qiddot_M) is solved in O(n) by an
//! articulated-body sweep along the chain (Featherstone's idea, specialised
//! to thin rods on ball joints). For the subsystem "link i and everything
//! above it", the force `G_{i−1}` it exerts on joint i−1 is affine in that
//! joint's acceleration: `G_{i−1} = −Â_i ẍ_{i−1} + ĉ_i`, starting from the
//! quadrotor, `Â_{n+1} = m I`, `ĉ_{n+1} = u + m g e3`. A backward pass
//! computes `Â_i, ĉ_i`; a forward pass from the fixed pivot (`ẍ_0 = 0`)
//! recovers every `ω̇_i`, the link accelerations and every joint force.
//! [`dense_omega_dot`] solves the paper's dense system directly; tests hold
//! the two to 1e-10.
//!
//! Per link i (mass `m_i`, length `l_i`, `a = ẍ_{i−1}`), moments about the
//! lower joint give
//! `[(m_i l_i/3) I − l_i q̂ Â q̂] ω̇_i = q̂ [ĉ + l_i‖ω_i‖² Â q + (m_i/2) g e3 − (Â + m_i/2 I) a]`,
//! the rod's Newton equation `m_i (a + l_i q̈_i/2) = G_i − G_{i−1} + m_i g e3`,
//! with `q̈_i = ω̇_i × q_i − ‖ω_i‖² q_i`.

use super::model::Model;
use super::so3::{E3, M3, V3, hat};
use nalgebra::{DMatrix, DVector, SMatrix};

type Cols<const K: usize> = SMatrix<f64, 3, K>;

/// Scratch space of the O(n) sweep for K right-hand sides at once: K = 1 for
/// the dynamics, K = 4 for the affine map `ẍ(u) = ẍ(0) + B u` that the
/// flexible controller needs (eqn xddotFT). Allocated once, reused by every
/// step: no heap allocation inside a physics step.
#[derive(Clone, Debug)]
pub struct ChainSolver<const K: usize> {
    /// `ω̇_i = D_i ẍ_{i−1} + d_i`.
    d_mat: Vec<M3>,
    d_vec: Vec<Cols<K>>,
    /// `q̈_i = S_i ẍ_{i−1} + σ_i`.
    s_mat: Vec<M3>,
    sigma: Vec<Cols<K>>,
    /// `a_hat[j]`, `c_hat[j]`: the articulated inertia of everything above
    /// joint j, `G_j = −a_hat[j] ẍ_j + c_hat[j]` (j = n: the quadrotor alone,
    /// j = 0: the whole tether seen from the pivot).
    a_hat: Vec<M3>,
    c_hat: Vec<Cols<K>>,
}

impl<const K: usize> ChainSolver<K> {
    pub fn new(n: usize) -> Self {
        Self {
            d_mat: vec![M3::zeros(); n],
            d_vec: vec![Cols::<K>::zeros(); n],
            s_mat: vec![M3::zeros(); n],
            sigma: vec![Cols::<K>::zeros(); n],
            a_hat: vec![M3::zeros(); n + 1],
            c_hat: vec![Cols::<K>::zeros(); n + 1],
        }
    }

    fn resize(&mut self, n: usize) {
        if self.d_mat.len() != n {
            *self = Self::new(n);
        }
    }

    /// Backward pass from the quadrotor to the pivot. `top` is `ĉ_{n+1}`;
    /// gravity and the centripetal terms are added to column 0 only.
    fn backward(&mut self, model: &Model, q: &[V3], omega: &[V3], top: Cols<K>) {
        let n = q.len();
        self.resize(n);
        let mut a = M3::identity() * model.m;
        let mut c = top;
        self.a_hat[n] = a;
        self.c_hat[n] = c;
        for i in (0..n).rev() {
            let (mi, li) = (model.link_mass[i], model.link_len[i]);
            let qh = hat(&q[i]);
            let w2 = omega[i].norm_squared();
            let k = M3::identity() * (mi * li / 3.0) - qh * a * qh * li;
            // K is SPD for m_i > 0 (the model guarantees it): this cannot fail
            // on a valid state; a NaN state propagates and is caught upstream.
            let k_inv = k
                .try_inverse()
                .unwrap_or_else(|| M3::from_element(f64::NAN));
            let h = a + M3::identity() * (0.5 * mi);
            let mut rhs = c;
            let bias = a * q[i] * (li * w2) + E3 * (0.5 * mi * model.g);
            {
                let mut col = rhs.column_mut(0);
                col += bias;
            }
            let kq = k_inv * qh;
            let d_mat = -(kq * h);
            let d_vec = kq * rhs;
            let s_mat = -(qh * d_mat);
            let mut sigma = -(qh * d_vec);
            {
                let mut col = sigma.column_mut(0);
                col -= q[i] * w2;
            }
            a += M3::identity() * mi + h * s_mat * li;
            // Symmetrise: Â is symmetric in exact arithmetic.
            a = (a + a.transpose()) * 0.5;
            c -= h * sigma * li;
            {
                let mut col = c.column_mut(0);
                col += E3 * (mi * model.g);
            }
            self.d_mat[i] = d_mat;
            self.d_vec[i] = d_vec;
            self.s_mat[i] = s_mat;
            self.sigma[i] = sigma;
            self.a_hat[i] = a;
            self.c_hat[i] = c;
        }
    }
}

/// Accelerations and internal forces of the chain for one thrust `u`.
#[derive(Clone, Debug, Default)]
pub struct ChainAccel {
    /// `ω̇_i`.
    pub omega_dot: Vec<V3>,
    /// `G_i`, the force on link i from what is above joint i (link i+1 or the
    /// quadrotor), i = 0..n; `G_0` is the force link 1 puts on the pivot.
    pub joint_force: Vec<V3>,
    /// Quadrotor acceleration `ẍ = ẍ_n`.
    pub x_ddot: V3,
}

impl ChainAccel {
    pub fn new(n: usize) -> Self {
        Self {
            omega_dot: vec![V3::zeros(); n],
            joint_force: vec![V3::zeros(); n + 1],
            x_ddot: V3::zeros(),
        }
    }

    /// Tension at the quadrotor joint, `T = −λ · q_n` with `λ = −G_n` the
    /// force of the tether on the quadrotor (SPEC §1; eqn T for n = 1).
    pub fn tension(&self, q: &[V3]) -> f64 {
        let n = q.len();
        self.joint_force[n].dot(&q[n - 1])
    }

    /// Axial force at the middle of link i (> 0: stretched), the mean of the
    /// tensions at its two ends; what the renderer colors the link by.
    pub fn link_tension(&self, q: &[V3], i: usize) -> f64 {
        0.5 * (self.joint_force[i] + self.joint_force[i + 1]).dot(&q[i])
    }
}

/// The dynamics evaluator: holds the scratch space of the sweeps.
#[derive(Clone, Debug)]
pub struct Dynamics {
    one: ChainSolver<1>,
    affine: ChainSolver<4>,
}

impl Dynamics {
    pub fn new(n: usize) -> Self {
        Self {
            one: ChainSolver::new(n),
            affine: ChainSolver::new(n),
        }
    }

    /// Eqn (widot) for every link, with the inertial thrust `u` on the
    /// quadrotor, solved in O(n). Also fills the joint forces and `ẍ`.
    pub fn chain(&mut self, model: &Model, q: &[V3], omega: &[V3], u: &V3, out: &mut ChainAccel) {
        let n = q.len();
        if out.omega_dot.len() != n {
            *out = ChainAccel::new(n);
        }
        let top = u + E3 * (model.m * model.g);
        let s = &mut self.one;
        s.backward(model, q, omega, top);
        // Forward pass from the fixed pivot.
        let mut a = V3::zeros();
        out.joint_force[0] = s.c_hat[0];
        for i in 0..n {
            let wd = s.d_mat[i] * a + s.d_vec[i];
            let qdd = s.s_mat[i] * a + s.sigma[i];
            a += qdd * model.link_len[i];
            out.omega_dot[i] = wd;
            out.joint_force[i + 1] = -(s.a_hat[i + 1] * a) + s.c_hat[i + 1];
        }
        out.x_ddot = a;
    }

    /// Eqn (xddotFT) in the form `ẍ = ẍ₀ + B_x u`, i.e. `𝓕 = −ẍ₀` and
    /// `𝓑 = −B_x`: one backward pass with four right-hand sides, O(n).
    pub fn x_ddot_affine(&mut self, model: &Model, q: &[V3], omega: &[V3]) -> (V3, M3) {
        let mut top = SMatrix::<f64, 3, 4>::zeros();
        top.set_column(0, &(E3 * (model.m * model.g)));
        top.fixed_view_mut::<3, 3>(0, 1).copy_from(&M3::identity());
        let s = &mut self.affine;
        s.backward(model, q, omega, top);
        let mut a = SMatrix::<f64, 3, 4>::zeros();
        for i in 0..q.len() {
            let qdd = s.s_mat[i] * a + s.sigma[i];
            a += qdd * model.link_len[i];
        }
        let x0 = a.column(0).into_owned();
        let b = a.fixed_view::<3, 3>(0, 1).into_owned();
        (x0, b)
    }
}

/// Eqn (Wdot): `Ω̇ = J⁻¹ (M − Ω × JΩ)`.
pub fn body_rate_dot(model: &Model, big_omega: &V3, moment: &V3) -> V3 {
    model.j_inv * (moment - big_omega.cross(&(model.j * big_omega)))
}

/// Reference solution of the paper's dense system, eqn (qiddot_M) with
/// `𝓜(q)` of eqn (MMq) and `𝓖_i` of eqn (GGi), by LU: O(n³). Returns `ω̇_i =
/// q_i × q̈_i`. For tests and as documentation; never used in a step.
pub fn dense_omega_dot(model: &Model, q: &[V3], omega: &[V3], u: &V3) -> Vec<V3> {
    let n = q.len();
    let mut mm = DMatrix::<f64>::zeros(3 * n, 3 * n);
    let mut rhs = DVector::<f64>::zeros(3 * n);
    for i in 0..n {
        let qh2 = hat(&q[i]) * hat(&q[i]);
        for j in 0..n {
            let block = if i == j {
                M3::identity() * model.m_ij(i, i)
            } else {
                -qh2 * model.m_ij(i, j)
            };
            mm.fixed_view_mut::<3, 3>(3 * i, 3 * j).copy_from(&block);
        }
        let qdot = omega[i].cross(&q[i]);
        let g_i = q[i] * (model.m_ij(i, i) * qdot.norm_squared())
            + qh2 * E3 * (model.m_g[i] * model.link_len[i] * model.g);
        let r = -(qh2 * u) * model.link_len[i] - g_i;
        rhs.fixed_rows_mut::<3>(3 * i).copy_from(&r);
    }
    let qdd = mm
        .lu()
        .solve(&rhs)
        .unwrap_or_else(|| DVector::from_element(3 * n, f64::NAN));
    (0..n)
        .map(|i| q[i].cross(&qdd.fixed_rows::<3>(3 * i).into_owned()))
        .collect()
}
