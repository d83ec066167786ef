//! What crosses between the UI and the physics thread
//! ([`super::physics_thread`]): the commands the UI sends, the snapshots
//! and plot points the thread publishes.

use crate::physics::controller::ControllerConfig;
use crate::physics::scenario::Scenario;
use crate::physics::sim::{Pull, Sample};
use crate::physics::so3::V3;
use crate::physics::trajectory::PositionRef;
use std::path::PathBuf;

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
    /// While paused: show the recorded instant nearest to this time
    /// ([`crate::app::timeline`]).
    Scrub(f64),
    /// While paused: play the recorded states on from the instant shown, at
    /// the real-time factor (`false`: stop there).
    Replay(bool),
    /// Back from the recorded instants to the live one.
    Live,
    /// Go on from the recorded instant shown: a new branch of the run (the
    /// records and plot points after it are dropped).
    ResumeHere,
    /// Write the recorded instants as CSV (SPEC §4 columns), atomically.
    SaveCsv(PathBuf),
    /// Pin the run (`true`): from now on, a gain change starts a ghost run
    /// from the run's initial state with the new gains, stepped beside the
    /// live one, which keeps its gains. `false` drops the ghost.
    Pin(bool),
    /// Wind, drag and the ground station (SPEC §6), applied live to the
    /// run and its ghost; later ghosts and resets of gains start with it.
    SetEnvironment(Box<crate::physics::environment::Environment>),
    /// SPEC §8's winch, applied live to the elastic tether's drum (and the
    /// ghost's); `None` stops the drum.
    SetWinch(Option<crate::physics::winch::Winch>),
    /// SPEC §9's own reference (`None`: the mode's), applied live to the
    /// run's controller and its ghost's.
    SetReference(Option<std::sync::Arc<crate::physics::reference::Reference>>),
    /// SPEC §9's sensors and rotors (`None`: off), applied live to the run
    /// and its ghost.
    SetSensing {
        sensors: Option<crate::physics::sensors::Sensors>,
        rotors: Option<crate::physics::rotors::Rotors>,
    },
    Quit,
    /// The thread panics with this message, as a bug in it would: how the
    /// tests check that a crash reaches the panel. Nothing in the app sends it.
    #[doc(hidden)]
    Crash(String),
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
    /// The run of this generation branched off the one before at this time
    /// ([`Command::ResumeHere`]): the plots keep the points up to it.
    pub branched_from: Option<f64>,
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
            branched_from: None,
        }
    }
}

/// The ghost run of a pinned run, for the UI.
#[derive(Clone, Debug)]
pub struct GhostSnapshot {
    pub sample: Sample,
    /// Its controller (the gains it runs with from t = 0).
    pub controller: ControllerConfig,
    /// Why it stopped, if it diverged.
    pub error: Option<String>,
    /// Bumped on every restart of the ghost (a new gain change).
    pub generation: u64,
}

/// What the timeline holds, for the panel's slider.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimelineInfo {
    /// The first and the last recorded time, s.
    pub start: f64,
    pub end: f64,
    /// The recorded time shown instead of the live one, if any.
    pub shown: Option<f64>,
    pub replaying: bool,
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
    /// The recorded span and the instant shown, once something is recorded.
    pub timeline: Option<TimelineInfo>,
    /// This generation branched off the one before at this time.
    pub branched_from: Option<f64>,
    /// The outcome of the last file written (text, is_error).
    pub notice: Option<(String, bool)>,
    /// Whether the run is pinned, and its ghost once a gain change started one.
    pub pinned: bool,
    pub ghost: Option<Box<GhostSnapshot>>,
    /// Controller configurations the physics refused so far, and why the
    /// last one was: the panel undoes its edit when the count grows.
    pub refusals: u64,
    pub refusal: Option<String>,
    /// A flexible run's LQR gain being computed (off this thread) before a
    /// reset or a controller change can take effect: the run waits, and no
    /// rate is claimed meanwhile.
    pub computing: Option<Computing>,
    /// Resets and controller changes done (applied, refused or superseded,
    /// not waiting): the panel takes `controller` as what runs once this
    /// reaches the number it sent.
    pub controller_commands: u64,
}

/// A Riccati solve under way, for the status line.
#[derive(Clone, Debug, PartialEq)]
pub struct Computing {
    pub links: usize,
    /// Wall time since it started, s.
    pub elapsed: f64,
    /// The sign function's last iteration and relative change, once one is done.
    pub progress: Option<crate::physics::lqr::Progress>,
}
