//! Four pixels (or four anisotropic probes) at a time with SSE4.1, chosen
//! at run time: every function is compiled with SSE4.1
//! (`#[target_feature]`, so its closures are too, and it inlines into the
//! SSE4.1 and AVX2 roots), and the entries take the [`Sse41`] token that
//! proves the CPU has it, which is what callers outside such a function
//! cite for the `unsafe` call. The clamped LOD of four pixels
//! ([`lambda4`]), their nearest texels ([`nearest4`]) and bilinear
//! footprints ([`bilinear4`]) on one level, and [`Quad`], four pixels'
//! fixed-point values two per register for the remaining lerps.
//!
//! Every step is the lane-wise form of the scalar fixed-point path
//! ([`Texels::bilinear_in::<FixedArith>`](super::Texels::bilinear_in) and
//! friends: the same f32 operations in the same order, `floor` as
//! `roundps`, NaN handled by `maxps`/`minps` exactly as the scalar
//! `max`/`min` chain handles it), so a group's result is bit-identical to
//! four scalar calls; tests/fast_path.rs checks that over every mode, wrap
//! pair, LOD model and extreme input. What SIMD buys is the arithmetic:
//! LOD, scaling, floors, clamps, weights, wraps and row offsets for four
//! pixels in one instruction each, as llvmpipe's lp_bld_sample_aos.c does
//! eight at a time. The texel loads stay scalar (SSE has no gather).

use super::LodParams;
use super::fixed::{Accum, BYTE_SHIFT};
use super::lod::{LOG2_TABLE, LOG2_TABLE_BITS};
use super::run::{RUN_LEN, Run};
use super::texels::Texels;
use super::mode::{LodModel, WrapMode};
use super::wrap::{AxisSize, INDEX_LIMIT, WrapAxis};
use crate::simd::Sse41;
use crate::texture::{Level, TexelDecode};
use glam::Vec2;
use std::arch::x86_64::*;

/// Four f32 lanes.
pub type Lanes = [f32; 4];

/// The stored texels GL NEAREST picks on `level` for the four coordinates
/// (the lane-wise [`Texels::nearest_texel`]).
#[inline]
#[target_feature(enable = "sse4.1")]
pub fn nearest4<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    _: Sse41,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: Lanes,
    v: Lanes,
) -> [u32; 4] {
    // SAFETY: as in bilinear4.
    unsafe {
        let (limit, neg_limit) = (_mm_set1_ps(INDEX_LIMIT), _mm_set1_ps(-INDEX_LIMIT));
        // floor_index(c * n): floor, max/min against the limits, convert.
        let index = |c: Lanes, n: u32| {
            let tc = _mm_mul_ps(_mm_loadu_ps(c.as_ptr()), _mm_set1_ps(n as f32));
            _mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(_mm_floor_ps(tc), neg_limit), limit))
        };
        let [ax, ay] = level.axes();
        let x = wrap_lanes(&t.wrap_u, index(u, level.width()), ax);
        let y = wrap_lanes(&t.wrap_v, index(v, level.height()), ay);
        let i = to_u32(_mm_add_epi32(_mm_mullo_epi32(y, _mm_set1_epi32(level.width() as i32)), x));
        i.map(|i| level.texel_at(i))
    }
}

/// Four pixels' fixed-point values: pixels 0 and 1 in `lo` (as a
/// `TexelPair`'s low and high texel), 2 and 3 in `hi`. Operating on two
/// pixels per register halves the lerps of the vertical and the mip-level
/// blend against the one-pixel form; every lane still sees exactly the
/// scalar `TexelPair::lerp` arithmetic.
#[derive(Clone, Copy)]
pub struct Quad {
    lo: __m128i,
    hi: __m128i,
}

