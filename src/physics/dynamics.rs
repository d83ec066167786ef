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
use nalgebra::{DMatrix, DVector};

/// K right-hand sides, one 3-vector each.
type Cols<const K: usize> = [V3; K];

/// Scratch space of the O(n) sweep for K right-hand sides at once: K = 1 for
/// the dynamics, K = 4 for the affine map `ẍ(u) = ẍ(0) + B u` that the
/// flexible controller needs (eqn xddotFT). Allocated once, reused by every
/// step: no heap allocation inside a physics step.
#[derive(Clone, Debug)]
pub struct ChainSolver<const K: usize> {
    /// `q̈_i = −nh_i ẍ_{i−1} + σ_i`, with `nh_i = N_i h_i` (see [`Self::backward`]).
    nh: Vec<Mat3>,
    sigma: Vec<Cols<K>>,
    /// `a_hat[j]`, `c_hat[j]`: the articulated inertia of everything above
    /// joint j, `G_j = −a_hat[j] ẍ_j + c_hat[j]` (j = n: the quadrotor alone,
    /// j = 0: the whole tether seen from the pivot).
    a_hat: Vec<Sym3>,
    c_hat: Vec<Cols<K>>,
}

impl<const K: usize> ChainSolver<K> {
    pub fn new(n: usize) -> Self {
        Self {
            nh: vec![Mat3::default(); n],
            sigma: vec![[V3::zeros(); K]; n],
            a_hat: vec![Sym3::default(); n + 1],
            c_hat: vec![[V3::zeros(); K]; n + 1],
        }
    }

    fn resize(&mut self, n: usize) {
        if self.nh.len() != n {
            *self = Self::new(n);
        }
    }

    /// Backward pass from the quadrotor to the pivot. `top` is `ĉ_{n+1}`;
    /// gravity and the centripetal terms are added to column 0 only.
    ///
    /// Link i's equation `K ω̇ = q̂ (ĉ + bias − h a)` with
    /// `K = α I − l q̂ Â q̂`, `α = m l/3`, `h = Â + (m/2) I` only ever needs
    /// `N = −q̂ K⁻¹ q̂`, because `q̈ = −q̂ ω̇ − ‖ω‖² q`. K is block diagonal
    /// in (q, q⊥), and on q⊥ the quarter turn q̂ turns a symmetric 2 × 2 `X`
    /// into `q̂ᵀ X q̂ = adj X`. Hence, with `P = I − q qᵀ`, `Â_⊥ = P Â P`,
    /// `τ = tr Â_⊥` and `β = α + l τ`, no 3 × 3 inverse is needed:
    /// `N = (β P − l Â_⊥) / det K_⊥`, `det K_⊥ = α β + l² det Â_⊥`,
    /// `det Â_⊥ = (τ² − ‖Â_⊥‖²_F) / 2`. Every symmetric matrix is kept as its
    /// 6 entries. This takes about a third of the flops of inverting K with
    /// general 3 × 3 products.
    fn backward(&mut self, model: &Model, q: &[V3], omega: &[V3], top: Cols<K>) {
        let n = q.len();
        self.resize(n);
        let mut a = Sym3::scalar(model.m);
        let mut c = top;
        self.a_hat[n] = a;
        self.c_hat[n] = c;
        for i in (0..n).rev() {
            let (mi, li) = (model.link_mass[i], model.link_len[i]);
            let qi = q[i];
            let w2 = omega[i].norm_squared();
            // Â q, its q-component s, and its part u normal to q.
            let v = a.mul(&qi);
            let s = qi.dot(&v);
            let u = v - qi * s;
            // Â_⊥ = Â − q uᵀ − v qᵀ, symmetric.
            let ap = Sym3 {
                xx: a.xx - qi.x * (u.x + v.x),
                yy: a.yy - qi.y * (u.y + v.y),
                zz: a.zz - qi.z * (u.z + v.z),
                xy: a.xy - qi.x * u.y - v.x * qi.y,
                xz: a.xz - qi.x * u.z - v.x * qi.z,
                yz: a.yz - qi.y * u.z - v.y * qi.z,
            };
            let tau = a.trace() - s;
            let det_a = 0.5 * (tau * tau - ap.frobenius_sq());
            let alpha = mi * li / 3.0;
            let beta = alpha + li * tau;
            // det K_⊥ > 0 for m_i > 0 (the model guarantees it); a NaN state
            // propagates and is caught upstream.
            let inv = 1.0 / (alpha * beta + li * li * det_a);
            let (bp, la) = (beta * inv, li * inv);
            let nn = Sym3 {
                xx: bp * (1.0 - qi.x * qi.x) - la * ap.xx,
                yy: bp * (1.0 - qi.y * qi.y) - la * ap.yy,
                zz: bp * (1.0 - qi.z * qi.z) - la * ap.zz,
                xy: -bp * qi.x * qi.y - la * ap.xy,
                xz: -bp * qi.x * qi.z - la * ap.xz,
                yz: -bp * qi.y * qi.z - la * ap.yz,
            };
            let h = a.add_scalar(0.5 * mi);
            let nh = nn.mul_sym(&h);
            let mut rhs = c;
            rhs[0] += v * (li * w2) + E3 * (0.5 * mi * model.g);
            let mut sigma = rhs.map(|r| nn.mul(&r));
            sigma[0] -= qi * w2;
            // Â ← Â + m I − l h N h; h N h = h (N h) is symmetric.
            let hnh = Sym3::product_symmetric(&h, &nh);
            a = Sym3 {
                xx: a.xx + mi - li * hnh.xx,
                yy: a.yy + mi - li * hnh.yy,
                zz: a.zz + mi - li * hnh.zz,
                xy: a.xy - li * hnh.xy,
                xz: a.xz - li * hnh.xz,
                yz: a.yz - li * hnh.yz,
            };
            for (ck, sk) in c.iter_mut().zip(&sigma) {
                *ck -= h.mul(sk) * li;
            }
            c[0] += E3 * (mi * model.g);
            self.nh[i] = nh;
            self.sigma[i] = sigma;
            self.a_hat[i] = a;
            self.c_hat[i] = c;
        }
    }
}

