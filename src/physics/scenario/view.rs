//! `[view]` (SPEC §10): what the picture shows besides the state. Not
//! physics, but a scenario's: the window, `render`, the recordings and
//! `plot --panels snapshots` all take it from the file.

use super::{ScenarioError, err};
use serde::{Deserialize, Serialize};

/// `[view]` as written in the file: every key optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shadows: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle_scale: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axes: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_bar: Option<bool>,
}

/// `[view]` resolved: the defaults filled in, the scale checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewConfig {
    /// Shadows on the ground and the vehicle's drop line.
    pub shadows: bool,
    /// The vehicle drawn this many times its true size, in
    /// [`ViewConfig::SCALE_RANGE`].
    pub vehicle_scale: f64,
    /// The e1, e2, up gizmo in a corner.
    pub axes: bool,
    /// A scale bar in metres on the ground.
    pub scale_bar: bool,
}

impl Default for ViewConfig {
    fn default() -> Self {
        Self {
            shadows: true,
            vehicle_scale: 1.0,
            axes: true,
            scale_bar: true,
        }
    }
}

impl ViewConfig {
    /// The vehicle's scale: true size up to 50× (a 0.17 m arm under a
    /// 100 m tether is still a dot at 10×).
    pub const SCALE_RANGE: std::ops::RangeInclusive<f64> = 1.0..=50.0;

    /// The section to write for this view: `None` when every key has its
    /// default (a saved file without `[view]` reads back the same).
    pub fn section(&self) -> Option<ViewSection> {
        let d = Self::default();
        (*self != d).then(|| ViewSection {
            shadows: (self.shadows != d.shadows).then_some(self.shadows),
            vehicle_scale: (self.vehicle_scale != d.vehicle_scale).then_some(self.vehicle_scale),
            axes: (self.axes != d.axes).then_some(self.axes),
            scale_bar: (self.scale_bar != d.scale_bar).then_some(self.scale_bar),
        })
    }
}

/// Validates `[view]`.
pub(super) fn view(v: Option<&ViewSection>) -> Result<ViewConfig, ScenarioError> {
    let d = ViewConfig::default();
    let Some(v) = v else {
        return Ok(d);
    };
    let vehicle_scale = match v.vehicle_scale {
        None => d.vehicle_scale,
        Some(s) if ViewConfig::SCALE_RANGE.contains(&s) => s,
        Some(s) => {
            return err(
                "[view] vehicle_scale",
                format!(
                    "must be in [{}, {}] (1 = true size), got {s}",
                    ViewConfig::SCALE_RANGE.start(),
                    ViewConfig::SCALE_RANGE.end()
                ),
            );
        }
    };
    Ok(ViewConfig {
        shadows: v.shadows.unwrap_or(d.shadows),
        vehicle_scale,
        axes: v.axes.unwrap_or(d.axes),
        scale_bar: v.scale_bar.unwrap_or(d.scale_bar),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_ranges_and_the_section_written_back() {
        assert_eq!(view(None).unwrap(), ViewConfig::default());
        let s = ViewSection {
            shadows: Some(false),
            vehicle_scale: Some(3.0),
            ..Default::default()
        };
        let c = view(Some(&s)).unwrap();
        assert_eq!(
            (c.shadows, c.vehicle_scale, c.axes, c.scale_bar),
            (false, 3.0, true, true)
        );
        // Only what differs from the defaults is written.
        assert_eq!(c.section(), Some(s));
        assert_eq!(ViewConfig::default().section(), None);
        for bad in [0.5, 50.5, f64::NAN, f64::INFINITY] {
            let s = ViewSection {
                vehicle_scale: Some(bad),
                ..Default::default()
            };
            let e = view(Some(&s)).unwrap_err();
            assert_eq!(e.key, "[view] vehicle_scale");
            assert!(e.reason.contains("[1, 50]"), "{}", e.reason);
        }
        for ok in [1.0, 50.0] {
            let s = ViewSection {
                vehicle_scale: Some(ok),
                ..Default::default()
            };
            assert_eq!(view(Some(&s)).unwrap().vehicle_scale, ok);
        }
    }
}
