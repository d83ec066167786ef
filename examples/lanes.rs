//! A lane group of free chains of n links (four, or eight in a build for
//! AVX-512 or with `--features lanes8`; 1 s at dt = 1e-3), stepped one by
//! one and in SIMD lanes (issue 23), with the wall time of each; the rows
//! of both are checked equal bit for bit.
//!
//!     cargo run --release --example lanes -- [N] [--alone | --lanes]
//!
//! `--alone` or `--lanes` runs only that one (for a profiler:
//! `valgrind --tool=callgrind target/release/examples/lanes 20 --lanes`).

use std::time::Instant;
use tetherquad::physics::controller::ControllerError;
use tetherquad::physics::run::{run, run_group};
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::WIDTH;

fn chain(n: usize, tilt: f64) -> Scenario {
    let d = format!("[{tilt}, 0.0, 1.0]");
    let text = format!(
        "[quadrotor]\nmass = 0.755\ninertia = [0.0043, 0.0043, 0.0080]\n\
         [tether]\nlinks = {n}\nmass = 0.3\nlength = 5.0\n\
         [initial]\ndirections = [{}]\n\
         [controller]\nmode = \"none\"\nmodel = \"full\"\n\
         [simulation]\ndt = 0.001\nduration = 1.0\n",
        vec![d; n].join(", ")
    );
    Scenario::from_toml(&text).expect("a valid chain")
}

/// The links' directions of a row, bit for bit.
fn bits(q: &[tetherquad::physics::so3::V3]) -> Vec<u64> {
    q.iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .collect()
}

fn main() {
    let mut n = 20;
    let (mut alone, mut lanes) = (true, true);
    for a in std::env::args().skip(1) {
        match a.as_str() {
            "--alone" => lanes = false,
            "--lanes" => alone = false,
            s => n = s.parse().expect("N: the number of links"),
        }
    }
    let scs: Vec<Scenario> = (0..WIDTH)
        .map(|k| chain(n, 0.2 + 0.05 * k as f64))
        .collect();
    let group: Vec<&Scenario> = scs.iter().collect();
    let steps = WIDTH as u64 * scs[0].steps();
    let mut rows = [Vec::new(), Vec::new()];
    if alone {
        let t0 = Instant::now();
        for s in &group {
            run::<ControllerError>(s, 100, |smp| {
                rows[0].push(bits(&smp.q));
                Ok(())
            })
            .expect("a run");
        }
        let w = t0.elapsed().as_secs_f64();
        println!(
            "n = {n}, {WIDTH} chains: one by one {:.2} ms ({:.0} steps/s)",
            w * 1e3,
            steps as f64 / w
        );
    }
    if lanes {
        let mut by_lane = vec![Vec::new(); WIDTH];
        let t0 = Instant::now();
        for end in run_group::<ControllerError>(&group, 100, |k, smp| {
            by_lane[k].push(bits(&smp.q));
            Ok(())
        }) {
            assert!(matches!(end, Ok(None)), "a lane stopped: {end:?}");
        }
        let w = t0.elapsed().as_secs_f64();
        println!(
            "n = {n}, {WIDTH} chains: in lanes   {:.2} ms ({:.0} steps/s)",
            w * 1e3,
            steps as f64 / w
        );
        rows[1] = by_lane.concat();
    }
    if alone && lanes {
        assert_eq!(rows[0], rows[1], "the lanes' rows are the single runs'");
        println!("the rows of both are equal, bit for bit");
    }
}
