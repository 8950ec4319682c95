//! The fixed-point probe line ([`super::fixed_line`]) of one pixel with
//! its probes eight at a time (AVX2, run-time chosen through the [`Avx2`]
//! token), for CPUs without AVX-512.
//!
//! Lane j of round g is probe `g + j` of the line: its 16.16 coordinates
//! `start + (g + j) * step`, the texel index and rounded 7-bit fraction,
//! integer weights summing to 2^14 and `vpmaddwd` sums of texels times
//! weights, all lanes into one sum per channel. The sums are integers, so
//! they equal the scalar `line_sums` exactly (tests/fast_path.rs).

use super::super::texels::Texels;
use super::super::group::{wrap, wrap_next};
use crate::simd::{Avx2, V8, Vector};
use super::super::wrap::WrapAxis;
use super::fixed_line::{COORD_BITS, FRACTION_BITS, FRACTION_ONE, Line};
use crate::texture::{Level, TexelDecode};
use std::arch::x86_64::*;

/// `line_sums` of `probes` probes of each line, on the first level and
/// the second if any (zero sums for none): both levels in one loop, so
/// their gathers overlap.
///
/// # Safety
/// The CPU must have AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn line_sums8<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    avx2: Avx2,
    t: &Texels<'_, WU, WV, D>,
    first: (&Level, Line),
    second: Option<(&Level, Line)>,
    probes: u32,
) -> ([i32; 4], [i32; 4]) {
    let (mut a, mut b) = (_mm256_setzero_si256(), _mm256_setzero_si256());
    // SAFETY: this function runs with AVX2.
    unsafe {
        for g in (0..probes as i32).step_by(8) {
            a = round8(avx2.v8(), t, first.0, &first.1, g, probes, a);
            if let Some((level, line)) = &second {
                b = round8(avx2.v8(), t, level, line, g, probes, b);
            }
        }
        (channel_sums(a), channel_sums(b))
    }
}

/// The RGBA sums of both 128-bit halves of `sum`.
#[inline]
#[target_feature(enable = "avx2")]
fn channel_sums(sum: __m256i) -> [i32; 4] {
    let total = _mm_add_epi32(_mm256_castsi256_si128(sum), _mm256_extracti128_si256::<1>(sum));
    // SAFETY: same size; every bit pattern is valid.
    unsafe { std::mem::transmute::<__m128i, [i32; 4]>(total) }
}

