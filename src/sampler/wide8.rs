//! Eight pixels at a time with AVX2, chosen at run time
//! ([`avx2_available`]): the eight-lane forms of [`super::wide`]'s
//! [`lambda4`](super::wide::lambda4), [`nearest4`](super::wide::nearest4),
//! [`bilinear4`](super::wide::bilinear4) and [`Quad`](super::wide::Quad).
//!
//! Every lane does the operations of the four-lane form (and so of the
//! scalar fixed-point path) in the same order, so a group's result is
//! bit-identical; tests/fast_path.rs checks it with each path forced
//! ([`super::set_wide_path`]). The layout follows AVX2's two 128-bit
//! halves: pixel `k` and pixel `k + 4` share a register, one per half, so
//! each in-half shuffle of the four-lane code works unchanged on the
//! eight-lane weights, and the final pack puts the pixels back in order.
//!
//! Safety: every function here is `unsafe` and may only be called from
//! code compiled with AVX2 enabled (a `#[target_feature(enable = "avx2")]`
//! root entered after [`avx2_available`] returned true). They are
//! `#[inline(always)]` so that they, and the intrinsics in them, are
//! compiled into that root.

use super::LodParams;
use super::fixed::BYTE_SHIFT;
use super::lod::{LOG2_TABLE, LOG2_TABLE_BITS};
use super::mode::{LodModel, WrapMode};
use super::run::{RUN_LEN, Run};
use super::texels::Texels;
use super::wrap::{AxisSize, INDEX_LIMIT, WrapAxis};
use crate::texture::{Level, TexelDecode};
use glam::Vec2;
use std::arch::x86_64::*;

/// Eight f32 lanes.
pub type Lanes8 = [f32; 8];

/// Eight pixels' fixed-point values: `a` holds pixels 0, 1 (low half) and
/// 4, 5 (high half), `b` pixels 2, 3 and 6, 7, each pixel as RGBA in four
/// i16 lanes (the four-lane `Quad`'s `lo` and `hi`, two groups at once).
#[derive(Clone, Copy)]
pub struct Oct {
    a: __m256i,
    b: __m256i,
}

/// The four-lane `pshufb` masks (`wide::SPLAT`, `wide::PAIR`) in both
/// 128-bit halves: `vpshufb` shuffles within each half, so the same bytes
/// broadcast i32 lane `k` of each half, or pair its lanes (0, 1) / (2, 3).
const SPLAT: [[i8; 32]; 4] = [
    both_halves(super::wide::SPLAT[0]),
    both_halves(super::wide::SPLAT[1]),
    both_halves(super::wide::SPLAT[2]),
    both_halves(super::wide::SPLAT[3]),
];
const PAIR: [[i8; 32]; 2] = [both_halves(super::wide::PAIR[0]), both_halves(super::wide::PAIR[1])];

/// A 16-byte mask repeated in both halves of a 32-byte one.
pub(super) const fn both_halves(m: [i8; 16]) -> [i8; 32] {
    let mut out = [0i8; 32];
    let mut b = 0;
    while b < 32 {
        out[b] = m[b % 16];
        b += 1;
    }
    out
}

#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn shuffle(w: __m256i, mask: &[i8; 32]) -> __m256i {
    unsafe { _mm256_shuffle_epi8(w, _mm256_loadu_si256(mask.as_ptr().cast())) }
}

/// `a + mulhrs(b - a, w)` on 16 i16 lanes.
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn lerp16(a: __m256i, b: __m256i, w: __m256i) -> __m256i {
    _mm256_add_epi16(a, _mm256_mulhrs_epi16(_mm256_sub_epi16(b, a), w))
}

/// Eight RGBA8 texels `[t0, t1, t2, t3 | t4, t5, t6, t7]` as 15-bit lanes:
/// `([t0 | t1 || t4 | t5], [t2 | t3 || t6 | t7])`.
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn expand(t: __m256i) -> (__m256i, __m256i) {
    let z = _mm256_setzero_si256();
    (_mm256_slli_epi16(_mm256_unpacklo_epi8(t, z), BYTE_SHIFT), _mm256_slli_epi16(_mm256_unpackhi_epi8(t, z), BYTE_SHIFT))
}

