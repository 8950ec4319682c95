//! [`Vector`] on AVX-512 F and BW: sixteen lanes in four 128-bit blocks,
//! with mask registers and gathers; with VNNI where the vector is made
//! from the [`Avx512Vnni`] token.

use super::{Avx512, Avx512Vnni};
use super::vector::{BYTE_SHIFT, Vector};
use std::arch::x86_64::*;

/// Sixteen lanes, made from the proof `K` ([`Avx512`], or [`Avx512Vnni`]
/// for the VNNI dot product).
#[derive(Debug, Clone, Copy)]
pub(crate) struct V16<K: Avx512Proof = Avx512>(K);

/// A token proving AVX-512 F and BW, and whether it proves VNNI.
pub(crate) trait Avx512Proof: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// `vpdpwssd` may be used (the caller runs with `avx512vnni` enabled).
    const VNNI: bool;
}

impl Avx512Proof for Avx512 {
    const VNNI: bool = false;
}

impl Avx512Proof for Avx512Vnni {
    const VNNI: bool = true;
}

impl Avx512 {
    /// The sixteen-lane vectors of this set.
    #[inline(always)]
    pub(crate) fn v16(self) -> V16 {
        V16(self)
    }
}

impl Avx512Vnni {
    /// The sixteen-lane vectors of this set, with the VNNI dot product;
    /// only for code inside a `#[target_feature]` function that enables
    /// `avx512vnni` (else `vpdpwssd` is a call, not an instruction).
    #[inline(always)]
    pub(crate) fn v16_vnni(self) -> V16<Avx512Vnni> {
        V16(self)
    }
}

const SHIFT: u32 = BYTE_SHIFT as u32;

// SAFETY (every `unsafe` block below without its own comment): a `V16`
// exists only where the CPU has AVX-512 F and BW (it is made from a
// token proving them), and the intrinsics are value operations.
impl<K: Avx512Proof> Vector for V16<K> {
    const N: usize = 16;
    const ALL: u32 = 0xffff;
    type F = __m512;
    type I = __m512i;
    type Fa = [f32; 16];
    type Ia = [i32; 16];
    type Ua = [u32; 16];

