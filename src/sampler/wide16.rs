//! Sixteen lanes at a time with AVX-512 (F and BW), chosen at run time
//! ([`avx512_available`]): the sixteen-lane bilinear filter that the
//! anisotropic probes use, so up to sixteen probes of one pixel (its whole
//! probe line at the default `aniso16`) are one group.
//!
//! Every lane does the operations of [`super::wide8::bilinear8`] (and so
//! of the scalar fixed-point path) in the same order, so the result is
//! bit-identical; tests/fast_path.rs checks it with each path forced
//! ([`super::set_wide_path`]). The layout extends [`Oct`]'s to four
//! 128-bit lanes: `a` holds pixels 0, 1 | 4, 5 | 8, 9 | 12, 13 and `b`
//! pixels 2, 3 | 6, 7 | 10, 11 | 14, 15, so the in-lane shuffles of the
//! four-lane code work unchanged.
//!
//! Safety: every function here is `unsafe` and may only be called from
//! code compiled with AVX-512 F and BW enabled (a `#[target_feature]` root
//! entered after [`avx512_available`] returned true).

use super::LodParams;
use super::fixed::{BYTE_SHIFT, WEIGHT_ONE};
use super::lod::{LOG2_TABLE, LOG2_TABLE_BITS};
use super::mode::{LodModel, WrapMode};
use super::run::{RUN_LEN, Run};
use super::texels::Texels;
use super::wide8::{Oct, bilinear8, nearest8};
use super::wrap::{AxisSize, INDEX_LIMIT, WrapAxis};
use crate::texture::{Level, TexelDecode};
use glam::Vec2;
use std::arch::x86_64::*;

/// Sixteen pixels' fixed-point values in [`Oct`]'s layout, four 128-bit
/// lanes wide (module docs).
#[derive(Clone, Copy)]
pub struct Hex {
    a: __m512i,
    b: __m512i,
}

/// `wide::PAIR`'s masks in all four 128-bit lanes: `vpshufb` shuffles
/// within each lane, so the same bytes pair i32 lanes (0, 1) / (2, 3) of
/// every lane.
const PAIR: [[i8; 64]; 2] = [four_lanes(super::wide::PAIR[0]), four_lanes(super::wide::PAIR[1])];

/// A 16-byte mask repeated in the four lanes of a 64-byte one.
pub(super) const fn four_lanes(m: [i8; 16]) -> [i8; 64] {
    let mut out = [0i8; 64];
    let mut b = 0;
    while b < 64 {
        out[b] = m[b % 16];
        b += 1;
    }
    out
}

#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
pub(super) unsafe fn shuffle(w: __m512i, mask: &[i8; 64]) -> __m512i {
    unsafe { _mm512_shuffle_epi8(w, _mm512_loadu_si512(mask.as_ptr().cast())) }
}

/// `a + mulhrs(b - a, w)` on 32 i16 lanes.
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
unsafe fn lerp16(a: __m512i, b: __m512i, w: __m512i) -> __m512i {
    _mm512_add_epi16(a, _mm512_mulhrs_epi16(_mm512_sub_epi16(b, a), w))
}

/// Texels as 15-bit lanes, per 128-bit lane `[t0 t1 t2 t3]` ->
/// (`[t0 | t1]`, `[t2 | t3]`), as `wide8::expand`.
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
unsafe fn expand(t: __m512i) -> (__m512i, __m512i) {
    let z = _mm512_setzero_si512();
    (_mm512_slli_epi16::<{ BYTE_SHIFT as u32 }>(_mm512_unpacklo_epi8(t, z)),
        _mm512_slli_epi16::<{ BYTE_SHIFT as u32 }>(_mm512_unpackhi_epi8(t, z)),
    )
}

