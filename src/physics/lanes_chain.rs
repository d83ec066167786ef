//! Scenarios in SIMD lanes (issue 23): the chain sweep of
//! [`super::dynamics`] for [`WIDTH`] chains of the same n at once, one
//! chain per lane. Every number is an [`Fv`], one value per scenario, so
//! every operation is vertical: no broadcasts, no horizontal sums, no lane
//! that is padding (the single sweep's lanes hold x, y, z and a pad, and
//! spend a third of its instructions moving numbers between lanes).
//!
//! **Bit for bit the single sweep.** Each lane does exactly the IEEE
//! operations of [`super::dynamics::ChainSolver`]'s backward and forward
//! passes (plain chain, one right-hand side), in the same order: the
//! products with the identity's columns included (`0 · m` is computed, not
//! dropped, since `x + 0` is not `x` for `x = −0`), `(a + b) + c` where the
//! single sweep adds three lanes, no fused multiply–add. So a lane's `ω̇`
//! equals the single sweep's for its chain, bits included; the tests hold
//! the two equal for random states and models, and whole runs equal their
//! single runs.
//!
//! [`M3L`] does the same for the vehicle's 3 × 3 matrices (nalgebra's
//! products, in nalgebra's order).
//!
//! `[f64; WIDTH]` with element-wise operations, inlined: in a build for
//! AVX2 (`.cargo/config.toml`) LLVM emits one 256-bit instruction per
//! operation of four lanes, in one for AVX-512 one 512-bit instruction per
//! operation of eight; elsewhere the same code runs on SSE2 pairs or
//! scalars, same results.

use super::model::Model;
use super::so3::{M3, V3};
use std::ops::{Add, Div, Mul, Sub};

/// Scenarios per lane group: eight in a build for AVX-512 (one 512-bit
/// register of f64), else four (AVX2's 256 bits). The `lanes8` feature
/// forces eight, to run the eight-wide code on a machine without AVX-512
/// (the tests do: each lane's bits do not depend on the width).
pub const WIDTH: usize = if cfg!(any(target_feature = "avx512f", feature = "lanes8")) {
    8
} else {
    4
};

/// One f64 per scenario (aligned to the vector register of its width).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(
    any(target_feature = "avx512f", feature = "lanes8"),
    repr(C, align(64))
)]
#[cfg_attr(
    not(any(target_feature = "avx512f", feature = "lanes8")),
    repr(C, align(32))
)]
pub(crate) struct Fv(pub(crate) [f64; WIDTH]);

impl Fv {
    #[inline(always)]
    pub(crate) fn splat(x: f64) -> Self {
        Fv([x; WIDTH])
    }

