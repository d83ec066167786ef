//! Video sinks for rendered frames, below the front ends (the `render`
//! command and the window's record button both use them): raw RGBA frames
//! streamed to `ffmpeg` for MP4, and an animated GIF. Both appear under
//! their final name only when complete.

use crate::io::AtomicFile;
use crate::render::offscreen::Frame;
use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Raw RGBA frames streamed to `ffmpeg`.
pub struct VideoSink {
    child: std::process::Child,
    tmp: PathBuf,
    dest: PathBuf,
}

impl VideoSink {
    pub fn start(path: &Path, size: (u32, u32), fps: f64) -> Result<Self> {
        let tmp = crate::io::temp_name(path).with_extension("mp4");
        let child = std::process::Command::new("ffmpeg")
            .args([
                "-loglevel",
                "error",
                "-y",
                "-f",
                "rawvideo",
                "-pix_fmt",
                "rgba",
                "-s",
            ])
            .arg(format!("{}x{}", size.0, size.1))
            .arg("-r")
            .arg(format!("{fps}"))
            .args([
                "-i",
                "-",
                "-pix_fmt",
                "yuv420p",
                "-vf",
                "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            ])
            .arg(&tmp)
            .stdin(std::process::Stdio::piped())
            .spawn()
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound => anyhow::anyhow!(
                    "writing MP4 needs ffmpeg, which is not installed (apt-get install ffmpeg)"
                ),
                _ => anyhow::anyhow!("cannot start ffmpeg: {e}"),
            })?;
        crate::io::temp::register_temp(&tmp);
        Ok(Self {
            child,
            tmp,
            dest: path.to_path_buf(),
        })
    }

    pub fn push(&mut self, f: &Frame) -> Result<()> {
        let stdin = self
            .child
            .stdin
            .as_mut()
            .ok_or_else(|| anyhow::anyhow!("ffmpeg closed its input"))?;
        stdin
            .write_all(&f.rgba)
            .context("ffmpeg stopped reading frames")
    }

    pub fn finish(mut self) -> Result<()> {
        drop(self.child.stdin.take());
        let status = self.child.wait()?;
        if !status.success() {
            let _ = std::fs::remove_file(&self.tmp);
            bail!("ffmpeg failed ({status})");
        }
        std::fs::rename(&self.tmp, &self.dest)
            .with_context(|| format!("cannot write {}", self.dest.display()))?;
        crate::io::temp::unregister_temp(&self.tmp);
        Ok(())
    }
}

/// A writer into shared memory: the GIF encoder writes its trailer when it
/// is dropped, after which the bytes are written out atomically.
#[derive(Clone, Default)]
struct SharedBuf(std::sync::Arc<std::sync::Mutex<Vec<u8>>>);

impl Write for SharedBuf {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .map_err(|_| std::io::Error::other("poisoned"))?
            .extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// An animated GIF, encoded frame by frame.
pub struct GifSink {
    enc: image::codecs::gif::GifEncoder<SharedBuf>,
    buf: SharedBuf,
    dest: PathBuf,
    fps: f64,
    frames: u64,
}

/// The delay of GIF frame `k`, in the format's centiseconds: frame k is shown
/// from `round(100 k / fps)` to `round(100 (k + 1) / fps)`, so the delays
/// alternate (3, 3, 4 cs at 30 fps) and average exactly 1/fps.
pub fn gif_delay_cs(k: u64, fps: f64) -> u32 {
    let at = |k: u64| (k as f64 * 100.0 / fps).round();
    (at(k + 1) - at(k)) as u32
}

impl GifSink {
    pub fn start(path: &Path, fps: f64) -> Result<Self> {
        let buf = SharedBuf::default();
        let mut enc = image::codecs::gif::GifEncoder::new_with_speed(buf.clone(), 20);
        enc.set_repeat(image::codecs::gif::Repeat::Infinite)?;
        Ok(Self {
            enc,
            buf,
            dest: path.to_path_buf(),
            fps,
            frames: 0,
        })
    }

    pub fn push(&mut self, f: &Frame) -> Result<()> {
        let img = image::RgbaImage::from_raw(f.width, f.height, f.rgba.clone())
            .ok_or_else(|| anyhow::anyhow!("frame buffer has the wrong size"))?;
        let delay = image::Delay::from_numer_denom_ms(10 * gif_delay_cs(self.frames, self.fps), 1);
        self.frames += 1;
        self.enc
            .encode_frame(image::Frame::from_parts(img, 0, 0, delay))?;
        Ok(())
    }

    pub fn finish(self) -> Result<()> {
        drop(self.enc);
        let bytes =
            std::mem::take(&mut *self.buf.0.lock().map_err(|_| anyhow::anyhow!("poisoned"))?);
        let mut f = AtomicFile::create(&self.dest)
            .with_context(|| format!("cannot write {}", self.dest.display()))?;
        f.write_all(&bytes)?;
        f.commit()?;
        Ok(())
    }
}
