//! Simulations in lanes (issue 23): up to [`WIDTH`] runs of the same n
//! stepped together, one per SIMD lane of [`LaneChain`], each lane's
//! state after every step bit-identical to what [`Simulation::step`] gives
//! that run alone.
//!
//! What goes in lanes: every O(n) part of the step (the sweep, `q̇ = ω × q`,
//! the RK4 stages and sum, the projection onto S², the divergence check).
//! The vehicle's attitude (`R`, `Ω`: a fixed 3 × 3 cost a stage) stays in
//! each lane's own [`Simulation`] and is stepped by the very nalgebra
//! expressions of [`Simulation::step`]. What can run this way
//! ([`Simulation::lane_ready`]): the rigid chain on a fixed anchor, with a
//! controller whose output depends on nothing but `R e3` (modes `none` and
//! `open-loop`; the search and learning runs of free and driven chains), no
//! wind, drag, ground, winch, elastic cable, sensors, rotors, pull or
//! impulse. Anything else runs alone, as before.

use super::super::lanes_chain::{F4, LaneChain, WIDTH, X3};
use super::{MAX_RATE, ModelKind, SimError, Simulation, body_rate_dot, hat};
use crate::physics::so3::{E3, M3, V3};

impl Simulation {
    /// Whether [`Lanes`] can step this run: see the module's doc.
    pub fn lane_ready(&self) -> bool {
        self.cable.is_none()
            && self.reel.is_none()
            && self.rotors.is_none()
            && self.sensors.is_none()
            && self.pull.is_none()
            && self.disturbance.is_none()
            && !self.env_loads()
            && !self.env.anchor.moves()
            && self.env.ground.is_none()
            && self.env_now.ground_moment == V3::zeros()
            && self.state.rotors.is_empty()
            && self.controller.is_open_loop()
            && !self.controller.integrates()
    }
}

