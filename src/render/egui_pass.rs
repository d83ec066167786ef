//! Drawing egui's output onto a resolved, single-sample target: the one
//! way both the offscreen frames and the window paint egui.

/// A target to paint on, with its size in pixels.
pub struct Target<'a> {
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
    pub view: &'a wgpu::TextureView,
    pub size: [u32; 2],
}

/// Uploads only the texture deltas of `out` (a layout pass whose shapes are
/// not drawn) and clears them.
pub fn apply_textures(
    t: &Target<'_>,
    renderer: &mut egui_wgpu::Renderer,
    out: &mut egui::FullOutput,
) {
    for (id, deltas) in &out.textures_delta.set {
        for delta in deltas {
            renderer.update_texture(t.device, t.queue, *id, delta);
        }
    }
    for id in &out.textures_delta.free {
        renderer.free_texture(id);
    }
    // Cleared: egui's debug builds panic on dropped, unapplied deltas.
    out.textures_delta.clear();
}

/// Uploads the textures egui added or changed this frame.
pub fn upload_textures(
    t: &Target<'_>,
    renderer: &mut egui_wgpu::Renderer,
    delta: &egui::TexturesDelta,
) {
    for (id, deltas) in &delta.set {
        for d in deltas {
            renderer.update_texture(t.device, t.queue, *id, d);
        }
    }
}

/// Frees the textures egui let go of this frame (after the frame's last
/// draw that could use them is recorded).
pub fn free_textures(renderer: &mut egui_wgpu::Renderer, mut delta: egui::TexturesDelta) {
    for id in &delta.free {
        renderer.free_texture(id);
    }
    // Cleared: egui's debug builds panic on dropped, unapplied deltas.
    delta.clear();
}

/// Tessellates `shapes` and records a pass that draws them over what the
/// target holds. Returns the command buffers egui needs submitted with
/// (before) the encoder's. egui's vertex buffers are written once per call
/// and read when the queue runs: a second call must come after the first
/// one's commands are submitted.
pub fn draw(
    t: &Target<'_>,
    renderer: &mut egui_wgpu::Renderer,
    ctx: &egui::Context,
    encoder: &mut wgpu::CommandEncoder,
    shapes: Vec<egui::epaint::ClippedShape>,
    pixels_per_point: f32,
) -> Vec<wgpu::CommandBuffer> {
    let prims = ctx.tessellate(shapes, pixels_per_point);
    let screen = egui_wgpu::ScreenDescriptor {
        size_in_pixels: t.size,
        pixels_per_point,
    };
    let extra = renderer.update_buffers(t.device, t.queue, encoder, &prims, &screen);
    {
        let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: t.view,
                resolve_target: None,
                depth_slice: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        renderer.render(&mut pass.forget_lifetime(), &prims, &screen);
    }
    extra
}

/// Uploads `out`'s textures, tessellates its shapes and records a pass that
/// draws them over what the target holds. Returns the command buffers egui
/// needs submitted with (before) the encoder's.
pub fn paint(
    t: &Target<'_>,
    renderer: &mut egui_wgpu::Renderer,
    ctx: &egui::Context,
    encoder: &mut wgpu::CommandEncoder,
    mut out: egui::FullOutput,
) -> Vec<wgpu::CommandBuffer> {
    let delta = std::mem::take(&mut out.textures_delta);
    upload_textures(t, renderer, &delta);
    let extra = draw(
        t,
        renderer,
        ctx,
        encoder,
        std::mem::take(&mut out.shapes),
        out.pixels_per_point,
    );
    free_textures(renderer, delta);
    extra
}

/// egui's options for this adapter: dithering (noise against banding in
/// gradients, which the panel hardly has) costs a tenth of the frame on a
/// software rasterizer, so it is off there.
pub fn renderer_options(software: bool) -> egui_wgpu::RendererOptions {
    egui_wgpu::RendererOptions {
        dithering: !software,
        ..Default::default()
    }
}