/// The eight lanes in the order of [`Oct`]'s halves: pixels 0..3 stay in
/// the low half and 4..7 in the high half, which is already the order of
/// a plain eight-lane vector.
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn load8(c: &[f32; RUN_LEN], k: usize) -> __m256 {
    unsafe { _mm256_loadu_ps(eight(c, k).as_ptr()) }
}

/// Eight consecutive values of `c` from `k` (`k + 8 <= RUN_LEN`).
#[inline(always)]
fn eight(c: &[f32; RUN_LEN], k: usize) -> Lanes8 {
    match c.get(k..k + 8) {
        Some(s) => std::array::from_fn(|i| s[i]),
        None => [0.0; 8],
    }
}

impl Oct {
    /// The two registers `[a, b]` (the sixteen-lane path joins two Octs).
    #[inline(always)]
    pub(super) fn halves(self) -> [__m256i; 2] {
        [self.a, self.b]
    }

    /// Stored texels as the eight pixels' values (nearest filtering).
    #[inline]
    #[target_feature(enable = "avx2")]
    pub unsafe fn from_texels(t: __m256i) -> Self {
        // [t0 t1 t2 t3 | t4 t5 t6 t7] -> a = [t0 t1 | t4 t5], b = [t2 t3 | t6 t7].
        let (a, b) = unsafe { expand(t) };
        Self { a, b }
    }

    /// Pixel `k`: `self + (other - self) * w[k]`, weights in 1/32768 units
    /// in the eight i32 lanes of `w`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub unsafe fn lerp(self, other: Self, w: __m256i) -> Self {
        unsafe {
            Self {
                a: lerp16(self.a, other.a, shuffle(w, &PAIR[0])),
                b: lerp16(self.b, other.b, shuffle(w, &PAIR[1])),
            }
        }
    }

    /// The eight pixels rounded to RGBA8, in pixel order.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub unsafe fn to_rgba8(self) -> [u32; 8] {
        unsafe {
            let r = _mm256_set1_epi16(1 << (BYTE_SHIFT - 1));
            let a = _mm256_srai_epi16(_mm256_add_epi16(self.a, r), BYTE_SHIFT);
            let b = _mm256_srai_epi16(_mm256_add_epi16(self.b, r), BYTE_SHIFT);
            // Per half: [a (2 px), b (2 px)] = pixels 0..3 | 4..7.
            std::mem::transmute::<__m256i, [u32; 8]>(_mm256_packus_epi16(a, b))
        }
    }
}

impl Oct {
    /// `acc` plus the first `used` pixels (anisotropic probes); the others
    /// are masked out. Lanes are non-negative 15-bit values, widened to i32
    /// before any sum, so the order of the additions does not matter.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub unsafe fn add_to(self, acc: super::fixed::Accum, used: u32) -> super::fixed::Accum {
        // Pixel index of each i16 lane: a = [0, 1 | 4, 5], b = [2, 3 | 6, 7].
        let index = |p: [i16; 4]| {
            _mm256_setr_epi16(
                p[0], p[0], p[0], p[0], p[1], p[1], p[1], p[1], p[2], p[2], p[2], p[2], p[3], p[3], p[3], p[3],
            )
        };
        let used = _mm256_set1_epi16(used.min(8) as i16);
        let keep = |v: __m256i, p: [i16; 4]| _mm256_and_si256(v, _mm256_cmpgt_epi16(used, index(p)));
        let (a, b) = (keep(self.a, [0, 1, 4, 5]), keep(self.b, [2, 3, 6, 7]));
        let z = _mm256_setzero_si256();
        let sum = _mm256_add_epi32(
            _mm256_add_epi32(_mm256_unpacklo_epi16(a, z), _mm256_unpackhi_epi16(a, z)),
            _mm256_add_epi32(_mm256_unpacklo_epi16(b, z), _mm256_unpackhi_epi16(b, z)),
        );
        let halves = _mm_add_epi32(_mm256_castsi256_si128(sum), _mm256_extracti128_si256::<1>(sum));
        super::fixed::Accum(_mm_add_epi32(acc.0, halves))
    }
}

