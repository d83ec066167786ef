//! The top of the panel, which does not scroll: the status block, a message
//! area of fixed height (a message never pushes the controls down), the
//! keyboard shortcuts and the help overlay ([`super::help`]).

use super::help::{GESTURES, SHORTCUTS};
use super::panel::{Action, Panel, step_text};
use super::physics_thread::{Command, Rate, Snapshot};
use super::widgets::{bounded, button};

/// Height of the message area, points: three lines; longer text scrolls
/// inside it.
pub const MESSAGE_HEIGHT: f32 = 54.0;

impl Panel {
    pub(super) fn status_ui(&mut self, ui: &mut egui::Ui, snap: Option<&Snapshot>, frame_ms: f64) {
        ui.horizontal(|ui| {
            ui.heading("tetherquad");
            if button(ui, "?").clicked() {
                self.show_help = !self.show_help;
            }
        });
        let Some(s) = snap else {
            ui.label("starting…");
            return;
        };
        let c = &s.sample.control;
        // The values truncate (hover shows them whole): the panel's width
        // never follows its text.
        let value = |ui: &mut egui::Ui, text: String| {
            ui.add(egui::Label::new(text).truncate());
        };
        egui::Grid::new("status").num_columns(2).show(ui, |ui| {
            ui.label("time");
            value(ui, format!("{} s", bounded(s.sample.t, 3)));
            ui.end_row();
            ui.label("tension");
            value(
                ui,
                match c.tension_d {
                    Some(td) => format!(
                        "{} N (T_d {} N)",
                        bounded(s.sample.tension, 3),
                        bounded(td, 2)
                    ),
                    None => format!("{} N", bounded(s.sample.tension, 3)),
                },
            );
            ui.end_row();
            if !s.sample.stretch.is_empty() {
                // SPEC §8: the elastic tether's length and its drum.
                ui.label("tether");
                value(
                    ui,
                    format!(
                        "L {} m, reel {} m/s, drum {} N",
                        bounded(s.sample.length, 3),
                        // A drum braking to rest creeps towards 0 without
                        // reaching it: below a µm/s it is at rest.
                        bounded(
                            if s.sample.reel_speed.abs() < 1e-6 {
                                0.0
                            } else {
                                s.sample.reel_speed
                            },
                            2
                        ),
                        bounded(s.sample.anchor_tension, 3)
                    ),
                );
                ui.end_row();
            }
            ui.label("e_q, e_ω");
            value(ui, format!("{:.2e}, {:.2e}", c.e_q, c.e_w));
            ui.end_row();
            ui.label("e_R, e_Ω");
            value(ui, format!("{:.2e}, {:.2e}", c.e_r, c.e_big_omega));
            ui.end_row();
            ui.label("real-time factor");
            let target = match s.rate {
                Rate::Factor(f) => format!("{f:.2}×"),
                Rate::Max => "max".into(),
            };
            value(
                ui,
                format!("{}× (target {target})", bounded(s.measured_rate, 2)),
            );
            ui.end_row();
            ui.label("physics");
            value(
                ui,
                match &s.computing {
                    // Nothing steps while the gain is computed: no rate.
                    Some(_) => "waiting for the LQR gain".to_string(),
                    None if s.paused || s.error.is_some() => "not stepping".to_string(),
                    None => format!("{:.0} steps/s", s.steps_per_second),
                },
            );
            ui.end_row();
            ui.label("step");
            value(ui, step_text(s.dt, self.file.simulation.dt, s.dt_by_hand));
            ui.end_row();
            ui.label("frame");
            value(ui, format!("{frame_ms:.1} ms"));
            ui.end_row();
        });
    }

    /// Everything the run and the panel have to say, in a box of fixed
    /// height (its own scroll area), so the controls below never move.
    pub(super) fn messages_ui(&self, ui: &mut egui::Ui, snap: Option<&Snapshot>) {
        let width = ui.available_width();
        ui.allocate_ui(egui::vec2(width, MESSAGE_HEIGHT), |ui| {
            ui.set_min_size(egui::vec2(width, MESSAGE_HEIGHT));
            egui::ScrollArea::vertical()
                .id_salt("messages")
                .max_height(MESSAGE_HEIGHT)
                .auto_shrink([false, false])
                .show(ui, |ui| self.message_lines(ui, snap));
        });
    }