/// `pshufb` masks broadcasting the low 16 bits of i32 lane `k` to all eight
/// i16 lanes, and pairing lanes (0, 1) or (2, 3) as (low texel, high texel).
pub(super) const SPLAT: [[i8; 16]; 4] = {
    let mut m = [[0i8; 16]; 4];
    let mut k = 0;
    while k < 4 {
        let mut b = 0;
        while b < 16 {
            m[k][b] = (4 * k + b % 2) as i8;
            b += 1;
        }
        k += 1;
    }
    m
};
pub(super) const PAIR: [[i8; 16]; 2] = {
    let mut m = [[0i8; 16]; 2];
    let mut p = 0;
    while p < 2 {
        let mut b = 0;
        while b < 16 {
            let lane = 2 * p + b / 8;
            m[p][b] = (4 * lane + b % 2) as i8;
            b += 1;
        }
        p += 1;
    }
    m
};

#[inline]
#[target_feature(enable = "sse4.1")]
fn shuffle(w: __m128i, mask: &[i8; 16]) -> __m128i {
    // SAFETY: the load reads the 16 bytes of `mask`.
    unsafe { _mm_shuffle_epi8(w, _mm_loadu_si128(mask.as_ptr().cast())) }
}

/// `a + mulhrs(b - a, w)`, `TexelPair::lerp`'s lanes.
#[inline]
#[target_feature(enable = "sse4.1")]
fn lerp16(a: __m128i, b: __m128i, w: __m128i) -> __m128i {
    _mm_add_epi16(a, _mm_mulhrs_epi16(_mm_sub_epi16(b, a), w))
}

/// Four RGBA8 texels `[t0, t1, t2, t3]` as 15-bit lanes: `([t0 | t1], [t2 | t3])`.
#[inline]
#[target_feature(enable = "sse4.1")]
fn expand(t: __m128i) -> (__m128i, __m128i) {
    let z = _mm_setzero_si128();
    (_mm_slli_epi16(_mm_unpacklo_epi8(t, z), BYTE_SHIFT), _mm_slli_epi16(_mm_unpackhi_epi8(t, z), BYTE_SHIFT))
}

impl Quad {
    /// Stored texels as the four pixels' values (nearest filtering).
    #[inline]
    #[target_feature(enable = "sse4.1")]
    pub fn from_texels(t: [u32; 4]) -> Self {
        // SAFETY: value operations.
        let (lo, hi) = expand(unsafe { _mm_loadu_si128(t.as_ptr().cast()) });
        Self { lo, hi }
    }

    /// Pixel `k`: `self + (other - self) * w[k]` with weights in 1/32768
    /// units in the i32 lanes of `w`.
    #[inline]
    #[target_feature(enable = "sse4.1")]
    pub fn lerp(self, other: Self, w: __m128i) -> Self {
        Self { lo: lerp16(self.lo, other.lo, shuffle(w, &PAIR[0])), hi: lerp16(self.hi, other.hi, shuffle(w, &PAIR[1])) }
    }

    /// The four pixels rounded to RGBA8, as `TexelPair::low_to_rgba8`.
    #[inline]
    #[target_feature(enable = "sse4.1")]
    pub fn to_rgba8(self) -> [u32; 4] {
        // SAFETY: value operations.
        unsafe {
            let r = _mm_set1_epi16(1 << (BYTE_SHIFT - 1));
            let lo = _mm_srai_epi16(_mm_add_epi16(self.lo, r), BYTE_SHIFT);
            let hi = _mm_srai_epi16(_mm_add_epi16(self.hi, r), BYTE_SHIFT);
            std::mem::transmute::<__m128i, [u32; 4]>(_mm_packus_epi16(lo, hi))
        }
    }

    /// `acc` plus the first `used` pixels (anisotropic probes).
    #[inline]
    #[target_feature(enable = "sse4.1")]
    pub fn add_to(self, acc: Accum, used: u32) -> Accum {
        let z = _mm_setzero_si128();
        let parts = [
            _mm_unpacklo_epi16(self.lo, z),
            _mm_unpackhi_epi16(self.lo, z),
            _mm_unpacklo_epi16(self.hi, z),
            _mm_unpackhi_epi16(self.hi, z),
        ];
        let mut a = acc.0;
        for p in &parts[..used.min(4) as usize] {
            a = _mm_add_epi32(a, *p);
        }
        Accum(a)
    }
}

