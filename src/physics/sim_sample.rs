//! What a front end records at one instant ([`Sample`]) and how a
//! [`Simulation`] fills it: the controller and the dynamics evaluated once
//! more at the current state, nothing changed; the elastic tether's from
//! its nodes.

use super::*;
use crate::physics::elastic::MassDistribution;

/// Everything a front end records at one instant.
#[derive(Clone, Debug)]
pub struct Sample {
    pub t: f64,
    pub x: V3,
    pub v: V3,
    pub control: ControlOutput,
    /// Tension at the quadrotor joint.
    pub tension: f64,
    /// Axial force in the middle of each link (> 0 stretched).
    pub link_tension: Vec<f64>,
    pub energy: f64,
    pub r: M3,
    /// End points `x_i`.
    pub link_ends: Vec<V3>,
    pub q: Vec<V3>,
    /// The ground station `p0` (SPEC §6; 0 for a fixed anchor).
    pub anchor: V3,
    /// The wind at the vehicle, gusts included (inertial).
    pub wind: V3,
    /// Power of all drag forces, W.
    pub drag_power: f64,
    /// Power of the thrust and the moment, `u·v + M·Ω` (inertial `v`), W.
    pub thrust_power: f64,
    /// Power of the ground station on link 1, `−G_0·ṗ0` (SPEC §6), W.
    pub anchor_power: f64,
    /// The tether's length `L = Σ l_i`, m (SPEC §8: the drum's, paid out).
    pub length: f64,
    /// Power of the ground's contact forces on the tether and the vehicle
    /// (SPEC §8), W.
    pub ground_power: f64,
    /// The force of the tether on the anchor, `G_0` (inertial), N: what the
    /// ground station (a winch) must hold.
    pub anchor_force: V3,
    /// The tension where the tether leaves the anchor, `G_0 · q_1`, N
    /// (> 0: pulling).
    pub anchor_tension: f64,
    /// The drag force on each link (empty without tether drag).
    pub link_drag: Vec<V3>,
    /// The winch's reel-out speed `L̇`, m/s (SPEC §8; 0 without a winch).
    pub reel_speed: f64,
    /// The winch's power on the tether, mass flux included
    /// ([`crate::physics::elastic`]), W.
    pub winch_power: f64,
    /// The axial dampers' power (≤ 0; 0 for rigid links), W.
    pub damping_power: f64,
    /// Each segment's stretch `ℓ_i − l0`, m (empty for rigid links).
    pub stretch: Vec<f64>,
    /// The rotor speeds, rad/s (SPEC §9; empty without `[quadrotor.rotors]`).
    pub rotor_speed: Vec<f64>,
    /// What the controller saw against the truth (SPEC §9's `meas_err_x`,
    /// m, and `meas_err_R`, rad; `None` without `[sensors]`).
    pub measurement_error: Option<[f64; 2]>,
    /// The link end points of the state the controller saw, inertial (empty
    /// without `[sensors]`): the window draws them beside the true ones.
    pub measured_ends: Vec<V3>,
    /// Whether the run has `[controller.landing]` (beyond the paper): the
    /// CSV's `disarmed` column, from `control.disarmed`.
    pub landing: bool,
    /// The flexible law's `∫e_x dt`, m s, with integral action (beyond the
    /// paper: the CSV's `integral_x..z`; `None` without it).
    pub integral: Option<V3>,
}

impl Simulation {
    /// Records the current instant (evaluates the controller and the
    /// dynamics once more; nothing is changed).
    pub fn sample(&mut self) -> Sample {
        let mut out = Sample {
            t: 0.0,
            x: V3::zeros(),
            v: V3::zeros(),
            // Filled by sample_into (one controller evaluation, not two).
            control: ControlOutput::zero(),
            tension: 0.0,
            link_tension: Vec::new(),
            energy: 0.0,
            r: M3::zeros(),
            link_ends: Vec::new(),
            q: Vec::new(),
            anchor: V3::zeros(),
            wind: V3::zeros(),
            drag_power: 0.0,
            thrust_power: 0.0,
            anchor_power: 0.0,
            length: 0.0,
            ground_power: 0.0,
            anchor_force: V3::zeros(),
            anchor_tension: 0.0,
            link_drag: Vec::new(),
            reel_speed: 0.0,
            winch_power: 0.0,
            damping_power: 0.0,
            stretch: Vec::new(),
            rotor_speed: Vec::new(),
            measurement_error: None,
            measured_ends: Vec::new(),
            landing: false,
            integral: None,
        };
        self.sample_into(&mut out);
        out
    }