/// The lanes' own state: the links' `q_i, ω_i` of every lane (the
/// simulations' `state.q`, `state.omega` are written back by
/// [`Lanes::sync`]), the RK4 stages' derivatives and the stage state.
pub struct Lanes {
    chain: LaneChain,
    lanes: usize,
    alive: [bool; WIDTH],
    q: Vec<X3>,
    omega: Vec<X3>,
    stage_q: Vec<X3>,
    stage_omega: Vec<X3>,
    kq: [Vec<X3>; 4],
    komega: [Vec<X3>; 4],
    /// Per lane: the stage's attitude and its derivatives.
    stage_r: [M3; WIDTH],
    stage_big_omega: [V3; WIDTH],
    kr: [[M3; WIDTH]; 4],
    kbig: [[V3; WIDTH]; 4],
    top: X3,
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

fn gather(f: impl Fn(usize) -> V3) -> X3 {
    let v: [V3; WIDTH] = std::array::from_fn(f);
    X3 {
        x: F4::from_fn(|k| v[k].x),
        y: F4::from_fn(|k| v[k].y),
        z: F4::from_fn(|k| v[k].z),
    }
}

fn lane(x: &X3, k: usize) -> V3 {
    V3::new(x.x.0[k], x.y.0[k], x.z.0[k])
}

impl Lanes {
    /// Lanes for `sims` (1 to [`WIDTH`], all of one n, all
    /// [`Simulation::lane_ready`]), starting from their states.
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
        let at = |k: usize| &sims[k.min(sims.len() - 1)].state;
        let zero = vec![X3::default(); n];
        Ok(Self {
            chain: LaneChain::new(&models),
            lanes: sims.len(),
            alive: std::array::from_fn(|k| k < sims.len()),
            q: (0..n).map(|i| gather(|k| at(k).q[i])).collect(),
            omega: (0..n).map(|i| gather(|k| at(k).omega[i])).collect(),
            stage_q: zero.clone(),
            stage_omega: zero.clone(),
            kq: std::array::from_fn(|_| zero.clone()),
            komega: std::array::from_fn(|_| zero.clone()),
            stage_r: [M3::zeros(); WIDTH],
            stage_big_omega: [V3::zeros(); WIDTH],
            kr: [[M3::zeros(); WIDTH]; 4],
            kbig: [[V3::zeros(); WIDTH]; 4],
            top: X3::default(),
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

    /// Writes every live lane's links into its simulation's state, for
    /// [`Simulation::sample`] and whatever else reads it.
    pub fn sync(&self, sims: &mut [Simulation]) {
        for (k, sim) in sims.iter_mut().enumerate().take(self.lanes) {
            if self.alive[k] {
                self.sync_lane(k, sim);
            }
        }
    }

    fn sync_lane(&self, k: usize, sim: &mut Simulation) {
        for (i, (q, w)) in self.q.iter().zip(&self.omega).enumerate() {
            sim.state.q[i] = lane(q, k);
            sim.state.omega[i] = lane(w, k);
        }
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
        let h = F4::from_fn(|k| sims[k.min(self.lanes - 1)].dt);
        let half = F4::from_fn(|k| h.0[k] / 2.0);
        self.eval(sims, 0, false);
        self.set_stage(sims, 0, half);
        self.eval(sims, 1, true);
        self.set_stage(sims, 1, half);
        self.eval(sims, 2, true);
        self.set_stage(sims, 2, h);
        self.eval(sims, 3, true);
        let w = F4::from_fn(|k| h.0[k] / 6.0);
        let two = F4::splat(2.0);
        let (kq, kw) = (&self.kq, &self.komega);
        for i in 0..self.q.len() {
            let sum = |k: &[Vec<X3>; 4]| {
                k[0][i]
                    .add(&k[1][i].scale(two))
                    .add(&k[2][i].scale(two))
                    .add(&k[3][i])
                    .scale(w)
            };
            self.q[i] = self.q[i].add(&sum(kq));
            self.omega[i] = self.omega[i].add(&sum(kw));
        }
        // State::project on the links: q ← q/‖q‖, ω ← ω − q (ω·q).
        let mut bad = F4::splat(0.0);
        let mut spin = F4::splat(0.0);
        for (q, w) in self.q.iter_mut().zip(self.omega.iter_mut()) {
            let norm = q.dot(q).sqrt();
            *q = q.map_div(norm);
            *w = w.sub(&q.scale(w.dot(q)));
            // Any NaN or ∞ makes `bad` NaN; the fastest link's rate².
            bad = bad + (q.x + q.y + q.z + w.x + w.y + w.z) * 0.0;
            let w2 = w.dot(w);
            spin = F4::from_fn(|k| spin.0[k].max(w2.0[k]));
        }
        let mut out: [Option<SimError>; WIDTH] = Default::default();
        for (k, sim) in sims.iter_mut().enumerate() {
            if !self.alive[k] {
                continue;
            }
            let kr = &self.kr;
            let kb = &self.kbig;
            let w = w.0[k];
            let s = &mut sim.state;
            s.r += (kr[0][k] + kr[1][k] * 2.0 + kr[2][k] * 2.0 + kr[3][k]) * w;
            s.big_omega += (kb[0][k] + kb[1][k] * 2.0 + kb[2][k] * 2.0 + kb[3][k]) * w;
            s.r = crate::physics::so3::reorthonormalize(&s.r);
            sim.tick();
            let suspect = bad.0[k].is_nan()
                || spin.0[k] > MAX_RATE * MAX_RATE
                || !sim.state.r.iter().all(|x| x.is_finite())
                || !sim.state.big_omega.iter().all(|x| x.is_finite())
                || sim.state.big_omega.norm() > MAX_RATE;
            if suspect {
                self.sync_lane(k, sim);
                if let Err(e) = sim.check() {
                    out[k] = Some(e);
                    self.alive[k] = false;
                }
            }
        }
        out
    }

    /// [`Simulation::eval`] of stage `which` for every live lane.
    fn eval(&mut self, sims: &mut [Simulation], which: usize, from_stage: bool) {
        for (k, sim) in sims.iter_mut().enumerate() {
            if !self.alive[k] {
                continue;
            }
            let (r, big_omega) = if from_stage {
                (self.stage_r[k], self.stage_big_omega[k])
            } else {
                (sim.state.r, sim.state.big_omega)
            };
            let c = sim.controller.open_loop_output(&r);
            let force = c.u + V3::zeros();
            let top = force + E3 * (sim.model.m * sim.model.g);
            for (f, v) in [
                (&mut self.top.x, top.x),
                (&mut self.top.y, top.y),
                (&mut self.top.z, top.z),
            ] {
                f.0[k] = v;
            }
            match sim.controller.config().model {
                ModelKind::Full => {
                    self.kr[which][k] = r * hat(&big_omega);
                    self.kbig[which][k] = body_rate_dot(&sim.model, &big_omega, &c.moment);
                }
                ModelKind::Simplified => {
                    self.kr[which][k] = M3::zeros();
                    self.kbig[which][k] = V3::zeros();
                }
            }
        }
        let (q, w) = if from_stage {
            (&self.stage_q, &self.stage_omega)
        } else {
            (&self.q, &self.omega)
        };
        self.chain
            .omega_dot(q, w, &self.top, &mut self.komega[which]);
        for (kq, (q, w)) in self.kq[which].iter_mut().zip(q.iter().zip(w)) {
            *kq = w.cross(q);
        }
    }

    /// [`Simulation::set_stage`]: the stage state `s + k_from h`.
    fn set_stage(&mut self, sims: &[Simulation], from: usize, h: F4) {
        for i in 0..self.q.len() {
            self.stage_q[i] = self.q[i].add(&self.kq[from][i].scale(h));
            self.stage_omega[i] = self.omega[i].add(&self.komega[from][i].scale(h));
        }
        for (k, sim) in sims.iter().enumerate() {
            if self.alive[k] {
                let s = &sim.state;
                self.stage_r[k] = s.r + self.kr[from][k] * h.0[k];
                self.stage_big_omega[k] = s.big_omega + self.kbig[from][k] * h.0[k];
            }
        }
    }
}
