//! Section IV: control of the flexible tether (n > 1). Until `switch_time`
//! the quadrotor position tracks `y_d(t)` by output-feedback linearization
//! (eqn uFT with `𝓕`, `𝓑` of (eqn xddotFT)); afterwards the linear stabilizer
//! of (eqn uLC) with LQR gains for (eqn LEOM) damps the whole chain.

use crate::physics::dynamics::{Dynamics, LinkLoads};
use crate::physics::linearization::{Weights, stabilizer_gain_with_progress, xi_of};
use crate::physics::lqr::LqrError;
use crate::physics::model::Model;
use crate::physics::so3::{E3, M3, V3};
use crate::physics::trajectory::PositionRef;
use nalgebra::SMatrix;

/// Gains of the flexible-tether controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlexibleGains {
    pub kx: f64,
    pub kv: f64,
    /// `δ`: the tracking goal is `(1 − δ) x_d`.
    pub delta: f64,
    /// `γ`: rate of `y_d(t)`.
    pub gamma: f64,
    /// Time at which (eqn uLC) replaces (eqn uFT), s.
    pub switch_time: f64,
    /// LQR weights: `Q = lqr_q I` on the 4n linear states, `R = lqr_r I`.
    pub lqr_q: f64,
    pub lqr_r: f64,
    /// `k_I`, 1/s³: integral action on `e_x` in both phases, **beyond the
    /// paper** (its Section IV has none, and a steady wind moves the vehicle
    /// off `x_d` for good). 0 (the default) is the paper's law, bit for bit.
    pub integral: f64,
    /// With `integral > 0`: the weight of `∫e_x`'s horizontal components in
    /// the stabilizer's Riccati equation (an LQI, beyond the paper; see
    /// [`crate::physics::linearization::stabilizer_gain_with_progress`]).
    /// `None`: `lqr_r (k_I m_T)²`, which gives the stabilizer the tracking
    /// phase's integral force `k_I m_T` with its other gains solved around it.
    pub lqr_integral: Option<f64>,
}

impl Default for FlexibleGains {
    /// The scenario defaults (SPEC §3), those of the Fig. 5 scenario.
    fn default() -> Self {
        Self {
            kx: 4.0,
            kv: 4.0,
            delta: 0.01,
            gamma: 1.0,
            switch_time: 3.0,
            lqr_q: 1.0,
            lqr_r: 1.0,
            integral: 0.0,
            lqr_integral: None,
        }
    }
}

impl FlexibleGains {
    /// The stabilizer's weights for `model` (the default integral weight
    /// depends on its total mass).
    pub fn weights(&self, model: &Model) -> Weights {
        let integral = (self.integral > 0.0).then(|| {
            self.lqr_integral
                .unwrap_or_else(|| self.lqr_r * (self.integral * model.total_mass()).powi(2))
        });
        Weights {
            q: self.lqr_q,
            r: self.lqr_r,
            integral,
        }
    }
}

/// Relative damping of the inverse of `𝓑` (Assumption 1): singular values
/// below `1e-6 σ_max` are damped (Tikhonov), so a taut tether, where `𝓑`
/// loses rank along `q`, gives a bounded thrust instead of NaN or ∞.
pub const B_DAMPING: f64 = 1e-6;

/// The most links the flexible law accepts. Its LQR gain is a Riccati
/// equation of order 4n solved in O(n³) (`cargo run --release --example
/// lqr_scaling` prints the times: n = 200 takes about 5 s on a 2-core VM);
/// beyond this a user would wait minutes, so it is refused up front.
pub const MAX_LINKS: usize = 200;

/// The largest acceleration the integral action may command, as a
/// fraction of `g`: beyond it the integral stops growing (conditional
/// integration, so a vehicle held back by a limit or a wall does not wind it
/// up) and its term is clipped there.
pub const MAX_INTEGRAL_ACCEL_G: f64 = 0.5;

