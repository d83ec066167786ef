//! Building and running a [`Simulation`] from a [`Scenario`]: what every
//! front end (the CLI, the window, the plots, the tests and the benchmarks)
//! does the same way, so it lives here, beside the dynamics.

use super::controller::{Controller, ControllerError, Mode, flexible};
use super::elastic::Cable;
use super::linearization::{stabilizer_cached, stabilizer_gain_with_progress};
use super::lqr::Progress;
use super::scenario::Scenario;
use super::sim::{Sample, SimError, Simulation};

impl Simulation {
    /// The simulation a scenario describes, at its initial state.
    pub fn from_scenario(s: &Scenario) -> Result<Simulation, ControllerError> {
        let controller = Controller::new(s.controller, &s.model, &s.initial)?;
        let mut sim = Simulation::new(s.model.clone(), controller, s.initial.clone(), s.dt);
        sim.set_environment(s.environment.clone());
        sim.controller.set_reference(s.reference.clone());
        sim.controller.set_landing(s.landing);
        sim.set_reel(s.reel.clone());
        sim.set_sensors(s.sensors);
        sim.set_rotors(s.rotors);
        if let Some(c) = &s.cable {
            // Each segment starts stretched by the rigid chain's tension.
            let tension = sim.sample().link_tension;
            // (sim.state: the initial state with the rotors' speeds.)
            let cable = Cable::new(c.elastic, c.winch.clone(), &s.model, &sim.state, &tension);
            sim.set_cable(cable);
        }
        Ok(sim)
    }
}

/// Whether building this scenario's controller solves a Riccati equation
/// first (flexible mode, a gain not yet in [`lqr_gain`]'s cache): the one
/// step of building a run that can take seconds (O(n³)).
pub fn needs_lqr(s: &Scenario) -> bool {
    match s.controller.mode {
        Mode::Flexible(g) => !stabilizer_cached(&s.model, g.weights(&s.model)),
        _ => false,
    }
}

/// Computes the LQR gain a flexible scenario needs (so that
/// [`Simulation::from_scenario`] then finds it in the cache), reporting each
/// iteration to `progress`, which returns `false` to cancel. Refuses a chain
/// longer than [`flexible::MAX_LINKS`] before any work.
pub fn prepare_lqr(
    s: &Scenario,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<(), ControllerError> {
    if let Mode::Flexible(g) = s.controller.mode {
        flexible::check_links(s.model.n())?;
        stabilizer_gain_with_progress(&s.model, g.weights(&s.model), progress)?;
    }
    Ok(())
}

/// [`prepare_lqr`] for a command-line tool: a line on stderr before and
/// after a solve that takes noticeable time (from 50 links), so a long
/// chain does not sit in silence.
pub fn prepare_lqr_verbose(s: &Scenario) -> Result<(), ControllerError> {
    if !needs_lqr(s) || s.model.n() < 50 {
        return prepare_lqr(s, &mut |_| true);
    }
    let n = s.model.n();
    eprintln!("computing the flexible controller's LQR gain for {n} links (O(n³))…");
    let t0 = std::time::Instant::now();
    prepare_lqr(s, &mut |_| true)?;
    eprintln!("LQR gain ready in {:.1} s", t0.elapsed().as_secs_f64());
    Ok(())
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
