//! `render` and the headless main command: frames with the expected pixels,
//! GIFs, video through ffmpeg, interrupted renders.

use super::*;

#[test]
fn render_writes_the_expected_non_blank_frames_for_the_paper_scenarios() {
    for (name, duration) in [
        ("fig2-taut-n1.toml", 10.0),
        ("fig3-taut-n5-T10.toml", 10.0),
        ("fig4-taut-n5-T20.toml", 10.0),
        ("fig5-flexible-n5.toml", 20.0),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let sc = format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
        let o = Command::new(BIN)
            .args(["render", &sc, "--fps", "0.5", "--size", "96x64", "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let expected = (duration * 0.5) as usize + 1;
        let mut files: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .collect();
        files.sort();
        assert_eq!(files.len(), expected, "{name}: {files:?}");
        for (k, f) in files.iter().enumerate() {
            assert_eq!(
                f.file_name().unwrap().to_string_lossy(),
                format!("frame_{k:05}.png")
            );
            let img = image::open(f).unwrap().to_rgba8();
            assert_eq!((img.width(), img.height()), (96, 64));
            let bg = *img.get_pixel(95, 63);
            let drawn = img.pixels().filter(|p| **p != bg).count();
            assert!(
                drawn > 96 * 64 / 50,
                "{name} frame {k} is blank ({drawn} pixels drawn)"
            );
            // The grey grid alone would pass the check above: the tether
            // (tension colours) or the vehicle must be there too.
            let colored = img
                .pixels()
                .filter(|p| {
                    let (hi, lo) = (
                        p[0].max(p[1]).max(p[2]) as i32,
                        p[0].min(p[1]).min(p[2]) as i32,
                    );
                    hi - lo > 80 || lo > 180
                })
                .count();
            assert!(
                colored >= 8,
                "{name} frame {k}: no tether or vehicle ({colored} pixels)"
            );
        }
    }
}

/// `render --gif` of Fig. 2 with these options; the decoded GIF frames.
fn render_gif(dir: &Path, fps: &str, frames: &str, size: &str) -> Vec<image::Frame> {
    let sc = format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let gif = dir.join("run.gif");
    let o = Command::new(BIN)
        .args([
            "render", &sc, "--fps", fps, "--frames", frames, "--size", size, "--out",
        ])
        .arg(dir.join("frames"))
        .arg("--gif")
        .arg(&gif)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let decoder = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap();
    image::AnimationDecoder::into_frames(decoder)
        .collect_frames()
        .unwrap()
}

#[test]
fn render_writes_a_gif_and_streams_video_to_ffmpeg_when_present() {
    let dir = tempfile::tempdir().unwrap();
    let sc = format!(
        "{}/assets/scenarios/fig2-taut-n1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let frames = render_gif(dir.path(), "2", "4", "64x48");
    assert_eq!(frames.len(), 4);

    let mp4 = dir.path().join("run.mp4");
    let o = Command::new(BIN)
        .args([
            "render", &sc, "--fps", "2", "--frames", "4", "--size", "64x48", "--out",
        ])
        .arg(dir.path().join("frames2"))
        .arg("--video")
        .arg(&mp4)
        .output()
        .unwrap();
    let has_ffmpeg = Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success());
    // .ci/run installs ffmpeg: there the video path always runs.
    assert!(
        has_ffmpeg || std::env::var_os("CI").is_none(),
        "CI must have ffmpeg (apt-get install ffmpeg)"
    );
    if has_ffmpeg {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // ffprobe, not our own code, counts the frames and reads the size.
        assert_eq!(common::probe(&mp4), (64, 48, 4));
    } else {
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && e.contains("ffmpeg") && e.lines().count() == 1,
            "{e}"
        );
        assert!(!mp4.exists());
    }
}

#[test]
fn without_a_display_the_main_command_renders_headless() {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&base(), "simulation", "duration", Some("0.2"));
    let sc = dir.path().join("short.toml");
    std::fs::write(&sc, text).unwrap();
    let o = Command::new(BIN)
        .arg(&sc)
        .current_dir(dir.path())
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    let first = e.lines().next().unwrap_or("");
    assert!(
        first.contains("no display") && first.contains("tetherquad-frames"),
        "{e}"
    );
    let frames = std::fs::read_dir(dir.path().join("tetherquad-frames"))
        .unwrap()
        .count();
    assert_eq!(frames, 7, "0.2 s at 30 fps plus the first frame");
    // --screenshot cannot work without a display: a one-line error.
    let o = Command::new(BIN)
        .arg("--screenshot")
        .arg(dir.path().join("s.png"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
}

#[test]
fn gif_frame_delays_average_exactly_one_over_fps() {
    let dir = tempfile::tempdir().unwrap();
    let frames = render_gif(dir.path(), "30", "6", "32x24");
    let delays_ms: Vec<u32> = frames
        .iter()
        .map(|f| {
            let (n, d) = f.delay().numer_denom_ms();
            n / d
        })
        .collect();
    // 6 frames at 30 fps: 200 ms, as 30, 40, 30, 30, 40, 30 ms.
    assert_eq!(delays_ms.iter().sum::<u32>(), 200, "{delays_ms:?}");
    assert!(
        delays_ms.iter().all(|d| *d == 30 || *d == 40),
        "{delays_ms:?}"
    );
}

/// An interrupted `render` keeps the frames it had finished (each a whole
/// PNG that decodes) and leaves no partial one.
#[test]
fn an_interrupted_render_keeps_its_finished_frames() {
    let dir = tempfile::tempdir().unwrap();
    let text = with(&base(), "simulation", "duration", Some("1000.0"));
    let sc = dir.path().join("long.toml");
    std::fs::write(&sc, text).unwrap();
    let frames = dir.path().join("frames");
    let mut child = Command::new(BIN)
        .arg("render")
        .arg(&sc)
        .arg("--out")
        .arg(&frames)
        .args(["--size", "160x90", "--fps", "10"])
        .spawn()
        .unwrap();
    let pngs = || -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(&frames)
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        v.sort();
        v
    };
    let start = std::time::Instant::now();
    while pngs()
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .count()
        < 3
    {
        assert!(start.elapsed().as_secs() < 60, "no frames appeared");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let sent = Command::new("sh")
        .arg("-c")
        .arg(format!("kill -TERM {}", child.id()))
        .status();
    assert!(sent.is_ok_and(|s| s.success()));
    let status = child.wait().unwrap();
    assert!(!status.success());
    let left = pngs();
    assert!(left.len() >= 3, "{left:?}");
    for (k, p) in left.iter().enumerate() {
        assert_eq!(
            p.file_name().unwrap().to_string_lossy(),
            format!("frame_{k:05}.png"),
            "only finished frames, numbered from 0: {left:?}"
        );
        let img = image::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!((img.width(), img.height()), (160, 90));
    }
}