    /// [`Simulation::sample`] into an existing sample, reusing its buffers.
    pub fn sample_into(&mut self, out: &mut Sample) {
        self.sample_into_with(out, &mut no_hook);
    }

    /// [`Simulation::sample_into`] with the input changed by `hook`, as
    /// [`Simulation::step_with`] changes it.
    pub fn sample_into_with(&mut self, out: &mut Sample, hook: &mut impl InputHook) {
        out.landing = self.controller.landing().is_some();
        out.integral = match self.controller.config().mode {
            crate::physics::controller::Mode::Flexible(g) if g.integral > 0.0 => {
                Some(self.state.integral)
            }
            _ => None,
        };
        if self.cable.is_some() {
            return self.sample_cable(out, hook);
        }
        out.reel_speed = 0.0;
        out.winch_power = 0.0;
        out.damping_power = 0.0;
        out.stretch.clear();
        // A rigid chain on a winch: its links now, `l̇/l` and `l̈/l`.
        let mut stretch = self.reel.as_deref().map(|reel| {
            let d = reel.drum;
            let (rate, r) = reel.prepare(self.t, &d, &mut self.model);
            (r, rate.speed / d.length)
        });
        // What the step that starts now will apply.
        self.controller.begin_step(self.t);
        self.sense(hook, true);
        let (loaded, _) = self.update_loads(self.t, false);
        let mut c = self.control(self.t, false, hook);
        let p0 = self.env.anchor.moves().then_some(self.env_now.anchor.p);
        self.sample_measured(out, p0);
        out.rotor_speed.clear();
        if let Some(r) = &self.rotors {
            out.rotor_speed
                .extend(r.apply(&mut c, &self.state, &mut []));
        }
        let force = c.u + self.disturbance_at(self.t);
        if let Some(rate) = self.solve_reel_tension(self.t, false, &force, loaded, false, None)
            && let (Some(st), Some(reel)) = (stretch.as_mut(), self.reel.as_deref())
        {
            st.1 = rate.speed / reel.drum.length;
        }
        let s = &self.state;
        self.dynamics.chain_loaded(
            &self.model,
            &s.q,
            &s.omega,
            &force,
            loaded.then_some(&self.loads),
            &mut self.accel,
        );
        let moves = self.env.anchor.moves();
        let (p0, v0) = if moves {
            (self.env_now.anchor.p, self.env_now.anchor.v)
        } else {
            (V3::zeros(), V3::zeros())
        };
        out.t = self.t;
        out.x = s.position(&self.model.link_len);
        out.v = match stretch {
            Some((r, _)) => crate::physics::reel::vehicle_velocity(&self.model, s, r),
            None => s.velocity(&self.model.link_len),
        };
        s.link_ends(&self.model.link_len, &mut out.link_ends);
        // Positions in the inertial frame (the controllers' are relative);
        // nothing is added for a fixed anchor, not even 0 (−0 + 0 = +0).
        if moves {
            c.x_d = c.x_d.map(|x| x + p0);
            out.x += p0;
            out.v += v0;
            for p in &mut out.link_ends {
                *p += p0;
            }
        }
        out.control = c;
        out.tension = self.accel.tension(&s.q);
        out.link_tension.clear();
        out.link_tension
            .extend((0..s.n()).map(|i| self.accel.link_tension(&s.q, i)));
        out.energy = match stretch {
            Some((r, _)) => {
                crate::physics::reel::energy(&self.model, s, r, moves.then_some((p0, v0)))
            }
            None => total_energy_moving(&self.model, s, &p0, &v0),
        };
        out.r = s.r;
        out.q.clear();
        out.q.extend_from_slice(&s.q);
        out.anchor = p0;
        // The powers that close the energy balance (SPEC §6): thrust and
        // moment on the vehicle, and the pivot's force −G_0 moving at ṗ0.
        let c = &out.control;
        out.thrust_power = c.u.dot(&out.v) + c.moment.dot(&s.big_omega);
        out.anchor_power = if moves {
            -self.accel.joint_force[0].dot(&v0)
        } else {
            0.0
        };
        // The loads on the ground station (SPEC §8): G_0 is the force link
        // 1 puts on the pivot.
        out.length = self.model.tether_length();
        if let (Some((r, r2)), Some(reel)) = (stretch, self.reel.as_deref()) {
            out.reel_speed = reel.drum.speed;
            out.winch_power = crate::physics::reel::winch_power(
                &self.model,
                s,
                &self.accel.joint_force,
                &self.accel.omega_dot,
                (r, r2),
                loaded.then_some(&self.loads),
                moves.then_some((p0, v0)),
            );
        }
        out.anchor_force = self.accel.joint_force[0];
        out.anchor_tension = out.anchor_force.dot(&s.q[0]);
        out.ground_power = if self.env.ground.is_some() {
            self.env_now.ground_power
        } else {
            0.0
        };
        if self.env.wind.blows() || self.env.drags() {
            if !self.env_loads() {
                // Wind, but nothing it acts on: still reported at the vehicle.
                let x = out.x;
                self.env_now.wind_at_vehicle = self.env.wind_at(&x, self.t);
            }
            out.wind = self.env_now.wind_at_vehicle;
            out.drag_power = self.env_now.drag_power;
            if self.env.tether_drag() > 0.0 {
                let s = &self.state;
                self.env
                    .link_drags(&self.model, s, self.t, &mut out.link_drag);
            } else {
                out.link_drag.clear();
            }
        } else {
            out.link_drag.clear();
            out.wind = V3::zeros();
            out.drag_power = 0.0;
        }
    }

