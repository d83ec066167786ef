//! The world around the tether (SPEC §6): wind with a power-law shear and
//! Dryden gusts, aerodynamic drag on the links and the vehicle, and a
//! ground station that moves (a truck, a ship).
//!
//! Everything here enters the dynamics as [`LinkLoads`]: per link a force
//! and its moment about the lower joint, so the O(n) sweep stays O(n). A
//! moving anchor `p0(t)` is a translating (non-rotating) frame: in it the
//! chain and the vehicle move as with a fixed anchor under the apparent
//! gravity `g e3 − p̈0`, and the state `(q_i, ω_i, R, Ω)` is the same in
//! both frames. Drag sees inertial velocities, `ṗ0 + ẋ_rel`.
//!
//! **Quadrature of the tether drag.** The cross-flow force per unit length
//! `½ ρ C_d d ‖v⊥‖ v⊥` is integrated along each link by 3-point
//! Gauss–Legendre ([`GAUSS`]): exact for integrands of degree 5, so for a
//! link at rest in a uniform wind (a constant integrand) the force is
//! exactly `½ ρ C_d d l ‖w⊥‖ w⊥` at the midpoint, up to rounding. The
//! three point forces are what the dynamics apply, and `drag_power` is
//! their power at the same points, so the energy balance
//! `E(t) − E(0) = ∫ (thrust + drag power) dt` holds to the integrator's
//! accuracy, not the quadrature's.

use super::dynamics::LinkLoads;
pub use super::ground::Ground;
use super::model::Model;
use super::so3::{E3, V3};
use super::state::State;

/// Nodes and weights of 3-point Gauss–Legendre on [0, 1].
pub const GAUSS: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// Gust harmonics per octave of each component (see [`Gusts`]).
pub const GUST_PER_OCTAVE: usize = 4;
/// Octaves of the gust spectrum on each side of the corner `V/L`.
pub const GUST_OCTAVES: i32 = 6;
/// The airspeed below which the Dryden corner `V/L` is taken at this speed,
/// m/s: the spectrum is one of frozen turbulence carried past at `V`, which
/// needs `V > 0`.
pub const GUST_MIN_SPEED: f64 = 1.0;

/// The position `p0`, velocity and acceleration of the ground station.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct AnchorMotion {
    pub p: V3,
    pub v: V3,
    pub a: V3,
    /// `p⃛0` and `p0⁗`, for the rates of the apparent gravity.
    pub j: V3,
    pub s: V3,
}

/// One harmonic of the anchor's motion: `amplitude·sin(2πt/period + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnchorHarmonic {
    pub amplitude: V3,
    pub period: f64,
    pub phase: f64,
}

/// The ground end of link 1 (`[anchor]`): constant drift velocity, a
/// constant acceleration (an extension of SPEC §6, for tests and for a
/// truck that speeds up) and any number of harmonics, all analytic.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Anchor {
    pub velocity: V3,
    pub acceleration: V3,
    pub harmonics: Vec<AnchorHarmonic>,
}

impl Anchor {
    /// `p0(t)`, `ṗ0(t)`, `p̈0(t)`.
    pub fn at(&self, t: f64) -> AnchorMotion {
        let mut m = AnchorMotion {
            p: self.velocity * t + self.acceleration * (0.5 * t * t),
            v: self.velocity + self.acceleration * t,
            a: self.acceleration,
            j: V3::zeros(),
            s: V3::zeros(),
        };
        for h in &self.harmonics {
            let w = std::f64::consts::TAU / h.period;
            let (s, c) = (w * t + h.phase).sin_cos();
            m.p += h.amplitude * s;
            m.v += h.amplitude * (w * c);
            m.a -= h.amplitude * (w * w * s);
            m.j -= h.amplitude * (w * w * w * c);
            m.s += h.amplitude * (w * w * w * w * s);
        }
        m
    }

    /// The height datum at `t`: the anchor's mean position (its drift,
    /// without the harmonics), from which the wind's shear measures height,
    /// so that a heaving deck does not heave the wind profile with it.
    pub fn datum(&self, t: f64) -> V3 {
        self.velocity * t + self.acceleration * (0.5 * t * t)
    }

    /// Whether `p0` ever leaves the origin.
    pub fn moves(&self) -> bool {
        self.velocity != V3::zeros() || self.accelerates()
    }