/// Weights in 1/32768 units of eight lanes (`weight_units`).
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn weight_units8(w: __m256) -> __m256i {
    let w = _mm256_mul_ps(w, _mm256_set1_ps(super::fixed::WEIGHT_ONE));
    _mm256_cvttps_epi32(_mm256_min_ps(_mm256_max_ps(w, _mm256_setzero_ps()), _mm256_set1_ps(32767.0)))
}

/// The stored texels GL NEAREST picks on `level` for eight coordinates.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn nearest8<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: __m256,
    v: __m256,
) -> __m256i {
    unsafe {
        let (limit, neg_limit) = (_mm256_set1_ps(INDEX_LIMIT), _mm256_set1_ps(-INDEX_LIMIT));
        let index = |c: __m256, n: u32| {
            let tc = _mm256_mul_ps(c, _mm256_set1_ps(n as f32));
            _mm256_cvttps_epi32(_mm256_min_ps(_mm256_max_ps(_mm256_floor_ps(tc), neg_limit), limit))
        };
        let [ax, ay] = level.axes();
        let x = wrap_lanes(&t.wrap_u, index(u, level.width()), ax);
        let y = wrap_lanes(&t.wrap_v, index(v, level.height()), ay);
        let i = to_u32(_mm256_add_epi32(_mm256_mullo_epi32(y, _mm256_set1_epi32(level.width() as i32)), x));
        let t = i.map(|i| level.texel_at(i) as i32);
        _mm256_loadu_si256(t.as_ptr().cast())
    }
}

