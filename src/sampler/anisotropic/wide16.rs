//! The anisotropic probes sixteen lanes at a time with AVX-512 (run-time
//! chosen through the [`Avx512`] token), packed across pixels.
//!
//! A pixel's probes fill a slot of 4, 8 or 16 lanes (the smallest that
//! holds them), and consecutive pixels whose probes read the same levels
//! share one sixteen-lane group: four pixels of up to four probes, two of
//! up to eight, or one of up to sixteen. So the near, nearly isotropic
//! part of a surface costs a quarter of a group per pixel, not a group.
//! Pixels of more than one probe fill their slots with fixed-point lines
//! ([`super::fixed_line16`], `line_group`); one-probe pixels (plain
//! trilinear) take float probes, each lane doing the operations of
//! `probe_at` and the scalar probe in the same order. Each slot's sum and
//! mean are the scalar fixed path's, so every pixel is bit-identical to it
//! (tests/fast_path.rs).

use super::super::group::{self, FixedGroup};
use crate::simd::{Avx512, Simd, V16};
use super::fixed_line16::{block_sums16, level_lines16, line_rounds16, lines16, lines_inside, slot_means16};
use super::super::wrap::WrapAxis;
use super::plans::Plans8;
use super::AnisoKernel;
use crate::texture::TexelDecode;
use std::arch::x86_64::*;

/// The lanes of a pixel's slot: the smallest of 4, 8 and 16 that holds its
/// `probes`.
pub(super) fn slot_lanes(probes: u32) -> u32 {
    if probes <= 4 {
        4
    } else if probes <= 8 {
        8
    } else {
        16
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> AnisoKernel<'_, WU, WV, D> {
    /// The eight pixels planned in `p` into `out` (their eight places in
    /// the run), in packed sixteen-lane groups (module docs).
    ///
    /// # Safety
    /// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    pub(super) unsafe fn run_avx512<S: Simd>(&self, simd: S, avx512: Avx512, p: &Plans8, out: &mut [u32]) {
        let n = out.len().min(8);
        let mut j = 0;
        while j < n {
            let width = slot_lanes(p.probes[j]) as usize;
            let mut count = 1;
            while count < 16 / width
                && j + count < n
                && p.probes[j + count] as usize <= width
                && p.level[j + count] == p.level[j]
                && (p.probes[j + count] > 1) == (p.probes[j] > 1)
            {
                count += 1;
            }
            // SAFETY: this function runs with AVX-512 F and BW.
            // (A slot of one probe is plain trilinear, of more a fixed-point
            // line: the groups do not mix the two.)
            let rgba = unsafe {
                if p.probes[j] > 1 {
                    self.line_group(simd, avx512, p, j, count, width)
                } else {
                    self.probe_group(avx512, p, j, count, width)
                }
            };
            // Four at once where they fit (the slots past `count` are the
            // next pixels', rewritten by the next groups); a variable-length
            // copy would be a memmove call.
            match out.get_mut(j..j + 4) {
                Some(four) => four.copy_from_slice(&rgba),
                None => {
                    for (o, c) in out[j..].iter_mut().zip(&rgba[..count]) {
                        *o = *c;
                    }
                }
            }
            j += count;
        }
    }

    /// Sixteen probes at `(u, v)` reading the levels that `level` names
    /// (as [`Plans8::level`]: -1 for level 0, else `level` alone if it is
    /// the last, else it and the next, lerped by `w` in 1/32768 units).
    ///
    #[inline(always)]
    pub(super) fn probes16(&self, v16: V16, level: i32, u: __m512, v: __m512, w: __m512i) -> FixedGroup<V16> {
        super::lines::probe_levels(v16, &self.texels, level, w, u, v)
    }

    /// [`Self::probe_group`] for pixels of more than one probe, as
    /// fixed-point lines (`fixed_line`): lane l is probe l % width of slot
    /// l / width. A slot whose line leaves the limits takes the float
    /// probes of [`Self::probe_group`] instead, as the scalar path does.
    ///
    /// # Safety
    /// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    unsafe fn line_group<S: Simd>(&self, simd: S, avx512: Avx512, p: &Plans8, j: usize, count: usize, width: usize) -> [u32; 4] {
        let (slot, within) = slot_lanes16(width);
        // SAFETY (every block): this function runs with AVX-512 F and BW.
        let four = |c: &[f32; 12]| unsafe { four_pixels(c, j) };
        let spread = |c: &[f32; 12]| unsafe { spread_slots(c, j, slot) };
        let (u, v, span_u, span_v, step) = (spread(&p.u), spread(&p.v), spread(&p.span_u), spread(&p.span_v), spread(&p.step));
        let t = &self.texels;
        let (first, second) =
            level_lines16(t, p.level[j], |l| unsafe { lines16(t, l, u, v, span_u, span_v, step).advanced(within) });
        let inside = lines_inside(&first, &second);
        let keep = slot_keep(p, j, count, width);
        let (a, b) = unsafe { line_rounds16(simd, avx512, t, first, second, 1, |_| keep & inside) };
        let total = |s| unsafe { slot_totals(block_sums16(&s), width) };
        // line_mean's factor 1 / (N * 2^14) is the plan's 1 / (N * 128)
        // times 2^-7, exactly.
        let scale = _mm_mul_ps(four(&p.scale), _mm_set1_ps(1.0 / 128.0));
        let rgba = unsafe { slot_means16(total(a), total(b), four(&p.weight), scale) };
        // Slot s's lanes share its pixel's line, so lane s * width says
        // whether that line is inside.
        let outside = (0..count).filter(|&s| inside & (1 << (s * width)) == 0).fold(0u32, |m, s| m | 1 << s);
        if outside == 0 {
            return rgba;
        }
        let float = unsafe { self.probe_group(avx512, p, j, count, width) };
        std::array::from_fn(|s| if outside & (1 << s) != 0 { float[s] } else { rgba[s] })
    }

    /// One sixteen-lane group: slot `s` (of `count`, `width` lanes each)
    /// holds the probes of pixel `j + s` of `p`, and all of them read pixel
    /// `j`'s levels. Returns the pixels' colours (the first `count` are
    /// meaningful; the lanes of the other slots sample other pixels' or
    /// zero positions, which stay inside the level, and are not summed).
    ///
    /// # Safety
    /// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    unsafe fn probe_group(&self, avx512: Avx512, p: &Plans8, j: usize, count: usize, width: usize) -> [u32; 4] {
        let v16 = avx512.v16();
        let (slot, within) = slot_lanes16(width);
        let four = |c: &[f32; 12]| unsafe { four_pixels(c, j) };
        let spread = |c: &[f32; 12]| unsafe { spread_slots(c, j, slot) };
        // probe_at: uv + span * (i * step - 0.5), per component, same order.
        let i = _mm512_cvtepi32_ps(_mm512_min_epi32(within, _mm512_cvttps_epi32(spread(&p.last_probe))));
        let s = _mm512_sub_ps(_mm512_mul_ps(i, spread(&p.step)), _mm512_set1_ps(0.5));
        let u = _mm512_add_ps(spread(&p.u), _mm512_mul_ps(spread(&p.span_u), s));
        let v = _mm512_add_ps(spread(&p.v), _mm512_mul_ps(spread(&p.span_v), s));
        // SAFETY (every block below): this function runs with AVX-512 F and BW.
        let probes = self.probes16(v16, p.level[j], u, v, group::weight_units(v16, spread(&p.weight)));
        let keep = slot_keep(p, j, count, width);
        // Per 128-bit lane the sum of a block of four lanes; slot s's sum
        // gathered into 128-bit lane s (the blocks of a wider slot added).
        let [a, b] = probes.parts();
        let sums = slot_totals(v16.block_sums(a, b, keep), width);
        // Accum::mean_to_rgba8 on the four slots at once: the same
        // factor per slot, the same operations per channel.
        let scale = _mm512_permutexvar_ps(
            _mm512_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3),
            _mm512_castps128_ps512(four(&p.scale)),
        );
        let f = _mm512_add_ps(_mm512_mul_ps(_mm512_cvtepi32_ps(sums), scale), _mm512_set1_ps(0.5));
        let i = _mm512_cvttps_epi32(f);
        let packed = _mm512_packus_epi16(_mm512_packs_epi32(i, i), _mm512_setzero_si512());
        // Byte 0..4 of each 128-bit lane is its slot's RGBA8.
        let px = _mm512_permutexvar_epi32(_mm512_setr_epi32(0, 4, 8, 12, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0), packed);
        let mut rgba = [0u32; 4];
        unsafe { _mm_storeu_si128(rgba.as_mut_ptr().cast(), _mm512_castsi512_si128(px)) };
        rgba
    }
}

