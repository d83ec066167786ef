//! PNG encoding of rendered frames (the `render` command, the window's
//! screenshot, the benchmarks).

use crate::render::offscreen::Frame;

/// Encodes a frame as PNG bytes (fast compression: encoding runs per frame).
pub fn encode_png(frame: &Frame) -> image::ImageResult<Vec<u8>> {
    let mut out = Vec::new();
    let enc = image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Adaptive,
    );
    image::ImageEncoder::write_image(
        enc,
        &frame.rgba,
        frame.width,
        frame.height,
        image::ExtendedColorType::Rgba8,
    )?;
    Ok(out)
}
