//! The window's side panels through their caches (`render::panel_cache`),
//! on the software adapter: a frame whose panels are drawn into their caches
//! and copied in, and a frame whose panels are only copied from the caches,
//! have the very pixels of the frame drawn straight (the window's layout,
//! its real control panel and plots, a 3D-view stand-in between them).

mod common;

use common::shipped;
use tetherquad::app::panel::Panel;
use tetherquad::app::physics_thread::PlotPoint;
use tetherquad::app::plots::{History, plots_ui};
use tetherquad::app::window::side_panels;
use tetherquad::render::egui_pass::{self, Target};
use tetherquad::render::gpu;
use tetherquad::render::panel_cache::{
    FramePanel, PanelCache, PanelRect, paint_with_panels, pixel_rect,
};
use tetherquad::render::readback::Readback;

const W: u32 = 1000;
const H: u32 = 560;
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const CLEAR: wgpu::Color = wgpu::Color {
    r: 0.05,
    g: 0.06,
    b: 0.08,
    a: 1.0,
};
/// The 3D view's stand-in: a colour no panel pixel has.
const VIEW: [u8; 4] = [250, 0, 250, 255];

struct Rig {
    device: wgpu::Device,
    queue: wgpu::Queue,
    renderer: egui_wgpu::Renderer,
    ctx: egui::Context,
    frame: wgpu::Texture,
    readback: Readback,
}

/// What one UI pass laid out.
struct Laid {
    out: egui::FullOutput,
    panels: [PanelRect; 2],
    view: egui::Rect,
}

impl Rig {
    fn new(ppp: f32) -> Self {
        let instance = gpu::headless_instance();
        let adapter = gpu::pick_adapter(&instance, true)
            .expect("a software adapter (mesa-vulkan-drivers) must be installed");
        let software = adapter.get_info().device_type == wgpu::DeviceType::Cpu;
        let (device, queue) = gpu::request_device(&adapter).unwrap();
        let renderer =
            egui_wgpu::Renderer::new(&device, FORMAT, egui_pass::renderer_options(software));
        let frame = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("frame"),
            size: wgpu::Extent3d {
                width: W,
                height: H,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let readback = Readback::new(&device, W, H);
        let ctx = egui::Context::default();
        ctx.set_pixels_per_point(ppp);
        ctx.all_styles_mut(|s| s.animation_time = 0.0);
        Self {
            device,
            queue,
            renderer,
            ctx,
            frame,
            readback,
        }
    }

    /// One pass of the window's layout: the control panel, the plots, the
    /// tension colour bar over the view.
    fn run(&self, panel: &mut Panel, history: &History) -> Laid {
        let ppp = self.ctx.pixels_per_point();
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(W as f32 / ppp, H as f32 / ppp),
            )),
            ..Default::default()
        };
        let mut panels = [PanelRect {
            rect: egui::Rect::NOTHING,
            clip: egui::Rect::NOTHING,
        }; 2];
        let mut view = egui::Rect::NOTHING;
        let out = self.ctx.run_ui(raw, |ui| {
            panels = side_panels(
                ui,
                |ui| drop(panel.ui(ui, None, 16.0)),
                |ui| {
                    plots_ui(ui, history, None, None, 20.0);
                },
            );
            egui::CentralPanel::no_frame().show(ui, |ui| {
                view = ui.max_rect();
                let bar = tetherquad::view::ScenarioView::new(&shipped(1)).tension_bar();
                tetherquad::render::overlay::paint_bar(ui.painter(), view, &bar);
            });
        });
        Laid { out, panels, view }
    }

    /// A few passes with both panels drawn, their textures uploaded: egui
    /// lays new widgets out invisibly in its first pass, and egui_plot's
    /// axes settle on new data (label widths) in the next.
    fn settle(&mut self, panel: &mut Panel, history: &History) {
        for _ in 0..3 {
            let laid = self.run(panel, history);
            let (view, size) = self.target();
            let t = Target {
                device: &self.device,
                queue: &self.queue,
                view: &view,
                size,
            };
            egui_pass::apply_textures(&t, &mut self.renderer, &mut { laid.out });
        }
    }

    fn target(&self) -> (wgpu::TextureView, [u32; 2]) {
        (self.frame.create_view(&Default::default()), [W, H])
    }

    /// The scene pass's stand-in: the clear colour, the view's pixels
    /// filled with [`VIEW`] (rounded as the window rounds its viewport).
    fn background(&self, encoder: &mut wgpu::CommandEncoder, view: egui::Rect) -> wgpu::Buffer {
        let (target, _) = self.target();
        {
            let _ = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(CLEAR),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
        }
        let [x, y, w, h] = pixel_rect(view, self.ctx.pixels_per_point(), [W, H]).unwrap();
        let row = (4 * w).div_ceil(256) * 256;
        let bytes: Vec<u8> = (0..row * h).map(|k| VIEW[(k % row % 4) as usize]).collect();
        let buffer = wgpu::util::DeviceExt::create_buffer_init(
            &self.device,
            &wgpu::util::BufferInitDescriptor {
                label: None,
                contents: &bytes,
                usage: wgpu::BufferUsages::COPY_SRC,
            },
        );
        encoder.copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: None,
                },
            },
            wgpu::TexelCopyTextureInfo {
                texture: &self.frame,
                mip_level: 0,
                origin: wgpu::Origin3d { x, y, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        buffer
    }

    fn finish(
        &self,
        mut cmds: Vec<wgpu::CommandBuffer>,
        mut encoder: wgpu::CommandEncoder,
    ) -> Vec<u8> {
        self.readback.copy(&mut encoder, &self.frame);
        cmds.push(encoder.finish());
        let index = self.queue.submit(cmds);
        self.readback.read(&self.device, index, false).unwrap()
    }

    /// The frame drawn straight, as the window draws it without caches.
    fn direct(&mut self, laid: Laid) -> Vec<u8> {
        let mut encoder = self.device.create_command_encoder(&Default::default());
        let _fill = self.background(&mut encoder, laid.view);
        let (view, size) = self.target();
        let t = Target {
            device: &self.device,
            queue: &self.queue,
            view: &view,
            size,
        };
        let cmds = egui_pass::paint(&t, &mut self.renderer, &self.ctx, &mut encoder, laid.out);
        self.finish(cmds, encoder)
    }

    /// The frame through the caches: the panels in `draw` are drawn into
    /// their caches, the others' shapes dropped; then all are copied in.
    fn cached(&mut self, laid: Laid, caches: &mut [PanelCache; 2], draw: [bool; 2]) -> Vec<u8> {
        let mut encoder = self.device.create_command_encoder(&Default::default());
        let _fill = self.background(&mut encoder, laid.view);
        let (view, size) = self.target();
        let t = Target {
            device: &self.device,
            queue: &self.queue,
            view: &view,
            size,
        };
        let [a, b] = caches;
        let mut panels = [
            FramePanel {
                cache: a,
                rect: laid.panels[0],
                draw: draw[0],
            },
            FramePanel {
                cache: b,
                rect: laid.panels[1],
                draw: draw[1],
            },
        ];
        let cmds = paint_with_panels(
            &t,
            &self.frame,
            &mut self.renderer,
            &self.ctx,
            &mut encoder,
            laid.out,
            &mut panels,
            CLEAR,
        );
        self.finish(cmds, encoder)
    }
}

