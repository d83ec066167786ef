//! The paper's rigid chain with a winch (SPEC §8): every link `l_i = L/n`
//! and `m_i = μ l_i` for the length `L(t)` the drum has paid out.
//!
//! **Kinematics.** Each material point of a link stays at a fixed fraction
//! `s` of it, so `ẋ(s) = ẋ_{i−1} + s (l̇ q + l q̇)` and the joint's relative
//! acceleration is `l q̈ + l̈ q + 2 l̇ q̇ = l (ω̇' × q) − (l‖ω‖² − l̈) q` with
//! `ω̇' = ω̇ + 2 (l̇/l) ω`: the fixed chain's form, which the O(n) sweep solves
//! unchanged when fed `‖ω‖² − l̈/l` ([`crate::physics::model::Model::stretch_accel`]);
//! then `ω̇ = ω̇' − 2 (l̇/l) ω`.
//!
//! **Mass flux.** The mass paid out joins each element of a link at that
//! element's velocity (each element obeys `dm a = dF`, as the elastic
//! tether's nodes do), so no impulse acts on the chain; the energy the new
//! mass brings, `∫ (½‖v‖² + g h) dṁ`, is part of `winch_power`.
//!
//! **Winch power.** The axial force `N(s)` along a stretching link does
//! the work `−l̇ ∫₀¹ N ds`, with (Newton on the part of link i above `s`)
//! `∫₀¹ N ds = q·[G_i + (m/2)(g e3 − ẍ_{i−1}) − (m/3) Δẍ_i]`; with the flux,
//! `E(t) − E(0) = ∫ (thrust_power + winch_power) dt` (tested from the CSV).
//!
//! The attitude feedforward sweeps the same model (the stretch included),
//! so the integrator reuses its `ω̇'` as for the fixed chain.
//!
//! **Tension mode.** The tension at the drum `T = G_0·q_1` depends on `L̈`,
//! which the loop sets from that tension: an algebraic loop, solved
//! exactly at every evaluation. For a given thrust `T` is affine in `L̈`
//! (the sweep is linear in its accelerations), so two sweeps give
//! `T(L̈) = T₀ + T₁ L̈`, and the drum's `L̈ = A(T(L̈))` (its PI command,
//! speed limits, lag and acceleration limit, continuous in `T`) has a root
//! in `[−a, a]`, found by bisection ([`Reel::solve_tension`]); a third
//! sweep runs the chain with it. The controller, which does not know what
//! the drum does in the instant, sees the links with `L̈ = 0`.

use super::model::Model;
use super::so3::{E3, V3};
use super::state::State;
use super::winch::{Winch, WinchRate, WinchState};

/// The drum of a rigid chain and its RK4 scratch.
#[derive(Clone, Debug)]
pub struct Reel {
    pub winch: Winch,
    pub drum: WinchState,
    pub stage: WinchState,
    pub k: [WinchRate; 4],
    /// Mass per unit length, kg/m.
    pub mu: f64,
}

impl Reel {
    /// The drum of `winch` on the chain of `model` as it is now.
    pub fn new(winch: Winch, model: &Model) -> Self {
        let length = model.tether_length();
        let drum = WinchState {
            length,
            speed: winch.initial_speed(length),
            integral: 0.0,
        };
        Self {
            winch,
            drum,
            stage: drum,
            k: [WinchRate::default(); 4],
            mu: model.tether_mass() / length,
        }
    }

    /// Sets `model`'s links for the drum state `d` at `t` and returns the
    /// drum's rate and `l̇/l`. In tension mode the rate waits for the
    /// tension ([`Reel::solve_tension`]): the links get `L̈ = 0` for now.
    pub fn prepare(&self, t: f64, d: &WinchState, model: &mut Model) -> (WinchRate, f64) {
        let n = model.n() as f64;
        let l = d.length / n;
        model.set_links(std::iter::repeat_n(l, model.n()), self.mu * l);
        let rate = if self.holds_tension() {
            WinchRate {
                length: d.speed,
                ..WinchRate::default()
            }
        } else {
            self.winch.rate(t, d, 0.0)
        };
        model.stretch_accel = rate.speed / d.length;
        model.stretch_rate = d.speed / d.length;
        model.nominal_length = d.length;
        (rate, model.stretch_rate)
    }

