//! The interactive window: winit + a wgpu surface + egui-wgpu. The 3D view
//! fills the central area (the renderer draws into that viewport), the panel
//! sits on the left, the plots on the right. The physics runs on its own
//! thread; this one only reads its newest snapshot and sends commands.

use super::camera::OrbitCamera;
use super::gfx::{Gfx, read_opaque, save_screenshot, view_pixels};
use super::panel::{Action, Panel};
use super::physics_thread::{Command, PhysicsThread, Rate, Snapshot};
use super::plots::{History, plots_ui};
use super::record::{Format, Recorder, next_free_name, record_fps};
use super::refresh::{Activity, Schedule};
use crate::physics::controller::ControllerConfig;
use crate::physics::scenario::Scenario;
use crate::physics::sim::Pull;
use crate::physics::trajectory::PositionRef;
use crate::render::panel_cache::{FramePanel, PanelCache, PanelRect};
use crate::view::{Playback, ScenarioView, v};
use anyhow::{Context, Result, anyhow};
use std::path::PathBuf;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::WindowId;

/// Options of the window.
#[derive(Clone, Debug)]
pub struct WindowOptions {
    pub scenario: Scenario,
    /// Write a screenshot of the frame `exit_after_frames` (or the first
    /// frame after 300) to this PNG and exit.
    pub screenshot: Option<PathBuf>,
    pub exit_after_frames: Option<u64>,
    pub size: (u32, u32),
}

/// What the window does with the panel's actions, in order: each physics
/// command goes to the physics thread as it is (a reset first hands its
/// scenario to `on_reset`, for the view); "reset view" calls
/// `on_reset_view`; what is the window's own business (recording) is
/// returned. Public so that the tests drive the same path.
pub fn dispatch(
    actions: Vec<Action>,
    physics: &PhysicsThread,
    mut on_reset: impl FnMut(&Scenario),
    mut on_reset_view: impl FnMut(),
) -> Vec<Action> {
    let mut rest = Vec::new();
    for a in actions {
        match a {
            Action::Physics(c) => {
                if let Command::Reset(s) = &c {
                    on_reset(s);
                }
                physics.send(c);
            }
            Action::ResetView => on_reset_view(),
            a @ Action::Record(_) => rest.push(a),
        }
    }
    rest
}

/// A panic of the physics thread, once, into the panel (which shows it
/// until the window closes). Public so that the tests do what the window
/// does.
pub fn pull_failure(panel: &mut Panel, physics: &PhysicsThread) {
    if panel.physics_failure.is_none() {
        panel.physics_failure = physics.failure();
    }
}

/// Default widths of the side panels, points.
pub const CONTROLS_WIDTH: f32 = 300.0;
pub const PLOTS_WIDTH: f32 = 360.0;

/// Width over height of the 3D view between the two side panels at their
/// default widths, for a window of `size` (the default camera frames the
/// reach for it).
pub fn default_view_aspect(size: (u32, u32)) -> f32 {
    let w = (size.0 as f32 - CONTROLS_WIDTH - PLOTS_WIDTH).max(100.0);
    w / size.1.max(1) as f32
}

/// The window's side panels, controls on the left and plots on the right,
/// with their UIs `left` and `right`. Both run every frame, so that egui's
/// hit-testing, hover and popups always know their widgets; whether a
/// panel's shapes are drawn or its last pixels copied instead is decided
/// after ([`crate::render::panel_cache`]). Returns the two rectangles.
/// Public so that the tests lay out the window's own panels.
pub fn side_panels(
    ui: &mut egui::Ui,
    left: impl FnOnce(&mut egui::Ui),
    right: impl FnOnce(&mut egui::Ui),
) -> [PanelRect; 2] {
    let mut clips = [egui::Rect::NOTHING; 2];
    // The side panels have no fill of their own: they sit on the scene's
    // clear colour, which is close to egui's dark panel grey. Their fill was
    // 60 % of the pixels egui draws, and pixels are what a software
    // rasterizer pays for (lavapipe, 1280 × 800: 16 → 25 fps).
    let side = egui::Frame::side_top_panel(ui.style()).fill(egui::Color32::TRANSPARENT);
    let l = egui::Panel::left("controls")
        .frame(side)
        .resizable(true)
        .default_size(CONTROLS_WIDTH)
        .max_size(2.0 * CONTROLS_WIDTH)
        .show(ui, |ui| {
            clips[0] = ui.clip_rect();
            left(ui);
        });
    let r = egui::Panel::right("plots")
        .frame(side)
        .resizable(true)
        .default_size(PLOTS_WIDTH)
        .max_size(2.0 * PLOTS_WIDTH)
        .show(ui, |ui| {
            clips[1] = ui.clip_rect();
            right(ui);
        });
    [
        PanelRect {
            rect: l.response.rect,
            clip: clips[0],
        },
        PanelRect {
            rect: r.response.rect,
            clip: clips[1],
        },
    ]
}