/// Probes `g..g + 8` (those below `probes`) of `line` on `level` added
/// into `sum` (per 128-bit half, RGBA i32).
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn round8<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v8: V8,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    line: &Line,
    g: i32,
    probes: u32,
    mut sum: __m256i,
) -> __m256i {
    let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let (su, sv) = (_mm256_set1_epi32(line.start[0]), _mm256_set1_epi32(line.start[1]));
    let (du, dv) = (_mm256_set1_epi32(line.step[0]), _mm256_set1_epi32(line.step[1]));
    let [ax, ay] = level.axes();
    let width = _mm256_set1_epi32(level.width() as i32);
    let texels = level.texels().as_ptr();
    let fraction = |c: __m256i| {
        _mm256_and_si256(_mm256_srli_epi32::<{ (COORD_BITS - FRACTION_BITS) as i32 }>(c), _mm256_set1_epi32(FRACTION_ONE - 1))
    };
    let twice = |x: __m256i| _mm256_or_si256(x, _mm256_slli_epi32::<16>(x));
    // A lane's texel pair as i16 (left, right) per channel, and its weight
    // pair spread over the four channels: EVEN takes the first u64 of each
    // 128-bit half, ODD the second.
    const Z: i8 = -128;
    const EVEN: [i8; 16] = [0, Z, 4, Z, 1, Z, 5, Z, 2, Z, 6, Z, 3, Z, 7, Z];
    const ODD: [i8; 16] = [8, Z, 12, Z, 9, Z, 13, Z, 10, Z, 14, Z, 11, Z, 15, Z];
    // SAFETY (every block): this function runs with AVX2; every gather
    // index is a wrapped y * width + wrapped x, inside the level.
    unsafe {
        let i = _mm256_add_epi32(iota, _mm256_set1_epi32(g));
        let keep = _mm256_cmpgt_epi32(_mm256_set1_epi32(probes as i32), i);
        let cu = _mm256_add_epi32(su, _mm256_mullo_epi32(i, du));
        let cv = _mm256_add_epi32(sv, _mm256_mullo_epi32(i, dv));
        let (i0, j0) = (_mm256_srai_epi32::<{ COORD_BITS as i32 }>(cu), _mm256_srai_epi32::<{ COORD_BITS as i32 }>(cv));
        let (fx, fy) = (fraction(cu), fraction(cv));
        let one = _mm256_set1_epi32(FRACTION_ONE);
        let (gx, gy) = (_mm256_sub_epi32(one, fx), _mm256_sub_epi32(one, fy));
        let pair = _mm256_or_si256(gx, _mm256_slli_epi32::<16>(fx));
        let top_w = _mm256_and_si256(keep, _mm256_mullo_epi16(pair, twice(gy)));
        let bottom_w = _mm256_and_si256(keep, _mm256_mullo_epi16(pair, twice(fy)));
        let x0 = wrap(v8, &t.wrap_u, i0, ax);
        let x1 = wrap_next(v8, &t.wrap_u, x0, i0, ax);
        let y0 = wrap(v8, &t.wrap_v, j0, ay);
        let r0 = _mm256_mullo_epi32(y0, width);
        let r1 = _mm256_mullo_epi32(wrap_next(v8, &t.wrap_v, y0, j0, ay), width);
        let (i00, i01) = (_mm256_add_epi32(r0, x0), _mm256_add_epi32(r1, x0));
        // Each row as u64 texel pairs (left | right << 32): lanes 0..4
        // in the first vector, 4..8 in the second.
        let adjacent = _mm256_movemask_epi8(_mm256_cmpeq_epi32(x1, _mm256_add_epi32(x0, _mm256_set1_epi32(1)))) == -1;
        let (top, bottom) = if adjacent {
            // x1 = x0 + 1 < width: both texels of each u64 are inside.
            let rows = |i: __m256i| {
                let gather = |i: __m128i| _mm256_i32gather_epi64::<4>(texels.cast::<i64>(), i);
                [gather(_mm256_castsi256_si128(i)), gather(_mm256_extracti128_si256::<1>(i))]
            };
            (rows(i00), rows(i01))
        } else {
            let rows = |left: __m256i, right: __m256i| {
                let gather = |i: __m256i| _mm256_i32gather_epi32::<4>(texels.cast::<i32>(), i);
                let (l, r) = (gather(left), gather(right));
                let (lo, hi) = (_mm256_unpacklo_epi32(l, r), _mm256_unpackhi_epi32(l, r));
                [_mm256_permute2x128_si256::<0x20>(lo, hi), _mm256_permute2x128_si256::<0x31>(lo, hi)]
            };
            (rows(i00, _mm256_add_epi32(r0, x1)), rows(i01, _mm256_add_epi32(r1, x1)))
        };
        // Vector h, half b holds lanes 4h + 2b (EVEN) and 4h + 2b + 1 (ODD).
        for (h, m, base) in [(0usize, &EVEN, 0), (0, &ODD, 1), (1, &EVEN, 4), (1, &ODD, 5)] {
            let of_lane = _mm256_setr_epi32(base, base, base, base, base + 2, base + 2, base + 2, base + 2);
            let tw = _mm256_permutevar8x32_epi32(top_w, of_lane);
            let bw = _mm256_permutevar8x32_epi32(bottom_w, of_lane);
            sum = _mm256_add_epi32(sum, _mm256_madd_epi16(v8.shuffle_bytes(top[h], m), tw));
            sum = _mm256_add_epi32(sum, _mm256_madd_epi16(v8.shuffle_bytes(bottom[h], m), bw));
        }
        sum
    }
}
