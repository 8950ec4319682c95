//! The fixed-point probe line ([`super::fixed_line`]) sixteen lanes at a
//! time with AVX-512 (run-time chosen through the [`Avx512`] token).
//!
//! A lane is one probe of a pixel's slot (the slots path,
//! [`super::wide16`]; the pixel-per-lane lines are `super::lines` at
//! sixteen lanes). Each lane does `line_on`'s f32 operations in the same
//! order, steps its 16.16 coordinates with integer adds, and sums texels
//! times integer weights with `vpmaddwd`, so the sums are exactly the
//! scalar `line_sums` and every pixel is bit-identical to the scalar path
//! (tests/fast_path.rs).
//!
//! The sums of one level are four vectors `[__m512i; 4]`: vector `q`'s
//! 128-bit lane `b` holds the RGBA i32 sums of lane `2b + [0, 1, 8, 9][q]`
//! (the order the texel-pair gathers deliver the lanes in).

use super::super::group::{wrap, wrap_next};
use super::super::texels::Texels;
use super::super::wrap::WrapAxis;
use crate::simd::{Avx512, Simd, V16, Vector};
use super::fixed_line::{COORD_BITS, COORD_LIMIT, FRACTION_BITS, FRACTION_ONE, ROUNDING, STEP_LIMIT};
use crate::texture::{Level, TexelDecode};
use std::arch::x86_64::*;

/// Sixteen lanes' lines on one level (`fixed_line::Line` per lane), and
/// the lanes whose lines are inside the limits.
#[derive(Clone, Copy)]
pub(super) struct Lines16 {
    start: [__m512i; 2],
    step: [__m512i; 2],
    pub(super) inside: __mmask16,
}

/// One level's sums of sixteen lanes (module docs).
pub(super) type Sums16 = [__m512i; 4];

/// `line_in` lane by lane.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw")]
pub(super) unsafe fn lines16<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: __m512,
    v: __m512,
    span_u: __m512,
    span_v: __m512,
    step: __m512,
) -> Lines16 {
    let axis = |c: __m512, s: __m512, n: u32, period: Option<u32>| {
        let n = _mm512_set1_ps(n as f32);
        let first = _mm512_sub_ps(_mm512_mul_ps(_mm512_add_ps(c, _mm512_mul_ps(s, _mm512_set1_ps(-0.5))), n), _mm512_set1_ps(0.5));
        // rebased: first - floor(first * (1 / p)) * p.
        let first = match period {
            Some(p) => {
                let (p, inv) = (_mm512_set1_ps(p as f32), _mm512_set1_ps(1.0 / p as f32));
                _mm512_sub_ps(first, _mm512_mul_ps(_mm512_roundscale_ps::<0x09>(_mm512_mul_ps(first, inv)), p))
            }
            None => first,
        };
        let delta = _mm512_mul_ps(_mm512_mul_ps(s, step), n);
        let below = |x: __m512, limit: f32| _mm512_cmp_ps_mask::<_CMP_LT_OQ>(_mm512_abs_ps(x), _mm512_set1_ps(limit));
        let fixed = |x: __m512| {
            _mm512_cvt_roundps_epi32::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(_mm512_mul_ps(
                x,
                _mm512_set1_ps((1 << COORD_BITS) as f32),
            ))
        };
        let start = _mm512_add_epi32(fixed(first), _mm512_set1_epi32(ROUNDING));
        (start, fixed(delta), below(first, COORD_LIMIT) & below(delta, STEP_LIMIT))
    };
    let (w, h) = (level.width(), level.height());
    let ((su, du, iu), (sv, dv, iv)) = (axis(u, span_u, w, t.wrap_u.period(w)), axis(v, span_v, h, t.wrap_v.period(h)));
    Lines16 { start: [su, sv], step: [du, dv], inside: iu & iv }
}

/// A level and sixteen lanes' lines on it.
pub(super) type LevelLines16<'a> = (&'a Level, Lines16);

