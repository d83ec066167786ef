//! Simulations in lanes (issue 23): up to [`WIDTH`] runs of the same n
//! stepped together, one per SIMD lane of [`LaneChain`], each lane's
//! state after every step bit-identical to what [`Simulation::step`] gives
//! that run alone.
//!
//! The whole step goes in lanes: the sweep, `q̇ = ω × q`, the vehicle's
//! attitude (`R Ω̂`, (eqn Wdot), nalgebra's products in nalgebra's order:
//! [`M3L`]), the open loop's thrust `−f R e3`, the RK4 stages and sum, the
//! projection onto (S²)ⁿ × SO(3) and a test for divergence (a lane it
//! suspects is judged by [`Simulation::check`] itself, so the error is the
//! single run's). Each lane's [`Simulation`] keeps its time and step count;
//! its `state` is written back at [`Lanes::sync`]. Wind's drag and a moving
//! anchor's apparent gravity are each lane's own loads, computed by its own
//! `Environment::loads` at its stage state (scalar, O(n)), and swept in
//! lanes. What can run this way ([`Simulation::lane_ready`]): the rigid
//! chain, with a controller whose output depends on nothing but `R e3`
//! (modes `none` and `open-loop`: the search and learning runs of free and
//! driven chains), wind, drag and a moving anchor allowed, no ground,
//! winch, elastic cable, sensors, rotors, pull or impulse. Anything else
//! runs alone, as before.

pub use super::super::lanes_chain::WIDTH;
use super::super::lanes_chain::{Fv, LaneChain, M3L, X3};
use super::{ControlOutput, LinkLoads, MAX_RATE, ModelKind, SimError, Simulation};
use crate::physics::model::Model;
use crate::physics::so3::{E3, M3, V3};
use crate::physics::state::State;

impl Simulation {
    /// Whether [`Lanes`] can step this run: see the module's doc.
    pub fn lane_ready(&self) -> bool {
        self.cable.is_none()
            && self.reel.is_none()
            && self.rotors.is_none()
            && self.sensors.is_none()
            && self.pull.is_none()
            && self.disturbance.is_none()
            // Wind's drag and a moving anchor's apparent gravity are loads
            // the lanes take per lane; the ground's contact is not.
            && self.env.ground.is_none()
            && self.env_now.ground_moment == V3::zeros()
            && self.state.rotors.is_empty()
            && self.controller.is_open_loop()
            && !self.controller.integrates()
            // A start that is not finite fails its first step's check
            // alone (the lanes test only what a step changes).
            && self.state.is_finite()
    }
}

/// The lanes' own state: every lane's `q_i, ω_i, R, Ω` (the simulations'
/// `state` is written back by [`Lanes::sync`]), the RK4 stages'
/// derivatives and the stage state, and each lane's constants.
pub struct Lanes {
    chain: LaneChain,
    lanes: usize,
    alive: [bool; WIDTH],
    now: LaneState,
    stage: LaneState,
    kq: [Vec<X3>; 4],
    komega: [Vec<X3>; 4],
    kr: [M3L; 4],
    kbig: [X3; 4],
    /// Per lane: the full model (else the simplified one, whose `R` and
    /// `Ω` stand still), `J`, `J⁻¹`, `m g`, and the open loop's output:
    /// `f` and `M` (full) or `u` (simplified) after the limits, which do
    /// not depend on the state
    /// ([`crate::physics::controller::Controller::open_loop_output`]).
    full: [bool; WIDTH],
    j: M3L,
    j_inv: M3L,
    mg: Fv,
    f: Fv,
    moment: X3,
    u_fixed: X3,
    /// The lanes with loads (drag, a moving anchor's apparent gravity:
    /// `Simulation::env_loads`), their stage state and loads as the single
    /// run forms them, and the sweep's per-link terms: those loads, or for
    /// a lane without, the plain sweep's `e3 (m_i/2) g` and `e3 m_i g`.
    loaded: [bool; WIDTH],
    any_loaded: bool,
    stage_state: Vec<State>,
    link_loads: Vec<LinkLoads>,
    load_moment: Vec<X3>,
    load_force: Vec<X3>,
}

/// Every lane's `q_i, ω_i, R, Ω`: the state, or an RK4 stage's.
#[derive(Clone, Debug)]
struct LaneState {
    q: Vec<X3>,
    omega: Vec<X3>,
    r: M3L,
    big_omega: X3,
}