    #[inline(always)]
    pub(crate) fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Fv(std::array::from_fn(f))
    }

    #[inline(always)]
    pub(crate) fn sqrt(self) -> Self {
        Fv(self.0.map(f64::sqrt))
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Fv {
            type Output = Fv;
            #[inline(always)]
            fn $f(self, o: Fv) -> Fv {
                let (a, b) = (self.0, o.0);
                Fv(std::array::from_fn(|k| a[k] $op b[k]))
            }
        }
        impl $tr<f64> for Fv {
            type Output = Fv;
            #[inline(always)]
            fn $f(self, s: f64) -> Fv {
                let a = self.0;
                Fv(std::array::from_fn(|k| a[k] $op s))
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

/// A 3-vector per scenario.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct X3 {
    pub(crate) x: Fv,
    pub(crate) y: Fv,
    pub(crate) z: Fv,
}

impl X3 {
    /// Component k.
    #[inline(always)]
    fn c(&self, k: usize) -> Fv {
        match k {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }

    #[inline(always)]
    fn map(&self, f: impl Fn(Fv) -> Fv) -> X3 {
        X3 {
            x: f(self.x),
            y: f(self.y),
            z: f(self.z),
        }
    }

    #[inline(always)]
    fn zip(&self, o: &X3, f: impl Fn(Fv, Fv) -> Fv) -> X3 {
        X3 {
            x: f(self.x, o.x),
            y: f(self.y, o.y),
            z: f(self.z, o.z),
        }
    }

    #[inline(always)]
    pub(crate) fn add(&self, o: &X3) -> X3 {
        self.zip(o, |a, b| a + b)
    }

    #[inline(always)]
    pub(crate) fn sub(&self, o: &X3) -> X3 {
        self.zip(o, |a, b| a - b)
    }

    #[inline(always)]
    pub(crate) fn scale(&self, s: Fv) -> X3 {
        self.map(|a| a * s)
    }

    /// Each component divided by `s` (nalgebra's `v /= s`).
    #[inline(always)]
    pub(crate) fn map_div(&self, s: Fv) -> X3 {
        self.map(|a| a / s)
    }

    /// `(x x' + y y') + z z'`: nalgebra's `dot` and the lanes' `sum3`.
    #[inline(always)]
    pub(crate) fn dot(&self, o: &X3) -> Fv {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// nalgebra's `cross`, term by term.
    #[inline(always)]
    pub(crate) fn cross(&self, b: &X3) -> X3 {
        X3 {
            x: self.y * b.z - self.z * b.y,
            y: self.z * b.x - self.x * b.z,
            z: self.x * b.y - self.y * b.x,
        }
    }

    /// Column k of the identity.
    #[inline(always)]
    fn unit(k: usize) -> X3 {
        let (one, zero) = (Fv::splat(1.0), Fv::splat(0.0));
        X3 {
            x: if k == 0 { one } else { zero },
            y: if k == 1 { one } else { zero },
            z: if k == 2 { one } else { zero },
        }
    }

    /// Column k of the identity times `s`, as the single sweep computes
    /// `e_k · s` (`1 · s` is `s`; `0 · s` is computed, once).
    #[inline(always)]
    fn e(k: usize, s: &Scaled) -> X3 {
        X3 {
            x: if k == 0 { s.s } else { s.zero },
            y: if k == 1 { s.s } else { s.zero },
            z: if k == 2 { s.s } else { s.zero },
        }
    }
}

impl X3 {
    /// The lanes of `f(k)`, lane k.
    #[inline(always)]
    pub(crate) fn gather(f: impl Fn(usize) -> V3) -> X3 {
        let v: [V3; WIDTH] = std::array::from_fn(f);
        X3 {
            x: Fv::from_fn(|k| v[k].x),
            y: Fv::from_fn(|k| v[k].y),
            z: Fv::from_fn(|k| v[k].z),
        }
    }

    /// Lane k.
    #[inline(always)]
    pub(crate) fn lane(&self, k: usize) -> V3 {
        V3::new(self.x.0[k], self.y.0[k], self.z.0[k])
    }

    /// Sets lane k to `v`.
    #[inline(always)]
    pub(crate) fn set_lane(&mut self, k: usize, v: &V3) {
        (self.x.0[k], self.y.0[k], self.z.0[k]) = (v.x, v.y, v.z);
    }

    /// `−v`, each component's sign flipped (nalgebra's `Neg`).
    #[inline(always)]
    pub(crate) fn neg(&self) -> X3 {
        self.map(|a| Fv(a.0.map(|x| -x)))
    }
}

/// A 3 × 3 matrix per lane, as nalgebra stores one: by columns. Its
/// products do nalgebra's operations in nalgebra's order (entry
/// `(i, j)` of `A B` is `(a_i0 b_0j + a_i1 b_1j) + a_i2 b_2j`), which the
/// tests hold bit for bit against nalgebra.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct M3L {
    pub(crate) c: [X3; 3],
}

impl M3L {
    /// The lanes of `f(k)`, lane k.
    pub(crate) fn gather(f: impl Fn(usize) -> M3) -> M3L {
        let m: [M3; WIDTH] = std::array::from_fn(f);
        M3L {
            c: std::array::from_fn(|j| X3::gather(|k| m[k].column(j).into_owned())),
        }
    }

    /// Lane k.
    pub(crate) fn lane(&self, k: usize) -> M3 {
        M3::from_columns(&[self.c[0].lane(k), self.c[1].lane(k), self.c[2].lane(k)])
    }

    #[inline(always)]
    fn zip(&self, o: &M3L, f: impl Fn(&X3, &X3) -> X3) -> M3L {
        M3L {
            c: [
                f(&self.c[0], &o.c[0]),
                f(&self.c[1], &o.c[1]),
                f(&self.c[2], &o.c[2]),
            ],
        }
    }

    #[inline(always)]
    pub(crate) fn add(&self, o: &M3L) -> M3L {
        self.zip(o, X3::add)
    }

    #[inline(always)]
    pub(crate) fn sub(&self, o: &M3L) -> M3L {
        self.zip(o, X3::sub)
    }

    #[inline(always)]
    pub(crate) fn scale(&self, s: Fv) -> M3L {
        M3L {
            c: [self.c[0].scale(s), self.c[1].scale(s), self.c[2].scale(s)],
        }
    }

    /// `M v`.
    #[inline(always)]
    pub(crate) fn mul_vec(&self, v: &X3) -> X3 {
        mat_vec(&self.c, v)
    }

    /// `A B`, column by column.
    #[inline(always)]
    pub(crate) fn mul(&self, b: &M3L) -> M3L {
        M3L {
            c: [
                self.mul_vec(&b.c[0]),
                self.mul_vec(&b.c[1]),
                self.mul_vec(&b.c[2]),
            ],
        }
    }

    #[inline(always)]
    pub(crate) fn transpose(&self) -> M3L {
        let c = &self.c;
        M3L {
            c: [
                X3 {
                    x: c[0].x,
                    y: c[1].x,
                    z: c[2].x,
                },
                X3 {
                    x: c[0].y,
                    y: c[1].y,
                    z: c[2].y,
                },
                X3 {
                    x: c[0].z,
                    y: c[1].z,
                    z: c[2].z,
                },
            ],
        }
    }

    /// [`crate::physics::so3::hat`]: columns `(0, z, −y)`, `(−z, 0, x)`,
    /// `(y, −x, 0)`.
    #[inline(always)]
    pub(crate) fn hat(w: &X3) -> M3L {
        let zero = Fv::splat(0.0);
        let neg = |a: Fv| Fv(a.0.map(|x| -x));
        M3L {
            c: [
                X3 {
                    x: zero,
                    y: w.z,
                    z: neg(w.y),
                },
                X3 {
                    x: neg(w.z),
                    y: zero,
                    z: w.x,
                },
                X3 {
                    x: w.y,
                    y: neg(w.x),
                    z: zero,
                },
            ],
        }
    }

    /// [`crate::physics::so3::reorthonormalize`]: two Newton–Schulz steps
    /// `R ← R (3I − RᵀR) / 2`.
    #[inline(always)]
    pub(crate) fn reorthonormalize(&self) -> M3L {
        let three = M3L::gather(|_| M3::identity() * 3.0);
        let mut r = *self;
        for _ in 0..2 {
            let rtr = r.transpose().mul(&r);
            r = r.mul(&three.sub(&rtr)).scale(Fv::splat(0.5));
        }
        r
    }
}

/// `M v` for M given by its columns: `(m₀ vx + m₁ vy) + m₂ vz`, as
/// [`super::lanes::mat_vec`].
#[inline(always)]
fn mat_vec(m: &[X3; 3], v: &X3) -> X3 {
    X3 {
        x: m[0].x * v.x + m[1].x * v.y + m[2].x * v.z,
        y: m[0].y * v.x + m[1].y * v.y + m[2].y * v.z,
        z: m[0].z * v.x + m[1].z * v.y + m[2].z * v.z,
    }
}

/// Column k of `Ñ = β P − l Â_⊥`: row j is
/// `(δ_kj − q_j q_k) β − ((a_kj − q_j u_k) − v_j q_k) l`, as the single
/// sweep's `(e_k − q q_k) β − (a_k − q u_k − v q_k) l`.
#[inline(always)]
fn nt_col(k: usize, q: &X3, u: &X3, v: &X3, ak: &X3, beta: Fv, li: Fv) -> X3 {
    let (qk, uk) = (q.c(k), u.c(k));
    let e = X3::unit(k);
    X3 {
        x: (e.x - q.x * qk) * beta - (ak.x - q.x * uk - v.x * qk) * li,
        y: (e.y - q.y * qk) * beta - (ak.y - q.y * uk - v.y * qk) * li,
        z: (e.z - q.z * qk) * beta - (ak.z - q.z * uk - v.z * qk) * li,
    }
}

/// Row j of `h (Ñ h_k)` (the single sweep's `mat_vec(h, nth_k)`).
#[inline(always)]
fn hnh(h: &[X3; 3], nth_k: &X3, j: usize) -> Fv {
    h[0].c(j) * nth_k.x + h[1].c(j) * nth_k.y + h[2].c(j) * nth_k.z
}

/// A number and `0 ·` it, as `e_k · s` needs them ([`X3::e`]).
#[derive(Clone, Copy, Debug, Default)]
struct Scaled {
    s: Fv,
    zero: Fv,
}

impl Scaled {
    fn new(s: Fv) -> Self {
        Self {
            s,
            zero: Fv::splat(0.0) * s,
        }
    }
}

/// What the sweep computes of a link's constants, computed once, by the
/// same operations: `α = m l/3` (a division), `l²`, `m/2`, `(m/2) g`,
/// `m g`.
#[derive(Clone, Copy, Debug)]
struct Link {
    len: Fv,
    alpha: Fv,
    len2: Fv,
    mass: Scaled,
    half: Scaled,
    half_g: Scaled,
    mass_g: Scaled,
}

/// The sweep of [`super::dynamics::ChainSolver`] for up to [`WIDTH`]
/// chains with the same number of links: each lane its own masses,
/// lengths and gravity. Scratch allocated once.
#[derive(Clone, Debug)]
pub(crate) struct LaneChain {
    nh: Vec<[X3; 3]>,
    sigma: Vec<X3>,
    links: Vec<Link>,
    m: Scaled,
    stretch: Fv,
}

impl LaneChain {
    /// The chains of `models` (all of one n), lane by lane; lanes past
    /// `models.len()` repeat the last (their results are not read).
    pub(crate) fn new(models: &[&Model]) -> Self {
        let n = models[0].n();
        let lane = |k: usize| models[k.min(models.len() - 1)];
        let g = Fv::from_fn(|k| lane(k).g);
        let links = (0..n)
            .map(|i| {
                let mi = Fv::from_fn(|k| lane(k).link_mass[i]);
                let li = Fv::from_fn(|k| lane(k).link_len[i]);
                let half = Fv::splat(0.5) * mi;
                Link {
                    len: li,
                    alpha: mi * li / 3.0,
                    len2: li * li,
                    mass: Scaled::new(mi),
                    half: Scaled::new(half),
                    half_g: Scaled::new(half * g),
                    mass_g: Scaled::new(mi * g),
                }
            })
            .collect();
        Self {
            nh: vec![[X3::default(); 3]; n],
            sigma: vec![X3::default(); n],
            links,
            m: Scaled::new(Fv::from_fn(|k| lane(k).m)),
            stretch: Fv::from_fn(|k| lane(k).stretch_accel),
        }
    }

    /// `ω̇_i` of (eqn widot) for every lane: the single sweep's
    /// `Dynamics::omega_dot` with `top = u + m g e3` (the thrust and the
    /// vehicle's weight, as that sweep forms it), operation for operation.
    ///
    /// `loads`: per link, the vector the single sweep adds to the moment's
    /// right-hand side and the force it adds to the chain's (with
    /// `LinkLoads`, its `moment[i]` and `force[i]`; for a lane without
    /// loads, `e3 (m_i/2) g` and `e3 m_i g`, the very products the plain
    /// sweep adds), and `top = u + vehicle` then. `None`: every lane plain.
    pub(crate) fn omega_dot(
        &mut self,
        q: &[X3],
        omega: &[X3],
        top: &X3,
        loads: Option<(&[X3], &[X3])>,
        omega_dot: &mut [X3],
    ) {
        let n = q.len();
        debug_assert_eq!(n, self.nh.len());
        let m = &self.m;
        let mut a = [X3::e(0, m), X3::e(1, m), X3::e(2, m)];
        let mut c = *top;
        for i in (0..n).rev() {
            let link = &self.links[i];
            let li = link.len;
            let qv = q[i];
            // ‖ω‖² − l̈/l: nalgebra's norm_squared is `0 + dot`, the dot
            // product's bits (a sum of squares is ≥ +0).
            let w2 = omega[i].dot(&omega[i]) - self.stretch;
            let v = mat_vec(&a, &qv);
            let s = qv.dot(&v);
            let u = v.sub(&qv.scale(s));
            let tr = a[0].x + a[1].y + a[2].z;
            let sq = X3 {
                x: a[0].x * a[0].x + a[1].x * a[1].x + a[2].x * a[2].x,
                y: a[0].y * a[0].y + a[1].y * a[1].y + a[2].y * a[2].y,
                z: a[0].z * a[0].z + a[1].z * a[1].z + a[2].z * a[2].z,
            };
            let sigma2 = Fv::splat(0.5) * (tr * tr - (sq.x + sq.y + sq.z));
            let det_a = sigma2 - s * tr + v.dot(&v);
            let tau = tr - s;
            let alpha = link.alpha;
            let beta = alpha + li * tau;
            let inv = Fv::splat(1.0) / (alpha * beta + link.len2 * det_a);
            // Ñ = β P − l Â_⊥, column k: (e_k − q q_k) β − (a_k − q u_k − v q_k) l.
            let nt = [
                nt_col(0, &qv, &u, &v, &a[0], beta, li),
                nt_col(1, &qv, &u, &v, &a[1], beta, li),
                nt_col(2, &qv, &u, &v, &a[2], beta, li),
            ];
            let half = &link.half;
            let h = [
                a[0].add(&X3::e(0, half)),
                a[1].add(&X3::e(1, half)),
                a[2].add(&X3::e(2, half)),
            ];
            let nth = [
                mat_vec(&nt, &h[0]),
                mat_vec(&nt, &h[1]),
                mat_vec(&nt, &h[2]),
            ];
            // The upper triangle of h Ñ h (column k, row j ≤ k), mirrored.
            let (h00, h10, h11, h20, h21, h22) = (
                hnh(&h, &nth[0], 0),
                hnh(&h, &nth[1], 0),
                hnh(&h, &nth[1], 1),
                hnh(&h, &nth[2], 0),
                hnh(&h, &nth[2], 1),
                hnh(&h, &nth[2], 2),
            );
            let hm = [
                X3 {
                    x: h00,
                    y: h10,
                    z: h20,
                },
                X3 {
                    x: h10,
                    y: h11,
                    z: h21,
                },
                X3 {
                    x: h20,
                    y: h21,
                    z: h22,
                },
            ];
            let extra = match loads {
                None => X3::e(2, &link.half_g),
                Some((moment, _)) => moment[i],
            };
            let rhs = c.add(&v.scale(li * w2)).add(&extra);
            let sigma = mat_vec(&nt, &rhs).scale(inv).sub(&qv.scale(w2));
            let nh = [nth[0].scale(inv), nth[1].scale(inv), nth[2].scale(inv)];
            let li_inv = li * inv;
            a = [
                a[0].add(&X3::e(0, &link.mass)).sub(&hm[0].scale(li_inv)),
                a[1].add(&X3::e(1, &link.mass)).sub(&hm[1].scale(li_inv)),
                a[2].add(&X3::e(2, &link.mass)).sub(&hm[2].scale(li_inv)),
            ];
            c = c.sub(&mat_vec(&h, &sigma).scale(li));
            c = c.add(&match loads {
                None => X3::e(2, &link.mass_g),
                Some((_, force)) => force[i],
            });
            self.nh[i] = nh;
            self.sigma[i] = sigma;
        }
        let mut acc = X3::default();
        for i in 0..n {
            let qdd = self.sigma[i].sub(&mat_vec(&self.nh[i], &acc));
            acc = acc.add(&qdd.scale(self.links[i].len));
            omega_dot[i] = q[i].cross(&qdd);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::dynamics::{Dynamics, LinkLoads};
    use crate::physics::so3::{E3, V3};

    /// A random unit vector and a rate normal to it, from a small LCG.
    fn rng(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn gather(v: &[V3; WIDTH]) -> X3 {
        X3 {
            x: Fv::from_fn(|k| v[k].x),
            y: Fv::from_fn(|k| v[k].y),
            z: Fv::from_fn(|k| v[k].z),
        }
    }

    fn bits3(m: &M3) -> Vec<u64> {
        m.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn the_attitude_s_lanes_are_nalgebra_s_products_bit_for_bit() {
        use crate::physics::dynamics::body_rate_dot;
        use crate::physics::so3::{hat, reorthonormalize};
        let mut seed = 11u64;
        let model = Model::new(0.755, [0.0043, 0.0047, 0.0103], vec![0.1], vec![1.0]).unwrap();
        for _ in 0..200 {
            let a: [M3; WIDTH] = std::array::from_fn(|_| M3::from_fn(|_, _| rng(&mut seed) * 3.0));
            let b: [M3; WIDTH] = std::array::from_fn(|_| M3::from_fn(|_, _| rng(&mut seed) * 3.0));
            let v: [V3; WIDTH] = std::array::from_fn(|_| {
                V3::new(rng(&mut seed), rng(&mut seed), rng(&mut seed)) * 5.0
            });
            // Near a rotation, as the integrator leaves R.
            let r: [M3; WIDTH] =
                std::array::from_fn(|k| crate::physics::so3::exp_so3(&v[k]) + a[k] * 1e-6);
            let (al, bl, vl, rl) = (
                M3L::gather(|k| a[k]),
                M3L::gather(|k| b[k]),
                X3::gather(|k| v[k]),
                M3L::gather(|k| r[k]),
            );
            let (ab, av, h, ro) = (
                al.mul(&bl),
                al.mul_vec(&vl),
                M3L::hat(&vl),
                rl.reorthonormalize(),
            );
            let jl = M3L::gather(|_| model.j);
            let jinv = M3L::gather(|_| model.j_inv);
            let rate = jinv.mul_vec(&vl.sub(&vl.cross(&jl.mul_vec(&vl))));
            for k in 0..WIDTH {
                assert_eq!(bits3(&ab.lane(k)), bits3(&(a[k] * b[k])), "A B");
                assert_eq!(
                    av.lane(k).map(f64::to_bits),
                    (a[k] * v[k]).map(f64::to_bits),
                    "A v"
                );
                assert_eq!(bits3(&h.lane(k)), bits3(&hat(&v[k])), "hat");
                assert_eq!(
                    bits3(&ro.lane(k)),
                    bits3(&reorthonormalize(&r[k])),
                    "reorthonormalize"
                );
                assert_eq!(
                    rate.lane(k).map(f64::to_bits),
                    body_rate_dot(&model, &v[k], &v[k]).map(f64::to_bits),
                    "body_rate_dot"
                );
                assert_eq!(
                    vl.neg().lane(k).map(f64::to_bits),
                    (-v[k]).map(f64::to_bits)
                );
            }
        }
    }

    #[test]
    fn each_lane_is_the_single_sweep_bit_for_bit() {
        let mut seed = 7u64;
        for n in [1usize, 2, 5, 13] {
            // Four different chains: masses, lengths, vehicle, gravity.
            let models: Vec<Model> = (0..WIDTH)
                .map(|k| {
                    let mass = (0..n)
                        .map(|_| 0.3 / n as f64 * (1.0 + 0.3 * rng(&mut seed).abs()))
                        .collect();
                    let len = (0..n)
                        .map(|_| 5.0 / n as f64 * (1.0 + 0.3 * rng(&mut seed).abs()))
                        .collect();
                    let mut m = Model::new(
                        0.755 * (1.0 + 0.1 * k as f64),
                        [0.0043, 0.0043, 0.0103],
                        mass,
                        len,
                    )
                    .unwrap();
                    m.g = 9.81 + 0.5 * k as f64;
                    m
                })
                .collect();
            let refs: Vec<&Model> = models.iter().collect();
            let mut lanes = LaneChain::new(&refs);
            for _ in 0..20 {
                let mut q = vec![[V3::zeros(); WIDTH]; n];
                let mut w = vec![[V3::zeros(); WIDTH]; n];
                let mut u = [V3::zeros(); WIDTH];
                for k in 0..WIDTH {
                    for i in 0..n {
                        let d = V3::new(rng(&mut seed), rng(&mut seed), 1.0 + rng(&mut seed));
                        q[i][k] = d / d.norm();
                        let r = V3::new(rng(&mut seed), rng(&mut seed), rng(&mut seed)) * 3.0;
                        w[i][k] = r - q[i][k] * r.dot(&q[i][k]);
                    }
                    u[k] = V3::new(rng(&mut seed), rng(&mut seed), -10.0 + rng(&mut seed));
                }
                let top: [V3; WIDTH] =
                    std::array::from_fn(|k| u[k] + E3 * (models[k].m * models[k].g));
                let qs: Vec<X3> = q.iter().map(gather).collect();
                let ws: Vec<X3> = w.iter().map(gather).collect();
                let mut out = vec![X3::default(); n];
                lanes.omega_dot(&qs, &ws, &gather(&top), None, &mut out);
                // With loads on lanes 1 and 3 and the plain terms on 0 and 2.
                let loads: Vec<LinkLoads> = (0..WIDTH)
                    .map(|k| {
                        let mut l = LinkLoads::weights(&models[k], &(E3 * models[k].g));
                        for i in 0..n {
                            l.add_force(i, &V3::new(rng(&mut seed), rng(&mut seed), 0.3), 0.4);
                        }
                        l.vehicle += V3::new(0.2, rng(&mut seed), -0.1);
                        l
                    })
                    .collect();
                let loaded = |k: usize| k % 2 == 1;
                let term = |i: usize, k: usize, moment: bool| -> V3 {
                    let m = &models[k];
                    match (loaded(k), moment) {
                        (true, true) => loads[k].moment[i],
                        (true, false) => loads[k].force[i],
                        (false, true) => E3 * (0.5 * m.link_mass[i] * m.g),
                        (false, false) => E3 * (m.link_mass[i] * m.g),
                    }
                };
                let lm: Vec<X3> = (0..n).map(|i| X3::gather(|k| term(i, k, true))).collect();
                let lf: Vec<X3> = (0..n).map(|i| X3::gather(|k| term(i, k, false))).collect();
                let top_l = X3::gather(|k| {
                    if loaded(k) {
                        u[k] + loads[k].vehicle
                    } else {
                        top[k]
                    }
                });
                let mut out_l = vec![X3::default(); n];
                lanes.omega_dot(&qs, &ws, &top_l, Some((&lm, &lf)), &mut out_l);
                for k in 0..WIDTH {
                    let qk: Vec<V3> = q.iter().map(|l| l[k]).collect();
                    let wk: Vec<V3> = w.iter().map(|l| l[k]).collect();
                    let mut single = vec![V3::zeros(); n];
                    Dynamics::new(n).omega_dot_loaded(
                        &models[k],
                        &qk,
                        &wk,
                        &u[k],
                        loaded(k).then_some(&loads[k]),
                        &mut single,
                    );
                    for i in 0..n {
                        assert_eq!(
                            out_l[i].lane(k).map(f64::to_bits),
                            single[i].map(f64::to_bits),
                            "with loads: n = {n}, lane {k}, link {i}"
                        );
                    }
                }
                for k in 0..WIDTH {
                    let qk: Vec<V3> = q.iter().map(|l| l[k]).collect();
                    let wk: Vec<V3> = w.iter().map(|l| l[k]).collect();
                    let mut single = vec![V3::zeros(); n];
                    Dynamics::new(n).omega_dot(&models[k], &qk, &wk, &u[k], &mut single);
                    for i in 0..n {
                        let lane = V3::new(out[i].x.0[k], out[i].y.0[k], out[i].z.0[k]);
                        assert_eq!(
                            lane.map(f64::to_bits),
                            single[i].map(f64::to_bits),
                            "n = {n}, lane {k}, link {i}: {lane:?} vs {:?}",
                            single[i]
                        );
                    }
                }
            }
        }
    }
}
