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
    /// The file's frame rate.
    pub fps: f64,
    started: std::time::Instant,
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
            fps,
            started: std::time::Instant::now(),
        })
    }

    /// [`Self::push_at`] the wall-clock time since the recording began.
    pub fn push_now(&mut self, frame: Frame) -> Result<u64> {
        let elapsed = self.started.elapsed();
        self.push_at(frame, elapsed)
    }

    /// Queues the view shown `elapsed` after the recording began, as many
    /// times as the file's constant frame rate needs by then ([`copies_due`]):
    /// held while the window is slower than the file's rate, dropped while
    /// it is faster, so that the video plays at the speed of the window.
    /// Returns the copies queued.
    pub fn push_at(&mut self, frame: Frame, elapsed: std::time::Duration) -> Result<u64> {
        let n = copies_due(self.frames, elapsed.as_secs_f64(), self.fps);
        for _ in 1..n {
            self.push(frame.clone())?;
        }
        if n > 0 {
            self.push(frame)?;
        }
        Ok(n)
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

/// How many copies of the view shown `elapsed_s` seconds into a recording
/// at `fps` are due when `written` frames are in the file: frame k of the
/// file shows what the window showed at k/fps, so `floor(elapsed_s·fps) + 1`
/// frames are due by then.
pub fn copies_due(written: u64, elapsed_s: f64, fps: f64) -> u64 {
    let due = (elapsed_s.max(0.0) * fps).floor() as u64 + 1;
    due.saturating_sub(written)
}

/// The frame rate to record at: the window's, rounded, within 5–60.
pub fn record_fps(frame_ms: f64) -> f64 {
    if frame_ms.is_finite() && frame_ms > 0.0 {
        (1000.0 / frame_ms).round().clamp(5.0, 60.0)
    } else {
        30.0
    }
}

/// The message of a finished recording: its path, frames, size in pixels
/// and the file's real size on disk (read back, not estimated).
pub fn saved_message(path: &Path, frames: u64, size: (u32, u32)) -> String {
    let bytes = std::fs::metadata(path).map(|m| m.len());
    let on_disk = match bytes {
        Ok(b) if b >= 1 << 20 => format!("{:.1} MB", b as f64 / (1u64 << 20) as f64),
        Ok(b) if b >= 1 << 10 => format!("{:.0} kB", b as f64 / (1u64 << 10) as f64),
        Ok(b) => format!("{b} B"),
        Err(_) => "size unknown".into(),
    };
    format!(
        "saved {} ({frames} frames, {}x{}, {on_disk})",
        path.display(),
        size.0,
        size.1
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_saved_message_gives_the_files_real_size() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.gif");
        std::fs::write(&p, vec![0u8; 3 * 1024 * 1024 + 200_000]).unwrap();
        let m = super::saved_message(&p, 12, (640, 360));
        assert!(m.ends_with("(12 frames, 640x360, 3.2 MB)"), "{m}");
        std::fs::write(&p, vec![0u8; 5000]).unwrap();
        assert!(super::saved_message(&p, 1, (2, 2)).ends_with("5 kB)"));
        std::fs::write(&p, b"abc").unwrap();
        assert!(super::saved_message(&p, 1, (2, 2)).ends_with("3 B)"));
    }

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
        // 30 fps from a window at 60 fps: every other frame; at 12 fps:
        // each frame two or three times; the first frame at once.
        assert_eq!(copies_due(0, 0.0, 30.0), 1);
        let run = |window_fps: f64, frames: u32| -> Vec<u64> {
            let mut written = 0;
            (0..frames)
                .map(|k| {
                    let n = copies_due(written, f64::from(k) / window_fps, 30.0);
                    written += n;
                    n
                })
                .collect()
        };
        assert_eq!(run(60.0, 6), vec![1, 0, 1, 0, 1, 0]);
        assert_eq!(run(12.0, 5), vec![1, 2, 3, 2, 3]);
        assert_eq!(
            run(12.0, 13).iter().sum::<u64>(),
            31,
            "1 s: 30 frames and the first"
        );
        assert_eq!(record_fps(0.0), 30.0);
        assert_eq!(record_fps(1.0), 60.0);
    }
}