/// The fixed-point bilinear filter of `level` at eight coordinates, lane
/// by lane [`bilinear4`](super::wide::bilinear4).
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn bilinear8<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: __m256,
    v: __m256,
) -> Oct {
    unsafe {
        let limit = _mm256_set1_ps(INDEX_LIMIT);
        let neg_limit = _mm256_set1_ps(-INDEX_LIMIT);
        let texel_coord = |c: __m256, n: u32| _mm256_sub_ps(_mm256_mul_ps(c, _mm256_set1_ps(n as f32)), _mm256_set1_ps(0.5));
        let (tu, tv) = (texel_coord(u, level.width()), texel_coord(v, level.height()));
        let axis = |tc: __m256| {
            let fl = _mm256_min_ps(_mm256_max_ps(_mm256_floor_ps(tc), neg_limit), limit);
            let i0 = _mm256_cvttps_epi32(fl);
            let cl = _mm256_min_ps(_mm256_max_ps(tc, neg_limit), limit);
            let w = _mm256_min_ps(
                _mm256_max_ps(_mm256_sub_ps(cl, _mm256_cvtepi32_ps(i0)), _mm256_setzero_ps()),
                _mm256_set1_ps(1.0),
            );
            (i0, weight_units8(w))
        };
        // Within +-2^30 (and not NaN) every clamp above is the identity
        // (see bilinear16): the common case skips them.
        let inside = |tc: __m256| {
            let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), tc);
            _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(abs, limit))
        };
        let inside_axis = |tc: __m256| {
            let fl = _mm256_floor_ps(tc);
            let w = _mm256_mul_ps(_mm256_sub_ps(tc, fl), _mm256_set1_ps(super::fixed::WEIGHT_ONE));
            (_mm256_cvttps_epi32(fl), _mm256_cvttps_epi32(w))
        };
        let ((i0, wx), (j0, wy)) =
            if inside(tu) & inside(tv) == 0xff { (inside_axis(tu), inside_axis(tv)) } else { (axis(tu), axis(tv)) };
        let [ax, ay] = level.axes();
        let one = _mm256_set1_epi32(1);
        let x0 = wrap_lanes(&t.wrap_u, i0, ax);
        let x1 = wrap_next(&t.wrap_u, x0, i0, ax);
        let w = _mm256_set1_epi32(level.width() as i32);
        let y0 = wrap_lanes(&t.wrap_v, j0, ay);
        let r0 = _mm256_mullo_epi32(y0, w);
        let r1 = _mm256_mullo_epi32(wrap_next(&t.wrap_v, y0, j0, ay), w);
        let (i00, i01) = (_mm256_add_epi32(r0, x0), _mm256_add_epi32(r1, x0));
        let adjacent = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(x1, _mm256_add_epi32(x0, one)))) == 0xff;
        if adjacent {
            // Each footprint row is two adjacent texels: gather them as
            // u64s, four pixels per gather, in Oct's order (pixels 0, 1, 4, 5
            // and 2, 3, 6, 7), so no per-pixel shuffling is needed.
            let order = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
            let (top, bottom) = (_mm256_permutevar8x32_epi32(i00, order), _mm256_permutevar8x32_epi32(i01, order));
            let base = level.texels().as_ptr().cast::<i64>();
            // Every index is y * width + x0 with wrapped y and x0 + 1 = x1 <
            // width (checked above), so both texels of each u64 are inside
            // the level (as for Level::texel_pair_at): the gather is in bounds.
            let gather = |i: __m128i| _mm256_i32gather_epi64::<4>(base, i);
            // A row of pixels (p, q || r, s) as (left texels, right texels):
            // [t0 t1 (p), t0 t1 (q) || ...] -> [p.t0, q.t0, p.t1, q.t1 || ...].
            let split = |g: __m256i| expand(_mm256_shuffle_epi32::<0b11_01_10_00>(g));
            let half = |idx_top: __m256i, idx_bottom: __m256i, hi: bool, p: usize| {
                let pick = |v: __m256i| if hi { _mm256_extracti128_si256::<1>(v) } else { _mm256_castsi256_si128(v) };
                let (tl, tr) = split(gather(pick(idx_top)));
                let (bl, br) = split(gather(pick(idx_bottom)));
                let (wxp, wyp) = (shuffle(wx, &PAIR[p]), shuffle(wy, &PAIR[p]));
                lerp16(lerp16(tl, tr, wxp), lerp16(bl, br, wxp), wyp)
            };
            return Oct { a: half(top, bottom, false, 0), b: half(top, bottom, true, 1) };
        }
        let (i00, i01) = (to_u32(i00), to_u32(i01));
        let (i10, i11) = (to_u32(_mm256_add_epi32(r0, x1)), to_u32(_mm256_add_epi32(r1, x1)));
        // Pixel k's texels [t00, t01, t10, t11], as in bilinear4.
        let texels: [__m128i; 8] = std::array::from_fn(|k| {
            _mm_setr_epi32(
                level.texel_at(i00[k]) as i32,
                level.texel_at(i01[k]) as i32,
                level.texel_at(i10[k]) as i32,
                level.texel_at(i11[k]) as i32,
            )
        });
        // Pixels k and k + 4 in one register: [top | bottom] of each.
        let rows = |k: usize| {
            let (left, right) = expand(_mm256_set_m128i(texels[k + 4], texels[k]));
            lerp16(left, right, shuffle(wx, &SPLAT[k]))
        };
        let vertical = |a: __m256i, b: __m256i, p: usize| {
            lerp16(_mm256_unpacklo_epi64(a, b), _mm256_unpackhi_epi64(a, b), shuffle(wy, &PAIR[p]))
        };
        Oct { a: vertical(rows(0), rows(1), 0), b: vertical(rows(2), rows(3), 1) }
    }
}

/// [`WrapAxis::wrap`] on eight lanes, as the four-lane `wrap_lanes`.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn wrap_lanes<W: WrapAxis>(w: &W, i: __m256i, a: &AxisSize) -> __m256i {
    let n = a.len() as i32;
    let pot = a.len().is_power_of_two();
    unsafe {
        match W::MODE {
            Some(WrapMode::Repeat) if pot => _mm256_and_si256(i, _mm256_set1_epi32(n - 1)),
            Some(WrapMode::Mirror) if pot => {
                let top = _mm256_set1_epi32(2 * n - 1);
                let m = _mm256_and_si256(i, top);
                _mm256_min_epi32(m, _mm256_sub_epi32(top, m))
            }
            Some(WrapMode::Clamp) => {
                _mm256_min_epi32(_mm256_max_epi32(i, _mm256_setzero_si256()), _mm256_set1_epi32(n - 1))
            }
            Some(WrapMode::Repeat) => rem_lanes(i, n, a.inverse(false)),
            Some(WrapMode::Mirror) => {
                let top = _mm256_set1_epi32(2 * n - 1);
                let m = rem_lanes(i, 2 * n, a.inverse(true));
                _mm256_min_epi32(m, _mm256_sub_epi32(top, m))
            }
            _ => {
                let l = to_i32(i);
                let (lo, hi) = (w.wrap4([l[0], l[1], l[2], l[3]], a), w.wrap4([l[4], l[5], l[6], l[7]], a));
                let r = [lo[0], lo[1], lo[2], lo[3], hi[0], hi[1], hi[2], hi[3]];
                _mm256_loadu_si256(r.as_ptr().cast())
            }
        }
    }
}