/// A symmetric 3 × 3 matrix as its 6 distinct entries: the articulated
/// inertias and `N` of the sweep are symmetric, and the sweep is bound by
/// the number of floating-point operations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sym3 {
    xx: f64,
    yy: f64,
    zz: f64,
    xy: f64,
    xz: f64,
    yz: f64,
}

impl Sym3 {
    #[inline(always)]
    fn scalar(s: f64) -> Self {
        Self {
            xx: s,
            yy: s,
            zz: s,
            ..Self::default()
        }
    }

    #[inline(always)]
    fn add_scalar(&self, s: f64) -> Self {
        Self {
            xx: self.xx + s,
            yy: self.yy + s,
            zz: self.zz + s,
            ..*self
        }
    }

    #[inline(always)]
    fn trace(&self) -> f64 {
        self.xx + self.yy + self.zz
    }

    #[inline(always)]
    fn frobenius_sq(&self) -> f64 {
        self.xx * self.xx
            + self.yy * self.yy
            + self.zz * self.zz
            + 2.0 * (self.xy * self.xy + self.xz * self.xz + self.yz * self.yz)
    }

    #[inline(always)]
    fn mul(&self, v: &V3) -> V3 {
        V3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }

    /// `self · o`, a general matrix.
    #[inline(always)]
    fn mul_sym(&self, o: &Sym3) -> Mat3 {
        let (rx, ry, rz) = self.rows();
        let (cx, cy, cz) = o.rows(); // rows of a symmetric matrix are its columns
        let d = |r: [f64; 3], c: [f64; 3]| r[0] * c[0] + r[1] * c[1] + r[2] * c[2];
        Mat3([
            [d(rx, cx), d(rx, cy), d(rx, cz)],
            [d(ry, cx), d(ry, cy), d(ry, cz)],
            [d(rz, cx), d(rz, cy), d(rz, cz)],
        ])
    }

    /// `h · m` where the product is known to be symmetric (m = N h): only
    /// the upper triangle is computed.
    #[inline(always)]
    fn product_symmetric(h: &Sym3, m: &Mat3) -> Sym3 {
        let m = &m.0;
        let d = |r: [f64; 3], col: usize| r[0] * m[0][col] + r[1] * m[1][col] + r[2] * m[2][col];
        let (rx, ry, rz) = h.rows();
        Sym3 {
            xx: d(rx, 0),
            yy: d(ry, 1),
            zz: d(rz, 2),
            xy: d(rx, 1),
            xz: d(rx, 2),
            yz: d(ry, 2),
        }
    }

    #[inline(always)]
    fn rows(&self) -> ([f64; 3], [f64; 3], [f64; 3]) {
        (
            [self.xx, self.xy, self.xz],
            [self.xy, self.yy, self.yz],
            [self.xz, self.yz, self.zz],
        )
    }
}

/// A general 3 × 3 matrix, row-major, for `N h` of the sweep.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Mat3([[f64; 3]; 3]);

impl Mat3 {
    #[inline(always)]
    fn mul(&self, v: &V3) -> V3 {
        let m = &self.0;
        V3::new(
            m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
        )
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
        let top = [u + E3 * (model.m * model.g)];
        let s = &mut self.one;
        s.backward(model, q, omega, top);
        // Forward pass from the fixed pivot.
        let mut a = V3::zeros();
        out.joint_force[0] = s.c_hat[0][0];
        for i in 0..n {
            let qdd = s.sigma[i][0] - s.nh[i].mul(&a);
            a += qdd * model.link_len[i];
            out.omega_dot[i] = q[i].cross(&qdd);
            out.joint_force[i + 1] = s.c_hat[i + 1][0] - s.a_hat[i + 1].mul(&a);
        }
        out.x_ddot = a;
    }

    /// Eqn (xddotFT) in the form `ẍ = ẍ₀ + B_x u`, i.e. `𝓕 = −ẍ₀` and
    /// `𝓑 = −B_x`: one backward pass with four right-hand sides, O(n).
    pub fn x_ddot_affine(&mut self, model: &Model, q: &[V3], omega: &[V3]) -> (V3, M3) {
        let top = [E3 * (model.m * model.g), V3::x(), V3::y(), V3::z()];
        let s = &mut self.affine;
        s.backward(model, q, omega, top);
        let mut a = [V3::zeros(); 4];
        for i in 0..q.len() {
            for (ak, sk) in a.iter_mut().zip(&s.sigma[i]) {
                let qdd = sk - s.nh[i].mul(ak);
                *ak += qdd * model.link_len[i];
            }
        }
        (a[0], M3::from_columns(&[a[1], a[2], a[3]]))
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
