//! The scene renderer: GPU buffers created once and grown only when a scene
//! outgrows them, and six pipelines drawn in this order: the sky dome and
//! the ground's mesh (colours per vertex: a pixel of background costs an
//! interpolation, which a software rasterizer needs), the ground's grid,
//! the shadows (meshes and rods flattened onto the ground), the lit meshes
//! (one instanced draw per mesh kind), the tether's rods and the lines
//! (quads in screen space with an anti-aliased edge, since a software
//! adapter has no MSAA). The draw data itself is built in [`super::draw_data`].

use super::draw_data::{ColorVertex, DrawData, Instance, WideLine, linear};
use super::mesh::{self, MeshData, Vertex};
use super::scene::Scene;
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt;

pub use super::draw_data::{CONE, CUBE, CYLINDER, SPHERE, instances};

/// Depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The shader's uniforms (`shaders/scene.wgsl`, `Globals`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    inv_view_proj: [[f32; 4]; 4],
    light_dir: [f32; 4],
    /// xyz: the eye; w: the focal length in pixels.
    camera_pos: [f32; 4],
    /// x: encode to sRGB; y: ambient; zw: the viewport in pixels.
    params: [f32; 4],
    /// xyz: up; w: the ground's half size (0: no ground).
    up: [f32; 4],
    /// xyz: the ground's first axis; w: the grid spacing.
    ground_u: [f32; 4],
    /// xyz: the second axis; w: the shadow factor.
    ground_w: [f32; 4],
    /// xy: the grid's shift along u and w.
    shift: [f32; 4],
    sky_top: [f32; 4],
    horizon: [f32; 4],
    ground: [f32; 4],
    grid: [f32; 4],
}

/// A mesh on the GPU with its instance buffer.
struct MeshKind {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    instances: GrowBuffer,
}
/// A vertex buffer that is rewritten in place each frame and reallocated
/// only when it must grow (to the next power of two).
struct GrowBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    label: &'static str,
    len: u32,
}

impl GrowBuffer {
    fn new(device: &wgpu::Device, label: &'static str, capacity: u64) -> Self {
        Self {
            buffer: Self::alloc(device, label, capacity),
            capacity,
            label,
            len: 0,
        }
    }

    fn alloc(device: &wgpu::Device, label: &'static str, size: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    fn write<T: Pod>(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, data: &[T]) {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        if bytes.len() as u64 > self.capacity {
            self.capacity = (bytes.len() as u64).next_power_of_two();
            self.buffer = Self::alloc(device, self.label, self.capacity);
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
        self.len = data.len() as u32;
    }
}