/// The levels that `level` names (as `Plans8::level`: -1 for level 0,
/// else `level` alone if it is the last, else it and the next) with
/// `lines(level)` on each.
#[inline(always)]
pub(super) fn level_lines16<'a, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'a, WU, WV, D>,
    level: i32,
    lines: impl Fn(&Level) -> Lines16,
) -> (LevelLines16<'a>, Option<LevelLines16<'a>>) {
    let at = |l: usize| {
        let level = t.level(l);
        (level, lines(level))
    };
    if level < 0 {
        (at(0), None)
    } else if level as usize >= t.last_level() {
        (at(level as usize), None)
    } else {
        (at(level as usize), Some(at(level as usize + 1)))
    }
}

/// The lanes whose lines are inside the limits on every level read.
#[inline(always)]
pub(super) fn lines_inside(first: &LevelLines16<'_>, second: &Option<LevelLines16<'_>>) -> __mmask16 {
    first.1.inside & second.map_or(0xffff, |s| s.1.inside)
}

impl Lines16 {
    /// The lines moved on by `probes` steps (lane by lane, an index per lane).
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn advanced(self, probes: __m512i) -> Self {
        let at = |c: usize| _mm512_add_epi32(self.start[c], _mm512_mullo_epi32(probes, self.step[c]));
        Self { start: [at(0), at(1)], ..self }
    }
}

/// One probe of sixteen lanes at line coordinates `cu, cv` on `level`,
/// added into `sums` for the lanes in `keep`: `line_sums`' body. A macro,
/// not a function, so the round loops keep their sums in registers (see
/// `bilinear16_expanded`).
macro_rules! line_probe16 {
    ($v16:expr, $t:expr, $level:expr, $cu:expr, $cv:expr, $keep:expr, $sums:expr, $dot:ident) => {{
        let (v16, t, level, cu, cv, keep): (V16, _, &Level, __m512i, __m512i, __mmask16) = ($v16, $t, $level, $cu, $cv, $keep);
        let sums: &mut Sums16 = $sums;
        let fraction = |c: __m512i| {
            _mm512_and_si512(_mm512_srli_epi32::<{ COORD_BITS - FRACTION_BITS }>(c), _mm512_set1_epi32(FRACTION_ONE - 1))
        };
        let (i0, j0) = (_mm512_srai_epi32::<COORD_BITS>(cu), _mm512_srai_epi32::<COORD_BITS>(cv));
        let (fx, fy) = (fraction(cu), fraction(cv));
        let one = _mm512_set1_epi32(FRACTION_ONE);
        let (gx, gy) = (_mm512_sub_epi32(one, fx), _mm512_sub_epi32(one, fy));
        // The left and right texel's weights of each row as an i16 pair:
        // (gx | fx << 16) times gy (top row) or fy (bottom row), each
        // product at most 2^14.
        let pair = _mm512_or_si512(gx, _mm512_slli_epi32::<16>(fx));
        let twice = |x: __m512i| _mm512_or_si512(x, _mm512_slli_epi32::<16>(x));
        let top_w = _mm512_maskz_mov_epi32(keep, _mm512_mullo_epi16(pair, twice(gy)));
        let bottom_w = _mm512_maskz_mov_epi32(keep, _mm512_mullo_epi16(pair, twice(fy)));
        let [ax, ay] = level.axes();
        let x0 = wrap(v16, &t.wrap_u, i0, ax);
        let x1 = wrap_next(v16, &t.wrap_u, x0, i0, ax);
        let width = _mm512_set1_epi32(level.width() as i32);
        let y0 = wrap(v16, &t.wrap_v, j0, ay);
        let r0 = _mm512_mullo_epi32(y0, width);
        let r1 = _mm512_mullo_epi32(wrap_next(v16, &t.wrap_v, y0, j0, ay), width);
        let (i00, i01) = (_mm512_add_epi32(r0, x0), _mm512_add_epi32(r1, x0));
        // Each row as u64 texel pairs (left | right << 32), lanes 0..8 in
        // the first vector, 8..16 in the second. Every index is a wrapped
        // y * width + wrapped x, inside the level.
        let texels = level.texels().as_ptr();
        let (top, bottom) = if _mm512_cmpeq_epi32_mask(x1, _mm512_add_epi32(x0, _mm512_set1_epi32(1))) == 0xffff {
            // x1 = x0 + 1 < width: both texels of each u64 are inside.
            let rows = |i: __m512i| {
                let gather = |i: __m256i| _mm512_i32gather_epi64::<4>(i, texels.cast::<i64>());
                [gather(_mm512_castsi512_si256(i)), gather(_mm512_extracti64x4_epi64::<1>(i))]
            };
            (rows(i00), rows(i01))
        } else {
            let rows = |left: __m512i, right: __m512i| {
                let gather = |i: __m512i| _mm512_i32gather_epi32::<4>(i, texels.cast::<i32>());
                let (l, r) = (gather(left), gather(right));
                let (lo, hi) = (_mm512_unpacklo_epi32(l, r), _mm512_unpackhi_epi32(l, r));
                [
                    _mm512_permutex2var_epi64(lo, _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11), hi),
                    _mm512_permutex2var_epi64(lo, _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15), hi),
                ]
            };
            (rows(i00, _mm512_add_epi32(r0, x1)), rows(i01, _mm512_add_epi32(r1, x1)))
        };
        // A lane's texel pair as i16 (left, right) per channel, times its
        // weight pair spread over the four channels.
        const Z: i8 = -128;
        const EVEN: [i8; 16] = [0, Z, 4, Z, 1, Z, 5, Z, 2, Z, 6, Z, 3, Z, 7, Z];
        const ODD: [i8; 16] = [8, Z, 12, Z, 9, Z, 13, Z, 10, Z, 14, Z, 11, Z, 15, Z];
        let spread = _mm512_setr_epi32(0, 0, 0, 0, 2, 2, 2, 2, 4, 4, 4, 4, 6, 6, 6, 6);
        for (q, (g, m, base)) in [(0usize, &EVEN, 0), (0, &ODD, 1), (1, &EVEN, 8), (1, &ODD, 9)].into_iter().enumerate() {
            let of_lane = _mm512_add_epi32(spread, _mm512_set1_epi32(base));
            let top = $dot(sums[q], v16.shuffle_bytes(top[g], m), _mm512_permutexvar_epi32(of_lane, top_w));
            sums[q] = $dot(top, v16.shuffle_bytes(bottom[g], m), _mm512_permutexvar_epi32(of_lane, bottom_w));
        }
    }};
}

