//! When the window draws a side panel anew, and when it shows the panel's
//! last pixels instead ([`crate::render::panel_cache`]).
//!
//! A panel is drawn anew when it is used (the pointer moves or scrolls over
//! it, a drag began in it, a key is typed, a popup is open; a pointer that
//! rests over it changes nothing there), when its cache does not
//! hold it (the first frame, a resize, a moved edge), for a screenshot, and
//! otherwise at
//! [`PANEL_HZ`]: its numbers and curves are then at most 1/10 s old.

use std::time::{Duration, Instant};

/// How often an unused panel is drawn on a software rasterizer: 10 Hz, a
/// scope's refresh. At 15 Hz the panels' redraws took a third of a Fig. 3
/// frame's time on lavapipe and the window fell behind `render`'s PNG rate
/// (issue 21: 58 fps at 15 Hz, 69–78 at 10, against 60 PNGs a second).
pub const PANEL_HZ: f64 = 10.0;

/// What a frame's input says about the panels.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Activity {
    /// Where the pointer is (points), if over the window.
    pub pointer: Option<egui::Pos2>,
    /// The pointer moved, pressed, released or scrolled this frame.
    pub moved: bool,
    /// Where the press began, while a button is held.
    pub press_origin: Option<egui::Pos2>,
    /// A key, text or a paste this frame: a focused field must show it.
    pub typing: bool,
    /// Draw every panel anew: a screenshot frame, or an open popup or
    /// menu (shown only while its panel's UI runs, wherever the pointer is).
    pub forced: bool,
}

impl Activity {
    /// The activity of the frame whose input is `raw`, after a frame whose
    /// input state was `before`: the newest pointer position of the events,
    /// or the last known one.
    pub fn of(raw: &egui::RawInput, before: &egui::InputState) -> Self {
        let mut pointer = before.pointer.latest_pos();
        let mut press_origin = before
            .pointer
            .any_down()
            .then(|| before.pointer.press_origin())
            .flatten();
        let mut typing = false;
        let mut moved = false;
        for e in &raw.events {
            match e {
                egui::Event::PointerMoved(p) => {
                    pointer = Some(*p);
                    moved = true;
                }
                egui::Event::PointerButton { pos, pressed, .. } => {
                    pointer = Some(*pos);
                    moved = true;
                    if *pressed {
                        press_origin = Some(*pos);
                    }
                }
                egui::Event::MouseWheel { .. }
                | egui::Event::Zoom(_)
                | egui::Event::Touch { .. } => {
                    moved = true;
                }
                egui::Event::PointerGone => pointer = None,
                egui::Event::Key { .. }
                | egui::Event::Text(_)
                | egui::Event::Paste(_)
                | egui::Event::Ime(_) => typing = true,
                _ => {}
            }
        }
        Self {
            pointer,
            moved,
            press_origin,
            typing,
            forced: false,
        }
    }
}

/// The refresh schedule of one side panel.
#[derive(Clone, Copy, Debug)]
pub struct Schedule {
    /// `None`: drawn every frame (a hardware adapter, or asked for).
    interval: Option<Duration>,
    last: Option<Instant>,
}

impl Schedule {
    /// Draws an unused panel `hz` times a second; `hz = 0` (or not finite)
    /// draws it every frame.
    pub fn new(hz: f64) -> Self {
        let interval = (hz.is_finite() && hz > 0.0).then(|| Duration::from_secs_f64(1.0 / hz));
        Self {
            interval,
            last: None,
        }
    }

    /// Whether the panel is cached at all.
    pub fn caches(&self) -> bool {
        self.interval.is_some()
    }

    /// Whether the panel whose last rectangle is `rect` must be drawn anew
    /// at `now`, given the frame's `activity` and whether its cache still
    /// `holds` it.
    pub fn due(&self, now: Instant, rect: Option<egui::Rect>, holds: bool, a: &Activity) -> bool {
        let (Some(interval), Some(last), Some(rect)) = (self.interval, self.last, rect) else {
            return true;
        };
        let used = (a.moved && a.pointer.is_some_and(|p| rect.contains(p)))
            || a.press_origin.is_some_and(|p| rect.contains(p));
        !holds || used || a.typing || a.forced || now.duration_since(last) >= interval
    }

    /// The panel was drawn at `now`.
    pub fn drawn(&mut self, now: Instant) {
        self.last = Some(now);
    }
}