    /// Whether `p̈0` is ever nonzero (then the apparent gravity changes).
    pub fn accelerates(&self) -> bool {
        self.acceleration != V3::zeros()
            || self.harmonics.iter().any(|h| h.amplitude != V3::zeros())
    }
}

/// One harmonic of a gust component: `amplitude·cos(omega t + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GustHarmonic {
    pub amplitude: f64,
    pub omega: f64,
    pub phase: f64,
}

/// Dryden gusts as a smooth, seeded function of time, spatially uniform.
///
/// Each component is a sum of [`GUST_PER_OCTAVE`] harmonics per octave over
/// [`GUST_OCTAVES`] octaves on each side of the corner `ω_c = V/L`, plus
/// one harmonic for each tail beyond them (`[0, ω_c/64]` and `[64 ω_c, ∞)`),
/// so that the harmonics carry the whole variance `σ²`. The k-th harmonic
/// of a band `[a, b]` has a frequency drawn uniformly in the band (the high
/// tail's in `[b, 2b]`), a random phase, and the amplitude
/// `√(2 ∫_a^b Φ(ω) dω)`, so each band carries exactly the Dryden power of
/// its frequencies. Being a function of `t` alone, the gusts are the same
/// at any dt and in every front end.
///
/// `V` is the local mean speed at the vehicle (SPEC §6) at the height it
/// flies on an upright tether, `h = L` above the anchor's mean position
/// ([`Gusts::dryden`]'s `speed`, set by the scenario): a corner that
/// followed the vehicle's height through the run would make the gusts
/// depend on its path, and its height at the start may be the ground's.
///
/// Dryden's one-sided spectra in ω (rad/s), `a = L ω / V`:
/// `Φ_u = σ² (2L/πV) / (1 + a²)`, `Φ_v = Φ_w = σ² (L/πV) (1 + 3a²)/(1 + a²)²`.
#[derive(Clone, Debug)]
pub struct Gusts {
    pub sigma: f64,
    pub length_scale: f64,
    /// The speed that carries the turbulence, m/s.
    pub speed: f64,
    /// Inertial x, y, z: the longitudinal spectrum along the mean wind's
    /// horizontal direction, the lateral ones across it (e1 is taken as
    /// longitudinal when there is no mean wind).
    pub components: [Vec<GustHarmonic>; 3],
    /// Unit vectors of the longitudinal, lateral and vertical components.
    pub axes: [V3; 3],
    /// The last two evaluations (RK4 asks for t + h/2 twice and ends a step
    /// where the next begins).
    cache: [(f64, V3); 2],
}