/// `acc + x * w` as i16 pairs summed into i32 lanes (`vpmaddwd`, add).
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
fn dot_add(acc: __m512i, x: __m512i, w: __m512i) -> __m512i {
    _mm512_add_epi32(acc, _mm512_madd_epi16(x, w))
}

/// [`dot_add`] in one instruction (`vpdpwssd`, AVX-512 VNNI): the same
/// sums (no lane's pair can overflow i32).
#[inline]
#[target_feature(enable = "avx512f,avx512bw,avx512vnni")]
fn dot_add_vnni(acc: __m512i, x: __m512i, w: __m512i) -> __m512i {
    _mm512_dpwssd_epi32(acc, x, w)
}

/// The round loops, once per instruction set (a function only inlines
/// what its own features allow, and `vpdpwssd` saves a third of the
/// sums' instructions).
macro_rules! line_rounds16_with {
    ($(#[$doc:meta])* $name:ident, $features:literal, $dot:ident) => {
        $(#[$doc])*
        #[inline]
        #[target_feature(enable = $features)]
        pub(super) unsafe fn $name<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
            v16: V16,
            t: &Texels<'_, WU, WV, D>,
            first: (&Level, Lines16),
            second: Option<(&Level, Lines16)>,
            rounds: u32,
            keep: impl Fn(i32) -> __mmask16,
        ) -> (Sums16, Sums16) {
            let mut a = [_mm512_setzero_si512(); 4];
            let mut b = [_mm512_setzero_si512(); 4];
            let step = |c: &mut [__m512i; 2], l: &Lines16| *c = [_mm512_add_epi32(c[0], l.step[0]), _mm512_add_epi32(c[1], l.step[1])];
            let (la, lines_a) = first;
            let mut at_a = lines_a.start;
            // SAFETY (both loops): this function runs with AVX-512 F and BW.
            unsafe {
                match second {
                    None => {
                        for i in 0..rounds as i32 {
                            line_probe16!(v16, t, la, at_a[0], at_a[1], keep(i), &mut a, $dot);
                            step(&mut at_a, &lines_a);
                        }
                    }
                    Some((lb, lines_b)) => {
                        let mut at_b = lines_b.start;
                        for i in 0..rounds as i32 {
                            let k = keep(i);
                            line_probe16!(v16, t, la, at_a[0], at_a[1], k, &mut a, $dot);
                            line_probe16!(v16, t, lb, at_b[0], at_b[1], k, &mut b, $dot);
                            step(&mut at_a, &lines_a);
                            step(&mut at_b, &lines_b);
                        }
                    }
                }
            }
            (a, b)
        }
    };
}

line_rounds16_with!(
    /// `rounds` probes of each of sixteen lanes' lines on one level
    /// (`first`) or two: round `i` reads probe `i` of every line and keeps
    /// the lanes in `keep(i)`. The sums of each level (the second's zero
    /// when there is none).
    line_rounds16_bw,
    "avx2,avx512f,avx512bw",
    dot_add
);

line_rounds16_with!(
    /// [`line_rounds16_bw`] with AVX-512 VNNI.
    line_rounds16_vnni,
    "avx2,avx512f,avx512bw,avx512vnni",
    dot_add_vnni
);

/// [`line_rounds16_bw`], with VNNI where `simd` proves the CPU has it
/// ([`crate::InstructionSet::Avx512`] leaves it out on a VNNI CPU).
///
/// # Safety
/// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw")]
pub(super) unsafe fn line_rounds16<S: Simd, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    simd: S,
    avx512: Avx512,
    t: &Texels<'_, WU, WV, D>,
    first: (&Level, Lines16),
    second: Option<(&Level, Lines16)>,
    rounds: u32,
    keep: impl Fn(i32) -> __mmask16,
) -> (Sums16, Sums16) {
    // SAFETY: AVX-512 F and BW by this function's contract, VNNI by the
    // token's proof.
    unsafe {
        if simd.vnni().is_some() {
            line_rounds16_vnni(avx512.v16(), t, first, second, rounds, keep)
        } else {
            line_rounds16_bw(avx512.v16(), t, first, second, rounds, keep)
        }
    }
}

