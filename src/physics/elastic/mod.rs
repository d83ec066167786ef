//! SPEC §8's elastic tether: n spring-damper segments between n lumped
//! masses (the vehicle is the last node), paid out and reeled in by the
//! [`Winch`], integrated by explicit RK4 in O(n) a step. With
//! `mass_distribution = "uniform"` each segment is a uniform rod instead,
//! as the paper's links ([`MassDistribution::Uniform`]).
//!
//! **Model.** Segment i joins node i−1 (node 0 is the anchor) to node i.
//! Its rest length is `l0 = L/n` (L paid out by the drum) and its tension
//! `T_i = max(0, k (ℓ_i − l0) + c ε̇_i)` while stretched, exactly 0 while
//! slack (`ℓ_i ≤ l0`: a cable does not push), with `k = EA/l0`,
//! `c = c_A/l0` and `ε̇_i = ℓ̇_i − ℓ_i l̇0/l0` the stretch rate (l0 times
//! the strain rate): a segment lengthened by the drum at constant strain is
//! not damped. Each interior node carries one segment's mass `μ l0`, the
//! vehicle `m + μ l0/2`; the anchor's half segment rests on the station.
//!
//! **Mass flux.** While the drum pays out, every node gains mass at
//! `μ l̇0` (the vehicle at half that), and the mass that joins a node takes
//! on that node's velocity: `m_i a_i = F_i`, no thrust from the flux. The
//! energy it brings, `Σ ṁ_i (½ |v_i|² + g h_i)`, is part of
//! `winch_power`, so that `E(t) − E(0) = ∫ (thrust_power + drag_power +
//! anchor_power + winch_power + ground_power + damping_power) dt` holds to
//! the integrator's accuracy, with `E` the kinetic, potential and strain
//! energy ([`Cable::energy`]). Uniform segments: `𝐌 a = F` with the
//! consistent (tridiagonal) mass matrix; the mass paid out joins the
//! segments' linear velocity field, and its energy `½ vᵀ 𝐌̇ v` plus its
//! potential are in `winch_power`. The anchor's end of segment 1 then moves
//! with the station and is part of `E`: the station's force on it
//! (inertia, weight, drag share and pull) is what `anchor_power` and
//! `anchor_force` report.
//!
//! **Controllers.** They see the segments as the paper's links: `q_i` the
//! segment's direction, `ω_i = q_i × (v_i − v_{i−1})/ℓ_i`, and a model whose
//! links have the segments' current lengths and the mass `μ l0`. The taut
//! law's `x_d = L q_d` then uses the stretched length, where the vehicle is;
//! its attitude feedforward, like the flexible law, assumes rigid links.

// Segment i joins nodes i − 1 and i: indices say it more plainly than zips.
#![allow(clippy::needless_range_loop)]

mod material;

pub use material::{DEFAULT_ELASTIC, Elastic, MassDistribution};

use super::controller::{ControlOutput, Controller, Frame, ModelKind};
use super::dynamics::body_rate_dot;
use super::environment::Environment;
use super::model::Model;
use super::rotors::Rotors;
use super::sensors::{SensorRun, control, sense};
use super::sim::{InputHook, Pull};
use super::so3::{E3, M3, V3, hat, reorthonormalize};
use super::state::State;
use super::winch::{Winch, WinchRate, WinchState};

/// A node speed, m/s, past which an elastic run is declared diverged.
pub const MAX_NODE_SPEED: f64 = 1e3;

/// What the elastic tether integrates: the nodes (inertial), the vehicle's
/// attitude and the drum.
#[derive(Clone, Debug, PartialEq)]
pub struct Nodes {
    /// Node positions `x_1..x_n` (the last is the vehicle), m.
    pub x: Vec<V3>,
    pub v: Vec<V3>,
    pub r: M3,
    pub big_omega: V3,
    pub drum: WinchState,
    /// The flexible law's `∫ e_x dt` ([`State::integral`]).
    pub integral: V3,
    /// Lagging rotors' speeds, rad/s (SPEC §9; empty without them).
    pub rotors: Vec<f64>,
}

#[derive(Clone, Debug)]
struct Rate {
    x: Vec<V3>,
    v: Vec<V3>,
    r: M3,
    big_omega: V3,
    drum: WinchRate,
    integral: V3,
    rotors: Vec<f64>,
}

