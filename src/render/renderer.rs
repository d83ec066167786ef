//! The scene renderer: two pipelines (instanced lit meshes, coloured lines),
//! GPU buffers created once and grown only when a scene outgrows them, one
//! instanced draw per mesh kind (all tether links in one draw).

use super::mesh::{self, MeshData, Vertex};
use super::scene::{Color, Scene};
use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};
use wgpu::util::DeviceExt;

/// Depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    light_dir: [f32; 4],
    camera_pos: [f32; 4],
    params: [f32; 4],
}

/// One instance of a mesh: its model matrix (mesh → world) and colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Instance {
    pub model: [[f32; 4]; 4],
    pub color: [f32; 4],
}

/// One end of a line segment.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct LineVertex {
    pub position: [f32; 3],
    pub color: [f32; 4],
}

/// What a scene becomes before it is uploaded: the instances of each mesh
/// kind (indexed by [`CYLINDER`], [`SPHERE`], [`CUBE`], [`CONE`]) and the
/// line vertices, two per segment. Plain data: a test checks it without a GPU.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawData {
    pub instances: [Vec<Instance>; 4],
    pub lines: Vec<LineVertex>,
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

/// Index of the cylinder instances in [`DrawData::instances`] (links, arms, shafts).
pub const CYLINDER: usize = 0;
/// Index of the sphere instances (joints, the pivot, targets).
pub const SPHERE: usize = 1;
/// Index of the box instances (the body, the blades).
pub const CUBE: usize = 2;
/// Index of the cone instances (arrow heads).
pub const CONE: usize = 3;

/// The draw data of `scene`: what [`SceneRenderer::prepare`] uploads.
pub fn instances(scene: &Scene) -> DrawData {
    let mut d = DrawData::default();
    d.rebuild(scene);
    d
}

