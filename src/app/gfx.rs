//! The window's GPU side: the surface, device and targets, the 3D scene
//! and egui renderers, and reading frames back (screenshots, recordings).

use super::window::without_source_location;
use crate::render::renderer::SceneRenderer;
use anyhow::{Context, Result, anyhow};
use std::sync::Arc;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

pub(super) struct Gfx {
    pub(super) window: Arc<Window>,
    pub(super) surface: wgpu::Surface<'static>,
    pub(super) device: wgpu::Device,
    pub(super) queue: wgpu::Queue,
    pub(super) config: wgpu::SurfaceConfiguration,
    pub(super) scene: SceneRenderer,
    pub(super) egui: egui_wgpu::Renderer,
    pub(super) samples: u32,
    pub(super) msaa: Option<wgpu::TextureView>,
    pub(super) depth: wgpu::TextureView,
    pub(super) can_copy: bool,
    /// The surface takes copies (`COPY_DST`): side panels can be cached.
    pub(super) can_composite: bool,
    pub(super) adapter: String,
    /// A CPU rasterizer (lavapipe, llvmpipe, WARP).
    pub(super) software: bool,
}

impl Gfx {
    pub(super) fn new(event_loop: &ActiveEventLoop, size: (u32, u32)) -> Result<Self> {
        let attrs = Window::default_attributes()
            .with_title("tetherquad")
            .with_inner_size(winit::dpi::PhysicalSize::new(size.0, size.1));
        let window = Arc::new(event_loop.create_window(attrs).map_err(|e| {
            anyhow!(
                "cannot create the window: {}",
                without_source_location(&e.to_string())
            )
        })?);
        let instance = wgpu::Instance::new(
            wgpu::InstanceDescriptor::new_with_display_handle(Box::new(window.clone())).with_env(),
        );
        let surface = instance
            .create_surface(window.clone())
            .context("cannot create the surface")?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: Some(&surface),
            apply_limit_buckets: false,
        }))
        .map_err(|e| anyhow!("no graphics adapter for the window: {e}"))?;
        let (device, queue) = crate::render::gpu::request_device(&adapter)?;
        let inner = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, inner.width.max(1), inner.height.max(1))
            .ok_or_else(|| {
                anyhow!(
                    "the surface is not supported by {}",
                    crate::render::gpu::describe(&adapter)
                )
            })?;
        let caps = surface.get_capabilities(&adapter);
        // egui prefers a non-sRGB target; the scene shader encodes for it.
        if let Some(f) = caps.formats.iter().find(|f| !f.is_srgb()) {
            config.format = *f;
        }
        let can_copy = caps.usages.contains(wgpu::TextureUsages::COPY_SRC);
        if can_copy {
            config.usage |= wgpu::TextureUsages::COPY_SRC;
        }
        let can_composite = caps.usages.contains(wgpu::TextureUsages::COPY_DST);
        if can_composite {
            config.usage |= wgpu::TextureUsages::COPY_DST;
        }
        let software = adapter.get_info().device_type == wgpu::DeviceType::Cpu;
        // TETHERQUAD_VSYNC=off presents without waiting for the display
        // (bench/window-fps.sh measures the frame rate so, not the refresh).
        config.present_mode = match std::env::var("TETHERQUAD_VSYNC").as_deref() {
            Ok("off") => wgpu::PresentMode::AutoNoVsync,
            _ => wgpu::PresentMode::AutoVsync,
        };
        surface.configure(&device, &config);
        // MSAA costs a quarter of the frame on a software rasterizer: 4× on
        // hardware, off on a CPU adapter; TETHERQUAD_MSAA=auto|on|off overrides.
        let msaa = std::env::var("TETHERQUAD_MSAA")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or_default();
        let samples = crate::render::gpu::msaa_samples(&adapter, config.format, msaa);
        let scene = SceneRenderer::new(&device, config.format, samples);
        let egui = egui_wgpu::Renderer::new(
            &device,
            config.format,
            crate::render::egui_pass::renderer_options(software),
        );
        let (msaa, depth) = Self::targets(&device, &config, samples);
        Ok(Self {
            window,
            surface,
            device,
            queue,
            config,
            scene,
            egui,
            samples,
            msaa,
            depth,
            can_copy,
            can_composite,
            adapter: crate::render::gpu::describe(&adapter),
            software,
        })
    }

    pub(super) fn targets(
        device: &wgpu::Device,
        c: &wgpu::SurfaceConfiguration,
        samples: u32,
    ) -> (Option<wgpu::TextureView>, wgpu::TextureView) {
        crate::render::renderer::scene_attachments(device, c.width, c.height, c.format, samples)
    }

    /// The scene pass: clears the target and draws `scene` (if any) into
    /// the viewport `vp` (physical pixels). Returns the clear colour.
    pub(super) fn draw_scene(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        vp: egui::Rect,
        scene: Option<&crate::render::scene::Scene>,
    ) -> wgpu::Color {
        let clear = scene
            .map(|s| self.scene.clear_color(s))
            .unwrap_or(wgpu::Color::BLACK);
        if let Some(sc) = scene {
            self.scene.prepare(
                &self.device,
                &self.queue,
                sc,
                [vp.width().max(1.0), vp.height().max(1.0)],
            );
        }
        let mut pass = crate::render::renderer::begin_scene_pass(
            encoder,
            target,
            self.msaa.as_ref(),
            &self.depth,
            clear,
        );
        if scene.is_some() && vp.width() >= 1.0 && vp.height() >= 1.0 {
            pass.set_viewport(vp.min.x, vp.min.y, vp.width(), vp.height(), 0.0, 1.0);
            self.scene.draw(&mut pass);
        }
        clear
    }

    /// Queues a copy of the frame for the screenshot.
    pub(super) fn readback(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
    ) -> Result<crate::render::readback::Readback> {
        if !self.can_copy {
            return Err(anyhow!(
                "--screenshot: this surface cannot be read back on {}",
                self.adapter
            ));
        }
        let r = crate::render::readback::Readback::new(
            &self.device,
            self.config.width,
            self.config.height,
        );
        r.copy(encoder, texture);
        Ok(r)
    }

    pub(super) fn resize(&mut self, w: u32, h: u32) {
        if w == 0 || h == 0 {
            return;
        }
        self.config.width = w;
        self.config.height = h;
        self.surface.configure(&self.device, &self.config);
        let (m, d) = Self::targets(&self.device, &self.config, self.samples);
        self.msaa = m;
        self.depth = d;
    }
}

