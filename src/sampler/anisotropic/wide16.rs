//! The anisotropic probes sixteen lanes at a time with AVX-512 (run-time
//! chosen, see [`super::super::wide16`]), packed across pixels.
//!
//! A pixel's probes fill a slot of 4, 8 or 16 lanes (the smallest that
//! holds them), and consecutive pixels whose probes read the same levels
//! share one sixteen-lane group: four pixels of up to four probes, two of
//! up to eight, or one of up to sixteen. So the near, nearly isotropic
//! part of a surface costs a quarter of a group per pixel, not a group.
//! Each lane does the operations of `probe_at` and the scalar probe in the
//! same order, and each slot's sum and mean are the scalar fixed path's,
//! so every pixel is bit-identical to it (tests/fast_path.rs).

use super::super::fixed::Accum;
use super::super::run::Run;
use super::super::wide16::{Hex, bilinear16, weight_units16};
use super::super::wrap::WrapAxis;
use super::wide8::Plans8;
use super::AnisoKernel;
use crate::texture::TexelDecode;
use std::arch::x86_64::*;

/// The levels a pixel's probes read, from its clamped LOD (as the scalar
/// probe decides): level 0 bilinear when magnified, one level at the end
/// of the chain, else levels `l` and `l + 1` lerped by `weight`.
#[derive(Clone, Copy, PartialEq)]
enum Levels {
    Base,
    Last(usize),
    Pair(usize),
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> AnisoKernel<'_, WU, WV, D> {
    /// The levels and level weight of clamped LOD `lambda`.
    #[inline(always)]
    fn levels(&self, lambda: f32) -> (Levels, f32) {
        if lambda <= 0.0 {
            return (Levels::Base, 0.0);
        }
        let last = self.texels.last_level();
        let lam = lambda.min(last as f32);
        let lvl = lam as usize;
        if lvl >= last { (Levels::Last(lvl), 0.0) } else { (Levels::Pair(lvl), lam - lvl as f32) }
    }

    /// Pixels `k..k + 8` of the run with plans `p` into `out`, in packed
    /// sixteen-lane groups (module docs).
    ///
    /// # Safety
    /// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    pub(super) unsafe fn run_avx512(&self, run: &Run, k: usize, p: &Plans8, out: &mut [u32]) {
        let slot_width = |probes: u32| if probes <= 4 { 4 } else if probes <= 8 { 8 } else { 16 };
        let mut j = 0;
        while j < out.len().min(8) {
            let (levels, _) = self.levels(p.lambda[j]);
            let width = slot_width(p.plan[j].probes);
            let mut count = 1;
            while count < 16 / width
                && j + count < out.len().min(8)
                && p.plan[j + count].probes as usize <= width
                && self.levels(p.lambda[j + count]).0 == levels
            {
                count += 1;
            }
            let pixels: [usize; 4] = std::array::from_fn(|s| k + j + s.min(count - 1));
            // SAFETY: this function runs with AVX-512 F and BW.
            let rgba = unsafe { self.probe_group(run, &pixels, p, k, count, width, levels) };
            // Element by element: a copy of a variable length is a memmove call.
            for (o, c) in out[j..].iter_mut().zip(&rgba[..count]) {
                *o = *c;
            }
            j += count;
        }
    }

    /// One sixteen-lane group: slot `s` (of `count`, `width` lanes each)
    /// holds the probes of run pixel `pixels[s]`, whose plan is
    /// `p.plan[pixels[s] - k]`; all of them read `levels`. Returns the
    /// pixels' colours (the first `count` are meaningful).
    ///
    /// # Safety
    /// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    unsafe fn probe_group(
        &self,
        run: &Run,
        pixels: &[usize; 4],
        p: &Plans8,
        k: usize,
        count: usize,
        width: usize,
        levels: Levels,
    ) -> [u32; 4] {
        // Per slot: uv, span, step = 1 / (N - 1) (0 for one probe, which
        // sits at uv itself as the scalar filter samples it), the last
        // probe index and the level weight; unused slots repeat the last.
        let mut slots = [[0f32; 4]; 7];
        let mut plans = [&p.plan[0]; 4];
        for (s, &i) in pixels.iter().enumerate() {
            let q = &p.plan[i - k];
            plans[s] = q;
            let uv = run.uv(i);
            let step = if q.probes > 1 { 1.0 / (q.probes - 1) as f32 } else { 0.0 };
            let weight = self.levels(p.lambda[i - k]).1;
            let values = [uv.x, uv.y, q.span.x, q.span.y, step, (q.probes - 1) as f32, weight];
            for (slot, value) in slots.iter_mut().zip(values) {
                slot[s] = value;
            }
        }
        // Lane l serves slot l / width as its probe l % width.
        let lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        let slot = _mm512_srlv_epi32(lane, _mm512_set1_epi32(width.trailing_zeros() as i32));
        let within = _mm512_and_si512(lane, _mm512_set1_epi32(width as i32 - 1));
        // SAFETY: plain 16-byte loads of a local array.
        let spread = |v: &[f32; 4]| _mm512_permutexvar_ps(slot, _mm512_castps128_ps512(unsafe { _mm_loadu_ps(v.as_ptr()) }));
        let [bu, bv, su, sv, step, last_probe, weight] = &slots;
        // probe_at: uv + span * (i * step - 0.5), per component, same order.
        let i = _mm512_cvtepi32_ps(_mm512_min_epi32(within, _mm512_cvttps_epi32(spread(last_probe))));
        let s = _mm512_sub_ps(_mm512_mul_ps(i, spread(step)), _mm512_set1_ps(0.5));
        let u = _mm512_add_ps(spread(bu), _mm512_mul_ps(spread(su), s));
        let v = _mm512_add_ps(spread(bv), _mm512_mul_ps(spread(sv), s));
        let t = &self.texels;
        // SAFETY (every block below): this function runs with AVX-512 F and BW.
        let probes: Hex = unsafe {
            match levels {
                Levels::Base => bilinear16(t, t.level(0), u, v),
                Levels::Last(l) => bilinear16(t, t.level(l), u, v),
                Levels::Pair(l) => {
                    let w = weight_units16(spread(weight));
                    bilinear16(t, t.level(l), u, v).lerp(bilinear16(t, t.level(l + 1), u, v), w)
                }
            }
        };
        // Lane l counts when l % width < its pixel's probe count.
        let keep = (0..count).fold(0u32, |m, s| m | (((1u32 << plans[s].probes) - 1) << (s * width))) as u16;
        let sums = unsafe { probes.block_sums(keep) };
        let block = |b: usize| Accum(unsafe { Hex::block(sums, b) });
        let add = |a: Accum, b: Accum| Accum(_mm_add_epi32(a.0, b.0));
        let mut rgba = [0u32; 4];
        for (s, out) in rgba.iter_mut().enumerate().take(count) {
            let sum = match width {
                4 => block(s),
                8 => add(block(2 * s), block(2 * s + 1)),
                _ => add(add(block(0), block(1)), add(block(2), block(3))),
            };
            *out = sum.mean_to_rgba8(plans[s].probes);
        }
        rgba
    }
}
