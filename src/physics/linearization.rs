//! The linearized chain about the upright equilibrium `q_i = −e3`, `ω_i = 0`,
//! `u_d = −m_T g e3`: (eqn LEOM) `𝐌 𝐱̈ + 𝐆 𝐱 = 𝐁 δu`, with
//! `𝐱 = [Cᵀξ_1; …; Cᵀξ_n]`, `q_i = −exp(ξ̂_i) e3`, `C = [e1, e2]`.
//! Checked against a finite-difference Jacobian of [`crate::physics::dynamics`]
//! in the tests: the paper's matrices are right sign by sign.

use super::lqr::{LqrError, Progress, care_with_progress};
use super::model::Model;
use super::so3::{E3, V3};
use nalgebra::DMatrix;
use std::sync::{Arc, Mutex, OnceLock};

/// One horizontal axis of (eqn LEOM): `M ẍ + G x = l v`, with `M` the
/// chain's `m_ij`, `G` diagonal and `l` the link lengths (n × n, n × n, n × 1).
fn axis_leom(model: &Model) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = model.n();
    let mt = model.total_mass();
    let m = DMatrix::from_fn(n, n, |i, j| model.m_ij(i, j));
    let g = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            (mt - model.m_g[i]) * model.g * model.link_len[i]
        } else {
            0.0
        }
    });
    let l = DMatrix::from_fn(n, 1, |i, _| model.link_len[i]);
    (m, g, l)
}

/// `(𝐌, 𝐆, 𝐁)` of (eqn LEOM), sizes 2n × 2n, 2n × 2n, 2n × 3:
/// `𝐌 = M ⊗ I₂`, `𝐆 = G ⊗ I₂`, and `𝐁` drives the e1 components by `u_2`
/// and the e2 components by `−u_1` (`−l_i Cᵀ ê3 = −l_i [[0, −1, 0], [1, 0, 0]]`).
pub fn paper_leom(model: &Model) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = model.n();
    let (m, g, l) = axis_leom(model);
    let eye = DMatrix::<f64>::identity(2, 2);
    let mut bb = DMatrix::zeros(2 * n, 3);
    for i in 0..n {
        bb[(2 * i, 1)] = l[i];
        bb[(2 * i + 1, 0)] = -l[i];
    }
    (m.kronecker(&eye), g.kronecker(&eye), bb)
}

/// `M ẍ + G x = B u` as `ż = A z + B' u`, `z = [x; ẋ]`:
/// `A = [[0, I], [−M⁻¹G, 0]]`, `B' = [0; M⁻¹B]`. `M` is SPD (a
/// kinetic-energy matrix); with extreme but finite masses and lengths
/// rounding can still break that, which is an error.
fn first_order(
    m: DMatrix<f64>,
    g: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
    let k = m.nrows();
    let chol = m.cholesky().ok_or(LqrError::NotPositiveDefinite)?;
    let mut a = DMatrix::zeros(2 * k, 2 * k);
    a.view_mut((0, k), (k, k)).fill_with_identity();
    a.view_mut((k, 0), (k, k)).copy_from(&(-chol.solve(g)));
    let mut bb = DMatrix::zeros(2 * k, b.ncols());
    bb.view_mut((k, 0), (k, b.ncols()))
        .copy_from(&chol.solve(b));
    Ok((a, bb))
}

/// First-order state space of (eqn LEOM), `z = [𝐱; 𝐱̇]`.
pub fn state_space(model: &Model) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
    let (mm, gg, bb) = paper_leom(model);
    first_order(mm, &gg, &bb)
}

/// One horizontal axis of (eqn LEOM) as a first-order system.
///
/// `𝐌 = M ⊗ I₂` and `𝐆 = G ⊗ I₂` never couple the e1 and e2 components of
/// the `ξ_i`, and `𝐁` drives the e1 components by `u_2` and the e2
/// components by `−u_1` through the same column `b = [l_1 … l_n]`. So
/// (eqn LEOM) is two copies of `M ẍ + G x = b v` (`v = u_2`, then `v = −u_1`),
/// and with `Q = q I`, `R = r I` the Riccati equation of the 4n states is two
/// copies of the one of these 2n: eight times fewer operations, and a
/// Hamiltonian half the order, which is what keeps large chains accurate.
///
/// Returns `A = [[0, I], [−M⁻¹G, 0]]` and `b = [0; M⁻¹ b]`.
pub fn axis_state_space(model: &Model) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
    let (m, g, l) = axis_leom(model);
    first_order(m, &g, &l)
}