/// The same gust field: everything but the evaluation cache (which starts
/// as NaN, so a derived equality would never hold).
impl PartialEq for Gusts {
    fn eq(&self, o: &Self) -> bool {
        self.sigma == o.sigma
            && self.length_scale == o.length_scale
            && self.speed == o.speed
            && self.components == o.components
            && self.axes == o.axes
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a fixed, documented generator, so
/// that a seed gives the same gusts in every build, front end and version
/// (a crate's generator may change its stream between releases).
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// `∫_0^a (1 + 3x²)/(1 + x²)² dx = 2 atan a − a/(1 + a²)`.
fn lateral_integral(a: f64) -> f64 {
    2.0 * a.atan() - a / (1.0 + a * a)
}

/// The share of a Dryden component's variance at `a = Lω/V` below `a`:
/// `(2/π) atan a` (longitudinal, `axis` 0), `(2 atan a − a/(1 + a²))/π`
/// (lateral and vertical); both → 1 as `a` → ∞.
fn variance_below(axis: usize, a: f64) -> f64 {
    if a == f64::INFINITY {
        1.0
    } else if axis == 0 {
        (2.0 / std::f64::consts::PI) * a.atan()
    } else {
        lateral_integral(a) / std::f64::consts::PI
    }
}

impl Gusts {
    /// The Dryden gusts of intensity `sigma`, length scale `length_scale`,
    /// along the horizontal direction of `mean_wind`, carried at `speed`
    /// (the local mean speed, at least [`GUST_MIN_SPEED`]).
    pub fn dryden(sigma: f64, length_scale: f64, mean_wind: &V3, speed: f64, seed: u64) -> Self {
        let speed = speed.max(GUST_MIN_SPEED);
        let corner = speed / length_scale;
        let horizontal = V3::new(mean_wind.x, mean_wind.y, 0.0);
        let long = if horizontal.norm() > 1e-12 {
            horizontal.normalize()
        } else {
            V3::x()
        };
        let axes = [long, E3.cross(&long), E3];
        let mut rng = SplitMix64(seed);
        // The tails draw from a stream of their own, so the in-band
        // harmonics are those of the seed whatever the tails do.
        let mut tails = SplitMix64(seed ^ 0x7a11_5eed_0f0d_a7a5);
        let bands = 2 * GUST_OCTAVES as usize * GUST_PER_OCTAVE;
        let ratio = 2f64.powf(1.0 / GUST_PER_OCTAVE as f64);
        let lowest = corner * 2f64.powi(-GUST_OCTAVES);
        let highest = lowest * ratio.powi(bands as i32);
        let components = std::array::from_fn(|axis| {
            let harmonic = |lo: f64, hi: f64, omega: f64, phase: f64| {
                let fraction =
                    variance_below(axis, hi / corner) - variance_below(axis, lo / corner);
                GustHarmonic {
                    amplitude: sigma * (2.0 * fraction).sqrt(),
                    omega,
                    phase,
                }
            };
            let mut hs: Vec<GustHarmonic> = (0..bands)
                .map(|k| {
                    let (lo, hi) = (
                        lowest * ratio.powi(k as i32),
                        lowest * ratio.powi(k as i32 + 1),
                    );
                    let omega = lo + (hi - lo) * rng.next_f64();
                    let phase = std::f64::consts::TAU * rng.next_f64();
                    harmonic(lo, hi, omega, phase)
                })
                .collect();
            let low = lowest * (1.0 - tails.next_f64());
            let phase = std::f64::consts::TAU * tails.next_f64();
            hs.push(harmonic(0.0, lowest, low, phase));
            let high = highest * (1.0 + tails.next_f64());
            let phase = std::f64::consts::TAU * tails.next_f64();
            hs.push(harmonic(highest, f64::INFINITY, high, phase));
            hs
        });
        Self {
            sigma,
            length_scale,
            speed,
            components,
            axes,
            cache: [(f64::NAN, V3::zeros()); 2],
        }
    }

    /// The one-sided Dryden spectrum of component `axis` (0: longitudinal)
    /// at ω, m²/s² per rad/s: for tests and plots.
    pub fn spectrum(&self, axis: usize, omega: f64) -> f64 {
        let (l, v, s2) = (self.length_scale, self.speed, self.sigma * self.sigma);
        let a = l * omega / v;
        if axis == 0 {
            s2 * 2.0 * l / (std::f64::consts::PI * v) / (1.0 + a * a)
        } else {
            s2 * l / (std::f64::consts::PI * v) * (1.0 + 3.0 * a * a) / (1.0 + a * a).powi(2)
        }
    }

    /// The gust velocity at `t` in component `axis` (0: longitudinal).
    pub fn component(&self, axis: usize, t: f64) -> f64 {
        self.components[axis]
            .iter()
            .map(|h| h.amplitude * (h.omega * t + h.phase).cos())
            .sum()
    }

    /// The gust velocity at `t`, inertial.
    pub fn at(&mut self, t: f64) -> V3 {
        for (ct, v) in &self.cache {
            if *ct == t {
                return *v;
            }
        }
        let v = (0..3).fold(V3::zeros(), |acc, k| {
            acc + self.axes[k] * self.component(k, t)
        });
        self.cache[1] = self.cache[0];
        self.cache[0] = (t, v);
        v
    }
}

/// `[environment.wind]`: the mean wind with its shear, and the gusts.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Wind {
    /// At `reference_height`, inertial (e3 down).
    pub mean: V3,
    pub reference_height: f64,
    pub shear_exponent: f64,
    pub gusts: Option<Gusts>,
}

impl Wind {
    /// Whether there is any wind at all.
    pub fn blows(&self) -> bool {
        self.mean != V3::zeros() || self.gusts.is_some()
    }