impl Rate {
    fn new(n: usize) -> Self {
        Self {
            x: vec![V3::zeros(); n],
            v: vec![V3::zeros(); n],
            r: M3::zeros(),
            big_omega: V3::zeros(),
            drum: WinchRate::default(),
            integral: V3::zeros(),
            rotors: Vec::new(),
        }
    }
}

/// One segment at an instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Segment {
    /// Unit vector from its lower node to its upper node.
    pub dir: V3,
    /// ℓ_i, m.
    pub len: f64,
    /// ℓ̇_i, m/s.
    pub rate: f64,
    /// `T_i`, N (0 when slack).
    pub tension: f64,
    /// The spring's part `k (ℓ_i − l0)` (0 when slack), N.
    pub spring: f64,
}

/// What one evaluation found besides the rates: for the samples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CableSample {
    pub control: Option<ControlOutput>,
    pub drag_power: f64,
    pub ground_power: f64,
    pub damping_power: f64,
    pub winch_power: f64,
    pub anchor_power: f64,
    pub wind_at_vehicle: V3,
    /// The anchor's position and velocity.
    pub anchor: (V3, V3),
    /// The drag on each segment (empty without tether drag).
    pub segment_drag: Vec<V3>,
    /// The force of the tether on the station, N: segment 1's pull, and
    /// with uniform segments also the inertia, weight and drag of its end
    /// there (the rigid chain's `G_0`).
    pub anchor_force: V3,
    /// The axial force where the tether holds the vehicle, N: the last
    /// segment's tension, and with uniform segments that of its end (the
    /// rigid chain's `G_n · q_n`).
    pub vehicle_tension: f64,
}

/// What a step needs from the simulation around the cable.
pub struct Context<'a> {
    /// The controllers' view of the tether (lengths and masses updated at
    /// every evaluation).
    pub model: &'a mut Model,
    /// The controllers' view of the state (directions and rates).
    pub state: &'a mut State,
    pub controller: &'a mut Controller,
    pub env: &'a mut Environment,
    pub pull: Option<Pull>,
    /// An inertial force on the vehicle and until when it acts.
    pub disturbance: Option<(V3, f64)>,
    /// SPEC §9's sensors between the controllers' view and the controller.
    pub sensors: Option<&'a mut SensorRun>,
    /// SPEC §9's rotors between the controller and the vehicle.
    pub rotors: Option<Rotors>,
    /// The step the run is at (the sensors' clock).
    pub steps: u64,
}

/// The elastic tether in a run: its material, the drum, the nodes and the
/// scratch of its RK4 (allocated once).
#[derive(Clone, Debug)]
pub struct Cable {
    pub elastic: Elastic,
    /// Mass per unit length μ, kg/m.
    pub mu: f64,
    /// The quadrotor's mass, kg (the last node's mass less the half segment).
    pub vehicle_mass: f64,
    pub winch: Option<Winch>,
    pub nodes: Nodes,
    stage: Nodes,
    k: [Rate; 4],
    pub segments: Vec<Segment>,
    force: Vec<V3>,
    /// The tridiagonal solve's eliminated upper diagonal (uniform segments).
    sweep: Vec<f64>,
    /// The last evaluation's powers and inputs.
    pub last: CableSample,
    /// The rotor speeds of the last evaluation (SPEC §9), rad/s.
    pub last_rotor_speed: [f64; crate::physics::rotors::COUNT],
}

