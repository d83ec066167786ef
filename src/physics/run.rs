//! Building and running a [`Simulation`] from a [`Scenario`]: what every
//! front end (the CLI, the window, the plots, the tests and the benchmarks)
//! does the same way, so it lives here, beside the dynamics.

use super::controller::{Controller, ControllerError, Mode, flexible};
use super::elastic::Cable;
use super::lanes_chain::WIDTH;
use super::linearization::{stabilizer_cached, stabilizer_gain_with_progress};
use super::lqr::Progress;
use super::scenario::Scenario;
use super::sim::{Lanes, Sample, SimError, Simulation};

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
/// first (flexible mode, a gain not yet in the LQR cache): the one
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
    record: impl FnMut(&Sample) -> Result<(), E>,
) -> Result<Option<SimError>, E> {
    run_until(s, record_every, record, &|| false)
}

/// How many steps a run takes between two questions to [`run_until`]'s
/// `stop` (and the others'): a few milliseconds of work for any n, and an
/// atomic load's cost (a front end's Ctrl+C is noticed that soon).
pub const STOP_EVERY: u64 = 256;

/// [`run`] that asks `stop` every [`STOP_EVERY`] steps whether to end
/// early (a front end's Ctrl+C): then it returns `Ok(None)` after the
/// last whole step, having recorded up to there, and the caller, which
/// knows why it asked, discards or reports the run.
pub fn run_until<E: From<ControllerError>>(
    s: &Scenario,
    record_every: u64,
    mut record: impl FnMut(&Sample) -> Result<(), E>,
    stop: &dyn Fn() -> bool,
) -> Result<Option<SimError>, E> {
    let record_every = record_every.max(1);
    let mut sim = Simulation::from_scenario(s)?;
    let steps = s.steps();
    let mut sample = sim.sample();
    record(&sample)?;
    for k in 1..=steps {
        if k % STOP_EVERY == 0 && stop() {
            break;
        }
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

/// Whether a scenario's run can go in lanes ([`Simulation::lane_ready`],
/// judged from the scenario before its run is built).
pub fn lanes_fit(s: &Scenario) -> bool {
    let env = &s.environment;
    s.cable.is_none()
        && s.reel.is_none()
        && s.rotors.is_none()
        && s.sensors.is_none()
        && s.landing.is_none()
        && matches!(s.controller.mode, Mode::None | Mode::OpenLoop(_))
        && env.ground.is_none()
}

/// Splits a batch of scenarios into groups for [`run_group`] on `threads`
/// threads: runs that fit in lanes ([`lanes_fit`]) with the same n and
/// number of steps go together, [`WIDTH`] at a time (fewer when full
/// groups would leave a thread idle), every other run alone. Indices
/// into `scenarios`, each once, in input order within a group.
pub fn lane_groups(scenarios: &[&Scenario], threads: usize) -> Vec<Vec<usize>> {
    let mut buckets: Vec<((usize, u64), Vec<usize>)> = Vec::new();
    let mut groups = Vec::new();
    for (k, s) in scenarios.iter().enumerate() {
        if !lanes_fit(s) {
            groups.push(vec![k]);
            continue;
        }
        let key = (s.model.n(), s.steps());
        match buckets.iter_mut().find(|(b, _)| *b == key) {
            Some((_, v)) => v.push(k),
            None => buckets.push((key, vec![k])),
        }
    }
    // Full groups unless they and the runs alone would leave a thread
    // idle; then as many groups as the threads the others leave.
    let (fitting, others) = (
        buckets.iter().map(|(_, v)| v.len()).sum::<usize>(),
        groups.len(),
    );
    let threads = threads.max(1);
    let size = if fitting.div_ceil(WIDTH) + others >= threads {
        WIDTH
    } else {
        fitting.div_ceil(threads - others).clamp(1, WIDTH)
    };
    for (_, v) in buckets {
        groups.extend(v.chunks(size).map(<[usize]>::to_vec));
    }
    groups.sort_by_key(|g| g[0]);
    groups
}

/// The runs of `group` and their [`Lanes`], with their number of steps,
/// when they can go in lanes: two or more, one n, one number of steps,
/// every run built and [`Simulation::lane_ready`].
pub fn in_lanes(group: &[&Scenario]) -> Option<(Vec<Simulation>, Lanes, u64)> {
    let steps = group.first()?.steps();
    if group.len() < 2 || group.iter().any(|s| s.steps() != steps) {
        return None;
    }
    let sims = group
        .iter()
        .map(|s| Simulation::from_scenario(s))
        .collect::<Result<Vec<_>, _>>()
        .ok()?;
    let lanes = Lanes::new(&sims).ok()?;
    Some((sims, lanes, steps))
}

/// [`run`] for each of `group`, with `record(k, sample)` for the k-th:
/// in lanes ([`Lanes`]) when they all fit and have one n and one number of
/// steps, else one after the other. The results are [`run`]'s, lane by
/// lane, bit for bit: a lane that diverges or whose `record` fails stops
/// alone.
pub fn run_group<E: From<ControllerError>>(
    group: &[&Scenario],
    record_every: u64,
    record: impl FnMut(usize, &Sample) -> Result<(), E>,
) -> Vec<Result<Option<SimError>, E>> {
    run_group_until(group, record_every, record, &|| false)
}

/// [`run_group`] that asks `stop` as [`run_until`] does: once it says
/// yes, every run of the group ends after its last whole step, and runs
/// not begun are not begun (`Ok(None)` for each).
pub fn run_group_until<E: From<ControllerError>>(
    group: &[&Scenario],
    record_every: u64,
    mut record: impl FnMut(usize, &Sample) -> Result<(), E>,
    stop: &dyn Fn() -> bool,
) -> Vec<Result<Option<SimError>, E>> {
    let one_by_one = |record: &mut dyn FnMut(usize, &Sample) -> Result<(), E>| {
        group
            .iter()
            .enumerate()
            .map(|(k, s)| {
                if stop() {
                    return Ok(None);
                }
                run_until(s, record_every, |smp| record(k, smp), stop)
            })
            .collect()
    };
    let Some((mut sims, mut lanes, steps)) = in_lanes(group) else {
        return one_by_one(&mut record);
    };
    let every = record_every.max(1);
    let mut out: Vec<Option<Result<Option<SimError>, E>>> = group.iter().map(|_| None).collect();
    let mut samples: Vec<Sample> = sims.iter_mut().map(|s| s.sample()).collect();
    for (k, smp) in samples.iter().enumerate() {
        if let Err(e) = record(k, smp) {
            out[k] = Some(Err(e));
            lanes.stop(k);
        }
    }
    let ends = drive_lanes(&mut sims, &mut lanes, steps, every, stop, |k, sim, _| {
        sim.sample_into(&mut samples[k]);
        match record(k, &samples[k]) {
            Ok(()) => true,
            Err(e) => {
                out[k] = Some(Err(e));
                false
            }
        }
    });
    for (k, e) in ends.into_iter().enumerate() {
        if let Some(e) = e {
            out[k] = Some(Ok(Some(e)));
        }
    }
    out.into_iter().map(|o| o.unwrap_or(Ok(None))).collect()
}

/// Steps the runs `sims` in `lanes` to step `steps`, calling `at(k, sim,
/// step)` for each live lane after every `every`-th step and after the
/// last, its state written back (`false` from it stops that lane). Asks
/// `stop` every [`STOP_EVERY`] steps whether to end them all there (their
/// states then written back). Returns each lane's divergence (its
/// simulation holds the diverged state).
pub fn drive_lanes(
    sims: &mut [Simulation],
    lanes: &mut Lanes,
    steps: u64,
    every: u64,
    stop: &dyn Fn() -> bool,
    mut at: impl FnMut(usize, &mut Simulation, u64) -> bool,
) -> Vec<Option<SimError>> {
    let mut out: Vec<Option<SimError>> = sims.iter().map(|_| None).collect();
    let every = every.max(1);
    for step in 1..=steps {
        if (0..sims.len()).all(|k| !lanes.alive(k)) {
            break;
        }
        if step % STOP_EVERY == 0 && stop() {
            lanes.sync(sims);
            break;
        }
        for (k, e) in lanes.step(sims).into_iter().enumerate() {
            if e.is_some() {
                out[k] = e;
            }
        }
        if step % every == 0 || step == steps {
            lanes.sync(sims);
            for (k, sim) in sims.iter_mut().enumerate() {
                if lanes.alive(k) && !at(k, sim, step) {
                    lanes.stop(k);
                }
            }
        }
    }
    out
}