    /// Whether the drum holds a tension (its `L̈` depends on the chain's).
    pub fn holds_tension(&self) -> bool {
        matches!(self.winch.mode, super::winch::WinchMode::Tension { .. })
    }

    /// The drum's rate at `t` in state `d` when the tension at the drum is
    /// `t0 + t1 L̈`: the root of `L̈ = A(t0 + t1 L̈)` in `[−a, a]`
    /// (`A(T) + a ≥ 0` at `−a` and `A(T) − a ≤ 0` at `a`, and `A` is
    /// continuous), and the tension it makes. `A` is piecewise linear (a PI
    /// command and a lag between clamps), so regula falsi with the Illinois
    /// rule lands on the root's piece in a few evaluations where bisection
    /// takes 64; it keeps a bracket, so it cannot leave `[−a, a]`.
    pub fn solve_tension(&self, t: f64, d: &WinchState, t0: f64, t1: f64) -> (WinchRate, f64) {
        let a = self.winch.max_acceleration;
        let residual = |x: f64| self.winch.rate(t, d, t0 + t1 * x).speed - x;
        let (mut lo, mut hi) = (-a, a);
        let (mut r_lo, mut r_hi) = (residual(lo), residual(hi));
        let mut x = 0.5 * (lo + hi);
        let mut side = 0;
        for _ in 0..100 {
            if r_lo <= 0.0 {
                x = lo;
                break;
            }
            if r_hi >= 0.0 {
                x = hi;
                break;
            }
            x = lo + (hi - lo) * (r_lo / (r_lo - r_hi));
            if !(x > lo && x < hi) {
                x = 0.5 * (lo + hi);
            }
            let r = residual(x);
            if r == 0.0 || hi - lo <= 4.0 * f64::EPSILON * a || r.abs() <= 1e-13 * a {
                break;
            }
            // Illinois: a side kept twice has its residual halved, so the
            // next point moves off it.
            if r > 0.0 {
                (lo, r_lo) = (x, r);
                if side == 1 {
                    r_hi *= 0.5;
                }
                side = 1;
            } else {
                (hi, r_hi) = (x, r);
                if side == -1 {
                    r_lo *= 0.5;
                }
                side = -1;
            }
        }
        let tension = t0 + t1 * x;
        let mut rate = self.winch.rate(t, d, tension);
        // The root itself, not A of it (they differ by the solve's last
        // bits): the sweep and the drum then agree on L̈.
        rate.speed = x;
        (rate, tension)
    }
}

/// `ẋ` of the vehicle with the links' stretch rate `r = l̇/l`: `Σ (l̇ q +
/// l q̇)`.
pub fn vehicle_velocity(model: &Model, s: &State, r: f64) -> V3 {
    s.q.iter()
        .zip(&s.omega)
        .zip(&model.link_len)
        .map(|((q, w), l)| (q * r + w.cross(q)) * *l)
        .sum()
}

/// The total energy of the chain of varying length, `𝒯 + 𝒰 + ½ Ω·JΩ`,
/// its links moving as `ẋ(s) = ẋ_{i−1} + s w_i`, `w_i = l̇ q + l q̇`, from
/// the anchor at `p0` moving at `v0` (`None`: fixed at 0).
pub fn energy(model: &Model, s: &State, r: f64, anchor: Option<(V3, V3)>) -> f64 {
    let (mut x, mut v) = anchor.unwrap_or((V3::zeros(), V3::zeros()));
    let mut e = 0.0;
    for i in 0..s.n() {
        let (mi, li) = (model.link_mass[i], model.link_len[i]);
        let w = (s.q[i] * r + s.omega[i].cross(&s.q[i])) * li;
        e += 0.5 * mi * (v.norm_squared() + v.dot(&w) + w.norm_squared() / 3.0);
        e -= mi * model.g * E3.dot(&(x + s.q[i] * (0.5 * li)));
        x += s.q[i] * li;
        v += w;
    }
    e += 0.5 * model.m * v.norm_squared() - model.m * model.g * E3.dot(&x);
    e + 0.5 * s.big_omega.dot(&(model.j * s.big_omega))
}