    fn message_lines(&self, ui: &mut egui::Ui, snap: Option<&Snapshot>) {
        let red = egui::Color32::from_rgb(255, 110, 90);
        if let Some(e) = &self.physics_failure {
            ui.colored_label(red, format!("the physics thread crashed: {e}"));
        }
        let Some(s) = snap else {
            return;
        };
        let c = &s.sample.control;
        if let Some(k) = &s.computing {
            let it = match k.progress {
                Some(p) => format!(", iteration {} (change {:.1e})", p.iteration, p.change),
                None => String::new(),
            };
            ui.colored_label(
                egui::Color32::LIGHT_BLUE,
                format!(
                    "computing the LQR gain for {} links: {:.1} s{it}; the run waits (O(n³), at most {} links)",
                    k.links,
                    k.elapsed,
                    crate::physics::controller::flexible::MAX_LINKS
                ),
            );
        }
        if c.saturated {
            ui.colored_label(egui::Color32::YELLOW, "actuator limit active");
        }
        if c.disarmed {
            // Beyond the paper: [controller.landing].
            ui.colored_label(
                egui::Color32::LIGHT_BLUE,
                "landed: rotors stopped ([controller.landing])",
            );
        }
        if let Some(e) = &s.error {
            ui.colored_label(
                egui::Color32::from_rgb(255, 110, 90),
                format!("stopped: {e}"),
            );
        }
        if let Some((m, err)) = &self.message {
            let color = if *err {
                egui::Color32::from_rgb(255, 110, 90)
            } else {
                egui::Color32::LIGHT_GREEN
            };
            ui.colored_label(color, m);
        }
    }

    /// space: pause / resume; s: a step while paused; r: reset; h or F1:
    /// the help overlay (Esc closes it). Not while a text field has the
    /// keyboard (typing "s" into a path must not step).
    pub(super) fn shortcuts(&mut self, ui: &egui::Ui, out: &mut Vec<Action>) {
        if ui.ctx().memory(|m| m.focused().is_some()) {
            return;
        }
        let (space, step, reset, help, esc) = ui.input(|i| {
            (
                i.key_pressed(egui::Key::Space),
                i.key_pressed(egui::Key::S),
                i.key_pressed(egui::Key::R),
                i.key_pressed(egui::Key::H) || i.key_pressed(egui::Key::F1),
                i.key_pressed(egui::Key::Escape),
            )
        });
        if space {
            self.paused = !self.paused;
            out.push(Action::Physics(Command::Pause(self.paused)));
        }
        if step && self.paused {
            out.push(Action::Physics(Command::Step));
        }
        if reset {
            self.reset(out);
        }
        if help {
            self.show_help = !self.show_help;
        }
        if esc {
            self.show_help = false;
        }
    }

    /// The help overlay: the keys and the mouse gestures.
    pub(super) fn help_ui(&mut self, ctx: &egui::Context) {
        let mut open = self.show_help;
        egui::Window::new("help: keys and mouse")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ctx, |ui| {
                egui::Grid::new("help keys").num_columns(2).show(ui, |ui| {
                    for (k, what) in SHORTCUTS {
                        ui.strong(k);
                        ui.label(what);
                        ui.end_row();
                    }
                });
                ui.separator();
                ui.label("In the 3D view:");
                egui::Grid::new("help mouse").num_columns(2).show(ui, |ui| {
                    for (k, what) in GESTURES {
                        ui.strong(k);
                        ui.label(what);
                        ui.end_row();
                    }
                });
                ui.separator();
                ui.label(
                    "Every control of the panel explains itself when the pointer rests on it.",
                );
            });
        self.show_help = open && self.show_help;
    }
}
