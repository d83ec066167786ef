//! The control panel (egui): scenario, mode and model, every gain of the
//! active controller (applied live), run control, disturbances, view options
//! and status. It edits a [`ScenarioFile`] and turns edits into [`Action`]s;
//! it never touches the physics itself, so tests can drive it headless.

use super::help;
use super::physics_thread::{Command, Rate, Snapshot};
pub use super::widgets::{
    NumberSlider, bounded, button, checkbox, choice, number_drag, number_slider, tipped,
};
use crate::physics::scenario::{
    AttitudeSection, ControllerSection, FlexibleSection, OpenLoopSection, Scenario, ScenarioFile,
    TautSection,
};
use crate::physics::so3::V3;
use crate::view::ViewOptions;
use std::path::PathBuf;

pub use super::shipped::SHIPPED;

/// The link counts the panel offers: every n to 10, then about 25 % apart
/// up to 200. Each runs stably (the window picks its step from the shortest
/// link, [`crate::physics::sim::stable_dt`]); the tests run 20 s of Fig. 3
/// for every one of them.
pub const LINK_CHOICES: [u32; 22] = [
    1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 15, 20, 25, 30, 40, 50, 60, 80, 100, 150, 200,
];

/// The most links the panel offers.
pub const MAX_LINKS_OFFERED: u32 = LINK_CHOICES[LINK_CHOICES.len() - 1];

/// The offered link count nearest to `n` (on the slider's log scale).
pub fn nearest_link_choice(n: u32) -> u32 {
    let ln = f64::from(n.max(1)).ln();
    LINK_CHOICES
        .into_iter()
        .min_by(|a, b| {
            let da = (f64::from(*a).ln() - ln).abs();
            let db = (f64::from(*b).ln() - ln).abs();
            da.total_cmp(&db)
        })
        .unwrap_or(1)
}

/// A uniform tether of `n` links, `mass` and `length` in `file`: the
/// per-link lists go, the initial shape keeps its description (the first
/// direction for every link, or the hanging point), the angular velocities
/// start at rest. A "n = K" in the scenario's name follows n.
pub fn set_tether(file: &mut ScenarioFile, n: u32, mass: f64, length: f64) {
    let old = file.tether.links;
    let t = &mut file.tether;
    t.links = i64::from(n);
    t.mass = Some(mass);
    t.length = Some(length);
    t.link_masses = None;
    t.link_lengths = None;
    let init = &mut file.initial;
    if let Some(d) = &init.directions {
        let first = d.first().copied().unwrap_or([0.0, 0.0, -1.0]);
        init.directions = Some(vec![first; n.max(1) as usize]);
    }
    init.angular_velocities = None;
    file.name = renamed_links(&file.name, old, i64::from(n));
}

