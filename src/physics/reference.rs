//! The researcher's own references (SPEC §9, `[reference]`): waypoints or a
//! CSV trajectory through a C² cubic spline (or straight lines), with
//! analytic derivatives, and a piecewise-linear `T_d(t)` schedule. Beyond the
//! paper, whose references are a fixed direction, the figure-eight and
//! Section IV's `y_d(t)`.
//!
//! The same points are the vehicle's `x_d(t)` for the flexible law's
//! tracking phase and a direction `q_d(t) = p(t)/‖p(t)‖` for the taut law
//! (its `ω_d`, `ω̇_d` from `p`, `ṗ`, `p̈` in closed form).
//!
//! **The spline** is the clamped cubic: C² through every point, its end
//! slopes given: 0 for waypoints (the reference starts and ends at rest),
//! the one-sided three-point differences of the first and last samples for
//! a CSV (a trajectory sampled densely keeps its motion at the ends). Before
//! the first time and after the last the path goes on in a straight line
//! at its end velocity, so that `ṗ` is continuous there (waypoints end at
//! rest: they hold their end points). A jump in `ṗ` would be a step in the
//! commanded thrust, and the attitude feedforward's `Ω̇_c` an impulse: a
//! CSV that ends moving should last as long as the run.

use super::so3::V3;
use super::trajectory::DirectionRef;

/// How the points are joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    Linear,
    Cubic,
    /// Quintic Hermite: `p`, `ṗ`, `p̈` given at every point and matched
    /// there exactly (C²), for samples of a function with its derivatives
    /// (the Python package's `reference=callable`).
    Hermite,
}

/// What the end slopes of a cubic spline are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ends {
    /// `ṗ = 0` at both ends.
    AtRest,
    /// The three-point one-sided differences of the end samples.
    Estimated,
}

/// A path `p(t)` through `(t_k, p_k)` with its first two derivatives.
#[derive(Clone, Debug, PartialEq)]
pub struct Spline {
    t: Vec<f64>,
    p: Vec<V3>,
    /// Second derivatives at the knots (cubic, Hermite; zeros for linear).
    m: Vec<V3>,
    /// First derivatives at the knots (Hermite only).
    v: Vec<V3>,
    interpolation: Interpolation,
    /// The velocities at the two ends, for the straight lines beyond them.
    end_velocity: [V3; 2],
}

impl Spline {
    /// The spline through `points` (times strictly increasing, at least 2).
    pub fn new(
        points: &[(f64, V3)],
        interpolation: Interpolation,
        ends: Ends,
    ) -> Result<Self, String> {
        if points.len() < 2 {
            return Err(format!("needs at least 2 points, got {}", points.len()));
        }
        for (k, (t, p)) in points.iter().enumerate() {
            if !t.is_finite() || !p.iter().all(|x| x.is_finite()) {
                return Err(format!("point {k} is not finite"));
            }
            if k > 0 && *t <= points[k - 1].0 {
                return Err(format!(
                    "times must increase: point {k} at t = {t} follows t = {}",
                    points[k - 1].0
                ));
            }
        }
        let t: Vec<f64> = points.iter().map(|(t, _)| *t).collect();
        let p: Vec<V3> = points.iter().map(|(_, p)| *p).collect();
        let m = match interpolation {
            Interpolation::Linear | Interpolation::Hermite => vec![V3::zeros(); t.len()],
            Interpolation::Cubic => {
                let (s0, s1) = match ends {
                    Ends::AtRest => (V3::zeros(), V3::zeros()),
                    Ends::Estimated => (end_slope(&t, &p, false), end_slope(&t, &p, true)),
                };
                clamped_second_derivatives(&t, &p, s0, s1)
            }
        };
        let mut s = Self {
            t,
            p,
            m,
            v: Vec::new(),
            interpolation,
            end_velocity: [V3::zeros(); 2],
        };
        let n = s.t.len();
        let (first, last) = (s.eval(Some(0), s.t[0]).1, s.eval(Some(n - 2), s.t[n - 1]).1);
        s.end_velocity = [first, last];
        Ok(s)
    }