/// Fig. 3's plot points up to `until` seconds.
fn history(until: f64) -> History {
    let mut sc = shipped(1);
    sc.duration = until;
    let mut h = History::default();
    tetherquad::physics::run::run::<anyhow::Error>(&sc, 10, |s| {
        h.push(PlotPoint::of(s, 0));
        Ok(())
    })
    .unwrap();
    h
}

/// Pixels that differ between two frames, and where the first one is.
fn differing(a: &[u8], b: &[u8]) -> (usize, Option<(usize, usize)>) {
    let mut n = 0;
    let mut first = None;
    for (k, (p, q)) in a.chunks_exact(4).zip(b.chunks_exact(4)).enumerate() {
        if p != q {
            n += 1;
            first.get_or_insert((k % W as usize, k / W as usize));
        }
    }
    (n, first)
}

fn count(frame: &[u8], rgba: [u8; 4]) -> usize {
    frame.chunks_exact(4).filter(|p| *p == rgba).count()
}

fn cached_frames_equal_direct_ones(ppp: f32) {
    let mut rig = Rig::new(ppp);
    let sc = shipped(1);
    let mut panel = Panel::new(&sc);
    let early = history(3.0);
    let late = history(6.0);
    rig.settle(&mut panel, &early);
    let laid = rig.run(&mut panel, &early);
    let rects = laid.panels;
    let direct = rig.direct(laid);
    // The frame is the window's: the view between the panels, each panel
    // with pixels of its own.
    let view_px = count(&direct, VIEW);
    assert!(view_px > 50_000, "the view shows: {view_px} px");
    let mut caches = [PanelCache::new(), PanelCache::new()];
    let laid = rig.run(&mut panel, &early);
    assert_eq!(laid.panels, rects);
    let refreshed = rig.cached(laid, &mut caches, [true, true]);
    let (n, at) = differing(&direct, &refreshed);
    assert_eq!(
        n, 0,
        "drawing through the caches: {n} pixels differ, first at {at:?}"
    );
    for (c, r) in caches.iter().zip(rects) {
        assert!(c.holds(r, ppp, [W, H]));
    }
    // The panels' shapes dropped, their pixels copied.
    let laid = rig.run(&mut panel, &early);
    let copied = rig.cached(laid, &mut caches, [false, false]);
    let (n, at) = differing(&direct, &copied);
    assert_eq!(
        n, 0,
        "copying the caches: {n} pixels differ, first at {at:?}"
    );
    // Without the copies the panels are missing: the comparison can fail.
    let laid = rig.run(&mut panel, &early);
    let mut empty = [PanelCache::new(), PanelCache::new()];
    let bare = rig.cached(laid, &mut empty, [false, false]);
    let (n, _) = differing(&direct, &bare);
    assert!(n > 5_000, "the panels' pixels: {n}");
    // Newer data: the copied plots are the cached (older) ones until the
    // plots are drawn again, and then the new ones.
    rig.settle(&mut panel, &late);
    let laid = rig.run(&mut panel, &late);
    let direct_late = rig.direct(laid);
    assert!(
        differing(&direct, &direct_late).0 > 1000,
        "the plots moved on"
    );
    let laid = rig.run(&mut panel, &late);
    let stale = rig.cached(laid, &mut caches, [true, false]);
    assert_eq!(differing(&direct, &stale).0, 0, "the old plots, copied");
    let laid = rig.run(&mut panel, &late);
    let fresh = rig.cached(laid, &mut caches, [false, true]);
    let (n, at) = differing(&direct_late, &fresh);
    assert_eq!(
        n, 0,
        "the plots drawn anew: {n} pixels differ, first at {at:?}"
    );
}

#[test]
fn cached_panels_are_the_pixels_of_panels_drawn_straight() {
    cached_frames_equal_direct_ones(1.0);
}

#[test]
fn cached_panels_are_exact_at_a_fractional_scale() {
    cached_frames_equal_direct_ones(1.25);
}