/// The wrapped `i + 1` given `x = wrap(i)`, as the four-lane `wrap_next`.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn wrap_next<W: WrapAxis>(w: &W, x: __m256i, i: __m256i, a: &AxisSize) -> __m256i {
    if W::MODE == Some(WrapMode::Repeat) && !a.len().is_power_of_two() {
        let next = _mm256_add_epi32(x, _mm256_set1_epi32(1));
        return _mm256_andnot_si256(_mm256_cmpeq_epi32(next, _mm256_set1_epi32(a.len() as i32)), next);
    }
    unsafe { wrap_lanes(w, _mm256_add_epi32(i, _mm256_set1_epi32(1)), a) }
}

/// `i mod d` of eight lanes, as the four-lane `rem_lanes` (f64 floor and
/// one correction step; exact).
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn rem_lanes(i: __m256i, d: i32, inv: f64) -> __m256i {
    let (dd, inv) = (_mm256_set1_pd(f64::from(d)), _mm256_set1_pd(inv));
    let half = |x: __m256d| {
        _mm256_cvttpd_epi32(_mm256_sub_pd(x, _mm256_mul_pd(_mm256_floor_pd(_mm256_mul_pd(x, inv)), dd)))
    };
    let lo = half(_mm256_cvtepi32_pd(_mm256_castsi256_si128(i)));
    let hi = half(_mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(i)));
    let r = _mm256_set_m128i(hi, lo);
    let over = _mm256_cmpgt_epi32(r, _mm256_set1_epi32(d - 1));
    _mm256_sub_epi32(r, _mm256_and_si256(over, _mm256_set1_epi32(d)))
}

#[inline(always)]
fn to_u32(v: __m256i) -> [u32; 8] {
    // SAFETY: same size; every bit pattern is valid.
    unsafe { std::mem::transmute::<__m256i, [u32; 8]>(v) }
}

#[inline(always)]
fn to_i32(v: __m256i) -> [i32; 8] {
    // SAFETY: same size; every bit pattern is valid.
    unsafe { std::mem::transmute::<__m256i, [i32; 8]>(v) }
}

/// The clamped LOD of eight pixels from `k`, or `None` when a lane needs a
/// special case (as [`lambda4`](super::wide::lambda4)).
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn lambda8(lod: &LodParams, size: Vec2, run: &Run, k: usize) -> Option<__m256> {
    unsafe {
        let dudx = _mm256_mul_ps(load8(&run.dudx, k), _mm256_set1_ps(size.x));
        let dvdx = _mm256_mul_ps(load8(&run.dvdx, k), _mm256_set1_ps(size.y));
        let dudy = _mm256_mul_ps(load8(&run.dudy, k), _mm256_set1_ps(size.x));
        let dvdy = _mm256_mul_ps(load8(&run.dvdy, k), _mm256_set1_ps(size.y));
        let total = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(dudx, dudy), dvdx), dvdy);
        let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), total);
        let finite = _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(f32::INFINITY));
        if _mm256_movemask_ps(finite) != 0xff {
            return None;
        }
        let sq = |x: __m256, y: __m256| _mm256_add_ps(_mm256_mul_ps(x, x), _mm256_mul_ps(y, y));
        let rho2 = match lod.model {
            LodModel::Blur => _mm256_max_ps(sq(dudx, dvdx), sq(dudy, dvdy)),
            LodModel::Sharp => _mm256_min_ps(sq(dudx, dvdx), sq(dudy, dvdy)),
            LodModel::Lockheed => _mm256_max_ps(sq(dudx, dudy), sq(dvdx, dvdy)),
            // The f64 SVD stays scalar.
            LodModel::Exact => return None,
        };
        let log = log2_8(rho2)?;
        let lambda = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(0.5), log), _mm256_set1_ps(lod.bias));
        Some(_mm256_min_ps(_mm256_max_ps(lambda, _mm256_set1_ps(lod.min_lod)), _mm256_set1_ps(lod.max_lod)))
    }
}

