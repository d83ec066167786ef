//! The chain's equations of motion by inverse dynamics, from the vehicle
//! down (no factorization): the residual moments a given `ω̇` leaves, and
//! their exact rate along the flow, which the attitude feedforward turns
//! into `ω̈` on the sweep's kept factors.

use super::{Dynamics, LinkLoads};
use crate::physics::model::Model;
use crate::physics::so3::{E3, V3};

impl Dynamics {
    /// The chain's equations of motion checked by inverse dynamics: given
    /// `ω̇_i` for the state `(q, ω)`, thrust `u` and `loads` (`None`: the
    /// weights), the moment each link lacks about its lower joint, as the
    /// load `P_i` that would make `ω̇` the solution: `l_i q_i × P_i = −ρ_i`,
    /// `ρ_i = l q × (G_i + P_i^loads) − (m l²/3) q × q̈_i − (m l/2) q × ẍ_{i−1}`
    /// with the joint forces `G_i` from the vehicle down by the rods' Newton
    /// equations (the module's equations; `P_i = (q_i × ρ_i)/l_i`, exact for
    /// a unit `q_i`). O(n), without a factorization: the sweep's residual.
    ///
    /// Why: held fixed, the sweep's `ω̇` leaves this residual as the state
    /// moves; its rate ([`Dynamics::moment_residual_rate`]) answered on the
    /// kept factors ([`Dynamics::moment_response`]) is the change of `ω̇`,
    /// the attitude feedforward's `ω̈`. Here it is the independent check.
    #[allow(clippy::too_many_arguments)]
    pub fn moment_residual(
        model: &Model,
        q: &[V3],
        omega: &[V3],
        omega_dot: &[V3],
        u: &V3,
        loads: Option<&LinkLoads>,
        out: &mut [V3],
    ) {
        let n = q.len();
        let g = E3 * model.g;
        // Joint accelerations from the pivot (ẍ_0 = 0): kept per joint in
        // `out` first (ẍ_{i−1} for link i), overwritten by the loads below.
        let mut x_ddot = V3::zeros();
        for i in 0..n {
            out[i] = x_ddot;
            let w2 = omega[i].norm_squared() - model.stretch_accel;
            let qdd = omega_dot[i].cross(&q[i]) - q[i] * w2;
            x_ddot += qdd * model.link_len[i];
        }
        let vehicle = match loads {
            None => u + g * model.m,
            Some(l) => u + l.vehicle,
        };
        // G_n: the vehicle's Newton equation.
        let mut force = vehicle - x_ddot * model.m;
        for i in (0..n).rev() {
            let (mi, li) = (model.link_mass[i], model.link_len[i]);
            let below = out[i];
            let w2 = omega[i].norm_squared() - model.stretch_accel;
            let qdd = omega_dot[i].cross(&q[i]) - q[i] * w2;
            let (f_i, p_i) = match loads {
                None => (g * mi, g * (0.5 * mi)),
                Some(l) => (l.force[i], l.moment[i]),
            };
            let rho = q[i].cross(
                &((force + p_i) * li - qdd * (mi * li * li / 3.0) - below * (0.5 * mi * li)),
            );
            out[i] = q[i].cross(&rho) / li;
            // G_{i−1} = G_i + F_i − m_i (ẍ_{i−1} + l_i q̈_i / 2).
            force = force + f_i - (below + qdd * (0.5 * li)) * mi;
        }
    }

    /// The rate of [`Dynamics::moment_residual`] along the flow with `ω̇`
    /// held: its exact derivative at `(q, ω)` in the direction
    /// `(q̇_i = ω_i × q_i, ω̇_i)`, with the thrust changing at `u_dot` and,
    /// with `loads = Some((l, l̇))`, the loads at `l̇` (a moving anchor's
    /// apparent weights). One pass of values and derivatives together, the
    /// same recursions differentiated term by term, no step size: what the
    /// attitude feedforward turns into `ω̈` on the kept factors
    /// ([`Dynamics::moment_response`]). `scratch` holds n entries: each
    /// link's `ẍ_{i−1}`, its rate, `q̇_i`, `q̈_i` and `q⃛_i` from the pass
    /// down, which the pass up reads instead of computing them again.
    #[allow(clippy::too_many_arguments)]
    pub fn moment_residual_rate(
        model: &Model,
        q: &[V3],
        omega: &[V3],
        omega_dot: &[V3],
        u: &V3,
        u_dot: &V3,
        loads: Option<(&LinkLoads, &LinkLoads)>,
        scratch: &mut [[V3; 5]],
        out: &mut [V3],
    ) {
        let n = q.len();
        let g = E3 * model.g;
        // q̈_i = ω̇_i × q_i − q_i w2 and its rate, with q̇ = ω × q,
        // ẇ2 = 2 ω·ω̇ (`stretch_accel` held, as in the residual).
        let link = |i: usize| {
            let (qi, wi, ai) = (&q[i], &omega[i], &omega_dot[i]);
            let w2 = wi.norm_squared() - model.stretch_accel;
            let dq = wi.cross(qi);
            let dw2 = 2.0 * wi.dot(ai);
            let qdd = ai.cross(qi) - qi * w2;
            let dqdd = ai.cross(&dq) - dq * w2 - qi * dw2;
            (dq, qdd, dqdd)
        };
        let (mut x_ddot, mut dx_ddot) = (V3::zeros(), V3::zeros());
        for (i, kept) in scratch.iter_mut().enumerate().take(n) {
            let (dq, qdd, dqdd) = link(i);
            *kept = [x_ddot, dx_ddot, dq, qdd, dqdd];
            x_ddot += qdd * model.link_len[i];
            dx_ddot += dqdd * model.link_len[i];
        }
        let (vehicle, dvehicle) = match loads {
            None => (u + g * model.m, *u_dot),
            Some((l, r)) => (u + l.vehicle, u_dot + r.vehicle),
        };
        let mut force = vehicle - x_ddot * model.m;
        let mut dforce = dvehicle - dx_ddot * model.m;
        for i in (0..n).rev() {
            let (mi, li) = (model.link_mass[i], model.link_len[i]);
            let [b, db, dq, qdd, dqdd] = scratch[i];
            let (f_i, p_i, df_i, dp_i) = match loads {
                None => (g * mi, g * (0.5 * mi), V3::zeros(), V3::zeros()),
                Some((l, r)) => (l.force[i], l.moment[i], r.force[i], r.moment[i]),
            };
            let (c3, c2) = (mi * li * li / 3.0, 0.5 * mi * li);
            let w = (force + p_i) * li - qdd * c3 - b * c2;
            let dw = (dforce + dp_i) * li - dqdd * c3 - db * c2;
            let rho = q[i].cross(&w);
            let drho = dq.cross(&w) + q[i].cross(&dw);
            out[i] = (dq.cross(&rho) + q[i].cross(&drho)) / li;
            force = force + f_i - (b + qdd * (0.5 * li)) * mi;
            dforce = dforce + df_i - (db + dqdd * (0.5 * li)) * mi;
        }
    }
}
