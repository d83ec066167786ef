//! The panel's Environment section (SPEC §6): wind speed and direction,
//! shear, Dryden gusts and their seed, the tether's diameter, the vehicle's
//! drag area, and the ground station's presets, all applied live. Every edit
//! goes into the scenario file being edited (so "save scenario" keeps it),
//! is validated like a loaded file, and reaches the physics as
//! [`Command::SetEnvironment`].

use super::panel::{Action, Panel};
use super::panel::{checkbox, number_drag, number_slider, tipped};
use super::physics_thread::Command;
use crate::physics::scenario::{
    AnchorSection, EnvironmentSection, HarmonicSection, Scenario, ScenarioFile, WindSection,
};

/// The ground station presets the panel offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnchorPreset {
    Fixed,
    /// Driving at 8 m/s along e1.
    Truck,
    /// Heaving ±0.5 m with an 8 s period.
    Ship,
    /// Whatever the file says, when it is none of the above.
    FromFile,
}

impl AnchorPreset {
    pub const OFFERED: [AnchorPreset; 3] =
        [AnchorPreset::Fixed, AnchorPreset::Truck, AnchorPreset::Ship];

    pub fn label(self) -> &'static str {
        match self {
            AnchorPreset::Fixed => "fixed",
            AnchorPreset::Truck => "truck at 8 m/s",
            AnchorPreset::Ship => "ship heave ±0.5 m / 8 s",
            AnchorPreset::FromFile => "as in the file",
        }
    }

    /// The `[anchor]` table of a preset (`None`: no table, a fixed anchor).
    pub fn section(self) -> Option<AnchorSection> {
        match self {
            AnchorPreset::Fixed | AnchorPreset::FromFile => None,
            AnchorPreset::Truck => Some(AnchorSection {
                velocity: Some([8.0, 0.0, 0.0]),
                ..AnchorSection::default()
            }),
            AnchorPreset::Ship => Some(AnchorSection {
                harmonic: vec![HarmonicSection {
                    amplitude: [0.0, 0.0, 0.5],
                    period: 8.0,
                    phase: None,
                }],
                ..AnchorSection::default()
            }),
        }
    }

    /// The preset a file's `[anchor]` is.
    pub fn of(file: &ScenarioFile) -> Self {
        let a = file
            .anchor
            .clone()
            .filter(|a| *a != AnchorSection::default());
        Self::OFFERED
            .into_iter()
            .find(|p| p.section() == a)
            .unwrap_or(AnchorPreset::FromFile)
    }
}

/// The wind of a file as speed (m/s) and azimuth (degrees from e1 towards
/// e2, in the horizontal plane), what the sliders show.
pub fn speed_and_azimuth(w: &WindSection) -> (f64, f64) {
    let v = match (w.mean, w.speed) {
        (Some(m), _) => m,
        (None, Some(s)) => {
            let d = w.direction.unwrap_or([1.0, 0.0, 0.0]);
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-12);
            [s * d[0] / n, s * d[1] / n, s * d[2] / n]
        }
        (None, None) => [0.0; 3],
    };
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (speed, v[1].atan2(v[0]).to_degrees().rem_euclid(360.0))
}

impl Panel {
    /// Validates the edited file and sends its environment to the physics.
    pub(super) fn apply_environment(&mut self, out: &mut Vec<Action>) {
        match Scenario::from_file(self.file.clone()) {
            Ok(s) => {
                self.message = None;
                out.push(Action::Physics(Command::SetEnvironment(Box::new(
                    s.environment,
                ))));
            }
            Err(e) => self.message = Some((format!("environment not applied: {e}"), true)),
        }
    }

