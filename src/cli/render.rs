//! `tetherquad render SCENARIO --out DIR [--fps F] [--size WxH] [--frames N]
//! [--video FILE.mp4] [--gif FILE.gif] [--verbose]`: the run rendered
//! offscreen, one frame per 1/F s of simulated time.
//!
//! PNG encoding runs on worker threads fed by a bounded channel, so the
//! render loop never waits on it (unless the workers fall behind by more
//! than the channel's depth). Every PNG is written under a temporary name
//! and renamed.

pub use crate::io::video::gif_delay_cs;
use crate::io::video::{GifSink, VideoSink};
use crate::io::{AtomicFile, encode_png};
use crate::physics::scenario::Scenario;
use crate::physics::sim::Simulation;
use crate::render::offscreen::{Frame, Offscreen, OffscreenOptions};
use crate::view::{Playback, ScenarioView, ViewOptions};
use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc;

/// Options of the `render` command.
#[derive(Clone, Debug, clap::Args)]
pub struct RenderArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Frames per second of simulated time.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub fps: f64,
    /// Frame size WxH in pixels.
    #[arg(long, default_value = "640x360", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Render at most N frames.
    #[arg(long)]
    pub frames: Option<u64>,
    /// Also stream the frames to ffmpeg into an MP4 file.
    #[arg(long)]
    pub video: Option<PathBuf>,
    /// Also write an animated GIF.
    #[arg(long)]
    pub gif: Option<PathBuf>,
    /// Print the adapter chosen and notes on the scenario.
    #[arg(long)]
    pub verbose: bool,
    /// Multisampling: auto (4× on hardware adapters, off on software ones), on, off.
    #[arg(long, default_value = "auto")]
    pub msaa: crate::render::gpu::Msaa,
}

/// Parses `WxH`.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size must be WxH (e.g. 640x360), got {s:?}"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("bad width in {s:?}"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("bad height in {s:?}"))?;
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        return Err(format!(
            "size must be between 1x1 and 8192x8192, got {w}x{h}"
        ));
    }
    Ok((w, h))
}

