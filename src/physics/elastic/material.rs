//! The elastic tether's material (EA, c_A), where its mass sits, and the
//! largest RK4 step they allow.

/// How a segment's mass sits along it (`[tether] mass_distribution`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MassDistribution {
    /// Half of each segment's mass at each of its nodes: a diagonal mass
    /// matrix, the lumped-mass model of the airborne-wind-energy codes
    /// (SPEC §8's default).
    #[default]
    Lumped,
    /// Each segment a uniform rod, as the paper's links (its kinetic
    /// energy `m_i/6 (|v_{i−1}|² + v_{i−1}·v_i + |v_i|²)`, eqn (T_i) with a
    /// linear velocity field): the consistent mass matrix, tridiagonal, solved
    /// in O(n) at each evaluation. In the stiff limit this is the paper's
    /// rigid chain; lumped masses converge to a chain of point masses instead
    /// (a rod's inertia about its end is `m l²/3`, two half masses give
    /// `m l²/2`).
    Uniform,
}

/// The cable's material: `EA` and `c_A`, and where its mass sits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elastic {
    /// Axial stiffness EA, N.
    pub axial_stiffness: f64,
    /// Axial damping c_A, N s.
    pub axial_damping: f64,
    pub mass: MassDistribution,
}

/// The default material (SPEC §8): the paper's tether as a 2 mm
/// Dyneema-like line.
pub const DEFAULT_ELASTIC: Elastic = Elastic {
    axial_stiffness: 6.0e5,
    axial_damping: 40.0,
    mass: MassDistribution::Lumped,
};

/// The largest `λ h` along the ray of `λ` (Re λ ≤ 0) that RK4 keeps
/// stable, `|1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1` for `z = λ h`, by bisection.
fn rk4_radius(re: f64, im: f64) -> f64 {
    let norm = (re * re + im * im).sqrt();
    let (ur, ui) = (re / norm, im / norm);
    let stable = |r: f64| {
        // Horner on complex z = r (ur + i ui).
        let (zr, zi) = (r * ur, r * ui);
        let (mut pr, mut pi) = (1.0 / 24.0, 0.0);
        for c in [1.0 / 6.0, 0.5, 1.0, 1.0] {
            let (a, b) = (pr * zr - pi * zi, pr * zi + pi * zr);
            pr = a + c;
            pi = b;
        }
        pr * pr + pi * pi <= 1.0
    };
    let (mut lo, mut hi) = (0.0, 3.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

impl Elastic {
    /// The largest RK4 step at which segments of rest length `l0` and mass
    /// `μ l0` are stable: their fastest mode, the zig-zag of a node between
    /// two segments (`λ² + (4c/m) λ + 4k/m = 0`, the bound of Gershgorin's
    /// discs on the chain's tridiagonal stiffness and damping), kept inside
    /// RK4's stability region. Without damping this is `2.83/(2√(k/m))`
    /// `= 1.41 l0 √(μ/EA)`: 4.5e-4 s for 1 m of the paper's tether at
    /// EA = 6e5 N.
    ///
    /// With uniform segments ([`MassDistribution::Uniform`]) the zig-zag's
    /// mass is a third of a segment's (`2m/3 − 2·m/6`), and no mode is
    /// faster: segment by segment, the Rayleigh quotient
    /// `k (a − b)² / ((m/3)(a² + ab + b²))` is at most `12 k/m` (at
    /// `a = −b`), and the vehicle's mass only adds to the denominator. The
    /// dampers have the springs' pattern, so the modes are shared and the
    /// bound is `λ² + (12c/m) λ + 12k/m = 0`: a step √3 shorter where the
    /// springs set it, 3× shorter where the dampers do.
    pub fn stable_dt(&self, l0: f64, mu: f64) -> f64 {
        let m = mu * l0;
        let (k, c) = (self.axial_stiffness / l0, self.axial_damping / l0);
        let factor = match self.mass {
            MassDistribution::Lumped => 4.0,
            MassDistribution::Uniform => 12.0,
        };
        let (stiff, damp) = (factor * k / m, factor * c / m);
        let disc = damp * damp - 4.0 * stiff;
        let roots = if disc >= 0.0 {
            let s = disc.sqrt();
            vec![((-damp - s) / 2.0, 0.0), ((-damp + s) / 2.0, 0.0)]
        } else {
            vec![(-damp / 2.0, (-disc).sqrt() / 2.0)]
        };
        roots
            .into_iter()
            .filter(|(re, im)| re.abs() + im.abs() > 0.0)
            .map(|(re, im)| rk4_radius(re, im) / (re * re + im * im).sqrt())
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_radius_matches_its_known_axis_values() {
        // 2.785 on the negative real axis, 2√2 on the imaginary one.
        assert!((rk4_radius(-1.0, 0.0) - 2.785_293_563).abs() < 1e-8);
        assert!((rk4_radius(0.0, 1.0) - 8f64.sqrt()).abs() < 1e-8);
    }

    #[test]
    fn the_undamped_stable_step_is_the_zigzag_bound() {
        let e = Elastic {
            axial_stiffness: 6e5,
            axial_damping: 0.0,
            mass: MassDistribution::Lumped,
        };
        // ω = 2 √(k/m) = 2 √(EA/(μ l0²)); h = 2√2/ω.
        let (l0, mu) = (1.0f64, 0.06f64);
        let w = 2.0 * (6e5 / (mu * l0 * l0)).sqrt();
        let h = e.stable_dt(l0, mu);
        assert!((h - 8f64.sqrt() / w).abs() < 1e-12 * h, "{h}");
        assert!((4.4e-4..4.6e-4).contains(&h), "{h}");
        // Heavy damping (4c/m = 26 667 1/s ≫ ω) puts the fastest root on
        // the real axis: h = 2.785/|λ|, λ the larger root; halving l0
        // halves the undamped step.
        let heavy = Elastic {
            axial_damping: 400.0,
            ..e
        };
        let (b, k4) = (4.0 * 400.0 / mu, 4.0 * 6e5 / mu);
        let root = (b + (b * b - 4.0 * k4).sqrt()) / 2.0;
        let hd = heavy.stable_dt(l0, mu);
        assert!((hd - 2.785_293_563 / root).abs() < 1e-9 * hd, "{hd}");
        assert!((e.stable_dt(0.5, mu) - h / 2.0).abs() < 1e-12);
    }

    #[test]
    fn uniform_segments_take_a_step_root_three_shorter() {
        // The zig-zag of uniform segments: 𝐌 row (2m/3 − 2·m/6) = m/3
        // against the springs' 4k, ω = √(12 k/m).
        let lumped = Elastic {
            axial_stiffness: 6e5,
            axial_damping: 0.0,
            mass: MassDistribution::Lumped,
        };
        let uniform = Elastic {
            mass: MassDistribution::Uniform,
            ..lumped
        };
        let (l0, mu) = (1.0f64, 0.06f64);
        let w = (12.0 * 6e5 / (mu * l0 * l0)).sqrt();
        let h = uniform.stable_dt(l0, mu);
        assert!((h - 8f64.sqrt() / w).abs() < 1e-12 * h, "{h}");
        assert!((h * 3f64.sqrt() - lumped.stable_dt(l0, mu)).abs() < 1e-12 * h);
    }
}
