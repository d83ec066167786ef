//! The text overlay on rendered frames (time, mode, tension vs T_d), drawn
//! with egui: the same painter the app uses.

use super::scene::Color;

/// Lines of text in the top-left corner, and a colour bar at the right.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    pub lines: Vec<(String, Color)>,
    pub bar: Option<ColorBar>,
}

/// A vertical colour bar (a legend): `colors` fill equal bands from the
/// bottom (the low end) to the top, each band one colour (the caller
/// samples its map at the band's middle, so the bar shows the map itself,
/// not an interpolation of it); `labels` sit at fractions of the height
/// from the bottom.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ColorBar {
    pub title: String,
    pub colors: Vec<Color>,
    pub labels: Vec<(f32, String)>,
}

/// The bar's size and place in the view, points: `BAR_MARGIN` from the
/// view's right edge, `BAR_TOP` below its top.
pub const BAR_WIDTH: f32 = 14.0;
pub const BAR_HEIGHT: f32 = 160.0;
pub const BAR_MARGIN: f32 = 16.0;
pub const BAR_TOP: f32 = 30.0;

/// The bar's rectangle in a view of rectangle `view` (points).
pub fn bar_rect(view: egui::Rect) -> egui::Rect {
    egui::Rect::from_min_size(
        egui::pos2(view.max.x - BAR_MARGIN - BAR_WIDTH, view.min.y + BAR_TOP),
        egui::vec2(BAR_WIDTH, BAR_HEIGHT),
    )
}

/// Paints `bar` into the view `view` with `painter`: the bands, a frame,
/// the labels to the left of the bar and the title above it.
pub fn paint_bar(painter: &egui::Painter, view: egui::Rect, bar: &ColorBar) {
    let r = bar_rect(view);
    let n = bar.colors.len().max(1) as f32;
    let band = r.height() / n;
    painter.rect_filled(r.expand(3.0), 3.0, egui::Color32::from_black_alpha(150));
    for (k, c) in bar.colors.iter().enumerate() {
        let y1 = r.max.y - k as f32 * band;
        let rect =
            egui::Rect::from_min_max(egui::pos2(r.min.x, y1 - band), egui::pos2(r.max.x, y1));
        painter.rect_filled(rect, 0.0, c32(*c));
    }
    let font = egui::FontId::monospace(11.0);
    let white = egui::Color32::from_gray(235);
    for (f, text) in &bar.labels {
        let y = r.max.y - f * r.height();
        painter.line_segment(
            [egui::pos2(r.min.x - 4.0, y), egui::pos2(r.min.x, y)],
            egui::Stroke::new(1.0, white),
        );
        painter.text(
            egui::pos2(r.min.x - 6.0, y),
            egui::Align2::RIGHT_CENTER,
            text,
            font.clone(),
            white,
        );
    }
    painter.text(
        egui::pos2(r.max.x, r.min.y - 6.0),
        egui::Align2::RIGHT_BOTTOM,
        &bar.title,
        font,
        white,
    );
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
    if let Some(bar) = &overlay.bar {
        let painter = ui.ctx().layer_painter(egui::LayerId::new(
            egui::Order::Foreground,
            egui::Id::unique("tetherquad-bar"),
        ));
        paint_bar(&painter, ui.ctx().content_rect(), bar);
    }
    paint_lines(ui.ctx(), egui::pos2(8.0, 8.0), &overlay.lines);
}

/// The overlay's lines in a dark box with its top-left corner at `at`
/// (points), above everything, taking no input (the window paints them
/// over its 3D view, `render` over the frame).
pub fn paint_lines(ctx: &egui::Context, at: egui::Pos2, lines: &[(String, Color)]) {
    if lines.is_empty() {
        return;
    }
    egui::Area::new(egui::Id::unique("tetherquad-overlay"))
        .fixed_pos(at)
        .interactable(false)
        .order(egui::Order::Foreground)
        // No fade-in: a frame must not depend on the ones before it.
        .fade_in(false)
        .show(ctx, |ui| {
            egui::Frame::new()
                .fill(egui::Color32::from_black_alpha(150))
                .corner_radius(4.0)
                .inner_margin(6.0)
                .show(ui, |ui| {
                    for (text, color) in lines {
                        ui.add(
                            egui::Label::new(
                                egui::RichText::new(text)
                                    .monospace()
                                    .size(12.0)
                                    .color(c32(*color)),
                            )
                            .extend(),
                        );
                    }
                });
        });
}