    /// The mean wind at height `h` above the anchor's mean position
    /// ([`Anchor::datum`]), `mean·(h/h_ref)^α` (zero below it when α > 0;
    /// uniform when α = 0).
    pub fn mean_at(&self, h: f64) -> V3 {
        if self.shear_exponent == 0.0 {
            self.mean
        } else if h <= 0.0 {
            V3::zeros()
        } else {
            self.mean * (h / self.reference_height).powf(self.shear_exponent)
        }
    }
}

/// Everything of SPEC §6, and the ground of §8. The default is the paper's
/// world: still air, no drag, a fixed anchor at the origin, no ground.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Environment {
    pub air_density: f64,
    pub wind: Wind,
    /// Tether diameter d, m, and cross-flow drag coefficient C_d.
    pub tether_diameter: f64,
    pub tether_cd: f64,
    /// `C_d A` of the vehicle, m².
    pub vehicle_drag_area: f64,
    pub anchor: Anchor,
    /// SPEC §8's ground (`None`: the tether and the vehicle fly through).
    pub ground: Option<Ground>,
}

/// What [`Environment::loads`] found at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct EnvironmentSample {
    pub anchor: AnchorMotion,
    /// The wind at the vehicle (gusts included), inertial.
    pub wind_at_vehicle: V3,
    /// Power of all drag forces, W.
    pub drag_power: f64,
    /// Power of the ground's contact forces, W (≤ 0 but for the spring's
    /// return of what it stored), its moment on the vehicle included.
    pub ground_power: f64,
    /// The ground's friction moment on the vehicle (body), N m
    /// ([`Ground::moment`]; zero off the ground).
    pub ground_moment: V3,
}

/// `d/dt` of a link's span per unit length: `q̇`, plus `(l̇/l) q` on a
/// winch ([`crate::physics::reel`]). The cross-flow drag along the link
/// does not see the `l̇ q` part (it is along `q`), its far joint does.
fn joint_rate(model: &Model, q: &V3, qdot: &V3) -> V3 {
    if model.stretch_rate == 0.0 {
        *qdot
    } else {
        qdot + q * model.stretch_rate
    }
}

/// The drag on one link: its resultant, the moment vector `P` of
/// [`LinkLoads`] (moment about the lower joint `l q × P`) and its power.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkDrag {
    pub force: V3,
    pub moment: V3,
    pub power: f64,
}

impl Environment {
    /// The cross-flow drag on a link from `x` (inertial, moving at `v`)
    /// along `q` (`q̇`), length `l`, by [`GAUSS`]: the 3 point forces
    /// `l w_k ½ρC_d d ‖v⊥‖ v⊥` at `s_k`, summed.
    pub(crate) fn link_drag(
        &mut self,
        x: &V3,
        v: &V3,
        q: &V3,
        qdot: &V3,
        l: f64,
        t: f64,
    ) -> LinkDrag {
        let cl = self.tether_drag();
        let mut d = LinkDrag {
            force: V3::zeros(),
            moment: V3::zeros(),
            power: 0.0,
        };
        for (node, weight) in GAUSS {
            let xs = x + q * (node * l);
            let vs = v + qdot * (node * l);
            let rel = self.wind_at(&xs, t) - vs;
            let normal = rel - q * q.dot(&rel);
            let f = normal * (cl * normal.norm() * weight * l);
            d.force += f;
            d.moment += f * node;
            d.power += f.dot(&vs);
        }
        d
    }

    /// The drag force on every link in state `s` at `t` (for the picture).
    pub fn link_drags(&mut self, model: &Model, s: &State, t: f64, out: &mut Vec<V3>) {
        out.clear();
        let anchor = self.anchor.at(t);
        let (mut x, mut v) = (anchor.p, anchor.v);
        for i in 0..s.n() {
            let (q, l) = (s.q[i], model.link_len[i]);
            let qdot = s.omega[i].cross(&q);
            out.push(if self.tether_drag() > 0.0 {
                self.link_drag(&x, &v, &q, &qdot, l, t).force
            } else {
                V3::zeros()
            });
            x += q * l;
            v += joint_rate(model, &q, &qdot) * l;
        }
    }

    /// `½ ρ C_d d`, the tether's drag per unit length per (m/s)².
    pub fn tether_drag(&self) -> f64 {
        0.5 * self.air_density * self.tether_cd * self.tether_diameter
    }

    /// `½ ρ C_d A` of the vehicle.
    pub fn vehicle_drag(&self) -> f64 {
        0.5 * self.air_density * self.vehicle_drag_area
    }

    /// Whether anything drags: then the dynamics need [`Environment::loads`].
    pub fn drags(&self) -> bool {
        self.tether_drag() > 0.0 || self.vehicle_drag() > 0.0
    }