/// Why a set of simulations cannot share lanes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LaneError {
    #[error("lanes take 1 to {WIDTH} simulations, not {0}")]
    Count(usize),
    #[error("the simulations have {0} and {1} links: lanes take one n")]
    Links(usize, usize),
    #[error("simulation {0} cannot run in lanes (see Simulation::lane_ready)")]
    NotReady(usize),
}

/// Lane by lane, `a` where `full`, else `b`.
#[inline(always)]
fn select(full: &[bool; WIDTH], a: Fv, b: Fv) -> Fv {
    Fv::from_fn(|k| if full[k] { a.0[k] } else { b.0[k] })
}

impl Lanes {
    /// Lanes for `sims` (1 to [`WIDTH`], all of one n, all
    /// [`Simulation::lane_ready`]), starting from their states. The lanes
    /// keep each simulation's model and open-loop output as they are now:
    /// after changing a simulation's model, controller or state, make new
    /// lanes.
    pub fn new(sims: &[Simulation]) -> Result<Self, LaneError> {
        if sims.is_empty() || sims.len() > WIDTH {
            return Err(LaneError::Count(sims.len()));
        }
        let n = sims[0].model.n();
        for (k, s) in sims.iter().enumerate() {
            if s.model.n() != n {
                return Err(LaneError::Links(n, s.model.n()));
            }
            if !s.lane_ready() {
                return Err(LaneError::NotReady(k));
            }
        }
        let models: Vec<_> = sims.iter().map(|s| &s.model).collect();
        // Lanes past the last simulation repeat it (never read back).
        let sim = |k: usize| &sims[k.min(sims.len() - 1)];
        let out: Vec<ControlOutput> = (0..WIDTH)
            .map(|k| sim(k).controller.open_loop_output(&M3::identity()))
            .collect();
        let zero = vec![X3::default(); n];
        let loaded: [bool; WIDTH] = std::array::from_fn(|k| k < sims.len() && sim(k).env_loads());
        // Without loads, the plain sweep's terms, as it computes them.
        let plain =
            |i: usize, f: &dyn Fn(&Model, usize) -> f64| X3::gather(|k| E3 * f(&sim(k).model, i));
        let load_moment = (0..n)
            .map(|i| plain(i, &|m, i| 0.5 * m.link_mass[i] * m.g))
            .collect();
        let load_force = (0..n)
            .map(|i| plain(i, &|m, i| m.link_mass[i] * m.g))
            .collect();
        Ok(Self {
            chain: LaneChain::new(&models),
            lanes: sims.len(),
            alive: std::array::from_fn(|k| k < sims.len()),
            now: LaneState {
                q: (0..n).map(|i| X3::gather(|k| sim(k).state.q[i])).collect(),
                omega: (0..n)
                    .map(|i| X3::gather(|k| sim(k).state.omega[i]))
                    .collect(),
                r: M3L::gather(|k| sim(k).state.r),
                big_omega: X3::gather(|k| sim(k).state.big_omega),
            },
            stage: LaneState {
                q: zero.clone(),
                omega: zero.clone(),
                r: M3L::default(),
                big_omega: X3::default(),
            },
            kq: std::array::from_fn(|_| zero.clone()),
            komega: std::array::from_fn(|_| zero.clone()),
            kr: [M3L::default(); 4],
            kbig: [X3::default(); 4],
            full: std::array::from_fn(|k| sim(k).controller.config().model == ModelKind::Full),
            j: M3L::gather(|k| sim(k).model.j),
            j_inv: M3L::gather(|k| sim(k).model.j_inv),
            mg: Fv::from_fn(|k| sim(k).model.m * sim(k).model.g),
            f: Fv::from_fn(|k| out[k].f),
            moment: X3::gather(|k| out[k].moment),
            u_fixed: X3::gather(|k| out[k].u),
            loaded,
            any_loaded: loaded.iter().any(|&l| l),
            stage_state: (0..WIDTH).map(|k| sim(k).state.clone()).collect(),
            link_loads: vec![LinkLoads::default(); WIDTH],
            load_moment,
            load_force,
        })
    }

    /// Whether lane `k` still steps.
    pub fn alive(&self, k: usize) -> bool {
        self.alive[k]
    }

    /// Stops lane `k` (its simulation keeps the state of its last step).
    pub fn stop(&mut self, k: usize) {
        self.alive[k] = false;
    }