    /// What the sensors saw against the truth (the controllers' view, the
    /// rigid chain's or the elastic tether's segments): the CSV's errors and
    /// the measured chain's ends, inertial with the anchor at `p0` (`None`:
    /// nothing added, not even 0).
    fn sample_measured(&self, out: &mut Sample, p0: Option<V3>) {
        out.measurement_error = self
            .sensors
            .as_deref()
            .map(|sr| measurement_error(&sr.measured, &self.state, &self.model.link_len));
        match self.sensors.as_deref() {
            Some(sr) => {
                sr.measured
                    .link_ends(&self.model.link_len, &mut out.measured_ends);
                if let Some(p0) = p0 {
                    for e in &mut out.measured_ends {
                        *e += p0;
                    }
                }
            }
            None => out.measured_ends.clear(),
        }
    }

    /// [`Simulation::sample_into_with`] for an elastic tether: the nodes'
    /// positions, the segments' tensions and the powers of SPEC §8.
    fn sample_cable(&mut self, out: &mut Sample, hook: &mut impl InputHook) {
        let t = self.t;
        let Some((cable, mut cx)) = self.cable_context() else {
            return;
        };
        cable.observe(t, &mut cx, hook);
        let cable = self.cable.as_deref().expect("checked by the caller");
        let last = &cable.last;
        let (p0, _) = last.anchor;
        let n = cable.n();
        let (x, v) = (cable.nodes.x[n - 1], cable.nodes.v[n - 1]);
        let mut c = last.control.unwrap_or_else(ControlOutput::zero);
        out.rotor_speed.clear();
        if self.rotors.is_some() {
            out.rotor_speed.extend_from_slice(&cable.last_rotor_speed);
        }
        self.sample_measured(out, Some(p0));
        if self.env.anchor.moves() {
            c.x_d = c.x_d.map(|x| x + p0);
        }
        out.t = t;
        out.x = x;
        out.v = v;
        out.link_ends.clear();
        out.link_ends.extend_from_slice(&cable.nodes.x);
        out.thrust_power = c.u.dot(&v) + c.moment.dot(&cable.nodes.big_omega);
        out.control = c;
        let segs = &cable.segments;
        out.tension = last.vehicle_tension;
        out.link_tension.clear();
        out.link_tension.extend(segs.iter().map(|s| s.tension));
        out.energy = cable.energy(&self.model);
        out.r = cable.nodes.r;
        out.q.clear();
        out.q.extend(segs.iter().map(|s| s.dir));
        out.anchor = p0;
        out.wind = last.wind_at_vehicle;
        out.drag_power = last.drag_power;
        out.anchor_power = last.anchor_power;
        out.length = cable.nodes.drum.length;
        out.ground_power = last.ground_power;
        out.anchor_force = last.anchor_force;
        out.anchor_tension = match cable.elastic.mass {
            MassDistribution::Lumped => segs[0].tension,
            MassDistribution::Uniform => last.anchor_force.dot(&segs[0].dir),
        };
        out.link_drag.clone_from(&last.segment_drag);
        out.reel_speed = cable.nodes.drum.speed;
        out.winch_power = last.winch_power;
        out.damping_power = last.damping_power;
        let l0 = out.length / n as f64;
        out.stretch.clear();
        out.stretch.extend(segs.iter().map(|s| s.len - l0));
    }
}
