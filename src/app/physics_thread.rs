//! The physics thread: steps the simulation at its fixed dt, paced against
//! the wall clock times the real-time factor, independent of the frame
//! rate. It publishes the newest [`Snapshot`] (newest wins: a mutex held
//! only to swap a box, never across a frame) and decimated plot points on a
//! channel, and takes [`Command`]s from the UI.

use super::lqr_job::LqrJob;
use super::supervise::{FailureSlot, supervised};
use super::timeline::Timeline;
use crate::physics::controller::ControllerConfig;
use crate::physics::scenario::Scenario;
use crate::physics::sim::{Sample, Simulation, stable_dt};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

pub use super::messages::{
    Command, Computing, GhostSnapshot, PlotPoint, Rate, Snapshot, TimelineInfo,
};

/// The step the window integrates at: the scenario's dt, or less where the
/// chain or the attitude loop needs less ([`stable_dt`]: many short links),
/// unless set by hand. `simulate` always keeps the scenario's dt.
pub fn window_dt(scenario_dt: f64, sim: &Simulation, by_hand: Option<f64>) -> f64 {
    by_hand.unwrap_or_else(|| scenario_dt.min(stable_dt(&sim.model, sim.controller.config())))
}

/// Handle to the running thread.
pub struct PhysicsThread {
    commands: Sender<Command>,
    snapshot: Arc<Mutex<Option<Box<Snapshot>>>>,
    plots: Receiver<PlotPoint>,
    ghost_plots: Receiver<PlotPoint>,
    /// Why the thread stopped, if it panicked.
    failure: FailureSlot,
    handle: Option<std::thread::JoinHandle<()>>,
}

/// Interval of simulated time between plot points, s.
pub const PLOT_INTERVAL: f64 = 0.01;

/// Plot points queued for the UI at most: 10 s of simulated time at
/// [`PLOT_INTERVAL`]. A UI that stops reading (a minimized window) does not
/// grow the queue without bound: points beyond it are dropped.
pub const PLOT_QUEUE: usize = 1000;

/// At a real-time factor, the most wall time spent stepping before the
/// commands are looked at again; a backlog beyond it is dropped (the clock
/// is rebased) rather than chased, which would spiral.
pub const FACTOR_WORK_BUDGET: Duration = Duration::from_millis(30);

/// As fast as possible: wall time spent stepping between two looks at the
/// commands.
pub const MAX_RATE_WORK_SLICE: Duration = Duration::from_millis(15);

/// Wall time between two published snapshots (about 120 per second: more
/// than any display shows).
pub const PUBLISH_INTERVAL: Duration = Duration::from_millis(8);

/// Sleep between two rounds while paused, stopped or paced at a factor.
pub const IDLE_SLEEP: Duration = Duration::from_millis(1);

/// Wall time over which the measured rates are averaged.
pub const METER_WINDOW: Duration = Duration::from_secs(1);

impl PhysicsThread {
    /// Starts the thread on a validated scenario.
    pub fn spawn(scenario: Scenario, rate: Rate) -> anyhow::Result<Self> {
        let sim = Simulation::from_scenario(&scenario)?;
        let (ctx, crx) = mpsc::channel();
        let (ptx, prx) = mpsc::sync_channel(PLOT_QUEUE);
        let (gtx, grx) = mpsc::sync_channel(PLOT_QUEUE);
        let snapshot = Arc::new(Mutex::new(None));
        let shared = snapshot.clone();
        let (handle, failure) = supervised("physics", move || {
            Worker::new(sim, scenario, rate, shared, ptx, gtx).run(crx)
        })?;
        Ok(Self {
            commands: ctx,
            snapshot,
            plots: prx,
            ghost_plots: grx,
            failure,
            handle: Some(handle),
        })
    }

    pub fn send(&self, c: Command) {
        let _ = self.commands.send(c);
    }

    /// The newest snapshot, if one arrived since the last call.
    pub fn take_snapshot(&self) -> Option<Box<Snapshot>> {
        self.snapshot.lock().ok().and_then(|mut s| s.take())
    }

    /// Why the thread stopped, if it panicked (the window shows it; the
    /// last snapshot stays on screen).
    pub fn failure(&self) -> Option<String> {
        self.failure.lock().ok().and_then(|f| f.clone())
    }

