//! 15-bit fixed-point texel arithmetic for the renderer's fast path.
//!
//! A texel byte `b` is held as `b << 7` (0..=32640) in an i16 lane; a lerp
//! weight `w` in `[0, 1)` as `trunc(w * 32768)` (0..=32767). One lerp is
//! `a + mulhrs(b - a, w)` with `mulhrs(x, w) = (x * w + 2^14) >> 15`
//! (SSSE3 `pmulhrsw`): three instructions for all four channels of two
//! texels. The result of a lerp lies between its end points, so nothing
//! overflows; weight truncation and rounding cost at most ~1/100 of an
//! output step per lerp, far finer than llvmpipe's 8-bit weights
//! (lp_bld_sample.c lerps 8.8 fixed point). The f32 kernels stay the
//! reference the fast path is tested against (tests/fast_path.rs).
//!
//! Lanes are `[r0 g0 b0 a0 | r1 g1 b1 a1]`: two texels per value. On x86_64
//! the value is one `__m128i` (`simd::sse2`) and every operation is SSE2
//! (the x86_64 baseline) but the rounding high product, which the token
//! type `M` supplies ([`crate::simd::PairMath`]: `pmulhrsw` in SSE4.1 and
//! wider roots, its exact SSE2 form otherwise). Elsewhere a portable
//! `[i16; 8]` with the same integer semantics, so results are
//! bit-identical on every target.

/// Fixed-point scale of one texel byte.
pub const BYTE_SHIFT: i32 = crate::simd::BYTE_SHIFT;
/// One lerp weight unit: weights are in `1 / WEIGHT_ONE`.
pub const WEIGHT_ONE: f32 = 32768.0;

/// A weight in `[0, 1)` as 1/32768 units (truncated; NaN and negatives give
/// 0, values from 1 up give 32767).
#[inline(always)]
pub fn weight_units(w: f32) -> i16 {
    // max/min pass the bound through for NaN (maxss/minss), so the value
    // converted is finite and in range: one cvttss2si, no saturation checks.
    #[allow(clippy::manual_clamp)]
    let c = (w * WEIGHT_ONE).max(0.0).min(32767.0);
    // SAFETY: c is finite and within 0..=32767.
    unsafe { c.to_int_unchecked::<i32>() as i16 }
}

/// The portable form: the same integer operations lane by lane. Compiled
/// for tests on x86 too, so both forms are checked against each other.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
mod portable {
    use super::BYTE_SHIFT;
    use crate::simd::{PairMath, Portable};
    use std::marker::PhantomData;

    /// Two RGBA texels, 15-bit fixed point.
    #[derive(Clone, Copy)]
    pub struct TexelPair<M: PairMath = Portable>(pub(super) [i16; 8], PhantomData<M>);
    /// Per-lane weights for [`TexelPair::lerp`].
    #[derive(Clone, Copy)]
    pub struct Weights([i16; 8]);
    /// Four i32 channel sums of low texels.
    #[derive(Clone, Copy)]
    pub struct Accum([i32; 4]);

    #[inline(always)]
    fn mulhrs(x: i16, w: i16) -> i16 {
        ((x as i32 * w as i32 + (1 << 14)) >> 15) as i16
    }

    impl<M: PairMath> TexelPair<M> {
        /// `lo` and `hi` packed RGBA8 texels.
        #[inline(always)]
        pub fn from_texels(lo: u32, hi: u32) -> Self {
            let (a, b) = (lo.to_le_bytes(), hi.to_le_bytes());
            Self(std::array::from_fn(|i| (if i < 4 { a[i] } else { b[i - 4] } as i16) << BYTE_SHIFT), PhantomData)
        }
        /// `self + (other - self) * w` per lane.
        #[inline(always)]
        pub fn lerp(self, other: Self, w: Weights) -> Self {
            Self(
                std::array::from_fn(|i| self.0[i].wrapping_add(mulhrs(other.0[i].wrapping_sub(self.0[i]), w.0[i]))),
                PhantomData,
            )
        }
        /// `[self.hi | self.lo]`.
        #[inline(always)]
        pub fn swap_halves(self) -> Self {
            Self(std::array::from_fn(|i| self.0[(i + 4) % 8]), PhantomData)
        }
        #[cfg(test)]
        /// `[a.lo | b.lo]`.
        #[inline(always)]
        pub fn low_halves(a: Self, b: Self) -> Self {
            Self(std::array::from_fn(|i| if i < 4 { a.0[i] } else { b.0[i - 4] }), PhantomData)
        }
        #[cfg(test)]
        /// `[a.hi | b.hi]`.
        #[inline(always)]
        pub fn high_halves(a: Self, b: Self) -> Self {
            Self(std::array::from_fn(|i| if i < 4 { a.0[i + 4] } else { b.0[i] }), PhantomData)
        }
        /// The low texel rounded to RGBA8: `(x + 64) >> 7` per channel.
        #[inline(always)]
        pub fn low_to_rgba8(self) -> u32 {
            let b: [u8; 4] = std::array::from_fn(|i| {
                (self.0[i].wrapping_add(1 << (BYTE_SHIFT - 1)) >> BYTE_SHIFT).clamp(0, 255) as u8
            });
            u32::from_le_bytes(b)
        }
        #[cfg(test)]
        /// The lanes, for tests.
        pub fn lanes(self) -> [i16; 8] {
            self.0
        }
    }

