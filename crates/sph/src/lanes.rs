//! Four f64 lanes for the gather loops of the force passes: a portable
//! implementation on `[f64; 4]` and an AVX2 one on `__m256d`, chosen at run
//! time. Both do the same IEEE operations lane by lane (add, sub, mul, div,
//! sqrt are correctly rounded; `max` and `select` are defined identically;
//! no fused multiply–add), so they give the same bits: the machine changes
//! the speed, not the result (docs/performance.md). Where the CPU has
//! AVX-512VL the AVX2 lanes run in functions compiled with it, which gives
//! the register allocator 32 vector registers instead of 16 (the sums of
//! pass A stay in registers) with the same 256-bit operations, so the same
//! bits again.

/// Number of lanes.
pub const LANES: usize = 4;

/// Operations on four f64 lanes.
pub trait Lanes: Copy + Send + Sync {
    /// Four f64.
    type V: Copy;
    /// Four lane masks.
    type M: Copy;
    /// All lanes `x`.
    fn splat(self, x: f64) -> Self::V;
    /// Load four values.
    fn load(self, a: &[f64; LANES]) -> Self::V;
    /// Store four values.
    fn store(self, v: Self::V) -> [f64; LANES];
    /// a + b.
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    /// a − b.
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    /// a · b.
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// a / b.
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    /// √a.
    fn sqrt(self, a: Self::V) -> Self::V;
    /// `if a > b { a } else { b }` per lane (the x86 `maxpd` rule).
    fn max(self, a: Self::V, b: Self::V) -> Self::V;
    /// a < b per lane.
    fn lt(self, a: Self::V, b: Self::V) -> Self::M;
    /// a > b per lane.
    fn gt(self, a: Self::V, b: Self::V) -> Self::M;
    /// Both masks.
    fn and(self, a: Self::M, b: Self::M) -> Self::M;
    /// `if m { a } else { b }` per lane.
    fn select(self, m: Self::M, a: Self::V, b: Self::V) -> Self::V;
}

/// Portable lanes (any CPU).
#[derive(Debug, Clone, Copy)]
pub struct Portable;

impl Lanes for Portable {
    type V = [f64; LANES];
    type M = [bool; LANES];
    #[inline(always)]
    fn splat(self, x: f64) -> Self::V {
        [x; LANES]
    }
    #[inline(always)]
    fn load(self, a: &[f64; LANES]) -> Self::V {
        *a
    }
    #[inline(always)]
    fn store(self, v: Self::V) -> [f64; LANES] {
        v
    }
    #[inline(always)]
    fn add(self, a: Self::V, b: Self::V) -> Self::V {
        std::array::from_fn(|l| a[l] + b[l])
    }
    #[inline(always)]
    fn sub(self, a: Self::V, b: Self::V) -> Self::V {
        std::array::from_fn(|l| a[l] - b[l])
    }
    #[inline(always)]
    fn mul(self, a: Self::V, b: Self::V) -> Self::V {
        std::array::from_fn(|l| a[l] * b[l])
    }
    #[inline(always)]
    fn div(self, a: Self::V, b: Self::V) -> Self::V {
        std::array::from_fn(|l| a[l] / b[l])
    }
    #[inline(always)]
    fn sqrt(self, a: Self::V) -> Self::V {
        std::array::from_fn(|l| a[l].sqrt())
    }
    #[inline(always)]
    fn max(self, a: Self::V, b: Self::V) -> Self::V {
        std::array::from_fn(|l| if a[l] > b[l] { a[l] } else { b[l] })
    }
    #[inline(always)]
    fn lt(self, a: Self::V, b: Self::V) -> Self::M {
        std::array::from_fn(|l| a[l] < b[l])
    }
    #[inline(always)]
    fn gt(self, a: Self::V, b: Self::V) -> Self::M {
        std::array::from_fn(|l| a[l] > b[l])
    }
    #[inline(always)]
    fn and(self, a: Self::M, b: Self::M) -> Self::M {
        std::array::from_fn(|l| a[l] & b[l])
    }
    #[inline(always)]
    fn select(self, m: Self::M, a: Self::V, b: Self::V) -> Self::V {
        std::array::from_fn(|l| if m[l] { a[l] } else { b[l] })
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Lanes, LANES};
    use std::arch::x86_64::*;

    /// AVX2 lanes; only constructed where the CPU has AVX2, and only used
    /// inside functions compiled with `#[target_feature(enable = "avx2")]`.
    #[derive(Debug, Clone, Copy)]
    pub struct Avx2(());

