//! The physics thread: steps the simulation at its fixed dt, paced against
//! the wall clock times the real-time factor, independent of the frame
//! rate. It publishes the newest [`Snapshot`] (newest wins: a mutex held
//! only to swap a box, never across a frame) and decimated plot points on a
//! channel, and takes [`Command`]s from the UI.

use crate::physics::controller::ControllerConfig;
use crate::physics::scenario::Scenario;
use crate::physics::sim::{Pull, Sample, Simulation, stable_dt};
use crate::physics::so3::V3;
use crate::physics::trajectory::PositionRef;
use std::sync::mpsc::{self, Receiver, Sender, SyncSender, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How fast simulated time runs against the wall clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rate {
    /// Simulated seconds per wall second (0.1 to 10).
    Factor(f64),
    /// As fast as the CPU allows.
    Max,
}

/// What the UI asks of the physics.
#[derive(Clone, Debug)]
pub enum Command {
    /// New gains or mode, applied live (no reset).
    SetController(ControllerConfig),
    /// Start over from this scenario (n, masses, lengths, initial state).
    Reset(Box<Scenario>),
    Pause(bool),
    /// One fixed step (while paused).
    Step,
    SetRate(Rate),
    /// The integration step by hand (the panel's expert control), or `None`:
    /// the window's own choice, [`window_dt`].
    SetDt(Option<f64>),
    /// An inertial force on the quadrotor for a while (impulse, gust).
    Disturb {
        force: V3,
        duration: f64,
    },
    /// A spring pulling a point of the chain (the 3D view's Ctrl+drag), or
    /// `None`: let go.
    Pull(Option<Pull>),
    Quit,
}

/// One point of the live plots.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlotPoint {
    /// The run it belongs to ([`Snapshot::generation`]): points of an
    /// earlier run still queued after a reset are dropped by the plots.
    pub generation: u64,
    pub t: f64,
    pub e_q: f64,
    pub e_w: f64,
    pub e_r: f64,
    pub e_big_omega: f64,
    pub tension: f64,
    pub tension_d: f64,
    pub x: [f64; 3],
    pub x_d: [f64; 3],
    pub f: f64,
}

impl PlotPoint {
    pub fn of(s: &Sample, generation: u64) -> Self {
        let xd = s.control.x_d.unwrap_or_else(V3::zeros);
        Self {
            generation,
            t: s.t,
            e_q: s.control.e_q,
            e_w: s.control.e_w,
            e_r: s.control.e_r,
            e_big_omega: s.control.e_big_omega,
            tension: s.tension,
            tension_d: s.control.tension_d.unwrap_or(f64::NAN),
            x: [s.x.x, s.x.y, s.x.z],
            x_d: [xd.x, xd.y, xd.z],
            f: s.control.f,
        }
    }
}

/// The newest state of the run, for the UI.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub sample: Sample,
    /// The spring pulling the chain, if the mouse holds it.
    pub pull: Option<Pull>,
    pub paused: bool,
    /// Why the run stopped, if it diverged or a command failed.
    pub error: Option<String>,
    pub rate: Rate,
    /// Simulated seconds per wall second over the last second.
    pub measured_rate: f64,
    /// Physics steps per wall second over the last second.
    pub steps_per_second: f64,
    /// Bumped on every reset, so the UI can clear its history.
    pub generation: u64,
    /// The controller configuration the physics is using now.
    pub controller: ControllerConfig,
    /// The flexible mode's desired path as its law tracks it (from where
    /// the quadrotor was when the mode was entered).
    pub flexible_reference: Option<PositionRef>,
    /// Simulation steps taken since the last reset.
    pub steps: u64,
    /// The integration step in use, s.
    pub dt: f64,
    /// Whether `dt` was set by hand (else it is [`window_dt`]'s choice).
    pub dt_by_hand: bool,
}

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

/// The text of a panic's payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Where a thread leaves the message of its panic.
type FailureSlot = Arc<Mutex<Option<String>>>;

/// Runs `body` on a thread named `name`; a panic in it is caught and its
/// message left in the returned slot (the UI shows it).
fn supervised(
    name: &str,
    body: impl FnOnce() + Send + 'static,
) -> std::io::Result<(std::thread::JoinHandle<()>, FailureSlot)> {
    let failure = Arc::new(Mutex::new(None));
    let slot = failure.clone();
    let handle = std::thread::Builder::new()
        .name(name.into())
        .spawn(move || {
            if let Err(payload) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(body))
                && let Ok(mut f) = slot.lock()
            {
                *f = Some(panic_message(payload.as_ref()));
            }
        })?;
    Ok((handle, failure))
}

