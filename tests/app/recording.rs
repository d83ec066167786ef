//! The record button's encoder: frame counts (ffprobe) and the window's speed.

use super::*;

/// The record button's encoder: N frames make an MP4 of N frames of the
/// view's size (ffprobe, not our code, counts them) and a GIF of N frames;
/// nothing is under the final name before the end; a bad place is one line.
#[test]
fn recording_n_frames_writes_an_mp4_and_a_gif_of_n_frames() {
    use tetherquad::app::record::{Format, Recorder};
    use tetherquad::render::offscreen::Frame;
    let dir = tempfile::tempdir().unwrap();
    let (w, h, n) = (96u32, 64u32, 12u8);
    let frame = |k: u8| Frame {
        width: w,
        height: h,
        rgba: [k * 20, 255 - k * 20, 128, 255].repeat((w * h) as usize),
    };
    for format in [Format::Mp4, Format::Gif] {
        let path = dir.path().join(format!("view.{}", format.extension()));
        let mut r = Recorder::start(&path, format, (w, h), 25.0).unwrap();
        for k in 0..n {
            r.push(frame(k)).unwrap();
        }
        assert!(!path.exists(), "only complete files get the final name");
        assert_eq!(r.finish().unwrap(), u64::from(n));
        match format {
            Format::Mp4 => assert_eq!(probe(&path), (w, h, u32::from(n))),
            Format::Gif => {
                use image::AnimationDecoder;
                let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
                let frames = image::codecs::gif::GifDecoder::new(file)
                    .unwrap()
                    .into_frames()
                    .collect_frames()
                    .unwrap();
                assert_eq!(frames.len(), usize::from(n));
                assert_eq!(frames[0].buffer().dimensions(), (w, h));
            }
        }
    }
    let mut r = Recorder::start(&dir.path().join("v.mp4"), Format::Mp4, (w, h), 25.0).unwrap();
    let e = r.push(Frame {
        width: 2,
        height: 2,
        rgba: vec![0; 16],
    });
    assert!(e.is_err_and(|e| e.to_string().contains("changed size")));
    let bad = Recorder::start(&dir.path().join("no/such/v.gif"), Format::Gif, (w, h), 25.0)
        .and_then(|mut r| {
            r.push(frame(0))?;
            r.finish()
        });
    let msg = format!("{:#}", bad.unwrap_err());
    assert!(!msg.contains('\n') && msg.contains("v.gif"), "{msg}");
}

/// A recording keeps the speed of the window: frames held while the
/// window is slower than the file's rate, dropped while it is faster
/// (ffprobe counts the file's frames: 1 s at 25 fps is 26 frames).
#[test]
fn a_recording_plays_at_the_speed_of_the_window() {
    use std::time::Duration;
    use tetherquad::app::record::{Format, Recorder};
    use tetherquad::render::offscreen::Frame;
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (64u32, 48u32);
    let frame = || Frame {
        width: w,
        height: h,
        rgba: [40, 200, 90, 255].repeat((w * h) as usize),
    };
    for (window_fps, seconds) in [(10.0, 1.0), (60.0, 1.0), (25.0, 2.0)] {
        let path = dir.path().join(format!("v{window_fps}.mp4"));
        let mut r = Recorder::start(&path, Format::Mp4, (w, h), 25.0).unwrap();
        let shown = (seconds * window_fps) as u32;
        let mut queued = 0;
        for k in 0..=shown {
            let at = Duration::from_secs_f64(f64::from(k) / window_fps);
            queued += r.push_at(frame(), at).unwrap();
        }
        let expected = (seconds * 25.0) as u64 + 1;
        assert_eq!(queued, expected, "window at {window_fps} fps");
        assert_eq!(r.finish().unwrap(), expected);
        assert_eq!(
            probe(&path),
            (w, h, expected as u32),
            "window at {window_fps} fps"
        );
    }
}