    /// Plot points published since the last call.
    pub fn drain_plots(&self) -> impl Iterator<Item = PlotPoint> + '_ {
        self.plots.try_iter()
    }

    /// Plot points of the ghost run published since the last call (their
    /// generation is the ghost's, [`GhostSnapshot::generation`]).
    pub fn drain_ghost_plots(&self) -> impl Iterator<Item = PlotPoint> + '_ {
        self.ghost_plots.try_iter()
    }
}

/// A second run beside the live one ([`Command::Pin`]).
struct Ghost {
    sim: Simulation,
    sample: Sample,
    error: Option<String>,
    generation: u64,
    next_plot: f64,
}

/// The next plot instant after `t`: the next multiple of [`PLOT_INTERVAL`].
fn next_plot_after(t: f64) -> f64 {
    ((t / PLOT_INTERVAL + 1e-6).floor() + 1.0) * PLOT_INTERVAL
}

impl Drop for PhysicsThread {
    fn drop(&mut self) {
        let _ = self.commands.send(Command::Quit);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

struct Worker {
    sim: Simulation,
    /// The scenario of the run (a pinned run's ghost starts from it).
    scenario: Box<Scenario>,
    timeline: Timeline,
    /// The record shown instead of the live instant, and its sample.
    scrub: Option<(usize, Box<Sample>)>,
    /// Replaying from the record shown: wall time and recorded time at start.
    replay: Option<(Instant, f64)>,
    branched_from: Option<f64>,
    notice: Option<(String, bool)>,
    pinned: bool,
    ghost: Option<Ghost>,
    ghost_generation: u64,
    refusals: u64,
    refusal: Option<String>,
    pending: Option<LqrJob>,
    controller_commands: u64,
    ghost_plots: SyncSender<PlotPoint>,
    rate: Rate,
    paused: bool,
    error: Option<String>,
    shared: Arc<Mutex<Option<Box<Snapshot>>>>,
    plots: SyncSender<PlotPoint>,
    sample: Sample,
    generation: u64,
    /// The scenario's dt and the step set by hand, if any.
    scenario_dt: f64,
    dt_by_hand: Option<f64>,
    // Pacing: simulated time `anchor_sim` at wall time `anchor_wall`.
    anchor_wall: Instant,
    anchor_sim: f64,
    // Measured rates.
    meter_wall: Instant,
    meter_sim: f64,
    meter_steps: u64,
    measured_rate: f64,
    steps_per_second: f64,
    next_plot: f64,
}

impl Worker {
    fn new(
        mut sim: Simulation,
        scenario: Scenario,
        rate: Rate,
        shared: Arc<Mutex<Option<Box<Snapshot>>>>,
        plots: SyncSender<PlotPoint>,
        ghost_plots: SyncSender<PlotPoint>,
    ) -> Self {
        let scenario_dt = sim.dt;
        sim.set_dt(window_dt(scenario_dt, &sim, None));
        let sample = sim.sample();
        let now = Instant::now();
        Self {
            timeline: Timeline::new(sim.model.n()),
            sim,
            scenario: Box::new(scenario),
            scrub: None,
            replay: None,
            branched_from: None,
            notice: None,
            pinned: false,
            ghost: None,
            ghost_generation: 0,
            refusals: 0,
            refusal: None,
            pending: None,
            controller_commands: 0,
            ghost_plots,
            rate,
            paused: false,
            error: None,
            shared,
            plots,
            sample,
            generation: 0,
            scenario_dt,
            dt_by_hand: None,
            anchor_wall: now,
            anchor_sim: 0.0,
            meter_wall: now,
            meter_sim: 0.0,
            meter_steps: 0,
            measured_rate: 0.0,
            steps_per_second: 0.0,
            next_plot: 0.0,
        }
    }

    fn rebase(&mut self) {
        self.anchor_wall = Instant::now();
        self.anchor_sim = self.sim.t;
    }

    /// The scenario a reset or a controller change would build, if it
    /// needs an LQR gain not yet computed ([`crate::physics::run::needs_lqr`]).
    fn lqr_scenario(&self, c: &Command) -> Option<Scenario> {
        let sc = match c {
            Command::Reset(s) => (**s).clone(),
            Command::SetController(cfg) => {
                let mut sc = (*self.scenario).clone();
                sc.model = self.sim.model.clone();
                sc.controller = *cfg;
                sc
            }
            _ => return None,
        };
        crate::physics::run::needs_lqr(&sc).then_some(sc)
    }

    /// Starts computing the LQR gain `c` needs; `c` runs once it is ready
    /// (then from the cache, at once). A later reset or controller change
    /// replaces it (and cancels the solve).
    fn defer(&mut self, c: Command, sc: Scenario) {
        let links = match &c {
            Command::Reset(s) => s.model.n(),
            _ => self.sim.model.n(),
        };
        match LqrJob::start(c, sc, links) {
            Ok(job) => self.pending = Some(job),
            Err(e) => self.error = Some(format!("cannot start the LQR computation: {e}")),
        }
        self.new_meter();
    }

    /// A deferred command whose gain is ready runs now; one whose solve
    /// failed is refused (a reset: the error; a controller: a refusal).
    fn poll_pending(&mut self) {
        let Some((command, outcome)) = self.pending.as_mut().and_then(LqrJob::poll) else {
            return;
        };
        self.pending = None;
        match outcome {
            Ok(()) => {
                self.handle(command);
            }
            Err(e) => {
                self.controller_commands += 1;
                match command {
                    Command::Reset(_) => self.error = Some(e),
                    _ => {
                        self.refusals += 1;
                        self.refusal = Some(format!("controller not applied: {e}"));
                    }
                }
            }
        }
        // The run waited: its clock starts again from now.
        self.new_meter();
    }

    fn handle(&mut self, c: Command) -> bool {
        if matches!(c, Command::Reset(_) | Command::SetController(_)) {
            // A newer change supersedes one still waiting for its gain.
            if self.pending.take().is_some() {
                self.controller_commands += 1;
            }
            if let Some(sc) = self.lqr_scenario(&c) {
                self.defer(c, sc);
                return true;
            }
            self.controller_commands += 1;
        }
        // What a step does not change is kept once per command that may
        // change it (the timeline's branch).
        if matches!(
            c,
            Command::SetController(_)
                | Command::SetDt(_)
                | Command::Disturb { .. }
                | Command::SetEnvironment(_)
                | Command::SetWinch(_)
                | Command::SetSensing { .. }
                | Command::SetReference(_)
        ) {
            self.timeline.invalidate();
        }
        match c {
            Command::Quit => return false,
            Command::Crash(why) => panic!("{why}"),
            Command::SetWinch(w) => {
                match &mut self.scenario.cable {
                    Some(c) => c.winch = w.clone(),
                    None => self.scenario.reel = w.clone(),
                }
                if let Some(g) = &mut self.ghost {
                    g.sim.set_winch(w.clone());
                }
                self.sim.set_winch(w);
            }
            Command::SetReference(r) => {
                self.scenario.reference = r.clone();
                if let Some(g) = &mut self.ghost {
                    g.sim.controller.set_reference(r.clone());
                }
                self.sim.controller.set_reference(r);
            }
            Command::SetSensing { sensors, rotors } => {
                self.scenario.sensors = sensors;
                self.scenario.rotors = rotors;
                for sim in
                    std::iter::once(&mut self.sim).chain(self.ghost.as_mut().map(|g| &mut g.sim))
                {
                    sim.set_sensors(sensors);
                    sim.set_rotors(rotors);
                }
            }
            Command::SetEnvironment(env) => {
                self.scenario.environment = (*env).clone();
                if let Some(g) = &mut self.ghost {
                    g.sim.set_environment((*env).clone());
                }
                self.sim.set_environment(*env);
            }
            Command::SetController(cfg) if self.pinned => self.start_ghost(cfg),
            Command::SetController(cfg) => {
                let (model, state) = (self.sim.model.clone(), self.sim.state.clone());
                // A refused configuration (an LQR that fails, say) leaves
                // the controller as it was, and the run goes on.
                let before = self.sim.controller.clone();
                if let Err(e) = self
                    .sim
                    .controller
                    .set_config(cfg, &model, &state, self.sim.t)
                {
                    self.sim.controller = before;
                    self.refusals += 1;
                    self.refusal = Some(format!("controller not applied: {e}"));
                }
                // T_d and the attitude gains bound the step.
                self.pick_dt();
            }
            Command::Reset(s) => match Simulation::from_scenario(&s) {
                Ok(sim) => {
                    self.sim = sim;
                    self.scenario_dt = s.dt;
                    self.scenario = s;
                    self.pick_dt();
                    // A run stopped by divergence restarts running.
                    if self.error.take().is_some() {
                        self.paused = false;
                    }
                    self.timeline = Timeline::new(self.sim.model.n());
                    self.leave_scrub();
                    self.ghost = None;
                    self.pinned = false;
                    self.new_generation(None);
                    self.send_plot_point();
                }
                Err(e) => self.error = Some(format!("{e:#}")),
            },
            Command::Pause(p) => {
                self.paused = p;
                if !p {
                    self.leave_scrub();
                }
                self.rebase();
            }
            Command::Step => {
                if self.paused && self.error.is_none() && self.scrub.is_none() {
                    self.step_once();
                }
            }
            Command::SetRate(r) => {
                self.rate = r;
                self.rebase();
                if let Some((_, t)) = self.replay {
                    self.replay = Some((Instant::now(), self.shown_t().unwrap_or(t)));
                }
            }
            Command::SetDt(dt) => {
                self.dt_by_hand = dt.filter(|d| d.is_finite() && *d > 0.0);
                self.pick_dt();
            }
            Command::Disturb { force, duration } => self.sim.disturb(force, duration),
            Command::Pull(p) => self.sim.set_pull(p),
            Command::Scrub(t) => {
                if self.paused || self.error.is_some() {
                    self.replay = None;
                    self.show_record(self.timeline.nearest(t));
                }
            }
            Command::Replay(on) => {
                if on && (self.paused || self.error.is_some()) {
                    let from = match self.scrub.as_ref() {
                        // At the end: from the start again.
                        Some((i, _)) if *i + 1 < self.timeline.len() => *i,
                        _ => 0,
                    };
                    self.show_record(Some(from));
                    let t = self.shown_t().unwrap_or(0.0);
                    self.replay = Some((Instant::now(), t));
                } else {
                    self.replay = None;
                }
            }
            Command::Live => self.leave_scrub(),
            Command::ResumeHere => self.resume_here(),
            Command::SaveCsv(path) => self.notice = Some(self.save_csv(&path)),
            Command::Pin(on) => {
                self.pinned = on;
                if !on {
                    self.ghost = None;
                }
            }
        }
        true
    }

    /// A new run (a reset) or a branch of this one from time `from`.
    fn new_generation(&mut self, from: Option<f64>) {
        self.generation += 1;
        self.branched_from = from;
        self.new_meter();
    }

    /// Measures the rates afresh from now (nothing was stepped meanwhile).
    fn new_meter(&mut self) {
        self.meter_sim = self.sim.t;
        self.meter_wall = Instant::now();
        self.meter_steps = 0;
        self.measured_rate = 0.0;
        self.steps_per_second = 0.0;
        self.rebase();
    }

    /// The recorded time shown, if any.
    fn shown_t(&self) -> Option<f64> {
        self.scrub.as_ref().map(|(_, s)| s.t)
    }

    fn leave_scrub(&mut self) {
        self.scrub = None;
        self.replay = None;
    }

    /// Shows record `i` instead of the live instant.
    fn show_record(&mut self, i: Option<usize>) {
        let Some((i, r)) = i.and_then(|i| Some((i, self.timeline.get(i)?))) else {
            return;
        };
        if self.scrub.as_ref().is_some_and(|(k, _)| *k == i) {
            return;
        }
        let mut sim = r.simulation();
        let sample = match self.scrub.take() {
            Some((_, mut s)) => {
                sim.sample_into(&mut s);
                s
            }
            None => Box::new(sim.sample()),
        };
        self.scrub = Some((i, sample));
    }

    /// Replaying: the record due at this wall time, at the real-time factor.
    fn advance_replay(&mut self) {
        let Some((wall, t0)) = self.replay else {
            return;
        };
        let factor = match self.rate {
            Rate::Factor(f) => f,
            Rate::Max => 10.0,
        };
        let t = t0 + factor * wall.elapsed().as_secs_f64();
        let i = self.timeline.nearest(t);
        self.show_record(i);
        if i.is_some_and(|i| i + 1 >= self.timeline.len()) {
            self.replay = None;
        }
    }

    /// Goes on from the record shown: its simulation (and the window's
    /// step) exactly as recorded; later records and plot points are dropped.
    fn resume_here(&mut self) {
        let Some((i, _)) = self.scrub.take() else {
            return;
        };
        self.replay = None;
        let Some(r) = self.timeline.get(i) else {
            return;
        };
        self.sim = r.simulation();
        // The mouse holds nothing now.
        self.sim.set_pull(None);
        self.scenario_dt = r.branch().scenario_dt;
        self.dt_by_hand = r.branch().dt_by_hand;
        let t = r.t;
        self.timeline.truncate_after(i);
        self.error = None;
        self.paused = false;
        self.next_plot = next_plot_after(t);
        self.new_generation(Some(t));
        if let Some(g) = &self.ghost {
            // The ghost starts over to meet the live run's time again.
            let cfg = *g.sim.controller.config();
            self.start_ghost(cfg);
        }
    }

    /// Writes every recorded instant as a CSV row: the samples of the run
    /// at those instants, exactly.
    fn save_csv(&self, path: &std::path::Path) -> (String, bool) {
        let write = || -> std::io::Result<usize> {
            let mut f = crate::io::AtomicFile::create(path)?;
            let optional = crate::csv::Optional::of_sim(&self.sim);
            let mut line = crate::csv::header_with(self.sim.model.n(), optional);
            let mut rows = 0;
            let mut err = None;
            self.timeline.for_each_sample(|s| {
                if err.is_some() {
                    return;
                }
                crate::csv::row(s, &mut line);
                if line.len() > 1 << 16 {
                    err = std::io::Write::write_all(&mut f, line.as_bytes()).err();
                    line.clear();
                }
                rows += 1;
            });
            if let Some(e) = err {
                return Err(e);
            }
            std::io::Write::write_all(&mut f, line.as_bytes())?;
            f.commit()?;
            Ok(rows)
        };
        match write() {
            Ok(rows) => {
                let (a, b) = self.timeline.span().unwrap_or((0.0, 0.0));
                (
                    format!(
                        "saved {} ({rows} rows, t = {a:.2}–{b:.2} s)",
                        path.display()
                    ),
                    false,
                )
            }
            Err(e) => (format!("{}: cannot write: {e}", path.display()), true),
        }
    }

    /// A ghost run: the run's scenario with `cfg`, from its initial state.
    fn start_ghost(&mut self, cfg: ControllerConfig) {
        let mut sc = (*self.scenario).clone();
        sc.controller = cfg;
        match Simulation::from_scenario(&sc) {
            Ok(mut sim) => {
                sim.set_dt(window_dt(sc.dt, &sim, self.dt_by_hand));
                self.ghost_generation += 1;
                let sample = sim.sample();
                let _ = self
                    .ghost_plots
                    .try_send(PlotPoint::of(&sample, self.ghost_generation));
                self.ghost = Some(Ghost {
                    sim,
                    sample,
                    error: None,
                    generation: self.ghost_generation,
                    next_plot: PLOT_INTERVAL,
                });
            }
            Err(e) => self.notice = Some((format!("ghost not started: {e}"), true)),
        }
    }

    /// Steps the ghost up to the live run's time (catching up after a
    /// restart, within `budget` of wall time).
    fn step_ghost(&mut self, budget: Duration) {
        let Some(g) = &mut self.ghost else {
            return;
        };
        let start = Instant::now();
        while g.error.is_none() && g.sim.t + 0.5 * g.sim.dt < self.sim.t && start.elapsed() < budget
        {
            if let Err(e) = g.sim.step() {
                g.error = Some(e.to_string());
                break;
            }
            if g.sim.t >= g.next_plot - 1e-9 * g.sim.dt {
                g.sim.sample_into(&mut g.sample);
                let _ = self
                    .ghost_plots
                    .try_send(PlotPoint::of(&g.sample, g.generation));
                g.next_plot = next_plot_after(g.sim.t);
            }
        }
        g.sim.sample_into(&mut g.sample);
    }

    fn pick_dt(&mut self) {
        let dt = window_dt(self.scenario_dt, &self.sim, self.dt_by_hand);
        self.sim.set_dt(dt);
    }

    fn step_once(&mut self) {
        match self.sim.step() {
            Ok(()) => {
                self.meter_steps += 1;
                if self.sim.t >= self.next_plot - 1e-9 * self.sim.dt {
                    self.send_plot_point();
                }
            }
            Err(e) => {
                self.error = Some(e.to_string());
                self.paused = true;
            }
        }
    }

    /// Records a plot point (and the instant, in the timeline) now; the
    /// next falls on the next multiple of [`PLOT_INTERVAL`] (the same
    /// instants as `simulate --record-every`).
    fn send_plot_point(&mut self) {
        self.sim.sample_into(&mut self.sample);
        self.timeline
            .record(&self.sim, self.scenario_dt, self.dt_by_hand);
        let mut p = PlotPoint::of(&self.sample, self.generation);
        p.branched_from = self.branched_from;
        // A full queue drops the point: the UI is not reading.
        let _ = self.plots.try_send(p);
        self.next_plot = next_plot_after(self.sim.t);
    }

    fn publish(&mut self) {
        let timeline = self.timeline.span().map(|(start, end)| TimelineInfo {
            start,
            end,
            shown: self.shown_t(),
            replaying: self.replay.is_some(),
        });
        let ghost = match (&self.ghost, &self.scrub) {
            (Some(g), None) => Some(Box::new(GhostSnapshot {
                sample: g.sample.clone(),
                controller: *g.sim.controller.config(),
                error: g.error.clone(),
                generation: g.generation,
            })),
            _ => None,
        };
        let shown = self
            .scrub
            .as_ref()
            .and_then(|(i, s)| Some((self.timeline.get(*i)?, s)));
        // A recorded instant (its sample and what ran then) or the live run.
        let (sample, sim, steps, dt_by_hand, pull, measured_rate, steps_per_second) = match shown {
            Some((r, sample)) => (
                (**sample).clone(),
                &r.branch().sim,
                r.steps,
                r.branch().dt_by_hand.is_some(),
                r.pull,
                0.0,
                0.0,
            ),
            None => {
                self.sim.sample_into(&mut self.sample);
                (
                    self.sample.clone(),
                    &self.sim,
                    self.sim.steps,
                    self.dt_by_hand.is_some(),
                    self.sim.pull(),
                    self.measured_rate,
                    self.steps_per_second,
                )
            }
        };
        let snap = Box::new(Snapshot {
            sample,
            paused: self.paused,
            error: self.error.clone(),
            rate: self.rate,
            measured_rate,
            steps_per_second,
            generation: self.generation,
            controller: *sim.controller.config(),
            flexible_reference: sim.controller.flexible_reference(),
            steps,
            dt: sim.dt,
            dt_by_hand,
            pull,
            timeline,
            branched_from: self.branched_from,
            notice: self.notice.clone(),
            pinned: self.pinned,
            ghost,
            refusals: self.refusals,
            refusal: self.refusal.clone(),
            controller_commands: self.controller_commands,
            computing: self.pending.as_ref().map(LqrJob::status),
        });
        if let Ok(mut s) = self.shared.lock() {
            *s = Some(snap);
        }
    }

    fn run(mut self, commands: Receiver<Command>) {
        self.send_plot_point();
        let mut last_publish = Instant::now() - PUBLISH_INTERVAL;
        loop {
            loop {
                match commands.try_recv() {
                    Ok(c) => {
                        if !self.handle(c) {
                            return;
                        }
                        last_publish = Instant::now() - PUBLISH_INTERVAL;
                    }
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => return,
                }
            }
            self.poll_pending();
            let work_start = Instant::now();
            if !self.paused && self.error.is_none() && self.pending.is_none() {
                match self.rate {
                    Rate::Factor(f) => {
                        let target = self.anchor_sim + f * self.anchor_wall.elapsed().as_secs_f64();
                        while self.sim.t + 0.5 * self.sim.dt < target && self.error.is_none() {
                            self.step_once();
                            if work_start.elapsed() > FACTOR_WORK_BUDGET {
                                self.rebase();
                                break;
                            }
                        }
                    }
                    Rate::Max => {
                        while work_start.elapsed() < MAX_RATE_WORK_SLICE && self.error.is_none() {
                            self.step_once();
                        }
                    }
                }
            }
            self.advance_replay();
            self.step_ghost(MAX_RATE_WORK_SLICE);
            let m = self.meter_wall.elapsed().as_secs_f64();
            if m >= METER_WINDOW.as_secs_f64() {
                self.measured_rate = (self.sim.t - self.meter_sim) / m;
                self.steps_per_second = self.meter_steps as f64 / m;
                self.meter_wall = Instant::now();
                self.meter_sim = self.sim.t;
                self.meter_steps = 0;
            }
            if last_publish.elapsed() >= PUBLISH_INTERVAL {
                self.publish();
                last_publish = Instant::now();
            }
            if self.paused
                || self.error.is_some()
                || self.pending.is_some()
                || matches!(self.rate, Rate::Factor(_))
            {
                std::thread::sleep(IDLE_SLEEP);
            }
        }
    }
}