impl Cable {
    /// A cable of `model`'s n segments (rest length `L/n`, `μ = m_t/L`)
    /// starting in the rigid `state`, each segment stretched by the tension
    /// the rigid chain carries at that instant (`link_tension`), so that a
    /// run starts near its static balance instead of dropping.
    pub fn new(
        elastic: Elastic,
        winch: Option<Winch>,
        model: &Model,
        state: &State,
        link_tension: &[f64],
    ) -> Self {
        let n = model.n();
        let length = model.tether_length();
        let l0 = length / n as f64;
        let k = elastic.axial_stiffness / l0;
        let (mut x, mut v) = (V3::zeros(), V3::zeros());
        let (mut xs, mut vs) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            let stretch = link_tension.get(i).copied().unwrap_or(0.0).max(0.0) / k;
            x += state.q[i] * (l0 + stretch);
            v += state.omega[i].cross(&state.q[i]) * l0;
            xs.push(x);
            vs.push(v);
        }
        let speed = winch.as_ref().map_or(0.0, |w| w.initial_speed(length));
        let nodes = Nodes {
            x: xs,
            v: vs,
            r: state.r,
            big_omega: state.big_omega,
            drum: WinchState {
                length,
                speed,
                integral: 0.0,
            },
            integral: state.integral,
            rotors: state.rotors.clone(),
        };
        let mut k = [Rate::new(n), Rate::new(n), Rate::new(n), Rate::new(n)];
        for r in &mut k {
            r.rotors.resize(state.rotors.len(), 0.0);
        }
        Self {
            elastic,
            mu: model.tether_mass() / length,
            vehicle_mass: model.m,
            winch,
            stage: nodes.clone(),
            nodes,
            k,
            segments: vec![Segment::default(); n],
            force: vec![V3::zeros(); n],
            sweep: vec![0.0; n],
            last: CableSample::default(),
            last_rotor_speed: [0.0; crate::physics::rotors::COUNT],
        }
    }

    pub fn n(&self) -> usize {
        self.nodes.x.len()
    }

    /// Lagging rotors at `speeds` from now on (empty: none), SPEC §9.
    pub fn set_rotors(&mut self, speeds: &[f64]) {
        self.nodes.rotors.clear();
        self.nodes.rotors.extend_from_slice(speeds);
        self.stage.rotors.clone_from(&self.nodes.rotors);
        for k in &mut self.k {
            k.rotors.resize(speeds.len(), 0.0);
        }
    }

    /// The mass of node i (0-based; n − 1 is the vehicle) at rest length l0.
    fn node_mass(&self, i: usize, l0: f64) -> f64 {
        if i + 1 < self.n() {
            self.mu * l0
        } else {
            self.vehicle_mass + 0.5 * self.mu * l0
        }
    }

    /// The segments of `nodes` with the anchor at `p0` moving at `v0`.
    fn segments_of(&self, nodes: &Nodes, p0: &V3, v0: &V3, out: &mut [Segment]) {
        let n = nodes.x.len();
        let l0 = nodes.drum.length / n as f64;
        let l0dot = nodes.drum.speed / n as f64;
        let k = self.elastic.axial_stiffness / l0;
        let c = self.elastic.axial_damping / l0;
        let (mut lower, mut vlower) = (*p0, *v0);
        for i in 0..n {
            let d = nodes.x[i] - lower;
            let len = d.norm();
            let dir = if len > 0.0 { d / len } else { -E3 };
            let rate = dir.dot(&(nodes.v[i] - vlower));
            let stretch = len - l0;
            let (spring, tension) = if stretch > 0.0 {
                let spring = k * stretch;
                (spring, (spring + c * (rate - len * l0dot / l0)).max(0.0))
            } else {
                (0.0, 0.0)
            };
            out[i] = Segment {
                dir,
                len,
                rate,
                tension,
                spring,
            };
            lower = nodes.x[i];
            vlower = nodes.v[i];
        }
    }

    /// Computes the segments of the current nodes (or the stage) at `t`
    /// and writes the controllers' rigid view of them into `model` and
    /// `state`; returns the anchor's motion.
    fn view(
        &mut self,
        t: f64,
        from_stage: bool,
        model: &mut Model,
        state: &mut State,
        env: &Environment,
    ) -> super::environment::AnchorMotion {
        let n = self.n();
        let anchor = env.anchor.at(t);
        let (p0, v0) = if env.anchor.moves() {
            (anchor.p, anchor.v)
        } else {
            (V3::zeros(), V3::zeros())
        };
        let mut segments = std::mem::take(&mut self.segments);
        let nodes = if from_stage { &self.stage } else { &self.nodes };
        self.segments_of(nodes, &p0, &v0, &mut segments);
        let l0 = nodes.drum.length / n as f64;
        // A slack segment may fold to nothing on the ground: the rigid view
        // keeps a twentieth of its rest length (for its rate; its direction
        // is then that of its nodes' last separation or straight up).
        let shortest = 0.05 * l0;
        model.set_links(segments.iter().map(|s| s.len.max(shortest)), self.mu * l0);
        model.nominal_length = nodes.drum.length;
        let mut vlower = v0;
        for i in 0..n {
            let s = &segments[i];
            state.q[i] = s.dir;
            state.omega[i] = s.dir.cross(&(nodes.v[i] - vlower)) / s.len.max(shortest);
            vlower = nodes.v[i];
        }
        state.r = nodes.r;
        state.big_omega = nodes.big_omega;
        state.integral = nodes.integral;
        state.rotors.clone_from(&nodes.rotors);
        self.segments = segments;
        super::environment::AnchorMotion {
            p: p0,
            v: v0,
            ..anchor
        }
    }

    /// Brings `model` and `state` up to the current nodes at `t` (after a
    /// step, whose last evaluation saw a stage).
    pub fn sync(&mut self, t: f64, model: &mut Model, state: &mut State, env: &Environment) {
        self.view(t, false, model, state, env);
    }

    /// The rates of `nodes` at `t` into `k[which]`, and the powers into
    /// `self.last` when `record`.
    fn eval(
        &mut self,
        t: f64,
        which: usize,
        from_stage: bool,
        record: bool,
        cx: &mut Context<'_>,
        hook: &mut impl InputHook,
    ) {
        let n = self.n();
        let anchor = self.view(t, from_stage, cx.model, cx.state, cx.env);
        let (p0, v0) = (anchor.p, anchor.v);
        let segments = std::mem::take(&mut self.segments);
        let nodes = if from_stage { &self.stage } else { &self.nodes };
        let l0 = nodes.drum.length / n as f64;
        let l0dot = nodes.drum.speed / n as f64;
        cx.controller.set_frame(
            cx.env
                .anchor
                .accelerates()
                .then(|| Frame::of(&anchor, cx.model.g)),
        );
        // The step's start (and a sample's instant): what the sensors keep.
        if which == 0
            && !from_stage
            && let Some(sr) = cx.sensors.as_deref_mut()
        {
            sense(
                sr,
                cx.controller,
                cx.model,
                cx.steps,
                t,
                cx.state,
                hook,
                record,
            );
        }
        let mut c = control(
            cx.sensors.as_deref_mut(),
            cx.controller,
            cx.model,
            t,
            cx.state,
            hook,
        );
        if let Some(r) = &cx.rotors {
            self.last_rotor_speed = r.apply(&mut c, cx.state, &mut self.k[which].rotors);
        }
        let g = E3 * cx.model.g;
        // Weights and tensions.
        let mut force = std::mem::take(&mut self.force);
        for (i, f) in force.iter_mut().enumerate() {
            *f = g * self.node_mass(i, l0);
        }
        for i in 0..n {
            let pull = segments[i].dir * segments[i].tension;
            force[i] -= pull;
            if i > 0 {
                force[i - 1] += pull;
            }
        }
        let disturbance = match cx.disturbance {
            Some((f, until)) if t < until => f,
            _ => V3::zeros(),
        };
        force[n - 1] += c.u + disturbance;
        // Drag on the segments (the anchor's share acts on the station) and
        // on the vehicle.
        let env = &mut *cx.env;
        let mut drag_power = 0.0;
        let uniform = self.elastic.mass == MassDistribution::Uniform;
        let mut anchor_drag = V3::zeros();
        if record {
            self.last.segment_drag.clear();
        }
        if env.tether_drag() > 0.0 {
            let (mut lower, mut vlower) = (p0, v0);
            for i in 0..n {
                let s = &segments[i];
                let qdot = (nodes.v[i] - vlower) / s.len.max(1e-12);
                let d = env.link_drag(&lower, &vlower, &s.dir, &qdot, s.len, t);
                force[i] += d.moment;
                drag_power += d.moment.dot(&nodes.v[i]);
                if i > 0 {
                    force[i - 1] += d.force - d.moment;
                    drag_power += (d.force - d.moment).dot(&vlower);
                } else if uniform {
                    // The anchor's end of a uniform segment is part of the
                    // tether's energy: its drag works on it.
                    anchor_drag = d.force - d.moment;
                    drag_power += anchor_drag.dot(&vlower);
                }
                if record {
                    self.last.segment_drag.push(d.force);
                }
                lower = nodes.x[i];
                vlower = nodes.v[i];
            }
        }
        let vehicle = (nodes.x[n - 1], nodes.v[n - 1]);
        let wind = if env.wind.blows() || env.drags() {
            env.wind_at(&vehicle.0, t)
        } else {
            V3::zeros()
        };
        let cv = env.vehicle_drag();
        if cv > 0.0 {
            let rel = wind - vehicle.1;
            let f = rel * (cv * rel.norm());
            force[n - 1] += f;
            drag_power += f.dot(&vehicle.1);
        }
        // The ground, at every node.
        let mut ground_power = 0.0;
        let mut ground_moment = None;
        if let (Some(ground), Some(z)) = (env.ground, env.ground_z(t)) {
            for i in 0..n {
                let share = if i + 1 < n { l0 } else { 1.0 };
                let f = ground.contact(z, &nodes.x[i], &nodes.v[i], share);
                force[i] += f;
                ground_power += f.dot(&nodes.v[i]);
                if i + 1 == n && f.z < 0.0 {
                    let m = ground.moment(-f.z, &nodes.big_omega);
                    ground_power += m.dot(&nodes.big_omega);
                    ground_moment = Some(m);
                }
            }
        }
        // The window's pull, split between a segment's two nodes.
        if let Some(p) = cx.pull {
            let (lo, vlo) = if p.link == 0 || p.link >= n {
                (p0, v0)
            } else {
                (nodes.x[p.link - 1], nodes.v[p.link - 1])
            };
            let (x, v) = if p.link >= n {
                vehicle
            } else {
                (
                    lo + (nodes.x[p.link] - lo) * p.arm,
                    vlo + (nodes.v[p.link] - vlo) * p.arm,
                )
            };
            let f = (p.target - x) * p.stiffness - v * p.damping;
            if p.link >= n {
                force[n - 1] += f;
            } else {
                force[p.link] += f * p.arm;
                if p.link > 0 {
                    force[p.link - 1] += f * (1.0 - p.arm);
                }
            }
        }
        let k = &mut self.k[which];
        for i in 0..n {
            k.x[i] = nodes.v[i];
        }
        let m_s = self.mu * l0;
        // The station's force on the tether (uniform segments: the
        // anchor's end of segment 1 moves with it and is in the energy).
        let mut anchor_reaction = -segments[0].dir * segments[0].tension;
        let mut vehicle_tension = segments[n - 1].tension;
        match self.elastic.mass {
            MassDistribution::Lumped => {
                let (m_node, m_vehicle) = (m_s, self.vehicle_mass + 0.5 * m_s);
                for i in 0..n {
                    k.v[i] = force[i] / if i + 1 < n { m_node } else { m_vehicle };
                }
            }
            MassDistribution::Uniform => {
                // 𝐌 a = F, 𝐌 tridiagonal: 2m/3 on the interior diagonal,
                // m_Q + m/3 at the vehicle, m/6 beside it; the anchor's
                // known acceleration moves its m/6 to the right side.
                let e = m_s / 6.0;
                let diag = |i: usize| {
                    if i + 1 < n {
                        2.0 * m_s / 3.0
                    } else {
                        self.vehicle_mass + m_s / 3.0
                    }
                };
                let sweep = &mut self.sweep;
                let mut denom = diag(0);
                k.v[0] = (force[0] - anchor.a * e) / denom;
                for i in 1..n {
                    sweep[i - 1] = e / denom;
                    denom = diag(i) - e * sweep[i - 1];
                    k.v[i] = (force[i] - k.v[i - 1] * e) / denom;
                }
                for i in (0..n - 1).rev() {
                    let next = k.v[i + 1];
                    k.v[i] -= next * sweep[i];
                }
                // Node 0's row: (m/3) a0 + (m/6) a1 = its weight, segment
                // 1's pull and drag share, and the station's force.
                anchor_reaction = anchor.a * (m_s / 3.0) + k.v[0] * e
                    - g * (0.5 * m_s)
                    - segments[0].dir * segments[0].tension
                    - anchor_drag;
                // The vehicle's end of segment n: its row less the
                // vehicle's own mass, along the segment.
                let below = if n > 1 { k.v[n - 2] } else { anchor.a };
                let top = segments[n - 1].dir;
                vehicle_tension = segments[n - 1].tension
                    + (k.v[n - 1] * (m_s / 3.0) + below * e - g * (0.5 * m_s)).dot(&top);
            }
        }
        let drum_tension = match self.elastic.mass {
            MassDistribution::Lumped => segments[0].tension,
            MassDistribution::Uniform => -anchor_reaction.dot(&segments[0].dir),
        };
        k.integral = c.integral_rate;
        match cx.controller.config().model {
            ModelKind::Full => {
                k.r = nodes.r * hat(&nodes.big_omega);
                k.big_omega = match ground_moment {
                    Some(m) => body_rate_dot(cx.model, &nodes.big_omega, &(c.moment + m)),
                    None => body_rate_dot(cx.model, &nodes.big_omega, &c.moment),
                };
            }
            ModelKind::Simplified => {
                k.r = M3::zeros();
                k.big_omega = V3::zeros();
            }
        }
        k.drum = match &self.winch {
            Some(w) => w.rate(t, &nodes.drum, drum_tension),
            None => WinchRate::default(),
        };
        if record {
            let ea = self.elastic.axial_stiffness;
            let mut damping_power = 0.0;
            let mut winch_power = 0.0;
            for s in &segments {
                if s.len > l0 {
                    let damper = s.tension - s.spring;
                    let scaling = s.len * l0dot / l0;
                    damping_power -= damper * (s.rate - scaling);
                    let stretch = s.len - l0;
                    winch_power -= damper * scaling
                        + s.spring * l0dot
                        + 0.5 * ea * stretch * stretch * l0dot / (l0 * l0);
                }
            }
            // The mass flux's energy (kinetic and potential, h = −x·e3).
            match self.elastic.mass {
                MassDistribution::Lumped => {
                    for i in 0..n {
                        let share = if i + 1 < n { 1.0 } else { 0.5 };
                        let e = 0.5 * nodes.v[i].norm_squared() - cx.model.g * nodes.x[i].dot(&E3);
                        winch_power += share * self.mu * l0dot * e;
                    }
                }
                MassDistribution::Uniform => {
                    // ½ vᵀ 𝐌̇ v and the potential of the mass paid out, the
                    // anchor's end included.
                    let mdot = self.mu * l0dot;
                    let (mut lower, mut vlower) = (p0, v0);
                    for i in 0..n {
                        let (x, v) = (nodes.x[i], nodes.v[i]);
                        winch_power += mdot / 6.0
                            * (vlower.norm_squared() + vlower.dot(&v) + v.norm_squared())
                            - 0.5 * mdot * cx.model.g * (lower + x).dot(&E3);
                        lower = x;
                        vlower = v;
                    }
                }
            }
            self.last = CableSample {
                control: Some(c),
                drag_power,
                ground_power,
                damping_power,
                winch_power,
                anchor_power: anchor_reaction.dot(&v0),
                wind_at_vehicle: wind,
                anchor: (p0, v0),
                segment_drag: std::mem::take(&mut self.last.segment_drag),
                anchor_force: -anchor_reaction,
                vehicle_tension,
            };
        }
        self.segments = segments;
        self.force = force;
    }

    fn set_stage(&mut self, from: usize, h: f64) {
        let (s, k) = (&self.nodes, &self.k[from]);
        for i in 0..s.x.len() {
            self.stage.x[i] = s.x[i] + k.x[i] * h;
            self.stage.v[i] = s.v[i] + k.v[i] * h;
        }
        self.stage.r = s.r + k.r * h;
        self.stage.big_omega = s.big_omega + k.big_omega * h;
        self.stage.integral = s.integral + k.integral * h;
        for (w, (w0, dw)) in self
            .stage
            .rotors
            .iter_mut()
            .zip(s.rotors.iter().zip(&k.rotors))
        {
            *w = w0 + dw * h;
        }
        self.stage.drum = s.drum.add(&k.drum, h);
    }

    /// One RK4 step of size `h` from `t`, the attitude re-projected onto
    /// SO(3); `cx.state` and `cx.model` are left describing the new nodes.
    pub fn step(&mut self, t: f64, h: f64, cx: &mut Context<'_>, hook: &mut impl InputHook) {
        cx.controller.begin_step(t);
        self.eval(t, 0, false, false, cx, hook);
        self.set_stage(0, h / 2.0);
        self.eval(t + h / 2.0, 1, true, false, cx, hook);
        self.set_stage(1, h / 2.0);
        self.eval(t + h / 2.0, 2, true, false, cx, hook);
        self.set_stage(2, h);
        self.eval(t + h, 3, true, false, cx, hook);
        let (s, k) = (&mut self.nodes, &self.k);
        let w = h / 6.0;
        for i in 0..s.x.len() {
            s.x[i] += (k[0].x[i] + k[1].x[i] * 2.0 + k[2].x[i] * 2.0 + k[3].x[i]) * w;
            s.v[i] += (k[0].v[i] + k[1].v[i] * 2.0 + k[2].v[i] * 2.0 + k[3].v[i]) * w;
        }
        s.r += (k[0].r + k[1].r * 2.0 + k[2].r * 2.0 + k[3].r) * w;
        s.r = reorthonormalize(&s.r);
        s.big_omega +=
            (k[0].big_omega + k[1].big_omega * 2.0 + k[2].big_omega * 2.0 + k[3].big_omega) * w;
        if cx.controller.integrates() {
            s.integral +=
                (k[0].integral + k[1].integral * 2.0 + k[2].integral * 2.0 + k[3].integral) * w;
        }
        for (j, speed) in s.rotors.iter_mut().enumerate() {
            *speed +=
                (k[0].rotors[j] + k[1].rotors[j] * 2.0 + k[2].rotors[j] * 2.0 + k[3].rotors[j]) * w;
        }
        let d = [k[0].drum, k[1].drum, k[2].drum, k[3].drum];
        s.drum.length += (d[0].length + 2.0 * d[1].length + 2.0 * d[2].length + d[3].length) * w;
        s.drum.speed += (d[0].speed + 2.0 * d[1].speed + 2.0 * d[2].speed + d[3].speed) * w;
        s.drum.integral +=
            (d[0].integral + 2.0 * d[1].integral + 2.0 * d[2].integral + d[3].integral) * w;
    }

    /// Evaluates the current instant once more for a sample: fills
    /// `self.last`, `self.segments`, `cx.state` and `cx.model`.
    pub fn observe(&mut self, t: f64, cx: &mut Context<'_>, hook: &mut impl InputHook) {
        cx.controller.begin_step(t);
        self.eval(t, 0, false, true, cx, hook);
    }

    /// The total energy: kinetic (nodes and the vehicle's rotation),
    /// potential (`g h`, h = −x·e3) and the segments' strain
    /// `½ k (ℓ − l0)²` while stretched, J.
    ///
    /// Uniform segments: each one's kinetic energy is eqn (T_i)'s,
    /// `m/6 (|v_{i−1}|² + v_{i−1}·v_i + |v_i|²)`, its potential that of its
    /// midpoint, the anchor's end (at the last evaluation's anchor) included.
    pub fn energy(&self, model: &Model) -> f64 {
        let n = self.n();
        let l0 = self.nodes.drum.length / n as f64;
        let k = self.elastic.axial_stiffness / l0;
        let mut e = 0.5 * self.nodes.big_omega.dot(&(model.j * self.nodes.big_omega));
        let (mut lower, mut vlower) = self.last.anchor;
        let m_s = self.mu * l0;
        for i in 0..n {
            let (x, v) = (self.nodes.x[i], self.nodes.v[i]);
            match self.elastic.mass {
                MassDistribution::Lumped => {
                    let m = self.node_mass(i, l0);
                    e += m * (0.5 * v.norm_squared() - model.g * x.dot(&E3));
                }
                MassDistribution::Uniform => {
                    e += m_s / 6.0 * (vlower.norm_squared() + vlower.dot(&v) + v.norm_squared())
                        - 0.5 * m_s * model.g * (lower + x).dot(&E3);
                    if i + 1 == n {
                        e += self.vehicle_mass * (0.5 * v.norm_squared() - model.g * x.dot(&E3));
                    }
                }
            }
            lower = x;
            vlower = v;
            let stretch = self.segments[i].len - l0;
            if stretch > 0.0 {
                e += 0.5 * k * stretch * stretch;
            }
        }
        e
    }

    /// Why the nodes are no longer a run: a number not finite, or a node
    /// faster than [`MAX_NODE_SPEED`].
    pub fn diverged(&self) -> Option<String> {
        if !self.is_finite() {
            return Some("the tether's nodes are no longer finite (NaN or ∞)".into());
        }
        let (i, v) = self
            .nodes
            .v
            .iter()
            .enumerate()
            .map(|(i, v)| (i, v.norm()))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        (v > MAX_NODE_SPEED).then(|| {
            format!(
                "node {} of the elastic tether moves at {v:.3e} m/s (> {MAX_NODE_SPEED:.0e})",
                i + 1
            )
        })
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        let s = &self.nodes;
        s.x.iter()
            .chain(&s.v)
            .all(|v| v.iter().all(|x| x.is_finite()))
            && s.r.iter().all(|x| x.is_finite())
            && s.big_omega.iter().all(|x| x.is_finite())
            && s.integral.iter().all(|x| x.is_finite())
            && s.drum.length.is_finite()
            && s.drum.speed.is_finite()
    }
}
