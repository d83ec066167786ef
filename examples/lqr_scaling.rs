//! Time of the flexible controller's LQR gain against n (the Riccati
//! equation of (eqn LEOM), solved axis by axis, O(n³)):
//! `cargo run --release --example lqr_scaling [n …]` prints a table and the
//! fitted log–log slope. The default n reach `MAX_LINKS`, the most the
//! flexible law accepts.

use std::time::Instant;
use tetherquad::physics::controller::flexible::MAX_LINKS;
use tetherquad::physics::linearization::lqr_gain;
use tetherquad::physics::model::Model;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let ns = if args.is_empty() {
        vec![10, 25, 50, 100, 150, MAX_LINKS]
    } else {
        args
    };
    println!("| n | LQR gain, s |");
    println!("|---|---|");
    let mut pts = Vec::new();
    for (k, &n) in ns.iter().enumerate() {
        // A different q per n: the gain cache must not answer.
        let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0)?;
        let t0 = Instant::now();
        lqr_gain(&model, 1.0 + 1e-9 * k as f64, 1.0)?;
        let t = t0.elapsed().as_secs_f64();
        println!("| {n} | {t:.3} |");
        if n >= 25 {
            pts.push(((n as f64).ln(), t.ln()));
        }
    }
    if pts.len() >= 2 {
        let k = pts.len() as f64;
        let mx = pts.iter().map(|p| p.0).sum::<f64>() / k;
        let my = pts.iter().map(|p| p.1).sum::<f64>() / k;
        let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        println!("log–log slope for n ≥ 25: {slope:.2}");
    }
    Ok(())
}