    /// The quintic Hermite path through samples `(t, p, ṗ, p̈)`: each
    /// piece matches both ends' value, rate and acceleration, so the path
    /// is C² and exact at every sample.
    pub fn hermite(samples: &[(f64, V3, V3, V3)]) -> Result<Self, String> {
        let points: Vec<(f64, V3)> = samples.iter().map(|s| (s.0, s.1)).collect();
        for (k, s) in samples.iter().enumerate() {
            if !(s.2.iter().chain(s.3.iter()).all(|x| x.is_finite())) {
                return Err(format!("the rates at sample {k} are not finite"));
            }
        }
        let mut s = Self::new(&points, Interpolation::Linear, Ends::AtRest)?;
        s.interpolation = Interpolation::Hermite;
        s.v = samples.iter().map(|s| s.2).collect();
        s.m = samples.iter().map(|s| s.3).collect();
        let n = s.t.len();
        s.end_velocity = [s.v[0], s.v[n - 1]];
        Ok(s)
    }

    /// The time span `[t_0, t_N]`.
    pub fn span(&self) -> (f64, f64) {
        (self.t[0], *self.t.last().expect("≥ 2 points"))
    }

    /// The knots.
    pub fn points(&self) -> impl Iterator<Item = (f64, V3)> + '_ {
        self.t.iter().copied().zip(self.p.iter().copied())
    }

    /// `(p, ṗ, p̈)` at `t`.
    pub fn at(&self, t: f64) -> (V3, V3, V3) {
        self.eval(self.piece(t), t)
    }

    /// `(p, ṗ, p̈)` at `t` of the polynomial piece that holds `anchor`,
    /// continued beyond its interval: what the attitude feedforward's
    /// predictions at `anchor ± h` use. Across a knot a cubic's third
    /// derivative jumps; second differences of the thrust there would turn
    /// that jump into an impulse of `Ω̇_c` (every knot of a CSV sampled each
    /// millisecond kicked Fig. 3's attitude by 7 N m), where the law's own
    /// `Ω̇_c` between knots is the piece's, exactly.
    pub fn at_on_piece_of(&self, t: f64, anchor: f64) -> (V3, V3, V3) {
        self.eval(self.piece(anchor), t)
    }

    /// Which piece holds `t`: `None` before (`Some(n − 1)` after) the span,
    /// else the interval `[t_i, t_{i+1}]` (the last one for `t_N`).
    fn piece(&self, t: f64) -> Option<usize> {
        let n = self.t.len();
        if t < self.t[0] {
            return None;
        }
        if t > self.t[n - 1] {
            return Some(n - 1);
        }
        Some((self.t.partition_point(|&tk| tk <= t).max(1) - 1).min(n - 2))
    }

    fn eval(&self, piece: Option<usize>, t: f64) -> (V3, V3, V3) {
        let n = self.t.len();
        let Some(i) = piece.filter(|&i| i < n - 1) else {
            // The straight lines beyond the ends.
            let (k, v) = match piece {
                None => (0, self.end_velocity[0]),
                Some(_) => (n - 1, self.end_velocity[1]),
            };
            return (self.p[k] + v * (t - self.t[k]), v, V3::zeros());
        };
        let h = self.t[i + 1] - self.t[i];
        let (a, b) = (self.t[i + 1] - t, t - self.t[i]);
        let (p0, p1) = (self.p[i], self.p[i + 1]);
        match self.interpolation {
            Interpolation::Linear => (p0 * (a / h) + p1 * (b / h), (p1 - p0) / h, V3::zeros()),
            Interpolation::Hermite => {
                let s = b / h;
                let (v0, v1, a0, a1) = (self.v[i], self.v[i + 1], self.m[i], self.m[i + 1]);
                let (s2, s3) = (s * s, s * s * s);
                let (s4, s5) = (s3 * s, s3 * s2);
                // The quintic Hermite basis and its first two derivatives in s.
                let h0 = [
                    1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
                    -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
                    -60.0 * s + 180.0 * s2 - 120.0 * s3,
                ];
                let h1 = [
                    s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
                    1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
                    -36.0 * s + 96.0 * s2 - 60.0 * s3,
                ];
                let h2 = [
                    0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5,
                    s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4,
                    1.0 - 9.0 * s + 18.0 * s2 - 10.0 * s3,
                ];
                let h3 = [
                    0.5 * s3 - s4 + 0.5 * s5,
                    1.5 * s2 - 4.0 * s3 + 2.5 * s4,
                    3.0 * s - 12.0 * s2 + 10.0 * s3,
                ];
                let h4 = [
                    -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
                    -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
                    -24.0 * s + 84.0 * s2 - 60.0 * s3,
                ];
                let h5 = [
                    10.0 * s3 - 15.0 * s4 + 6.0 * s5,
                    30.0 * s2 - 60.0 * s3 + 30.0 * s4,
                    60.0 * s - 180.0 * s2 + 120.0 * s3,
                ];
                let at = |k: usize| {
                    p0 * h0[k]
                        + v0 * (h * h1[k])
                        + a0 * (h * h * h2[k])
                        + a1 * (h * h * h3[k])
                        + v1 * (h * h4[k])
                        + p1 * h5[k]
                };
                (at(0), at(1) / h, at(2) / (h * h))
            }
            Interpolation::Cubic => {
                let (m0, m1) = (self.m[i], self.m[i + 1]);
                let c0 = p0 / h - m0 * (h / 6.0);
                let c1 = p1 / h - m1 * (h / 6.0);
                let p =
                    m0 * (a * a * a / (6.0 * h)) + m1 * (b * b * b / (6.0 * h)) + c0 * a + c1 * b;
                let v = -m0 * (a * a / (2.0 * h)) + m1 * (b * b / (2.0 * h)) - c0 + c1;
                let acc = m0 * (a / h) + m1 * (b / h);
                (p, v, acc)
            }
        }
    }
}

