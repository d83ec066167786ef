//! Total mechanical energy `E = 𝒯 + 𝒰` ((eqn KE), (eqn U) plus `½ Ω·JΩ`),
//! conserved when `u = 0`, `M = 0`.

use super::model::Model;
use super::so3::{E3, V3};
use super::state::State;

/// O(n) evaluation from the link velocities: per link
/// `𝒯_i = ½ m_i ‖ẋ_{i−1}‖² + ½ m_i l_i ẋ_{i−1}·q̇_i + ⅙ m_i l_i² ‖q̇_i‖²`,
/// `𝒰_i = −m_i g e3·(x_{i−1} + ½ l_i q_i)`; then the quadrotor.
pub fn total_energy(model: &Model, s: &State) -> f64 {
    // The same operations as with an anchor at rest at 0: the same bits.
    total_energy_moving(model, s, &V3::zeros(), &V3::zeros())
}

/// [`total_energy`] with the anchor at `p0` moving at `v0` (SPEC §6): the
/// kinetic energy relative to the inertial frame and the potential of the
/// inertial heights, so that its change is the work of the thrust, the
/// drag and the ground station.
pub fn total_energy_moving(model: &Model, s: &State, p0: &V3, v0: &V3) -> f64 {
    let (mut x, mut v) = (*p0, *v0);
    let mut e = 0.0;
    for i in 0..s.n() {
        let (mi, li) = (model.link_mass[i], model.link_len[i]);
        let qdot = s.omega[i].cross(&s.q[i]);
        e += 0.5 * mi * v.norm_squared()
            + 0.5 * mi * li * v.dot(&qdot)
            + mi * li * li * qdot.norm_squared() / 6.0;
        e -= mi * model.g * E3.dot(&(x + s.q[i] * (0.5 * li)));
        x += s.q[i] * li;
        v += qdot * li;
    }
    e += 0.5 * model.m * v.norm_squared() - model.m * model.g * E3.dot(&x);
    e + 0.5 * s.big_omega.dot(&(model.j * s.big_omega))
}

/// The same energy from the paper's quadratic forms, (eqn KE) and (eqn U):
/// `½ Σ M_ij q̇_i·q̇_j + ½ Ω·JΩ − g e3·Σ M_gi l_i q_i`. O(n²): tests only.
pub fn total_energy_paper(model: &Model, s: &State) -> f64 {
    let n = s.n();
    let qdot: Vec<_> = (0..n).map(|i| s.omega[i].cross(&s.q[i])).collect();
    let mut t = 0.0;
    for i in 0..n {
        for j in 0..n {
            t += 0.5 * model.m_ij(i, j) * qdot[i].dot(&qdot[j]);
        }
    }
    let u: f64 = (0..n)
        .map(|i| -model.g * model.m_g[i] * model.link_len[i] * E3.dot(&s.q[i]))
        .sum();
    t + 0.5 * s.big_omega.dot(&(model.j * s.big_omega)) + u
}
