//! The renderer (wgpu only): a plain [`scene::Scene`] in, pixels out. It
//! knows nothing of the physics or of the window around it.

pub mod draw_data;
pub mod egui_pass;
pub mod gpu;
pub mod mesh;
pub mod offscreen;
pub mod overlay;
pub mod panel_cache;
pub mod readback;
pub mod renderer;
pub mod scene;