    impl Avx2 {
        /// The token, if this CPU has AVX2.
        pub fn new() -> Option<Avx2> {
            std::arch::is_x86_feature_detected!("avx2").then_some(Avx2(()))
        }

        /// Does this CPU also have AVX-512F and AVX-512VL (32 vector
        /// registers for 256-bit operations)?
        pub fn wide_registers(self) -> bool {
            std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
        }
    }

    // SAFETY (every method): an `Avx2` exists only if the CPU has AVX2
    // (`Avx2::new`); the loads read exactly the four values of the array.
    impl Lanes for Avx2 {
        type V = __m256d;
        type M = __m256d;
        #[inline(always)]
        fn splat(self, x: f64) -> __m256d {
            unsafe { _mm256_set1_pd(x) }
        }
        #[inline(always)]
        fn load(self, a: &[f64; LANES]) -> __m256d {
            unsafe { _mm256_loadu_pd(a.as_ptr()) }
        }
        #[inline(always)]
        fn store(self, v: __m256d) -> [f64; LANES] {
            let mut out = [0.0; LANES];
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
            out
        }
        #[inline(always)]
        fn add(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_add_pd(a, b) }
        }
        #[inline(always)]
        fn sub(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_sub_pd(a, b) }
        }
        #[inline(always)]
        fn mul(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_mul_pd(a, b) }
        }
        #[inline(always)]
        fn div(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_div_pd(a, b) }
        }
        #[inline(always)]
        fn sqrt(self, a: __m256d) -> __m256d {
            unsafe { _mm256_sqrt_pd(a) }
        }
        #[inline(always)]
        fn max(self, a: __m256d, b: __m256d) -> __m256d {
            // maxpd(a, b) = a > b ? a : b
            unsafe { _mm256_max_pd(a, b) }
        }
        #[inline(always)]
        fn lt(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(a, b) }
        }
        #[inline(always)]
        fn gt(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(a, b) }
        }
        #[inline(always)]
        fn and(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_and_pd(a, b) }
        }
        #[inline(always)]
        fn select(self, m: __m256d, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_blendv_pd(b, a, m) }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every operation of `s` on a, b (and the masks), as bits. NaN
    /// payloads may differ (x86 makes a "default NaN"); every other value
    /// must match to the bit.
    fn table<S: Lanes>(s: S) -> Vec<[u64; LANES]> {
        let bits = |x: [f64; LANES]| x.map(|v| if v.is_nan() { 0 } else { v.to_bits() });
        let sets = [
            ([1.5, -0.0, f64::NAN, 3.0e-300], [0.1, 0.0, 2.0, -7.0]),
            ([2.0, -1.0, 0.0, 7.5], [2.0, f64::NAN, -0.0, 1e300]),
        ];
        let mut out = Vec::new();
        for (a, b) in sets {
            let (a, b) = (s.load(&a), s.load(&b));
            let m = s.and(
                s.lt(a, b),
                s.lt(s.load(&[0.5, 1.5, 2.5, 3.5]), s.splat(3.0)),
            );
            out.extend([
                bits(s.store(s.add(a, b))),
                bits(s.store(s.sub(a, b))),
                bits(s.store(s.mul(a, b))),
                bits(s.store(s.div(a, b))),
                bits(s.store(s.max(a, b))),
                bits(s.store(s.max(b, a))),
                bits(s.store(s.sqrt(b))),
                bits(s.store(s.select(m, a, b))),
                bits(s.store(s.select(s.gt(a, b), a, b))),
            ]);
        }
        out
    }

    /// The AVX2 lanes give the portable lanes' bits, including the edge
    /// cases of `max` (±0, NaN) and `select` (NaN results only as NaN),
    /// compiled with AVX2 and with AVX-512VL as in the force passes.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn avx2_equals_portable() {
        let want = table(Portable);
        #[target_feature(enable = "avx2")]
        unsafe fn avx2(v: Avx2) -> Vec<[u64; LANES]> {
            table(v)
        }
        #[target_feature(enable = "avx2,avx512f,avx512vl")]
        unsafe fn wide(v: Avx2) -> Vec<[u64; LANES]> {
            table(v)
        }
        let Some(v) = Avx2::new() else { return };
        // SAFETY: the token exists only if the CPU has AVX2
        assert_eq!(unsafe { avx2(v) }, want, "avx2");
        if v.wide_registers() {
            // SAFETY: checked just above
            assert_eq!(unsafe { wide(v) }, want, "avx2 with avx512vl");
        }
    }
}
