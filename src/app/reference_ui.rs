//! The panel's "Reference" section (SPEC §9, beyond the paper): the own
//! reference's waypoints, a Shift+click in the 3D view adding one, and
//! clearing it. Every edit goes into the scenario file being edited (so
//! "save scenario" keeps it), is validated like a loaded file, and reaches
//! the physics as [`Command::SetReference`].

use super::panel::button;
use super::panel::{Action, Panel};
use super::physics_thread::Command;
use crate::physics::scenario::{ReferenceSection, Scenario};
use crate::physics::so3::V3;

/// Seconds from the last waypoint (or from now) to a clicked one.
pub const WAYPOINT_STEP: f64 = 4.0;

/// A Shift+click's waypoint `w` (see [`super::view_input::ViewResponse`])
/// into the panel's reference, starting where the law aims now, and the
/// view shown with it; returns the actions that apply it.
pub fn add_clicked_waypoint(
    panel: &mut Panel,
    view: &mut crate::view::ScenarioView,
    s: &super::physics_thread::Snapshot,
    w: V3,
) -> Vec<Action> {
    let start = match s.sample.control.q_d {
        Some(q) => q,
        None => s
            .sample
            .control
            .x_d
            .map_or(s.sample.x, |x| x - s.sample.anchor),
    };
    let added = panel.add_waypoint(w, start, s.sample.t);
    for a in &added {
        if let Action::Physics(Command::SetReference(r)) = a {
            view.reference = r.clone();
            view.follow(&s.controller, s.flexible_reference.as_ref());
        }
    }
    added
}

impl Panel {
    /// Adds the waypoint `p` (relative to the ground station; a direction
    /// for the taut law, a position for the flexible law) `WAYPOINT_STEP`
    /// after the last one, or after `now`. Without waypoints yet the path
    /// starts from `start` (the law's target now) at `now`. Returns the
    /// actions that apply it, or says why not in the panel's message.
    pub fn add_waypoint(&mut self, p: V3, start: V3, now: f64) -> Vec<Action> {
        let mut out = Vec::new();
        let r = self
            .file
            .reference
            .get_or_insert_with(ReferenceSection::default);
        if r.kind.as_deref() == Some("csv") {
            self.message = Some((
                "the reference is a CSV file: waypoints are not added to it".into(),
                true,
            ));
            return out;
        }
        r.kind = Some("waypoints".into());
        let points = r.points.get_or_insert_with(Vec::new);
        if points.is_empty() {
            points.push([now, start.x, start.y, start.z]);
        }
        let last = points.last().map_or(now, |w| w[0]);
        points.push([last.max(now) + WAYPOINT_STEP, p.x, p.y, p.z]);
        self.apply_reference(&mut out);
        out
    }

    /// Validates the edited file and sends its reference to the physics.
    pub(super) fn apply_reference(&mut self, out: &mut Vec<Action>) {
        match Scenario::from_file(self.file.clone()) {
            Ok(s) => {
                self.message = None;
                out.push(Action::Physics(Command::SetReference(s.reference)));
            }
            Err(e) => self.message = Some((format!("reference not applied: {e}"), true)),
        }
    }

    pub(super) fn reference_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Action>) {
        let r = self.file.reference.as_ref();
        let points = r.and_then(|r| r.points.as_ref()).map_or(0, Vec::len);
        let text = match r.and_then(|r| r.kind.as_deref()) {
            Some("csv") => format!(
                "a CSV trajectory: {}",
                r.and_then(|r| r.file.clone()).unwrap_or_default()
            ),
            _ if points > 0 => format!("{points} waypoints (beyond the paper)"),
            _ => "the mode's own reference (the paper's)".into(),
        };
        ui.label(text);
        ui.label(
            egui::RichText::new(format!(
                "Shift+click in the view adds a waypoint {WAYPOINT_STEP} s after the last: a direction on the tether's reach (taut), a point at the vehicle's height (flexible, tracked until its switch_time)."
            ))
            .small(),
        );
        if self.file.reference.is_some() && button(ui, "clear the reference").clicked() {
            self.file.reference = None;
            self.apply_reference(out);
        }
    }
}
