//! Cost of one full-model RK4 step against n, on a log–log plot:
//! `cargo run --release --example scaling` writes docs/figures/scaling.png
//! and prints the times (best of 7 rounds each) and the fitted slope.

use plotters::prelude::*;
use std::time::Instant;
use tetherquad::physics::controller::{Controller, ControllerConfig, Mode, ModelKind};
use tetherquad::physics::model::Model;
use tetherquad::physics::sim::Simulation;
use tetherquad::physics::state::State;

fn step_time(n: usize) -> f64 {
    let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
    let mut s = State::upright(n);
    for (i, q) in s.q.iter_mut().enumerate() {
        *q = nalgebra::Vector3::new(1.0, 0.1 * (i as f64).sin(), -0.5).normalize();
    }
    let cfg = ControllerConfig::new(Mode::None, ModelKind::Full);
    let c = Controller::new(cfg, &model, &s).unwrap();
    let mut sim = Simulation::new(model, c, s, 1e-5);
    let steps = (200_000 / n).clamp(200, 20_000);
    for _ in 0..steps / 10 {
        sim.step().unwrap();
    }
    // The best of 7 rounds: on a shared (virtual) machine the others are
    // slowed by neighbours, not by the code.
    (0..7)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..steps {
                sim.step().unwrap();
            }
            t0.elapsed().as_secs_f64() / steps as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ns = [1usize, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000];
    let times: Vec<f64> = ns.iter().map(|&n| step_time(n)).collect();
    // Least-squares slope of log t against log n, n ≥ 5.
    let pts: Vec<(f64, f64)> = ns
        .iter()
        .zip(&times)
        .filter(|(n, _)| **n >= 5)
        .map(|(n, t)| ((*n as f64).ln(), t.ln()))
        .collect();
    let k = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / k,
        pts.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("| n | µs per RK4 step |");
    println!("|---|---|");
    for (n, t) in ns.iter().zip(&times) {
        println!("| {n} | {:.2} |", t * 1e6);
    }
    println!("log–log slope for n ≥ 5: {slope:.3}");

    let _ = plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::UBUNTU_LIGHT,
    );
    std::fs::create_dir_all("docs/figures")?;
    let (w, h) = (700u32, 450u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("One full-model RK4 step against n (slope {slope:.2})"),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((0.8f64..3000.0).log_scale(), (0.1f64..3000.0).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("links n")
            .y_desc("time per step (µs)")
            .label_style(("sans-serif", 14))
            .draw()?;
        let us: Vec<(f64, f64)> = ns
            .iter()
            .zip(&times)
            .map(|(n, t)| (*n as f64, t * 1e6))
            .collect();
        chart.draw_series(LineSeries::new(us.iter().copied(), BLUE.stroke_width(2)))?;
        chart.draw_series(us.iter().map(|p| Circle::new(*p, 4, BLUE.filled())))?;
        root.present()?;
    }
    image::RgbImage::from_raw(w, h, buf)
        .ok_or("buffer")?
        .save("docs/figures/scaling.png")?;
    println!("wrote docs/figures/scaling.png");
    Ok(())
}
