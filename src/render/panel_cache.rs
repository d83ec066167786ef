//! Side panels kept as pixels between their refreshes.
//!
//! On a software rasterizer egui's pixels are what a frame pays for: the
//! five plots (backgrounds, grids, curves, labels) cost lavapipe more than
//! the 3D view and the rest of the UI together. A panel that nobody points
//! at changes only with the data it shows, and 10 times a second (a
//! scope's refresh, [`crate::app::refresh::PANEL_HZ`]) is as often as an
//! eye reads a curve or a number; in the frames between, the
//! panel's last pixels are copied back in place (a copy, not a rasterized
//! draw). The window decides when a panel is due ([`crate::app::refresh`]);
//! this module draws it into its cache, copies it back, and sorts egui's
//! shapes into the panel's own and the rest (which are drawn every frame,
//! over the copy: tooltips, popups, the panels' separators).

use super::egui_pass::{self, Target};
use egui::epaint::ClippedShape;

/// How far (points) a shape's clip rectangle may reach past its panel and
/// still be the panel's: rounding noise only (egui clips a panel's contents
/// to its rectangle).
const CLIP_SLACK: f32 = 1e-3;

/// A side panel as laid out: its rectangle (points), which the copy
/// covers, and the clip rectangle of its contents, which tells its shapes
/// from the others (egui's may reach a point past the rectangle, over the
/// margin of the panel's separator line).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PanelRect {
    pub rect: egui::Rect,
    pub clip: egui::Rect,
}

/// One side panel's pixels, as last drawn.
#[derive(Default)]
pub struct PanelCache {
    /// A texture of the frame's size and format that holds the panel's
    /// pixels in the panel's rectangle.
    texture: Option<wgpu::Texture>,
    size: [u32; 2],
    format: Option<wgpu::TextureFormat>,
    /// The panel's rectangle in whole pixels, `[x, y, w, h]`.
    pixels: Option<[u32; 4]>,
    /// The panel as laid out and the scale it was drawn at.
    rect: Option<(PanelRect, f32)>,
}

impl PanelCache {
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether the cache holds the panel `rect` (at `ppp`) for a frame of
    /// `size` pixels: if not, the panel must be drawn this frame.
    pub fn holds(&self, rect: PanelRect, ppp: f32, size: [u32; 2]) -> bool {
        self.texture.is_some() && self.size == size && self.rect == Some((rect, ppp))
    }

    /// Forgets the pixels (a new surface, a resize).
    pub fn invalidate(&mut self) {
        self.rect = None;
        self.pixels = None;
    }

    /// Draws `shapes` (the panel's own, from [`split`]) over `clear` into
    /// the cache, for the panel `rect` of a frame described by `t`
    /// (`format`: the frame's). Submits its own commands: egui's vertex
    /// buffers hold one draw at a time, and the frame's own egui pass comes
    /// after.
    #[allow(clippy::too_many_arguments)]
    pub fn refresh(
        &mut self,
        t: &Target<'_>,
        format: wgpu::TextureFormat,
        renderer: &mut egui_wgpu::Renderer,
        ctx: &egui::Context,
        shapes: Vec<ClippedShape>,
        rect: PanelRect,
        ppp: f32,
        clear: wgpu::Color,
    ) {
        if self.size != t.size || self.format != Some(format) || self.texture.is_none() {
            self.texture = Some(t.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("panel cache"),
                size: wgpu::Extent3d {
                    width: t.size[0].max(1),
                    height: t.size[1].max(1),
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            }));
            self.size = t.size;
            self.format = Some(format);
        }
        let Some(texture) = &self.texture else {
            return;
        };
        let view = texture.create_view(&Default::default());
        let mut encoder = t.device.create_command_encoder(&Default::default());
        {
            // The panel has no fill of its own: it sits on the frame's clear
            // colour, as it does when drawn straight onto the frame.
            let _clear = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("panel cache clear"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(clear),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
        }
        let target = Target {
            device: t.device,
            queue: t.queue,
            view: &view,
            size: t.size,
        };
        let mut cmds = egui_pass::draw(&target, renderer, ctx, &mut encoder, shapes, ppp);
        cmds.push(encoder.finish());
        t.queue.submit(cmds);
        self.pixels = pixel_rect(rect.rect, ppp, t.size);
        self.rect = Some((rect, ppp));
    }

    /// Records the copy of the cached panel into `frame` (a texture of the
    /// cache's size, with `COPY_DST`), to be drawn over by the frame's
    /// other egui shapes. False (nothing recorded) when the cache holds no
    /// panel of this frame's size.
    pub fn composite(&self, encoder: &mut wgpu::CommandEncoder, frame: &wgpu::Texture) -> bool {
        let (Some(texture), Some([x, y, w, h])) = (&self.texture, self.pixels) else {
            return false;
        };
        if [frame.width(), frame.height()] != self.size {
            return false;
        }
        let at = |texture| wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d { x, y, z: 0 },
            aspect: wgpu::TextureAspect::All,
        };
        encoder.copy_texture_to_texture(
            at(texture),
            at(frame),
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        true
    }
}

/// One side panel in a frame: its cache, its rectangles as laid out this
/// frame, and whether its shapes are drawn (into the cache, then copied) or
/// dropped (its cached pixels stand for them).
pub struct FramePanel<'a> {
    pub cache: &'a mut PanelCache,
    pub rect: PanelRect,
    pub draw: bool,
}