/// LQR gain for (eqn uLC), `δu = −K z` with `Q = q I`, `R = r I` on the
/// 4n states of [`state_space`]: `K` is 3 × 4n (its third row zero).
///
/// Solved axis by axis ([`axis_state_space`]) and kept in a small cache, so
/// a ghost, a reset or a window that computed it beforehand (off its
/// physics thread, [`lqr_gain_with_progress`]) does not solve it again.
pub fn lqr_gain(
    model: &Model,
    q_weight: f64,
    r_weight: f64,
) -> Result<Arc<DMatrix<f64>>, LqrError> {
    lqr_gain_with_progress(model, q_weight, r_weight, &mut |_| true)
}

/// [`lqr_gain`], reporting each iteration of the Riccati solve to
/// `progress` (which returns `false` to cancel it).
pub fn lqr_gain_with_progress(
    model: &Model,
    q_weight: f64,
    r_weight: f64,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<Arc<DMatrix<f64>>, LqrError> {
    let weights = Weights {
        q: q_weight,
        r: r_weight,
        integral: None,
    };
    stabilizer_gain_with_progress(model, weights, progress)
}

/// Whether [`lqr_gain`] has this gain at hand (no Riccati solve needed).
pub fn lqr_cached(model: &Model, q_weight: f64, r_weight: f64) -> bool {
    let weights = Weights {
        q: q_weight,
        r: r_weight,
        integral: None,
    };
    stabilizer_cached(model, weights)
}

/// The stabilizer's weights: `Q = q I` on the 4n states of (eqn LEOM),
/// `R = r I`, and with integral action (beyond the paper, SPEC §9) the
/// weight of the two horizontal components of `∫e_x dt`, which then join
/// the state (an LQI design).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    pub q: f64,
    pub r: f64,
    pub integral: Option<f64>,
}

/// The stabilizer's gain for `weights`: [`lqr_gain`]'s without integral
/// action (3 × 4n), else the LQI gain (3 × (4n + 2)): the columns of the 4n
/// link states, then those of `∫e_x·e1` and `∫e_x·e2` (`δu = −K [z; s]`).
///
/// Why an LQI and not the tracking phase's `−k_I ∫e_x` added to the LQR's
/// force: the chain's slow modes and an integral gain chosen apart from them
/// make a loop that barely damps (Fig. 5's chain at `q/r = 1` with
/// `k_I = 0.5` has a pair at `−0.03 ± 0.67i`, a 9 s swing in gusts). Solved
/// with the integral as a state, the Riccati equation damps them together.
///
/// Per axis, the integral of the vehicle's displacement `lᵀx` is one more
/// state (`ṡ = lᵀx`): the e1 components of the `ξ_i` move the vehicle along
/// e2 and the e2 components along −e1, so both axes' integral gains land
/// on `u_h −= k_s ∫e_x·e_h`, the same `k_s` for both.
pub fn stabilizer_gain_with_progress(
    model: &Model,
    weights: Weights,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<Arc<DMatrix<f64>>, LqrError> {
    let key = cache_key(model, weights);
    if let Some(k) = cached(&key) {
        return Ok(k);
    }
    let n = model.n();
    let (mut a, mut b) = axis_state_space(model)?;
    let mut q = DMatrix::identity(2 * n, 2 * n) * weights.q;
    if let Some(q_i) = weights.integral {
        a = a.resize(2 * n + 1, 2 * n + 1, 0.0);
        for i in 0..n {
            a[(2 * n, i)] = model.link_len[i];
        }
        b = b.resize(2 * n + 1, 1, 0.0);
        q = q.resize(2 * n + 1, 2 * n + 1, 0.0);
        q[(2 * n, 2 * n)] = q_i;
    }
    let axis = care_with_progress(
        &a,
        &b,
        &q,
        &DMatrix::from_element(1, 1, weights.r),
        progress,
    )?;
    // z = [𝐱; 𝐱̇], 𝐱 = [ξ_1·e1, ξ_1·e2, ξ_2·e1, …]: the e1 components are
    // driven by u_2 with gain k, the e2 components by −u_1, so u_1 = +k·(e2
    // part) (δu = −K z with v = −u_1 = −k z_e2 ⇒ u_1 = k z_e2).
    let integral = usize::from(weights.integral.is_some());
    let mut k = DMatrix::zeros(3, 4 * n + 2 * integral);
    for i in 0..n {
        for (half, offset) in [(0usize, 0usize), (1, 2 * n)] {
            let g = axis.k[(0, half * n + i)];
            k[(1, offset + 2 * i)] = g;
            k[(0, offset + 2 * i + 1)] = -g;
        }
    }
    if integral == 1 {
        // Axis 1 (v = u_2) integrates the vehicle's e2 displacement: u_2 −=
        // k_s ∫e_x·e2. Axis 2 (v = −u_1) integrates Σ l_i ξ_i·e2 = −(its e1
        // displacement): u_1 = −v = … + k_s s = … − k_s ∫e_x·e1.
        let k_s = axis.k[(0, 2 * n)];
        k[(0, 4 * n)] = k_s;
        k[(1, 4 * n + 1)] = k_s;
    }
    let k = Arc::new(k);
    remember(key, k.clone());
    Ok(k)
}

/// Whether [`stabilizer_gain_with_progress`] has this gain at hand.
pub fn stabilizer_cached(model: &Model, weights: Weights) -> bool {
    cached(&cache_key(model, weights)).is_some()
}

/// Everything the linearization depends on, bit for bit; an integral's
/// weight last, one element longer, so an LQI's key never meets an LQR's.
fn cache_key(model: &Model, weights: Weights) -> Vec<u64> {
    [model.m, model.g, weights.q, weights.r]
        .into_iter()
        .chain(model.link_mass.iter().copied())
        .chain(model.link_len.iter().copied())
        .chain(weights.integral)
        .map(f64::to_bits)
        .collect()
}

/// Gains kept at most: a run, its ghost and a few recent edits.
const CACHE_SIZE: usize = 8;

/// The most recent gains, oldest first.
#[derive(Default)]
struct GainCache(Vec<(Vec<u64>, Arc<DMatrix<f64>>)>);

impl GainCache {
    fn get(&self, key: &[u64]) -> Option<Arc<DMatrix<f64>>> {
        self.0
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, g)| g.clone())
    }

    /// Keeps `gain` under `key`, dropping the oldest beyond [`CACHE_SIZE`].
    fn insert(&mut self, key: Vec<u64>, gain: Arc<DMatrix<f64>>) {
        self.0.retain(|(k, _)| *k != key);
        if self.0.len() >= CACHE_SIZE {
            self.0.remove(0);
        }
        self.0.push((key, gain));
    }
}