/// The winch's power on the chain: the axial forces' work on the
/// stretching links plus the energy of the mass that joins them (see the
/// module's doc). `joint_force` are the sweep's `G_0..G_n`, `omega_dot` its
/// `ω̇'` (the sweep's own output, `ω̇ + 2 (l̇/l) ω`), `r = l̇/l`, `r2 = l̈/l`;
/// `loads` the sweep's loads, if it had any besides the weights (drag, the
/// ground): their first moment `P_i = Σ f_k s_k` on link i takes the place
/// of the weight's `(m/2) g e3` in `∫₀¹ N ds` (what acts above `s` on the
/// link, integrated over `s`; the drag, across the link, adds nothing to it,
/// a joint's ground contact does).
pub fn winch_power(
    model: &Model,
    s: &State,
    joint_force: &[V3],
    omega_dot: &[V3],
    (r, r2): (f64, f64),
    loads: Option<&super::dynamics::LinkLoads>,
    anchor: Option<(V3, V3)>,
) -> f64 {
    let g = E3 * model.g;
    // Positions and velocities inertial (the joining mass's energy is), the
    // accelerations relative to the anchor, whose frame the loads' apparent
    // weights describe.
    let (mut x, mut v) = anchor.unwrap_or((V3::zeros(), V3::zeros()));
    let mut a = V3::zeros();
    let mut p = 0.0;
    for i in 0..s.n() {
        let (mi, li, q, w) = (model.link_mass[i], model.link_len[i], s.q[i], s.omega[i]);
        let l_dot = r * li;
        let rel_v = (q * r + w.cross(&q)) * li;
        // Δẍ_i = l ω̇' × q − (l ‖ω‖² − l̈) q (= l ω̇ × q + 2 l̇ ω × q − …).
        let rel_a = omega_dot[i].cross(&q) * li - q * (li * w.norm_squared() - r2 * li);
        let above = match loads {
            Some(l) => l.moment[i] - a * (0.5 * mi),
            None => (g - a) * (0.5 * mi),
        };
        let axial = q.dot(&(joint_force[i + 1] + above - rel_a * (mi / 3.0)));
        p -= l_dot * axial;
        // The mass μ l̇ that joins, spread along the link at its velocity.
        let flux = model.link_mass[i] / li * l_dot;
        let ke = 0.5 * (v.norm_squared() + v.dot(&rel_v) + rel_v.norm_squared() / 3.0);
        let pe = -model.g * E3.dot(&(x + q * (0.5 * li)));
        p += flux * (ke + pe);
        x += q * li;
        v += rel_v;
        a += rel_a;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::winch::WinchMode;

    /// Regula falsi against 200 bisections of the same residual, over
    /// drums free, at their speed limit, braking for a length limit and at
    /// the acceleration clamp, with the tension falling or rising with L̈.
    #[test]
    fn the_tension_loops_root_is_the_bisections() {
        let winch = Winch {
            mode: WinchMode::Tension {
                tension: 8.0,
                kp: 2.0,
                ki: 0.5,
            },
            max_speed: 3.0,
            max_acceleration: 5.0,
            min_length: 0.5,
            max_length: 20.0,
        };
        let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 5, 0.3, 5.0).unwrap();
        let reel = Reel::new(winch.clone(), &model);
        let mut cases = 0;
        for (length, speed) in [
            (5.0, 0.0),
            (5.0, 2.9),
            (19.9, 1.0),
            (0.6, -1.0),
            (10.0, -3.0),
        ] {
            for t0 in [2.0, 7.9, 8.0, 8.3, 15.0, 40.0] {
                for t1 in [-0.8, -0.05, 0.0, 0.02] {
                    let d = WinchState {
                        length,
                        speed,
                        integral: 0.3,
                    };
                    let residual = |x: f64| winch.rate(0.0, &d, t0 + t1 * x).speed - x;
                    let (mut lo, mut hi) = (-5.0f64, 5.0f64);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if residual(mid) > 0.0 {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    let (rate, tension) = reel.solve_tension(0.0, &d, t0, t1);
                    assert!(
                        (rate.speed - lo).abs() <= 1e-12,
                        "L = {length}, L̇ = {speed}, T = {t0} + {t1} L̈: {} vs {lo}",
                        rate.speed
                    );
                    assert_eq!(tension, t0 + t1 * rate.speed);
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 120);
    }
}
