//! 3-vectors in four f64 lanes for the O(n) chain sweep of
//! [`super::dynamics`]: a portable type, [`L4`], and, in a build for a CPU
//! with AVX2 (`RUSTFLAGS="-C target-cpu=native"`), an AVX one, `Avx`,
//! behind the one trait [`Lanes`] that the sweep is written against;
//! [`Fast`] is the one the build uses.
//!
//! The sweep is bound by instruction throughput, not by latency (cutting
//! its dependency chain did not make it faster), so four-wide registers are
//! what speeds it up: each matrix–vector product is three broadcasts, three
//! multiplies and two adds. The AVX type is chosen when the crate is
//! compiled, not at run time, because rustc does not inline the intrinsics
//! into code that gets AVX only from a `#[target_feature]` caller (measured:
//! slower than the portable path). Both types do the same IEEE operations
//! in the same order (no fused multiply–add), so **both builds give
//! bit-identical results**; a test checks it where both exist.

use super::so3::V3;
use std::ops::{Add, Mul, Sub};

/// What the sweep needs of a lane type. The fourth lane is padding: it is
/// never read back, so whatever it holds cannot leak into a result.
pub(crate) trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Mul<f64, Output = Self>
{
    fn load(v: &L4) -> Self;
    fn store(self) -> L4;
    fn new(x: f64, y: f64, z: f64) -> Self;
    fn x(&self) -> f64;
    fn y(&self) -> f64;
    fn z(&self) -> f64;
    /// All lanes set to `x()` (and so on).
    fn bx(&self) -> Self;
    fn by(&self) -> Self;
    fn bz(&self) -> Self;
    /// `(x + y) + z`.
    fn sum3(&self) -> f64;

    #[inline(always)]
    fn from_v3(v: &V3) -> Self {
        Self::new(v.x, v.y, v.z)
    }

    #[inline(always)]
    fn v3(&self) -> V3 {
        V3::new(self.x(), self.y(), self.z())
    }

    #[inline(always)]
    fn dot(&self, o: &Self) -> f64 {
        (*self * *o).sum3()
    }

    /// Column k of the identity.
    #[inline(always)]
    fn e(k: usize) -> Self {
        Self::load(&L4::E[k])
    }
}

/// A 3 × 3 matrix as its three columns.
pub(crate) type Cols3<T> = [T; 3];

/// `M v` for M given by its columns.
#[inline(always)]
pub(crate) fn mat_vec<T: Lanes>(m: &Cols3<T>, v: &T) -> T {
    m[0] * v.bx() + m[1] * v.by() + m[2] * v.bz()
}

/// The symmetric matrix whose upper triangle is that of `m`: exact symmetry,
/// whatever the rounding of a product that is symmetric in exact arithmetic.
#[inline(always)]
pub(crate) fn mirror_upper<T: Lanes>(m: &Cols3<T>) -> Cols3<T> {
    [
        T::new(m[0].x(), m[1].x(), m[2].x()),
        T::new(m[1].x(), m[1].y(), m[2].y()),
        m[2],
    ]
}

/// The portable lanes, and the storage format of every lane type.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct L4(pub(crate) [f64; 4]);

impl L4 {
    pub(crate) const ZERO: L4 = L4([0.0; 4]);
    /// The columns of the identity.
    pub(crate) const E: [L4; 3] = [
        L4([1.0, 0.0, 0.0, 0.0]),
        L4([0.0, 1.0, 0.0, 0.0]),
        L4([0.0, 0.0, 1.0, 0.0]),
    ];
}

impl Lanes for L4 {
    #[inline(always)]
    fn load(v: &L4) -> Self {
        *v
    }

    #[inline(always)]
    fn store(self) -> L4 {
        self
    }

    #[inline(always)]
    fn new(x: f64, y: f64, z: f64) -> Self {
        L4([x, y, z, 0.0])
    }

    #[inline(always)]
    fn x(&self) -> f64 {
        self.0[0]
    }

    #[inline(always)]
    fn y(&self) -> f64 {
        self.0[1]
    }

    #[inline(always)]
    fn z(&self) -> f64 {
        self.0[2]
    }

    #[inline(always)]
    fn bx(&self) -> Self {
        L4([self.0[0]; 4])
    }

    #[inline(always)]
    fn by(&self) -> Self {
        L4([self.0[1]; 4])
    }

    #[inline(always)]
    fn bz(&self) -> Self {
        L4([self.0[2]; 4])
    }

    #[inline(always)]
    fn sum3(&self) -> f64 {
        self.0[0] + self.0[1] + self.0[2]
    }
}

impl Add for L4 {
    type Output = L4;
    #[inline(always)]
    fn add(self, o: L4) -> L4 {
        let (a, b) = (self.0, o.0);
        L4([a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]])
    }
}

impl Sub for L4 {
    type Output = L4;
    #[inline(always)]
    fn sub(self, o: L4) -> L4 {
        let (a, b) = (self.0, o.0);
        L4([a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]])
    }
}

impl Mul for L4 {
    type Output = L4;
    #[inline(always)]
    fn mul(self, o: L4) -> L4 {
        let (a, b) = (self.0, o.0);
        L4([a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]])
    }
}

impl Mul<f64> for L4 {
    type Output = L4;
    #[inline(always)]
    fn mul(self, s: f64) -> L4 {
        let a = self.0;
        L4([a[0] * s, a[1] * s, a[2] * s, a[3] * s])
    }
}

/// The lane type of this build.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
pub(crate) type Fast = avx::Avx;
/// The lane type of this build.
#[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
pub(crate) type Fast = L4;