impl DrawData {
    /// Replaces the contents with the draw data of `scene` (keeping the
    /// allocations).
    pub fn rebuild(&mut self, scene: &Scene) {
        for m in &mut self.instances {
            m.clear();
        }
        self.lines.clear();
        let up = scene.up.normalize_or(Vec3::Z);

        if let Some(g) = scene.ground {
            let (u, w) = up.any_orthonormal_pair();
            let n = (g.half_size / g.spacing).floor() as i32;
            let su = g.shift.dot(u).rem_euclid(g.spacing);
            let sw = g.shift.dot(w).rem_euclid(g.spacing);
            for k in -n..=n {
                let o = k as f32 * g.spacing;
                let mut c = g.color;
                if k == 0 && g.shift == Vec3::ZERO {
                    c[3] = (c[3] * 1.8).min(1.0);
                }
                let (a, b) = (o - su, o - sw);
                self.line(u * a - w * g.half_size, u * a + w * g.half_size, c, c);
                self.line(w * b - u * g.half_size, w * b + u * g.half_size, c, c);
            }
        }
        for s in &scene.segments {
            self.cylinder(s.a, s.b, s.radius, s.color);
        }
        for b in &scene.balls {
            self.push(
                SPHERE,
                Mat4::from_scale_rotation_translation(
                    Vec3::splat(b.radius),
                    glam::Quat::IDENTITY,
                    b.center,
                ),
                b.color,
            );
        }
        for a in &scene.arrows {
            let d = a.to - a.from;
            let len = d.length();
            if len < 1e-6 {
                continue;
            }
            let dir = d / len;
            let head = (a.radius * 5.0).min(len * 0.5);
            let neck = a.to - dir * head;
            self.cylinder(a.from, neck, a.radius, a.color);
            let z = dir * head;
            let x = dir.any_orthonormal_vector() * a.radius * 2.5;
            let y = dir.cross(x.normalize()) * a.radius * 2.5;
            self.push(
                CONE,
                Mat4::from_cols(
                    x.extend(0.0),
                    y.extend(0.0),
                    z.extend(0.0),
                    neck.extend(1.0),
                ),
                a.color,
            );
        }
        if let Some(v) = scene.vehicle {
            let r = v.world_from_body;
            let s = v.arm_length / 0.25;
            let (b1, b2, b3) = (r.x_axis, r.y_axis, r.z_axis);
            self.cube(
                v.position,
                r,
                Vec3::new(0.07, 0.07, 0.035) * s,
                v.body_color,
            );
            // "+" configuration: rotors on ±b1, ±b2; the +b1 arm is marked.
            for (k, arm) in [b1, b2, -b1, -b2].into_iter().enumerate() {
                let tip = v.position + arm * v.arm_length;
                let arm_color = if k == 0 {
                    [0.95, 0.35, 0.2, 1.0]
                } else {
                    v.body_color
                };
                self.cylinder(v.position, tip, 0.012 * s, arm_color);
                // Rotors sit on the thrust side, −b3.
                let hub = tip - b3 * (0.03 * s);
                self.cylinder(
                    hub,
                    hub - b3 * (0.004 * s),
                    0.1 * s,
                    [v.rotor_color[0], v.rotor_color[1], v.rotor_color[2], 0.55],
                );
                let dir = if k % 2 == 0 { 1.0 } else { -1.0 };
                let ang = v.rotor_angle * dir + k as f32 * 0.7;
                let blade = glam::Mat3::from_axis_angle(b3, ang) * b1;
                let rot = Mat3::from_cols(blade, b3.cross(blade), b3);
                self.cube(
                    hub - b3 * (0.006 * s),
                    rot,
                    Vec3::new(0.095, 0.012, 0.003) * s,
                    [0.15, 0.15, 0.17, 1.0],
                );
            }
            if v.show_axes {
                let l = v.arm_length * 1.6;
                let rad = 0.008 * s;
                self.cylinder(v.position, v.position + b1 * l, rad, [0.9, 0.2, 0.2, 1.0]);
                self.cylinder(v.position, v.position + b2 * l, rad, [0.2, 0.8, 0.2, 1.0]);
                self.cylinder(v.position, v.position + b3 * l, rad, [0.25, 0.4, 0.95, 1.0]);
            }
        }
        for pl in &scene.lines {
            let n = pl.points.len();
            for k in 1..n {
                let (mut ca, mut cb) = (pl.color, pl.color);
                if pl.fade {
                    ca[3] *= (k - 1) as f32 / (n - 1) as f32;
                    cb[3] *= k as f32 / (n - 1) as f32;
                }
                self.line(pl.points[k - 1], pl.points[k], ca, cb);
            }
        }
    }

    fn push(&mut self, kind: usize, model: Mat4, color: Color) {
        self.instances[kind].push(Instance {
            model: model.to_cols_array_2d(),
            color,
        });
    }

    fn cylinder(&mut self, a: Vec3, b: Vec3, radius: f32, color: Color) {
        let axis = b - a;
        if axis.length_squared() < 1e-12 {
            return;
        }
        let z = axis.normalize();
        let x = z.any_orthonormal_vector();
        let y = z.cross(x);
        let m = Mat4::from_cols(
            (x * radius).extend(0.0),
            (y * radius).extend(0.0),
            axis.extend(0.0),
            a.extend(1.0),
        );
        self.push(CYLINDER, m, color);
    }

    /// A box of half extents `half` at `center` with orientation `rot`.
    fn cube(&mut self, center: Vec3, rot: Mat3, half: Vec3, color: Color) {
        let m = Mat4::from_cols(
            (rot.x_axis * half.x).extend(0.0),
            (rot.y_axis * half.y).extend(0.0),
            (rot.z_axis * half.z).extend(0.0),
            center.extend(1.0),
        );
        self.push(CUBE, m, color);
    }

    fn line(&mut self, a: Vec3, b: Vec3, ca: Color, cb: Color) {
        self.lines.push(LineVertex {
            position: a.into(),
            color: ca,
        });
        self.lines.push(LineVertex {
            position: b.into(),
            color: cb,
        });
    }
}