/// The slope at the first (or last) sample from three: second order.
fn end_slope(t: &[f64], p: &[V3], last: bool) -> V3 {
    let n = t.len();
    if n < 3 {
        return (p[n - 1] - p[0]) / (t[n - 1] - t[0]);
    }
    // The derivative of the parabola through three samples at the first.
    let (i0, i1, i2) = if last {
        (n - 1, n - 2, n - 3)
    } else {
        (0, 1, 2)
    };
    let (h1, h2) = (t[i1] - t[i0], t[i2] - t[i0]);
    let (d1, d2) = ((p[i1] - p[i0]) / h1, (p[i2] - p[i0]) / h2);
    // p(t0 + s) = p0 + A s + B s²: A = (d1 h2 − d2 h1)/(h2 − h1).
    (d1 * h2 - d2 * h1) / (h2 - h1)
}

/// The knots' second derivatives of the cubic spline with end slopes `s0`,
/// `s1` (the tridiagonal system by the Thomas algorithm: O(N)).
fn clamped_second_derivatives(t: &[f64], p: &[V3], s0: V3, s1: V3) -> Vec<V3> {
    let n = t.len();
    let h: Vec<f64> = (0..n - 1).map(|i| t[i + 1] - t[i]).collect();
    let slope = |i: usize| (p[i + 1] - p[i]) / h[i];
    // Rows: sub a, diagonal b, super c, right side d.
    let mut a = vec![0.0; n];
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut d = vec![V3::zeros(); n];
    b[0] = 2.0 * h[0];
    c[0] = h[0];
    d[0] = (slope(0) - s0) * 6.0;
    for i in 1..n - 1 {
        a[i] = h[i - 1];
        b[i] = 2.0 * (h[i - 1] + h[i]);
        c[i] = h[i];
        d[i] = (slope(i) - slope(i - 1)) * 6.0;
    }
    a[n - 1] = h[n - 2];
    b[n - 1] = 2.0 * h[n - 2];
    d[n - 1] = (s1 - slope(n - 2)) * 6.0;
    for i in 1..n {
        let w = a[i] / b[i - 1];
        b[i] -= w * c[i - 1];
        let prev = d[i - 1];
        d[i] -= prev * w;
    }
    let mut m = vec![V3::zeros(); n];
    m[n - 1] = d[n - 1] / b[n - 1];
    for i in (0..n - 1).rev() {
        m[i] = (d[i] - m[i + 1] * c[i]) / b[i];
    }
    m
}

