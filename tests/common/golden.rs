//! Golden images: a frame compared with `tests/golden/NAME` within a
//! tolerance (drivers differ in rasterization; never byte equality). A
//! missing golden fails; `UPDATE_GOLDEN=1` writes it, after the frame has
//! been checked by eye.

use tetherquad::render::offscreen::Frame;

/// Mean per-pixel error (max over channels) and the count of pixels off by
/// more than 48 levels.
pub fn compare(golden: &image::RgbaImage, frame: &Frame) -> (f64, usize) {
    assert_eq!(
        (golden.width(), golden.height()),
        (frame.width, frame.height)
    );
    let mut sum = 0.0f64;
    let mut bad = 0usize;
    for (a, b) in golden.as_raw().chunks(4).zip(frame.rgba.chunks(4)) {
        let d = (0..3)
            .map(|k| (a[k] as f64 - b[k] as f64).abs())
            .fold(0.0, f64::max);
        sum += d;
        if d > 48.0 {
            bad += 1;
        }
    }
    (sum / (frame.width * frame.height) as f64, bad)
}

/// The golden image `tests/golden/NAME`: a missing one fails, with the
/// command that writes it (CI never writes goldens).
pub fn golden(name: &str, frame: &Frame) -> image::RgbaImage {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    if std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        image::RgbaImage::from_raw(frame.width, frame.height, frame.rgba.clone())
            .unwrap()
            .save(&path)
            .unwrap();
        eprintln!(
            "golden image written to {} (UPDATE_GOLDEN=1)",
            path.display()
        );
    }
    match image::open(&path) {
        Ok(img) => img.to_rgba8(),
        Err(e) => panic!(
            "golden image {} is missing or unreadable ({e}); after checking the frame by eye, \
             write it with: UPDATE_GOLDEN=1 cargo test --test render --test picture golden",
            path.display()
        ),
    }
}

/// Mean error (max over channels) and pixels off by > 48 levels, over the
/// pixels where `mask` holds.
pub fn compare_in(
    golden: &image::RgbaImage,
    frame: &Frame,
    mask: impl Fn(u32, u32) -> bool,
) -> (f64, usize, usize) {
    let (mut sum, mut bad, mut count) = (0.0f64, 0usize, 0usize);
    for y in 0..frame.height {
        for x in 0..frame.width {
            if !mask(x, y) {
                continue;
            }
            let (a, b) = (golden.get_pixel(x, y).0, frame.pixel(x, y));
            let d = (0..3)
                .map(|k| (a[k] as f64 - b[k] as f64).abs())
                .fold(0.0, f64::max);
            sum += d;
            bad += usize::from(d > 48.0);
            count += 1;
        }
    }
    (sum / count.max(1) as f64, bad, count)
}