    pub(super) fn environment_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Action>) {
        let mut changed = false;
        let mut wind = self
            .file
            .environment
            .clone()
            .and_then(|e| e.wind)
            .unwrap_or_default();
        let (mut speed, mut azimuth) = speed_and_azimuth(&wind);
        let mut wind_changed = ui
            .add(number_slider(&mut speed, 0.0..=25.0).text("wind speed, m/s"))
            .changed();
        wind_changed |= ui
            .horizontal(|ui| {
                let r =
                    ui.add(number_slider(&mut azimuth, 0.0..=360.0).text("wind blows toward, °"));
                compass_rose(ui, (speed > 0.0).then_some(azimuth));
                r
            })
            .inner
            .changed();
        let mut shear = wind.shear_exponent.unwrap_or(0.0);
        if ui
            .add(number_slider(&mut shear, 0.0..=0.5).text("shear exponent α"))
            .changed()
        {
            wind.shear_exponent = Some(shear);
            changed = true;
        }
        let mut gusts = wind.turbulence.as_deref() == Some("dryden");
        if checkbox(ui, &mut gusts, "Dryden gusts").changed() {
            wind.turbulence = Some(if gusts { "dryden" } else { "none" }.into());
            changed = true;
        }
        if gusts {
            let mut sigma = wind.intensity.unwrap_or(1.0);
            if ui
                .add(number_slider(&mut sigma, 0.0..=5.0).text("gust σ, m/s"))
                .changed()
            {
                wind.intensity = Some(sigma);
                changed = true;
            }
            let mut seed = wind.seed.unwrap_or(0).max(0);
            if ui
                .add(number_drag(&mut seed).range(0..=1_000_000).prefix("seed "))
                .on_hover_text("The gust field's seed: the same seed, the same gusts.")
                .changed()
            {
                wind.seed = Some(seed);
                changed = true;
            }
        }
        if wind_changed {
            let a = azimuth.to_radians();
            wind.mean = None;
            wind.speed = Some(speed);
            wind.direction = Some([a.cos(), a.sin(), 0.0]);
            changed = true;
        }
        if changed {
            let env = self
                .file
                .environment
                .get_or_insert_with(EnvironmentSection::default);
            env.wind = Some(wind);
        }
        let mut d_mm = self.file.tether.diameter.unwrap_or(0.0) * 1e3;
        if ui
            .add(number_slider(&mut d_mm, 0.0..=20.0).text("tether diameter, mm (0: no drag)"))
            .changed()
        {
            self.file.tether.diameter = Some(d_mm * 1e-3);
            changed = true;
        }
        let mut area = self.file.quadrotor.drag_area.unwrap_or(0.0);
        if ui
            .add(number_slider(&mut area, 0.0..=0.1).text("vehicle C_d A, m²"))
            .changed()
        {
            self.file.quadrotor.drag_area = Some(area);
            changed = true;
        }
        let current = AnchorPreset::of(&self.file);
        let mut preset = current;
        let station = egui::ComboBox::from_label("ground station")
            .selected_text(current.label())
            .show_ui(ui, |ui| {
                for p in AnchorPreset::OFFERED {
                    ui.selectable_value(&mut preset, p, p.label());
                }
            });
        tipped(station.response, "ground station");
        if preset != current {
            self.file.anchor = preset.section();
            changed = true;
        }
        checkbox(ui, &mut self.view.show_drag, "drag arrows on the links");
        if changed {
            self.apply_environment(out);
        }
    }
}

/// A compass rose of the horizontal plane seen from above (e3 points down,
/// into the screen, so with e1 up e2 is to the right, as north and east on
/// a map), with an arrow the way the wind blows (`None`: no wind).
fn compass_rose(ui: &mut egui::Ui, toward_deg: Option<f64>) {
    let size = 40.0;
    let (rect, _) = ui.allocate_exact_size(egui::vec2(size, size), egui::Sense::hover());
    let p = ui.painter();
    let c = rect.center();
    let r = 0.5 * size - 9.0;
    let stroke = egui::Stroke::new(1.0, egui::Color32::GRAY);
    p.circle_stroke(c, r, stroke);
    let font = egui::FontId::proportional(9.0);
    for (label, dir) in [("e1", egui::vec2(0.0, -1.0)), ("e2", egui::vec2(1.0, 0.0))] {
        p.text(
            c + dir * (r + 5.0),
            egui::Align2::CENTER_CENTER,
            label,
            font.clone(),
            egui::Color32::GRAY,
        );
    }
    if let Some(a) = toward_deg {
        let a = a.to_radians() as f32;
        // e1 → up, e2 → right on the rose (egui's y points down).
        let d = egui::vec2(a.sin(), -a.cos());
        p.arrow(
            c - d * r,
            d * (2.0 * r),
            egui::Stroke::new(2.0, egui::Color32::LIGHT_BLUE),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_round_trip_through_the_file() {
        let mut f =
            Scenario::from_toml(include_str!("../../assets/scenarios/fig3-taut-n5-T10.toml"))
                .unwrap()
                .file;
        assert_eq!(AnchorPreset::of(&f), AnchorPreset::Fixed);
        for p in AnchorPreset::OFFERED {
            f.anchor = p.section();
            assert_eq!(AnchorPreset::of(&f), p);
        }
        f.anchor = Some(AnchorSection {
            velocity: Some([1.0, 0.0, 0.0]),
            ..AnchorSection::default()
        });
        assert_eq!(AnchorPreset::of(&f), AnchorPreset::FromFile);
    }

    #[test]
    fn wind_is_shown_as_speed_and_azimuth() {
        let w = WindSection {
            mean: Some([0.0, -3.0, 0.0]),
            ..WindSection::default()
        };
        let (s, a) = speed_and_azimuth(&w);
        assert!(
            (s - 3.0).abs() < 1e-12 && (a - 270.0).abs() < 1e-9,
            "{s} {a}"
        );
        let w = WindSection {
            speed: Some(8.0),
            direction: Some([0.0, 2.0, 0.0]),
            ..WindSection::default()
        };
        let (s, a) = speed_and_azimuth(&w);
        assert!(
            (s - 8.0).abs() < 1e-12 && (a - 90.0).abs() < 1e-9,
            "{s} {a}"
        );
    }
}