/// The rate asked for by `TETHERQUAD_PANEL_HZ` (0: every frame), else
/// [`PANEL_HZ`] on a software adapter and every frame on hardware, where
/// egui's pixels cost next to nothing.
pub fn panel_hz(software: bool, env: Option<&str>) -> Result<f64, String> {
    match env {
        Some(v) => match v.trim().parse::<f64>() {
            Ok(hz) if hz.is_finite() && hz >= 0.0 => Ok(hz),
            _ => Err(format!(
                "TETHERQUAD_PANEL_HZ must be a number of refreshes per second >= 0 (0: every frame), got {v:?}"
            )),
        },
        None if software => Ok(PANEL_HZ),
        None => Ok(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect() -> egui::Rect {
        egui::Rect::from_min_max(egui::pos2(900.0, 0.0), egui::pos2(1280.0, 800.0))
    }

    #[test]
    fn an_unused_panel_is_drawn_at_the_rate_and_a_used_one_every_frame() {
        let t0 = Instant::now();
        let mut s = Schedule::new(15.0);
        let away = Activity {
            pointer: Some(egui::pos2(500.0, 400.0)),
            ..Default::default()
        };
        assert!(s.due(t0, Some(rect()), true, &away), "never drawn yet");
        s.drawn(t0);
        let ms = |k: u64| t0 + Duration::from_millis(k);
        assert!(!s.due(ms(30), Some(rect()), true, &away));
        assert!(!s.due(ms(66), Some(rect()), true, &away));
        assert!(s.due(ms(67), Some(rect()), true, &away), "1/15 s later");
        assert!(s.due(ms(30), None, true, &away), "no rectangle yet");
        assert!(
            s.due(ms(30), Some(rect()), false, &away),
            "the cache lost it"
        );
        let over = Activity {
            pointer: Some(egui::pos2(1000.0, 400.0)),
            moved: true,
            ..Default::default()
        };
        assert!(s.due(ms(1), Some(rect()), true, &over), "pointed at");
        let resting = Activity {
            moved: false,
            ..over
        };
        assert!(
            !s.due(ms(1), Some(rect()), true, &resting),
            "a resting pointer"
        );
        assert!(s.due(ms(67), Some(rect()), true, &resting));
        let moving_elsewhere = Activity {
            moved: true,
            ..away
        };
        assert!(!s.due(ms(1), Some(rect()), true, &moving_elsewhere));
        let dragged_out = Activity {
            pointer: Some(egui::pos2(500.0, 400.0)),
            press_origin: Some(egui::pos2(1000.0, 10.0)),
            ..Default::default()
        };
        assert!(
            s.due(ms(1), Some(rect()), true, &dragged_out),
            "a drag from it"
        );
        for a in [
            Activity {
                typing: true,
                ..away
            },
            Activity {
                forced: true,
                ..away
            },
        ] {
            assert!(s.due(ms(1), Some(rect()), true, &a));
        }
        let every = Schedule::new(0.0);
        assert!(!every.caches());
        assert!(every.due(ms(1), Some(rect()), true, &away));
    }

    #[test]
    fn activity_takes_the_newest_pointer_and_the_press() {
        let before = egui::InputState::default();
        let raw = egui::RawInput {
            events: vec![
                egui::Event::PointerMoved(egui::pos2(1.0, 2.0)),
                egui::Event::PointerButton {
                    pos: egui::pos2(3.0, 4.0),
                    button: egui::PointerButton::Primary,
                    pressed: true,
                    modifiers: Default::default(),
                },
                egui::Event::PointerMoved(egui::pos2(5.0, 6.0)),
            ],
            ..Default::default()
        };
        let a = Activity::of(&raw, &before);
        assert_eq!(a.pointer, Some(egui::pos2(5.0, 6.0)));
        assert_eq!(a.press_origin, Some(egui::pos2(3.0, 4.0)));
        assert!(a.moved && !a.typing);
        let still = Activity::of(&egui::RawInput::default(), &before);
        assert!(!still.moved);
        let typed = egui::RawInput {
            events: vec![egui::Event::Text("k".into()), egui::Event::PointerGone],
            ..Default::default()
        };
        let a = Activity::of(&typed, &before);
        assert!(a.typing);
        assert_eq!(a.pointer, None);
    }

    #[test]
    fn the_rate_defaults_by_adapter_and_bad_values_are_named() {
        assert_eq!(panel_hz(true, None), Ok(PANEL_HZ));
        assert_eq!(panel_hz(false, None), Ok(0.0));
        assert_eq!(panel_hz(true, Some("0")), Ok(0.0));
        assert_eq!(panel_hz(false, Some(" 30 ")), Ok(30.0));
        for bad in ["-1", "fast", "inf", "NaN"] {
            let e = panel_hz(true, Some(bad)).unwrap_err();
            assert!(e.contains("TETHERQUAD_PANEL_HZ") && e.contains(bad), "{e}");
        }
    }
}