/// [`weight_units`](super::fixed::weight_units) of four lanes.
#[inline]
#[target_feature(enable = "sse4.1")]
pub fn weight_units4(_: Sse41, w: Lanes) -> __m128i {
    // SAFETY: value operations.
    unsafe {
        let w = _mm_mul_ps(_mm_loadu_ps(w.as_ptr()), _mm_set1_ps(super::fixed::WEIGHT_ONE));
        _mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(w, _mm_setzero_ps()), _mm_set1_ps(32767.0)))
    }
}

/// The fixed-point bilinear filter of level `level` at the four
/// coordinates `(u[k], v[k])`, lane by lane
/// [`Texels::bilinear_in::<FixedArith>`](super::Texels::bilinear_in).
#[inline]
#[target_feature(enable = "sse4.1")]
pub fn bilinear4<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    sse: Sse41,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: Lanes,
    v: Lanes,
) -> Quad {
    // SAFETY: the Sse41 token proves the CPU has SSE4.1; the intrinsics
    // are value operations, and the texel
    // indices come from the sealed wrap traits (always in range).
    unsafe {
        let limit = _mm_set1_ps(INDEX_LIMIT);
        let neg_limit = _mm_set1_ps(-INDEX_LIMIT);
        let half = _mm_set1_ps(0.5);
        let axis = |c: __m128, n: u32| {
            let tc = _mm_sub_ps(_mm_mul_ps(c, _mm_set1_ps(n as f32)), half);
            // floor_index: floor, then max/min against the limits (NaN
            // becomes -limit), then an exact conversion.
            let fl = _mm_min_ps(_mm_max_ps(_mm_floor_ps(tc), neg_limit), limit);
            let i0 = _mm_cvttps_epi32(fl);
            // The weight from the clamped coordinate; a NaN coordinate
            // clamps to -limit here and gives weight 0, as in the scalar path.
            let cl = _mm_min_ps(_mm_max_ps(tc, neg_limit), limit);
            let w = _mm_min_ps(_mm_max_ps(_mm_sub_ps(cl, _mm_cvtepi32_ps(i0)), _mm_setzero_ps()), _mm_set1_ps(1.0));
            (i0, weight_units4(sse, std::mem::transmute::<__m128, Lanes>(w)))
        };
        let (i0, wx) = axis(_mm_loadu_ps(u.as_ptr()), level.width());
        let (j0, wy) = axis(_mm_loadu_ps(v.as_ptr()), level.height());
        let [ax, ay] = level.axes();
        let one = _mm_set1_epi32(1);
        let x0 = wrap_lanes(&t.wrap_u, i0, ax);
        let x1 = wrap_next(&t.wrap_u, x0, i0, ax);
        let w = _mm_set1_epi32(level.width() as i32);
        let y0 = wrap_lanes(&t.wrap_v, j0, ay);
        let r0 = _mm_mullo_epi32(y0, w);
        let r1 = _mm_mullo_epi32(wrap_next(&t.wrap_v, y0, j0, ay), w);
        let (i00, i01) = (to_u32(_mm_add_epi32(r0, x0)), to_u32(_mm_add_epi32(r1, x0)));
        let (i10, i11) = (to_u32(_mm_add_epi32(r0, x1)), to_u32(_mm_add_epi32(r1, x1)));
        // Pixel k's texels as [t00, t01, t10, t11]. When no lane's x wraps
        // between x0 and x1 (the common case), each row's two texels are
        // adjacent in memory: one 64-bit load per row, then [t00, t10, t01,
        // t11] -> [t00, t01, t10, t11].
        let paired = |k: usize| {
            let pairs = _mm_set_epi64x(level.texel_pair_at(i01[k]) as i64, level.texel_pair_at(i00[k]) as i64);
            _mm_shuffle_epi32(pairs, 0b11_01_10_00)
        };
        let single = |k: usize| {
            _mm_setr_epi32(
                level.texel_at(i00[k]) as i32,
                level.texel_at(i01[k]) as i32,
                level.texel_at(i10[k]) as i32,
                level.texel_at(i11[k]) as i32,
            )
        };
        let texels = if _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(x1, _mm_add_epi32(x0, one)))) == 0b1111 {
            [paired(0), paired(1), paired(2), paired(3)]
        } else {
            [single(0), single(1), single(2), single(3)]
        };
        // Pixel k's [t00 | t01] lerped with [t10 | t11] by wx[k] gives
        // [top | bottom], as FixedArith::bilinear pairs them.
        let rows = |k: usize| {
            let (left, right) = expand(texels[k]);
            lerp16(left, right, shuffle(wx, &SPLAT[k]))
        };
        // Two pixels' tops against their bottoms, by (wy[k], wy[k + 1]).
        let vertical = |a: __m128i, b: __m128i, p: usize| {
            lerp16(_mm_unpacklo_epi64(a, b), _mm_unpackhi_epi64(a, b), shuffle(wy, &PAIR[p]))
        };
        Quad { lo: vertical(rows(0), rows(1), 0), hi: vertical(rows(2), rows(3), 1) }
    }
}

