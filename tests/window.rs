//! The real window under Xvfb with the software adapter: the app starts,
//! renders a few hundred frames, screenshots its own frame, and the picture
//! holds both the 3D view and the panel.

mod common;

use std::process::Command;

#[test]
fn window_under_xvfb_shows_the_view_and_the_panel() {
    if Command::new("xvfb-run").arg("--help").output().is_err() {
        // .ci/run installs xvfb, so there this test always runs; a
        // developer without it opts out explicitly.
        assert!(
            std::env::var_os("TETHERQUAD_SKIP_WINDOW_TEST").is_some(),
            "xvfb-run is not installed: apt-get install xvfb xauth, or set \
             TETHERQUAD_SKIP_WINDOW_TEST=1 to skip the window test"
        );
        println!("skipped: xvfb-run is not installed and TETHERQUAD_SKIP_WINDOW_TEST is set");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("shot.png");
    let o = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_tetherquad"))
        .arg("--screenshot")
        .arg(&shot)
        .args(["--exit-after-frames", "200"])
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "the app failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let img = image::open(&shot).expect("a screenshot").to_rgba8();
    assert_eq!((img.width(), img.height()), (1280, 800));
    // The panel: egui's dark panel fill with text in it (many shades).
    let panel: Vec<_> = (0..280)
        .flat_map(|x| (0..780).map(move |y| (x, y)))
        .map(|(x, y)| *img.get_pixel(x, y))
        .collect();
    let bright = panel
        .iter()
        .filter(|p| p[0] > 150 && p[1] > 150 && p[2] > 150)
        .count();
    assert!(bright > 500, "no panel text ({bright} bright pixels)");
    // The 3D view: the sky (between the zenith's colour, sRGB (23, 26, 33),
    // and the horizon's, (54, 60, 72): bluish greys), the ground (a neutral
    // grey, darker than the horizon's), and the tether, whose tension
    // colours (blue, green, amber) are saturated where the grid is grey.
    let view: Vec<_> = (320..900)
        .flat_map(|x| (0..800).map(move |y| (x, y)))
        .map(|(x, y)| *img.get_pixel(x, y))
        .collect();
    let sky = view
        .iter()
        .filter(|p| {
            let c = [p[0] as i32, p[1] as i32, p[2] as i32];
            (17..=60).contains(&c[0])
                && (20..=66).contains(&c[1])
                && (27..=78).contains(&c[2])
                && c[2] > c[0] + 4
        })
        .count();
    let ground = view
        .iter()
        .filter(|p| {
            let (hi, lo) = (
                p[0].max(p[1]).max(p[2]) as i32,
                p[0].min(p[1]).min(p[2]) as i32,
            );
            hi - lo < 10 && (25..=80).contains(&hi)
        })
        .count();
    assert!(
        sky > view.len() / 20 && ground > view.len() / 10 && sky + ground > view.len() / 3,
        "the 3D view's background is missing (sky {sky}, ground {ground} of {})",
        view.len()
    );
    let saturated = view
        .iter()
        .filter(|p| {
            let (hi, lo) = (
                p[0].max(p[1]).max(p[2]) as i32,
                p[0].min(p[1]).min(p[2]) as i32,
            );
            hi - lo > 90
        })
        .count();
    assert!(
        saturated > 300,
        "no tether in the view ({saturated} saturated pixels)"
    );
}

/// The record button under Xvfb, pressed with xdotool (a held press: a
/// plain click lands within one frame and egui can miss it), then pressed
/// again to stop: the MP4 appears in the current folder under its default
/// name, and ffprobe finds frames of the 3D view's size (the window's
/// height; narrower than the window by the two side panels).
#[test]
fn the_record_button_under_xvfb_writes_the_view_as_mp4() {
    let have = |tool: &str| Command::new(tool).arg("--help").output().is_ok();
    if !(have("xvfb-run") && have("xdotool") && have("ffprobe")) {
        assert!(
            std::env::var_os("TETHERQUAD_SKIP_WINDOW_TEST").is_some(),
            "xvfb-run, xdotool or ffprobe is missing: apt-get install xvfb xauth xdotool \
             ffmpeg, or set TETHERQUAD_SKIP_WINDOW_TEST=1 to skip the window tests"
        );
        println!("skipped: a tool is missing and TETHERQUAD_SKIP_WINDOW_TEST is set");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // The "record view" button of the panel at 1280 × 800 (the Record
    // section is open by default, under the status, the message area and
    // the run controls). The wall-clock time of each press goes to a file.
    let press = "date +%s.%N >> presses; xdotool mousemove 160 429 mousedown 1; sleep 0.3; xdotool mouseup 1";
    let script = format!(
        "\"$APP\" & pid=$!; xdotool search --sync --name tetherquad >/dev/null; sleep 4; \
         {press}; sleep 4; {press}; sleep 3; kill $pid; wait $pid; exit 0"
    );
    let o = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24", "sh", "-c", &script])
        .env("APP", env!("CARGO_BIN_EXE_tetherquad"))
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let mp4 = dir.path().join("tetherquad-view-001.mp4");
    assert!(
        mp4.exists(),
        "no recording: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (width, height, frames) = common::probe(&mp4);
    assert_eq!(height, 800);
    assert!(
        (400..1000).contains(&width),
        "the view between the panels: {width}"
    );
    // About 4 s of frames at a few frames per second at least.
    assert!(frames >= 8, "{frames} frames");
    // The video lasts as long as the time between the presses (its frames
    // are stamped with the wall clock), within 10 %.
    let presses: Vec<f64> = std::fs::read_to_string(dir.path().join("presses"))
        .unwrap()
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect();
    let wall = presses[1] - presses[0];
    let duration = probe_duration(&mp4);
    assert!(
        (duration - wall).abs() < 0.1 * wall,
        "the video lasts {duration:.2} s, the presses were {wall:.2} s apart"
    );
    // Its frames carry the overlay and the colour bar, as `render`'s do: the
    // first frame, decoded by ffmpeg, has light text on the dark box at the
    // top left, and the bar's red top and blue bottom at the right.
    let png = dir.path().join("first.png");
    let ok = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(&mp4)
        .args(["-frames:v", "1"])
        .arg(&png)
        .status()
        .unwrap();
    assert!(ok.success());
    let img = image::open(&png).unwrap().to_rgb8();
    let light = (10..300)
        .flat_map(|x| (10..60).map(move |y| (x, y)))
        .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|c| *c > 180))
        .count();
    assert!(
        light > 150,
        "no overlay text in the video ({light} light pixels)"
    );
    // The bar: BAR_MARGIN + BAR_WIDTH / 2 from the right, 30–190 px down.
    let x = width - 16 - 7;
    let top = img.get_pixel(x, 36).0;
    let bottom = img.get_pixel(x, 184).0;
    assert!(
        top[0] > 150 && top[2] < 120,
        "the bar's top is not red: {top:?}"
    );
    assert!(
        bottom[2] > 150 && bottom[0] < 120,
        "the bar's bottom is not blue: {bottom:?}"
    );
}

/// ffprobe's duration of the file, s.
fn probe_duration(path: &std::path::Path) -> f64 {
    let o = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-show_entries",
            "format=duration",
            "-of",
            "default=nw=1:nk=1",
        ])
        .arg(path)
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout)
        .trim()
        .parse()
        .unwrap_or_else(|_| {
            panic!(
                "no duration from ffprobe: {}",
                String::from_utf8_lossy(&o.stdout)
            )
        })
}
