//! The text overlay on rendered frames (time, mode, tension vs T_d), drawn
//! with egui: the same painter the app uses.

use super::scene::Color;

/// Lines of text in the top-left corner.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    pub lines: Vec<(String, Color)>,
}

fn c32(c: Color) -> egui::Color32 {
    egui::Color32::from_rgba_unmultiplied(
        (c[0] * 255.0) as u8,
        (c[1] * 255.0) as u8,
        (c[2] * 255.0) as u8,
        (c[3] * 255.0) as u8,
    )
}

/// Paints the overlay into `ui` (a full-screen egui pass).
pub fn paint(ui: &mut egui::Ui, overlay: &Overlay) {
    if overlay.lines.is_empty() {
        return;
    }
    egui::Area::new(egui::Id::unique("tetherquad-overlay"))
        .fixed_pos(egui::pos2(8.0, 8.0))
        // No fade-in: a frame must not depend on the ones before it.
        .fade_in(false)
        .show(ui.ctx(), |ui| {
            egui::Frame::new()
                .fill(egui::Color32::from_black_alpha(150))
                .corner_radius(4.0)
                .inner_margin(6.0)
                .show(ui, |ui| {
                    for (text, color) in &overlay.lines {
                        ui.label(
                            egui::RichText::new(text)
                                .monospace()
                                .size(12.0)
                                .color(c32(*color)),
                        );
                    }
                });
        });
}
