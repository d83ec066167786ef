//! Reading a rendered texture back to RGBA8: rows padded to 256 bytes on the
//! GPU side, the padding stripped here.

use super::gpu::GpuError;
use std::time::Duration;

/// A mappable buffer for one texture size, created once and reused.
pub struct Readback {
    buffer: wgpu::Buffer,
    padded_row: u32,
    width: u32,
    height: u32,
}

impl Readback {
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (4 * width).div_ceil(align) * align;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            buffer,
            padded_row,
            width,
            height,
        }
    }

    /// Width and height, pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Records the copy of `texture` (of this size) into the buffer.
    pub fn copy(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) {
        self.copy_region(encoder, texture, [0, 0]);
    }

    /// Records the copy of this size's rectangle of `texture` from `origin`
    /// (pixels, top left) into the buffer.
    pub fn copy_region(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        origin: [u32; 2],
    ) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: origin[0],
                    y: origin[1],
                    z: 0,
                },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for the copy (submitted as `index`) and returns RGBA8 rows, top
    /// to bottom; `bgra` swaps the channels of a BGRA texture.
    pub fn read(
        &self,
        device: &wgpu::Device,
        index: wgpu::SubmissionIndex,
        bgra: bool,
    ) -> Result<Vec<u8>, GpuError> {
        let slice = self.buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| drop(tx.send(r)));
        // lavapipe is slow: a generous timeout.
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: Some(Duration::from_secs(60)),
            })
            .map_err(|e| GpuError::Render(format!("device poll failed: {e}")))?;
        rx.recv()
            .map_err(|_| GpuError::Render("readback never completed".into()))?
            .map_err(|e| GpuError::Render(format!("readback failed: {e}")))?;
        let mut rgba = Vec::with_capacity((4 * self.width * self.height) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| GpuError::Render(format!("readback map: {e}")))?;
            for row in data
                .chunks_exact(self.padded_row as usize)
                .take(self.height as usize)
            {
                let row = &row[..4 * self.width as usize];
                if bgra {
                    for px in row.chunks_exact(4) {
                        rgba.extend_from_slice(&[px[2], px[1], px[0], px[3]]);
                    }
                } else {
                    rgba.extend_from_slice(row);
                }
            }
        }
        self.buffer.unmap();
        Ok(rgba)
    }
}
