//! Equations of motion of the tethered quadrotor: (eqn qiddot_M) / (eqn widot)
//! for the chain and (Wdot) for the attitude.
//!
//! The 3n × 3n system of (eqn qiddot_M) is solved in O(n) by an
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

use super::lanes::{Cols3, Fast, L4, Lanes, mat_vec, mirror_upper};
use super::model::Model;
use super::so3::{E3, M3, V3, hat};
use nalgebra::{DMatrix, DVector};

/// K right-hand sides, one 3-vector each.
type Cols<T, const K: usize> = [T; K];

/// Scratch space of the O(n) sweep for K right-hand sides at once: K = 1 for
/// the dynamics, K = 4 for the affine map `ẍ(u) = ẍ(0) + B u` that the
/// flexible controller needs (eqn xddotFT). Allocated once, reused by every
/// step: no heap allocation inside a physics step.
#[derive(Clone, Debug)]
pub struct ChainSolver<const K: usize> {
    /// `q̈_i = −nh_i ẍ_{i−1} + σ_i`, with `nh_i = N_i h_i` (see [`Self::backward`]).
    nh: Vec<Cols3<L4>>,
    sigma: Vec<Cols<L4, K>>,
    /// `a_hat[j]`, `c_hat[j]`: the articulated inertia of everything above
    /// joint j, `G_j = −a_hat[j] ẍ_j + c_hat[j]` (j = n: the quadrotor alone,
    /// j = 0: the whole tether seen from the pivot).
    a_hat: Vec<Cols3<L4>>,
    c_hat: Vec<Cols<L4, K>>,
    /// `G_0` of column 0 after the last backward pass: the force of the
    /// chain on the pivot (`ẍ_0 = 0`), which every sweep has, forces kept
    /// or not.
    pivot: V3,
    /// The factors of the last backward pass that kept them
    /// ([`Dynamics::omega_dot_kept`]), per link: `N = Ñ / det K_⊥`, `h`,
    /// `Â q` and `nh`, for a right-hand side of its own
    /// ([`Dynamics::stretch_sensitivity`]). Empty until then.
    kept: Vec<Factors>,
    /// That pass's `δσ_i`, scratch.
    delta_sigma: Vec<L4>,
}

/// One link's factors of the sweep ([`ChainSolver::kept`]).
#[derive(Clone, Copy, Debug)]
struct Factors {
    n: Cols3<L4>,
    h: Cols3<L4>,
    v: L4,
    nh: Cols3<L4>,
}

