//! [`Controller::evaluate`](super::Controller::evaluate)'s memo of its
//! last evaluation at a step's start.

use super::{ControlOutput, Frame};
use crate::physics::model::Model;
use crate::physics::so3::V3;
use crate::physics::state::State;

/// The output of the last evaluation at a step's start, for the same call
/// again: a sample of the state at `t` (a CSV row, an observation) asks
/// exactly what the step from `t` asks at its first stage, and the
/// evaluation is a function of what the key holds (time, state, model,
/// frame) and of the controller's settings, whose setters forget it. The
/// feedforward's sweep is still that evaluation's (it is the last), so the
/// integrator reuses it as before: the same bits, one evaluation fewer.
#[derive(Clone, Debug, Default)]
pub(super) struct Memo {
    pub valid: bool,
    /// How often it answered (for the tests).
    #[cfg(test)]
    pub hits: usize,
    /// The bits of the key's fixed-size part ([`Memo::head`]) and its
    /// per-link parts.
    head: Vec<u64>,
    link_mass: Vec<f64>,
    link_len: Vec<f64>,
    q: Vec<V3>,
    omega: Vec<V3>,
    pub disarmed: Option<bool>,
    pub out: Option<ControlOutput>,
}

/// Bit for bit (a NaN never matches a number; ±0 differ).
fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn same_vectors(a: &[V3], b: &[V3]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.x.to_bits() == y.x.to_bits()
                && x.y.to_bits() == y.y.to_bits()
                && x.z.to_bits() == y.z.to_bits()
        })
}

const HEAD: usize = 41;

impl Memo {
    /// The fixed-size part of everything an evaluation reads besides the
    /// controller's own settings (the links' masses, lengths, directions
    /// and rates are compared as they are): `stabilizing` is the flexible
    /// law that [`super::Controller::begin_step`] chose for the step (a
    /// function of the step's start, which may differ from `t`).
    fn head(
        t: f64,
        s: &State,
        model: &Model,
        frame: Option<&Frame>,
        stabilizing: bool,
    ) -> [u64; HEAD] {
        let fr = frame.map_or([0.0; 10], |f| {
            let (g, r, a) = (f.gravity, f.gravity_rate, f.gravity_accel);
            [1.0, g.x, g.y, g.z, r.x, r.y, r.z, a.x, a.y, a.z]
        });
        let (j, r, w, i) = (&model.j, &s.r, &s.big_omega, &s.integral);
        #[rustfmt::skip]
        let values: [f64; HEAD] = [
            t, f64::from(u8::from(stabilizing)),
            model.m, model.g, model.stretch_accel, model.stretch_rate, model.nominal_length,
            fr[0], fr[1], fr[2], fr[3], fr[4], fr[5], fr[6], fr[7], fr[8], fr[9],
            j[0], j[1], j[2], j[3], j[4], j[5], j[6], j[7], j[8],
            r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8],
            w.x, w.y, w.z,
            i.x, i.y, i.z,
        ];
        values.map(f64::to_bits)
    }

    pub fn matches(
        &self,
        t: f64,
        s: &State,
        model: &Model,
        frame: Option<&Frame>,
        stabilizing: bool,
    ) -> bool {
        self.valid
            && self.head[..] == Self::head(t, s, model, frame, stabilizing)[..]
            && same_vectors(&self.q, &s.q)
            && same_vectors(&self.omega, &s.omega)
            && same(&self.link_len, &model.link_len)
            && same(&self.link_mass, &model.link_mass)
    }

    pub fn store(
        &mut self,
        t: f64,
        s: &State,
        model: &Model,
        frame: Option<&Frame>,
        stabilizing: bool,
    ) {
        self.head.clear();
        self.head
            .extend_from_slice(&Self::head(t, s, model, frame, stabilizing));
        self.q.clone_from(&s.q);
        self.omega.clone_from(&s.omega);
        self.link_len.clone_from(&model.link_len);
        self.link_mass.clone_from(&model.link_mass);
        self.valid = true;
    }
}

#[cfg(test)]
mod tests {
    use crate::physics::controller::{ControlOutput, Controller, Frame, Mode};
    use crate::physics::model::Model;
    use crate::physics::scenario::Scenario;
    use crate::physics::sim::Simulation;
    use crate::physics::so3::V3;
    use crate::physics::state::State;
    use std::path::Path;

    fn fig3() -> Simulation {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/fig3-taut-n5-T10.toml");
        let mut sim = Simulation::from_scenario(&Scenario::load(&path).unwrap()).unwrap();
        for _ in 0..50 {
            sim.step().unwrap();
        }
        sim
    }

    /// `c` at a step's start at `(t, s)`, as the integrator's first stage
    /// calls it.
    fn at_start(c: &mut Controller, model: &Model, t: f64, s: &State) -> ControlOutput {
        c.begin_step(t);
        c.evaluate(model, t, s)
    }

    /// The output of a controller that never evaluated before, at `(t, s)`.
    fn fresh(c: &Controller, model: &Model, t: f64, s: &State) -> ControlOutput {
        let mut c = c.clone();
        c.memo = Default::default();
        at_start(&mut c, model, t, s)
    }