/// Block sums (128-bit lane s: lanes 4s..4s + 4) as slot totals: slot s
/// of `width` lanes in 128-bit lane s.
#[inline]
#[target_feature(enable = "avx512f")]
fn slot_totals(mut sums: __m512i, width: usize) -> __m512i {
    if width >= 8 {
        sums = _mm512_add_epi32(sums, _mm512_shuffle_i64x2::<0b10_11_00_01>(sums, sums));
        if width == 16 {
            sums = _mm512_add_epi32(sums, _mm512_shuffle_i64x2::<0b01_00_11_10>(sums, sums));
        }
        // Slots at lanes 0 and 2 (width 8) or 0 (width 16) move to 0, 1.
        sums = _mm512_shuffle_i64x2::<0b00_00_10_00>(sums, sums);
    }
    sums
}

/// Per lane, the slot it serves and its probe there: lane l is probe
/// l % width of slot l / width.
#[inline]
#[target_feature(enable = "avx512f")]
fn slot_lanes16(width: usize) -> (__m512i, __m512i) {
    let lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    let slot = _mm512_srlv_epi32(lane, _mm512_set1_epi32(width.trailing_zeros() as i32));
    (slot, _mm512_and_si512(lane, _mm512_set1_epi32(width as i32 - 1)))
}

/// The values of pixels `j..j + 4` (the arrays hold twelve, `j < 8`).
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn four_pixels(c: &[f32; 12], j: usize) -> __m128 {
    // SAFETY: c[j..j + 4] is in bounds and four f32 long.
    unsafe { _mm_loadu_ps(c[j..j + 4].as_ptr()) }
}

/// Pixel j + s's value in the lanes of slot s (`slot` from [`slot_lanes16`]).
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn spread_slots(c: &[f32; 12], j: usize, slot: __m512i) -> __m512 {
    // SAFETY: this function runs with AVX-512 F.
    _mm512_permutexvar_ps(slot, _mm512_castps128_ps512(unsafe { four_pixels(c, j) }))
}

/// The lanes that count: lane l when l % width is below the probe count
/// of its slot's pixel (slots `0..count` of pixels `j..`).
fn slot_keep(p: &Plans8, j: usize, count: usize, width: usize) -> u16 {
    (0..count).fold(0u32, |m, s| m | (((1u32 << p.probes[j + s]) - 1) << (s * width))) as u16
}