    #[inline(always)]
    fn splat(self, x: f32) -> __m512 {
        unsafe { _mm512_set1_ps(x) }
    }
    #[inline(always)]
    fn load(self, c: &[f32], k: usize) -> __m512 {
        match c.get(k..k + 16) {
            // SAFETY: the slice has the sixteen values read.
            Some(s) => unsafe { _mm512_loadu_ps(s.as_ptr()) },
            None => unsafe { _mm512_setzero_ps() },
        }
    }
    #[inline(always)]
    fn set_f(self, a: [f32; 16]) -> __m512 {
        unsafe { _mm512_loadu_ps(a.as_ptr()) }
    }
    #[inline(always)]
    fn to_fa(self, x: __m512) -> [f32; 16] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m512, [f32; 16]>(x) }
    }
    #[inline(always)]
    fn add(self, a: __m512, b: __m512) -> __m512 {
        unsafe { _mm512_add_ps(a, b) }
    }
    #[inline(always)]
    fn sub(self, a: __m512, b: __m512) -> __m512 {
        unsafe { _mm512_sub_ps(a, b) }
    }
    #[inline(always)]
    fn mul(self, a: __m512, b: __m512) -> __m512 {
        unsafe { _mm512_mul_ps(a, b) }
    }
    #[inline(always)]
    fn max(self, a: __m512, b: __m512) -> __m512 {
        unsafe { _mm512_max_ps(a, b) }
    }
    #[inline(always)]
    fn min(self, a: __m512, b: __m512) -> __m512 {
        unsafe { _mm512_min_ps(a, b) }
    }
    #[inline(always)]
    fn floor(self, a: __m512) -> __m512 {
        // Round toward -inf, exceptions suppressed (the SSE4.1 `roundps` floor).
        unsafe { _mm512_roundscale_ps::<0x09>(a) }
    }
    #[inline(always)]
    fn abs(self, a: __m512) -> __m512 {
        unsafe { _mm512_abs_ps(a) }
    }
    #[inline(always)]
    fn div(self, a: __m512, b: __m512) -> __m512 {
        unsafe { _mm512_div_ps(a, b) }
    }
    #[inline(always)]
    fn sqrt(self, a: __m512) -> __m512 {
        unsafe { _mm512_sqrt_ps(a) }
    }
    #[inline(always)]
    fn lt_mask(self, a: __m512, b: __m512) -> __m512 {
        unsafe { lanes_of(_mm512_cmp_ps_mask::<_CMP_LT_OQ>(a, b)) }
    }
    #[inline(always)]
    fn le_mask(self, a: __m512, b: __m512) -> __m512 {
        unsafe { lanes_of(_mm512_cmp_ps_mask::<_CMP_LE_OQ>(a, b)) }
    }
    #[inline(always)]
    fn select(self, mask: __m512, a: __m512, b: __m512) -> __m512 {
        // A mask lane is all ones or zero: its sign bit is the choice.
        unsafe { _mm512_mask_blend_ps(_mm512_cmplt_epi32_mask(_mm512_castps_si512(mask), _mm512_setzero_si512()), b, a) }
    }
    #[inline(always)]
    fn lt_bits(self, a: __m512, b: __m512) -> u32 {
        unsafe { u32::from(_mm512_cmp_ps_mask::<_CMP_LT_OQ>(a, b)) }
    }
    #[inline(always)]
    fn to_int(self, a: __m512) -> __m512i {
        unsafe { _mm512_cvttps_epi32(a) }
    }
    #[inline(always)]
    fn to_float(self, a: __m512i) -> __m512 {
        unsafe { _mm512_cvtepi32_ps(a) }
    }
    #[inline(always)]
    fn depths(self, z0: f64, dz: f64, k: usize) -> __m512 {
        let k = k as f64;
        unsafe {
            let (z0, dz) = (_mm512_set1_pd(z0), _mm512_set1_pd(dz));
            let ks = _mm512_setr_pd(k, k + 1.0, k + 2.0, k + 3.0, k + 4.0, k + 5.0, k + 6.0, k + 7.0);
            let lo = _mm512_cvtpd_ps(_mm512_add_pd(z0, _mm512_mul_pd(ks, dz)));
            let ks = _mm512_add_pd(ks, _mm512_set1_pd(8.0));
            let hi = _mm512_cvtpd_ps(_mm512_add_pd(z0, _mm512_mul_pd(ks, dz)));
            _mm512_castpd_ps(_mm512_insertf64x4::<1>(_mm512_castps_pd(_mm512_castps256_ps512(lo)), _mm256_castps_pd(hi)))
        }
    }
    #[inline(always)]
    fn bits(self, a: __m512) -> __m512i {
        unsafe { _mm512_castps_si512(a) }
    }

    #[inline(always)]
    fn bits_f(self, a: __m512i) -> __m512 {
        unsafe { _mm512_castsi512_ps(a) }
    }

    #[inline(always)]
    fn splat_i(self, x: i32) -> __m512i {
        unsafe { _mm512_set1_epi32(x) }
    }
    #[inline(always)]
    fn set_i(self, a: [i32; 16]) -> __m512i {
        unsafe { _mm512_loadu_si512(a.as_ptr().cast()) }
    }
    #[inline(always)]
    fn to_ia(self, x: __m512i) -> [i32; 16] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m512i, [i32; 16]>(x) }
    }
    #[inline(always)]
    fn add_i(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_add_epi32(a, b) }
    }
    #[inline(always)]
    fn sub_i(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_sub_epi32(a, b) }
    }
    #[inline(always)]
    fn mul_i(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mullo_epi32(a, b) }
    }
    #[inline(always)]
    fn and_i(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_and_si512(a, b) }
    }
    #[inline(always)]
    fn min_i(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_min_epi32(a, b) }
    }
    #[inline(always)]
    fn max_i(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_max_epi32(a, b) }
    }
    #[inline(always)]
    fn shr_i(self, a: __m512i, k: u32) -> __m512i {
        unsafe { _mm512_srl_epi32(a, _mm_cvtsi32_si128(k as i32)) }
    }
    #[inline(always)]
    fn shl_i(self, a: __m512i, k: u32) -> __m512i {
        unsafe { _mm512_sll_epi32(a, _mm_cvtsi32_si128(k as i32)) }
    }
    #[inline(always)]
    fn gt_bits_i(self, a: __m512i, b: __m512i) -> u32 {
        unsafe { u32::from(_mm512_cmpgt_epi32_mask(a, b)) }
    }
    #[inline(always)]
    fn eq_bits_i(self, a: __m512i, b: __m512i) -> u32 {
        unsafe { u32::from(_mm512_cmpeq_epi32_mask(a, b)) }
    }
    #[inline(always)]
    fn zero_where_eq(self, x: __m512i, y: __m512i) -> __m512i {
        unsafe { _mm512_maskz_mov_epi32(_mm512_cmpneq_epi32_mask(x, y), x) }
    }
    #[inline(always)]
    fn sub_where_gt(self, x: __m512i, t: __m512i, d: __m512i) -> __m512i {
        unsafe { _mm512_mask_sub_epi32(x, _mm512_cmpgt_epi32_mask(x, t), x, d) }
    }
    #[inline(always)]
    fn rem_f64(self, x: __m512i, d: i32, inv: f64) -> __m512i {
        unsafe {
            let (dd, inv) = (_mm512_set1_pd(f64::from(d)), _mm512_set1_pd(inv));
            let (lo, hi) = (_mm512_cvtepi32_pd(_mm512_castsi512_si256(x)), _mm512_cvtepi32_pd(_mm512_extracti64x4_epi64::<1>(x)));
            let lo = _mm512_cvttpd_epi32(_mm512_sub_pd(lo, _mm512_mul_pd(_mm512_roundscale_pd::<0x09>(_mm512_mul_pd(lo, inv)), dd)));
            let hi = _mm512_cvttpd_epi32(_mm512_sub_pd(hi, _mm512_mul_pd(_mm512_roundscale_pd::<0x09>(_mm512_mul_pd(hi, inv)), dd)));
            _mm512_inserti64x4::<1>(_mm512_castsi256_si512(lo), hi)
        }
    }

    #[inline(always)]
    unsafe fn gather_f(self, table: &[f32], idx: __m512i) -> __m512 {
        // SAFETY: the caller proves every index in bounds.
        unsafe { _mm512_i32gather_ps::<4>(idx, table.as_ptr()) }
    }
    #[inline(always)]
    unsafe fn gather_i(self, texels: &[u32], idx: __m512i) -> __m512i {
        // SAFETY: the caller proves every index in bounds.
        unsafe { _mm512_i32gather_epi32::<4>(idx, texels.as_ptr().cast()) }
    }
    #[inline(always)]
    unsafe fn gather_pairs(self, texels: &[u32], idx: __m512i) -> [__m512i; 2] {
        // Lanes 0, 1, 4, 5, ... then 2, 3, 6, 7, ...: block b of entry h
        // holds the pairs of lanes 4b + 2h and 4b + 2h + 1.
        // SAFETY: the caller proves `i` and `i + 1` in bounds for every lane.
        unsafe {
            let order = _mm512_setr_epi32(0, 1, 4, 5, 8, 9, 12, 13, 2, 3, 6, 7, 10, 11, 14, 15);
            let i = _mm512_permutexvar_epi32(order, idx);
            let base = texels.as_ptr().cast::<i64>();
            [
                _mm512_i32gather_epi64::<4>(_mm512_castsi512_si256(i), base),
                _mm512_i32gather_epi64::<4>(_mm512_extracti64x4_epi64::<1>(i), base),
            ]
        }
    }
    #[inline(always)]
    fn interleave_i(self, a: __m512i, b: __m512i) -> [__m512i; 2] {
        unsafe { [_mm512_unpacklo_epi32(a, b), _mm512_unpackhi_epi32(a, b)] }
    }
    #[inline(always)]
    fn swap_middle(self, x: __m512i) -> __m512i {
        unsafe { _mm512_shuffle_epi32::<0b11_01_10_00>(x) }
    }

    #[inline(always)]
    fn expand(self, t: __m512i) -> (__m512i, __m512i) {
        unsafe {
            let z = _mm512_setzero_si512();
            (_mm512_slli_epi16::<SHIFT>(_mm512_unpacklo_epi8(t, z)), _mm512_slli_epi16::<SHIFT>(_mm512_unpackhi_epi8(t, z)))
        }
    }
    #[inline(always)]
    fn lerp16(self, a: __m512i, b: __m512i, w: __m512i) -> __m512i {
        unsafe { _mm512_add_epi16(a, _mm512_mulhrs_epi16(_mm512_sub_epi16(b, a), w)) }
    }
    #[inline(always)]
    fn shuffle_bytes(self, x: __m512i, mask: &[i8; 16]) -> __m512i {
        // SAFETY: the load reads the 16 bytes of `mask`.
        unsafe { _mm512_shuffle_epi8(x, _mm512_broadcast_i32x4(_mm_loadu_si128(mask.as_ptr().cast()))) }
    }
    #[inline(always)]
    fn pack_rgba8(self, a: __m512i, b: __m512i) -> [u32; 16] {
        unsafe {
            let r = _mm512_set1_epi16(1 << (BYTE_SHIFT - 1));
            let a = _mm512_srai_epi16::<SHIFT>(_mm512_add_epi16(a, r));
            let b = _mm512_srai_epi16::<SHIFT>(_mm512_add_epi16(b, r));
            std::mem::transmute::<__m512i, [u32; 16]>(_mm512_packus_epi16(a, b))
        }
    }
    #[inline(always)]
    fn pixel_sums(self, a: __m512i, b: __m512i, used: u32) -> [i32; 4] {
        unsafe {
            let keep = ((1u32 << used.min(16)) - 1) as u16;
            let s = self.block_sums(a, b, keep);
            let q = _mm_add_epi32(
                _mm_add_epi32(_mm512_castsi512_si128(s), _mm512_extracti32x4_epi32::<1>(s)),
                _mm_add_epi32(_mm512_extracti32x4_epi32::<2>(s), _mm512_extracti32x4_epi32::<3>(s)),
            );
            std::mem::transmute::<__m128i, [i32; 4]>(q)
        }
    }

    #[inline(always)]
    fn round_to_int(self, a: __m512) -> __m512i {
        unsafe { _mm512_cvt_roundps_epi32::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(a) }
    }
    #[inline(always)]
    fn sra_i(self, a: __m512i, k: u32) -> __m512i {
        unsafe { _mm512_sra_epi32(a, _mm_cvtsi32_si128(k as i32)) }
    }
    #[inline(always)]
    fn or_i(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_or_si512(a, b) }
    }
    #[inline(always)]
    fn mul16(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mullo_epi16(a, b) }
    }
    #[inline(always)]
    fn dot_add(self, acc: __m512i, x: __m512i, w: __m512i) -> __m512i {
        if K::VNNI {
            // SAFETY: the Avx512Vnni token proves the CPU has VNNI; the
            // same sums in one instruction (no pair overflows i32).
            unsafe { _mm512_dpwssd_epi32(acc, x, w) }
        } else {
            unsafe { _mm512_add_epi32(acc, _mm512_madd_epi16(x, w)) }
        }
    }
    #[inline(always)]
    fn keep_lanes(self, x: __m512i, keep: u32) -> __m512i {
        unsafe { _mm512_maskz_mov_epi32(keep as u16, x) }
    }
    #[inline(always)]
    fn add_where(self, acc: __m512i, x: __m512i, keep: u32) -> __m512i {
        unsafe { _mm512_mask_add_epi32(acc, keep as u16, acc, x) }
    }
    #[inline(always)]
    fn permute_i(self, x: __m512i, idx: __m512i) -> __m512i {
        unsafe { _mm512_permutexvar_epi32(idx, x) }
    }
    #[inline(always)]
    fn widen16(self, x: __m512i) -> (__m512i, __m512i) {
        unsafe { (_mm512_unpacklo_epi16(x, _mm512_setzero_si512()), _mm512_unpackhi_epi16(x, _mm512_setzero_si512())) }
    }
    #[inline(always)]
    fn packs_i32(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_packs_epi32(a, b) }
    }
    #[inline(always)]
    fn packus_i16(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_packus_epi16(a, b) }
    }
    #[inline(always)]
    fn to_ua(self, x: __m512i) -> [u32; 16] {
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m512i, [u32; 16]>(x) }
    }
    #[inline(always)]
    fn store(self, out: &mut [u32], rgba: &[u32; 16]) {
        let n = out.len().min(16) as u32;
        let mask = ((1u32 << n) - 1) as u16;
        // SAFETY: only lanes below out.len() are written (the mask), and
        // the load reads the whole array.
        unsafe { _mm512_mask_storeu_epi32(out.as_mut_ptr().cast(), mask, _mm512_loadu_si512(rgba.as_ptr().cast())) };
    }
}