/// The integral action's acceleration `−k ∘ ∫e_x` (gains per axis, 1/s³;
/// clipped to [`MAX_INTEGRAL_ACCEL_G`] g) and the rate at which `∫e_x`
/// grows: `e_x`, less its part that would push `|k ∘ ∫e_x|` further out
/// while the clip holds (along `k ∘ k ∘ ∫e_x`, the gradient of
/// `|k ∘ ∫e_x|² / 2`).
pub fn integral_action(k: &V3, g: f64, integral: &V3, e_x: &V3) -> (V3, V3) {
    let a = integral.component_mul(k);
    let max = MAX_INTEGRAL_ACCEL_G * g;
    let na = a.norm();
    if na < max {
        return (-a, *e_x);
    }
    let outward = a.component_mul(k);
    let o2 = outward.norm_squared();
    let out = e_x.dot(&outward);
    let rate = if out > 0.0 {
        e_x - outward * (out / o2)
    } else {
        *e_x
    };
    (-a * (max / na), rate)
}

/// Refuses a chain too long for the LQR ([`MAX_LINKS`]).
pub fn check_links(n: usize) -> Result<(), super::ControllerError> {
    if n > MAX_LINKS {
        return Err(super::ControllerError::FlexibleTooManyLinks {
            n,
            max: MAX_LINKS,
            factor: (n as f64 / MAX_LINKS as f64).powi(3),
        });
    }
    Ok(())
}

/// How far the tether's length may go from the one the LQR gain was
/// computed for before it is recomputed (SPEC §8: 5 %).
pub const SCHEDULE_STEP: f64 = 0.05;

/// The control law proper (no scratch for predictions).
#[derive(Clone, Debug)]
pub struct FlexibleLaw {
    pub gains: FlexibleGains,
    /// `y_d(t − t0)`; `x0` is the quadrotor position at `t0`.
    pub reference: PositionRef,
    /// When this law took over (0 for a run that starts in it): `y_d` and
    /// `switch_time` count from here.
    pub t0: f64,
    /// Per link, the 3 × 2 blocks of the LQR gain for `Cᵀξ_i` and `Cᵀω_i`.
    k_x: Vec<SMatrix<f64, 3, 2>>,
    k_v: Vec<SMatrix<f64, 3, 2>>,
    /// The LQI's force per `∫e_x` on each horizontal axis, N/(m s) (0
    /// without integral action).
    k_s: f64,
    lqr_weights: Option<Weights>,
    /// The tether length the LQR gain (and the hover thrust) were computed
    /// for (SPEC §8: rescheduled when it changes by more than
    /// [`SCHEDULE_STEP`]).
    gain_length: f64,
    affine: Dynamics,
    total_mass_g: f64,
    /// The apparent weights under a moving anchor (scratch).
    weights: LinkLoads,
    /// SPEC §9's own reference: tracked instead of `y_d` (absolute time).
    pub custom: Option<std::sync::Arc<crate::physics::reference::Reference>>,
    /// While the feedforward predicts: the time whose spline piece the own
    /// reference is read on ([`crate::physics::reference::Spline::at_on_piece_of`]).
    pub reference_piece: Option<f64>,
}

/// What the flexible law computed.
#[derive(Clone, Copy, Debug)]
pub struct FlexibleOutput {
    pub u: V3,
    /// `y_d(t)` while tracking, `x_d` once stabilizing.
    pub x_ref: V3,
    pub stabilizing: bool,
    /// Smallest over largest singular value of `𝓑` (1 when stabilizing).
    pub b_condition: f64,
    /// `e_x = x − x_ref` and its rate: what the integral action integrates.
    pub e_x: V3,
    pub e_v: V3,
}

impl FlexibleLaw {
    /// The law taking over at time `t0` with the quadrotor at `x0`.
    pub fn new(model: &Model, gains: FlexibleGains, x0: V3, t0: f64) -> Result<Self, LqrError> {
        let n = model.n();
        let mut law = Self {
            gains,
            reference: PositionRef {
                x0,
                x_d: -E3 * model.tether_length(),
                delta: gains.delta,
                gamma: gains.gamma,
            },
            t0,
            k_x: vec![SMatrix::zeros(); n],
            k_v: vec![SMatrix::zeros(); n],
            k_s: 0.0,
            lqr_weights: None,
            gain_length: model.nominal_length,
            affine: Dynamics::new(n),
            total_mass_g: model.total_mass() * model.g,
            weights: LinkLoads::default(),
            custom: None,
            reference_piece: None,
        };
        law.update_lqr(model)?;
        Ok(law)
    }