    /// The paper's world (no drag, the anchor fixed at 0): a run is then
    /// bit-identical to one without an environment, since nothing here is
    /// evaluated. Wind without anything to drag changes nothing either.
    pub fn is_still(&self) -> bool {
        !self.drags() && !self.anchor.moves() && self.ground.is_none()
    }

    /// Where the ground is at `t` (`z`, e3 down), if there is one.
    pub fn ground_z(&self, t: f64) -> Option<f64> {
        self.ground.map(|g| self.anchor.datum(t).z - g.height)
    }

    /// The wind at the inertial point `x` at `t`, its height measured from
    /// the anchor's mean position ([`Anchor::datum`]). Needs `&mut` for the
    /// gust cache.
    pub fn wind_at(&mut self, x: &V3, t: f64) -> V3 {
        let h = -(x - self.anchor.datum(t)).dot(&E3);
        let mut w = self.wind.mean_at(h);
        if let Some(g) = &mut self.wind.gusts {
            w += g.at(t);
        }
        w
    }

    /// Fills `loads` with the apparent weights (`g e3 − p̈0`) and every drag
    /// force on the chain in state `s` (relative to the anchor) and the
    /// vehicle at `t`; returns the anchor's motion, the wind at the vehicle
    /// and the drag power. O(n): 3 wind and drag evaluations per link.
    pub fn loads(
        &mut self,
        model: &Model,
        s: &State,
        t: f64,
        loads: &mut LinkLoads,
    ) -> EnvironmentSample {
        let anchor = self.anchor.at(t);
        let g = E3 * model.g - anchor.a;
        // In place: the sweep's loads are refilled at every RK4 stage.
        loads.set_weights(model, &g);
        let (cl, cv) = (self.tether_drag(), self.vehicle_drag());
        let mut power = 0.0;
        let (ground, z_ground) = (self.ground, self.ground_z(t).unwrap_or(0.0));
        let mut ground_power = 0.0;
        let mut ground_moment = V3::zeros();
        let n = s.n();
        // Inertial position and velocity of the lower joint of link i.
        let (mut x, mut v) = (anchor.p, anchor.v);
        for i in 0..n {
            let (q, l) = (s.q[i], model.link_len[i]);
            let qdot = s.omega[i].cross(&q);
            if cl > 0.0 {
                let d = self.link_drag(&x, &v, &q, &qdot, l, t);
                loads.force[i] += d.force;
                loads.moment[i] += d.moment;
                power += d.power;
            }
            x += q * l;
            v += joint_rate(model, &q, &qdot) * l;
            if let Some(g) = &ground {
                // At link i's far end (s = 1 in its moment), or on the vehicle.
                if i + 1 < n {
                    let f = g.contact(z_ground, &x, &v, 0.5 * (l + model.link_len[i + 1]));
                    loads.force[i] += f;
                    loads.moment[i] += f;
                    ground_power += f.dot(&v);
                } else {
                    let f = g.contact(z_ground, &x, &v, 1.0);
                    loads.vehicle += f;
                    ground_power += f.dot(&v);
                    if f.z < 0.0 {
                        ground_moment = g.moment(-f.z, &s.big_omega);
                        ground_power += ground_moment.dot(&s.big_omega);
                    }
                }
            }
        }
        let wind_at_vehicle = self.wind_at(&x, t);
        if cv > 0.0 {
            let rel = wind_at_vehicle - v;
            let f = rel * (cv * rel.norm());
            loads.vehicle += f;
            power += f.dot(&v);
        }
        EnvironmentSample {
            anchor,
            wind_at_vehicle,
            drag_power: power,
            ground_power,
            ground_moment,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64's published stream (Rosetta Code's task, seed 1234567),
    /// so that a seed's gusts are the same in every version.
    #[test]
    fn splitmix64_gives_its_published_stream() {
        let mut r = SplitMix64(1_234_567);
        let got: Vec<u64> = (0..5).map(|_| r.next_u64()).collect();
        assert_eq!(
            got,
            [
                6457827717110365317,
                3203168211198807973,
                9817491932198370423,
                4593380528125082431,
                16408922859458223821
            ]
        );
    }

    /// Two gust fields are equal when their parameters and harmonics are,
    /// whatever their caches hold; a difference in any one field tells
    /// them apart.
    #[test]
    fn gust_fields_compare_by_their_parameters_not_their_caches() {
        let mean = V3::new(8.0, 0.0, 0.0);
        let a = Gusts::dryden(1.5, 50.0, &mean, 8.0, 7);
        let mut b = a.clone();
        assert_eq!(a, b);
        let _ = b.at(0.3);
        assert_eq!(a, b, "an evaluation changed the equality");
        let differs = |f: &dyn Fn(&mut Gusts)| {
            let mut c = a.clone();
            f(&mut c);
            a != c
        };
        assert!(differs(&|g| g.sigma *= 2.0));
        assert!(differs(&|g| g.length_scale *= 2.0));
        assert!(differs(&|g| g.speed *= 2.0));
        assert!(differs(&|g| g.components[1][0].amplitude *= 2.0));
        assert!(differs(&|g| g.axes[0] = -g.axes[0]));
        assert_ne!(a, Gusts::dryden(1.5, 50.0, &mean, 8.0, 8), "another seed");
    }

    /// The datum (the anchor's mean position, where heights and the ground
    /// are measured from) is `v t + a t²/2` by hand, and `p0` is the datum
    /// plus the harmonics.
    #[test]
    fn the_datum_is_the_mean_motion_and_p0_adds_the_harmonics() {
        let a = Anchor {
            velocity: V3::new(3.0, 0.0, -0.5),
            acceleration: V3::new(0.2, -0.4, 0.1),
            harmonics: vec![AnchorHarmonic {
                amplitude: V3::new(0.0, 0.0, 0.5),
                period: 8.0,
                phase: 0.0,
            }],
        };
        // (3·2 + 0.2·2, −0.4·2, −0.5·2 + 0.1·2) at t = 2 s.
        assert!((a.datum(2.0) - V3::new(6.4, -0.8, -0.8)).norm() < 1e-12);
        // 0.5 sin(2π·2/8) = 0.5 along e3.
        let p = a.at(2.0).p;
        assert!((p - V3::new(6.4, -0.8, -0.3)).norm() < 1e-12, "{p}");
    }

    #[test]
    fn gauss_integrates_quintics_exactly() {
        let exact = |p: i32| 1.0 / (p + 1) as f64;
        for p in 0..=5 {
            let q: f64 = GAUSS.iter().map(|(s, w)| w * s.powi(p)).sum();
            assert!((q - exact(p)).abs() < 1e-15, "degree {p}: {q}");
        }
        let q6: f64 = GAUSS.iter().map(|(s, w)| w * s.powi(6)).sum();
        assert!((q6 - exact(6)).abs() > 1e-5, "degree 6 is not exact");
    }

    #[test]
    fn anchor_derivatives_are_the_derivatives_of_its_position() {
        let a = Anchor {
            velocity: V3::new(8.0, 0.5, 0.0),
            acceleration: V3::new(0.1, 0.0, -0.2),
            harmonics: vec![
                AnchorHarmonic {
                    amplitude: V3::new(0.0, 0.0, 0.5),
                    period: 8.0,
                    phase: 0.3,
                },
                AnchorHarmonic {
                    amplitude: V3::new(0.2, -0.1, 0.0),
                    period: 3.0,
                    phase: 1.0,
                },
            ],
        };
        let h = 1e-4;
        for t in [0.0, 1.3, 7.7] {
            let (m, p, c) = (a.at(t - h), a.at(t + h), a.at(t));
            let v_fd = (p.p - m.p) / (2.0 * h);
            let a_fd = (p.v - m.v) / (2.0 * h);
            assert!((v_fd - c.v).norm() < 1e-7, "{t}: {v_fd} vs {}", c.v);
            assert!((a_fd - c.a).norm() < 1e-7, "{t}: {a_fd} vs {}", c.a);
            let j_fd = (p.a - m.a) / (2.0 * h);
            assert!((j_fd - c.j).norm() < 1e-7, "{t}: {j_fd} vs {}", c.j);
        }
        // SPEC §6: p0 = v t + A sin(2πt/T + φ).
        let spec = V3::new(8.0, 0.5, 0.0) * 2.0
            + V3::new(0.1, 0.0, -0.2) * 2.0
            + V3::new(0.0, 0.0, 0.5) * (std::f64::consts::PI * 2.0 / 4.0 + 0.3).sin()
            + V3::new(0.2, -0.1, 0.0) * (std::f64::consts::TAU * 2.0 / 3.0 + 1.0).sin();
        assert!((a.at(2.0).p - spec).norm() < 1e-14);
    }

    #[test]
    fn the_spectra_integrate_to_the_variance() {
        let g = Gusts::dryden(1.5, 50.0, &V3::new(6.0, 8.0, 0.0), 10.0, 3);
        for axis in 0..3 {
            // Trapezoid in log ω from 1e-6 to 1e6 of the corner.
            let corner = g.speed / g.length_scale;
            let n = 200_000;
            let (a, b) = ((corner * 1e-6f64).ln(), (corner * 1e6f64).ln());
            let dx = (b - a) / n as f64;
            let total: f64 = (0..=n)
                .map(|k| {
                    let w = (a + k as f64 * dx).exp();
                    let f = g.spectrum(axis, w) * w;
                    if k == 0 || k == n { 0.5 * f } else { f }
                })
                .sum::<f64>()
                * dx;
            assert!((total - 2.25).abs() < 1e-4, "axis {axis}: {total}");
            // The harmonics carry the whole variance σ² (the two tails
            // included): Σ A²/2 = σ², where the 48 in-band ones carry only
            // the band [ω_c/64, 64 ω_c].
            let hs = &g.components[axis];
            let carried: f64 = hs.iter().map(|h| 0.5 * h.amplitude.powi(2)).sum();
            assert!((carried - 2.25).abs() < 1e-12, "axis {axis}: {carried}");
            let in_band: f64 = hs[..48].iter().map(|h| 0.5 * h.amplitude.powi(2)).sum();
            let share = if axis == 0 {
                (2.0 / std::f64::consts::PI) * (64f64.atan() - (1.0 / 64f64).atan())
            } else {
                (lateral_integral(64.0) - lateral_integral(1.0 / 64.0)) / std::f64::consts::PI
            };
            assert!((in_band - 2.25 * share).abs() < 1e-12, "{in_band}");
            assert!(share < 0.99, "the tails matter: {share}");
            // The tails' frequencies lie in their bands.
            let corner = g.speed / g.length_scale;
            assert!(hs[48].omega > 0.0 && hs[48].omega <= corner / 64.0 * (1.0 + 1e-12));
            assert!(
                hs[49].omega >= corner * 64.0 * (1.0 - 1e-12) && hs[49].omega <= corner * 128.0
            );
        }
        // The longitudinal axis lies along the horizontal mean wind.
        assert!((g.axes[0] - V3::new(0.6, 0.8, 0.0)).norm() < 1e-15);
        assert_eq!(g.speed, 10.0);
        // The corner follows the speed given, not the mean wind's norm.
        let slow = Gusts::dryden(1.5, 50.0, &V3::new(6.0, 8.0, 0.0), 4.0, 3);
        assert_eq!(slow.speed, 4.0);
        for (a, b) in slow.components[1].iter().zip(&g.components[1]) {
            assert!(
                (a.omega / b.omega - 0.4).abs() < 1e-12,
                "{} vs {}",
                a.omega,
                b.omega
            );
        }
    }

    #[test]
    fn one_seed_one_gust_record_other_seeds_others() {
        let mean = V3::new(8.0, 0.0, 0.0);
        let (mut a, mut b) = (
            Gusts::dryden(1.0, 50.0, &mean, 8.0, 7),
            Gusts::dryden(1.0, 50.0, &mean, 8.0, 7),
        );
        let mut c = Gusts::dryden(1.0, 50.0, &mean, 8.0, 8);
        let t = 12.345;
        assert_eq!(a.at(t), b.at(t));
        assert_ne!(a.at(t), c.at(t));
        // The cache returns what a fresh evaluation gives.
        let fresh = Gusts::dryden(1.0, 50.0, &mean, 8.0, 7).at(t);
        let _ = a.at(1.0);
        assert_eq!(a.at(t), fresh);
    }

    #[test]
    fn shear_follows_the_power_law() {
        let w = Wind {
            mean: V3::new(6.0, 0.0, 0.0),
            reference_height: 10.0,
            shear_exponent: 1.0 / 7.0,
            gusts: None,
        };
        assert!((w.mean_at(10.0) - w.mean).norm() < 1e-15);
        let r = w.mean_at(1.0).x / 6.0;
        assert!((r - 0.1f64.powf(1.0 / 7.0)).abs() < 1e-15, "{r}");
        assert_eq!(w.mean_at(-1.0), V3::zeros());
        let uniform = Wind {
            shear_exponent: 0.0,
            ..w
        };
        assert_eq!(uniform.mean_at(-3.0), uniform.mean);
    }
}