/// Draws a [`Scene`] into a render pass with a colour target of `format`
/// (sRGB or not: the shader encodes as needed) and a [`DEPTH_FORMAT`] depth
/// attachment, at `sample_count` samples.
pub struct SceneRenderer {
    background_pipeline: wgpu::RenderPipeline,
    shadow_mesh_pipeline: wgpu::RenderPipeline,
    mesh_pipeline: wgpu::RenderPipeline,
    tube_pipeline: wgpu::RenderPipeline,
    shadow_tube_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: Vec<MeshKind>,
    tubes: GrowBuffer,
    tube_shadows: GrowBuffer,
    lines: GrowBuffer,
    background: GrowBuffer,
    grid: GrowBuffer,
    /// The last scene's draw data, kept so that its allocations are reused.
    data: DrawData,
    encode_srgb: bool,
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl SceneRenderer {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &bgl,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let mesh_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let inst_attrs = wgpu::vertex_attr_array![2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4];
        let wide_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4, 3 => Float32x4];
        let color_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let targets = [Some(wgpu::ColorTargetState {
            format,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        // Depth: tested and written (solids), tested only (lines), or
        // neither (the background and the shadows, drawn before any solid).
        let depth = |test: bool, write: bool| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(if test {
                wgpu::CompareFunction::LessEqual
            } else {
                wgpu::CompareFunction::Always
            }),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        };
        let multisample = wgpu::MultisampleState {
            count: sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let mesh_buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &mesh_attrs,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Instance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &inst_attrs,
            }),
        ];
        let wide_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<WideLine>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wide_attrs,
        })];
        let color_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<ColorVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &color_attrs,
        })];
        let pipeline = |label: &str,
                        vs: &str,
                        fs: &str,
                        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                        depth_state: wgpu::DepthStencilState| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(depth_state),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let background_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("background"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_background"),
                compilation_options: Default::default(),
                buffers: &color_buffers,
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(depth(false, false)),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_color"),
                compilation_options: Default::default(),
                // Opaque: no blending, a pixel is written, never read.
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let shadow_mesh_pipeline = pipeline(
            "mesh shadows",
            "vs_shadow_mesh",
            "fs_color",
            &mesh_buffers,
            depth(false, false),
        );
        let mesh_pipeline = pipeline(
            "meshes",
            "vs_mesh",
            "fs_mesh",
            &mesh_buffers,
            depth(true, true),
        );
        let tube_pipeline = pipeline(
            "tubes",
            "vs_wide",
            "fs_wide",
            &wide_buffers,
            depth(true, true),
        );
        let shadow_tube_pipeline = pipeline(
            "tube shadows",
            "vs_wide",
            "fs_wide",
            &wide_buffers,
            depth(false, false),
        );
        let line_pipeline = pipeline(
            "lines",
            "vs_wide",
            "fs_wide",
            &wide_buffers,
            depth(true, false),
        );
        let upload = |m: MeshData, label: &'static str| MeshKind {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&m.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&m.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: m.indices.len() as u32,
            instances: GrowBuffer::new(device, label, 64 * std::mem::size_of::<Instance>() as u64),
        };
        let meshes = vec![
            upload(mesh::cylinder(20), "cylinders"),
            upload(mesh::sphere(10, 16), "spheres"),
            upload(mesh::cube(), "cubes"),
            upload(mesh::cone(20), "cones"),
        ];
        let wide =
            |label| GrowBuffer::new(device, label, 1024 * std::mem::size_of::<WideLine>() as u64);
        Self {
            background_pipeline,
            shadow_mesh_pipeline,
            mesh_pipeline,
            tube_pipeline,
            shadow_tube_pipeline,
            line_pipeline,
            globals,
            bind_group,
            meshes,
            tubes: wide("tubes"),
            tube_shadows: wide("tube shadows"),
            lines: wide("lines"),
            background: GrowBuffer::new(
                device,
                "background",
                8192 * std::mem::size_of::<ColorVertex>() as u64,
            ),
            grid: wide("grid"),
            data: DrawData::default(),
            encode_srgb: !format.is_srgb(),
        }
    }

    /// Clear colour of the target: the sky's colour at the horizon (the
    /// background pass then paints the sky and the ground over it).
    pub fn clear_color(&self, scene: &Scene) -> wgpu::Color {
        let c = scene.horizon();
        let conv = |x: f32| {
            if self.encode_srgb {
                x as f64
            } else {
                srgb_to_linear(x) as f64
            }
        };
        wgpu::Color {
            r: conv(c[0]),
            g: conv(c[1]),
            b: conv(c[2]),
            a: c[3] as f64,
        }
    }

    /// Projection × view for a target of `aspect` = width / height.
    pub fn view_proj(scene: &Scene, aspect: f32) -> Mat4 {
        scene.camera.view_proj(aspect)
    }

    /// Builds the draw data of `scene` and uploads it, with the globals for
    /// a viewport of `size` = (width, height) pixels.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        size: [f32; 2],
    ) {
        let (w, h) = (size[0].max(1.0), size[1].max(1.0));
        self.data.rebuild(scene, h);
        let up = scene.up.normalize_or(Vec3::Z);
        for (m, data) in self.meshes.iter_mut().zip(&self.data.instances) {
            m.instances.write(device, queue, data);
        }
        self.tubes.write(device, queue, &self.data.tubes);
        self.tube_shadows
            .write(device, queue, &self.data.tube_shadows);
        self.lines.write(device, queue, &self.data.lines);
        self.background.write(device, queue, &self.data.background);
        self.grid.write(device, queue, &self.data.grid);

        let light = (up * 1.0
            + (scene.camera.eye - scene.camera.target).normalize_or_zero() * 0.6
            + up.any_orthonormal_vector() * 0.4)
            .normalize();
        let vp = Self::view_proj(scene, w / h);
        let (u, v) = up.any_orthonormal_pair();
        let (half, spacing, su, sv, grid) = match scene.ground {
            Some(g) => (
                g.half_size,
                g.spacing,
                g.shift.dot(u),
                g.shift.dot(v),
                g.color,
            ),
            None => (0.0, 1.0, 0.0, 0.0, [0.0; 4]),
        };
        let g = Globals {
            view_proj: vp.to_cols_array_2d(),
            inv_view_proj: vp.inverse().to_cols_array_2d(),
            light_dir: light.extend(0.0).into(),
            camera_pos: scene.camera.eye.extend(scene.camera.focal(h)).into(),
            params: [if self.encode_srgb { 1.0 } else { 0.0 }, 0.32, w, h],
            up: up.extend(half).into(),
            ground_u: u.extend(spacing).into(),
            ground_w: v.extend(Scene::SHADOW).into(),
            shift: [su, sv, 0.0, 0.0],
            sky_top: linear(scene.background),
            horizon: linear(scene.horizon()),
            ground: linear(Scene::GROUND),
            grid: linear(grid),
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));
    }

    /// Records the draws (after [`SceneRenderer::prepare`]).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.bind_group, &[]);
        if self.background.len > 0 {
            pass.set_pipeline(&self.background_pipeline);
            pass.set_vertex_buffer(0, self.background.buffer.slice(..));
            pass.draw(0..self.background.len, 0..1);
        }
        // The grid under the shadows, neither tested against depth.
        Self::draw_wide(pass, &self.shadow_tube_pipeline, &self.grid);
        let casters = self.data.casters;
        if casters.iter().any(|&c| c > 0) {
            pass.set_pipeline(&self.shadow_mesh_pipeline);
            for (m, &c) in self.meshes.iter().zip(&casters) {
                if c > 0 {
                    self.draw_mesh(pass, m, c as u32);
                }
            }
        }
        Self::draw_wide(pass, &self.shadow_tube_pipeline, &self.tube_shadows);
        pass.set_pipeline(&self.mesh_pipeline);
        for m in &self.meshes {
            self.draw_mesh(pass, m, m.instances.len);
        }
        Self::draw_wide(pass, &self.tube_pipeline, &self.tubes);
        Self::draw_wide(pass, &self.line_pipeline, &self.lines);
    }

    fn draw_mesh(&self, pass: &mut wgpu::RenderPass<'_>, m: &MeshKind, count: u32) {
        if count == 0 {
            return;
        }
        pass.set_vertex_buffer(0, m.vertices.slice(..));
        pass.set_vertex_buffer(1, m.instances.buffer.slice(..));
        pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint16);
        pass.draw_indexed(0..m.index_count, 0, 0..count);
    }

    /// Six vertices (two triangles) per segment, spanned by the shader.
    fn draw_wide(pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline, b: &GrowBuffer) {
        if b.len == 0 {
            return;
        }
        pass.set_pipeline(pipeline);
        pass.set_vertex_buffer(0, b.buffer.slice(..));
        pass.draw(0..6, 0..b.len);
    }

    /// Instances of each mesh kind and the tether's rods in the last frame
    /// (tests and stats).
    pub fn instance_counts(&self) -> [u32; 4] {
        [
            self.meshes[0].instances.len,
            self.meshes[1].instances.len,
            self.meshes[2].instances.len,
            self.meshes[3].instances.len,
        ]
    }

    /// Tether rods drawn in the last frame.
    pub fn tube_count(&self) -> u32 {
        self.tubes.len
    }
}