/// [`WrapAxis::wrap`] on four lanes: repeat and mirror on power-of-two
/// axes are masks (mirror as `min(m, 2n - 1 - m)` of `m = i mod 2n`, which
/// equals GL's fold), clamp is a max/min; other cases wrap lane by lane.
#[inline]
#[target_feature(enable = "sse4.1")]
fn wrap_lanes<W: WrapAxis>(w: &W, i: __m128i, a: &AxisSize) -> __m128i {
    let n = a.len() as i32;
    let pot = a.len().is_power_of_two();
    // SAFETY: value operations (SSE4.1 enabled at compile time).
    unsafe {
        match W::MODE {
            Some(WrapMode::Repeat) if pot => _mm_and_si128(i, _mm_set1_epi32(n - 1)),
            Some(WrapMode::Mirror) if pot => {
                let top = _mm_set1_epi32(2 * n - 1);
                let m = _mm_and_si128(i, top);
                _mm_min_epi32(m, _mm_sub_epi32(top, m))
            }
            Some(WrapMode::Clamp) => _mm_min_epi32(_mm_max_epi32(i, _mm_setzero_si128()), _mm_set1_epi32(n - 1)),
            Some(WrapMode::Repeat) => rem_lanes(i, n, a.inverse(false)),
            Some(WrapMode::Mirror) => {
                let top = _mm_set1_epi32(2 * n - 1);
                let m = rem_lanes(i, 2 * n, a.inverse(true));
                _mm_min_epi32(m, _mm_sub_epi32(top, m))
            }
            _ => {
                let r = w.wrap4(to_i32(i), a);
                _mm_loadu_si128(r.as_ptr().cast())
            }
        }
    }
}

/// The wrapped `i + 1` given the wrapped `i` (`x = wrap(i)`): on a
/// non-power-of-two repeat axis that is `x + 1`, or 0 past the last texel,
/// which saves a second remainder; otherwise the plain wrap of `i + 1`.
#[inline]
#[target_feature(enable = "sse4.1")]
fn wrap_next<W: WrapAxis>(w: &W, x: __m128i, i: __m128i, a: &AxisSize) -> __m128i {
    if W::MODE == Some(WrapMode::Repeat) && !a.len().is_power_of_two() {
        let next = _mm_add_epi32(x, _mm_set1_epi32(1));
        return _mm_andnot_si128(_mm_cmpeq_epi32(next, _mm_set1_epi32(a.len() as i32)), next);
    }
    wrap_lanes(w, _mm_add_epi32(i, _mm_set1_epi32(1)), a)
}