#[cfg(all(target_arch = "x86_64", any(test, target_feature = "avx2")))]
pub(crate) mod avx {
    //! AVX2 lanes: the build's `Fast` type when it targets AVX2; in a test
    //! build for any x86-64 too, so that the tests compare them with the
    //! portable lanes wherever the CPU has AVX2 (a run-time check there).
    //!
    //! Safety: `Avx` is used only where the CPU has AVX2: in a build that
    //! targets it (the type `Fast`), or in tests after a run-time check.

    use super::{L4, Lanes};
    use std::arch::x86_64::*;
    use std::ops::{Add, Mul, Sub};

    #[derive(Clone, Copy)]
    pub(crate) struct Avx(__m256d);

    impl Lanes for Avx {
        #[inline(always)]
        fn load(v: &L4) -> Self {
            // SAFETY: AVX2 is present (module note); L4 is 32-byte aligned.
            Avx(unsafe { _mm256_load_pd(v.0.as_ptr()) })
        }

        #[inline(always)]
        fn store(self) -> L4 {
            let mut out = L4::ZERO;
            // SAFETY: as above.
            unsafe { _mm256_store_pd(out.0.as_mut_ptr(), self.0) };
            out
        }

        #[inline(always)]
        fn new(x: f64, y: f64, z: f64) -> Self {
            // SAFETY: as above.
            Avx(unsafe { _mm256_set_pd(0.0, z, y, x) })
        }

        #[inline(always)]
        fn x(&self) -> f64 {
            // SAFETY: as above.
            unsafe { _mm256_cvtsd_f64(self.0) }
        }

        #[inline(always)]
        fn y(&self) -> f64 {
            // SAFETY: as above.
            unsafe {
                _mm_cvtsd_f64(_mm_unpackhi_pd(
                    _mm256_castpd256_pd128(self.0),
                    _mm256_castpd256_pd128(self.0),
                ))
            }
        }

        #[inline(always)]
        fn z(&self) -> f64 {
            // SAFETY: as above.
            unsafe { _mm_cvtsd_f64(_mm256_extractf128_pd::<1>(self.0)) }
        }

        #[inline(always)]
        fn bx(&self) -> Self {
            // SAFETY: as above (AVX2).
            Avx(unsafe { _mm256_permute4x64_pd::<0b00_00_00_00>(self.0) })
        }

        #[inline(always)]
        fn by(&self) -> Self {
            // SAFETY: as above (AVX2).
            Avx(unsafe { _mm256_permute4x64_pd::<0b01_01_01_01>(self.0) })
        }

        #[inline(always)]
        fn bz(&self) -> Self {
            // SAFETY: as above (AVX2).
            Avx(unsafe { _mm256_permute4x64_pd::<0b10_10_10_10>(self.0) })
        }

        #[inline(always)]
        fn sum3(&self) -> f64 {
            // SAFETY: as above. (x + y) + z, as the portable type.
            unsafe {
                let lo = _mm256_castpd256_pd128(self.0);
                let hi = _mm256_extractf128_pd::<1>(self.0);
                let xy = _mm_add_sd(lo, _mm_unpackhi_pd(lo, lo));
                _mm_cvtsd_f64(_mm_add_sd(xy, hi))
            }
        }
    }

    impl Add for Avx {
        type Output = Avx;
        #[inline(always)]
        fn add(self, o: Avx) -> Avx {
            // SAFETY: as above.
            Avx(unsafe { _mm256_add_pd(self.0, o.0) })
        }
    }

    impl Sub for Avx {
        type Output = Avx;
        #[inline(always)]
        fn sub(self, o: Avx) -> Avx {
            // SAFETY: as above.
            Avx(unsafe { _mm256_sub_pd(self.0, o.0) })
        }
    }

    impl Mul for Avx {
        type Output = Avx;
        #[inline(always)]
        fn mul(self, o: Avx) -> Avx {
            // SAFETY: as above.
            Avx(unsafe { _mm256_mul_pd(self.0, o.0) })
        }
    }

    impl Mul<f64> for Avx {
        type Output = Avx;
        #[inline(always)]
        fn mul(self, s: f64) -> Avx {
            // SAFETY: as above.
            Avx(unsafe { _mm256_mul_pd(self.0, _mm256_set1_pd(s)) })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check<T: Lanes>() {
        let a = T::new(1.5, -2.25, 3.0);
        let b = T::new(0.5, 4.0, -1.0);
        assert_eq!((a + b).store().0[..3], [2.0, 1.75, 2.0]);
        assert_eq!((a - b).store().0[..3], [1.0, -6.25, 4.0]);
        assert_eq!((a * b).store().0[..3], [0.75, -9.0, -3.0]);
        assert_eq!((a * 2.0).store().0[..3], [3.0, -4.5, 6.0]);
        assert_eq!((a.x(), a.y(), a.z()), (1.5, -2.25, 3.0));
        assert_eq!(a.by().store().0, [-2.25; 4]);
        assert_eq!(a.bz().store().0, [3.0; 4]);
        assert_eq!(a.sum3(), 2.25);
        assert_eq!(a.dot(&b), 0.75 - 9.0 - 3.0);
        let m = [T::e(0), T::e(1) * 2.0, T::e(2) * 3.0];
        assert_eq!(mat_vec(&m, &a).v3(), V3::new(1.5, -4.5, 9.0));
    }

    #[test]
    fn portable_lanes_compute_what_they_say() {
        check::<L4>();
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx_lanes_compute_what_they_say() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            // CI's machines have AVX2: there a skip would hide the lanes.
            assert!(
                std::env::var_os("CI").is_none(),
                "this CPU has no AVX2: CI must test the AVX2 lanes"
            );
            println!("skipped: this CPU has no AVX2");
            return;
        }
        check::<avx::Avx>();
    }
}
