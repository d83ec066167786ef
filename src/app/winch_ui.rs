//! The panel's Winch section (SPEC §8): the tether model (rigid links or
//! elastic segments, EA and c_A), the ground, and the winch (a reel speed
//! with reel in / stop / pay out, or a tension set point). The model
//! restarts the run; the ground and the winch apply live. Every edit goes
//! into the scenario file being edited, so "save scenario" keeps it.

use super::panel::{Action, Panel};
use super::panel::{button, checkbox, number_slider, tipped};
use super::physics_thread::{Command, Snapshot};
use crate::physics::elastic::DEFAULT_ELASTIC;
use crate::physics::scenario::{GroundSection, Scenario, SpeedSchedule, WinchSection};
use crate::physics::stability::round_down_1;

/// The reel speed of the reel in / pay out buttons, m/s.
pub const BUTTON_SPEED: f64 = 1.0;

/// What the winch's combo box offers.
const MODES: [&str; 3] = ["none", "speed", "tension"];

impl Panel {
    /// Validates the edited file and sends its winch to the physics: the
    /// elastic tether's drum, or the rigid chain's ([`crate::physics::reel`]).
    /// A winch the scenario refuses (the rigid chain's in wind, say) is
    /// not applied, and the file goes back to `previous`: the panel shows
    /// what runs.
    fn apply_winch(&mut self, previous: Option<WinchSection>, out: &mut Vec<Action>) {
        match Scenario::from_file(self.file.clone()) {
            Ok(s) => {
                self.message = None;
                let winch = match s.cable {
                    Some(c) => c.winch,
                    None => s.reel,
                };
                out.push(Action::Physics(Command::SetWinch(winch)));
            }
            Err(e) => {
                self.file.winch = previous;
                self.message = Some((format!("winch not applied: {e}"), true));
            }
        }
    }

    /// The elastic model in the file, with a step its segments run stably
    /// at (the file's, or the largest stable one rounded down).
    fn set_elastic(&mut self, on: bool) {
        let t = &mut self.file.tether;
        if !on {
            t.model = None;
            t.axial_stiffness = None;
            t.axial_damping = None;
            t.mass_distribution = None;
            self.file.winch = None;
            return;
        }
        t.model = Some("elastic".into());
        let e = DEFAULT_ELASTIC;
        let (ea, ca) = (
            t.axial_stiffness.unwrap_or(e.axial_stiffness),
            t.axial_damping.unwrap_or(e.axial_damping),
        );
        t.axial_stiffness = Some(ea);
        t.axial_damping = Some(ca);
        self.fit_step();
    }

    /// Lowers the file's dt to what the elastic segments need, if it must.
    fn fit_step(&mut self) {
        let t = &self.file.tether;
        let (Some(length), Some(mass)) = (t.length, t.mass) else {
            return;
        };
        let n = t.links.max(1) as f64;
        let shortest = self
            .file
            .winch
            .as_ref()
            .and_then(|w| w.min_length)
            .unwrap_or(crate::physics::scenario::DEFAULT_MIN_LENGTH)
            .min(length);
        let elastic = crate::physics::elastic::Elastic {
            axial_stiffness: t.axial_stiffness.unwrap_or(DEFAULT_ELASTIC.axial_stiffness),
            axial_damping: t.axial_damping.unwrap_or(DEFAULT_ELASTIC.axial_damping),
            mass: crate::physics::scenario::cable::mass_distribution(
                t.mass_distribution.as_deref(),
            )
            .unwrap_or_default(),
        };
        let l0 = if self.file.winch.is_some() {
            shortest
        } else {
            length
        } / n;
        let stable = elastic.stable_dt(l0, mass / length);
        if self.file.simulation.dt > stable {
            self.file.simulation.dt = round_down_1(0.9 * stable);
        }
    }