/// Keeps a [`ScenarioView`] on the controller the physics reports: its
/// desired path and the tension colour's `T_ref` follow every live change
/// (a slider, "reset gains", a mode switch) at once.
#[derive(Clone, Debug, Default)]
pub struct ViewSync {
    shown: Option<(ControllerConfig, Option<PositionRef>)>,
}

impl ViewSync {
    /// Updates `view` if `s` runs another controller than it shows.
    pub fn apply(&mut self, view: &mut ScenarioView, s: &Snapshot) {
        let now = (s.controller, s.flexible_reference);
        if self.shown != Some(now) {
            view.follow(&s.controller, s.flexible_reference.as_ref());
            self.shown = Some(now);
        }
    }
}

/// Moves the plot points published since the last call into `history`,
/// after a snapshot of run `generation` was seen: points of an earlier run
/// (still queued after a reset or a load) are dropped, and the first point
/// or snapshot of a new run clears the old one's. Public so that the tests
/// drive the window's own path.
pub fn pull_plots(history: &mut History, physics: &PhysicsThread, generation: u64) {
    history.start_run(generation);
    for p in physics.drain_plots() {
        history.push(p);
    }
}

struct App {
    opts: WindowOptions,
    physics: PhysicsThread,
    panel: Panel,
    history: History,
    snapshot: Option<Box<Snapshot>>,
    generation: u64,
    view: ScenarioView,
    view_sync: ViewSync,
    playback: Playback,
    camera: OrbitCamera,
    egui_ctx: egui::Context,
    egui_state: Option<egui_winit::State>,
    gfx: Option<Gfx>,
    frames: u64,
    last_frame: Instant,
    frame_ms: f64,
    viewport: egui::Rect,
    fatal: Option<anyhow::Error>,
    /// When frame 10 was drawn: the frame rate reported at exit is measured after warm-up.
    warm: Option<Instant>,
    /// What Ctrl+drag holds in the 3D view.
    grab: Option<super::pick::Grab>,
    /// The ghost run's plot points (a pinned run, after a gain change).
    ghost_history: History,
    /// The recording of the 3D view in progress, and its readback buffer.
    recorder: Option<Recorder>,
    record_readback: Option<crate::render::readback::Readback>,
    /// The side panels (controls, plots), drawn anew when used or due and
    /// otherwise copied from their last pixels ([`super::refresh`]).
    panels: [SidePanel; 2],
    /// This frame's side panels go through their caches.
    caching: bool,
}

/// A side panel's schedule, cache and rectangles.
struct SidePanel {
    schedule: Schedule,
    cache: PanelCache,
    /// Its rectangles as laid out this frame.
    rect: Option<PanelRect>,
    /// Its shapes are drawn this frame (else its cache is copied).
    draw: bool,
}

impl SidePanel {
    fn new(schedule: Schedule) -> Self {
        Self {
            schedule,
            cache: PanelCache::new(),
            rect: None,
            draw: true,
        }
    }
}

impl App {
    fn new(opts: WindowOptions) -> Result<Self> {
        let physics = PhysicsThread::spawn(opts.scenario.clone(), Rate::Factor(1.0))?;
        let view = ScenarioView::new(&opts.scenario);
        let camera = OrbitCamera::new(view.default_camera_for(default_view_aspect(opts.size)));
        Ok(Self {
            panel: Panel::new(&opts.scenario),
            physics,
            history: History::default(),
            snapshot: None,
            generation: 0,
            playback: Playback::new(),
            view_sync: ViewSync::default(),
            camera,
            view,
            egui_ctx: egui::Context::default(),
            egui_state: None,
            gfx: None,
            frames: 0,
            last_frame: Instant::now(),
            frame_ms: 0.0,
            viewport: egui::Rect::NOTHING,
            fatal: None,
            warm: None,
            grab: None,
            ghost_history: History::default(),
            recorder: None,
            record_readback: None,
            panels: [
                SidePanel::new(Schedule::new(0.0)),
                SidePanel::new(Schedule::new(0.0)),
            ],
            caching: false,
            opts,
        })
    }

