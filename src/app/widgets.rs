//! The panel's widgets: number fields that apply on Enter or focus loss,
//! every control with its tooltip ([`super::help::tip`]), and numbers of a
//! bounded width for the status block.

use super::help;

/// A number for the status block in a bounded width: `digits` decimals
/// within 1e-3 ≤ |v| < 1e5 (and 0), three significant digits with an
/// exponent outside, so that a diverged value never widens the panel.
pub fn bounded(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a == 0.0 || (1e-3..1e5).contains(&a) {
        format!("{v:.digits$}")
    } else {
        format!("{v:.2e}")
    }
}

/// A slider whose typed value applies on Enter or when the field loses
/// focus, not on every keystroke (typing "20" into the links must not run
/// n = 2 first), and whose label's tooltip ([`help::tip`]) comes with it.
pub fn number_slider<'a, N: egui::emath::Numeric>(
    value: &'a mut N,
    range: std::ops::RangeInclusive<N>,
) -> NumberSlider<'a> {
    NumberSlider {
        slider: egui::Slider::new(value, range).update_while_editing(false),
        label: None,
    }
}

/// [`number_slider`]'s widget: an [`egui::Slider`] and its label.
pub struct NumberSlider<'a> {
    slider: egui::Slider<'a>,
    label: Option<&'static str>,
}

impl NumberSlider<'_> {
    pub fn text(mut self, label: &'static str) -> Self {
        self.slider = self.slider.text(label);
        self.label = Some(label);
        self
    }
    pub fn logarithmic(mut self, on: bool) -> Self {
        self.slider = self.slider.logarithmic(on);
        self
    }
    pub fn clamping(mut self, c: egui::SliderClamping) -> Self {
        self.slider = self.slider.clamping(c);
        self
    }
    pub fn step_by(mut self, step: f64) -> Self {
        self.slider = self.slider.step_by(step);
        self
    }
    pub fn fixed_decimals(mut self, d: usize) -> Self {
        self.slider = self.slider.fixed_decimals(d);
        self
    }
}

impl egui::Widget for NumberSlider<'_> {
    fn ui(self, ui: &mut egui::Ui) -> egui::Response {
        let r = ui.add(self.slider);
        match self.label {
            Some(l) => tipped(r, l),
            None => r,
        }
    }
}

/// A number field that applies on Enter or focus loss ([`number_slider`]).
pub fn number_drag<'a, N: egui::emath::Numeric>(value: &'a mut N) -> egui::DragValue<'a> {
    egui::DragValue::new(value).update_while_editing(false)
}

/// `r` with the tooltip of the control labelled `label` ([`help::tip`]).
pub fn tipped(r: egui::Response, label: &str) -> egui::Response {
    match help::tip(label) {
        Some(t) => r.on_hover_text(t),
        None => r,
    }
}

/// `ui.checkbox` with its tooltip.
pub fn checkbox(ui: &mut egui::Ui, on: &mut bool, label: &str) -> egui::Response {
    let r = ui.checkbox(on, label);
    tipped(r, label)
}

/// `ui.button` with its tooltip.
pub fn button(ui: &mut egui::Ui, label: &str) -> egui::Response {
    let r = ui.button(label);
    tipped(r, label)
}

/// `ui.selectable_label` with its tooltip.
pub fn choice(ui: &mut egui::Ui, selected: bool, label: &str) -> egui::Response {
    let r = ui.selectable_label(selected, label);
    tipped(r, label)
}