fn write_png(path: &Path, frame: &Frame) -> Result<()> {
    let bytes = encode_png(frame)?;
    let mut f =
        AtomicFile::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    f.write_all(&bytes)?;
    f.commit()
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Runs the scenario and hands each frame (index, time, image) to `sink`.
pub fn render_frames(
    scenario: &Scenario,
    fps: f64,
    size: (u32, u32),
    max_frames: Option<u64>,
    verbose: bool,
    msaa: crate::render::gpu::Msaa,
    mut sink: impl FnMut(u64, &Frame) -> Result<()>,
) -> Result<u64> {
    crate::physics::run::prepare_lqr_verbose(scenario)?;
    let mut sim = Simulation::from_scenario(scenario)?;
    let mut offscreen = Offscreen::new(OffscreenOptions {
        width: size.0,
        height: size.1,
        prefer_software: false,
        msaa,
    })?;
    if verbose {
        eprintln!(
            "tetherquad: adapter: {} (MSAA {}×)",
            offscreen.adapter_info(),
            offscreen.samples()
        );
    }
    let view = ScenarioView::new(scenario);
    let camera = view.default_camera_for(size.0 as f32 / size.1.max(1) as f32);
    let opts = ViewOptions::from_config(&scenario.view);
    let total =
        ((scenario.duration * fps + 1e-9).floor() as u64 + 1).min(max_frames.unwrap_or(u64::MAX));
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames ({per_sec}, eta {eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut playback = Playback::new();
    let mut sample = sim.sample();
    for k in 0..total {
        playback
            .advance(&mut sim, k as f64 / fps)
            .map_err(|e| anyhow::anyhow!("render: {e}"))?;
        sim.sample_into(&mut sample);
        playback.observe(&sample);
        let scene = playback.scene(&view, &sample, &opts, camera);
        let frame = offscreen.render(&scene, Some(&view.overlay(&sample, &opts, camera)))?;
        sink(k, &frame)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(total)
}

/// The `render` command.
pub fn render(a: &RenderArgs) -> Result<()> {
    if !(a.fps.is_finite() && a.fps > 0.0) {
        bail!("--fps must be > 0, got {}", a.fps);
    }
    if a.frames == Some(0) {
        bail!("--frames must be ≥ 1");
    }
    let scenario = Scenario::load(&a.scenario)?;
    for w in &scenario.warnings {
        eprintln!("tetherquad: warning: {}: {w}", a.scenario.display());
    }
    if a.verbose {
        for n in &scenario.notes {
            eprintln!("tetherquad: note: {}: {n}", a.scenario.display());
        }
    }
    // Check every output before rendering anything.
    for (flag, p) in [("--gif", &a.gif), ("--video", &a.video)] {
        if let Some(p) = p {
            let probe = crate::io::temp_name(p);
            std::fs::write(&probe, b"")
                .with_context(|| format!("{flag}: cannot write {}", p.display()))?;
            let _ = std::fs::remove_file(&probe);
        }
    }
    let mut video = match &a.video {
        Some(path) => Some(VideoSink::start(path, a.size, a.fps)?),
        None => None,
    };
    let mut gif = match &a.gif {
        Some(path) => Some(GifSink::start(path, a.fps)?),
        None => None,
    };
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the output directory {}", a.out.display()))?;
    let probe = a
        .out
        .join(format!(".tetherquad-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .with_context(|| format!("cannot write into {}", a.out.display()))?;
    let _ = std::fs::remove_file(&probe);
    // Frames of an earlier render would mix with this one's.
    let mut stale = 0;
    for e in std::fs::read_dir(&a.out)?.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let is_frame = name.len() == "frame_00000.png".len()
            && name.starts_with("frame_")
            && name.ends_with(".png")
            && name
                .get(6..11)
                .is_some_and(|d| d.bytes().all(|b| b.is_ascii_digit()));
        if is_frame && std::fs::remove_file(e.path()).is_ok() {
            stale += 1;
        }
    }
    if stale > 0 {
        eprintln!(
            "tetherquad: removed {stale} frames of an earlier render from {}",
            a.out.display()
        );
    }

    // PNG workers.
    let (tx, rx) = mpsc::sync_channel::<(PathBuf, Frame)>(8);
    let rx = std::sync::Arc::new(std::sync::Mutex::new(rx));
    let workers: Vec<_> = (0..std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2)
        .clamp(1, 4))
        .map(|_| {
            let rx = rx.clone();
            std::thread::spawn(move || -> Result<()> {
                loop {
                    let job = {
                        rx.lock()
                            .map_err(|_| anyhow::anyhow!("worker lock poisoned"))?
                            .recv()
                    };
                    let Ok((path, frame)) = job else {
                        return Ok(());
                    };
                    write_png(&path, &frame)?;
                }
            })
        })
        .collect();
    let result = render_frames(
        &scenario,
        a.fps,
        a.size,
        a.frames,
        a.verbose,
        a.msaa,
        |k, frame| {
            if let Some(v) = &mut video {
                v.push(frame)?;
            }
            if let Some(g) = &mut gif {
                g.push(frame)?;
            }
            tx.send((a.out.join(format!("frame_{k:05}.png")), frame.clone()))
                .map_err(|_| anyhow::anyhow!("PNG writer stopped"))?;
            Ok(())
        },
    );
    drop(tx);
    for w in workers {
        w.join()
            .map_err(|_| anyhow::anyhow!("a PNG writer panicked"))??;
    }
    let n = result?;
    if let Some(v) = video {
        v.finish()?;
    }
    if let Some(g) = gif {
        g.finish()?;
    }
    eprintln!(
        "tetherquad: wrote {n} frame{} to {}",
        if n == 1 { "" } else { "s" },
        a.out.display()
    );
    Ok(())
}