impl Hex {
    /// Two [`Oct`]s, pixels 0..8 and 8..16, as one group.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    unsafe fn join(lo: Oct, hi: Oct) -> Self {
        let join = |l: __m256i, h: __m256i| _mm512_inserti64x4::<1>(_mm512_castsi256_si512(l), h);
        let ([la, lb], [ha, hb]) = (lo.halves(), hi.halves());
        Self { a: join(la, ha), b: join(lb, hb) }
    }

    /// Sixteen zero pixels.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    pub unsafe fn zero() -> Self {
        Self { a: _mm512_setzero_si512(), b: _mm512_setzero_si512() }
    }

    /// Sixteen texels in pixel order (u32 lanes) as a group, as
    /// [`Oct::from_texels`].
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    pub unsafe fn from_texels(t: __m512i) -> Self {
        // Per 128-bit lane b: [t4b t4b+1 t4b+2 t4b+3] -> a = [t4b | t4b+1],
        // b = [t4b+2 | t4b+3].
        let (a, b) = unsafe { expand(t) };
        Self { a, b }
    }

    /// Pixel `k` from `other` where bit `k` of `pick` is set, else from
    /// `self`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    pub unsafe fn select(self, other: Self, pick: __mmask16) -> Self {
        // The pixels' bits as all-ones i32 lanes, spread to their channels'
        // i16 lanes as the weights are (`PAIR`).
        let lanes = _mm512_maskz_mov_epi32(pick, _mm512_set1_epi32(-1));
        let channels = |h: usize| unsafe { _mm512_movepi16_mask(shuffle(lanes, &PAIR[h])) };
        Self {
            a: _mm512_mask_blend_epi16(channels(0), self.a, other.a),
            b: _mm512_mask_blend_epi16(channels(1), self.b, other.b),
        }
    }

    /// The sixteen pixels rounded to RGBA8, in pixel order.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    pub unsafe fn to_rgba8(self) -> [u32; 16] {
        let r = _mm512_set1_epi16(1 << (BYTE_SHIFT - 1));
        let a = _mm512_srai_epi16::<{ BYTE_SHIFT as u32 }>(_mm512_add_epi16(self.a, r));
        let b = _mm512_srai_epi16::<{ BYTE_SHIFT as u32 }>(_mm512_add_epi16(self.b, r));
        // Per 128-bit lane: [a (2 px), b (2 px)] = pixels 4k..4k + 4.
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m512i, [u32; 16]>(_mm512_packus_epi16(a, b)) }
    }

    /// Pixel `k`: `self + (other - self) * w[k]`, weights in 1/32768 units
    /// in the sixteen i32 lanes of `w`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    pub unsafe fn lerp(self, other: Self, w: __m512i) -> Self {
        unsafe {
            Self {
                a: lerp16(self.a, other.a, shuffle(w, &PAIR[0])),
                b: lerp16(self.b, other.b, shuffle(w, &PAIR[1])),
            }
        }
    }

    /// The pixels as RGBA i32 lanes: entry `r` holds pixel `4b + r` in
    /// 128-bit lane `b`. Lanes are non-negative 15-bit values, so sums of
    /// them in i32 do not depend on the order of the additions.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    pub unsafe fn widen(self) -> [__m512i; 4] {
        // Per lane b, the low four i16 of `a` are pixel 4b, the high four
        // pixel 4b + 1; of `b`, pixels 4b + 2 and 4b + 3.
        let z = _mm512_setzero_si512();
        [
            _mm512_unpacklo_epi16(self.a, z),
            _mm512_unpackhi_epi16(self.a, z),
            _mm512_unpacklo_epi16(self.b, z),
            _mm512_unpackhi_epi16(self.b, z),
        ]
    }

    /// The sums of each block of four pixels (`4b..4b + 4`, 128-bit lane
    /// `b`) as RGBA i32 lanes, counting pixel `q` only where bit `q` of
    /// `keep` is set.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    pub unsafe fn block_sums(self, keep: u16) -> __m512i {
        // A pixel's kept bit becomes the four channel bits of its i32
        // lane b.
        let part = |w: __m512i, r: u16| _mm512_maskz_mov_epi32(channel_bits(keep, r), w);
        // SAFETY: this function runs with AVX-512 F and BW.
        let [w0, w1, w2, w3] = unsafe { self.widen() };
        _mm512_add_epi32(_mm512_add_epi32(part(w0, 0), part(w1, 1)), _mm512_add_epi32(part(w2, 2), part(w3, 3)))
    }
}

/// The i32 lane mask of entry `r` of [`Hex::widen`] that keeps pixel `q`
/// where bit `q` of `keep` is set: pixel `4b + r`'s bit becomes the four
/// channel bits of 128-bit lane `b`.
#[inline]
pub fn channel_bits(keep: u16, r: u16) -> u16 {
    ((keep >> r) & 0x1111).wrapping_mul(0xF)
}

/// Lanes 0..8 and 8..16 of `x` (AVX-512 F has no 256-bit extract of
/// f32 lanes without DQ, so through the f64 one).
#[inline]
#[target_feature(enable = "avx512f")]
pub fn halves(x: __m512) -> (__m256, __m256) {
    (_mm512_castps512_ps256(x), _mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(x))))
}

