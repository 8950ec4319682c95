//! The probes of sixteen pixels at once, one lane per pixel, with AVX-512
//! (run-time chosen through the [`Avx512`] token).
//!
//! [`super::wide16`] gives each pixel a slot of lanes for its probes and
//! pays, per pixel, for spreading its plan over the slot, for summing the
//! slot across lanes and for the mean. Where sixteen consecutive pixels
//! read the same levels and have about as many probes each (a grazing
//! surface: sixteen probes almost everywhere), it is cheaper the other way
//! round: lane `j` is pixel `j`, step `i` puts every pixel's probe `i` in
//! its lane, and the sums are plain lane-wise additions. The per-pixel
//! work then happens once per sixteen pixels.
//!
//! Pixels of more than one probe are fixed-point lines
//! ([`super::fixed_line16`]); the others (one probe, or a line out of the
//! fixed-point range) take the float probes, where each lane does the
//! operations of `probe_at`, the probe and `Accum::mean_to_rgba8` in the
//! same order. Either way every pixel is bit-identical to the scalar fixed
//! path (tests/fast_path.rs).

use super::super::group::{self, FixedGroup};
use super::lines::probe_levels;
use crate::simd::{Avx512, Simd, V16, channel_bits};
use super::super::wrap::WrapAxis;
use super::AnisoKernel;
use super::fixed_line16::{lane_means16, level_lines16, line_rounds16, lines16, lines_inside};
use super::plans::Plans8;
use crate::texture::TexelDecode;
use std::arch::x86_64::*;

/// Sixteen f32 lanes: pixels 0..8 from `lo`, 8..16 from `hi`.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn join(lo: &[f32; 12], hi: &[f32; 12]) -> __m512 {
    unsafe {
        let l = _mm512_castps256_ps512(_mm256_loadu_ps(lo.as_ptr()));
        let h = _mm256_castps_pd(_mm256_loadu_ps(hi.as_ptr()));
        _mm512_castpd_ps(_mm512_insertf64x4::<1>(_mm512_castps_pd(l), h))
    }
}

