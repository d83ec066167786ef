//! The overlay on rendered frames, drawn with egui (the same painter the
//! app uses, so its lines are anti-aliased on any adapter): text in the
//! top-left corner (time, mode, tension vs T_d), a colour bar at the right,
//! labels pinned to points of the scene, and an axes gizmo in the
//! bottom-left corner.

use super::scene::{Camera, Color};
use glam::{Vec2, Vec3};

/// What is drawn over a frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    pub lines: Vec<(String, Color)>,
    pub bar: Option<ColorBar>,
    /// Labels at points of the scene (projected with `camera`).
    pub marks: Vec<Mark>,
    /// The axes gizmo (drawn with `camera`'s orientation).
    pub gizmo: Option<Gizmo>,
    /// The camera the frame is seen with: needed by `marks` and `gizmo`.
    pub camera: Option<Camera>,
}

impl Overlay {
    /// Whether there is anything to paint.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
            && self.bar.is_none()
            && (self.camera.is_none() || (self.marks.is_empty() && self.gizmo.is_none()))
    }
}

/// A label at a point of the scene, drawn just right of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    pub at: Vec3,
    pub text: String,
    pub color: Color,
}

/// Three world directions drawn as arrows from one point, as the camera
/// sees them (orthographically: a direction along the line of sight is a
/// dot), each with its label.
#[derive(Clone, Debug, PartialEq)]
pub struct Gizmo {
    pub axes: [(Vec3, &'static str, Color); 3],
}

impl Gizmo {
    /// e1 (red), e2 (green) and `up` (blue).
    pub fn world(up: Vec3) -> Self {
        Self {
            axes: [
                (Vec3::X, "e1", [0.95, 0.3, 0.25, 1.0]),
                (Vec3::Y, "e2", [0.35, 0.85, 0.35, 1.0]),
                (up, "up", [0.4, 0.6, 1.0, 1.0]),
            ],
        }
    }

    /// Where the gizmo sits in a view of rectangle `view`, and its arrows'
    /// length: points.
    pub fn place(view: egui::Rect) -> (egui::Pos2, f32) {
        (
            egui::pos2(view.min.x + GIZMO_MARGIN, view.max.y - GIZMO_MARGIN),
            GIZMO_LENGTH,
        )
    }

    /// The arrows' tips relative to the centre (points, y down) and their
    /// depth towards the camera, for `camera`.
    pub fn tips(&self, camera: &Camera) -> [(egui::Vec2, f32); 3] {
        let view = camera.view();
        self.axes.map(|(d, _, _)| {
            let c = view.transform_vector3(d.normalize_or_zero());
            (egui::vec2(c.x, -c.y) * GIZMO_LENGTH, c.z)
        })
    }
}

/// The gizmo's centre is this far from the view's left and bottom edges,
/// and its arrows this long, points.
pub const GIZMO_MARGIN: f32 = 46.0;
pub const GIZMO_LENGTH: f32 = 30.0;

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
    let ctx = ui.ctx().clone();
    let painter = ctx.layer_painter(egui::LayerId::new(
        egui::Order::Foreground,
        egui::Id::unique("tetherquad-overlay-shapes"),
    ));
    paint_in(&ctx, &painter, ctx.content_rect(), overlay);
}

/// Paints the overlay over the view of rectangle `view` (points): its
/// shapes with `painter`, its text lines in an area of their own.
pub fn paint_in(ctx: &egui::Context, painter: &egui::Painter, view: egui::Rect, overlay: &Overlay) {
    if let Some(bar) = &overlay.bar {
        paint_bar(painter, view, bar);
    }
    if let Some(camera) = &overlay.camera {
        paint_marks(painter, view, camera, &overlay.marks);
        if let Some(g) = &overlay.gizmo {
            paint_gizmo(painter, view, camera, g);
        }
    }
    paint_lines(ctx, view.min + egui::vec2(8.0, 8.0), &overlay.lines);
}

/// The labels of `marks`, each just right of where `camera` puts its point
/// in `view`; those behind the camera or outside the view are left out.
pub fn paint_marks(painter: &egui::Painter, view: egui::Rect, camera: &Camera, marks: &[Mark]) {
    let font = egui::FontId::monospace(11.0);
    let size = Vec2::new(view.width(), view.height());
    for m in marks {
        let Some(p) = camera.project(m.at, size) else {
            continue;
        };
        let at = view.min + egui::vec2(p.x, p.y);
        if !view.contains(at) {
            continue;
        }
        let pos = at + egui::vec2(6.0, 0.0);
        painter.text(
            pos + egui::vec2(1.0, 1.0),
            egui::Align2::LEFT_CENTER,
            &m.text,
            font.clone(),
            egui::Color32::from_black_alpha(200),
        );
        painter.text(
            pos,
            egui::Align2::LEFT_CENTER,
            &m.text,
            font.clone(),
            c32(m.color),
        );
    }
}

/// The axes gizmo in the bottom-left corner of `view`: a dark disc, the
/// arrows drawn from the farthest to the nearest, their labels at the tips.
pub fn paint_gizmo(painter: &egui::Painter, view: egui::Rect, camera: &Camera, g: &Gizmo) {
    let (c, len) = Gizmo::place(view);
    painter.circle_filled(c, len + 12.0, egui::Color32::from_black_alpha(110));
    let tips = g.tips(camera);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| tips[a].1.total_cmp(&tips[b].1));
    let font = egui::FontId::monospace(11.0);
    for k in order {
        let (tip, _) = tips[k];
        let (_, label, color) = g.axes[k];
        let color = c32(color);
        let end = c + tip;
        painter.line_segment([c, end], egui::Stroke::new(2.5, color));
        let l = tip.length();
        if l > 3.0 {
            let d = tip / l;
            let n = egui::vec2(-d.y, d.x);
            let head = vec![end + d * 5.0, end + n * 4.0, end - n * 4.0];
            painter.add(egui::Shape::convex_polygon(head, color, egui::Stroke::NONE));
        } else {
            painter.circle_filled(c, 3.5, color);
        }
        let at = if l > 0.2 * len {
            end + tip / l * 11.0
        } else {
            c + egui::vec2(9.0, -9.0)
        };
        painter.text(at, egui::Align2::CENTER_CENTER, label, font.clone(), color);
    }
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