impl<const K: usize> ChainSolver<K> {
    pub fn new(n: usize) -> Self {
        Self {
            nh: vec![[L4::ZERO; 3]; n],
            sigma: vec![[L4::ZERO; K]; n],
            a_hat: vec![[L4::ZERO; 3]; n + 1],
            c_hat: vec![[L4::ZERO; K]; n + 1],
            pivot: V3::zeros(),
            kept: Vec::new(),
            delta_sigma: Vec::new(),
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
    ///
    /// `FORCES`: keep `Â_j, ĉ_j` for the joint forces (not needed for the
    /// accelerations alone).
    ///
    /// `loads`: every force on the links (their weight included) instead of
    /// the weight in `g e3` alone; `None` is the plain chain, computed by
    /// exactly the same operations as before loads existed.
    ///
    /// `KEEP`: keep each link's factors for another right-hand side
    /// ([`ChainSolver::kept`]); the sweep's own numbers are the same bits.
    #[inline(always)]
    fn backward<T: Lanes, const FORCES: bool, const KEEP: bool>(
        &mut self,
        model: &Model,
        q: &[V3],
        omega: &[V3],
        top: Cols<T, K>,
        loads: Option<&LinkLoads>,
    ) {
        let n = q.len();
        self.resize(n);
        if KEEP && self.kept.len() != n {
            let zero = [L4::ZERO; 3];
            self.kept = vec![
                Factors {
                    n: zero,
                    h: zero,
                    v: L4::ZERO,
                    nh: zero
                };
                n
            ];
        }
        let m = model.m;
        let e = [T::e(0), T::e(1), T::e(2)];
        let mut a = [e[0] * m, e[1] * m, e[2] * m];
        let mut c = top;
        if FORCES {
            self.a_hat[n] = a.map(T::store);
            self.c_hat[n] = c.map(T::store);
        }
        let g = model.g;
        for i in (0..n).rev() {
            let (mi, li) = (model.link_mass[i], model.link_len[i]);
            let (qx, qy, qz) = (q[i].x, q[i].y, q[i].z);
            let qv = T::new(qx, qy, qz);
            // A link of varying length (a winch, SPEC §8): with every
            // material point at a fixed fraction of its link, the joint's
            // relative acceleration l q̈ + l̈ q + 2 l̇ q̇ is the fixed link's
            // form with ‖ω‖² − l̈/l and ω̇' = ω̇ + 2 (l̇/l) ω, which the
            // caller corrects (`Simulation`). 0 otherwise: the same bits.
            let w2 = omega[i].norm_squared() - model.stretch_accel;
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
                (e[0] - qv * qx) * beta - (a[0] - qv * u.x() - v * qx) * li,
                (e[1] - qv * qy) * beta - (a[1] - qv * u.y() - v * qy) * li,
                (e[2] - qv * qz) * beta - (a[2] - qv * u.z() - v * qz) * li,
            ];
            let half = 0.5 * mi;
            let h = [a[0] + e[0] * half, a[1] + e[1] * half, a[2] + e[2] * half];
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
            let hnh = mirror_upper(&hnh);
            let mut rhs = c;
            rhs[0] = match loads {
                None => rhs[0] + v * (li * w2) + e[2] * (half * g),
                Some(l) => rhs[0] + v * (li * w2) + T::from_v3(&l.moment[i]),
            };
            let mut sigma = rhs.map(|r| mat_vec(&nt, &r) * inv);
            sigma[0] = sigma[0] - qv * w2;
            let nh = [nth[0] * inv, nth[1] * inv, nth[2] * inv];
            // Â ← Â + m I − l h N h.
            let li_inv = li * inv;
            a = [
                a[0] + e[0] * mi - hnh[0] * li_inv,
                a[1] + e[1] * mi - hnh[1] * li_inv,
                a[2] + e[2] * mi - hnh[2] * li_inv,
            ];
            for (ck, sk) in c.iter_mut().zip(&sigma) {
                *ck = *ck - mat_vec(&h, sk) * li;
            }
            c[0] = match loads {
                None => c[0] + e[2] * (mi * g),
                Some(l) => c[0] + T::from_v3(&l.force[i]),
            };
            self.nh[i] = nh.map(T::store);
            self.sigma[i] = sigma.map(T::store);
            if KEEP {
                self.kept[i] = Factors {
                    n: nt.map(|c| T::store(c * inv)),
                    h: h.map(T::store),
                    v: T::store(v),
                    nh: self.nh[i],
                };
            }
            if FORCES {
                self.a_hat[i] = a.map(T::store);
                self.c_hat[i] = c.map(T::store);
            }
        }
        self.pivot = c[0].v3();
    }

    /// The sweep's answer to a unit of `model.stretch_accel` (`l̈/l`, which
    /// enters every link as `‖ω‖² − l̈/l`), on the factors the last
    /// [`ChainSolver::backward`] with `KEEP` left: the same backward and
    /// forward recursions with that term's right-hand side alone (no thrust,
    /// no weight, `Â` and `N` not recomputed). Returns `δG_0` and writes
    /// `δω̇_i`. Both are exactly linear in `l̈/l`, so a sweep at `l̈/l = a`
    /// gives what the one at 0 gives plus `a` times these.
    fn stretch_sensitivity<T: Lanes>(
        &mut self,
        model: &Model,
        q: &[V3],
        omega_dot: &mut [V3],
    ) -> V3 {
        let n = q.len();
        self.delta_sigma.resize(n, L4::ZERO);
        let mut dc = T::load(&L4::ZERO);
        for i in (0..n).rev() {
            let f = &self.kept[i];
            let li = model.link_len[i];
            let qv = T::new(q[i].x, q[i].y, q[i].z);
            let nn = f.n.map(|c| T::load(&c));
            let h = f.h.map(|c| T::load(&c));
            // δ rhs = δĉ − Â q l (from l ‖ω‖² Â q), δσ = N δrhs + q.
            let drhs = dc - T::load(&f.v) * li;
            let ds = mat_vec(&nn, &drhs) + qv;
            dc = dc - mat_vec(&h, &ds) * li;
            self.delta_sigma[i] = T::store(ds);
        }
        self.kept_forward::<T>(model, q, omega_dot);
        dc.v3()
    }

    /// The forward pass on the kept factors for the `δσ_i` a backward pass
    /// on them left: `δω̇_i` from the fixed pivot.
    fn kept_forward<T: Lanes>(&self, model: &Model, q: &[V3], omega_dot: &mut [V3]) {
        let mut acc = T::load(&L4::ZERO);
        for i in 0..q.len() {
            let nh = self.kept[i].nh.map(|c| T::load(&c));
            let qdd = T::load(&self.delta_sigma[i]) - mat_vec(&nh, &acc);
            acc = acc + qdd * model.link_len[i];
            omega_dot[i] = q[i].cross(&qdd.v3());
        }
    }

    /// The sweep's answer to extra loads alone on the factors the last
    /// [`ChainSolver::backward`] with `KEEP` left: a force `top` on the
    /// vehicle and, with `moment`, a moment on each link (in
    /// [`LinkLoads::moment`]'s form, `l_i q_i × P` about its lower joint;
    /// no resultant force on the links). The sweep is linear in its loads
    /// for fixed `q`, `ω`, so this is what a whole sweep with them added
    /// gives less the one without. Writes `δω̇_i` and returns `δG_0`; about
    /// a third of a sweep (three matrix–vector products a link, no
    /// division).
    fn load_response<T: Lanes>(
        &mut self,
        model: &Model,
        q: &[V3],
        top: &V3,
        moment: Option<&[V3]>,
        omega_dot: &mut [V3],
    ) -> V3 {
        let n = q.len();
        self.delta_sigma.resize(n, L4::ZERO);
        let mut dc = T::from_v3(top);
        for i in (0..n).rev() {
            let f = &self.kept[i];
            let nn = f.n.map(|c| T::load(&c));
            let h = f.h.map(|c| T::load(&c));
            let rhs = match moment {
                Some(m) => dc + T::from_v3(&m[i]),
                None => dc,
            };
            let ds = mat_vec(&nn, &rhs);
            dc = dc - mat_vec(&h, &ds) * model.link_len[i];
            self.delta_sigma[i] = T::store(ds);
        }
        self.kept_forward::<T>(model, q, omega_dot);
        dc.v3()
    }

    /// Forward pass from the fixed pivot (`ẍ_0 = 0`): the joint
    /// accelerations for every right-hand side; `link` sees each link's
    /// index, `q̈_i` and `ẍ_i` of column 0.
    #[inline(always)]
    fn forward<T: Lanes>(&self, model: &Model, mut link: impl FnMut(usize, &T, &T)) -> Cols<T, K> {
        let mut acc = [T::load(&L4::ZERO); K];
        for i in 0..self.nh.len() {
            let li = model.link_len[i];
            let nh = self.nh[i].map(|c| T::load(&c));
            for (k, ak) in acc.iter_mut().enumerate() {
                let qdd = T::load(&self.sigma[i][k]) - mat_vec(&nh, ak);
                *ak = *ak + qdd * li;
                if k == 0 {
                    link(i, &qdd, ak);
                }
            }
        }
        acc
    }
}

/// Every force on the chain besides the thrust, for the sweep: per link the
/// resultant `force[i]` and `moment[i]`, the vector `P` with which its moment
/// about the link's lower joint is `l_i q_i × P` (a force `F` at a fraction
/// `s` of the link gives `P = s F`; the link's weight `m_i g` gives
/// `m_i g / 2`), and the force on the vehicle (its weight `m g`, drag, a
/// pull). What a moving anchor, wind and the window's mouse add to the
/// chain goes through here; O(n) like the plain sweep.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkLoads {
    pub force: Vec<V3>,
    pub moment: Vec<V3>,
    pub vehicle: V3,
}