/// A group's sum of kept probes, as RGBA i32 lanes in the order
/// [`V16::widen`] gives them.
struct Sums([__m512i; 4]);

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> AnisoKernel<'_, WU, WV, D> {
    /// The colours of the sixteen pixels planned in `lo` and `hi`, in
    /// pixel order, in the `steps` that [`super::lines::line_steps`] gave them.
    ///
    /// # Safety
    /// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    pub(super) unsafe fn probe_lines16<S: Simd>(
        &self,
        simd: S,
        avx512: Avx512,
        lo: &Plans8,
        hi: &Plans8,
        steps: u32,
    ) -> [u32; 16] {
        let v16 = avx512.v16();
        // SAFETY (every block): this function runs with AVX-512 F and BW,
        // and the arrays hold twelve lanes, of which join reads eight.
        unsafe {
            let (u, v) = (join(&lo.u, &hi.u), join(&lo.v, &hi.v));
            let (span_u, span_v) = (join(&lo.span_u, &hi.span_u), join(&lo.span_v, &hi.span_v));
            let step = join(&lo.step, &hi.step);
            let last_probe = _mm512_cvttps_epi32(join(&lo.last_probe, &hi.last_probe));
            let (level, w) = (lo.level[0], group::weight_units(v16, join(&lo.weight, &hi.weight)));
            if steps == 1 {
                // One probe each, at uv (a zero span): its mean,
                // trunc(x / 128 + 0.5) of a 15-bit channel x, is exactly
                // the rounding (x + 64) >> 7 of to_rgba8.
                return self.probes16(v16, level, u, v, w).to_rgba8();
            }
            // Pixels of more than one probe are fixed-point lines, unless a
            // line leaves the limits; the others take the float probes
            // below, as the scalar path does.
            let t = &self.texels;
            let (first, second) = level_lines16(t, level, |l| lines16(t, l, u, v, span_u, span_v, step));
            let several = _mm512_cmpgt_epi32_mask(last_probe, _mm512_setzero_si512());
            let lines = several & lines_inside(&first, &second);
            let mut fixed = [0; 16];
            if lines != 0 {
                let keep = |i: i32| lines & _mm512_cmpge_epi32_mask(last_probe, _mm512_set1_epi32(i));
                let (a, b) = line_rounds16(simd, avx512, t, first, second, steps, keep);
                // line_mean's factor 1 / (N * 2^14): the plan's 1 / (N * 128)
                // times 2^-7, exactly.
                let scale = _mm512_mul_ps(join(&lo.scale, &hi.scale), _mm512_set1_ps(1.0 / 128.0));
                fixed = lane_means16(&a, &b, join(&lo.weight, &hi.weight), scale);
                if lines == 0xffff {
                    return fixed;
                }
            }
            let mut sums = Sums([_mm512_setzero_si512(); 4]);
            // probe_at: uv + span * (i * step - 0.5), the index capped at
            // each pixel's last probe as the slots cap it.
            let at = |i: i32| {
                let index = _mm512_min_epi32(_mm512_set1_epi32(i), last_probe);
                let s = _mm512_sub_ps(_mm512_mul_ps(_mm512_cvtepi32_ps(index), step), _mm512_set1_ps(0.5));
                (_mm512_add_ps(u, _mm512_mul_ps(span_u, s)), _mm512_add_ps(v, _mm512_mul_ps(span_v, s)))
            };
            for i in 0..steps as i32 {
                let (u, v) = at(i);
                // Pixel j keeps probe i when i <= its last probe.
                let keep = _mm512_cmpge_epi32_mask(last_probe, _mm512_set1_epi32(i));
                sums.add(v16, probe_levels(v16, &self.texels, level, w, u, v), keep);
            }
            let float = sums.mean_to_rgba8(join(&lo.scale, &hi.scale));
            std::array::from_fn(|k| if lines & (1 << k) != 0 { fixed[k] } else { float[k] })
        }
    }
}

impl Sums {
    /// Adds the pixels of `h` whose bit in `keep` is set.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    unsafe fn add(&mut self, v16: V16, h: FixedGroup<V16>, keep: __mmask16) {
        let [a, b] = h.parts();
        let wide = v16.widen(a, b);
        for (r, (s, x)) in self.0.iter_mut().zip(wide).enumerate() {
            *s = _mm512_mask_add_epi32(*s, channel_bits(keep, r as u16), *s, x);
        }
    }

    /// `Accum::mean_to_rgba8` of each pixel with its factor in lane `j`
    /// of `scale` (`1 / (N * 128)`): the same operations per channel.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw")]
    unsafe fn mean_to_rgba8(self, scale: __m512) -> [u32; 16] {
        let mean = |r: i32| {
            let of_pixel = _mm512_setr_epi32(r, r, r, r, r + 4, r + 4, r + 4, r + 4, r + 8, r + 8, r + 8, r + 8, r + 12, r + 12, r + 12, r + 12);
            let f = _mm512_mul_ps(_mm512_cvtepi32_ps(self.0[r as usize]), _mm512_permutexvar_ps(of_pixel, scale));
            _mm512_cvttps_epi32(_mm512_add_ps(f, _mm512_set1_ps(0.5)))
        };
        // Per 128-bit lane b: pixels 4b, 4b + 1 | 4b + 2, 4b + 3 as i16,
        // then all four as bytes, in pixel order.
        let (m0, m1, m2, m3) = (mean(0), mean(1), mean(2), mean(3));
        let px = _mm512_packus_epi16(_mm512_packs_epi32(m0, m1), _mm512_packs_epi32(m2, m3));
        // SAFETY: same size; every bit pattern is valid.
        unsafe { std::mem::transmute::<__m512i, [u32; 16]>(px) }
    }
}
