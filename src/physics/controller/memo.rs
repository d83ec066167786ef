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
    key: Vec<f64>,
    pub disarmed: Option<bool>,
    pub out: Option<ControlOutput>,
}

impl Memo {
    /// Everything an evaluation reads besides the controller's own
    /// settings, in one sequence of numbers: `stabilizing` is the flexible
    /// law that [`super::Controller::begin_step`] chose for the step (a
    /// function of the step's start, which may differ from `t`).
    fn key<'a>(
        t: f64,
        s: &'a State,
        model: &'a Model,
        frame: Option<&Frame>,
        stabilizing: bool,
    ) -> impl Iterator<Item = f64> + 'a {
        let fr = frame.map_or([0.0; 10], |f| {
            let (g, r, a) = (f.gravity, f.gravity_rate, f.gravity_accel);
            [1.0, g.x, g.y, g.z, r.x, r.y, r.z, a.x, a.y, a.z]
        });
        let scalars = [
            t,
            f64::from(u8::from(stabilizing)),
            s.n() as f64,
            model.m,
            model.g,
            model.stretch_accel,
            model.stretch_rate,
            model.nominal_length,
        ];
        let vectors = |v: &'a [V3]| v.iter().flat_map(|x| x.iter().copied());
        scalars
            .into_iter()
            .chain(fr)
            .chain(model.j.iter().copied())
            .chain(model.link_mass.iter().copied())
            .chain(model.link_len.iter().copied())
            .chain(vectors(&s.q))
            .chain(vectors(&s.omega))
            .chain(s.r.iter().copied())
            .chain(s.big_omega.iter().copied())
            .chain(s.integral.iter().copied())
    }

    /// Bit for bit (a NaN state never matches a finite one; ±0 differ).
    pub fn matches(
        &self,
        t: f64,
        s: &State,
        model: &Model,
        frame: Option<&Frame>,
        stabilizing: bool,
    ) -> bool {
        let mut kept = self.key.iter();
        self.valid
            && Self::key(t, s, model, frame, stabilizing)
                .all(|x| kept.next().map(|k| k.to_bits()) == Some(x.to_bits()))
            && kept.next().is_none()
    }

    pub fn store(
        &mut self,
        t: f64,
        s: &State,
        model: &Model,
        frame: Option<&Frame>,
        stabilizing: bool,
    ) {
        self.key.clear();
        self.key.extend(Self::key(t, s, model, frame, stabilizing));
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
