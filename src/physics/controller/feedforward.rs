//! The attitude feedforward of Section III-C along the **actual** closed loop.
//!
//! The attitude controller (eqn Mi) needs `Ω_c = (R_cᵀṘ_c)^∨` and `Ω̇_c`,
//! and `R_c` is a function of the outer loop's thrust `u(t, s)` ((eqn b3i),
//! (eqn Rc)), which depends on the whole chain state `s = (q_i, ω_i)`. So `Ṙ_c`
//! and `R̈_c` need `u̇` and `ü` along the flow of the real
//! chain ((eqn qiddot_M) / (eqn widot)) under the thrust the vehicle actually applies,
//! `u_a = −f R e3` with `f = −u·R e3` (eqn fi), not under the thrust the
//! outer loop commands.
//!
//! Method: the second-order Taylor path of that flow is computed from the
//! state, and the outer loop is evaluated on it at `t ± h`:
//! 1. `ω̇_i` by one O(n) sweep with `u_a` (the integrator reuses it);
//! 2. `u̇ = (u(t+h, s+hṡ) − u(t−h, s−hṡ)) / 2h`, hence `ḟ` and
//!    `u̇_a = −ḟ R e3 − f R Ω̂ e3` (eqn dotR);
//! 3. `ω̈_i` exactly, and not from more sweeps: held fixed, the first
//!    sweep's `ω̇` leaves a residual in the equations of motion as the
//!    state moves along `(ṡ, u̇_a)` ([`Dynamics::moment_residual`]: inverse
//!    dynamics, no factorization). One pass gives that residual's rate
//!    `Ṗ` ([`Dynamics::moment_residual_rate`], the recursions
//!    differentiated term by term), and the first sweep's kept factors
//!    turn it into the change of `ω̇` ([`Dynamics::moment_response`], a
//!    third of a sweep): `ω̈ = −G Ṗ`, plus the part along `q` that keeps
//!    `ω̇ ⊥ q` (`ω̈·q = −ω̇·q̇`). Exact to rounding, for `|q|` off 1 too (an
//!    RK4 stage's `|q|` is 1 only to ~1e-10). It replaced a central
//!    difference of two residuals at `s ± ε ṡ` (1e-10 relative at
//!    ε = 1e-6, and one more pass), which had replaced a forward
//!    difference of a second sweep (1e-7 to 1e-6);
//! 4. `u(t ± h, s ± hṡ + h²s̈/2)`: the thrusts that
//!    [`super::attitude::control`] differences into `Ω_c`, `Ω̇_c`.
//!
//! `outer` must compute at `τ` exactly the function that gave `u0` at `t`:
//! `Ω̇_c` divides by h², so two formulas that differ by rounding (a link's
//! `ω` against the virtual link's `q × ẋ/‖x‖`, which differ by the O(dt²)
//! part of `ω` along `q` in an RK4 stage) would add 1e2 rad/s² of noise.
//!
//! Each step is exact up to the O(h²) of the central differences, for any n
//! and any outer loop: one sweep, one residual-rate pass and its kept factors'
//! answer to it, and four outer-loop evaluations per controller call,
//! O(n). The controller knows neither external
//! disturbances nor actuator limits beyond the thrust bound.

use super::Frame;
use crate::physics::dynamics::{Dynamics, LinkLoads};
use crate::physics::model::Model;
use crate::physics::so3::{E3, V3};
use crate::physics::state::State;

/// Scratch of the feedforward; allocated once.
#[derive(Clone, Debug)]
pub struct Feedforward {
    dynamics: Dynamics,
    omega_dot: Vec<V3>,
    response: Vec<V3>,
    /// The rate of the residual moments the first sweep's `ω̇` leaves
    /// along the flow, and the scratch of the pass that gives it.
    residual_rate: Vec<V3>,
    rate_scratch: Vec<[V3; 5]>,
    q_dot: Vec<V3>,
    q_ddot: Vec<V3>,
    omega_ddot: Vec<V3>,
    q_path: Vec<V3>,
    w_path: Vec<V3>,
    /// The vehicle's position and its first three derivatives.
    vehicle: [V3; 4],
    /// The thrust `omega_dot` was computed with, until the next evaluation.
    force: Option<V3>,
    /// That sweep's `G_0` (the chain's force on the pivot).
    pivot: V3,
    /// The apparent weights at `t` and their rate (moving anchor).
    weights: LinkLoads,
    weights_rate: LinkLoads,
    /// Lend the first sweep's factors (which it always keeps, for `ω̈`) to a
    /// rigid drum's tension loop ([`Feedforward::stretch_sensitivity_for`]).
    keep: bool,
}