/// Draws a [`Scene`] into a render pass with a colour target of `format`
/// (sRGB or not: the shader encodes as needed) and a [`DEPTH_FORMAT`] depth
/// attachment, at `sample_count` samples.
pub struct SceneRenderer {
    mesh_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: Vec<MeshKind>,
    lines: GrowBuffer,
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
        let line_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let blend = Some(wgpu::BlendState::ALPHA_BLENDING);
        let targets = [Some(wgpu::ColorTargetState {
            format,
            blend,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let depth = |write: bool| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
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
        let mesh_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("meshes"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_mesh"),
                compilation_options: Default::default(),
                buffers: &mesh_buffers,
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(depth(true)),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_mesh"),
                compilation_options: Default::default(),
                targets: &targets,
            }),
            multiview_mask: None,
            cache: None,
        });
        let line_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<LineVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &line_attrs,
        })];
        let line_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("lines"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_line"),
                compilation_options: Default::default(),
                buffers: &line_buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            depth_stencil: Some(depth(false)),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_line"),
                compilation_options: Default::default(),
                targets: &targets,
            }),
            multiview_mask: None,
            cache: None,
        });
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
        Self {
            mesh_pipeline,
            line_pipeline,
            globals,
            bind_group,
            meshes,
            lines: GrowBuffer::new(
                device,
                "lines",
                4096 * std::mem::size_of::<LineVertex>() as u64,
            ),
            data: DrawData::default(),
            encode_srgb: !format.is_srgb(),
        }
    }

    /// Clear colour of the target for the scene's background.
    pub fn clear_color(&self, scene: &Scene) -> wgpu::Color {
        let c = scene.background;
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
        let c = &scene.camera;
        let dist = (c.eye - c.target).length().max(1e-3);
        let proj = glam::camera::rh::proj::directx::perspective(
            c.fov_y,
            aspect.max(1e-3),
            dist * 0.01,
            dist * 20.0,
        );
        let view = glam::camera::rh::view::look_at_mat4(c.eye, c.target, c.up);
        proj * view
    }

    /// Builds the instance and line data of `scene` and uploads it, with the
    /// globals for a target of `aspect`.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        aspect: f32,
    ) {
        self.data.rebuild(scene);
        let up = scene.up.normalize_or(Vec3::Z);
        for (m, data) in self.meshes.iter_mut().zip(&self.data.instances) {
            m.instances.write(device, queue, data);
        }
        self.lines.write(device, queue, &self.data.lines);

        let light = (up * 1.0
            + (scene.camera.eye - scene.camera.target).normalize_or_zero() * 0.6
            + up.any_orthonormal_vector() * 0.4)
            .normalize();
        let g = Globals {
            view_proj: Self::view_proj(scene, aspect).to_cols_array_2d(),
            light_dir: light.extend(0.0).into(),
            camera_pos: scene.camera.eye.extend(1.0).into(),
            params: [if self.encode_srgb { 1.0 } else { 0.0 }, 0.32, 0.0, 0.0],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));
    }

    /// Records the draws (after [`SceneRenderer::prepare`]).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_pipeline(&self.mesh_pipeline);
        for m in &self.meshes {
            if m.instances.len == 0 {
                continue;
            }
            pass.set_vertex_buffer(0, m.vertices.slice(..));
            pass.set_vertex_buffer(1, m.instances.buffer.slice(..));
            pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint16);
            pass.draw_indexed(0..m.index_count, 0, 0..m.instances.len);
        }
        if self.lines.len > 0 {
            pass.set_pipeline(&self.line_pipeline);
            pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
            pass.draw(0..self.lines.len, 0..1);
        }
    }

    /// Number of tether-link instances drawn in the last frame's single
    /// cylinder draw (tests and stats).
    pub fn instance_counts(&self) -> [u32; 4] {
        [
            self.meshes[0].instances.len,
            self.meshes[1].instances.len,
            self.meshes[2].instances.len,
            self.meshes[3].instances.len,
        ]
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::{Arrow, Ball, Ground, Polyline, Segment, Vehicle};

    const RED: Color = [1.0, 0.0, 0.0, 1.0];

    fn scene() -> Scene {
        let mut s = Scene::empty(Vec3::Z);
        s.segments = vec![
            Segment {
                a: Vec3::ZERO,
                b: Vec3::new(0.0, 0.0, 1.0),
                radius: 0.1,
                color: RED,
            },
            Segment {
                a: Vec3::new(0.0, 0.0, 1.0),
                b: Vec3::new(1.0, 0.0, 1.0),
                radius: 0.1,
                color: RED,
            },
        ];
        s.balls = vec![Ball {
            center: Vec3::new(1.0, 2.0, 3.0),
            radius: 0.5,
            color: RED,
        }];
        s.arrows = vec![Arrow {
            from: Vec3::ZERO,
            to: Vec3::new(0.0, 1.0, 0.0),
            radius: 0.01,
            color: RED,
        }];
        s.lines = vec![Polyline {
            points: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            color: [0.0, 0.0, 1.0, 0.8],
            fade: true,
        }];
        s
    }

    #[test]
    fn each_scene_item_becomes_its_instances() {
        let d = instances(&scene());
        let counts = d.instances.each_ref().map(Vec::len);
        // 2 links + 1 arrow shaft; 1 ball; no body; 1 arrow head.
        assert_eq!(counts, [3, 1, 0, 1]);
        // A link: the cylinder's z column spans a → b, its origin is a.
        let link = d.instances[CYLINDER][1].model;
        assert_eq!(link[2][..3], [1.0, 0.0, 0.0]);
        assert_eq!(link[3], [0.0, 0.0, 1.0, 1.0]);
        // A ball: scaled by its radius, at its centre.
        let ball = d.instances[SPHERE][0].model;
        assert_eq!((ball[0][0], ball[1][1], ball[2][2]), (0.5, 0.5, 0.5));
        assert_eq!(ball[3], [1.0, 2.0, 3.0, 1.0]);
        // A faded polyline of 3 points: 2 segments, alpha 0 → 0.8.
        assert_eq!(d.lines.len(), 4);
        assert_eq!(d.lines[0].color[3], 0.0);
        assert!((d.lines[3].color[3] - 0.8).abs() < 1e-6);
        assert_eq!(d.lines[3].position, [0.0, 1.0, 0.0]);
    }

    #[test]
    fn the_vehicle_and_the_ground_have_their_parts() {
        let mut s = Scene::empty(Vec3::Z);
        s.vehicle = Some(Vehicle {
            position: Vec3::new(0.0, 0.0, 2.0),
            world_from_body: Mat3::IDENTITY,
            arm_length: 0.25,
            rotor_angle: 0.3,
            body_color: RED,
            rotor_color: RED,
            show_axes: false,
        });
        s.ground = Some(Ground {
            half_size: 1.0,
            spacing: 0.5,
            color: RED,
            shift: Vec3::ZERO,
        });
        let d = instances(&s);
        // 4 arms and 4 rotor discs; a body and 4 blades.
        assert_eq!(d.instances.each_ref().map(Vec::len), [8, 0, 5, 0]);
        // Ground: lines at −1, −0.5, 0, 0.5, 1 in both directions.
        assert_eq!(d.lines.len(), 5 * 2 * 2);
        if let Some(v) = &mut s.vehicle {
            v.show_axes = true;
        }
        assert_eq!(instances(&s).instances[CYLINDER].len(), 8 + 3);
        // Rebuilding replaces, it does not append.
        let mut again = d.clone();
        again.rebuild(&scene());
        assert_eq!(again, instances(&scene()));
    }
}