/// `i mod d` in `0..d` of four lanes with `|i| <= 2^30 + 1`, `d <= 2^15`,
/// `inv = 1 / d` (see [`AxisSize::inverse`]): exact, the same integers as
/// the scalar remainder.
#[inline]
#[target_feature(enable = "sse4.1")]
fn rem_lanes(i: __m128i, d: i32, inv: f64) -> __m128i {
    let (dd, inv) = (_mm_set1_pd(f64::from(d)), _mm_set1_pd(inv));
    let half = |x: __m128d| _mm_cvttpd_epi32(_mm_sub_pd(x, _mm_mul_pd(_mm_floor_pd(_mm_mul_pd(x, inv)), dd)));
    let lo = half(_mm_cvtepi32_pd(i));
    let hi = half(_mm_cvtepi32_pd(_mm_unpackhi_epi64(i, i)));
    let r = _mm_unpacklo_epi64(lo, hi);
    // The floor was one short only where r came out as d or more.
    let over = _mm_cmpgt_epi32(r, _mm_set1_epi32(d - 1));
    _mm_sub_epi32(r, _mm_and_si128(over, _mm_set1_epi32(d)))
}

#[inline]
#[target_feature(enable = "sse4.1")]
fn to_u32(v: __m128i) -> [u32; 4] {
    // SAFETY: __m128i and [u32; 4] have the same size; every bit pattern is valid.
    unsafe { std::mem::transmute::<__m128i, [u32; 4]>(v) }
}

#[inline]
#[target_feature(enable = "sse4.1")]
fn to_i32(v: __m128i) -> [i32; 4] {
    // SAFETY: __m128i and [i32; 4] have the same size; every bit pattern is valid.
    unsafe { std::mem::transmute::<__m128i, [i32; 4]>(v) }
}

/// The clamped LOD ([`LodParams::lambda_texels`]) of four pixels, lane by
/// lane the same operations as the scalar path, or `None` when a lane needs
/// one of its special cases (a NaN or infinite derivative, a square that
/// under- or overflows, or the `Exact` model with its f64 SVD): the caller
/// then takes the scalar path for the group.
#[inline]
#[target_feature(enable = "sse4.1")]
pub fn lambda4(_: Sse41, lod: &LodParams, size: Vec2, run: &Run, k: usize) -> Option<Lanes> {
    // SAFETY: as in bilinear4; `Run::four` bounds-checks the loads.
    unsafe {
        let load = |c: &[f32; RUN_LEN]| _mm_loadu_ps(Run::four(c, k).as_ptr());
        let (a, b, c, e) = (load(&run.dudx), load(&run.dvdx), load(&run.dudy), load(&run.dvdy));
        let dudx = _mm_mul_ps(a, _mm_set1_ps(size.x));
        let dvdx = _mm_mul_ps(b, _mm_set1_ps(size.y));
        let dudy = _mm_mul_ps(c, _mm_set1_ps(size.x));
        let dvdy = _mm_mul_ps(e, _mm_set1_ps(size.y));
        // Jacobian::lod's guard: the sum is finite iff no entry is NaN/inf.
        let total = _mm_add_ps(_mm_add_ps(_mm_add_ps(dudx, dudy), dvdx), dvdy);
        let finite = _mm_cmplt_ps(_mm_andnot_ps(_mm_set1_ps(-0.0), total), _mm_set1_ps(f32::INFINITY));
        if _mm_movemask_ps(finite) != 0b1111 {
            return None;
        }
        let sq = |x: __m128, y: __m128| _mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y));
        let rho2 = match lod.model {
            LodModel::Blur => _mm_max_ps(sq(dudx, dvdx), sq(dudy, dvdy)),
            LodModel::Sharp => _mm_min_ps(sq(dudx, dvdx), sq(dudy, dvdy)),
            LodModel::Lockheed => _mm_max_ps(sq(dudx, dudy), sq(dvdx, dvdy)),
            // The f64 SVD stays scalar.
            LodModel::Exact => return None,
        };
        let log = log2_4(rho2)?;
        let lambda = _mm_add_ps(_mm_mul_ps(_mm_set1_ps(0.5), log), _mm_set1_ps(lod.bias));
        let lambda = _mm_min_ps(_mm_max_ps(lambda, _mm_set1_ps(lod.min_lod)), _mm_set1_ps(lod.max_lod));
        Some(std::mem::transmute::<__m128, Lanes>(lambda))
    }
}