/// The vehicle's thrust magnitude as the plant will apply it.
#[derive(Clone, Copy, Debug)]
pub struct AppliedThrust {
    /// `f` after the thrust bound.
    pub f: f64,
    /// The bound clipped `f`, so `ḟ = 0`.
    pub clipped: bool,
}

impl Feedforward {
    pub fn new(n: usize) -> Self {
        let z = vec![V3::zeros(); n];
        Self {
            dynamics: Dynamics::new(n),
            omega_dot: z.clone(),
            response: z.clone(),
            residual_rate: z.clone(),
            rate_scratch: vec![[V3::zeros(); 5]; n],
            q_dot: z.clone(),
            q_ddot: z.clone(),
            omega_ddot: z.clone(),
            q_path: z.clone(),
            w_path: z,
            vehicle: [V3::zeros(); 4],
            force: None,
            pivot: V3::zeros(),
            weights: LinkLoads::default(),
            weights_rate: LinkLoads::default(),
            keep: false,
        }
    }

    fn resize(&mut self, n: usize) {
        if self.q_dot.len() != n {
            let keep = self.keep;
            *self = Self::new(n);
            self.keep = keep;
        }
    }

    /// Whether the first sweep keeps its factors (the same bits either way).
    pub fn keep_factors(&mut self, keep: bool) {
        self.keep = keep;
    }

    /// With [`Feedforward::omega_dot_for`]'s condition and kept factors:
    /// `δG_0` and `δω̇_i` of that sweep per unit of `l̈/l`
    /// ([`Dynamics::stretch_sensitivity`]) for the chain `q` it swept.
    pub fn stretch_sensitivity_for(
        &mut self,
        force: &V3,
        model: &Model,
        q: &[V3],
        omega_dot: &mut [V3],
    ) -> Option<V3> {
        (self.keep && self.force.as_ref() == Some(force))
            .then(|| self.dynamics.stretch_sensitivity(model, q, omega_dot))
    }

    /// Forgets the last evaluation's accelerations.
    pub fn invalidate(&mut self) {
        self.force = None;
    }

    /// `ω̇_i` of the last [`Feedforward::predict`], if it was computed with
    /// exactly the thrust `force` (the integrator then need not sweep again).
    pub fn omega_dot_for(&self, force: &V3) -> Option<&[V3]> {
        (self.force.as_ref() == Some(force)).then_some(&self.omega_dot[..])
    }

    /// `ω̇_i` into `omega_dot` for the thrust `force` on the state the last
    /// [`Feedforward::predict`] swept (`q` its links): that sweep's own for
    /// its own thrust, else its answer plus its kept factors' answer to the
    /// difference (a third of a sweep; the sweep is affine in the thrust).
    /// Returns that `G_0`; `None` without a valid sweep.
    pub fn omega_dot_at(
        &mut self,
        force: &V3,
        model: &Model,
        q: &[V3],
        omega_dot: &mut [V3],
    ) -> Option<V3> {
        let swept = self.force?;
        if swept == *force {
            omega_dot.copy_from_slice(&self.omega_dot);
            return Some(self.pivot);
        }
        let dg = self
            .dynamics
            .force_response(model, q, &(force - swept), omega_dot);
        for (w, w0) in omega_dot.iter_mut().zip(&self.omega_dot) {
            *w += w0;
        }
        Some(self.pivot + dg)
    }

    /// That sweep's `G_0`, with [`Feedforward::omega_dot_for`]'s condition.
    pub fn pivot_force_for(&self, force: &V3) -> Option<V3> {
        (self.force.as_ref() == Some(force)).then_some(self.pivot)
    }

    /// The state on the Taylor path of the flow at time offset `tau` (first
    /// order, or second order once `q̈`, `ω̈` and the jerk are known): the
    /// vehicle's position and velocity always, the chain only if `chain`.
    fn path(&mut self, s: &State, tau: f64, second: bool, chain: bool) -> (V3, V3) {
        let [x, v, a, j] = self.vehicle;
        if !second {
            if chain {
                for i in 0..s.n() {
                    self.q_path[i] = s.q[i] + self.q_dot[i] * tau;
                    self.w_path[i] = s.omega[i] + self.omega_dot[i] * tau;
                }
            }
            return (x + v * tau, v + a * tau);
        }
        let c = 0.5 * tau * tau;
        if chain {
            for i in 0..s.n() {
                self.q_path[i] = s.q[i] + self.q_dot[i] * tau + self.q_ddot[i] * c;
                self.w_path[i] = s.omega[i] + self.omega_dot[i] * tau + self.omega_ddot[i] * c;
            }
        }
        (x + v * tau + a * c, v + a * tau + j * c)
    }