impl LinkLoads {
    /// The weights in the (apparent) gravity `g` alone: with `g = g e3`
    /// the sweep gives what it gives without loads, up to rounding.
    pub fn weights(model: &Model, g: &V3) -> Self {
        Self {
            force: model.link_mass.iter().map(|m| g * *m).collect(),
            moment: model.link_mass.iter().map(|m| g * (0.5 * m)).collect(),
            vehicle: g * model.m,
        }
    }

    /// [`LinkLoads::weights`] in place, without allocating once sized.
    pub fn set_weights(&mut self, model: &Model, g: &V3) {
        let n = model.n();
        self.force.resize(n, V3::zeros());
        self.moment.resize(n, V3::zeros());
        for (i, m) in model.link_mass.iter().enumerate() {
            self.force[i] = g * *m;
            self.moment[i] = g * (0.5 * m);
        }
        self.vehicle = g * model.m;
    }

    /// Adds a force `f` at the fraction `arm` ∈ [0, 1] of link `i`.
    pub fn add_force(&mut self, i: usize, f: &V3, arm: f64) {
        self.force[i] += f;
        self.moment[i] += f * arm;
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
    /// force of the tether on the quadrotor (SPEC §1; (eqn T) for n = 1).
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
    /// `G_0`, the force of the chain on the pivot, of the last
    /// [`Dynamics::omega_dot_loaded`] or [`Dynamics::chain_loaded`].
    pub fn pivot_force(&self) -> V3 {
        self.one.pivot
    }

    pub fn new(n: usize) -> Self {
        Self {
            one: ChainSolver::new(n),
            affine: ChainSolver::new(n),
        }
    }

    /// (eqn widot) for every link, with the inertial thrust `u` on the
    /// quadrotor, solved in O(n). Also fills the joint forces and `ẍ`.
    /// Four-wide AVX2 lanes in a build for such a CPU, bit for bit the same.
    pub fn chain(&mut self, model: &Model, q: &[V3], omega: &[V3], u: &V3, out: &mut ChainAccel) {
        self.chain_loaded(model, q, omega, u, None, out);
    }

    /// [`Dynamics::chain`] with `loads` on the links and the vehicle in
    /// place of their weight in `g e3` (`None`: the weight alone).
    pub fn chain_loaded(
        &mut self,
        model: &Model,
        q: &[V3],
        omega: &[V3],
        u: &V3,
        loads: Option<&LinkLoads>,
        out: &mut ChainAccel,
    ) {
        let n = q.len();
        if out.omega_dot.len() != n {
            *out = ChainAccel::new(n);
        }
        out.x_ddot = chain_with::<Fast, true, false>(
            &mut self.one,
            model,
            q,
            omega,
            u,
            loads,
            &mut out.omega_dot,
            &mut out.joint_force,
        );
    }

    /// [`Dynamics::chain`] without the joint forces, which the integrator
    /// does not need: `ω̇_i` into `omega_dot` (length n), `ẍ` returned.
    pub fn omega_dot(
        &mut self,
        model: &Model,
        q: &[V3],
        omega: &[V3],
        u: &V3,
        omega_dot: &mut [V3],
    ) -> V3 {
        self.omega_dot_loaded(model, q, omega, u, None, omega_dot)
    }

    /// [`Dynamics::omega_dot`] with `loads` (see [`Dynamics::chain_loaded`]).
    pub fn omega_dot_loaded(
        &mut self,
        model: &Model,
        q: &[V3],
        omega: &[V3],
        u: &V3,
        loads: Option<&LinkLoads>,
        omega_dot: &mut [V3],
    ) -> V3 {
        chain_with::<Fast, false, false>(
            &mut self.one,
            model,
            q,
            omega,
            u,
            loads,
            omega_dot,
            &mut [],
        )
    }

    /// [`Dynamics::omega_dot_loaded`], keeping the sweep's factors for
    /// [`Dynamics::stretch_sensitivity`] (the same bits otherwise). Another
    /// sweep of this `Dynamics` leaves them as they are.
    pub fn omega_dot_kept(
        &mut self,
        model: &Model,
        q: &[V3],
        omega: &[V3],
        u: &V3,
        loads: Option<&LinkLoads>,
        omega_dot: &mut [V3],
    ) -> V3 {
        chain_with::<Fast, false, true>(
            &mut self.one,
            model,
            q,
            omega,
            u,
            loads,
            omega_dot,
            &mut [],
        )
    }

    /// How `G_0` and every `ω̇_i` of the last [`Dynamics::omega_dot_kept`]
    /// move per unit of `model.stretch_accel` (a rigid drum's `l̈/l`): one
    /// right-hand side on that sweep's factors, about a third of a sweep.
    /// `q` and `model`'s links must be that sweep's. Returns `δG_0`.
    pub fn stretch_sensitivity(&mut self, model: &Model, q: &[V3], omega_dot: &mut [V3]) -> V3 {
        assert_eq!(self.one.kept.len(), q.len(), "no kept sweep of this chain");
        self.one.stretch_sensitivity::<Fast>(model, q, omega_dot)
    }

    /// `δω̇_i` for extra moments on the links (see
    /// [`Dynamics::moment_residual`]) on the factors of the last
    /// [`Dynamics::omega_dot_kept`] (its chain `q` and `model`'s links).
    pub fn moment_response(
        &mut self,
        model: &Model,
        q: &[V3],
        moment: &[V3],
        omega_dot: &mut [V3],
    ) {
        assert_eq!(self.one.kept.len(), q.len(), "no kept sweep of this chain");
        self.one
            .load_response::<Fast>(model, q, &V3::zeros(), Some(moment), omega_dot);
    }

    /// `δω̇_i` and `δG_0` for an extra force `du` on the vehicle, on the
    /// factors of the last [`Dynamics::omega_dot_kept`]: the sweep is affine
    /// in the thrust, so `ω̇(u + du) = ω̇(u) + δω̇` (to rounding) for a third
    /// of a sweep.
    pub fn force_response(&mut self, model: &Model, q: &[V3], du: &V3, omega_dot: &mut [V3]) -> V3 {
        assert_eq!(self.one.kept.len(), q.len(), "no kept sweep of this chain");
        self.one
            .load_response::<Fast>(model, q, du, None, omega_dot)
    }

    /// (eqn xddotFT) in the form `ẍ = ẍ₀ + B_x u`, i.e. `𝓕 = −ẍ₀` and
    /// `𝓑 = −B_x`: one backward pass with four right-hand sides, O(n).
    pub fn x_ddot_affine(&mut self, model: &Model, q: &[V3], omega: &[V3]) -> (V3, M3) {
        affine_with::<Fast>(&mut self.affine, model, q, omega, None)
    }

    /// [`Dynamics::x_ddot_affine`] with `loads` in place of the weights
    /// (a moving anchor's apparent gravity: what the controller knows).
    pub fn x_ddot_affine_loaded(
        &mut self,
        model: &Model,
        q: &[V3],
        omega: &[V3],
        loads: Option<&LinkLoads>,
    ) -> (V3, M3) {
        affine_with::<Fast>(&mut self.affine, model, q, omega, loads)
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn chain_with<T: Lanes, const FORCES: bool, const KEEP: bool>(
    s: &mut ChainSolver<1>,
    model: &Model,
    q: &[V3],
    omega: &[V3],
    u: &V3,
    loads: Option<&LinkLoads>,
    omega_dot: &mut [V3],
    joint_force: &mut [V3],
) -> V3 {
    let top = [T::from_v3(&(u + E3 * (model.m * model.g)))];
    let top = match loads {
        None => top,
        Some(l) => [T::from_v3(&(u + l.vehicle))],
    };
    s.backward::<T, FORCES, KEEP>(model, q, omega, top, loads);
    if FORCES {
        joint_force[0] = s.c_hat[0][0].v3();
    }
    let s = &*s;
    let acc = s.forward(
        model,
        #[inline(always)]
        |i, qdd: &T, acc: &T| {
            omega_dot[i] = q[i].cross(&qdd.v3());
            if FORCES {
                let a_hat = s.a_hat[i + 1].map(|c| T::load(&c));
                joint_force[i + 1] = (T::load(&s.c_hat[i + 1][0]) - mat_vec(&a_hat, acc)).v3();
            }
        },
    );
    acc[0].v3()
}

#[inline(always)]
fn affine_with<T: Lanes>(
    s: &mut ChainSolver<4>,
    model: &Model,
    q: &[V3],
    omega: &[V3],
    loads: Option<&LinkLoads>,
) -> (V3, M3) {
    let weight = match loads {
        None => E3 * (model.m * model.g),
        Some(l) => l.vehicle,
    };
    let top = [T::from_v3(&weight), T::e(0), T::e(1), T::e(2)];
    s.backward::<T, false, false>(model, q, omega, top, loads);
    let a = s.forward(model, |_, _: &T, _: &T| {});
    (
        a[0].v3(),
        M3::from_columns(&[a[1].v3(), a[2].v3(), a[3].v3()]),
    )
}

/// (eqn Wdot): `Ω̇ = J⁻¹ (M − Ω × JΩ)`.
pub fn body_rate_dot(model: &Model, big_omega: &V3, moment: &V3) -> V3 {
    model.j_inv * (moment - big_omega.cross(&(model.j * big_omega)))
}

/// Reference solution of the paper's dense system, (eqn qiddot_M) with
/// `𝓜(q)` of (eqn MMq) and `𝓖_i` of (eqn GGi), by LU: O(n³). Returns `ω̇_i =
/// q_i × q̈_i`. For tests and as documentation; never used in a step.
pub fn dense_omega_dot(model: &Model, q: &[V3], omega: &[V3], u: &V3) -> Vec<V3> {
    dense_omega_dot_loaded(model, q, omega, u, None)
}

/// [`dense_omega_dot`] with `loads` (see [`LinkLoads`]): link i's
/// generalized force is `l_i q_i × (u + F_vehicle + Σ_{k>i} F_k + P_i)`, by
/// virtual work, since `δq_i` moves every point above joint i by
/// `l_i δq_i` and the points of link i by `s l_i δq_i`.
pub fn dense_omega_dot_loaded(
    model: &Model,
    q: &[V3],
    omega: &[V3],
    u: &V3,
    loads: Option<&LinkLoads>,
) -> Vec<V3> {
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
        let r = match loads {
            None => {
                let g_i = q[i] * (model.m_ij(i, i) * qdot.norm_squared())
                    + qh2 * E3 * (model.m_g[i] * model.link_len[i] * model.g);
                -(qh2 * u) * model.link_len[i] - g_i
            }
            Some(l) => {
                let above: V3 = u + l.vehicle + l.force[i + 1..].iter().sum::<V3>() + l.moment[i];
                -(qh2 * above) * model.link_len[i] - q[i] * (model.m_ij(i, i) * qdot.norm_squared())
            }
        };
        rhs.fixed_rows_mut::<3>(3 * i).copy_from(&r);
    }
    // The mass matrix is positive definite: a failed solve is NaN, never a
    // panic.
    let Some(qdd) = mm.lu().solve(&rhs) else {
        return vec![V3::repeat(f64::NAN); n];
    };
    (0..n)
        .map(|i| q[i].cross(&qdd.fixed_rows::<3>(3 * i).into_owned()))
        .collect()
}

#[path = "dynamics_residual.rs"]
mod residual;

#[cfg(test)]
#[path = "dynamics_tests.rs"]
mod tests;