/// What the points of a reference are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Points {
    /// Waypoints: positions for the flexible law, directions for the taut.
    Either,
    /// A CSV's `xd_*` columns: positions.
    Positions,
    /// A CSV's `qd_*` columns: directions.
    Directions,
}

/// SPEC §9's reference: a path, a `T_d` schedule, or both.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    pub path: Option<Spline>,
    pub points: Points,
    /// `(t, T_d)`, piecewise linear, held outside.
    pub tension: Vec<(f64, f64)>,
}

impl Reference {
    /// `q_d = p/‖p‖` and its `ω_d = q × q̇`, `ω̇_d = q × q̈` at `t`.
    pub fn direction_at(&self, t: f64) -> Option<DirectionRef> {
        self.direction_on_piece_of(t, t)
    }

    /// [`Reference::direction_at`] on the piece of `anchor`
    /// ([`Spline::at_on_piece_of`]).
    pub fn direction_on_piece_of(&self, t: f64, anchor: f64) -> Option<DirectionRef> {
        let (p, v, a) = self.path.as_ref()?.at_on_piece_of(t, anchor);
        Some(direction_of(&p, &v, &a))
    }

    /// `(x_d, ẋ_d, ẍ_d)` at `t`.
    pub fn position_at(&self, t: f64) -> Option<(V3, V3, V3)> {
        self.position_on_piece_of(t, t)
    }

    /// [`Reference::position_at`] on the piece of `anchor`.
    pub fn position_on_piece_of(&self, t: f64, anchor: f64) -> Option<(V3, V3, V3)> {
        Some(self.path.as_ref()?.at_on_piece_of(t, anchor))
    }

    /// `T_d(t)`, if scheduled.
    pub fn tension_at(&self, t: f64) -> Option<f64> {
        let s = &self.tension;
        let first = s.first()?;
        if t <= first.0 {
            return Some(first.1);
        }
        let last = s.last().expect("non-empty");
        if t >= last.0 {
            return Some(last.1);
        }
        let i = s.partition_point(|&(tk, _)| tk <= t) - 1;
        let ((t0, v0), (t1, v1)) = (s[i], s[i + 1]);
        Some(v0 + (v1 - v0) * (t - t0) / (t1 - t0))
    }
}

