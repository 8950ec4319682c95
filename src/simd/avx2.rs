//! [`Vector`] on AVX2: eight lanes in two 128-bit blocks, with hardware
//! gathers.

use super::Avx2;
use super::vector::{BYTE_SHIFT, Vector};
use glam::{Vec2, Vec4};
use std::arch::x86_64::*;

/// Eight lanes, made from the [`Avx2`] proof.
#[derive(Debug, Clone, Copy)]
pub(crate) struct V8(Avx2);

impl Avx2 {
    /// The eight-lane vectors of this set.
    #[inline(always)]
    pub(crate) fn v8(self) -> V8 {
        V8(self)
    }
}

// SAFETY (every `unsafe` block below without its own comment): a `V8`
// exists only where the CPU has AVX2 (it is made from the token), and the
// intrinsics are value operations.
impl Vector for V8 {
    const N: usize = 8;
    const ALL: u32 = 0xff;
    type F = __m256;
    type I = __m256i;
    type Fa = [f32; 8];
    type Ia = [i32; 8];
    type Ua = [u32; 8];

    #[inline(always)]
    fn splat(self, x: f32) -> __m256 {
        unsafe { _mm256_set1_ps(x) }
    }
    #[inline(always)]
    fn load(self, c: &[f32], k: usize) -> __m256 {
        match c.get(k..k + 8) {
            // SAFETY: the slice has the eight values read.
            Some(s) => unsafe { _mm256_loadu_ps(s.as_ptr()) },
            None => unsafe { _mm256_setzero_ps() },
        }
    }
    #[inline(always)]
    fn set_f(self, a: [f32; 8]) -> __m256 {
        unsafe { _mm256_loadu_ps(a.as_ptr()) }
    }
    #[inline(always)]
    fn to_fa(self, x: __m256) -> [f32; 8] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m256, [f32; 8]>(x) }
    }
    #[inline(always)]
    fn add(self, a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_add_ps(a, b) }
    }
    #[inline(always)]
    fn sub(self, a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_sub_ps(a, b) }
    }
    #[inline(always)]
    fn mul(self, a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_mul_ps(a, b) }
    }
    #[inline(always)]
    fn max(self, a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_max_ps(a, b) }
    }
    #[inline(always)]
    fn min(self, a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_min_ps(a, b) }
    }
    #[inline(always)]
    fn floor(self, a: __m256) -> __m256 {
        unsafe { _mm256_floor_ps(a) }
    }
    #[inline(always)]
    fn abs(self, a: __m256) -> __m256 {
        unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), a) }
    }
    #[inline(always)]
    fn div(self, a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_div_ps(a, b) }
    }
    #[inline(always)]
    fn sqrt(self, a: __m256) -> __m256 {
        unsafe { _mm256_sqrt_ps(a) }
    }
    #[inline(always)]
    fn lt_mask(self, a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(a, b) }
    }
    #[inline(always)]
    fn le_mask(self, a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_cmp_ps::<_CMP_LE_OQ>(a, b) }
    }
    #[inline(always)]
    fn select(self, mask: __m256, a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_blendv_ps(b, a, mask) }
    }
    #[inline(always)]
    fn lt_bits(self, a: __m256, b: __m256) -> u32 {
        unsafe { _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(a, b)) as u32 }
    }
    #[inline(always)]
    fn to_int(self, a: __m256) -> __m256i {
        unsafe { _mm256_cvttps_epi32(a) }
    }
    #[inline(always)]
    fn to_float(self, a: __m256i) -> __m256 {
        unsafe { _mm256_cvtepi32_ps(a) }
    }
    #[inline(always)]
    fn depths(self, z0: f64, dz: f64, k: usize) -> __m256 {
        let k = k as f64;
        unsafe {
            let (z0, dz) = (_mm256_set1_pd(z0), _mm256_set1_pd(dz));
            let lo = _mm256_add_pd(z0, _mm256_mul_pd(_mm256_setr_pd(k, k + 1.0, k + 2.0, k + 3.0), dz));
            let hi = _mm256_add_pd(z0, _mm256_mul_pd(_mm256_setr_pd(k + 4.0, k + 5.0, k + 6.0, k + 7.0), dz));
            _mm256_set_m128(_mm256_cvtpd_ps(hi), _mm256_cvtpd_ps(lo))
        }
    }
    #[inline(always)]
    fn bits(self, a: __m256) -> __m256i {
        unsafe { _mm256_castps_si256(a) }
    }

    #[inline(always)]
    fn bits_f(self, a: __m256i) -> __m256 {
        unsafe { _mm256_castsi256_ps(a) }
    }

    #[inline(always)]
    fn splat_i(self, x: i32) -> __m256i {
        unsafe { _mm256_set1_epi32(x) }
    }
    #[inline(always)]
    fn set_i(self, a: [i32; 8]) -> __m256i {
        unsafe { _mm256_loadu_si256(a.as_ptr().cast()) }
    }
    #[inline(always)]
    fn to_ia(self, x: __m256i) -> [i32; 8] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m256i, [i32; 8]>(x) }
    }
    #[inline(always)]
    fn add_i(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_add_epi32(a, b) }
    }
    #[inline(always)]
    fn sub_i(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_sub_epi32(a, b) }
    }
    #[inline(always)]
    fn mul_i(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_mullo_epi32(a, b) }
    }
    #[inline(always)]
    fn and_i(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_and_si256(a, b) }
    }
    #[inline(always)]
    fn min_i(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_min_epi32(a, b) }
    }
    #[inline(always)]
    fn max_i(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_max_epi32(a, b) }
    }
    #[inline(always)]
    fn shr_i(self, a: __m256i, k: u32) -> __m256i {
        unsafe { _mm256_srl_epi32(a, _mm_cvtsi32_si128(k as i32)) }
    }
    #[inline(always)]
    fn shl_i(self, a: __m256i, k: u32) -> __m256i {
        unsafe { _mm256_sll_epi32(a, _mm_cvtsi32_si128(k as i32)) }
    }
    #[inline(always)]
    fn gt_bits_i(self, a: __m256i, b: __m256i) -> u32 {
        unsafe { _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(a, b))) as u32 }
    }
    #[inline(always)]
    fn eq_bits_i(self, a: __m256i, b: __m256i) -> u32 {
        unsafe { _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b))) as u32 }
    }
    #[inline(always)]
    fn zero_where_eq(self, x: __m256i, y: __m256i) -> __m256i {
        unsafe { _mm256_andnot_si256(_mm256_cmpeq_epi32(x, y), x) }
    }
    #[inline(always)]
    fn sub_where_gt(self, x: __m256i, t: __m256i, d: __m256i) -> __m256i {
        unsafe { _mm256_sub_epi32(x, _mm256_and_si256(_mm256_cmpgt_epi32(x, t), d)) }
    }
    #[inline(always)]
    fn rem_f64(self, x: __m256i, d: i32, inv: f64) -> __m256i {
        unsafe {
            let (dd, inv) = (_mm256_set1_pd(f64::from(d)), _mm256_set1_pd(inv));
            let (lo, hi) = (_mm256_cvtepi32_pd(_mm256_castsi256_si128(x)), _mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(x)));
            let lo = _mm256_cvttpd_epi32(_mm256_sub_pd(lo, _mm256_mul_pd(_mm256_floor_pd(_mm256_mul_pd(lo, inv)), dd)));
            let hi = _mm256_cvttpd_epi32(_mm256_sub_pd(hi, _mm256_mul_pd(_mm256_floor_pd(_mm256_mul_pd(hi, inv)), dd)));
            _mm256_set_m128i(hi, lo)
        }
    }

    #[inline(always)]
    unsafe fn gather_f(self, table: &[f32], idx: __m256i) -> __m256 {
        // Scalar loads, as `gather_i` (the log2 and sRGB tables).
        let i = self.to_ia(idx);
        // SAFETY: the caller proves every index in bounds.
        unsafe {
            let t = table.as_ptr();
            let at = |k: usize| *t.add(i[k] as usize);
            _mm256_setr_ps(at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7))
        }
    }
    #[inline(always)]
    unsafe fn gather_i(self, texels: &[u32], idx: __m256i) -> __m256i {
        // Scalar loads, not `vpgatherdd`: on AMD Zen, where this was
        // measured, eight loads and inserts beat the eight-lane gather.
        let i = self.to_ia(idx);
        // SAFETY: the caller proves every index in bounds.
        unsafe {
            let t = texels.as_ptr();
            let at = [
                *t.add(i[0] as usize),
                *t.add(i[1] as usize),
                *t.add(i[2] as usize),
                *t.add(i[3] as usize),
                *t.add(i[4] as usize),
                *t.add(i[5] as usize),
                *t.add(i[6] as usize),
                *t.add(i[7] as usize),
            ];
            _mm256_loadu_si256(at.as_ptr().cast())
        }
    }
    #[inline(always)]
    unsafe fn gather_pairs(self, texels: &[u32], idx: __m256i) -> [__m256i; 2] {
        // Block b of entry h holds the pairs of lanes 4b + 2h and 4b + 2h
        // + 1. Scalar 64-bit loads, not `vpgatherdq`, as `gather_i`.
        let i = self.to_ia(idx);
        // SAFETY: the caller proves `i` and `i + 1` in bounds for every lane.
        unsafe {
            let t = texels.as_ptr();
            let pair = |k: usize| t.add(i[k] as usize).cast::<i64>().read_unaligned();
            [
                _mm256_setr_epi64x(pair(0), pair(1), pair(4), pair(5)),
                _mm256_setr_epi64x(pair(2), pair(3), pair(6), pair(7)),
            ]
        }
    }
    #[inline(always)]
    fn interleave_i(self, a: __m256i, b: __m256i) -> [__m256i; 2] {
        unsafe { [_mm256_unpacklo_epi32(a, b), _mm256_unpackhi_epi32(a, b)] }
    }
    #[inline(always)]
    fn swap_middle(self, x: __m256i) -> __m256i {
        unsafe { _mm256_shuffle_epi32::<0b11_01_10_00>(x) }
    }

    #[inline(always)]
    fn expand(self, t: __m256i) -> (__m256i, __m256i) {
        unsafe {
            let z = _mm256_setzero_si256();
            (
                _mm256_slli_epi16::<BYTE_SHIFT>(_mm256_unpacklo_epi8(t, z)),
                _mm256_slli_epi16::<BYTE_SHIFT>(_mm256_unpackhi_epi8(t, z)),
            )
        }
    }
    #[inline(always)]
    fn lerp16(self, a: __m256i, b: __m256i, w: __m256i) -> __m256i {
        unsafe { _mm256_add_epi16(a, _mm256_mulhrs_epi16(_mm256_sub_epi16(b, a), w)) }
    }
    #[inline(always)]
    fn shuffle_bytes(self, x: __m256i, mask: &[i8; 16]) -> __m256i {
        // SAFETY: the load reads the 16 bytes of `mask`.
        unsafe { _mm256_shuffle_epi8(x, _mm256_broadcastsi128_si256(_mm_loadu_si128(mask.as_ptr().cast()))) }
    }
    #[inline(always)]
    fn pack_rgba8(self, a: __m256i, b: __m256i) -> [u32; 8] {
        unsafe {
            let r = _mm256_set1_epi16(1 << (BYTE_SHIFT - 1));
            let a = _mm256_srai_epi16::<BYTE_SHIFT>(_mm256_add_epi16(a, r));
            let b = _mm256_srai_epi16::<BYTE_SHIFT>(_mm256_add_epi16(b, r));
            std::mem::transmute::<__m256i, [u32; 8]>(_mm256_packus_epi16(a, b))
        }
    }
    #[inline(always)]
    fn pixel_sums(self, a: __m256i, b: __m256i, used: u32) -> [i32; 4] {
        unsafe {
            // Pixel index of each i16 lane: a = [0, 1 | 4, 5], b = [2, 3 | 6, 7].
            let of_a = _mm256_setr_epi16(0, 0, 0, 0, 1, 1, 1, 1, 4, 4, 4, 4, 5, 5, 5, 5);
            let of_b = _mm256_setr_epi16(2, 2, 2, 2, 3, 3, 3, 3, 6, 6, 6, 6, 7, 7, 7, 7);
            let used = _mm256_set1_epi16(used.min(8) as i16);
            let (a, b) = (_mm256_and_si256(a, _mm256_cmpgt_epi16(used, of_a)), _mm256_and_si256(b, _mm256_cmpgt_epi16(used, of_b)));
            let z = _mm256_setzero_si256();
            let sum = _mm256_add_epi32(
                _mm256_add_epi32(_mm256_unpacklo_epi16(a, z), _mm256_unpackhi_epi16(a, z)),
                _mm256_add_epi32(_mm256_unpacklo_epi16(b, z), _mm256_unpackhi_epi16(b, z)),
            );
            let halves = _mm_add_epi32(_mm256_castsi256_si128(sum), _mm256_extracti128_si256::<1>(sum));
            std::mem::transmute::<__m128i, [i32; 4]>(halves)
        }
    }

    #[inline(always)]
    fn round_to_int(self, a: __m256) -> __m256i {
        unsafe { _mm256_cvtps_epi32(a) }
    }
    #[inline(always)]
    fn sra_i(self, a: __m256i, k: u32) -> __m256i {
        unsafe { _mm256_sra_epi32(a, _mm_cvtsi32_si128(k as i32)) }
    }
    #[inline(always)]
    fn or_i(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_or_si256(a, b) }
    }
    #[inline(always)]
    fn mul16(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_mullo_epi16(a, b) }
    }
    #[inline(always)]
    fn dot_add(self, acc: __m256i, x: __m256i, w: __m256i) -> __m256i {
        unsafe { _mm256_add_epi32(acc, _mm256_madd_epi16(x, w)) }
    }
    #[inline(always)]
    fn keep_lanes(self, x: __m256i, keep: u32) -> __m256i {
        unsafe { _mm256_and_si256(x, lane_mask(keep)) }
    }
    #[inline(always)]
    fn add_where(self, acc: __m256i, x: __m256i, keep: u32) -> __m256i {
        unsafe { _mm256_add_epi32(acc, _mm256_and_si256(x, lane_mask(keep))) }
    }
    #[inline(always)]
    fn permute_i(self, x: __m256i, idx: __m256i) -> __m256i {
        unsafe { _mm256_permutevar8x32_epi32(x, idx) }
    }
    #[inline(always)]
    fn widen16(self, x: __m256i) -> (__m256i, __m256i) {
        unsafe { (_mm256_unpacklo_epi16(x, _mm256_setzero_si256()), _mm256_unpackhi_epi16(x, _mm256_setzero_si256())) }
    }
    #[inline(always)]
    fn packs_i32(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_packs_epi32(a, b) }
    }
    #[inline(always)]
    fn packus_i16(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_packus_epi16(a, b) }
    }
    #[inline(always)]
    fn to_ua(self, x: __m256i) -> [u32; 8] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m256i, [u32; 8]>(x) }
    }
    #[inline(always)]
    fn store(self, out: &mut [u32], rgba: &[u32; 8]) {
        // A whole group as one plain store: AMD Zen microcodes the masked
        // store. A last partial group takes the mask (a copy of a variable
        // length would be a memmove call).
        // SAFETY: a whole group writes out[..8]; a partial one only the
        // lanes below out.len() (the mask); the loads read the whole array.
        unsafe {
            let x = _mm256_loadu_si256(rgba.as_ptr().cast());
            if let Some(eight) = out.get_mut(..8) {
                return _mm256_storeu_si256(eight.as_mut_ptr().cast(), x);
            }
            let n = out.len() as i32;
            let mask = _mm256_cmpgt_epi32(_mm256_set1_epi32(n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
            _mm256_maskstore_epi32(out.as_mut_ptr().cast(), mask, x);
        }
    }
    #[inline(always)]
    fn store_pixels(self, c: [__m256; 4], out: &mut [Vec4]) {
        let out = &mut out[..8];
        // SAFETY: `out` holds eight Vec4s (32 f32, written below); the
        // rest are value operations. Per 128-bit block, pixels k and k + 4.
        unsafe {
            let (rg_lo, ba_lo) = (_mm256_unpacklo_ps(c[0], c[1]), _mm256_unpacklo_ps(c[2], c[3]));
            let (rg_hi, ba_hi) = (_mm256_unpackhi_ps(c[0], c[1]), _mm256_unpackhi_ps(c[2], c[3]));
            let p0 = _mm256_shuffle_ps::<0x44>(rg_lo, ba_lo);
            let p1 = _mm256_shuffle_ps::<0xee>(rg_lo, ba_lo);
            let p2 = _mm256_shuffle_ps::<0x44>(rg_hi, ba_hi);
            let p3 = _mm256_shuffle_ps::<0xee>(rg_hi, ba_hi);
            let o = out.as_mut_ptr().cast::<f32>();
            _mm256_storeu_ps(o, _mm256_permute2f128_ps::<0x20>(p0, p1));
            _mm256_storeu_ps(o.add(8), _mm256_permute2f128_ps::<0x20>(p2, p3));
            _mm256_storeu_ps(o.add(16), _mm256_permute2f128_ps::<0x31>(p0, p1));
            _mm256_storeu_ps(o.add(24), _mm256_permute2f128_ps::<0x31>(p2, p3));
        }
    }
    #[inline(always)]
    fn store_pairs(self, c: [__m256; 2], out: &mut [Vec2]) {
        let out = &mut out[..8];
        // SAFETY: `out` holds eight Vec2s (16 f32, written below).
        unsafe {
            let (lo, hi) = (_mm256_unpacklo_ps(c[0], c[1]), _mm256_unpackhi_ps(c[0], c[1]));
            let o = out.as_mut_ptr().cast::<f32>();
            _mm256_storeu_ps(o, _mm256_permute2f128_ps::<0x20>(lo, hi));
            _mm256_storeu_ps(o.add(8), _mm256_permute2f128_ps::<0x31>(lo, hi));
        }
    }
}

/// The lanes whose bit of `keep` is set, as all-ones i32 lanes.
#[inline(always)]
fn lane_mask(keep: u32) -> __m256i {
    // SAFETY: only reached from a `V8` (AVX2) method.
    unsafe {
        let bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(keep as i32), bit), bit)
    }
}