    fn apply(&mut self, actions: Vec<Action>) {
        let aspect = default_view_aspect(self.opts.size);
        let mut new_view = None;
        let mut reset_view = false;
        let rest = dispatch(
            actions,
            &self.physics,
            |s| new_view = Some(ScenarioView::new(s)),
            || reset_view = true,
        );
        if let Some(view) = new_view {
            // A tether of another reach (a load, the tether sliders): the
            // camera frames the new one.
            if view.length != self.view.length {
                self.camera = OrbitCamera::new(view.default_camera_for(aspect));
            }
            self.view = view;
            self.view_sync = ViewSync::default();
        }
        if reset_view {
            self.camera.reset();
        }
        for a in rest {
            if let Action::Record(format) = a {
                match format {
                    Some(f) => self.start_recording(f),
                    None => self.stop_recording(None),
                }
            }
        }
    }

    /// Starts recording the 3D view (its size now) to a new numbered file.
    fn start_recording(&mut self, format: Format) {
        let Some(gfx) = &self.gfx else { return };
        let vp = view_pixels(self.viewport, self.egui_ctx.pixels_per_point(), &gfx.config);
        let path = next_free_name(&self.panel.out_dir, "tetherquad-view", format.extension());
        let size = (vp.width() as u32, vp.height() as u32);
        let started = if gfx.can_copy {
            Recorder::start(&path, format, size, record_fps(self.frame_ms))
        } else {
            Err(anyhow!(
                "this surface cannot be read back on {}",
                gfx.adapter
            ))
        };
        match started {
            Ok(r) => {
                self.panel.record_status = Some((format!("recording {}…", path.display()), false));
                self.recorder = Some(r);
            }
            Err(e) => self.panel.record_status = Some((format!("record: {e:#}"), true)),
        }
        self.panel.recording = self.recorder.is_some();
    }

    /// Ends the recording (`why`: it failed) and says how it went.
    fn stop_recording(&mut self, why: Option<anyhow::Error>) {
        let Some(r) = self.recorder.take() else {
            return;
        };
        let path = r.path.clone();
        let (w, h) = r.size;
        let status = match (r.finish(), why) {
            (Ok(n), None) => (super::record::saved_message(&path, n, (w, h)), false),
            (Ok(n), Some(e)) => (
                format!(
                    "recording stopped: {e:#}; {n} frames saved to {}",
                    path.display()
                ),
                true,
            ),
            (Err(e), _) => (format!("{}: {e:#}", path.display()), true),
        };
        self.panel.record_status = Some(status);
        self.panel.recording = false;
    }

    fn pull_physics(&mut self) {
        pull_failure(&mut self.panel, &self.physics);
        if let Some(s) = self.physics.take_snapshot() {
            if s.generation != self.generation {
                self.generation = s.generation;
                self.history.start_branch(s.generation, s.branched_from);
                self.playback.clear();
            }
            // Scrubbed back: the trail starts again from there.
            let back = self
                .snapshot
                .as_ref()
                .is_some_and(|old| s.sample.t < old.sample.t);
            if back {
                self.playback.clear();
            }
            if let Some(g) = &s.ghost {
                self.ghost_history.start_run(g.generation);
            }
            self.playback.observe(&s.sample);
            self.view_sync.apply(&mut self.view, &s);
            self.snapshot = Some(s);
        }
        pull_plots(&mut self.history, &self.physics, self.generation);
        for p in self.physics.drain_ghost_plots() {
            self.ghost_history.push(p);
        }
        // No ghost (none pinned, or a reset): its curves go. While a
        // recorded instant is shown the ghost is hidden but kept.
        let scrubbing = |s: &Snapshot| s.timeline.is_some_and(|i| i.shown.is_some());
        if self
            .snapshot
            .as_ref()
            .is_some_and(|s| s.ghost.is_none() && !scrubbing(s))
        {
            self.ghost_history.clear();
        }
    }

    /// One frame: the newest physics, the UI, then the picture.
    fn frame(&mut self) -> Result<()> {
        let dt = self.tick();
        self.pull_physics();
        match self.ui(dt) {
            Some(full) => self.render(full),
            None => Ok(()),
        }
    }

