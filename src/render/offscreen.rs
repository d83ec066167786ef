//! Offscreen rendering: no window, no display. Renders a [`Scene`] (and an
//! optional egui overlay) into a texture and reads it back as RGBA8.
//!
//! Pass 1 draws the scene into an MSAA target (4× where the adapter
//! supports it) resolved into the single-sample output; pass 2 draws egui on
//! the resolved image (single-sample: egui inside the MSAA pass is slower on
//! software rasterizers). Readback rows are padded to 256 bytes and the
//! padding stripped.

use super::egui_pass::{self, Target};
use super::gpu::{self, GpuError};
use super::overlay::{self, Overlay};
use super::readback::Readback;
use super::renderer::{SceneRenderer, begin_scene_pass, scene_attachments};
use super::scene::Scene;

/// The output format: non-sRGB (egui's preference); the scene shader encodes.
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Options of an offscreen renderer.
#[derive(Clone, Copy, Debug)]
pub struct OffscreenOptions {
    pub width: u32,
    pub height: u32,
    /// Prefer the software adapter even where hardware exists (tests).
    pub prefer_software: bool,
    /// Multisampling (`Auto`: 4× on hardware, off on software adapters).
    pub msaa: gpu::Msaa,
}

/// An RGBA8 image, rows top to bottom, no padding.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Frame {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }
}

/// A headless renderer with its device, targets and readback buffer.
pub struct Offscreen {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter_info: String,
    scene: SceneRenderer,
    egui_ctx: egui::Context,
    egui: egui_wgpu::Renderer,
    width: u32,
    height: u32,
    samples: u32,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
    msaa_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
    readback: Readback,
    overlay_warm: bool,
}

impl Offscreen {
    pub fn new(opts: OffscreenOptions) -> Result<Self, GpuError> {
        if opts.width == 0 || opts.height == 0 {
            return Err(GpuError::Render(format!(
                "frame size must be positive, got {}x{}",
                opts.width, opts.height
            )));
        }
        let instance = gpu::headless_instance();
        let adapter = gpu::pick_adapter(&instance, opts.prefer_software)?;
        let (device, queue) = gpu::request_device(&adapter)?;
        let max = device.limits().max_texture_dimension_2d;
        if opts.width > max || opts.height > max {
            return Err(GpuError::Render(format!(
                "frame size {}x{} exceeds the adapter's limit of {max}",
                opts.width, opts.height
            )));
        }
        let samples = gpu::msaa_samples(&adapter, FORMAT, opts.msaa);
        let scene = SceneRenderer::new(&device, FORMAT, samples);
        let egui = egui_wgpu::Renderer::new(&device, FORMAT, egui_wgpu::RendererOptions::default());
        let (w, h) = (opts.width, opts.height);
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("target"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let target_view = target.create_view(&Default::default());
        let (msaa_view, depth_view) = scene_attachments(&device, w, h, FORMAT, samples);
        let readback = Readback::new(&device, w, h);
        let egui_ctx = egui::Context::default();
        egui_ctx.all_styles_mut(|s| s.animation_time = 0.0);
        Ok(Self {
            device,
            queue,
            adapter_info: gpu::describe(&adapter),
            scene,
            egui_ctx,
            egui,
            width: w,
            height: h,
            samples,
            target,
            target_view,
            msaa_view,
            depth_view,
            readback,
            overlay_warm: false,
        })
    }

    /// Which adapter renders, in one line.
    pub fn adapter_info(&self) -> &str {
        &self.adapter_info
    }

    pub fn samples(&self) -> u32 {
        self.samples
    }

    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Renders `scene` with `overlay` and reads the frame back.
    pub fn render(&mut self, scene: &Scene, overlay: Option<&Overlay>) -> Result<Frame, GpuError> {
        let size = [self.width as f32, self.height as f32];
        self.scene.prepare(&self.device, &self.queue, scene, size);
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let clear = self.scene.clear_color(scene);
            let mut pass = begin_scene_pass(
                &mut encoder,
                &self.target_view,
                self.msaa_view.as_ref(),
                &self.depth_view,
                clear,
            );
            self.scene.draw(&mut pass);
        }
        let mut extra = Vec::new();
        if let Some(ov) = overlay.filter(|o| !o.is_empty()) {
            extra = self.paint_overlay(&mut encoder, ov);
        }
        self.readback.copy(&mut encoder, &self.target);
        extra.push(encoder.finish());
        let index = self.queue.submit(extra);
        let rgba = self.readback.read(&self.device, index, false)?;
        Ok(Frame {
            width: self.width,
            height: self.height,
            rgba,
        })
    }

    fn paint_overlay(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        ov: &Overlay,
    ) -> Vec<wgpu::CommandBuffer> {
        // Text scales with the frame: 1 point = 1 pixel at 540 rows.
        let ppp = (self.height as f32 / 540.0).clamp(0.5, 2.0);
        self.egui_ctx.set_pixels_per_point(ppp);
        let raw = || egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(self.width as f32 / ppp, self.height as f32 / ppp),
            )),
            ..Default::default()
        };
        let target = Target {
            device: &self.device,
            queue: &self.queue,
            view: &self.target_view,
            size: [self.width, self.height],
        };
        if !self.overlay_warm {
            // egui lays a new area out invisibly in its first pass: run that
            // pass once so that every frame, the first too, shows the text.
            let mut first = self.egui_ctx.run_ui(raw(), |ui| overlay::paint(ui, ov));
            egui_pass::apply_textures(&target, &mut self.egui, &mut first);
            self.overlay_warm = true;
        }
        let out = self.egui_ctx.run_ui(raw(), |ui| overlay::paint(ui, ov));
        egui_pass::paint(&target, &mut self.egui, &self.egui_ctx, encoder, out)
    }
}
