//! Building and running a [`Simulation`] from a [`Scenario`]: what every
//! front end (the CLI, the window, the plots, the tests and the benchmarks)
//! does the same way, so it lives here, beside the dynamics.

use super::controller::{Controller, ControllerError};
use super::scenario::Scenario;
use super::sim::{Sample, SimError, Simulation};

impl Simulation {
    /// The simulation a scenario describes, at its initial state.
    pub fn from_scenario(s: &Scenario) -> Result<Simulation, ControllerError> {
        let controller = Controller::new(s.controller, &s.model, &s.initial)?;
        let mut sim = Simulation::new(s.model.clone(), controller, s.initial.clone(), s.dt);
        sim.set_environment(s.environment.clone());
        Ok(sim)
    }
}

/// Runs the whole scenario, calling `record` on the initial sample, on every
/// `record_every`-th step after it and on the last step. A diverged run
/// returns its error (`Ok(Some(e))`) after recording what came before; an
/// error of `record` stops the run and is returned as it is.
pub fn run<E: From<ControllerError>>(
    s: &Scenario,
    record_every: u64,
    mut record: impl FnMut(&Sample) -> Result<(), E>,
) -> Result<Option<SimError>, E> {
    let record_every = record_every.max(1);
    let mut sim = Simulation::from_scenario(s)?;
    let steps = s.steps();
    let mut sample = sim.sample();
    record(&sample)?;
    for k in 1..=steps {
        if let Err(e) = sim.step() {
            return Ok(Some(e));
        }
        if k % record_every == 0 || k == steps {
            sim.sample_into(&mut sample);
            record(&sample)?;
        }
    }
    Ok(None)
}