    /// The outer loop's thrust at `t − h` and `t + h` along the actual closed
    /// loop. `u0` is its thrust at `(t, s)`; `outer(τ, point)` evaluates it
    /// at `t + τ` on the path. `chain`: the outer loop reads the whole chain
    /// (flexible); otherwise only the vehicle's position and velocity (taut),
    /// and the path costs O(1) per evaluation instead of O(n). `frame`: the
    /// apparent gravity of a moving anchor (`None`: `g e3`).
    #[allow(clippy::too_many_arguments)]
    pub fn predict(
        &mut self,
        model: &Model,
        s: &State,
        u0: &V3,
        thrust: AppliedThrust,
        h: f64,
        chain: bool,
        frame: Option<&Frame>,
        mut outer: impl FnMut(f64, PathPoint<'_>) -> V3,
    ) -> [V3; 2] {
        let n = s.n();
        self.resize(n);
        let b3 = s.r * E3;
        // (eqn dotR): d/dt (R e3) = R Ω̂ e3.
        let b3_dot = s.r * s.big_omega.cross(&E3);
        let f = thrust.f;
        // The integrator's force is `−(R e3) f` too: the same bits.
        let u_a = -b3 * f;
        if let Some(fr) = frame {
            // The weights are linear in the gravity: their rate is the
            // weights in its rate.
            self.weights.set_weights(model, &fr.gravity);
            self.weights_rate.set_weights(model, &fr.gravity_rate);
        }
        let w0 = frame.map(|_| &self.weights);
        self.dynamics
            .omega_dot_kept(model, &s.q, &s.omega, &u_a, w0, &mut self.omega_dot);
        self.force = Some(u_a);
        self.pivot = self.dynamics.pivot_force();
        let (mut x, mut v, mut a) = (V3::zeros(), V3::zeros(), V3::zeros());
        for i in 0..n {
            let l = model.link_len[i];
            self.q_dot[i] = s.omega[i].cross(&s.q[i]);
            // q̈ = ω̇ × q + ω × q̇.
            self.q_ddot[i] = self.omega_dot[i].cross(&s.q[i]) + s.omega[i].cross(&self.q_dot[i]);
            x += s.q[i] * l;
            v += self.q_dot[i] * l;
            a += self.q_ddot[i] * l;
        }
        self.vehicle = [x, v, a, V3::zeros()];

        let mut at = |this: &mut Self, tau: f64, second: bool| {
            let (x, v) = this.path(s, tau, second, chain);
            outer(
                tau,
                PathPoint {
                    q: &this.q_path,
                    omega: &this.w_path,
                    x,
                    v,
                },
            )
        };
        // The first-order path: ω̈ is not known yet, nor needed for u̇.
        let u_plus = at(self, h, false);
        let u_minus = at(self, -h, false);
        let u_dot = (u_plus - u_minus) / (2.0 * h);
        let f_dot = if thrust.clipped {
            0.0
        } else {
            -(u_dot.dot(&b3) + u0.dot(&b3_dot))
        };
        let u_a_dot = -(b3 * f_dot + b3_dot * f);

        // d/dt ω̇ = −G Ṗ on the first sweep's factors, Ṗ the rate of the
        // moments the held ω̇ lacks along the flow (the module's step 3).
        Dynamics::moment_residual_rate(
            model,
            &s.q,
            &s.omega,
            &self.omega_dot,
            &u_a,
            &u_a_dot,
            frame.map(|_| (&self.weights, &self.weights_rate)),
            &mut self.rate_scratch,
            &mut self.residual_rate,
        );
        self.dynamics
            .moment_response(model, &s.q, &self.residual_rate, &mut self.response);
        let mut jerk = V3::zeros();
        for i in 0..n {
            let qi = &s.q[i];
            let along = -self.omega_dot[i].dot(&self.q_dot[i]) / qi.norm_squared();
            let omega_ddot = qi * along - self.response[i];
            if chain {
                self.omega_ddot[i] = omega_ddot;
            }
            // q⃛ = ω̈ × q + 2 ω̇ × q̇ + ω × q̈.
            let q3 = omega_ddot.cross(&s.q[i])
                + self.omega_dot[i].cross(&self.q_dot[i]) * 2.0
                + s.omega[i].cross(&self.q_ddot[i]);
            jerk += q3 * model.link_len[i];
        }
        self.vehicle[3] = jerk;

        let um = at(self, -h, true);
        let up = at(self, h, true);
        [um, up]
    }
}

/// A point on the Taylor path of the closed loop: the chain (filled only
/// when the outer loop reads it) and the vehicle's position and velocity.
#[derive(Clone, Copy, Debug)]
pub struct PathPoint<'a> {
    pub q: &'a [V3],
    pub omega: &'a [V3],
    pub x: V3,
    pub v: V3,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::so3::exp_so3;

