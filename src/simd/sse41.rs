//! [`Vector`] on SSE4.1: four lanes. SSE has no gather, so the gathers
//! are scalar loads into one register.

use super::Sse41;
use super::vector::{BYTE_SHIFT, Vector};
use glam::{Vec2, Vec4};
use std::arch::x86_64::*;

/// Four lanes, made from the [`Sse41`] proof.
#[derive(Debug, Clone, Copy)]
pub(crate) struct V4(Sse41);

impl Sse41 {
    /// The four-lane vectors of this set.
    #[inline(always)]
    pub(crate) fn v4(self) -> V4 {
        V4(self)
    }
}

// SAFETY (every `unsafe` block below without its own comment): a `V4`
// exists only where the CPU has SSE4.1 (it is made from the token), and
// the intrinsics are value operations.
impl Vector for V4 {
    const N: usize = 4;
    const ALL: u32 = 0xf;
    type F = __m128;
    type I = __m128i;
    type Fa = [f32; 4];
    type Ia = [i32; 4];
    type Ua = [u32; 4];

    #[inline(always)]
    fn splat(self, x: f32) -> __m128 {
        unsafe { _mm_set1_ps(x) }
    }
    #[inline(always)]
    fn load(self, c: &[f32], k: usize) -> __m128 {
        match c.get(k..k + 4) {
            // SAFETY: the slice has the four values read.
            Some(s) => unsafe { _mm_loadu_ps(s.as_ptr()) },
            None => unsafe { _mm_setzero_ps() },
        }
    }
    #[inline(always)]
    fn set_f(self, a: [f32; 4]) -> __m128 {
        unsafe { _mm_loadu_ps(a.as_ptr()) }
    }
    #[inline(always)]
    fn to_fa(self, x: __m128) -> [f32; 4] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m128, [f32; 4]>(x) }
    }
    #[inline(always)]
    fn add(self, a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_add_ps(a, b) }
    }
    #[inline(always)]
    fn sub(self, a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_sub_ps(a, b) }
    }
    #[inline(always)]
    fn mul(self, a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_mul_ps(a, b) }
    }
    #[inline(always)]
    fn max(self, a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_max_ps(a, b) }
    }
    #[inline(always)]
    fn min(self, a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_min_ps(a, b) }
    }
    #[inline(always)]
    fn floor(self, a: __m128) -> __m128 {
        unsafe { _mm_floor_ps(a) }
    }
    #[inline(always)]
    fn abs(self, a: __m128) -> __m128 {
        unsafe { _mm_andnot_ps(_mm_set1_ps(-0.0), a) }
    }
    #[inline(always)]
    fn div(self, a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_div_ps(a, b) }
    }
    #[inline(always)]
    fn sqrt(self, a: __m128) -> __m128 {
        unsafe { _mm_sqrt_ps(a) }
    }
    #[inline(always)]
    fn lt_mask(self, a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_cmplt_ps(a, b) }
    }
    #[inline(always)]
    fn le_mask(self, a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_cmple_ps(a, b) }
    }
    #[inline(always)]
    fn select(self, mask: __m128, a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_blendv_ps(b, a, mask) }
    }
    #[inline(always)]
    fn lt_bits(self, a: __m128, b: __m128) -> u32 {
        unsafe { _mm_movemask_ps(_mm_cmplt_ps(a, b)) as u32 }
    }
    #[inline(always)]
    fn to_int(self, a: __m128) -> __m128i {
        unsafe { _mm_cvttps_epi32(a) }
    }
    #[inline(always)]
    fn to_float(self, a: __m128i) -> __m128 {
        unsafe { _mm_cvtepi32_ps(a) }
    }
    #[inline(always)]
    fn depths(self, z0: f64, dz: f64, k: usize) -> __m128 {
        let k = k as f64;
        unsafe {
            let (z0, dz) = (_mm_set1_pd(z0), _mm_set1_pd(dz));
            let lo = _mm_add_pd(z0, _mm_mul_pd(_mm_setr_pd(k, k + 1.0), dz));
            let hi = _mm_add_pd(z0, _mm_mul_pd(_mm_setr_pd(k + 2.0, k + 3.0), dz));
            _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi))
        }
    }
    #[inline(always)]
    fn bits(self, a: __m128) -> __m128i {
        unsafe { _mm_castps_si128(a) }
    }

    #[inline(always)]
    fn bits_f(self, a: __m128i) -> __m128 {
        unsafe { _mm_castsi128_ps(a) }
    }

    #[inline(always)]
    fn splat_i(self, x: i32) -> __m128i {
        unsafe { _mm_set1_epi32(x) }
    }
    #[inline(always)]
    fn set_i(self, a: [i32; 4]) -> __m128i {
        unsafe { _mm_loadu_si128(a.as_ptr().cast()) }
    }
    #[inline(always)]
    fn to_ia(self, x: __m128i) -> [i32; 4] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m128i, [i32; 4]>(x) }
    }
    #[inline(always)]
    fn add_i(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_add_epi32(a, b) }
    }
    #[inline(always)]
    fn sub_i(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_sub_epi32(a, b) }
    }
    #[inline(always)]
    fn mul_i(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_mullo_epi32(a, b) }
    }
    #[inline(always)]
    fn and_i(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_and_si128(a, b) }
    }
    #[inline(always)]
    fn min_i(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_min_epi32(a, b) }
    }
    #[inline(always)]
    fn max_i(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_max_epi32(a, b) }
    }
    #[inline(always)]
    fn shr_i(self, a: __m128i, k: u32) -> __m128i {
        unsafe { _mm_srl_epi32(a, _mm_cvtsi32_si128(k as i32)) }
    }
    #[inline(always)]
    fn shl_i(self, a: __m128i, k: u32) -> __m128i {
        unsafe { _mm_sll_epi32(a, _mm_cvtsi32_si128(k as i32)) }
    }
    #[inline(always)]
    fn gt_bits_i(self, a: __m128i, b: __m128i) -> u32 {
        unsafe { _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(a, b))) as u32 }
    }
    #[inline(always)]
    fn eq_bits_i(self, a: __m128i, b: __m128i) -> u32 {
        unsafe { _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(a, b))) as u32 }
    }
    #[inline(always)]
    fn zero_where_eq(self, x: __m128i, y: __m128i) -> __m128i {
        unsafe { _mm_andnot_si128(_mm_cmpeq_epi32(x, y), x) }
    }
    #[inline(always)]
    fn sub_where_gt(self, x: __m128i, t: __m128i, d: __m128i) -> __m128i {
        unsafe { _mm_sub_epi32(x, _mm_and_si128(_mm_cmpgt_epi32(x, t), d)) }
    }
    #[inline(always)]
    fn rem_f64(self, x: __m128i, d: i32, inv: f64) -> __m128i {
        unsafe {
            let (dd, inv) = (_mm_set1_pd(f64::from(d)), _mm_set1_pd(inv));
            let (lo, hi) = (_mm_cvtepi32_pd(x), _mm_cvtepi32_pd(_mm_unpackhi_epi64(x, x)));
            let lo = _mm_cvttpd_epi32(_mm_sub_pd(lo, _mm_mul_pd(_mm_floor_pd(_mm_mul_pd(lo, inv)), dd)));
            let hi = _mm_cvttpd_epi32(_mm_sub_pd(hi, _mm_mul_pd(_mm_floor_pd(_mm_mul_pd(hi, inv)), dd)));
            _mm_unpacklo_epi64(lo, hi)
        }
    }

    #[inline(always)]
    unsafe fn gather_f(self, table: &[f32], idx: __m128i) -> __m128 {
        let i = self.to_ia(idx);
        // SAFETY: the caller proves every index in bounds.
        unsafe {
            let t = table.as_ptr();
            _mm_setr_ps(*t.add(i[0] as usize), *t.add(i[1] as usize), *t.add(i[2] as usize), *t.add(i[3] as usize))
        }
    }
    #[inline(always)]
    unsafe fn gather_i(self, texels: &[u32], idx: __m128i) -> __m128i {
        let i = self.to_ia(idx);
        // SAFETY: the caller proves every index in bounds.
        unsafe {
            let t = texels.as_ptr().cast::<i32>();
            _mm_setr_epi32(*t.add(i[0] as usize), *t.add(i[1] as usize), *t.add(i[2] as usize), *t.add(i[3] as usize))
        }
    }
    #[inline(always)]
    unsafe fn gather_pairs(self, texels: &[u32], idx: __m128i) -> [__m128i; 2] {
        let i = self.to_ia(idx);
        // SAFETY: the caller proves `i` and `i + 1` in bounds for every lane.
        unsafe {
            let t = texels.as_ptr();
            let (p0, p1) = (t.add(i[0] as usize).cast::<i64>().read_unaligned(), t.add(i[1] as usize).cast::<i64>().read_unaligned());
            let (p2, p3) = (t.add(i[2] as usize).cast::<i64>().read_unaligned(), t.add(i[3] as usize).cast::<i64>().read_unaligned());
            [_mm_set_epi64x(p1, p0), _mm_set_epi64x(p3, p2)]
        }
    }
    #[inline(always)]
    fn interleave_i(self, a: __m128i, b: __m128i) -> [__m128i; 2] {
        unsafe { [_mm_unpacklo_epi32(a, b), _mm_unpackhi_epi32(a, b)] }
    }
    #[inline(always)]
    fn swap_middle(self, x: __m128i) -> __m128i {
        unsafe { _mm_shuffle_epi32::<0b11_01_10_00>(x) }
    }

    #[inline(always)]
    fn expand(self, t: __m128i) -> (__m128i, __m128i) {
        unsafe {
            let z = _mm_setzero_si128();
            (_mm_slli_epi16::<BYTE_SHIFT>(_mm_unpacklo_epi8(t, z)), _mm_slli_epi16::<BYTE_SHIFT>(_mm_unpackhi_epi8(t, z)))
        }
    }
    #[inline(always)]
    fn lerp16(self, a: __m128i, b: __m128i, w: __m128i) -> __m128i {
        unsafe { _mm_add_epi16(a, _mm_mulhrs_epi16(_mm_sub_epi16(b, a), w)) }
    }
    #[inline(always)]
    fn shuffle_bytes(self, x: __m128i, mask: &[i8; 16]) -> __m128i {
        // SAFETY: the load reads the 16 bytes of `mask`.
        unsafe { _mm_shuffle_epi8(x, _mm_loadu_si128(mask.as_ptr().cast())) }
    }
    #[inline(always)]
    fn pack_rgba8(self, a: __m128i, b: __m128i) -> [u32; 4] {
        unsafe {
            let r = _mm_set1_epi16(1 << (BYTE_SHIFT - 1));
            let (a, b) = (_mm_srai_epi16::<BYTE_SHIFT>(_mm_add_epi16(a, r)), _mm_srai_epi16::<BYTE_SHIFT>(_mm_add_epi16(b, r)));
            std::mem::transmute::<__m128i, [u32; 4]>(_mm_packus_epi16(a, b))
        }
    }
    #[inline(always)]
    fn pixel_sums(self, a: __m128i, b: __m128i, used: u32) -> [i32; 4] {
        unsafe {
            let z = _mm_setzero_si128();
            let parts =
                [_mm_unpacklo_epi16(a, z), _mm_unpackhi_epi16(a, z), _mm_unpacklo_epi16(b, z), _mm_unpackhi_epi16(b, z)];
            let mut s = z;
            for p in &parts[..used.min(4) as usize] {
                s = _mm_add_epi32(s, *p);
            }
            std::mem::transmute::<__m128i, [i32; 4]>(s)
        }
    }


    #[inline(always)]
    fn round_to_int(self, a: __m128) -> __m128i {
        unsafe { _mm_cvtps_epi32(a) }
    }
    #[inline(always)]
    fn sra_i(self, a: __m128i, k: u32) -> __m128i {
        unsafe { _mm_sra_epi32(a, _mm_cvtsi32_si128(k as i32)) }
    }
    #[inline(always)]
    fn or_i(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_or_si128(a, b) }
    }
    #[inline(always)]
    fn mul16(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_mullo_epi16(a, b) }
    }
    #[inline(always)]
    fn dot_add(self, acc: __m128i, x: __m128i, w: __m128i) -> __m128i {
        unsafe { _mm_add_epi32(acc, _mm_madd_epi16(x, w)) }
    }
    #[inline(always)]
    fn keep_lanes(self, x: __m128i, keep: u32) -> __m128i {
        unsafe { _mm_and_si128(x, lane_mask(keep)) }
    }
    #[inline(always)]
    fn add_where(self, acc: __m128i, x: __m128i, keep: u32) -> __m128i {
        unsafe { _mm_add_epi32(acc, _mm_and_si128(x, lane_mask(keep))) }
    }
    #[inline(always)]
    fn permute_i(self, x: __m128i, idx: __m128i) -> __m128i {
        // Byte b of lane k is byte 4 idx[k] + b.
        unsafe {
            let bytes = _mm_add_epi32(_mm_mullo_epi32(idx, _mm_set1_epi32(0x0404_0404)), _mm_set1_epi32(0x0302_0100));
            _mm_shuffle_epi8(x, bytes)
        }
    }
    #[inline(always)]
    fn widen16(self, x: __m128i) -> (__m128i, __m128i) {
        unsafe { (_mm_unpacklo_epi16(x, _mm_setzero_si128()), _mm_unpackhi_epi16(x, _mm_setzero_si128())) }
    }
    #[inline(always)]
    fn packs_i32(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_packs_epi32(a, b) }
    }
    #[inline(always)]
    fn packus_i16(self, a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_packus_epi16(a, b) }
    }
    #[inline(always)]
    fn to_ua(self, x: __m128i) -> [u32; 4] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m128i, [u32; 4]>(x) }
    }
    #[inline(always)]
    fn store(self, out: &mut [u32], rgba: &[u32; 4]) {
        // A whole group as one copy of four; a copy of a variable length
        // would be a memmove call.
        match out.get_mut(..4) {
            Some(four) => four.copy_from_slice(rgba),
            None => store_tail(out, rgba),
        }
    }
    #[inline(always)]
    fn store_pixels(self, c: [__m128; 4], out: &mut [Vec4]) {
        let out = &mut out[..4];
        // SAFETY: `out` holds four Vec4s (16 f32, written below).
        unsafe {
            let (rg_lo, ba_lo) = (_mm_unpacklo_ps(c[0], c[1]), _mm_unpacklo_ps(c[2], c[3]));
            let (rg_hi, ba_hi) = (_mm_unpackhi_ps(c[0], c[1]), _mm_unpackhi_ps(c[2], c[3]));
            let o = out.as_mut_ptr().cast::<f32>();
            _mm_storeu_ps(o, _mm_movelh_ps(rg_lo, ba_lo));
            _mm_storeu_ps(o.add(4), _mm_movehl_ps(ba_lo, rg_lo));
            _mm_storeu_ps(o.add(8), _mm_movelh_ps(rg_hi, ba_hi));
            _mm_storeu_ps(o.add(12), _mm_movehl_ps(ba_hi, rg_hi));
        }
    }
    #[inline(always)]
    fn store_pairs(self, c: [__m128; 2], out: &mut [Vec2]) {
        let out = &mut out[..4];
        // SAFETY: `out` holds four Vec2s (8 f32, written below).
        unsafe {
            let o = out.as_mut_ptr().cast::<f32>();
            _mm_storeu_ps(o, _mm_unpacklo_ps(c[0], c[1]));
            _mm_storeu_ps(o.add(4), _mm_unpackhi_ps(c[0], c[1]));
        }
    }
}

/// The first `out.len()` (below four) of `rgba` into `out`, one by one.
#[inline(always)]
fn store_tail(out: &mut [u32], rgba: &[u32; 4]) {
    for (k, o) in out.iter_mut().enumerate().take(3) {
        *o = rgba[k];
    }
}

/// The lanes whose bit of `keep` is set, as all-ones i32 lanes.
#[inline(always)]
fn lane_mask(keep: u32) -> __m128i {
    // SAFETY: SSE2 value operations.
    unsafe {
        let bit = _mm_setr_epi32(1, 2, 4, 8);
        _mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(keep as i32), bit), bit)
    }
}