    /// Wall seconds since the last frame (and the smoothed frame time).
    fn tick(&mut self) -> f32 {
        let now = Instant::now();
        let dt = now.duration_since(self.last_frame).as_secs_f32();
        self.frame_ms = self.frame_ms * 0.9 + dt as f64 * 1000.0 * 0.1;
        self.last_frame = now;
        dt
    }

    /// Runs egui (panel, plots, the 3D view's input), moves the camera and
    /// sends what the panel asked for. `None` before the window exists.
    fn ui(&mut self, dt: f32) -> Option<egui::FullOutput> {
        let gfx = self.gfx.as_mut()?;
        let state = self.egui_state.as_mut()?;
        let raw = state.take_egui_input(&gfx.window);
        // What the input says about the side panels (which are drawn this
        // frame, and which show their last pixels, is decided after the UI).
        let now = Instant::now();
        let mut activity = self.egui_ctx.input(|i| Activity::of(&raw, i));
        activity.forced = self.opts.screenshot.is_some()
            && self.frames + 1 == self.opts.exit_after_frames.unwrap_or(300);
        // The plots' UI (the costlier one) runs only when they may be drawn
        // or are in reach of the pointer, where egui needs their widgets.
        let run_plots = {
            let p = &self.panels[1];
            let size = [gfx.config.width, gfx.config.height];
            let ppp = self.egui_ctx.pixels_per_point();
            let holds = p.rect.is_some_and(|r| p.cache.holds(r, ppp, size));
            let near = p.rect.is_some_and(|r| {
                activity.pointer.is_some_and(|q| r.rect.contains(q))
                    || activity.press_origin.is_some_and(|q| r.rect.contains(q))
            });
            !self.caching
                || near
                || self.egui_ctx.any_popup_open()
                || p.schedule
                    .due(now, p.rect.map(|r| r.rect), holds, &activity)
        };
        let mut laid_out = [None; 2];
        let mut actions = Vec::new();
        let mut viewport = self.viewport;
        let snap = self.snapshot.as_deref();
        let (panel, history, camera, frame_ms, grab) = (
            &mut self.panel,
            &self.history,
            &mut self.camera,
            self.frame_ms,
            &mut self.grab,
        );
        let ghost_history = (!self.ghost_history.is_empty()).then_some(&self.ghost_history);
        let view = &self.view;
        let mut pull: Option<Option<Pull>> = None;
        let mut waypoint = None;
        let mut full = self.egui_ctx.run_ui(raw, |ui| {
            let plot_window = panel.plot_window;
            let rects = side_panels(
                ui,
                |ui| actions = panel.ui(ui, snap, frame_ms),
                |ui| {
                    if run_plots {
                        let shown = snap.and_then(|s| s.timeline).and_then(|i| i.shown);
                        plots_ui(ui, history, ghost_history, shown, plot_window);
                    } else {
                        // An empty panel would shrink to its minimum width.
                        ui.expand_to_include_rect(ui.max_rect());
                    }
                },
            );
            laid_out = rects.map(Some);
            egui::CentralPanel::no_frame().show(ui, |ui| {
                let r = super::view_input::view_ui(
                    ui,
                    camera,
                    grab,
                    snap,
                    view,
                    &panel.view,
                    panel.show_legend,
                );
                viewport = r.rect;
                pull = r.pull;
                waypoint = r.waypoint;
            });
        });
        self.viewport = viewport;
        let size = [gfx.config.width, gfx.config.height];
        let cached = gfx.can_composite && self.panels.iter().all(|p| p.schedule.caches());
        self.caching = cached;
        activity.forced |= self.egui_ctx.any_popup_open();
        for (k, (p, rect)) in self.panels.iter_mut().zip(laid_out).enumerate() {
            let holds = rect.is_some_and(|r| p.cache.holds(r, full.pixels_per_point, size));
            let ran = k == 0 || run_plots;
            p.draw =
                ran && (!cached || p.schedule.due(now, rect.map(|r| r.rect), holds, &activity));
            if !ran && !holds {
                // Laid out anew without running (a resize in this frame):
                // drawn next frame.
                p.cache.invalidate();
            }
            p.rect = rect;
            if p.draw && cached {
                p.schedule.drawn(now);
            }
        }
        state.handle_platform_output(&gfx.window, std::mem::take(&mut full.platform_output));
        if self.panel.follow
            && let Some(s) = &self.snapshot
        {
            self.camera.follow(v(&s.sample.x) - v(&s.sample.anchor));
        }
        self.camera.update(dt.min(0.1));
        if let Some(p) = pull {
            actions.push(Action::Physics(Command::Pull(p)));
        }
        if let (Some(w), Some(s)) = (waypoint, &self.snapshot) {
            let added =
                super::reference_ui::add_clicked_waypoint(&mut self.panel, &mut self.view, s, w);
            actions.extend(added);
        }
        self.apply(actions);
        Some(full)
    }