/// The direction `u = p/‖p‖` with `ω = u × u̇` and `ω̇ = u × ü`, from
/// `p = r u`: `u̇ = (ṗ − u (u·ṗ))/r`, `ü = (p̈ − (u̇·ṗ + u·p̈) u − 2 (u·ṗ) u̇)/r`.
pub fn direction_of(p: &V3, v: &V3, a: &V3) -> DirectionRef {
    let r = p.norm();
    let u = p / r;
    let u_dot = (v - u * u.dot(v)) / r;
    let u_ddot = (a - u * (u_dot.dot(v) + u.dot(a)) - u_dot * (2.0 * u.dot(v))) / r;
    DirectionRef {
        q: u,
        omega: u.cross(&u_dot),
        omega_dot: u.cross(&u_ddot),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(v: &[(f64, [f64; 3])]) -> Vec<(f64, V3)> {
        v.iter()
            .map(|(t, p)| (*t, V3::new(p[0], p[1], p[2])))
            .collect()
    }

    #[test]
    fn the_spline_passes_through_every_point_and_is_c2() {
        let p = pts(&[
            (0.0, [0.0, 0.0, -5.0]),
            (1.5, [2.0, 1.0, -4.0]),
            (2.0, [2.5, -1.0, -4.5]),
            (4.0, [-1.0, 0.5, -3.0]),
            (7.0, [0.0, 0.0, -5.0]),
        ]);
        let s = Spline::new(&p, Interpolation::Cubic, Ends::AtRest).unwrap();
        for (t, q) in &p {
            assert!((s.at(*t).0 - q).norm() < 1e-12, "t = {t}");
        }
        // At rest at both ends, and C² at every inner knot.
        assert!(s.at(0.0).1.norm() < 1e-12 && s.at(7.0).1.norm() < 1e-12);
        assert!(s.at(-1.0).1.norm() < 1e-12 && (s.at(-1.0).0 - p[0].1).norm() < 1e-12);
        let e = 1e-9;
        assert!(s.at(e).1.norm() < 1e-7 && s.at(7.0 - e).1.norm() < 1e-7);
        for (t, _) in &p[1..p.len() - 1] {
            let (l, r) = (s.at(t - e), s.at(t + e));
            assert!(
                (l.1 - r.1).norm() < 1e-7 && (l.2 - r.2).norm() < 1e-6,
                "t = {t}"
            );
        }
        // Derivatives against central differences.
        for t in [0.3, 1.7, 2.9, 5.5] {
            let h = 1e-5;
            let (_, v, a) = s.at(t);
            let fd1 = (s.at(t + h).0 - s.at(t - h).0) / (2.0 * h);
            let fd2 = (s.at(t + h).1 - s.at(t - h).1) / (2.0 * h);
            assert!(
                (fd1 - v).norm() < 1e-6 && (fd2 - a).norm() < 1e-6,
                "t = {t}"
            );
        }
    }

    #[test]
    fn the_spline_of_a_cubic_is_the_cubic() {
        // p(t) = 3t² − 2t³ on [0, 1] starts and ends at rest: the clamped
        // spline through any of its samples is p itself (a cubic is its own
        // spline), and so are its derivatives 6t − 6t² and 6 − 12t.
        let f = |t: f64| {
            V3::new(
                3.0 * t * t - 2.0 * t * t * t,
                t * t * (3.0 - 2.0 * t) * 2.0,
                1.0,
            )
        };
        let p: Vec<(f64, V3)> = [0.0, 0.2, 0.45, 0.7, 1.0]
            .iter()
            .map(|&t| (t, f(t)))
            .collect();
        let s = Spline::new(&p, Interpolation::Cubic, Ends::AtRest).unwrap();
        for k in 0..=50 {
            let t = k as f64 / 50.0;
            let (x, v, a) = s.at(t);
            assert!((x - f(t)).norm() < 1e-13, "t = {t}");
            assert!((v.x - (6.0 * t - 6.0 * t * t)).abs() < 1e-12);
            if k > 0 && k < 50 {
                assert!((a.x - (6.0 - 12.0 * t)).abs() < 1e-11, "t = {t}: {}", a.x);
            }
        }
        // With estimated end slopes a quadratic's samples give it exactly.
        let g = |t: f64| V3::new(1.0 + 2.0 * t - 0.5 * t * t, 0.0, 0.0);
        let q: Vec<(f64, V3)> = [0.0, 0.4, 1.0, 1.3, 2.0]
            .iter()
            .map(|&t| (t, g(t)))
            .collect();
        let s = Spline::new(&q, Interpolation::Cubic, Ends::Estimated).unwrap();
        for t in [0.1, 0.77, 1.5, 1.99] {
            assert!((s.at(t).0 - g(t)).norm() < 1e-13, "t = {t}");
            assert!((s.at(t).1.x - (2.0 - t)).abs() < 1e-12);
        }
    }

    #[test]
    fn the_quintic_hermite_path_matches_a_smooth_function_and_its_rates() {
        // Samples of p(t) = (sin 2t, t³, e^(−t)) every 0.1 s with their
        // exact rates: matched at every sample, C² between, and within the
        // quintic's O(h⁶) of the function in between.
        let f = |t: f64| {
            (
                V3::new((2.0 * t).sin(), t * t * t, (-t).exp()),
                V3::new(2.0 * (2.0 * t).cos(), 3.0 * t * t, -(-t).exp()),
                V3::new(-4.0 * (2.0 * t).sin(), 6.0 * t, (-t).exp()),
            )
        };
        let samples: Vec<_> = (0..=20)
            .map(|k| {
                let t = k as f64 * 0.1;
                let (p, v, a) = f(t);
                (t, p, v, a)
            })
            .collect();
        let s = Spline::hermite(&samples).unwrap();
        for (t, p, v, a) in &samples {
            let (q, w, b) = s.at(*t);
            assert!(
                (q - p).norm() < 1e-13 && (w - v).norm() < 1e-12 && (b - a).norm() < 1e-10,
                "t = {t}"
            );
        }
        for k in 0..200 {
            let t = 0.005 + k as f64 * 0.01;
            let (p, v, a) = f(t);
            let (q, w, b) = s.at(t);
            assert!((q - p).norm() < 1e-8, "t = {t}: {}", (q - p).norm());
            assert!((w - v).norm() < 1e-6 && (b - a).norm() < 1e-4, "t = {t}");
        }
        // A cubic is its own quintic Hermite interpolant.
        let g = |t: f64| {
            (
                V3::new(t * t * t - t, 0.0, 0.0),
                V3::new(3.0 * t * t - 1.0, 0.0, 0.0),
                V3::new(6.0 * t, 0.0, 0.0),
            )
        };
        let samples: Vec<_> = [0.0, 0.7, 1.0]
            .iter()
            .map(|&t| {
                let (p, v, a) = g(t);
                (t, p, v, a)
            })
            .collect();
        let s = Spline::hermite(&samples).unwrap();
        for t in [0.2, 0.5, 0.85] {
            assert!(
                (s.at(t).0 - g(t).0).norm() < 1e-14 && (s.at(t).2 - g(t).2).norm() < 1e-12,
                "t = {t}"
            );
        }
    }

    #[test]
    fn straight_lines_and_held_ends() {
        let p = pts(&[(1.0, [0.0, 0.0, 0.0]), (3.0, [2.0, 0.0, 4.0])]);
        let s = Spline::new(&p, Interpolation::Linear, Ends::AtRest).unwrap();
        assert_eq!(
            s.at(2.0),
            (V3::new(1.0, 0.0, 2.0), V3::new(1.0, 0.0, 2.0), V3::zeros())
        );
        // Beyond the ends: straight on at the end velocity (ṗ continuous).
        assert_eq!(
            s.at(0.0),
            (
                V3::new(-1.0, 0.0, -2.0),
                V3::new(1.0, 0.0, 2.0),
                V3::zeros()
            )
        );
        assert_eq!(
            s.at(4.0),
            (V3::new(3.0, 0.0, 6.0), V3::new(1.0, 0.0, 2.0), V3::zeros())
        );
        // Waypoints end at rest: they hold.
        let c = Spline::new(&p, Interpolation::Cubic, Ends::AtRest).unwrap();
        assert_eq!(
            c.at(9.0),
            (V3::new(2.0, 0.0, 4.0), V3::zeros(), V3::zeros())
        );
        assert!(Spline::new(&p[..1], Interpolation::Linear, Ends::AtRest).is_err());
        let back = pts(&[(1.0, [0.0; 3]), (1.0, [1.0; 3])]);
        let e = Spline::new(&back, Interpolation::Cubic, Ends::AtRest).unwrap_err();
        assert!(e.contains("times must increase"), "{e}");
    }

    #[test]
    fn the_direction_s_rates_are_those_of_the_normalized_path() {
        let p = pts(&[
            (0.0, [0.0, 0.0, -1.0]),
            (2.0, [1.0, 0.5, -1.0]),
            (4.0, [-0.5, 1.0, -2.0]),
            (6.0, [0.0, 0.0, -1.0]),
        ]);
        let r = Reference {
            path: Some(Spline::new(&p, Interpolation::Cubic, Ends::AtRest).unwrap()),
            points: Points::Either,
            tension: vec![(0.0, 10.0), (8.0, 20.0)],
        };
        for t in [0.5, 2.3, 3.9, 5.1] {
            let h = 1e-5;
            let d = r.direction_at(t).unwrap();
            assert!((d.q.norm() - 1.0).abs() < 1e-15 && d.omega.dot(&d.q).abs() < 1e-14);
            let q_fd =
                (r.direction_at(t + h).unwrap().q - r.direction_at(t - h).unwrap().q) / (2.0 * h);
            assert!((d.omega.cross(&d.q) - q_fd).norm() < 1e-8, "t = {t}");
            let w_fd = (r.direction_at(t + h).unwrap().omega
                - r.direction_at(t - h).unwrap().omega)
                / (2.0 * h);
            assert!((d.omega_dot - w_fd).norm() < 1e-6, "t = {t}");
        }
        assert_eq!(r.tension_at(-1.0), Some(10.0));
        assert_eq!(r.tension_at(2.0), Some(12.5));
        assert_eq!(r.tension_at(50.0), Some(20.0));
    }
}