/// Stores the first `out.len()` (at most sixteen) of a group's results
/// `rgba` into `out`, as [`super::wide8::store8`] (one masked store).
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
pub unsafe fn store16(out: &mut [u32], rgba: &[u32; 16]) {
    let n = out.len().min(16) as u32;
    let mask = ((1u32 << n) - 1) as u16;
    // SAFETY: only lanes below out.len() are written (the mask), and the
    // load reads the whole local array.
    unsafe { _mm512_mask_storeu_epi32(out.as_mut_ptr().cast(), mask, _mm512_loadu_si512(rgba.as_ptr().cast())) };
}

/// [`super::wide8::lambda8`] of pixels `k..k + 16` in one pass: the
/// same operations lane by lane, so the same LODs, or `None` where it
/// would return `None` for either half.
///
/// # Safety
/// The CPU must have AVX-512 F and BW.
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
pub unsafe fn lambda16(lod: &LodParams, size: Vec2, run: &Run, k: usize) -> Option<__m512> {
    let load = |c: &[f32; RUN_LEN]| c.get(k..k + 16).map(|s| unsafe { _mm512_loadu_ps(s.as_ptr()) });
    let dudx = _mm512_mul_ps(load(&run.dudx)?, _mm512_set1_ps(size.x));
    let dvdx = _mm512_mul_ps(load(&run.dvdx)?, _mm512_set1_ps(size.y));
    let dudy = _mm512_mul_ps(load(&run.dudy)?, _mm512_set1_ps(size.x));
    let dvdy = _mm512_mul_ps(load(&run.dvdy)?, _mm512_set1_ps(size.y));
    let total = _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(dudx, dudy), dvdx), dvdy);
    if _mm512_cmp_ps_mask::<_CMP_LT_OQ>(_mm512_abs_ps(total), _mm512_set1_ps(f32::INFINITY)) != 0xffff {
        return None;
    }
    let sq = |x: __m512, y: __m512| _mm512_add_ps(_mm512_mul_ps(x, x), _mm512_mul_ps(y, y));
    let rho2 = match lod.model {
        LodModel::Blur => _mm512_max_ps(sq(dudx, dvdx), sq(dudy, dvdy)),
        LodModel::Sharp => _mm512_min_ps(sq(dudx, dvdx), sq(dudy, dvdy)),
        LodModel::Lockheed => _mm512_max_ps(sq(dudx, dudy), sq(dvdx, dvdy)),
        // The f64 SVD stays scalar.
        LodModel::Exact => return None,
    };
    // SAFETY: this function runs with AVX-512 F and BW.
    let log = unsafe { log2_16(rho2) }?;
    let lambda = _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(0.5), log), _mm512_set1_ps(lod.bias));
    Some(_mm512_min_ps(_mm512_max_ps(lambda, _mm512_set1_ps(lod.min_lod)), _mm512_set1_ps(lod.max_lod)))
}

/// `wide8::log2_8` on sixteen lanes: `fast_log2` (two gathers from its
/// table), or `None` if a lane is zero, subnormal, infinite, NaN or
/// negative.
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
unsafe fn log2_16(x: __m512) -> Option<__m512> {
    let bits = _mm512_castps_si512(x);
    let exp = _mm512_srli_epi32::<23>(bits);
    let ok = _mm512_cmpgt_epi32_mask(exp, _mm512_setzero_si512()) & _mm512_cmpgt_epi32_mask(_mm512_set1_epi32(255), exp);
    if ok != 0xffff {
        return None;
    }
    let mant = _mm512_and_si512(bits, _mm512_set1_epi32(0x007f_ffff));
    let k = _mm512_srli_epi32::<{ 23 - LOG2_TABLE_BITS }>(mant);
    let frac = _mm512_mul_ps(
        _mm512_cvtepi32_ps(_mm512_and_si512(mant, _mm512_set1_epi32((1 << (23 - LOG2_TABLE_BITS)) - 1))),
        _mm512_set1_ps(1.0 / (1u32 << (23 - LOG2_TABLE_BITS)) as f32),
    );
    let e = _mm512_cvtepi32_ps(_mm512_sub_epi32(exp, _mm512_set1_epi32(127)));
    // Entry k is [base, step] at float offset 2k; every k is below the
    // table's length (eight mantissa bits).
    let table = LOG2_TABLE.as_ptr().cast::<f32>();
    let k2 = _mm512_slli_epi32::<1>(k);
    // SAFETY: both gathers read entries k of the table (see above).
    let (base, step) = unsafe { (_mm512_i32gather_ps::<4>(k2, table), _mm512_i32gather_ps::<4>(k2, table.add(1))) };
    Some(_mm512_add_ps(_mm512_add_ps(e, base), _mm512_mul_ps(step, frac)))
}

