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
type Cols<const K: usize> = [L4; K];

/// A 3 × 3 matrix as its three columns.
type Cols3 = [L4; 3];

/// Scratch space of the O(n) sweep for K right-hand sides at once: K = 1 for
/// the dynamics, K = 4 for the affine map `ẍ(u) = ẍ(0) + B u` that the
/// flexible controller needs (eqn xddotFT). Allocated once, reused by every
/// step: no heap allocation inside a physics step.
#[derive(Clone, Debug)]
pub struct ChainSolver<const K: usize> {
    /// `q̈_i = −nh_i ẍ_{i−1} + σ_i`, with `nh_i = N_i h_i` (see [`Self::backward`]).
    nh: Vec<Cols3>,
    sigma: Vec<Cols<K>>,
    /// `a_hat[j]`, `c_hat[j]`: the articulated inertia of everything above
    /// joint j, `G_j = −a_hat[j] ẍ_j + c_hat[j]` (j = n: the quadrotor alone,
    /// j = 0: the whole tether seen from the pivot).
    a_hat: Vec<Cols3>,
    c_hat: Vec<Cols<K>>,
}

impl<const K: usize> ChainSolver<K> {
    pub fn new(n: usize) -> Self {
        Self {
            nh: vec![[L4::ZERO; 3]; n],
            sigma: vec![[L4::ZERO; K]; n],
            a_hat: vec![[L4::ZERO; 3]; n + 1],
            c_hat: vec![[L4::ZERO; K]; n + 1],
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
    /// `det Â_⊥ = (τ² − ‖Â_⊥‖²_F) / 2`. This takes about half the flops
    /// of inverting K, and the matrices are kept as columns of 4 lanes so
    /// that each matrix–vector product is three lane-wise multiply–adds.
    #[inline(always)]
    fn backward(&mut self, model: &Model, q: &[V3], omega: &[V3], top: Cols<K>) {
        let n = q.len();
        self.resize(n);
        let m = model.m;
        let mut a = [L4::E[0] * m, L4::E[1] * m, L4::E[2] * m];
        let mut c = top;
        self.a_hat[n] = a;
        self.c_hat[n] = c;
        let g = model.g;
        for i in (0..n).rev() {
            let (mi, li) = (model.link_mass[i], model.link_len[i]);
            let (qx, qy, qz) = (q[i].x, q[i].y, q[i].z);
            let qv = L4::new(qx, qy, qz);
            let w2 = omega[i].norm_squared();
            // Â q, its q-component s, and its part u normal to q.
            let v = mat_vec(&a, &qv);
            let s = qv.dot(&v);
            let u = v - qv * s;
            // det Â_⊥ from invariants of Â: with ‖Â_⊥‖²_F = ‖Â‖²_F − 2‖Â q‖² + s²
            // it is σ₂(Â) − s tr Â + ‖Â q‖², σ₂ = (tr² − ‖·‖²_F)/2. This
            // keeps the division, the longest latency, close to the top.
            let tr = a[0].x() + a[1].y() + a[2].z();
            let sigma2 = 0.5 * (tr * tr - (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sum3());
            let det_a = sigma2 - s * tr + v.dot(&v);
            let tau = tr - s;
            let alpha = mi * li / 3.0;
            let beta = alpha + li * tau;
            // det K_⊥ > 0 for m_i > 0 (the model guarantees it); a NaN state
            // propagates and is caught upstream.
            let inv = 1.0 / (alpha * beta + li * li * det_a);
            // Ñ = N det K_⊥ = β P − l Â_⊥, with Â_⊥ = Â − q uᵀ − v qᵀ
            // (column k: a_k − q u_k − v q_k). Everything up to the
            // products with h is computed from Ñ, in parallel with the
            // division.
            let nt = [
                (L4::E[0] - qv * qx) * beta - (a[0] - qv * u.x() - v * qx) * li,
                (L4::E[1] - qv * qy) * beta - (a[1] - qv * u.y() - v * qy) * li,
                (L4::E[2] - qv * qz) * beta - (a[2] - qv * u.z() - v * qz) * li,
            ];
            let half = 0.5 * mi;
            let h = [
                a[0] + L4::E[0] * half,
                a[1] + L4::E[1] * half,
                a[2] + L4::E[2] * half,
            ];
            let nth = [
                mat_vec(&nt, &h[0]),
                mat_vec(&nt, &h[1]),
                mat_vec(&nt, &h[2]),
            ];
            // h Ñ h is symmetric; its upper triangle is mirrored so that Â
            // stays exactly symmetric.
            let hnh = [
                mat_vec(&h, &nth[0]),
                mat_vec(&h, &nth[1]),
                mat_vec(&h, &nth[2]),
            ];
            let hnh = [
                L4::new(hnh[0].x(), hnh[1].x(), hnh[2].x()),
                L4::new(hnh[1].x(), hnh[1].y(), hnh[2].y()),
                hnh[2],
            ];
            let mut rhs = c;
            rhs[0] = rhs[0] + v * (li * w2) + L4::E[2] * (half * g);
            let mut sigma = rhs.map(|r| mat_vec(&nt, &r) * inv);
            sigma[0] = sigma[0] - qv * w2;
            let nh = [nth[0] * inv, nth[1] * inv, nth[2] * inv];
            // Â ← Â + m I − l h N h.
            let li_inv = li * inv;
            a = [
                a[0] + L4::E[0] * mi - hnh[0] * li_inv,
                a[1] + L4::E[1] * mi - hnh[1] * li_inv,
                a[2] + L4::E[2] * mi - hnh[2] * li_inv,
            ];
            for (ck, sk) in c.iter_mut().zip(&sigma) {
                *ck = *ck - mat_vec(&h, sk) * li;
            }
            c[0] = c[0] + L4::E[2] * (mi * g);
            self.nh[i] = nh;
            self.sigma[i] = sigma;
            self.a_hat[i] = a;
            self.c_hat[i] = c;
        }
    }

    /// Forward pass from the fixed pivot (`ẍ_0 = 0`): the joint
    /// accelerations for every right-hand side; `link` sees each link's
    /// index, `q̈_i` and `ẍ_i` of column 0.
    #[inline(always)]
    fn forward(&self, model: &Model, mut link: impl FnMut(usize, &L4, &L4)) -> Cols<K> {
        let mut acc = [L4::ZERO; K];
        for i in 0..self.nh.len() {
            let li = model.link_len[i];
            for (k, ak) in acc.iter_mut().enumerate() {
                let qdd = self.sigma[i][k] - mat_vec(&self.nh[i], ak);
                *ak = *ak + qdd * li;
                if k == 0 {
                    link(i, &qdd, ak);
                }
            }
        }
        acc
    }
}

/// Four f64 lanes holding a 3-vector (the fourth lane is padding and never
/// read), so that the compiler keeps each vector in two SSE registers and
/// each matrix–vector product of the sweep is three lane-wise multiplies and
/// two adds. (Compiling the same code for AVX at run time was tried: no
/// faster, the sweep is bound by its scalar and shuffle instructions.)
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
struct L4([f64; 4]);

impl L4 {
    const ZERO: L4 = L4([0.0; 4]);
    /// The columns of the identity.
    const E: [L4; 3] = [
        L4([1.0, 0.0, 0.0, 0.0]),
        L4([0.0, 1.0, 0.0, 0.0]),
        L4([0.0, 0.0, 1.0, 0.0]),
    ];

    #[inline(always)]
    fn new(x: f64, y: f64, z: f64) -> Self {
        L4([x, y, z, 0.0])
    }

    #[inline(always)]
    fn from_v3(v: &V3) -> Self {
        L4::new(v.x, v.y, v.z)
    }

    #[inline(always)]
    fn v3(&self) -> V3 {
        V3::new(self.0[0], self.0[1], self.0[2])
    }

    #[inline(always)]
    fn x(&self) -> f64 {
        self.0[0]
    }

    #[inline(always)]
    fn y(&self) -> f64 {
        self.0[1]
    }

    #[inline(always)]
    fn z(&self) -> f64 {
        self.0[2]
    }

    #[inline(always)]
    fn sum3(&self) -> f64 {
        self.0[0] + self.0[1] + self.0[2]
    }

    #[inline(always)]
    fn dot(&self, o: &L4) -> f64 {
        (*self * *o).sum3()
    }
}

impl std::ops::Add for L4 {
    type Output = L4;
    #[inline(always)]
    fn add(self, o: L4) -> L4 {
        let (a, b) = (self.0, o.0);
        L4([a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]])
    }
}

impl std::ops::Sub for L4 {
    type Output = L4;
    #[inline(always)]
    fn sub(self, o: L4) -> L4 {
        let (a, b) = (self.0, o.0);
        L4([a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]])
    }
}

impl std::ops::Mul for L4 {
    type Output = L4;
    #[inline(always)]
    fn mul(self, o: L4) -> L4 {
        let (a, b) = (self.0, o.0);
        L4([a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]])
    }
}