fn cache() -> &'static Mutex<GainCache> {
    static CACHE: OnceLock<Mutex<GainCache>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(GainCache::default()))
}

fn cached(key: &[u64]) -> Option<Arc<DMatrix<f64>>> {
    cache().lock().ok()?.get(key)
}

fn remember(key: Vec<u64>, gain: Arc<DMatrix<f64>>) {
    if let Ok(mut c) = cache().lock() {
        c.insert(key, gain);
    }
}

/// `ξ` with `q = −exp(ξ̂) e3`, `ξ · e3 = 0`: the log map at the upright
/// configuration (exact, not only to first order).
pub fn xi_of(q: &V3) -> V3 {
    let p = -q;
    let axis = E3.cross(&p);
    let s = axis.norm();
    let angle = s.atan2(E3.dot(&p));
    if s < 1e-12 {
        // Upright (ξ = 0), or hanging straight down where any horizontal axis
        // works: choose e1.
        return if angle.abs() < 1.0 {
            V3::zeros()
        } else {
            V3::new(angle, 0.0, 0.0)
        };
    }
    axis * (angle / s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::dynamics::{ChainAccel, Dynamics};
    use crate::physics::so3::exp_so3;

    fn model(n: usize) -> Model {
        Model::new(
            0.755,
            [0.0043, 0.0043, 0.0103],
            (0..n)
                .map(|i| 0.3 / n as f64 * (1.0 + 0.1 * i as f64))
                .collect(),
            (0..n)
                .map(|i| 5.0 / n as f64 * (1.0 - 0.05 * i as f64))
                .collect(),
        )
        .unwrap()
    }

    /// `Cᵀ ω̇_i` of the nonlinear dynamics at perturbed coordinates.
    fn xddot(model: &Model, x: &[f64], xd: &[f64], du: &V3) -> Vec<f64> {
        let n = model.n();
        let q: Vec<V3> = (0..n)
            .map(|i| -(exp_so3(&V3::new(x[2 * i], x[2 * i + 1], 0.0)) * E3))
            .collect();
        let w: Vec<V3> = (0..n)
            .map(|i| V3::new(xd[2 * i], xd[2 * i + 1], 0.0))
            .collect();
        let u = -E3 * (model.total_mass() * model.g) + du;
        let mut dynamics = Dynamics::new(n);
        let mut acc = ChainAccel::new(n);
        dynamics.chain(model, &q, &w, &u, &mut acc);
        acc.omega_dot.iter().flat_map(|a| [a.x, a.y]).collect()
    }

    #[test]
    fn paper_leom_matches_finite_difference_jacobian() {
        for n in [1usize, 2, 5] {
            let m = model(n);
            let (mm, gg, bb) = paper_leom(&m);
            let minv = mm.clone().try_inverse().unwrap();
            let a_paper = -&minv * &gg;
            let b_paper = &minv * &bb;
            let h = 1e-6;
            let zero = vec![0.0; 2 * n];
            let mut a_fd = DMatrix::zeros(2 * n, 2 * n);
            let mut c_fd = DMatrix::zeros(2 * n, 2 * n);
            let mut b_fd = DMatrix::zeros(2 * n, 3);
            for k in 0..2 * n {
                let mut xp = zero.clone();
                xp[k] = h;
                let mut xm = zero.clone();
                xm[k] = -h;
                let fp = xddot(&m, &xp, &zero, &V3::zeros());
                let fm = xddot(&m, &xm, &zero, &V3::zeros());
                let gp = xddot(&m, &zero, &xp, &V3::zeros());
                let gm = xddot(&m, &zero, &xm, &V3::zeros());
                for r in 0..2 * n {
                    a_fd[(r, k)] = (fp[r] - fm[r]) / (2.0 * h);
                    c_fd[(r, k)] = (gp[r] - gm[r]) / (2.0 * h);
                }
            }
            for k in 0..3 {
                let mut dp = V3::zeros();
                dp[k] = h;
                let fp = xddot(&m, &zero, &zero, &dp);
                let fm = xddot(&m, &zero, &zero, &-dp);
                for r in 0..2 * n {
                    b_fd[(r, k)] = (fp[r] - fm[r]) / (2.0 * h);
                }
            }
            let scale_a = a_paper.norm();
            assert!(
                (&a_fd - &a_paper).norm() < 1e-6 * scale_a,
                "n={n}: −𝐌⁻¹𝐆 differs:\n{a_fd}\n{a_paper}"
            );
            assert!(
                (&b_fd - &b_paper).norm() < 1e-6 * b_paper.norm(),
                "n={n}: 𝐌⁻¹𝐁 differs"
            );
            assert!(c_fd.norm() < 1e-6, "n={n}: no velocity term at first order");
            // The vertical thrust does not enter (SPEC: 𝐁's third column is zero).
            assert!(bb.column(2).norm() == 0.0);
        }
    }

    #[test]
    fn lqr_makes_the_linear_chain_hurwitz() {
        for n in [2usize, 5, 10] {
            let m = model(n);
            let (a, b) = state_space(&m).unwrap();
            let k = lqr_gain(&m, 1.0, 1.0).unwrap();
            let closed = &a - &b * &*k;
            let abscissa = crate::physics::lqr::spectral_abscissa(&closed);
            assert!(
                abscissa < -1e-6,
                "n={n}: closed loop not Hurwitz ({abscissa})"
            );
            // Open loop is neutrally stable (undamped chain).
            assert!(crate::physics::lqr::spectral_abscissa(&a).abs() < 1e-6);
            // u_3 row of K is zero.
            assert!(k.row(2).norm() < 1e-9);
        }
    }

    /// The axis-by-axis gain against the dense CARE of all 4n states (an
    /// independent solve: the decoupling, the sign of `−u_1` and the
    /// placement of every block are what this checks).
    #[test]
    fn the_axis_gain_is_the_dense_gain() {
        for (n, q, r) in [
            (1usize, 1.0, 1.0),
            (2, 3.0, 0.5),
            (5, 1.0, 1.0),
            (10, 0.2, 4.0),
        ] {
            let m = model(n);
            let (a, b) = state_space(&m).unwrap();
            let nz = a.nrows();
            let dense = crate::physics::lqr::care(
                &a,
                &b,
                &(DMatrix::identity(nz, nz) * q),
                &(DMatrix::identity(3, 3) * r),
            )
            .unwrap();
            let k = lqr_gain(&m, q, r).unwrap();
            let err = (&dense.k - &*k).norm() / dense.k.norm();
            assert!(
                err < 1e-9,
                "n={n}: axis gain differs from the dense one by {err:e}"
            );
            assert!(lqr_cached(&m, q, r));
            assert!(!lqr_cached(&m, q, r * 1.5));
        }
    }

    /// The LQI gain assembled axis by axis against the dense CARE of all
    /// 4n + 2 states, written out independently: `ṡ_x = ∫e_x·e1` grows with
    /// the vehicle's e1 displacement `−Σ l_i ξ_i·e2` and `ṡ_y` with
    /// `Σ l_i ξ_i·e1` (a sign or an axis swapped in the assembly fails this).
    #[test]
    fn the_axis_lqi_gain_is_the_dense_gain() {
        for (n, q, r, q_i) in [
            (1usize, 1.0, 1.0, 10.0),
            (3, 2.0, 0.5, 0.3),
            (5, 1.0, 1.0, 10.0),
        ] {
            let m = model(n);
            let (a, b) = state_space(&m).unwrap();
            let nz = a.nrows();
            let mut aa = DMatrix::zeros(nz + 2, nz + 2);
            aa.view_mut((0, 0), (nz, nz)).copy_from(&a);
            for i in 0..n {
                aa[(nz, 2 * i + 1)] = -m.link_len[i];
                aa[(nz + 1, 2 * i)] = m.link_len[i];
            }
            let mut ba = DMatrix::zeros(nz + 2, 3);
            ba.view_mut((0, 0), (nz, 3)).copy_from(&b);
            let mut qa = DMatrix::identity(nz + 2, nz + 2) * q;
            qa[(nz, nz)] = q_i;
            qa[(nz + 1, nz + 1)] = q_i;
            let dense =
                crate::physics::lqr::care(&aa, &ba, &qa, &(DMatrix::identity(3, 3) * r)).unwrap();
            let w = Weights {
                q,
                r,
                integral: Some(q_i),
            };
            let k = stabilizer_gain_with_progress(&m, w, &mut |_| true).unwrap();
            let err = (&dense.k - &*k).norm() / dense.k.norm();
            assert!(
                err < 1e-9,
                "n={n}: LQI gain differs from the dense one by {err:e}"
            );
            // The closed loop with the integral states is Hurwitz, and the
            // integral gains are the same on both axes, positive.
            let closed = &aa - &ba * &*k;
            assert!(crate::physics::lqr::spectral_abscissa(&closed) < -1e-6);
            assert!(k[(0, nz)] > 0.0 && k[(0, nz)] == k[(1, nz + 1)]);
            // k_s = √(q_I / r): what the scenario's check of lqr_integral
            // relies on (no open-loop pole at 0, so at ω → 0 the return
            // difference is the integral's weight alone).
            let k_s = k[(0, nz)];
            assert!(((k_s - (q_i / r).sqrt()) / k_s).abs() < 1e-9, "k_s = {k_s}");
            assert!(stabilizer_cached(&m, w));
            assert!(!stabilizer_cached(
                &m,
                Weights {
                    integral: Some(2.0 * q_i),
                    ..w
                }
            ));
            // Without the integral it is the LQR's gain, the same cache entry.
            let plain = stabilizer_gain_with_progress(
                &m,
                Weights {
                    integral: None,
                    ..w
                },
                &mut |_| true,
            )
            .unwrap();
            assert_eq!(*plain, *lqr_gain(&m, q, r).unwrap());
        }
    }

    /// The reason for the LQI (see [`stabilizer_gain_with_progress`]): on
    /// Fig. 5's chain the LQR with the integral force `k_I m_T ∫e_x` added
    /// apart from it leaves a slow pair barely damped, where the LQI with the
    /// same integral gain damps it.
    #[test]
    fn the_lqi_damps_what_an_added_integral_leaves_swinging() {
        let m = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 5, 0.3, 5.0).unwrap();
        let n = 5;
        let k_i = 0.5 * m.total_mass();
        let (a, b) = axis_state_space(&m).unwrap();
        let plain = lqr_gain(&m, 1.0, 1.0).unwrap();
        // Axis 1 (v = u_2): the LQR's row of u_2 on the e1 components.
        let mut k_axis = DMatrix::zeros(1, 2 * n);
        for i in 0..n {
            k_axis[(0, i)] = plain[(1, 2 * i)];
            k_axis[(0, n + i)] = plain[(1, 2 * n + 2 * i)];
        }
        let slowest_damping = |closed: &DMatrix<f64>| {
            closed
                .clone()
                .complex_eigenvalues()
                .iter()
                .filter(|e| e.im.abs() > 1e-9 && e.norm() < 2.0)
                .map(|e| -e.re / e.norm())
                .fold(f64::INFINITY, f64::min)
        };
        let mut added = DMatrix::zeros(2 * n + 1, 2 * n + 1);
        added
            .view_mut((0, 0), (2 * n, 2 * n))
            .copy_from(&(&a - &b * &k_axis));
        for i in 0..2 * n {
            added[(i, 2 * n)] = -b[i] * k_i;
        }
        for i in 0..n {
            added[(2 * n, i)] = m.link_len[i];
        }
        let w = Weights {
            q: 1.0,
            r: 1.0,
            integral: Some(k_i * k_i),
        };
        let k = stabilizer_gain_with_progress(&m, w, &mut |_| true).unwrap();
        let mut lqi = DMatrix::zeros(1, 2 * n + 1);
        for i in 0..n {
            lqi[(0, i)] = k[(1, 2 * i)];
            lqi[(0, n + i)] = k[(1, 2 * n + 2 * i)];
        }
        lqi[(0, 2 * n)] = k[(1, 4 * n + 1)];
        let mut aa = DMatrix::zeros(2 * n + 1, 2 * n + 1);
        aa.view_mut((0, 0), (2 * n, 2 * n)).copy_from(&a);
        for i in 0..n {
            aa[(2 * n, i)] = m.link_len[i];
        }
        let mut ba = DMatrix::zeros(2 * n + 1, 1);
        ba.view_mut((0, 0), (2 * n, 1)).copy_from(&b);
        let zeta_added = slowest_damping(&added);
        let zeta_lqi = slowest_damping(&(&aa - &ba * &lqi));
        assert!(zeta_added < 0.1, "added integral: ζ = {zeta_added}");
        assert!(zeta_lqi > 0.5, "LQI: ζ = {zeta_lqi}");
        // The default weight r (k_I m_T)² keeps the integral gain k_I m_T.
        assert!(
            (lqi[(0, 2 * n)] - k_i).abs() < 1e-6 * k_i,
            "{}",
            lqi[(0, 2 * n)]
        );
    }

    #[test]
    fn a_cancelled_solve_says_so_and_caches_nothing() {
        let m = model(7);
        let mut calls = 0;
        let r = lqr_gain_with_progress(&m, 1.0, 0.123, &mut |p| {
            calls += 1;
            assert_eq!(p.order, 4 * 7);
            p.iteration < 3
        });
        assert_eq!(r.unwrap_err(), LqrError::Cancelled);
        assert_eq!(calls, 3);
        assert!(!lqr_cached(&m, 1.0, 0.123));
    }

    #[test]
    fn xi_is_the_log_map() {
        let xi = V3::new(0.3, -0.2, 0.0);
        let q = -(exp_so3(&xi) * E3);
        assert!((xi_of(&q) - xi).norm() < 1e-12);
        assert!(xi_of(&-E3).norm() < 1e-15);
        // Hanging straight down: a half turn about e1.
        assert_eq!(xi_of(&E3), V3::new(std::f64::consts::PI, 0.0, 0.0));
    }

    /// A new gain does not push out the ones before it until the cache is
    /// full (the ghost and the live run keep theirs), then the oldest goes;
    /// a gain stored again replaces itself.
    #[test]
    fn the_cache_keeps_the_recent_gains() {
        let mut c = GainCache::default();
        let g = |v: f64| Arc::new(DMatrix::from_element(1, 1, v));
        for k in 0..CACHE_SIZE as u64 {
            c.insert(vec![k], g(k as f64));
        }
        assert!((0..CACHE_SIZE as u64).all(|k| c.get(&[k]).is_some()));
        c.insert(vec![3], g(30.0));
        assert_eq!(c.0.len(), CACHE_SIZE);
        assert_eq!(c.get(&[3]).unwrap()[(0, 0)], 30.0);
        c.insert(vec![99], g(99.0));
        assert!(c.get(&[0]).is_none(), "the oldest went");
        assert!(c.get(&[1]).is_some() && c.get(&[99]).is_some());
    }
}