/// `line_mean`'s channel operations on sixteen i32 channels: the first
/// level's sums `a`, the second's `b`, weights `w` and factors `s`, as bytes.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn mean_bytes(a: __m512i, b: __m512i, w: __m512, s: __m512) -> __m128i {
    let (a, b) = (_mm512_cvtepi32_ps(a), _mm512_cvtepi32_ps(b));
    let mix = _mm512_add_ps(a, _mm512_mul_ps(_mm512_sub_ps(b, a), w));
    _mm512_cvtusepi32_epi8(_mm512_cvttps_epi32(_mm512_add_ps(_mm512_mul_ps(mix, s), _mm512_set1_ps(0.5))))
}

/// The sums of each block of four lanes (lanes 4s..4s + 4 in 128-bit
/// lane s), from one level's sums.
#[inline]
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn block_sums16(s: &Sums16) -> __m512i {
    // 128-bit lane b of pairs: lanes 2b, 2b + 1 (and 8 + 2b, 9 + 2b).
    let (low, high) = (_mm512_add_epi32(s[0], s[1]), _mm512_add_epi32(s[2], s[3]));
    let quad = |x: __m512i| _mm512_add_epi32(x, _mm512_shuffle_i64x2::<0b10_11_00_01>(x, x));
    // Blocks 0, 1 are lanes 0 and 2 of `quad(low)`, blocks 2, 3 of `quad(high)`.
    _mm512_shuffle_i64x2::<0b10_00_10_00>(quad(low), quad(high))
}

/// Per slot (128-bit lane s of `a`, `b`: the sums of the slot's pixel on
/// its first and second level), `line_mean` with the slot's weight and
/// factor in lane s of `weight` and `scale`, as RGBA8.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw")]
pub(super) unsafe fn slot_means16(a: __m512i, b: __m512i, weight: __m128, scale: __m128) -> [u32; 4] {
    let of_slot = _mm512_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3);
    let spread = |x: __m128| _mm512_permutexvar_ps(of_slot, _mm512_castps128_ps512(x));
    // SAFETY: this function runs with AVX-512 F; same size, any bits valid.
    unsafe { std::mem::transmute::<__m128i, [u32; 4]>(mean_bytes(a, b, spread(weight), spread(scale))) }
}
