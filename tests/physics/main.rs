//! Physics tests: no GPU. Each would fail if a sign or a factor of the
//! equation it covers were wrong.
//!
//! One binary, its tests by what they cover: the chain's solve against dense
//! ones, energy, the closed loops, the inputs and limits, runs and their
//! samples.

mod closed_loop;
mod energy;
mod inputs;
mod runs;
mod solver;

use nalgebra::Vector3;
use tetherquad::physics::controller::{Controller, ControllerConfig, Mode, ModelKind, TautGains};
use tetherquad::physics::dynamics::{
    ChainAccel, Dynamics, LinkLoads, dense_omega_dot, dense_omega_dot_loaded,
};
use tetherquad::physics::energy::{total_energy, total_energy_paper};
use tetherquad::physics::model::Model;
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::Simulation;
use tetherquad::physics::so3::{E3, V3, orthogonality_error};
use tetherquad::physics::state::State;
use tetherquad::physics::trajectory::DirectionTrajectory;

fn scenario(name: &str) -> Scenario {
    Scenario::load(std::path::Path::new(&format!(
        "{}/assets/scenarios/{name}",
        env!("CARGO_MANIFEST_DIR")
    )))
    .unwrap()
}

/// A small deterministic generator (no dependency needed for this).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn v3(&mut self) -> V3 {
        Vector3::new(self.next(), self.next(), self.next())
    }
}

fn random_state(n: usize, rng: &mut Lcg) -> State {
    let mut s = State::upright(n);
    for i in 0..n {
        s.q[i] = rng.v3().normalize();
        s.omega[i] = rng.v3() * 2.0;
    }
    s.project();
    s
}

/// The paper's vehicle on n links of random masses and lengths.
fn random_model(n: usize, rng: &mut Lcg) -> Model {
    Model::new(
        0.755,
        [0.0043, 0.0043, 0.0103],
        (0..n).map(|_| 0.05 + 0.1 * rng.next().abs()).collect(),
        (0..n).map(|_| 0.2 + rng.next().abs()).collect(),
    )
    .unwrap()
}

/// Fig. 5's final e_ω, bound at about 10× its measured value (1.2e-4).
const FIG5_EW_BOUND: f64 = 1.2e-3;

fn paper_model(n: usize) -> Model {
    Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap()
}

fn free_config() -> ControllerConfig {
    ControllerConfig::new(Mode::None, ModelKind::Full)
}