/// [`Vector::pixel_sums`]' steps.
impl<K: Avx512Proof> V16<K> {
    /// The pixels of the fixed-point values `(a, b)` as RGBA i32 lanes:
    /// entry `r` holds pixel `4b + r` in block `b`.
    #[inline(always)]
    fn widen(self, a: __m512i, b: __m512i) -> [__m512i; 4] {
        // Per block b, the low four i16 of `a` are pixel 4b, the high four
        // pixel 4b + 1; of `b`, pixels 4b + 2 and 4b + 3.
        unsafe {
            let z = _mm512_setzero_si512();
            [_mm512_unpacklo_epi16(a, z), _mm512_unpackhi_epi16(a, z), _mm512_unpacklo_epi16(b, z), _mm512_unpackhi_epi16(b, z)]
        }
    }

    /// The sums of each block of four pixels (`4b..4b + 4`, block `b`) as
    /// RGBA i32 lanes, counting pixel `q` only where bit `q` of `keep` is
    /// set.
    #[inline(always)]
    fn block_sums(self, a: __m512i, b: __m512i, keep: u16) -> __m512i {
        let [w0, w1, w2, w3] = self.widen(a, b);
        // A pixel's kept bit becomes the four channel bits of its i32 lane b.
        unsafe {
            let (p0, p1) = (_mm512_maskz_mov_epi32(channel_bits(keep, 0), w0), _mm512_maskz_mov_epi32(channel_bits(keep, 1), w1));
            let (p2, p3) = (_mm512_maskz_mov_epi32(channel_bits(keep, 2), w2), _mm512_maskz_mov_epi32(channel_bits(keep, 3), w3));
            _mm512_add_epi32(_mm512_add_epi32(p0, p1), _mm512_add_epi32(p2, p3))
        }
    }
}

/// All bits set in the lanes `k` sets, zero in the others (a comparison
/// as a vector, as SSE and AVX compares give it).
#[inline(always)]
fn lanes_of(k: __mmask16) -> __m512 {
    // SAFETY: only reached from a `V16` (AVX-512) method.
    unsafe { _mm512_castsi512_ps(_mm512_maskz_mov_epi32(k, _mm512_set1_epi32(-1))) }
}

/// The i32 lane mask of entry `r` of [`V16::widen`] that keeps pixel `q`
/// where bit `q` of `keep` is set: pixel `4b + r`'s bit becomes the four
/// channel bits of block `b`.
#[inline(always)]
fn channel_bits(keep: u16, r: u16) -> u16 {
    ((keep >> r) & 0x1111).wrapping_mul(0xF)
}