/// `fast_log2` on eight lanes (two gathers from the table), or `None` if a
/// lane is zero, subnormal, infinite, NaN or negative.
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn log2_8(x: __m256) -> Option<__m256> {
    unsafe {
        let bits = _mm256_castps_si256(x);
        let exp = _mm256_srli_epi32(bits, 23);
        let ok = _mm256_and_si256(
            _mm256_cmpgt_epi32(exp, _mm256_setzero_si256()),
            _mm256_cmpgt_epi32(_mm256_set1_epi32(255), exp),
        );
        if _mm256_movemask_ps(_mm256_castsi256_ps(ok)) != 0xff {
            return None;
        }
        let mant = _mm256_and_si256(bits, _mm256_set1_epi32(0x007f_ffff));
        let k = _mm256_srli_epi32(mant, 23 - LOG2_TABLE_BITS as i32);
        let frac = _mm256_mul_ps(
            _mm256_cvtepi32_ps(_mm256_and_si256(mant, _mm256_set1_epi32((1 << (23 - LOG2_TABLE_BITS)) - 1))),
            _mm256_set1_ps(1.0 / (1u32 << (23 - LOG2_TABLE_BITS)) as f32),
        );
        let e = _mm256_cvtepi32_ps(_mm256_sub_epi32(exp, _mm256_set1_epi32(127)));
        // Entry k is [base, step] at float offset 2k.
        let table = LOG2_TABLE.as_ptr().cast::<f32>();
        let k2 = _mm256_slli_epi32(k, 1);
        let base = _mm256_i32gather_ps::<4>(table, k2);
        let step = _mm256_i32gather_ps::<4>(table.add(1), k2);
        Some(_mm256_add_ps(_mm256_add_ps(e, base), _mm256_mul_ps(step, frac)))
    }
}

/// The run's `u` and `v` of pixels `k..k + 8`.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn uv8(run: &Run, k: usize) -> (__m256, __m256) {
    unsafe { (load8(&run.u, k), load8(&run.v, k)) }
}

/// Eight lanes as an array.
#[inline(always)]
pub fn lanes(v: __m256) -> Lanes8 {
    // SAFETY: same size; every bit pattern is valid.
    unsafe { std::mem::transmute::<__m256, Lanes8>(v) }
}

/// Stores the first `out.len()` (at most eight) of a group's results
/// `rgba` into `out`, the rest of the run from the group's first pixel: a
/// masked store, so the last partial group costs what a whole one does (a
/// copy of a variable length would be a memmove call).
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn store8(out: &mut [u32], rgba: &[u32; 8]) {
    let n = out.len().min(8) as i32;
    let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let mask = _mm256_cmpgt_epi32(_mm256_set1_epi32(n), lanes);
    // SAFETY: only lanes below out.len() are written (the mask), and the
    // load reads the whole local array.
    unsafe {
        let v = _mm256_loadu_si256(rgba.as_ptr().cast());
        _mm256_maskstore_epi32(out.as_mut_ptr().cast(), mask, v);
    }
}

/// Level 0 of the run's eight-pixel groups into `out`, bilinear when
/// `LINEAR` (else the nearest texels themselves); returns where the groups
/// end (the caller does the rest four-wide). Whole groups only: for these
/// cheap filters a last partial group over the padding costs more than
/// the four-wide and single tail it replaces.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn level0_run<const LINEAR: bool, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    run: &Run,
    out: &mut [u32],
) -> usize {
    let n = run.len().min(out.len());
    let end = n / 8 * 8;
    for (g, o) in out[..end].chunks_exact_mut(8).enumerate() {
        unsafe {
            let (u, v) = uv8(run, 8 * g);
            if LINEAR {
                o.copy_from_slice(&bilinear8(t, t.level(0), u, v).to_rgba8());
            } else {
                _mm256_storeu_si256(o.as_mut_ptr().cast(), nearest8(t, t.level(0), u, v));
            }
        }
    }
    end
}