    /// Recomputes the LQR gain if its weights changed.
    pub fn update_lqr(&mut self, model: &Model) -> Result<(), LqrError> {
        let w = self.gains.weights(model);
        if Some(w) == self.lqr_weights {
            return Ok(());
        }
        self.set_gain(model, w)
    }

    /// SPEC §8: the LQR gain scheduled over the tether's length. When the
    /// length paid out (`model.nominal_length`: a winch's drum) is more than
    /// [`SCHEDULE_STEP`] away from the one the gain was computed for, the
    /// gain and the stabilizer's hover thrust `m_T g` are recomputed for
    /// the chain of equal links of that length (the elastic tether's rest
    /// shape). Called at a step's start, so that a step runs one law;
    /// returns whether it recomputed. `x_d` stays where it was set (the
    /// paper's `−L e3` of the start, or the own reference).
    pub fn schedule(&mut self, model: &Model) -> Result<bool, LqrError> {
        let l = model.nominal_length;
        if (l - self.gain_length).abs() <= SCHEDULE_STEP * self.gain_length {
            return Ok(false);
        }
        let mut uniform = model.clone();
        let n = model.n();
        uniform.set_links(std::iter::repeat_n(l / n as f64, n), model.link_mass[0]);
        self.set_gain(&uniform, self.gains.weights(&uniform))?;
        self.total_mass_g = uniform.total_mass() * uniform.g;
        self.gain_length = l;
        Ok(true)
    }

    /// The length the gain is scheduled at now, m.
    pub fn gain_length(&self) -> f64 {
        self.gain_length
    }

    /// The LQR gain's blocks per link (`K_x`, `K_ẋ` on `Cᵀξ_i`, `Cᵀω_i`).
    pub fn gain_blocks(&self) -> (&[SMatrix<f64, 3, 2>], &[SMatrix<f64, 3, 2>]) {
        (&self.k_x, &self.k_v)
    }

    fn set_gain(&mut self, model: &Model, w: Weights) -> Result<(), LqrError> {
        let k = stabilizer_gain_with_progress(model, w, &mut |_| true)?;
        let n = model.n();
        for i in 0..n {
            self.k_x[i] = k.fixed_view::<3, 2>(0, 2 * i).into_owned();
            self.k_v[i] = k.fixed_view::<3, 2>(0, 2 * n + 2 * i).into_owned();
        }
        self.k_s = if k.ncols() > 4 * n {
            k[(0, 4 * n)]
        } else {
            0.0
        };
        self.lqr_weights = Some(w);
        Ok(())
    }

    /// The integral action's gains per axis (1/s³), the same in both
    /// phases so that its force carries over the switch without a jump:
    /// horizontally the stabilizer's LQI gain `k_s / m_T` (at the default
    /// weight `k_I` to rounding), vertically `k_I` (the linear chain has no
    /// vertical motion; there the integral pulls the tether straighter when
    /// wind bows it below `x_d`).
    ///
    /// Why one gain for both phases: with `k_I` while tracking and the
    /// LQI's larger `k_s` after, the integral's force jumps at the switch by
    /// their difference times `∫e_x` (measured on `wind-integral-n5`: a
    /// 5.4 N m moment at 3 s against 1.2 N m).
    pub fn integral_gains(&self, model: &Model) -> V3 {
        let k_h = self.k_s / model.total_mass();
        V3::new(k_h, k_h, self.gains.integral)
    }

    /// Applies changed gains (δ, γ enter `y_d`).
    pub fn set_gains(&mut self, model: &Model, gains: FlexibleGains) -> Result<(), LqrError> {
        self.gains = gains;
        self.reference.delta = gains.delta;
        self.reference.gamma = gains.gamma;
        self.update_lqr(model)
    }

    /// Whether a step starting at `t` belongs to the linear stabilizer: the
    /// switch is decided once per step, at its start, so that every stage
    /// and every feedforward prediction of the step uses the same law.
    pub fn stabilizing_at(&self, t: f64) -> bool {
        t - self.t0 >= self.gains.switch_time
    }