/// The 3D view's rectangle `viewport` (points) in whole pixels of the
/// surface, inside it.
pub(super) fn view_pixels(
    viewport: egui::Rect,
    ppp: f32,
    c: &wgpu::SurfaceConfiguration,
) -> egui::Rect {
    egui::Rect::from_min_max((viewport.min * ppp).round(), (viewport.max * ppp).round()).intersect(
        egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(c.width as f32, c.height as f32),
        ),
    )
}

/// Reads a copy of the surface back as opaque RGBA.
pub(super) fn read_opaque(
    gfx: &Gfx,
    r: &crate::render::readback::Readback,
    index: wgpu::SubmissionIndex,
) -> Result<Vec<u8>> {
    let bgra = matches!(
        gfx.config.format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    let mut rgba = r.read(&gfx.device, index, bgra)?;
    // The surface's alpha is not meaningful.
    rgba.chunks_exact_mut(4).for_each(|p| p[3] = 255);
    Ok(rgba)
}

/// Reads the submitted frame back and writes it to `path` as an opaque PNG.
pub(super) fn save_screenshot(
    gfx: &Gfx,
    r: crate::render::readback::Readback,
    index: wgpu::SubmissionIndex,
    path: &std::path::Path,
    frame: u64,
) -> Result<()> {
    let rgba = read_opaque(gfx, &r, index)?;
    let image = crate::render::offscreen::Frame {
        width: gfx.config.width,
        height: gfx.config.height,
        rgba,
    };
    let bytes = crate::io::encode_png(&image)?;
    let mut f = crate::io::AtomicFile::create(path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    std::io::Write::write_all(&mut f, &bytes)?;
    f.commit()?;
    eprintln!(
        "tetherquad: screenshot of frame {frame} written to {} ({})",
        path.display(),
        gfx.adapter
    );
    Ok(())
}