/// Paints egui's frame `out` onto `frame`, the texture behind `t` (with
/// `COPY_DST`), over what `encoder` already drew there: each panel's shapes
/// are taken out of the frame's and drawn into its cache (or dropped, for
/// a panel not drawn this frame), every cached panel is copied in, and the
/// other shapes are drawn over the copies. `clear` is the frame's
/// background under the panels. Returns the command buffers to submit
/// before the encoder's. The same pixels as [`egui_pass::paint`] where the
/// panels' shapes only cover their own rectangles (tested).
#[allow(clippy::too_many_arguments)]
pub fn paint_with_panels(
    t: &Target<'_>,
    frame: &wgpu::Texture,
    renderer: &mut egui_wgpu::Renderer,
    ctx: &egui::Context,
    encoder: &mut wgpu::CommandEncoder,
    mut out: egui::FullOutput,
    panels: &mut [FramePanel<'_>],
    clear: wgpu::Color,
) -> Vec<wgpu::CommandBuffer> {
    let ppp = out.pixels_per_point;
    let delta = std::mem::take(&mut out.textures_delta);
    egui_pass::upload_textures(t, renderer, &delta);
    let mut rest = std::mem::take(&mut out.shapes);
    for p in panels.iter_mut() {
        let (own, others) = split(rest, p.rect.clip);
        rest = others;
        if p.draw {
            p.cache
                .refresh(t, frame.format(), renderer, ctx, own, p.rect, ppp, clear);
        }
        p.cache.composite(encoder, frame);
    }
    let extra = egui_pass::draw(t, renderer, ctx, encoder, rest, ppp);
    egui_pass::free_textures(renderer, delta);
    extra
}

/// The panel `rect` (points, at `ppp` pixels per point) in whole pixels
/// `[x, y, w, h]` of a frame of `size`, inside the frame: edges rounded to
/// the nearest pixel, as egui rounds the scissor rectangle of the shapes
/// clipped to the panel and the window rounds the 3D view's viewport (so
/// the copy neither misses a pixel of the panel nor covers one of the
/// view). `None` if nothing of it is inside.
pub fn pixel_rect(rect: egui::Rect, ppp: f32, size: [u32; 2]) -> Option<[u32; 4]> {
    let clamp = |v: f32, hi: u32| (v.max(0.0) as u32).min(hi);
    let x0 = clamp((rect.min.x * ppp).round(), size[0]);
    let y0 = clamp((rect.min.y * ppp).round(), size[1]);
    let x1 = clamp((rect.max.x * ppp).round(), size[0]);
    let y1 = clamp((rect.max.y * ppp).round(), size[1]);
    (x1 > x0 && y1 > y0).then_some([x0, y0, x1 - x0, y1 - y0])
}

/// Sorts egui's shapes, in paint order, into those clipped to a panel's
/// `clip` rectangle (its own) and the rest. A shape of another layer that happens to
/// be clipped inside the panel (none of ours is) would be cached with it
/// until the next refresh.
pub fn split(
    shapes: Vec<ClippedShape>,
    clip: egui::Rect,
) -> (Vec<ClippedShape>, Vec<ClippedShape>) {
    let within = clip.expand(CLIP_SLACK);
    shapes
        .into_iter()
        .partition(|s| within.contains_rect(s.clip_rect))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_rect_rounds_the_edges_as_egui_scissors_inside_the_frame() {
        let r = egui::Rect::from_min_max(egui::pos2(10.2, 0.0), egui::pos2(20.0, 30.6));
        assert_eq!(pixel_rect(r, 1.0, [100, 100]), Some([10, 0, 10, 31]));
        assert_eq!(pixel_rect(r, 2.0, [100, 100]), Some([20, 0, 20, 61]));
        assert_eq!(pixel_rect(r, 1.25, [100, 100]), Some([13, 0, 12, 38]));
        assert_eq!(pixel_rect(r, 2.0, [30, 50]), Some([20, 0, 10, 50]));
        let off = egui::Rect::from_min_max(egui::pos2(200.0, 0.0), egui::pos2(220.0, 10.0));
        assert_eq!(pixel_rect(off, 1.0, [100, 100]), None);
    }

    #[test]
    fn split_keeps_paint_order_and_takes_only_shapes_clipped_inside() {
        let panel = egui::Rect::from_min_max(egui::pos2(100.0, 0.0), egui::pos2(200.0, 100.0));
        let shape = |clip: egui::Rect, x: f32| {
            ClippedShape::new(
                clip,
                egui::Shape::circle_filled(egui::pos2(x, 5.0), 1.0, egui::Color32::RED),
            )
        };
        let inner = egui::Rect::from_min_max(egui::pos2(110.0, 10.0), egui::pos2(190.0, 90.0));
        let screen = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(300.0, 100.0));
        let edge = panel.expand(1e-4);
        let shapes = vec![
            shape(inner, 1.0),
            shape(screen, 2.0),
            shape(panel, 3.0),
            shape(edge, 4.0),
            shape(panel.expand(2.0), 5.0),
        ];
        let (own, rest) = split(shapes, panel);
        let xs = |v: &[ClippedShape]| -> Vec<f32> {
            v.iter()
                .map(|s| s.shape.visual_bounding_rect().center().x)
                .collect()
        };
        assert_eq!(xs(&own), vec![1.0, 3.0, 4.0]);
        assert_eq!(xs(&rest), vec![2.0, 5.0]);
    }
}