    /// The vehicle's jerk along the flow (what the taut law's second-order
    /// path needs) against an independent computation: central differences
    /// of whole sweeps of `ẍ = Σ l_i q̈_i` along `(q̇, ω̇, u̇_a)`, Richardson
    /// extrapolated (error O(δ⁴)). With `|q_i|` off 1 by 1e-10 too, as in
    /// an RK4 stage, where a one-sided difference of residuals was off by
    /// percents.
    #[test]
    fn the_jerk_is_the_derivative_of_the_sweeps_acceleration() {
        // Measured, jerk and worst link: 4.0e-10 and 1.7e-9 on unit links
        // (the reference's own error: its jerk moves by 1.6e-10 to 8.2e-10
        // as its steps go from 1e-3 to 1e-4), 1.6e-8 and 1.6e-8 with |q|
        // off by 1e-10 (the sweep's own equations off the sphere).
        for (off, bound, link_bound) in [(0.0, 1e-9, 1e-8), (5e-11, 5e-8, 5e-8)] {
            jerk_error(off, bound, link_bound);
        }
    }

    fn jerk_error(off: f64, bound: f64, link_bound: f64) {
        let n = 6;
        let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
        let q: Vec<V3> = (0..n)
            .map(|i| {
                let d = V3::new(0.3 * (i as f64).sin(), 0.2, -0.9).normalize();
                d * (1.0 + off * (i as f64 + 1.0))
            })
            .collect();
        let omega: Vec<V3> = q
            .iter()
            .enumerate()
            .map(|(i, qi)| V3::new(0.4, -0.3 * i as f64, 0.1).cross(qi))
            .collect();
        let s = State {
            q: q.clone(),
            omega: omega.clone(),
            r: exp_so3(&V3::new(0.1, -0.05, 0.02)),
            big_omega: V3::new(0.3, -0.2, 0.1),
            integral: V3::zeros(),
            rotors: Default::default(),
        };
        let f = 14.0;
        let u0 = -(s.r * E3) * f;
        let mut ff = Feedforward::new(n);
        let thrust = AppliedThrust { f, clipped: false };
        // `chain`: the flexible law's path, which keeps each ω̈_i.
        ff.predict(&model, &s, &u0, thrust, 1e-4, true, None, |_, _| u0);
        let jerk = ff.vehicle[3];
        // The applied thrust's rate with a constant command: ḟ = −u0·ḃ3.
        let b3 = s.r * E3;
        let b3_dot = s.r * s.big_omega.cross(&E3);
        let f_dot = -u0.dot(&b3_dot);
        let u_dot = -(b3 * f_dot + b3_dot * f);
        let mut d = Dynamics::new(n);
        let mut w0 = vec![V3::zeros(); n];
        d.omega_dot(&model, &q, &omega, &(-b3 * f), &mut w0);
        // ω̇_i of whole sweeps along the line, and ẍ = Σ l q̈ from them.
        let sweep = |tau: f64| {
            let qt: Vec<V3> = (0..n).map(|i| q[i] + omega[i].cross(&q[i]) * tau).collect();
            let wt: Vec<V3> = (0..n).map(|i| omega[i] + w0[i] * tau).collect();
            let mut a = vec![V3::zeros(); n];
            Dynamics::new(n).omega_dot(&model, &qt, &wt, &(-b3 * f + u_dot * tau), &mut a);
            let x_ddot = (0..n)
                .map(|i| {
                    (a[i].cross(&qt[i]) + wt[i].cross(&wt[i].cross(&qt[i]))) * model.link_len[i]
                })
                .sum::<V3>();
            (a, x_ddot)
        };
        let derivative = |h: f64| {
            let ((ap, xp), (am, xm)) = (sweep(h), sweep(-h));
            let a: Vec<V3> = (0..n).map(|i| (ap[i] - am[i]) / (2.0 * h)).collect();
            (a, (xp - xm) / (2.0 * h))
        };
        let ((a1, x1), (a2, x2)) = (derivative(1e-3), derivative(5e-4));
        let reference = (x2 * 4.0 - x1) / 3.0;
        let err = (jerk - reference).norm() / reference.norm();
        assert!(
            err < bound,
            "jerk {jerk:?} against {reference:?}: {err:.2e}"
        );
        assert!(reference.norm() > 1.0, "{reference:?}");
        // Each link's ω̈, its part along q_i too (ω̇ stays normal to q_i,
        // so ω̈·q = −ω̇·q̇, which the residuals alone do not give).
        let scale = a2.iter().map(|x| x.norm()).fold(0.0, f64::max);
        for i in 0..n {
            let want = (a2[i] * 4.0 - a1[i]) / 3.0;
            let gap = (ff.omega_ddot[i] - want).norm() / scale;
            assert!(
                gap < link_bound,
                "link {i}: ω̈ {:?} against {want:?}: {gap:.2e}",
                ff.omega_ddot[i]
            );
        }
    }
}