/// Weights in 1/32768 units of sixteen lanes (`weight_units`).
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
pub unsafe fn weight_units16(w: __m512) -> __m512i {
    let w = _mm512_mul_ps(w, _mm512_set1_ps(WEIGHT_ONE));
    _mm512_cvttps_epi32(_mm512_min_ps(_mm512_max_ps(w, _mm512_setzero_ps()), _mm512_set1_ps(32767.0)))
}

/// The nearest texels of `level` at sixteen coordinates in pixel order,
/// lane by lane [`nearest8`] (one gather). A wrap without a vector form is
/// two [`nearest8`] calls.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw")]
pub unsafe fn nearest16<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: __m512,
    v: __m512,
) -> __m512i {
    unsafe {
        if WU::MODE.is_none() || WV::MODE.is_none() {
            let ((ul, uh), (vl, vh)) = (halves(u), halves(v));
            let (lo, hi) = (nearest8(t, level, ul, vl), nearest8(t, level, uh, vh));
            return _mm512_inserti64x4::<1>(_mm512_castsi256_si512(lo), hi);
        }
        let (limit, neg_limit) = (_mm512_set1_ps(INDEX_LIMIT), _mm512_set1_ps(-INDEX_LIMIT));
        let index = |c: __m512, n: u32| {
            let tc = _mm512_mul_ps(c, _mm512_set1_ps(n as f32));
            _mm512_cvttps_epi32(_mm512_min_ps(_mm512_max_ps(_mm512_roundscale_ps::<0x09>(tc), neg_limit), limit))
        };
        let [ax, ay] = level.axes();
        let x = wrap_lanes::<WU>(index(u, level.width()), ax);
        let y = wrap_lanes::<WV>(index(v, level.height()), ay);
        let i = _mm512_add_epi32(_mm512_mullo_epi32(y, _mm512_set1_epi32(level.width() as i32)), x);
        // SAFETY: every lane is a wrapped y * width + wrapped x, inside the
        // level.
        _mm512_i32gather_epi32::<4>(i, level.texels().as_ptr().cast::<i32>())
    }
}