    impl Weights {
        /// One weight (1/32768 units) in every lane.
        #[inline(always)]
        pub fn splat(w: i16) -> Self {
            Self([w; 8])
        }
        #[cfg(test)]
        /// `lo` in the low texel's lanes, `hi` in the high texel's.
        #[inline(always)]
        pub fn pair(lo: i16, hi: i16) -> Self {
            Self(std::array::from_fn(|i| if i < 4 { lo } else { hi }))
        }
    }

    impl Accum {
        /// Zero sums.
        #[inline(always)]
        pub fn zero() -> Self {
            Self([0; 4])
        }
        /// Adds the low texel of `p`.
        #[inline(always)]
        pub fn add_low<M: PairMath>(self, p: TexelPair<M>) -> Self {
            Self(std::array::from_fn(|i| self.0[i] + p.0[i] as i32))
        }
        /// Adds RGBA sums.
        #[inline(always)]
        #[allow(dead_code)]
        pub fn add_sums(self, sums: [i32; 4]) -> Self {
            Self(std::array::from_fn(|i| self.0[i] + sums[i]))
        }
        /// The mean of `n` added texels rounded to RGBA8.
        #[inline(always)]
        pub fn mean_to_rgba8(self, n: u32) -> u32 {
            let scale = 1.0 / (n as f32 * (1 << BYTE_SHIFT) as f32);
            let b: [u8; 4] = std::array::from_fn(|i| ((self.0[i] as f32 * scale + 0.5) as i32).clamp(0, 255) as u8);
            u32::from_le_bytes(b)
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub use crate::simd::sse2::{Accum, TexelPair, Weights};
#[cfg(not(target_arch = "x86_64"))]
pub use portable::{Accum, TexelPair, Weights};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::Portable;

    /// The truth's SplitMix64 hash over a counter.
    fn rng(seed: &mut u64) -> u64 {
        *seed += 1;
        crate::reference::mix64(*seed)
    }

    #[test]
    fn the_native_form_matches_the_portable_form_bit_for_bit() {
        let mut s = 7;
        for _ in 0..20_000 {
            let (t0, t1, t2, t3) = (rng(&mut s) as u32, rng(&mut s) as u32, rng(&mut s) as u32, rng(&mut s) as u32);
            let (w0, w1) = (weight_units((rng(&mut s) % 1000) as f32 / 999.0), (rng(&mut s) % 32768) as i16);
            let (a, b) = (TexelPair::<crate::simd::Portable>::from_texels(t0, t1), TexelPair::from_texels(t2, t3));
            let (pa, pb) = (portable::TexelPair::<crate::simd::Portable>::from_texels(t0, t1), portable::TexelPair::from_texels(t2, t3));
            let l = a.lerp(b, Weights::pair(w0, w1));
            let pl = pa.lerp(pb, portable::Weights::pair(w0, w1));
            assert_eq!(l.lanes(), pl.lanes());
            let m = TexelPair::high_halves(l, a.swap_halves()).lerp(TexelPair::low_halves(b, l), Weights::splat(w1));
            let pm = portable::TexelPair::high_halves(pl, pa.swap_halves())
                .lerp(portable::TexelPair::low_halves(pb, pl), portable::Weights::splat(w1));
            assert_eq!(m.lanes(), pm.lanes());
            assert_eq!(m.low_to_rgba8(), pm.low_to_rgba8());
            let acc = Accum::zero().add_low(l).add_low(m);
            let pacc = portable::Accum::zero().add_low(pl).add_low(pm);
            assert_eq!(acc.mean_to_rgba8(2), pacc.mean_to_rgba8(2));
        }
    }

    #[test]
    fn a_lerp_stays_between_its_end_points_and_is_within_a_hundredth_of_a_step() {
        let mut s = 11;
        for _ in 0..20_000 {
            let (x, y) = (rng(&mut s) as u8, rng(&mut s) as u8);
            let w = (rng(&mut s) % 10_000) as f32 / 10_000.0;
            let l = TexelPair::<Portable>::from_texels(x as u32, 0).lerp(TexelPair::from_texels(y as u32, 0), Weights::splat(weight_units(w)));
            let got = l.lanes()[0] as f32 / 128.0;
            let exact = x as f32 + (y as f32 - x as f32) * w;
            assert!(got >= x.min(y) as f32 && got <= x.max(y) as f32, "{x} {y} {w}: {got}");
            assert!((got - exact).abs() <= 0.012, "{x} {y} {w}: {got} vs {exact}");
        }
    }

    #[test]
    fn end_points_and_bytes_round_trip_exactly() {
        for k in 0..=255u32 {
            let t = k * 0x0101_0101;
            let p = TexelPair::<Portable>::from_texels(t, 0);
            assert_eq!(p.low_to_rgba8(), t);
            assert_eq!(p.lerp(TexelPair::from_texels(0, 0), Weights::splat(0)).low_to_rgba8(), t);
            assert_eq!(Accum::zero().add_low(p).add_low(p).add_low(p).mean_to_rgba8(3), t);
        }
        assert_eq!(weight_units(f32::NAN), 0);
        assert_eq!(weight_units(-1.0), 0);
        assert_eq!(weight_units(1.0), 32767);
        assert_eq!(weight_units(0.5), 16384);
    }
}