    /// Draws the scene into the 3D view and egui over it, writes the
    /// screenshot if this is its frame, presents.
    fn render(&mut self, full: egui::FullOutput) -> Result<()> {
        let viewport = self.viewport;
        let gfx = self.gfx.as_mut().ok_or_else(|| anyhow!("no graphics"))?;
        let surface_tex = match gfx.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                let s = gfx.window.inner_size();
                gfx.resize(s.width, s.height);
                return Ok(());
            }
            _ => return Ok(()),
        };
        let target = surface_tex.texture.create_view(&Default::default());
        let vp = view_pixels(viewport, full.pixels_per_point, &gfx.config);
        let scene = self.snapshot.as_ref().map(|s| {
            super::view_input::window_scene(
                &self.playback,
                &self.view,
                s,
                &self.panel.view,
                self.camera.camera(),
            )
        });
        let mut encoder = gfx.device.create_command_encoder(&Default::default());
        let clear = gfx.draw_scene(&mut encoder, &target, vp, scene.as_ref());
        // egui, single-sample, on the resolved image.
        let target_info = crate::render::egui_pass::Target {
            device: &gfx.device,
            queue: &gfx.queue,
            view: &target,
            size: [gfx.config.width, gfx.config.height],
        };
        let mut cmds = if self.caching {
            let [a, b] = &mut self.panels;
            let mut panels: Vec<FramePanel> = [a, b]
                .into_iter()
                .filter_map(|p| {
                    Some(FramePanel {
                        rect: p.rect?,
                        draw: p.draw,
                        cache: &mut p.cache,
                    })
                })
                .collect();
            crate::render::panel_cache::paint_with_panels(
                &target_info,
                &surface_tex.texture,
                &mut gfx.egui,
                &self.egui_ctx,
                &mut encoder,
                full,
                &mut panels,
                clear,
            )
        } else {
            crate::render::egui_pass::paint(
                &target_info,
                &mut gfx.egui,
                &self.egui_ctx,
                &mut encoder,
                full,
            )
        };
        // The recording: the 3D view as shown, with its overlay and colour
        // bar (egui has painted into `encoder` by now; a popup or tooltip
        // over the view is in it too).
        let record = match &self.recorder {
            Some(r) if (vp.width() as u32, vp.height() as u32) == r.size => {
                let rb = match self.record_readback.take() {
                    Some(rb) if rb.size() == r.size => rb,
                    _ => crate::render::readback::Readback::new(&gfx.device, r.size.0, r.size.1),
                };
                rb.copy_region(
                    &mut encoder,
                    &surface_tex.texture,
                    [vp.min.x as u32, vp.min.y as u32],
                );
                Some(Ok(rb))
            }
            Some(r) => Some(Err(anyhow!(
                "the view changed size ({}x{} to {}x{})",
                r.size.0,
                r.size.1,
                vp.width(),
                vp.height()
            ))),
            None => None,
        };
        self.frames += 1;
        if self.frames == 10 {
            self.warm = Some(Instant::now());
        }
        let shot_frame = self.opts.exit_after_frames.unwrap_or(300);
        let take_shot = self.opts.screenshot.is_some() && self.frames == shot_frame;
        let readback = if take_shot {
            Some(gfx.readback(&mut encoder, &surface_tex.texture)?)
        } else {
            None
        };
        cmds.push(encoder.finish());
        let index = gfx.queue.submit(cmds);
        if let (Some(r), Some(path)) = (readback, &self.opts.screenshot) {
            save_screenshot(gfx, r, index.clone(), path, self.frames)?;
        }
        let recorded = record.map(|rb| {
            let rb = rb?;
            let rgba = read_opaque(gfx, &rb, index.clone())?;
            let (width, height) = rb.size();
            self.record_readback = Some(rb);
            let frame = crate::render::offscreen::Frame {
                width,
                height,
                rgba,
            };
            match &mut self.recorder {
                Some(r) => r.push_now(frame).map(|_| ()),
                None => Ok(()),
            }
        });
        gfx.window.pre_present_notify();
        gfx.queue.present(surface_tex);
        if let Some(Err(e)) = recorded {
            self.stop_recording(Some(e));
        }
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match Gfx::new(event_loop, self.opts.size) {
            Ok(g) => {
                if g.software {
                    // egui's anti-aliasing feathers every edge with extra thin
                    // triangles: a fifth of the frame on a CPU rasterizer
                    // (13 → 16 fps at 1280 × 800 on lavapipe).
                    self.egui_ctx
                        .tessellation_options_mut(|o| o.feathering = false);
                }
                let hz = std::env::var("TETHERQUAD_PANEL_HZ").ok();
                match super::refresh::panel_hz(g.software, hz.as_deref()) {
                    Ok(hz) => self.panels = [0, 1].map(|_| SidePanel::new(Schedule::new(hz))),
                    Err(e) => {
                        self.fatal = Some(anyhow!(e));
                        event_loop.exit();
                        return;
                    }
                }
                let max = g.device.limits().max_texture_dimension_2d as usize;
                self.egui_state = Some(egui_winit::State::new(
                    self.egui_ctx.clone(),
                    egui::ViewportId::ROOT,
                    &g.window,
                    Some(g.window.scale_factor() as f32),
                    None,
                    Some(max),
                ));
                g.window.request_redraw();
                self.gfx = Some(g);
            }
            Err(e) => {
                self.fatal = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if let (Some(state), Some(gfx)) = (self.egui_state.as_mut(), self.gfx.as_ref()) {
            let _ = state.on_window_event(&gfx.window, &event);
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(s) => {
                if let Some(g) = self.gfx.as_mut() {
                    g.resize(s.width, s.height);
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame() {
                    self.fatal = Some(e);
                    event_loop.exit();
                    return;
                }
                if self
                    .opts
                    .exit_after_frames
                    .is_some_and(|n| self.frames >= n)
                    || (self.opts.screenshot.is_some()
                        && self.opts.exit_after_frames.is_none()
                        && self.frames >= 300)
                {
                    event_loop.exit();
                    return;
                }
                if let Some(g) = &self.gfx {
                    g.window.request_redraw();
                }
            }
            _ => {}
        }
    }
}

/// A winit error as one plain line: its "os error at FILE:LINE: " (the
/// path of winit's own source) left out, and any line breaks joined.
pub fn without_source_location(message: &str) -> String {
    let mut out = String::new();
    let mut rest = message;
    while let Some(k) = rest.find("os error at ") {
        out.push_str(&rest[..k]);
        let after = &rest[k + "os error at ".len()..];
        // FILE:LINE: — the file ends at the first ':' followed by digits and ": ".
        let skip = after.match_indices(':').find_map(|(i, _)| {
            let tail = &after[i + 1..];
            let digits = tail.chars().take_while(char::is_ascii_digit).count();
            (digits > 0 && tail[digits..].starts_with(": ")).then_some(i + 1 + digits + 2)
        });
        match skip {
            Some(n) => rest = &after[n..],
            None => {
                out.push_str("os error at ");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Whether a display server is reachable (winit needs one).
pub fn display_available() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty())
}

/// Runs the window until it is closed.
pub fn run_window(opts: WindowOptions) -> Result<()> {
    let event_loop = EventLoop::new().map_err(|e| {
        let display = std::env::var("WAYLAND_DISPLAY")
            .or_else(|_| std::env::var("DISPLAY"))
            .unwrap_or_default();
        anyhow!(
            "cannot open a window on display {display:?}: {}",
            without_source_location(&e.to_string())
        )
    })?;
    let mut app = App::new(opts)?;
    event_loop
        .run_app(&mut app)
        .context("the event loop failed")?;
    if let Some(w) = app.warm
        && app.frames > 10
    {
        let secs = w.elapsed().as_secs_f64();
        eprintln!(
            "tetherquad: {} frames in {secs:.2} s after warm-up: {:.1} fps",
            app.frames - 10,
            (app.frames - 10) as f64 / secs
        );
    }
    match app.fatal.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn winit_errors_lose_their_source_path() {
        let winit = "os error at /root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f/winit-0.30.13/src/platform_impl/linux/mod.rs:788: Failed to open connection to X server";
        assert_eq!(
            without_source_location(winit),
            "Failed to open connection to X server"
        );
        assert_eq!(without_source_location("a\n  b: c"), "a b: c");
        assert_eq!(without_source_location("no location"), "no location");
    }
}
