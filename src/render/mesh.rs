//! Unit meshes instanced by the renderer: cylinder (z ∈ [0, 1], radius 1),
//! sphere (radius 1), cube (half-size 1) and cone (base z = 0, apex z = 1).

use bytemuck::{Pod, Zeroable};
use std::f32::consts::TAU;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

/// An indexed triangle mesh on the CPU.
pub struct MeshData {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u16>,
}

fn v(p: [f32; 3], n: [f32; 3]) -> Vertex {
    Vertex {
        position: p,
        normal: n,
    }
}

pub fn cylinder(segments: u16) -> MeshData {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for k in 0..=segments {
        let a = TAU * k as f32 / segments as f32;
        let (s, c) = a.sin_cos();
        vertices.push(v([c, s, 0.0], [c, s, 0.0]));
        vertices.push(v([c, s, 1.0], [c, s, 0.0]));
    }
    for k in 0..segments {
        let i = 2 * k;
        indices.extend_from_slice(&[i, i + 2, i + 1, i + 1, i + 2, i + 3]);
    }
    for (z, nz) in [(0.0f32, -1.0f32), (1.0, 1.0)] {
        let center = vertices.len() as u16;
        vertices.push(v([0.0, 0.0, z], [0.0, 0.0, nz]));
        for k in 0..=segments {
            let a = TAU * k as f32 / segments as f32;
            let (s, c) = a.sin_cos();
            vertices.push(v([c, s, z], [0.0, 0.0, nz]));
        }
        for k in 0..segments {
            let (p, q) = (center + 1 + k, center + 2 + k);
            if nz > 0.0 {
                indices.extend_from_slice(&[center, p, q]);
            } else {
                indices.extend_from_slice(&[center, q, p]);
            }
        }
    }
    MeshData { vertices, indices }
}

pub fn sphere(rings: u16, segments: u16) -> MeshData {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for r in 0..=rings {
        let th = std::f32::consts::PI * r as f32 / rings as f32;
        let (st, ct) = th.sin_cos();
        for k in 0..=segments {
            let ph = TAU * k as f32 / segments as f32;
            let (sp, cp) = ph.sin_cos();
            let p = [st * cp, st * sp, ct];
            vertices.push(v(p, p));
        }
    }
    let w = segments + 1;
    for r in 0..rings {
        for k in 0..segments {
            let i = r * w + k;
            indices.extend_from_slice(&[i, i + w, i + 1, i + 1, i + w, i + w + 1]);
        }
    }
    MeshData { vertices, indices }
}

pub fn cube() -> MeshData {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
    ];
    for (n, a, b) in faces {
        let base = vertices.len() as u16;
        for (sa, sb) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = [
                n[0] + a[0] * sa + b[0] * sb,
                n[1] + a[1] * sa + b[1] * sb,
                n[2] + a[2] * sa + b[2] * sb,
            ];
            vertices.push(v(p, n));
        }
        indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    MeshData { vertices, indices }
}

pub fn cone(segments: u16) -> MeshData {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let slope = 1.0f32 / 2f32.sqrt();
    for k in 0..=segments {
        let a = TAU * k as f32 / segments as f32;
        let (s, c) = a.sin_cos();
        vertices.push(v([c, s, 0.0], [c * slope, s * slope, slope]));
        vertices.push(v([0.0, 0.0, 1.0], [c * slope, s * slope, slope]));
    }
    for k in 0..segments {
        let i = 2 * k;
        indices.extend_from_slice(&[i, i + 2, i + 1]);
    }
    let center = vertices.len() as u16;
    vertices.push(v([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]));
    for k in 0..=segments {
        let a = TAU * k as f32 / segments as f32;
        let (s, c) = a.sin_cos();
        vertices.push(v([c, s, 0.0], [0.0, 0.0, -1.0]));
    }
    for k in 0..segments {
        indices.extend_from_slice(&[center, center + 2 + k, center + 1 + k]);
    }
    MeshData { vertices, indices }
}
