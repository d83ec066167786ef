//! What the view shows besides the state ([`ViewOptions`], SPEC §10's
//! `[view]` among them) and the sizes the cues are drawn at.

use crate::physics::scenario::ViewConfig;
use glam::Vec3;

/// What the view shows besides the state.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewOptions {
    /// The vehicle's body axes b1, b2, b3.
    pub show_axes: bool,
    pub show_path: bool,
    pub show_trail: bool,
    pub show_thrust: bool,
    /// Arrows of the drag force on each link (SPEC §6), [`DRAG_ARROW_SCALE`].
    pub show_drag: bool,
    /// Shadows on the ground and the vehicle's drop line with its height
    /// (SPEC §10 `shadows`).
    pub shadows: bool,
    /// The vehicle drawn this many times its true size (SPEC §10
    /// `vehicle_scale`, [`VEHICLE_ARM`] at 1); the frame says so.
    pub vehicle_scale: f32,
    /// The e1, e2, up gizmo in the view's corner (SPEC §10 `axes`).
    pub gizmo: bool,
    /// A scale bar in metres on the ground (SPEC §10 `scale_bar`).
    pub scale_bar: bool,
    /// With `[sensors]` (SPEC §9): the chain as the controller measured it,
    /// beside the true one.
    pub show_measured: bool,
}

/// The colour of the measured chain ([`ViewOptions::show_measured`]).
pub const MEASURED_COLOR: [f32; 4] = [0.95, 0.3, 0.9, 0.9];

/// Length of a drag arrow per newton, in tether lengths: a link of 1 m in
/// an 8 m/s crosswind (0.19 N) gets an arrow of a tenth of the tether.
pub const DRAG_ARROW_SCALE: f32 = 0.5;

/// The quadrotor's true arm length, m (centre to rotor axis; SPEC §9's
/// `arm` of a 0.755 kg vehicle), what `vehicle_scale = 1` draws.
pub const VEHICLE_ARM: f32 = 0.17;

impl Default for ViewOptions {
    fn default() -> Self {
        Self::from_config(&ViewConfig::default())
    }
}

impl ViewOptions {
    /// The options a scenario's `[view]` asks for, with the path, the trail
    /// and the thrust shown.
    pub fn from_config(c: &ViewConfig) -> Self {
        Self {
            show_axes: false,
            show_path: true,
            show_trail: true,
            show_thrust: true,
            show_drag: false,
            shadows: c.shadows,
            vehicle_scale: c.vehicle_scale as f32,
            gizmo: c.axes,
            scale_bar: c.scale_bar,
            show_measured: false,
        }
    }

    /// Nothing but the state: no path, trail, arrows, shadows, gizmo or
    /// scale bar, the vehicle at true size (tests that count pixels).
    pub fn bare() -> Self {
        Self {
            show_path: false,
            show_trail: false,
            show_thrust: false,
            shadows: false,
            gizmo: false,
            scale_bar: false,
            ..Self::default()
        }
    }

    /// Writes the options that `[view]` holds back into `c` (a saved scenario).
    pub fn store(&self, c: &mut ViewConfig) {
        c.shadows = self.shadows;
        c.vehicle_scale = f64::from(self.vehicle_scale);
        c.axes = self.gizmo;
        c.scale_bar = self.scale_bar;
    }
}

/// The scale bar's length for a tether of `l` metres: the largest of 1, 2
/// or 5 × 10^k m that is at most 0.3 `l`.
pub fn scale_bar_length(l: f32) -> f32 {
    let target = (0.3 * l).max(1e-6);
    let decade = 10f32.powf(target.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|k| k * decade)
        .find(|len| *len <= target * 1.0001)
        .unwrap_or(decade)
}

/// The scale bar on the ground: from `a` along e1 to `b`, in front of the
/// default camera's view of the anchor, and its label.
pub fn scale_bar(l: f32) -> (Vec3, Vec3, String) {
    let len = scale_bar_length(l);
    let a = Vec3::new(0.25 * l, -0.8 * l, 0.0);
    let label = if len >= 1.0 {
        format!("{len} m")
    } else {
        format!("{} cm", (len * 100.0).round())
    };
    (a, a + Vec3::new(len, 0.0, 0.0), label)
}