    /// Writes every live lane's state into its simulation, for
    /// [`Simulation::sample`] and whatever else reads it.
    pub fn sync(&self, sims: &mut [Simulation]) {
        for (k, sim) in sims.iter_mut().enumerate().take(self.lanes) {
            if self.alive[k] {
                self.sync_lane(k, sim);
            }
        }
    }

    fn sync_lane(&self, k: usize, sim: &mut Simulation) {
        for (i, (q, w)) in self.now.q.iter().zip(&self.now.omega).enumerate() {
            sim.state.q[i] = q.lane(k);
            sim.state.omega[i] = w.lane(k);
        }
        sim.state.r = self.now.r.lane(k);
        sim.state.big_omega = self.now.big_omega.lane(k);
    }

    /// One RK4 step of every live lane: [`Simulation::step`] for each,
    /// bit for bit. A lane whose state diverges gets its error, with its
    /// state written back, and stops; the others go on.
    pub fn step(&mut self, sims: &mut [Simulation]) -> [Option<SimError>; WIDTH] {
        assert_eq!(
            sims.len(),
            self.lanes,
            "Lanes::step: the simulations it was made for"
        );
        let h = Fv::from_fn(|k| sims[k.min(self.lanes - 1)].dt);
        let half = Fv::from_fn(|k| h.0[k] / 2.0);
        // The stages' times, as `Simulation::step` forms them.
        let t = Fv::from_fn(|k| sims[k.min(self.lanes - 1)].t);
        let (t_half, t_end) = (t + half, t + h);
        self.eval(sims, 0, false, t);
        self.set_stage(0, half);
        self.eval(sims, 1, true, t_half);
        self.set_stage(1, half);
        self.eval(sims, 2, true, t_half);
        self.set_stage(2, h);
        self.eval(sims, 3, true, t_end);
        let w = Fv::from_fn(|k| h.0[k] / 6.0);
        let two = Fv::splat(2.0);
        let sum = |k: &[X3; 4]| {
            k[0].add(&k[1].scale(two))
                .add(&k[2].scale(two))
                .add(&k[3])
                .scale(w)
        };
        for i in 0..self.now.q.len() {
            let kq = [self.kq[0][i], self.kq[1][i], self.kq[2][i], self.kq[3][i]];
            let kw = [
                self.komega[0][i],
                self.komega[1][i],
                self.komega[2][i],
                self.komega[3][i],
            ];
            self.now.q[i] = self.now.q[i].add(&sum(&kq));
            self.now.omega[i] = self.now.omega[i].add(&sum(&kw));
        }
        let kr = &self.kr;
        let dr = kr[0]
            .add(&kr[1].scale(two))
            .add(&kr[2].scale(two))
            .add(&kr[3])
            .scale(w);
        self.now.r = self.now.r.add(&dr);
        self.now.big_omega = self.now.big_omega.add(&sum(&self.kbig));
        // State::project: q ← q/‖q‖, ω ← ω − q (ω·q), R polar-projected.
        let mut bad = Fv::splat(0.0);
        let mut spin = Fv::splat(0.0);
        for (q, w) in self.now.q.iter_mut().zip(self.now.omega.iter_mut()) {
            let norm = q.dot(q).sqrt();
            *q = q.map_div(norm);
            *w = w.sub(&q.scale(w.dot(q)));
            // Any NaN or ∞ makes `bad` NaN; the fastest link's rate².
            bad = bad + (q.x + q.y + q.z + w.x + w.y + w.z) * 0.0;
            let w2 = w.dot(w);
            spin = Fv::from_fn(|k| spin.0[k].max(w2.0[k]));
        }
        self.now.r = self.now.r.reorthonormalize();
        for c in &self.now.r.c {
            bad = bad + (c.x + c.y + c.z) * 0.0;
        }
        let b = &self.now.big_omega;
        bad = bad + (b.x + b.y + b.z) * 0.0;
        let body = b.dot(b);
        let mut out: [Option<SimError>; WIDTH] = Default::default();
        // A lane near a bound is checked by `Simulation::check` itself (the
        // test here only has to be at least as quick to suspect).
        let near = 0.99 * MAX_RATE * MAX_RATE;
        for (k, sim) in sims.iter_mut().enumerate() {
            if !self.alive[k] {
                continue;
            }
            sim.tick();
            if bad.0[k].is_nan() || spin.0[k] > near || body.0[k] > near {
                self.sync_lane(k, sim);
                if let Err(e) = sim.check() {
                    out[k] = Some(e);
                    self.alive[k] = false;
                }
            }
        }
        out
    }

