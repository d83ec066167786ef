//! The panel's View section: what the 3D view shows, the window's own
//! toggles and SPEC §10's `[view]` keys (shadows, gizmo, scale bar, the
//! vehicle's size), which a loaded file sets and "save scenario" writes.

use super::panel::{Action, Panel, button, checkbox, choice, number_slider, tipped};
use crate::physics::scenario::{ViewConfig, ViewSection};
use crate::view::ViewOptions;

impl Panel {
    /// The View section's controls, applied live (the next frame shows them).
    pub(super) fn view_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Action>) {
        checkbox(ui, &mut self.follow, "follow the quadrotor");
        checkbox(ui, &mut self.view.show_axes, "body axes");
        checkbox(ui, &mut self.view.show_path, "desired path");
        checkbox(ui, &mut self.view.show_trail, "trail");
        checkbox(ui, &mut self.view.show_thrust, "thrust arrow");
        checkbox(ui, &mut self.view.shadows, "shadows");
        checkbox(ui, &mut self.view.gizmo, "axes gizmo");
        checkbox(ui, &mut self.view.scale_bar, "scale bar");
        ui.horizontal(|ui| {
            tipped(ui.label("vehicle size"), "vehicle size");
            for (k, label) in [(1.0, "1×"), (3.0, "3×"), (10.0, "10×")] {
                if choice(ui, self.view.vehicle_scale == k, label).clicked() {
                    self.view.vehicle_scale = k;
                }
            }
            let s = self.view.vehicle_scale;
            if ![1.0, 3.0, 10.0].contains(&s) {
                ui.label(format!("{s}× (from the file)"));
            }
        });
        checkbox(ui, &mut self.show_legend, "tension colour bar");
        ui.add(number_slider(&mut self.plot_window, 10.0..=60.0).text("plot window, s"));
        if button(ui, "reset view").clicked() {
            out.push(Action::ResetView);
        }
    }

    /// After loading a scenario whose `[view]` is `config`: the file's keys;
    /// the toggles it has no key for (path, trail, arrows, body axes) stay.
    pub(super) fn view_loaded(&mut self, config: &ViewConfig) {
        let keep = self.view.clone();
        self.view = ViewOptions {
            show_axes: keep.show_axes,
            show_path: keep.show_path,
            show_trail: keep.show_trail,
            show_thrust: keep.show_thrust,
            show_drag: keep.show_drag,
            show_measured: keep.show_measured,
            ..ViewOptions::from_config(config)
        };
    }

    /// The `[view]` to save: the view as shown (none when all default).
    pub(super) fn view_section(&self) -> Option<ViewSection> {
        let mut view = ViewConfig::default();
        self.view.store(&mut view);
        view.section()
    }
}