/// `name` with its "n = old" (a whole number) made "n = new".
fn renamed_links(name: &str, old: i64, new: i64) -> String {
    let token = format!("n = {old}");
    let mut out = String::with_capacity(name.len());
    let mut rest = name;
    while let Some(k) = rest.find(&token) {
        let after = &rest[k + token.len()..];
        out.push_str(&rest[..k]);
        if after.starts_with(|c: char| c.is_ascii_digit()) {
            out.push_str(&token);
        } else {
            out.push_str(&format!("n = {new}"));
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

/// The T_d slider's rail, N: from a slack-free tether to about four times
/// the paper's vehicle's weight (Fig. 4's 20 N in the middle).
pub const TD_RANGE: std::ops::RangeInclusive<f64> = 0.5..=40.0;

/// Width of the T_d slider's rail, points.
pub const TD_SLIDER_WIDTH: f32 = 160.0;

/// The status line of the step in use: by hand, the scenario's, or
/// shorter where the links need it.
pub fn step_text(dt: f64, scenario_dt: f64, by_hand: bool) -> String {
    let why = if by_hand {
        "set by hand"
    } else if dt < scenario_dt {
        "shorter than the scenario's: the links need it"
    } else {
        "the scenario's"
    };
    format!("{:.4} ms ({why})", dt * 1e3)
}

/// What the panel asks the app to do.
#[derive(Clone, Debug)]
pub enum Action {
    /// A command for the physics thread, passed on as it is (a reset also
    /// changes what the view shows).
    Physics(Command),
    /// The camera back to its default.
    ResetView,
    /// Start recording the 3D view to a file of this format (`None`: stop).
    Record(Option<super::record::Format>),
}

/// The panel's state.
pub struct Panel {
    /// The scenario as edited.
    pub file: ScenarioFile,
    /// As loaded: "reset gains" returns to it.
    pub baseline: ScenarioFile,
    /// The controller section last sent to the physics (or loaded): an
    /// edit that is refused goes back to it, so the panel shows what runs.
    pub applied: ControllerSection,
    /// Last message (text, is_error).
    pub message: Option<(String, bool)>,
    pub paused: bool,
    pub rate_factor: f64,
    pub as_fast_as_possible: bool,
    /// Width of the plots' rolling window, s.
    pub plot_window: f64,
    pub view: ViewOptions,
    pub follow: bool,
    pub gust_force: [f64; 3],
    pub gust_duration: f64,
    pub open_path: String,
    pub save_path: String,
    /// Why the physics thread stopped, if it panicked: shown until the
    /// window is closed (nothing runs any more).
    pub physics_failure: Option<String>,
    /// Expert: the integration step set by hand, and its value in ms.
    pub dt_by_hand: bool,
    pub dt_ms: f64,
    /// The timeline slider's time, s.
    pub scrub_t: f64,
    pub pinned: bool,
    pub record_format: super::record::Format,
    /// Whether the window is recording the view (the window sets it).
    pub recording: bool,
    /// The outcome of the last recording (text, is_error).
    pub record_status: Option<(String, bool)>,
    /// Folder where "record" and "save run as CSV" write.
    pub out_dir: PathBuf,
    /// The tension colour bar in the view.
    pub show_legend: bool,
    /// The controller section sent before `applied`, and the physics'
    /// refusals seen: a refusal of `applied` returns the panel to it.
    pub last_good: ControllerSection,
    pub refusals_seen: u64,
    /// The help overlay (h, F1 or the "?" button).
    pub show_help: bool,
    /// Resets and controller changes this panel sent: once the physics has
    /// done as many ([`Snapshot::controller_commands`]), the panel shows the
    /// controller the snapshot says runs ([`Panel::show_running`]).
    pub controller_sent: u64,
}

impl Panel {
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            file: scenario.file.clone(),
            baseline: scenario.file.clone(),
            applied: scenario.file.controller.clone(),
            message: None,
            paused: false,
            rate_factor: 1.0,
            as_fast_as_possible: false,
            plot_window: 20.0,
            view: ViewOptions::from_config(&scenario.view),
            follow: false,
            gust_force: [3.0, 0.0, 0.0],
            gust_duration: 1.0,
            open_path: String::new(),
            save_path: "my-scenario.toml".into(),
            physics_failure: None,
            dt_by_hand: false,
            dt_ms: scenario.dt * 1e3,
            scrub_t: 0.0,
            pinned: false,
            record_format: super::record::Format::Mp4,
            recording: false,
            record_status: None,
            out_dir: PathBuf::from("."),
            show_legend: true,
            last_good: scenario.file.controller.clone(),
            refusals_seen: 0,
            show_help: false,
            controller_sent: 0,
        }
    }

    fn validated(&mut self) -> Option<Scenario> {
        match Scenario::from_file(self.file.clone()) {
            Ok(s) => Some(s),
            Err(e) => {
                self.message = Some((e.to_string(), true));
                None
            }
        }
    }

    /// Validates the edited file and applies its controller live. A refused
    /// edit (flexible with one link, say) is undone: the panel keeps showing
    /// the controller that runs, and says why in plain words.
    fn apply(&mut self, out: &mut Vec<Action>) {
        match Scenario::from_file(self.file.clone()) {
            Ok(s) => {
                self.message = None;
                self.last_good = std::mem::replace(&mut self.applied, self.file.controller.clone());
                self.controller_sent += 1;
                out.push(Action::Physics(Command::SetController(s.controller)));
            }
            Err(e) => {
                let wanted = self.file.controller.mode.clone();
                let running = self.applied.mode.clone();
                let why = if wanted == "flexible" && self.file.tether.links < 2 {
                    "it needs a tether of at least 2 links, and this one has 1".to_string()
                } else {
                    e.to_string()
                };
                let text = if wanted != running {
                    format!("{wanted} mode not applied: {why}. Still running {running}.")
                } else {
                    format!("not applied: {why}")
                };
                self.message = Some((text, true));
                self.file.controller = self.applied.clone();
            }
        }
    }

    /// The physics refused the controller last sent: the panel goes back to
    /// the one before and says why.
    pub fn undo_refused(&mut self, s: &Snapshot) {
        if s.refusals <= self.refusals_seen {
            return;
        }
        self.refusals_seen = s.refusals;
        self.file.controller = self.last_good.clone();
        self.applied = self.last_good.clone();
        let why = s.refusal.clone().unwrap_or_default();
        self.message = Some((why, true));
    }

    /// Shows the controller that runs: the live run's (after a scrub, a
    /// "resume here" or an unpin, that of the branch it goes on), or, while
    /// pinned with a ghost, the ghost's (the gains being tried). Only once
    /// the physics has done every change this panel sent, so an edit in
    /// flight is not undone; save and the ghost then use these values.
    pub fn show_running(&mut self, s: &Snapshot) {
        if s.controller_commands < self.controller_sent || s.computing.is_some() {
            return;
        }
        let running = match (&s.ghost, s.pinned) {
            (Some(g), true) => &g.controller,
            _ => &s.controller,
        };
        let section = ControllerSection::describing(running, &self.file.controller);
        if section != self.file.controller {
            self.file.controller = section.clone();
            self.applied = section.clone();
            self.last_good = section;
        }
    }

    /// Validates the edited file and restarts from it.
    pub(super) fn reset(&mut self, out: &mut Vec<Action>) {
        if let Some(s) = self.validated() {
            self.message = None;
            self.applied = self.file.controller.clone();
            self.last_good = self.applied.clone();
            self.controller_sent += 1;
            out.push(Action::Physics(Command::Reset(Box::new(s))));
        }
    }

    /// Loads a scenario (shipped or from a file): on error the message is
    /// shown and the running simulation is kept.
    pub fn load(&mut self, text: &str, origin: &str, out: &mut Vec<Action>) {
        match Scenario::from_toml(text) {
            Ok(s) => {
                self.file = s.file.clone();
                self.baseline = s.file.clone();
                self.applied = s.file.controller.clone();
                self.view_loaded(&s.view);
                self.last_good = self.applied.clone();
                self.message = Some((format!("loaded {origin}"), false));
                self.controller_sent += 1;
                out.push(Action::Physics(Command::Reset(Box::new(s))));
            }
            Err(e) => self.message = Some((format!("{origin}: {e}"), true)),
        }
    }

    /// Draws the panel; returns what the user asked for.
    pub fn ui(&mut self, ui: &mut egui::Ui, snap: Option<&Snapshot>, frame_ms: f64) -> Vec<Action> {
        let mut out = Vec::new();
        if let Some(s) = snap {
            self.undo_refused(s);
            self.show_running(s);
        }
        self.shortcuts(ui, &mut out);
        // The status and the messages stay in view; the controls scroll.
        self.status_ui(ui, snap, frame_ms);
        self.messages_ui(ui, snap);
        ui.separator();
        egui::ScrollArea::vertical().show(ui, |ui| {
            self.run_ui(ui, snap, &mut out);
            self.timeline_ui(ui, snap, &mut out);
            egui::CollapsingHeader::new("Record")
                .default_open(true)
                .show(ui, |ui| self.record_ui(ui, snap, &mut out));
            egui::CollapsingHeader::new("Scenario")
                .default_open(true)
                .show(ui, |ui| self.scenario_ui(ui, &mut out));
            egui::CollapsingHeader::new("Controller")
                .default_open(true)
                .show(ui, |ui| self.controller_ui(ui, &mut out));
            egui::CollapsingHeader::new("Tether")
                .default_open(false)
                .show(ui, |ui| self.tether_ui(ui, &mut out));
            egui::CollapsingHeader::new("Winch")
                .default_open(false)
                .show(ui, |ui| self.winch_ui(ui, snap, &mut out));
            egui::CollapsingHeader::new("Disturbance")
                .default_open(false)
                .show(ui, |ui| self.disturbance_ui(ui, &mut out));
            egui::CollapsingHeader::new("Environment")
                .default_open(false)
                .show(ui, |ui| self.environment_ui(ui, &mut out));
            egui::CollapsingHeader::new("Reference")
                .default_open(false)
                .show(ui, |ui| self.reference_ui(ui, &mut out));
            egui::CollapsingHeader::new("Sensors & rotors")
                .default_open(false)
                .show(ui, |ui| self.sensing_ui(ui, &mut out));
            egui::CollapsingHeader::new("View")
                .default_open(false)
                .show(ui, |ui| self.view_ui(ui, &mut out));
        });
        self.help_ui(ui.ctx());
        out
    }

    fn run_ui(&mut self, ui: &mut egui::Ui, snap: Option<&Snapshot>, out: &mut Vec<Action>) {
        if let Some(s) = snap {
            self.paused = s.paused;
        }
        ui.horizontal(|ui| {
            let label = if self.paused { "resume" } else { "pause" };
            if button(ui, label).clicked() {
                self.paused = !self.paused;
                out.push(Action::Physics(Command::Pause(self.paused)));
            }
            if ui
                .add_enabled(self.paused, egui::Button::new("step"))
                .on_hover_text(help::tip("step").unwrap_or_default())
                .clicked()
            {
                out.push(Action::Physics(Command::Step));
            }
            if button(ui, "reset").clicked() {
                self.reset(out);
            }
        });
        let mut changed = ui
            .add(
                number_slider(&mut self.rate_factor, 0.1..=10.0)
                    .logarithmic(true)
                    .text("real-time factor"),
            )
            .changed();
        changed |= checkbox(ui, &mut self.as_fast_as_possible, "as fast as possible").changed();
        if changed {
            out.push(Action::Physics(Command::SetRate(
                if self.as_fast_as_possible {
                    Rate::Max
                } else {
                    Rate::Factor(self.rate_factor)
                },
            )));
        }
    }

    /// The timeline: while paused, a slider over the recorded span (the
    /// view shows the recorded instant), replay, back to live, and "resume
    /// here" (a new branch); the pin for the ghost comparison.
    fn timeline_ui(&mut self, ui: &mut egui::Ui, snap: Option<&Snapshot>, out: &mut Vec<Action>) {
        let info = snap.and_then(|s| s.timeline);
        if let Some(s) = snap {
            self.pinned = s.pinned;
        }
        if let Some(i) = info {
            if !self.paused {
                ui.label(format!(
                    "timeline: last {:.1} s kept (pause to scrub)",
                    i.end - i.start
                ));
            } else {
                self.scrub_t = i.shown.unwrap_or(i.end);
                let r = ui.add(
                    number_slider(&mut self.scrub_t, i.start..=i.end.max(i.start + 1e-3))
                        .text("timeline, s")
                        .fixed_decimals(2),
                );
                if r.changed() {
                    out.push(Action::Physics(Command::Scrub(self.scrub_t)));
                }
                ui.horizontal(|ui| {
                    let (label, on) = if i.replaying {
                        ("stop replay", false)
                    } else {
                        ("replay", true)
                    };
                    if button(ui, label).clicked() {
                        out.push(Action::Physics(Command::Replay(on)));
                    }
                    if ui
                        .add_enabled(i.shown.is_some(), egui::Button::new("live"))
                        .on_hover_text(help::tip("live").unwrap_or_default())
                        .clicked()
                    {
                        out.push(Action::Physics(Command::Live));
                    }
                    if ui
                        .add_enabled(i.shown.is_some(), egui::Button::new("resume here"))
                        .on_hover_text(help::tip("resume here").unwrap_or_default())
                        .clicked()
                    {
                        out.push(Action::Physics(Command::ResumeHere));
                    }
                });
            }
        }
        if checkbox(ui, &mut self.pinned, "pin: gain changes run as a ghost").changed() {
            out.push(Action::Physics(Command::Pin(self.pinned)));
        }
        if let Some(g) = snap.and_then(|s| s.ghost.as_ref()) {
            let text = match &g.error {
                Some(e) => format!("ghost stopped: {e}"),
                None => format!("ghost at t = {:.2} s (translucent)", g.sample.t),
            };
            ui.label(text);
        }
    }

    /// Recording the view (MP4 or GIF) and saving the run as CSV.
    fn record_ui(&mut self, ui: &mut egui::Ui, snap: Option<&Snapshot>, out: &mut Vec<Action>) {
        use super::record::{Format, next_free_name};
        ui.horizontal(|ui| {
            for (f, name) in [(Format::Mp4, "mp4"), (Format::Gif, "gif")] {
                if choice(ui, self.record_format == f, name).clicked() {
                    self.record_format = f;
                }
            }
            let label = if self.recording {
                "stop recording"
            } else {
                "record view"
            };
            if button(ui, label).clicked() {
                out.push(Action::Record(
                    (!self.recording).then_some(self.record_format),
                ));
            }
        });
        if button(ui, "save run as CSV").clicked() {
            let path = next_free_name(&self.out_dir, "tetherquad-run", "csv");
            out.push(Action::Physics(Command::SaveCsv(path)));
        }
        let red = egui::Color32::from_rgb(255, 110, 90);
        for (m, err) in [
            self.record_status.as_ref(),
            snap.and_then(|s| s.notice.as_ref()),
        ]
        .into_iter()
        .flatten()
        {
            let color = if *err {
                red
            } else {
                egui::Color32::LIGHT_GREEN
            };
            ui.colored_label(color, m);
        }
    }

    fn scenario_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Action>) {
        if !self.file.name.is_empty() {
            ui.label(&self.file.name);
        }
        // Tall enough for every shipped scenario, none behind a scroll.
        let shipped = egui::ComboBox::from_label("shipped")
            .selected_text("load…")
            .height(600.0)
            .show_ui(ui, |ui| {
                for (name, text) in SHIPPED {
                    if ui.selectable_label(false, name).clicked() {
                        self.load(text, name, out);
                    }
                }
            });
        tipped(shipped.response, "shipped");
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.open_path)
                    .hint_text("path/to/scenario.toml")
                    .desired_width(150.0),
            )
            .on_hover_text(
                "The scenario file to open (TOML); Enter does not open it, the button does.",
            );
            if button(ui, "open").clicked() {
                let path = PathBuf::from(self.open_path.trim());
                match std::fs::read_to_string(&path) {
                    Ok(text) => self.load(&text, &path.display().to_string(), out),
                    Err(e) => {
                        self.message = Some((format!("{}: cannot read: {e}", path.display()), true))
                    }
                }
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("save as");
            ui.add(egui::TextEdit::singleline(&mut self.save_path).desired_width(140.0))
                .labelled_by(l.id)
                .on_hover_text("Where \"save scenario\" writes (TOML).");
            if button(ui, "save scenario").clicked() {
                self.save();
            }
        });
    }

    /// Writes the edited scenario (validated first) as TOML.
    pub fn save(&mut self) {
        if self.validated().is_none() {
            return;
        }
        self.file.view = self.view_section();
        let text = Scenario::to_toml(&self.file);
        let path = PathBuf::from(self.save_path.trim());
        let res = crate::io::AtomicFile::create(&path).and_then(|mut f| {
            std::io::Write::write_all(&mut f, text.as_bytes())?;
            f.commit()
        });
        self.message = Some(match res {
            Ok(()) => (format!("saved {}", path.display()), false),
            Err(e) => (format!("{}: cannot write: {e}", path.display()), true),
        });
    }

    fn controller_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Action>) {
        let mut live = false;
        let c = &mut self.file.controller;
        ui.horizontal(|ui| {
            for m in ["taut", "flexible", "open-loop", "none"] {
                if choice(ui, c.mode == m, m).clicked() && c.mode != m {
                    c.mode = m.into();
                    live = true;
                }
            }
        });
        ui.horizontal(|ui| {
            for m in ["full", "simplified"] {
                if choice(ui, c.model == m, m).clicked() && c.model != m {
                    c.model = m.into();
                    live = true;
                }
            }
        });
        let slider = |ui: &mut egui::Ui,
                      v: &mut f64,
                      range: std::ops::RangeInclusive<f64>,
                      name: &'static str| {
            ui.add(
                number_slider(v, range)
                    .logarithmic(true)
                    .text(name)
                    .clamping(egui::SliderClamping::Never),
            )
            .changed()
        };
        match c.mode.as_str() {
            "taut" => {
                let t = c.taut.get_or_insert_with(TautSection::default);
                live |= slider(ui, &mut t.kq, 0.1..=100.0, "kq");
                live |= slider(ui, &mut t.kw, 0.1..=100.0, "kw");
                // Linear, in 0.1 N steps, on a wider rail: about 0.25 N a
                // pixel (a log rail of 0.5–100 N went 5 → 55 N in 40 px).
                // Typed values beyond the rail are kept. A `[reference]
                // tension` schedule (SPEC §9) sets T_d instead: the slider
                // would show a value that does not run, so it is disabled.
                let scheduled = self
                    .file
                    .reference
                    .as_ref()
                    .is_some_and(|r| r.tension.is_some());
                live |= ui
                    .scope(|ui| {
                        ui.spacing_mut().slider_width = TD_SLIDER_WIDTH;
                        ui.add_enabled(
                            !scheduled,
                            number_slider(&mut t.tension, TD_RANGE)
                                .step_by(0.1)
                                .text("T_d, N")
                                .clamping(egui::SliderClamping::Never),
                        )
                        .changed()
                    })
                    .inner;
                if scheduled {
                    ui.label(
                        egui::RichText::new(
                            "T_d follows the reference's schedule (the status shows it)",
                        )
                        .small(),
                    );
                }
            }
            "flexible" => {
                let f = c.flexible.get_or_insert_with(FlexibleSection::default);
                live |= slider(ui, &mut f.kx, 0.1..=100.0, "kx");
                live |= slider(ui, &mut f.kv, 0.1..=100.0, "kv");
                live |= slider(ui, &mut f.delta, 0.001..=0.5, "delta");
                live |= slider(ui, &mut f.gamma, 0.05..=10.0, "gamma");
                live |= ui
                    .add(number_slider(&mut f.switch_time, 0.0..=30.0).text("switch_time, s"))
                    .changed();
                live |= slider(ui, &mut f.lqr_q, 0.01..=100.0, "lqr_q");
                live |= slider(ui, &mut f.lqr_r, 0.01..=100.0, "lqr_r");
                // Beyond the paper (SPEC §9): 0 is Section IV as published.
                live |= ui
                    .add(
                        number_slider(&mut f.integral, 0.0..=4.0)
                            .text("integral k_I, 1/s³ (beyond the paper)"),
                    )
                    .changed();
                if f.integral > 0.0 {
                    // The stabilizer as an LQI (beyond the paper): off, its
                    // integral weight is lqr_r (k_I m_T)².
                    let mut own = f.lqr_integral.is_some();
                    if checkbox(ui, &mut own, "LQI weight of ∫e_x (lqr_integral)").changed() {
                        f.lqr_integral = own.then_some(10.0);
                        live = true;
                    }
                    if let Some(w) = f.lqr_integral.as_mut() {
                        live |= slider(ui, w, 0.01..=1000.0, "lqr_integral");
                    }
                } else if f.lqr_integral.take().is_some() {
                    live = true;
                }
            }
            "open-loop" => {
                let o = c.open_loop.get_or_insert_with(OpenLoopSection::default);
                let mut fval = o.f.unwrap_or(10.3);
                if ui
                    .add(number_slider(&mut fval, 0.0..=40.0).text("f, N (full)"))
                    .changed()
                {
                    o.f = Some(fval);
                    live = true;
                }
                let mut up = o.thrust.map(|t| -t[2]).unwrap_or(10.3);
                if ui
                    .add(number_slider(&mut up, 0.0..=40.0).text("upward u, N (simplified)"))
                    .changed()
                {
                    o.thrust = Some([0.0, 0.0, -up]);
                    live = true;
                }
            }
            _ => {}
        }
        if c.model == "full" && matches!(c.mode.as_str(), "taut" | "flexible") {
            ui.label("attitude");
            let a = c.attitude.get_or_insert_with(AttitudeSection::default);
            live |= slider(ui, &mut a.k_r, 0.001..=10.0, "kR");
            live |= slider(ui, &mut a.k_omega, 0.001..=10.0, "kOmega");
            live |= slider(ui, &mut a.eps, 0.01..=1.0, "eps");
        }
        if button(ui, "reset gains").clicked() {
            self.file.controller = self.baseline.controller.clone();
            live = true;
        }
        if live {
            self.apply(out);
        }
    }

    fn tether_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Action>) {
        ui.label("changes here restart the run");
        let t = &self.file.tether;
        let mut changed = false;
        let mut n = t.links.clamp(1, i64::from(MAX_LINKS_OFFERED)) as u32;
        if ui
            .add(
                number_slider(&mut n, 1..=MAX_LINKS_OFFERED)
                    .logarithmic(true)
                    .text("links n"),
            )
            .changed()
        {
            n = nearest_link_choice(n);
            changed = true;
        }
        let mut mass = t
            .mass
            .unwrap_or_else(|| t.link_masses.iter().flatten().sum());
        if ui
            .add(
                number_slider(&mut mass, 0.01..=5.0)
                    .logarithmic(true)
                    .text("tether mass, kg"),
            )
            .changed()
        {
            changed = true;
        }
        let mut length = t
            .length
            .unwrap_or_else(|| t.link_lengths.iter().flatten().sum());
        if ui
            .add(
                number_slider(&mut length, 0.5..=50.0)
                    .logarithmic(true)
                    .text("tether length, m"),
            )
            .changed()
        {
            changed = true;
        }
        if changed {
            set_tether(&mut self.file, n, mass, length);
            self.reset(out);
        }
        self.step_ui(ui, out);
    }

    /// Expert: the integration step by hand (the window otherwise picks it
    /// from the scenario's dt and the shortest link).
    fn step_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Action>) {
        let mut changed =
            checkbox(ui, &mut self.dt_by_hand, "set the step by hand (expert)").changed();
        if self.dt_by_hand {
            changed |= ui
                .add(
                    number_slider(&mut self.dt_ms, 0.001..=10.0)
                        .logarithmic(true)
                        .text("step dt, ms"),
                )
                .changed();
        }
        if changed {
            let dt = (self.dt_by_hand && self.dt_ms > 0.0).then_some(self.dt_ms * 1e-3);
            out.push(Action::Physics(Command::SetDt(dt)));
        }
    }

    fn disturbance_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Action>) {
        if button(ui, "impulse (2 N·s along e1)").clicked() {
            out.push(Action::Physics(Command::Disturb {
                force: V3::new(40.0, 0.0, 0.0),
                duration: 0.05,
            }));
        }
        ui.horizontal(|ui| {
            ui.label("gust force, N");
            for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
                let l = ui.label(axis);
                ui.add(number_drag(&mut self.gust_force[k]).speed(0.1))
                    .on_hover_text(
                        "The gust's force on the vehicle along this axis, N (e3 points down).",
                    )
                    .labelled_by(l.id);
            }
        });
        ui.add(number_slider(&mut self.gust_duration, 0.1..=10.0).text("duration, s"));
        if button(ui, "gust").clicked() {
            let f = V3::new(self.gust_force[0], self.gust_force[1], self.gust_force[2]);
            if f.iter().all(|v| v.is_finite()) {
                out.push(Action::Physics(Command::Disturb {
                    force: f,
                    duration: self.gust_duration,
                }));
            }
        }
    }
}
