//! The panel's "Sensors & rotors" section (SPEC §9, beyond the paper): the
//! controller on measured states (noise, a rate, a latency) and four rotors
//! that lag between it and the vehicle, switched on and tuned live. Every
//! edit goes into the scenario file being edited (so "save scenario" keeps
//! it), is validated like a loaded file, and reaches the physics as
//! [`Command::SetSensing`].

use super::panel::{Action, Panel};
use super::panel::{checkbox, number_slider, tipped};
use super::physics_thread::Command;
use crate::physics::scenario::{RotorsSection, Scenario, SensorsSection};

/// The controller rates the panel offers (`None`: every evaluation).
pub const RATES: [Option<f64>; 6] = [
    None,
    Some(50.0),
    Some(100.0),
    Some(200.0),
    Some(500.0),
    Some(1000.0),
];

fn rate_label(r: Option<f64>) -> String {
    r.map_or_else(|| "every RK4 stage".to_string(), |r| format!("{r} Hz"))
}

/// SPEC §9's example rotors (a 0.75 kg vehicle's).
pub fn default_rotors() -> RotorsSection {
    RotorsSection {
        arm: 0.17,
        thrust_coefficient: 1.0e-5,
        torque_coefficient: 1.6e-7,
        time_constant: Some(0.02),
        max_speed: Some(1200.0),
    }
}

/// A sensor suite with a little noise on every channel the laws read.
pub fn default_sensors() -> SensorsSection {
    SensorsSection {
        seed: Some(1),
        attitude_noise: Some(0.002),
        gyro_noise: Some(0.01),
        link_noise: Some(0.002),
        link_rate_noise: Some(0.01),
        ..SensorsSection::default()
    }
}

impl Panel {
    /// Validates the edited file and sends its sensors and rotors to the
    /// physics.
    pub(super) fn apply_sensing(&mut self, out: &mut Vec<Action>) {
        match Scenario::from_file(self.file.clone()) {
            Ok(s) => {
                self.message = None;
                out.push(Action::Physics(Command::SetSensing {
                    sensors: s.sensors,
                    rotors: s.rotors,
                }));
            }
            Err(e) => self.message = Some((format!("sensors and rotors not applied: {e}"), true)),
        }
    }

    pub(super) fn sensing_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Action>) {
        let mut changed = false;
        let mut on = self.file.sensors.is_some();
        if checkbox(ui, &mut on, "measured states (beyond the paper)").changed() {
            self.file.sensors = on.then(default_sensors);
            changed = true;
        }
        let dt = self.file.simulation.dt;
        if self.file.sensors.is_some() {
            checkbox(
                ui,
                &mut self.view.show_measured,
                "show what the controller sees",
            );
        }
        if let Some(s) = self.file.sensors.as_mut() {
            for (value, range, label) in [
                (&mut s.link_noise, 0.02, "link noise σ, rad"),
                (&mut s.link_rate_noise, 0.1, "link rate noise σ, rad/s"),
                (&mut s.attitude_noise, 0.02, "attitude noise σ, rad"),
                (&mut s.gyro_noise, 0.1, "gyro noise σ, rad/s"),
            ] {
                let mut v = value.unwrap_or(0.0);
                if ui
                    .add(number_slider(&mut v, 0.0..=range).text(label))
                    .changed()
                {
                    *value = Some(v);
                    changed = true;
                }
            }
            let mut rate = s.rate;
            let combo = egui::ComboBox::from_label("controller rate")
                .selected_text(rate_label(rate))
                .show_ui(ui, |ui| {
                    for r in RATES {
                        // Only the rates whose period is whole steps of dt.
                        let fits = r.is_none_or(|r| {
                            let k = 1.0 / (r * dt);
                            k >= 1.0 - 1e-9 && (k - k.round()).abs() < 1e-9 * k
                        });
                        ui.add_enabled_ui(fits, |ui| {
                            ui.selectable_value(&mut rate, r, rate_label(r));
                        });
                    }
                });
            tipped(combo.response, "controller rate");
            if rate != s.rate {
                s.rate = rate;
                changed = true;
            }
            // The latency in whole steps of dt.
            let mut ms = s.delay.unwrap_or(0.0) * 1e3;
            if ui
                .add(number_slider(&mut ms, 0.0..=20.0).text("latency, ms"))
                .changed()
            {
                s.delay = Some((ms * 1e-3 / dt).round() * dt);
                changed = true;
            }
        }
        ui.separator();
        let mut on = self.file.quadrotor.rotors.is_some();
        if checkbox(ui, &mut on, "rotors that lag (beyond the paper)").changed() {
            self.file.quadrotor.rotors = on.then(default_rotors);
            changed = true;
        }
        if let Some(r) = self.file.quadrotor.rotors.as_mut() {
            let mut tau = r.time_constant.unwrap_or(0.0) * 1e3;
            if ui
                .add(number_slider(&mut tau, 0.0..=100.0).text("motor time constant, ms"))
                .changed()
            {
                r.time_constant = Some(tau * 1e-3);
                changed = true;
            }
            let mut top = r.max_speed.unwrap_or(1200.0);
            if ui
                .add(number_slider(&mut top, 300.0..=3000.0).text("rotor top speed, rad/s"))
                .changed()
            {
                r.max_speed = Some(top);
                changed = true;
            }
        }
        if changed {
            self.apply_sensing(out);
        }
    }
}