/// The body of [`bilinear16`] as an expression of `t`, `level`, `u` and
/// `v`, for loops that must not call it: `#[inline(always)]` cannot be
/// combined with `#[target_feature]`, and LLVM does not inline a body this
/// size, so each call would spill every live vector register around it
/// (all of them are caller-saved) and redo the level's setup.
macro_rules! bilinear16_expanded {
    ($t:expr, $level:expr, $u:expr, $v:expr) => {{
        let (t, level, u, v) = ($t, $level, $u, $v);
        if !vector_wraps(t) {
            let ((ul, uh), (vl, vh)) = (halves(u), halves(v));
            Hex::join(bilinear8(t, level, ul, vl), bilinear8(t, level, uh, vh))
        } else {
            let limit = _mm512_set1_ps(INDEX_LIMIT);
            let neg_limit = _mm512_set1_ps(-INDEX_LIMIT);
            let texel_coord = |c: __m512, n: u32| _mm512_sub_ps(_mm512_mul_ps(c, _mm512_set1_ps(n as f32)), _mm512_set1_ps(0.5));
            let (tu, tv) = (texel_coord(u, level.width()), texel_coord(v, level.height()));
            let inside = |tc: __m512| _mm512_cmp_ps_mask::<_CMP_LT_OQ>(_mm512_abs_ps(tc), limit);
            let axis = |tc: __m512| {
                let fl = _mm512_min_ps(_mm512_max_ps(_mm512_roundscale_ps::<0x09>(tc), neg_limit), limit);
                let i0 = _mm512_cvttps_epi32(fl);
                let cl = _mm512_min_ps(_mm512_max_ps(tc, neg_limit), limit);
                let w = _mm512_min_ps(
                    _mm512_max_ps(_mm512_sub_ps(cl, _mm512_cvtepi32_ps(i0)), _mm512_setzero_ps()),
                    _mm512_set1_ps(1.0),
                );
                (i0, weight_units16(w))
            };
            // Within +-2^30 (and not NaN) every clamp above is the identity:
            // floor(tc) is an integer in [-2^30, tc] (so its conversion back is
            // exact), tc - floor(tc) is exact and in [0, 1), and its weight,
            // below 32768, truncates as the clamped one does. The common case
            // skips the clamps.
            let inside_axis = |tc: __m512| {
                let fl = _mm512_roundscale_ps::<0x09>(tc);
                let w = _mm512_mul_ps(_mm512_sub_ps(tc, fl), _mm512_set1_ps(WEIGHT_ONE));
                (_mm512_cvttps_epi32(fl), _mm512_cvttps_epi32(w))
            };
            let ((i0, wx), (j0, wy)) =
                if inside(tu) & inside(tv) == 0xffff { (inside_axis(tu), inside_axis(tv)) } else { (axis(tu), axis(tv)) };
            let [ax, ay] = level.axes();
            let x0 = wrap_lanes::<WU>(i0, ax);
            let x1 = wrap_next::<WU>(x0, i0, ax);
            let w = _mm512_set1_epi32(level.width() as i32);
            let y0 = wrap_lanes::<WV>(j0, ay);
            let r0 = _mm512_mullo_epi32(y0, w);
            let r1 = _mm512_mullo_epi32(wrap_next::<WV>(y0, j0, ay), w);
            let (i00, i01) = (_mm512_add_epi32(r0, x0), _mm512_add_epi32(r1, x0));
            // Each footprint row as u64 texel pairs (left | right << 32) in
            // Hex's order: 128-bit lane b of the `a` rows holds pixels 4b and
            // 4b + 1, of the `b` rows pixels 4b + 2 and 4b + 3.
            let texels = level.texels().as_ptr();
            let (top, bottom) = if _mm512_cmpeq_epi32_mask(x1, _mm512_add_epi32(x0, _mm512_set1_epi32(1))) == 0xffff {
                // Both texels of each row are adjacent: one u64 gather per
                // eight pixels, as bilinear8. Every index is y * width + x0
                // with wrapped y and x0 + 1 = x1 < width (checked just above),
                // so both texels of each u64 are inside the level.
                let order = _mm512_setr_epi32(0, 1, 4, 5, 8, 9, 12, 13, 2, 3, 6, 7, 10, 11, 14, 15);
                let rows = |i: __m512i| {
                    let i = _mm512_permutexvar_epi32(order, i);
                    let gather = |i: __m256i| _mm512_i32gather_epi64::<4>(i, texels.cast::<i64>());
                    [gather(_mm512_castsi512_si256(i)), gather(_mm512_extracti64x4_epi64::<1>(i))]
                };
                (rows(i00), rows(i01))
            } else {
                // A row wraps between its texels: gather the four corners one
                // texel per lane (every index a wrapped y * width + wrapped x,
                // inside the level) and interleave left and right into pairs.
                let rows = |left: __m512i, right: __m512i| {
                    let gather = |i: __m512i| _mm512_i32gather_epi32::<4>(i, texels.cast::<i32>());
                    let (l, r) = (gather(left), gather(right));
                    [_mm512_unpacklo_epi32(l, r), _mm512_unpackhi_epi32(l, r)]
                };
                (rows(i00, _mm512_add_epi32(r0, x1)), rows(i01, _mm512_add_epi32(r1, x1)))
            };
            // A row of pixels (p, q) per lane as (left texels, right texels):
            // [p.t0 p.t1 q.t0 q.t1] -> ([p.t0 | q.t0], [p.t1 | q.t1]).
            let split = |g: __m512i| expand(_mm512_shuffle_epi32::<0b11_01_10_00>(g));
            let half = |h: usize| {
                let (tl, tr) = split(top[h]);
                let (bl, br) = split(bottom[h]);
                let (wxp, wyp) = (shuffle(wx, &PAIR[h]), shuffle(wy, &PAIR[h]));
                lerp16(lerp16(tl, tr, wxp), lerp16(bl, br, wxp), wyp)
            };
            Hex { a: half(0), b: half(1) }
        }
    }};
}

/// Whether both axes of `t` wrap in vector lanes (else [`bilinear16`]
/// takes two [`bilinear8`] calls).
#[inline(always)]
fn vector_wraps<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(_: &Texels<'_, WU, WV, D>) -> bool {
    WU::MODE.is_some() && WV::MODE.is_some()
}

/// The fixed-point bilinear filter of `level` at sixteen coordinates, lane
/// by lane [`bilinear8`]. A wrap without a vector form is two
/// [`bilinear8`] calls.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw")]
pub unsafe fn bilinear16<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: __m512,
    v: __m512,
) -> Hex {
    unsafe { bilinear16_expanded!(t, level, u, v) }
}

