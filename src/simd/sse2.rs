//! The x86_64 baseline (SSE2) operations of the scalar paths: the
//! fixed-point texel pair of `sampler::fixed` (one `__m128i`, two RGBA
//! texels; `M` supplies the rounding high product, `pmulhrsw` where the
//! root has SSSE3), and the byte/float conversions of one texel. SSE2 is
//! part of every x86_64 CPU, so these need no token.

use super::{BYTE_SHIFT, PairMath, Portable};
use std::arch::x86_64::*;
use std::marker::PhantomData;

/// Two RGBA texels, 15-bit fixed point; `M` does the `pmulhrsw`
/// (the token of the set whose root runs the filter).
#[derive(Clone, Copy)]
pub struct TexelPair<M: PairMath = Portable>(pub(crate) __m128i, PhantomData<M>);
/// Per-lane weights for [`TexelPair::lerp`].
#[derive(Clone, Copy)]
pub struct Weights(__m128i);
/// Four i32 channel sums of low texels.
#[derive(Clone, Copy)]
pub struct Accum(pub(crate) __m128i);

// SAFETY (every block below): SSE2 is the x86_64 baseline (`M::mulhrs`
// is the one operation beyond it, see `PairMath`); the intrinsics are
// pure value operations.
impl<M: PairMath> TexelPair<M> {
    /// `lo` and `hi` packed RGBA8 texels.
    #[inline(always)]
    pub fn from_texels(lo: u32, hi: u32) -> Self {
        unsafe {
            let v = _mm_set_epi32(0, 0, hi as i32, lo as i32);
            Self(_mm_slli_epi16(_mm_unpacklo_epi8(v, _mm_setzero_si128()), BYTE_SHIFT), PhantomData)
        }
    }
    /// `self + (other - self) * w` per lane.
    #[inline(always)]
    pub fn lerp(self, other: Self, w: Weights) -> Self {
        unsafe { Self(_mm_add_epi16(self.0, M::mulhrs(_mm_sub_epi16(other.0, self.0), w.0)), PhantomData) }
    }
    /// `[self.hi | self.lo]`.
    #[inline(always)]
    pub fn swap_halves(self) -> Self {
        unsafe { Self(_mm_shuffle_epi32(self.0, 0b01_00_11_10), PhantomData) }
    }
    #[cfg(test)]
    /// `[a.lo | b.lo]`.
    #[inline(always)]
    pub fn low_halves(a: Self, b: Self) -> Self {
        let (a, b) = (a.lanes(), b.lanes());
        Self::of_lanes([a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]])
    }
    #[cfg(test)]
    /// `[a.hi | b.hi]`.
    #[inline(always)]
    pub fn high_halves(a: Self, b: Self) -> Self {
        let (a, b) = (a.lanes(), b.lanes());
        Self::of_lanes([a[4], a[5], a[6], a[7], b[4], b[5], b[6], b[7]])
    }
    /// The low texel rounded to RGBA8: `(x + 64) >> 7` per channel.
    #[inline(always)]
    pub fn low_to_rgba8(self) -> u32 {
        unsafe {
            let t = _mm_srai_epi16(_mm_add_epi16(self.0, _mm_set1_epi16(1 << (BYTE_SHIFT - 1))), BYTE_SHIFT);
            _mm_cvtsi128_si32(_mm_packus_epi16(t, t)) as u32
        }
    }
    #[cfg(test)]
    /// The lanes, for tests.
    pub fn lanes(self) -> [i16; 8] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m128i, [i16; 8]>(self.0) }
    }
    #[cfg(test)]
    /// The pair of these lanes, for tests.
    fn of_lanes(l: [i16; 8]) -> Self {
        // SAFETY: same size; every bit pattern is valid.
        Self(unsafe { std::mem::transmute::<[i16; 8], __m128i>(l) }, PhantomData)
    }
}

impl Weights {
    /// One weight (1/32768 units) in every lane.
    #[inline(always)]
    pub fn splat(w: i16) -> Self {
        unsafe { Self(_mm_set1_epi16(w)) }
    }
    #[cfg(test)]
    /// `lo` in the low texel's lanes, `hi` in the high texel's.
    #[inline(always)]
    pub fn pair(lo: i16, hi: i16) -> Self {
        // SAFETY: same size; every bit pattern is valid.
        Self(unsafe { std::mem::transmute::<[i16; 8], __m128i>([lo, lo, lo, lo, hi, hi, hi, hi]) })
    }
}

impl Accum {
    /// Zero sums.
    #[inline(always)]
    pub fn zero() -> Self {
        unsafe { Self(_mm_setzero_si128()) }
    }
    /// Adds the low texel of `p` (lanes are non-negative).
    #[inline(always)]
    pub fn add_low<M: PairMath>(self, p: TexelPair<M>) -> Self {
        unsafe { Self(_mm_add_epi32(self.0, _mm_unpacklo_epi16(p.0, _mm_setzero_si128()))) }
    }
    /// Adds RGBA sums (a group's `Vector::pixel_sums`).
    #[inline(always)]
    pub fn add_sums(self, sums: [i32; 4]) -> Self {
        unsafe { Self(_mm_add_epi32(self.0, _mm_loadu_si128(sums.as_ptr().cast()))) }
    }
    /// The mean of `n` added texels rounded to RGBA8.
    #[inline(always)]
    pub fn mean_to_rgba8(self, n: u32) -> u32 {
        // A mean of 15-bit channels (at most 32640) over 128 is at most
        // 255, so f is in [0.5, 255.5].
        let f = unsafe {
            let scale = _mm_set1_ps(1.0 / (n as f32 * (1 << BYTE_SHIFT) as f32));
            _mm_add_ps(_mm_mul_ps(_mm_cvtepi32_ps(self.0), scale), _mm_set1_ps(0.5))
        };
        truncate_to_rgba8(f)
    }
}

/// The four bytes of a packed texel as f32 lanes 0..=255 (one widen and
/// one conversion instead of four scalar conversions).
#[inline(always)]
pub(crate) fn bytes_to_f32(texel: u32) -> __m128 {
    // SAFETY: SSE2 is the x86_64 baseline; value operations.
    unsafe {
        let zero = _mm_setzero_si128();
        let v = _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(texel as i32), zero), zero);
        _mm_cvtepi32_ps(v)
    }
}

/// Lanes already in `[0.5, 255.5]` truncated to bytes, packed as RGBA8.
#[inline(always)]
pub(crate) fn truncate_to_rgba8(s: __m128) -> u32 {
    // SAFETY: SSE2 is the x86_64 baseline; value operations.
    unsafe {
        let i = _mm_cvttps_epi32(s);
        let p16 = _mm_packs_epi32(i, i);
        _mm_cvtsi128_si32(_mm_packus_epi16(p16, p16)) as u32
    }
}
