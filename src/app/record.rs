//! Recording the 3D view: frames go to an encoder thread (MP4 through
//! ffmpeg, or GIF: [`crate::io::video`]), so that encoding does not cost
//! the window its frame rate, and the file appears under its final name
//! only when complete. Default file names, numbered, in the current folder.

use crate::io::video::{GifSink, VideoSink};
use crate::render::offscreen::Frame;
use anyhow::{Result, anyhow};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, SyncSender};
use std::thread::JoinHandle;

/// What the view is recorded to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Mp4,
    Gif,
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Mp4 => "mp4",
            Format::Gif => "gif",
        }
    }
}

enum Sink {
    Video(VideoSink),
    Gif(GifSink),
}

/// Frames queued for the encoder at most; the window waits beyond.
pub const RECORD_QUEUE: usize = 4;

/// A recording in progress.
pub struct Recorder {
    tx: Option<SyncSender<Frame>>,
    handle: Option<JoinHandle<Result<()>>>,
    pub path: PathBuf,
    pub size: (u32, u32),
    pub frames: u64,
}

impl Recorder {
    /// Starts writing `path` with frames of `size`, played at `fps`.
    pub fn start(path: &Path, format: Format, size: (u32, u32), fps: f64) -> Result<Self> {
        if size.0 == 0 || size.1 == 0 {
            return Err(anyhow!("the view is empty: nothing to record"));
        }
        let mut sink = match format {
            Format::Mp4 => Sink::Video(VideoSink::start(path, size, fps)?),
            Format::Gif => Sink::Gif(GifSink::start(path, fps)?),
        };
        let (tx, rx) = mpsc::sync_channel::<Frame>(RECORD_QUEUE);
        let handle =
            std::thread::Builder::new()
                .name("record".into())
                .spawn(move || -> Result<()> {
                    for f in rx {
                        match &mut sink {
                            Sink::Video(v) => v.push(&f)?,
                            Sink::Gif(g) => g.push(&f)?,
                        }
                    }
                    match sink {
                        Sink::Video(v) => v.finish(),
                        Sink::Gif(g) => g.finish(),
                    }
                })?;
        Ok(Self {
            tx: Some(tx),
            handle: Some(handle),
            path: path.to_path_buf(),
            size,
            frames: 0,
        })
    }

    /// Queues a frame (of the recording's size).
    pub fn push(&mut self, frame: Frame) -> Result<()> {
        if (frame.width, frame.height) != self.size {
            return Err(anyhow!(
                "the view changed size ({}x{} to {}x{})",
                self.size.0,
                self.size.1,
                frame.width,
                frame.height
            ));
        }
        let sent = self.tx.as_ref().map(|tx| tx.send(frame).is_ok());
        if sent != Some(true) {
            // The encoder stopped: its error comes with `finish`.
            return Err(anyhow!("the encoder stopped"));
        }
        self.frames += 1;
        Ok(())
    }

    /// Ends the recording: waits for the encoder, renames the file into
    /// place. Returns the frames written.
    pub fn finish(mut self) -> Result<u64> {
        drop(self.tx.take());
        let h = self
            .handle
            .take()
            .ok_or_else(|| anyhow!("recording already finished"))?;
        h.join()
            .map_err(|_| anyhow!("the encoder thread panicked"))??;
        Ok(self.frames)
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        drop(self.tx.take());
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// `dir/STEM-001.EXT`, or the next number not taken yet.
pub fn next_free_name(dir: &Path, stem: &str, ext: &str) -> PathBuf {
    (1..100_000)
        .map(|k| dir.join(format!("{stem}-{k:03}.{ext}")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| dir.join(format!("{stem}.{ext}")))
}

/// The frame rate to record at: the window's, rounded, within 5–60.
pub fn record_fps(frame_ms: f64) -> f64 {
    if frame_ms.is_finite() && frame_ms > 0.0 {
        (1000.0 / frame_ms).round().clamp(5.0, 60.0)
    } else {
        30.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_count_up_past_existing_files() {
        let dir = tempfile::tempdir().unwrap();
        let a = next_free_name(dir.path(), "run", "csv");
        assert_eq!(a, dir.path().join("run-001.csv"));
        std::fs::write(&a, "").unwrap();
        assert_eq!(
            next_free_name(dir.path(), "run", "csv"),
            dir.path().join("run-002.csv")
        );
        assert_eq!(record_fps(40.0), 25.0);
        assert_eq!(record_fps(0.0), 30.0);
        assert_eq!(record_fps(1.0), 60.0);
    }
}