impl PhysicsThread {
    /// Starts the thread on a validated scenario.
    pub fn spawn(scenario: Scenario, rate: Rate) -> anyhow::Result<Self> {
        let sim = Simulation::from_scenario(&scenario)?;
        let (ctx, crx) = mpsc::channel();
        let (ptx, prx) = mpsc::sync_channel(PLOT_QUEUE);
        let snapshot = Arc::new(Mutex::new(None));
        let shared = snapshot.clone();
        let (handle, failure) = supervised("physics", move || {
            Worker::new(sim, rate, shared, ptx).run(crx)
        })?;
        Ok(Self {
            commands: ctx,
            snapshot,
            plots: prx,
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
        rate: Rate,
        shared: Arc<Mutex<Option<Box<Snapshot>>>>,
        plots: SyncSender<PlotPoint>,
    ) -> Self {
        let scenario_dt = sim.dt;
        sim.set_dt(window_dt(scenario_dt, &sim, None));
        let sample = sim.sample();
        let now = Instant::now();
        Self {
            sim,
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

    fn handle(&mut self, c: Command) -> bool {
        match c {
            Command::Quit => return false,
            Command::SetController(cfg) => {
                let (model, state) = (self.sim.model.clone(), self.sim.state.clone());
                if let Err(e) = self
                    .sim
                    .controller
                    .set_config(cfg, &model, &state, self.sim.t)
                {
                    self.error = Some(format!("controller: {e}"));
                }
                // T_d and the attitude gains bound the step.
                self.pick_dt();
            }
            Command::Reset(s) => match Simulation::from_scenario(&s) {
                Ok(sim) => {
                    self.sim = sim;
                    self.scenario_dt = s.dt;
                    self.pick_dt();
                    // A run stopped by divergence restarts running.
                    if self.error.take().is_some() {
                        self.paused = false;
                    }
                    self.generation += 1;
                    self.send_plot_point();
                    self.meter_sim = 0.0;
                    self.meter_wall = Instant::now();
                    self.meter_steps = 0;
                    self.rebase();
                }
                Err(e) => self.error = Some(format!("{e:#}")),
            },
            Command::Pause(p) => {
                self.paused = p;
                self.rebase();
            }
            Command::Step => {
                if self.paused && self.error.is_none() {
                    self.step_once();
                }
            }
            Command::SetRate(r) => {
                self.rate = r;
                self.rebase();
            }
            Command::SetDt(dt) => {
                self.dt_by_hand = dt.filter(|d| d.is_finite() && *d > 0.0);
                self.pick_dt();
            }
            Command::Disturb { force, duration } => self.sim.disturb(force, duration),
            Command::Pull(p) => self.sim.set_pull(p),
        }
        true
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

    /// Records a plot point now; the next falls on the next multiple of
    /// [`PLOT_INTERVAL`] (the same instants as `simulate --record-every`).
    fn send_plot_point(&mut self) {
        self.sim.sample_into(&mut self.sample);
        // A full queue drops the point: the UI is not reading.
        let _ = self
            .plots
            .try_send(PlotPoint::of(&self.sample, self.generation));
        self.next_plot = ((self.sim.t / PLOT_INTERVAL + 1e-6).floor() + 1.0) * PLOT_INTERVAL;
    }

    fn publish(&mut self) {
        self.sim.sample_into(&mut self.sample);
        let snap = Box::new(Snapshot {
            sample: self.sample.clone(),
            paused: self.paused,
            error: self.error.clone(),
            rate: self.rate,
            measured_rate: self.measured_rate,
            steps_per_second: self.steps_per_second,
            generation: self.generation,
            controller: *self.sim.controller.config(),
            flexible_reference: self.sim.controller.flexible_reference(),
            steps: self.sim.steps,
            dt: self.sim.dt,
            dt_by_hand: self.dt_by_hand.is_some(),
            pull: self.sim.pull(),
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
            let work_start = Instant::now();
            if !self.paused && self.error.is_none() {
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
            if self.paused || self.error.is_some() || matches!(self.rate, Rate::Factor(_)) {
                std::thread::sleep(IDLE_SLEEP);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_of_the_thread_is_reported() {
        let (handle, failure) = supervised("test", || panic!("boom at t = 1.5")).unwrap();
        let _ = handle.join();
        assert_eq!(failure.lock().unwrap().as_deref(), Some("boom at t = 1.5"));
        let (handle, failure) = supervised("test", || {}).unwrap();
        let _ = handle.join();
        assert_eq!(*failure.lock().unwrap(), None);
    }
}