    #[test]
    fn the_same_call_at_a_steps_start_is_answered_with_the_same_bits() {
        let sim = fig3();
        let (model, t, s) = (&sim.model, sim.t, &sim.state);
        let mut c = sim.controller.clone();
        let first = at_start(&mut c, model, t, s);
        let again = at_start(&mut c, model, t, s);
        assert_eq!(c.memo.hits, 1);
        assert_eq!(format!("{first:?}"), format!("{again:?}"));
        // A fresh controller agrees; the feedforward's sweep is still the
        // memo's (the integrator reuses it for the plant's force).
        assert_eq!(
            format!("{:?}", fresh(&c, model, t, s)),
            format!("{again:?}")
        );
        let mut w = vec![V3::zeros(); s.n()];
        assert!(c.omega_dot_at(&again.u, model, &s.q, &mut w).is_some());
        // Within a step (no `begin_step`), every call evaluates.
        c.evaluate(model, t, s);
        assert_eq!(c.memo.hits, 1);
    }

    #[test]
    fn anything_the_evaluation_reads_or_its_settings_changing_makes_it_evaluate() {
        let sim = fig3();
        let (model, t, s) = (&sim.model, sim.t, &sim.state);
        let mut c = sim.controller.clone();
        // Each change, after a memo of (t, s): no hit, and the fresh answer.
        let check = |c: &mut Controller, model: &Model, t: f64, s: &State, what: &str| {
            at_start(c, &sim.model, sim.t, &sim.state);
            let hits = c.memo.hits;
            let got = at_start(c, model, t, s);
            assert_eq!(c.memo.hits, hits, "{what}: answered from the memo");
            let want = fresh(c, model, t, s);
            assert_eq!(format!("{got:?}"), format!("{want:?}"), "{what}");
        };
        check(&mut c, model, t + 1e-3, s, "the time");
        let mut moved = s.clone();
        moved.omega[2].x += 1e-9;
        check(&mut c, model, t, &moved, "a link's rate");
        let mut turned = s.clone();
        turned.big_omega.z += 1e-9;
        check(&mut c, model, t, &turned, "the body rate");
        let mut heavier = model.clone();
        heavier.link_mass[4] *= 1.01;
        check(&mut c, &heavier, t, s, "a link's mass");
        let mut longer = model.clone();
        longer.link_len[0] *= 1.01;
        check(&mut c, &longer, t, s, "a link's length");
        // The frame of a moving anchor.
        at_start(&mut c, model, t, s);
        let hits = c.memo.hits;
        c.set_frame(Some(Frame {
            gravity: V3::new(0.0, 0.1, 9.81),
            gravity_rate: V3::zeros(),
            gravity_accel: V3::zeros(),
        }));
        at_start(&mut c, model, t, s);
        assert_eq!(c.memo.hits, hits, "the frame");
        c.set_frame(None);
        // New gains between the two calls.
        at_start(&mut c, model, t, s);
        let hits = c.memo.hits;
        let mut config = *c.config();
        let Mode::Taut(mut g) = config.mode else {
            panic!("Fig. 3 is taut")
        };
        g.kq *= 2.0;
        config.mode = Mode::Taut(g);
        c.set_config(config, model, s, t).unwrap();
        let got = at_start(&mut c, model, t, s);
        assert_eq!(c.memo.hits, hits, "new gains");
        assert_eq!(format!("{got:?}"), format!("{:?}", fresh(&c, model, t, s)));
    }

    /// Fig. 5's law changes at 3 s: a step that began at 2.999 s still
    /// tracks at 3.0, one that begins at 3.0 stabilizes. The same time and
    /// state under the other law is another call.
    #[test]
    fn the_steps_law_is_part_of_the_call() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/fig5-flexible-n5.toml");
        let sim = Simulation::from_scenario(&Scenario::load(&path).unwrap()).unwrap();
        let (model, s) = (&sim.model, &sim.state);
        let mut c = sim.controller.clone();
        c.begin_step(2.999);
        let tracking = c.evaluate(model, 3.0, s);
        let stabilizing = at_start(&mut c, model, 3.0, s);
        assert_eq!(c.memo.hits, 0);
        assert_ne!(tracking.f, stabilizing.f);
        assert_eq!(
            format!("{stabilizing:?}"),
            format!("{:?}", fresh(&c, model, 3.0, s))
        );
    }

    /// The run is the same with a sample (a CSV row) before every step as
    /// without, and so is a run whose state is set between the sample and
    /// the step.
    #[test]
    fn a_run_sampled_every_step_is_the_unsampled_run() {
        let mut a = fig3();
        let mut b = a.clone();
        for k in 0..200 {
            let _ = a.sample();
            if k == 100 {
                for sim in [&mut a, &mut b] {
                    sim.state.omega[1] += V3::new(0.01, 0.0, 0.0).cross(&sim.state.q[1]);
                }
            }
            a.step().unwrap();
            b.step().unwrap();
        }
        assert!(a.controller.memo.hits >= 199, "{}", a.controller.memo.hits);
        assert_eq!(b.controller.memo.hits, 0);
        assert_eq!(format!("{:?}", a.state), format!("{:?}", b.state));
    }
}