/// `steps` rounds of sixteen probes: round `i` filters the coordinates
/// `at(i)` in the levels `level` names and hands the result to
/// `add(i, ..)`. `level` is -1 for level 0 (magnified), else the first
/// level `l`, read alone when it is the last, else with `l + 1` and
/// lerped by `w` (1/32768 units per lane), as `GroupLevels::linear_mip`
/// gives them. The filters are expanded in the loop, not called
/// ([`bilinear16_expanded`]), so the caller's sums stay in registers.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw")]
pub unsafe fn probe_rounds16<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    level: i32,
    w: __m512i,
    steps: u32,
    mut at: impl FnMut(i32) -> (__m512, __m512),
    mut add: impl FnMut(i32, Hex),
) {
    unsafe {
        for i in 0..steps as i32 {
            let (u, v) = at(i);
            let h = if level < 0 {
                bilinear16_expanded!(t, t.level(0), u, v)
            } else if level as usize >= t.last_level() {
                bilinear16_expanded!(t, t.level(level as usize), u, v)
            } else {
                let l = level as usize;
                let a = bilinear16_expanded!(t, t.level(l), u, v);
                a.lerp(bilinear16_expanded!(t, t.level(l + 1), u, v), w)
            };
            add(i, h);
        }
    }
}

/// [`WrapAxis::wrap`] on sixteen lanes, for the modes with a vector form
/// (the caller handles `MODE == None`).
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
pub(super) unsafe fn wrap_lanes<W: WrapAxis>(i: __m512i, a: &AxisSize) -> __m512i {
    let n = a.len() as i32;
    let pot = a.len().is_power_of_two();
    let mirror = |m: __m512i| _mm512_min_epi32(m, _mm512_sub_epi32(_mm512_set1_epi32(2 * n - 1), m));
    unsafe {
        match W::MODE {
            Some(WrapMode::Repeat) if pot => _mm512_and_si512(i, _mm512_set1_epi32(n - 1)),
            Some(WrapMode::Mirror) if pot => mirror(_mm512_and_si512(i, _mm512_set1_epi32(2 * n - 1))),
            Some(WrapMode::Repeat) => rem_lanes(i, n, a.inverse(false)),
            Some(WrapMode::Mirror) => mirror(rem_lanes(i, 2 * n, a.inverse(true))),
            // Clamp (MODE None never gets here: bilinear16 splits first).
            Some(WrapMode::Clamp) | None => _mm512_min_epi32(_mm512_max_epi32(i, _mm512_setzero_si512()), _mm512_set1_epi32(n - 1)),
        }
    }
}

/// The wrapped `i + 1` given `x = wrap(i)`, as `wide8::wrap_next`.
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
pub(super) unsafe fn wrap_next<W: WrapAxis>(x: __m512i, i: __m512i, a: &AxisSize) -> __m512i {
    let one = _mm512_set1_epi32(1);
    if W::MODE == Some(WrapMode::Repeat) && !a.len().is_power_of_two() {
        let next = _mm512_add_epi32(x, one);
        return _mm512_maskz_mov_epi32(_mm512_cmpneq_epi32_mask(next, _mm512_set1_epi32(a.len() as i32)), next);
    }
    unsafe { wrap_lanes::<W>(_mm512_add_epi32(i, one), a) }
}

/// `i mod d` of sixteen lanes, as `wide8::rem_lanes` (f64 floor and one
/// correction step; exact).
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
unsafe fn rem_lanes(i: __m512i, d: i32, inv: f64) -> __m512i {
    let (dd, inv) = (_mm512_set1_pd(f64::from(d)), _mm512_set1_pd(inv));
    let half = |x: __m512d| {
        let q = _mm512_roundscale_pd::<0x09>(_mm512_mul_pd(x, inv));
        _mm512_cvttpd_epi32(_mm512_sub_pd(x, _mm512_mul_pd(q, dd)))
    };
    let lo = half(_mm512_cvtepi32_pd(_mm512_castsi512_si256(i)));
    let hi = half(_mm512_cvtepi32_pd(_mm512_extracti64x4_epi64::<1>(i)));
    let r = _mm512_inserti64x4::<1>(_mm512_castsi256_si512(lo), hi);
    let over = _mm512_cmpgt_epi32_mask(r, _mm512_set1_epi32(d - 1));
    _mm512_mask_sub_epi32(r, over, r, _mm512_set1_epi32(d))
}