impl std::ops::Mul<f64> for L4 {
    type Output = L4;
    #[inline(always)]
    fn mul(self, s: f64) -> L4 {
        let a = self.0;
        L4([a[0] * s, a[1] * s, a[2] * s, a[3] * s])
    }
}

/// `M v` for M given by its columns.
#[inline(always)]
fn mat_vec(m: &Cols3, v: &L4) -> L4 {
    m[0] * v.x() + m[1] * v.y() + m[2] * v.z()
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
        let s = &mut self.one;
        let top = [L4::from_v3(&(u + E3 * (model.m * model.g)))];
        s.backward(model, q, omega, top);
        out.joint_force[0] = s.c_hat[0][0].v3();
        let s = &*s;
        let acc = s.forward(
            model,
            #[inline(always)]
            |i, qdd, acc| {
                out.omega_dot[i] = q[i].cross(&qdd.v3());
                out.joint_force[i + 1] = (s.c_hat[i + 1][0] - mat_vec(&s.a_hat[i + 1], acc)).v3();
            },
        );
        out.x_ddot = acc[0].v3();
    }

    /// Eqn (xddotFT) in the form `ẍ = ẍ₀ + B_x u`, i.e. `𝓕 = −ẍ₀` and
    /// `𝓑 = −B_x`: one backward pass with four right-hand sides, O(n).
    pub fn x_ddot_affine(&mut self, model: &Model, q: &[V3], omega: &[V3]) -> (V3, M3) {
        let s = &mut self.affine;
        let top = [
            L4::from_v3(&(E3 * (model.m * model.g))),
            L4::E[0],
            L4::E[1],
            L4::E[2],
        ];
        s.backward(model, q, omega, top);
        let a = s.forward(model, |_, _, _| {});
        (
            a[0].v3(),
            M3::from_columns(&[a[1].v3(), a[2].v3(), a[3].v3()]),
        )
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