/// Begins the scene's render pass: clears `msaa` (or `target` when there is
/// no MSAA) and the depth buffer, and resolves into `target`. The MSAA and
/// depth contents are discarded after the pass.
pub fn begin_scene_pass<'a>(
    encoder: &'a mut wgpu::CommandEncoder,
    target: &'a wgpu::TextureView,
    msaa: Option<&'a wgpu::TextureView>,
    depth: &'a wgpu::TextureView,
    clear: wgpu::Color,
) -> wgpu::RenderPass<'a> {
    let (view, resolve_target, store) = match msaa {
        Some(m) => (m, Some(target), wgpu::StoreOp::Discard),
        None => (target, None, wgpu::StoreOp::Store),
    };
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("scene"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            resolve_target,
            depth_slice: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// The scene pass's own attachments for a `width × height` target of
/// `format`: the MSAA colour buffer (none at 1 sample) and the depth buffer.
pub fn scene_attachments(
    device: &wgpu::Device,
    width: u32,
    height: u32,
    format: wgpu::TextureFormat,
    samples: u32,
) -> (Option<wgpu::TextureView>, wgpu::TextureView) {
    let tex = |format, label| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default())
    };
    (
        (samples > 1).then(|| tex(format, "msaa")),
        tex(DEPTH_FORMAT, "depth"),
    )
}