    /// [`Simulation::eval`] of stage `which` for every lane.
    fn eval(&mut self, sims: &mut [Simulation], which: usize, from_stage: bool, t: Fv) {
        if self.any_loaded {
            self.take_loads(sims, from_stage, t);
        }
        let s = if from_stage { &self.stage } else { &self.now };
        let (q, w, r, big) = (&s.q, &s.omega, &s.r, &s.big_omega);
        // The open loop's thrust: full, `−(R e3) f`; simplified, fixed.
        let e3 = X3 {
            x: Fv::splat(0.0),
            y: Fv::splat(0.0),
            z: Fv::splat(1.0),
        };
        let u_full = r.mul_vec(&e3).neg().scale(self.f);
        let full = &self.full;
        let u = X3 {
            x: select(full, u_full.x, self.u_fixed.x),
            y: select(full, u_full.y, self.u_fixed.y),
            z: select(full, u_full.z, self.u_fixed.z),
        };
        // force = u + 0 (no impulse); top = force + m g e3.
        let zero = X3::default();
        let weight = X3 {
            x: Fv::splat(0.0) * self.mg,
            y: Fv::splat(0.0) * self.mg,
            z: self.mg,
        };
        let mut top = u.add(&zero).add(&weight);
        for k in (0..WIDTH).filter(|&k| self.loaded[k]) {
            // `u + loads.vehicle` for a lane with loads.
            top.set_lane(k, &(u.add(&zero).lane(k) + self.link_loads[k].vehicle));
        }
        // Full: Ṙ = R Ω̂, Ω̇ of (eqn Wdot); simplified: both zero.
        let kr = r.mul(&M3L::hat(big));
        let kb = self
            .j_inv
            .mul_vec(&self.moment.sub(&big.cross(&self.j.mul_vec(big))));
        let pick = |a: &X3| X3 {
            x: select(full, a.x, Fv::splat(0.0)),
            y: select(full, a.y, Fv::splat(0.0)),
            z: select(full, a.z, Fv::splat(0.0)),
        };
        self.kr[which] = M3L {
            c: [pick(&kr.c[0]), pick(&kr.c[1]), pick(&kr.c[2])],
        };
        self.kbig[which] = pick(&kb);
        let loads = self
            .any_loaded
            .then_some((&self.load_moment[..], &self.load_force[..]));
        self.chain
            .omega_dot(q, w, &top, loads, &mut self.komega[which]);
        for (kq, (q, w)) in self.kq[which].iter_mut().zip(q.iter().zip(w)) {
            *kq = w.cross(q);
        }
    }

    /// `Environment::loads` of each lane with loads at its stage state
    /// and time `t` (what `Simulation::update_loads` computes), into the
    /// sweep's per-link terms.
    fn take_loads(&mut self, sims: &mut [Simulation], from_stage: bool, t: Fv) {
        let s = if from_stage { &self.stage } else { &self.now };
        let (q, w, r, big) = (&s.q, &s.omega, &s.r, &s.big_omega);
        for (k, sim) in sims.iter_mut().enumerate() {
            if !(self.loaded[k] && self.alive[k]) {
                continue;
            }
            let st = &mut self.stage_state[k];
            for (i, (qi, wi)) in q.iter().zip(w).enumerate() {
                st.q[i] = qi.lane(k);
                st.omega[i] = wi.lane(k);
            }
            st.r = r.lane(k);
            st.big_omega = big.lane(k);
            let loads = &mut self.link_loads[k];
            sim.env_now = sim.env.loads(&sim.model, st, t.0[k], loads);
            for (i, (m, f)) in loads.moment.iter().zip(&loads.force).enumerate() {
                self.load_moment[i].set_lane(k, m);
                self.load_force[i].set_lane(k, f);
            }
        }
    }

    /// [`Simulation::set_stage`]: the stage state `s + k_from h`.
    fn set_stage(&mut self, from: usize, h: Fv) {
        for i in 0..self.now.q.len() {
            self.stage.q[i] = self.now.q[i].add(&self.kq[from][i].scale(h));
            self.stage.omega[i] = self.now.omega[i].add(&self.komega[from][i].scale(h));
        }
        self.stage.r = self.now.r.add(&self.kr[from].scale(h));
        self.stage.big_omega = self.now.big_omega.add(&self.kbig[from].scale(h));
    }
}