    /// (eqn uFT) while tracking, (eqn uLC) when `stabilizing`
    /// (see [`FlexibleLaw::stabilizing_at`]). `gravity`: the apparent
    /// gravity `g e3 − p̈0` of a moving anchor, which the ground station
    /// reports (`None`: `g e3`); it enters `𝓕` and the hover thrust.
    /// `integral`: `∫e_x dt` at `t`, used only with `gains.integral > 0`,
    /// whose acceleration `−k_I ∫e_x` joins (eqn uFT)'s commanded one, and
    /// (times the total mass) (eqn uLC)'s force.
    #[allow(clippy::too_many_arguments)]
    pub fn thrust(
        &mut self,
        model: &Model,
        t: f64,
        q: &[V3],
        w: &[V3],
        stabilizing: bool,
        gravity: Option<&V3>,
        integral: &V3,
    ) -> FlexibleOutput {
        let (mut x, mut v) = (V3::zeros(), V3::zeros());
        for ((qi, wi), li) in q.iter().zip(w).zip(&model.link_len) {
            x += qi * *li;
            v += wi.cross(qi) * *li;
        }
        let k_i = self.gains.integral;
        if stabilizing {
            // (eqn uLC): u = −K_x 𝐱 − K_ẋ 𝐱̇ − m_T g e3.
            let mut u = match gravity {
                None => -E3 * self.total_mass_g,
                Some(g) => -g * model.total_mass(),
            };
            for i in 0..q.len() {
                let xi = xi_of(&q[i]);
                u -= self.k_x[i] * nalgebra::Vector2::new(xi.x, xi.y);
                u -= self.k_v[i] * nalgebra::Vector2::new(w[i].x, w[i].y);
            }
            let e_x = x - self.reference.x_d;
            if k_i > 0.0 {
                let k = self.integral_gains(model);
                u += integral_action(&k, model.g, integral, &e_x).0 * model.total_mass();
            }
            return FlexibleOutput {
                u,
                x_ref: self.reference.x_d,
                stabilizing: true,
                b_condition: 1.0,
                e_x,
                e_v: v,
            };
        }
        let anchor = self.reference_piece.unwrap_or(t);
        let own = self
            .custom
            .as_ref()
            .and_then(|r| r.position_on_piece_of(t, anchor));
        let (yd, yd_dot, yd_ddot) = match own {
            Some(r) => r,
            None => self.reference.at(t - self.t0),
        };
        let (e_x, e_v) = (x - yd, v - yd_dot);
        // (eqn xddotFT): ẍ = −𝓕 − 𝓑 u = x0dd + B_x u.
        let weights = gravity.map(|g| {
            self.weights.set_weights(model, g);
            &self.weights
        });
        let (x0dd, b_x) = self.affine.x_ddot_affine_loaded(model, q, w, weights);
        let mut accel = yd_ddot - e_x * self.gains.kx - e_v * self.gains.kv;
        if k_i > 0.0 {
            accel += integral_action(&self.integral_gains(model), model.g, integral, &e_x).0;
        }
        let (u, cond) = damped_solve(&b_x, &(accel - x0dd));
        FlexibleOutput {
            u,
            x_ref: yd,
            stabilizing: false,
            b_condition: cond,
            e_x,
            e_v,
        }
    }
}

/// `B⁻¹ r` through the SVD with Tikhonov damping of the small singular
/// values (see [`B_DAMPING`]); returns the solution and `σ_min/σ_max`.
pub fn damped_solve(b: &M3, r: &V3) -> (V3, f64) {
    let svd = b.svd(true, true);
    let (Some(uu), Some(vt)) = (svd.u, svd.v_t) else {
        return (V3::zeros(), 0.0);
    };
    let s = svd.singular_values;
    let smax = s.max();
    if !smax.is_finite() || smax <= 0.0 {
        return (V3::zeros(), 0.0);
    }
    let mu2 = (B_DAMPING * smax).powi(2);
    let ut_r = uu.transpose() * r;
    let mut y = V3::zeros();
    for k in 0..3 {
        y[k] = ut_r[k] * s[k] / (s[k] * s[k] + mu2);
    }
    (vt.transpose() * y, s.min() / smax)
}