    pub(super) fn winch_ui(
        &mut self,
        ui: &mut egui::Ui,
        snap: Option<&Snapshot>,
        out: &mut Vec<Action>,
    ) {
        let mut elastic = self.file.tether.model.as_deref() == Some("elastic");
        if checkbox(ui, &mut elastic, "elastic tether (stretch and slack)").changed() {
            self.set_elastic(elastic);
            self.reset(out);
        }
        if elastic {
            let t = &mut self.file.tether;
            let mut ea = t.axial_stiffness.unwrap_or(DEFAULT_ELASTIC.axial_stiffness);
            let mut ca = t.axial_damping.unwrap_or(DEFAULT_ELASTIC.axial_damping);
            let mut changed = ui
                .add(
                    number_slider(&mut ea, 1e3..=1e7)
                        .logarithmic(true)
                        .text("EA, N (restarts)"),
                )
                .changed();
            changed |= ui
                .add(number_slider(&mut ca, 0.0..=100.0).text("c_A, N s (restarts)"))
                .changed();
            // Where the mass sits: the paper's rods, or half-masses at the
            // nodes (SPEC §8's default); uniform needs a step √3 (springs) to 3× (dampers) shorter.
            let mut uniform = t.mass_distribution.as_deref() == Some("uniform");
            if checkbox(
                ui,
                &mut uniform,
                "uniform segments (the paper's rods; restarts)",
            )
            .on_hover_text("off: each segment's mass lumped at its two ends")
            .changed()
            {
                t.mass_distribution = uniform.then(|| "uniform".into());
                changed = true;
            }
            if changed {
                t.axial_stiffness = Some(ea);
                t.axial_damping = Some(ca);
                self.fit_step();
                self.reset(out);
            }
        }
        let mut ground = self.file.ground.is_some();
        if checkbox(ui, &mut ground, "ground (contact and friction)").changed() {
            self.file.ground = ground.then(GroundSection::default);
            self.apply_environment(out);
        }
        ui.separator();
        if !elastic {
            // The rigid chain of varying length (SPEC §8, physics::reel).
            ui.label(
                egui::RichText::new("rigid links: the winch pays them out and in, L/n each")
                    .small(),
            );
        }
        let current = self
            .file
            .winch
            .as_ref()
            .map_or("none", |w| match w.mode.as_str() {
                "tension" => "tension",
                _ => "speed",
            });
        let mut mode = current;
        let combo = egui::ComboBox::from_label("winch")
            .selected_text(mode)
            .show_ui(ui, |ui| {
                for m in MODES {
                    ui.selectable_value(&mut mode, m, m);
                }
            });
        tipped(combo.response, "winch");
        if mode != current {
            let previous = self.file.winch.clone();
            self.file.winch = match mode {
                "speed" => Some(WinchSection {
                    mode: "speed".into(),
                    speed: Some(SpeedSchedule::Constant(0.0)),
                    ..WinchSection::default()
                }),
                "tension" => Some(WinchSection {
                    mode: "tension".into(),
                    tension: Some(self.sample_tension(snap).max(1.0)),
                    ..WinchSection::default()
                }),
                _ => None,
            };
            self.apply_winch(previous, out);
        }
        let Some(w) = self.file.winch.as_mut() else {
            return;
        };
        let previous = Some(w.clone());
        let max = w
            .max_speed
            .unwrap_or(crate::physics::scenario::DEFAULT_MAX_SPEED);
        let mut changed = false;
        if w.mode == "tension" {
            let mut set = w.tension.unwrap_or(1.0);
            if ui
                .add(
                    number_slider(&mut set, 0.1..=50.0)
                        .logarithmic(true)
                        .text("tension at the drum, N"),
                )
                .changed()
            {
                w.tension = Some(set);
                changed = true;
            }
        } else {
            let mut speed = match &w.speed {
                Some(SpeedSchedule::Constant(v)) => *v,
                _ => 0.0,
            };
            let before = speed;
            ui.add(number_slider(&mut speed, -max..=max).text("reel speed, m/s (+ pays out)"));
            ui.horizontal(|ui| {
                if button(ui, "reel in").clicked() {
                    speed = -BUTTON_SPEED.min(max);
                }
                if button(ui, "stop").clicked() {
                    speed = 0.0;
                }
                if button(ui, "pay out").clicked() {
                    speed = BUTTON_SPEED.min(max);
                }
            });
            if speed != before {
                w.speed = Some(SpeedSchedule::Constant(speed));
                changed = true;
            }
        }
        if changed {
            self.apply_winch(previous, out);
        }
        if let Some(s) = snap {
            let smp = &s.sample;
            ui.label(format!(
                "length {:.2} m, reel {:+.2} m/s, at the drum {:.2} N",
                smp.length,
                // At rest below a µm/s (a braking drum creeps towards 0).
                if smp.reel_speed.abs() < 1e-6 {
                    0.0
                } else {
                    smp.reel_speed
                },
                smp.anchor_tension
            ));
        }
    }

    /// The tension at the drum now (the tension mode's first set point).
    fn sample_tension(&self, snap: Option<&Snapshot>) -> f64 {
        snap.map_or(1.0, |s| s.sample.anchor_tension)
    }
}
