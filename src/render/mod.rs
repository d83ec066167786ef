//! The renderer (wgpu only): a plain [`scene::Scene`] in, pixels out. It
//! knows nothing of the physics or of the window around it.

pub mod gpu;
pub mod mesh;
pub mod offscreen;
pub mod overlay;
pub mod renderer;
pub mod scene;