/// [`fast_log2`](super::fast_log2) on four lanes (table lookups per lane),
/// or `None` if a lane is zero, subnormal, infinite, NaN or negative.
#[inline]
#[target_feature(enable = "sse4.1")]
fn log2_4(x: __m128) -> Option<__m128> {
    let bits = _mm_castps_si128(x);
    let exp = _mm_srli_epi32(bits, 23);
    // exp in 1..=254 (a set sign bit gives exp >= 256).
    let ok = _mm_and_si128(_mm_cmpgt_epi32(exp, _mm_setzero_si128()), _mm_cmplt_epi32(exp, _mm_set1_epi32(255)));
    if _mm_movemask_ps(_mm_castsi128_ps(ok)) != 0b1111 {
        return None;
    }
    let mant = _mm_and_si128(bits, _mm_set1_epi32(0x007f_ffff));
    let k = to_i32(_mm_srli_epi32(mant, 23 - LOG2_TABLE_BITS as i32));
    let frac = _mm_mul_ps(
        _mm_cvtepi32_ps(_mm_and_si128(mant, _mm_set1_epi32((1 << (23 - LOG2_TABLE_BITS)) - 1))),
        _mm_set1_ps(1.0 / (1u32 << (23 - LOG2_TABLE_BITS)) as f32),
    );
    let e = _mm_cvtepi32_ps(_mm_sub_epi32(exp, _mm_set1_epi32(127)));
    let entry = |i: usize| LOG2_TABLE[k[i] as usize];
    let (t0, t1, t2, t3) = (entry(0), entry(1), entry(2), entry(3));
    let base = _mm_set_ps(t3[0], t2[0], t1[0], t0[0]);
    let step = _mm_set_ps(t3[1], t2[1], t1[1], t0[1]);
    Some(_mm_add_ps(_mm_add_ps(e, base), _mm_mul_ps(step, frac)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The f64 remainder equals the scalar one for every size class and
    /// the whole index range, including both ends and multiples of d.
    #[test]
    fn vector_remainder_equals_the_scalar_wrap() {
        let mut sizes: Vec<u32> = (1..=70).collect();
        sizes.extend([200, 300, 1023, 1025, 4097, 12345, 16383, 16384]);
        let edge = (1i32 << 30) + 1;
        for n in sizes {
            let a = AxisSize::new(n);
            let mut idx: Vec<i32> = vec![-edge, edge, 0, -1, 1, edge - 1, -edge + 1];
            for k in -3i32..=3 {
                let m = k * n as i32;
                idx.extend([m - 1, m, m + 1]);
                let big = (edge / n as i32) * n as i32 * k.signum();
                idx.extend([big - 1, big, big + 1]);
            }
            let mut x = 0x9e37_79b9u32;
            for _ in 0..400 {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                idx.push((x as i64 % (2 * edge as i64 + 1) - edge as i64) as i32);
            }
            for c in idx.chunks(4) {
                let mut l = [0i32; 4];
                l[..c.len()].copy_from_slice(c);
                assert!(Sse41::new().is_some(), "an x86_64 test machine has SSE4.1");
                // SAFETY: the load reads `l`; SSE4.1 checked above.
                let (rep, mir) = unsafe {
                    let v = _mm_loadu_si128(l.as_ptr().cast());
                    (
                        to_u32(wrap_lanes(&super::super::RepeatWrap, v, &a)),
                        to_u32(wrap_lanes(&super::super::MirrorWrap, v, &a)),
                    )
                };
                for (k, &i) in l.iter().enumerate() {
                    assert_eq!(rep[k], super::super::RepeatWrap.wrap(i, &a), "repeat n {n} i {i}");
                    assert_eq!(mir[k], super::super::MirrorWrap.wrap(i, &a), "mirror n {n} i {i}");
                }
            }
        }
    }
}
