//! The four mip filters sixteen pixels at a time with AVX-512 (run-time
//! chosen through the [`Avx512`] token).
//!
//! A group of sixteen pixels that all read the same levels (the rule of
//! `group_levels`, here in mask form) is one sixteen-lane texel filter per
//! level and one lerp; a linear mip group straddling one level is three
//! filters and a per-pixel select; any other group is two groups of eight,
//! as the AVX2 path takes them. Every lane does the scalar fixed path's
//! operations in the same order (tests/fast_path.rs).

use super::super::group::{self, FixedGroup};
use super::super::run::Run;
use super::super::wrap::WrapAxis;
use super::{GroupLevels, MipKernel};
use crate::simd::{Avx2, Avx512, Sse41, V16, Vector};
use crate::texture::TexelDecode;
use std::arch::x86_64::*;

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode, const LINEAR_TEXEL: bool, const LINEAR_MIP: bool>
    MipKernel<'_, WU, WV, D, LINEAR_TEXEL, LINEAR_MIP>
{
    /// The run in groups of sixteen pixels (module docs), the last one
    /// over the run's padding ([`Run::pad_tail`]).
    ///
    /// # Safety
    /// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    pub(super) unsafe fn run_wide16(&self, sse: Sse41, avx2: Avx2, avx512: Avx512, run: &Run, out: &mut [u32]) {
        let n = run.len().min(out.len());
        let (v8, v) = (avx2.v8(), avx512.v16());
        for k in (0..n.min(run.padded_len())).step_by(16) {
            // SAFETY (every block): this function runs with AVX2 and AVX-512.
            if n - k <= 8 {
                // A last group of at most eight pixels: eight lanes do.
                let mut rgba = [0; 8];
                unsafe { self.group8(sse, avx2, run, k, group::lambda(v8, &self.lod, self.size, run, k), &mut rgba) };
                v8.store(&mut out[k..n], &rgba);
                continue;
            }
            // All sixteen LODs at once; when a lane is a special case,
            // the halves as the eight-lane LOD gives them (one of them None).
            let (lo, hi) = match group::lambda(v, &self.lod, self.size, run, k) {
                Some(lam) => {
                    if let Some(rgba) = self.uniform16(v, run, k, lam) {
                        v.store(&mut out[k..n], &rgba);
                        continue;
                    }
                    let (lo, hi) = v.halves(lam);
                    (Some(lo), Some(hi))
                }
                None => (
                    group::lambda(v8, &self.lod, self.size, run, k),
                    group::lambda(v8, &self.lod, self.size, run, k + 8),
                ),
            };
            let mut rgba = [0; 16];
            let (first, second) = rgba.split_at_mut(8);
            unsafe {
                self.group8(sse, avx2, run, k, lo, first);
                self.group8(sse, avx2, run, k + 8, hi, second);
            }
            v.store(&mut out[k..n], &rgba);
        }
    }

    /// Pixels `k..k + 16` with clamped LODs `lam` when all read the same
    /// levels, or (linear mip filters) straddle one level: every pixel
    /// minified and reading the pair `(l, l + 1)` or `(l + 1, l + 2)`. A
    /// straddling group is three texel filters (levels `l`, `l + 1`,
    /// `l + 2`) instead of the eight- and four-lane groups; each pixel picks
    /// its two and lerps them by its own weight, so it gets the scalar
    /// path's operations. Else `None`.
    #[inline(always)]
    fn uniform16(&self, v: V16, run: &Run, k: usize, lam: __m512) -> Option<[u32; 16]> {
        let last = self.texels.last_level();
        let levels = group_levels16::<LINEAR_MIP>(v, lam, last)?;
        let (u, vc) = group::uv(v, run, k);
        // A pixel's lerp weight: min(lam, last) - its first level.
        let capped = v.min(lam, v.splat(last as f32));
        let texels = match levels {
            Levels16::Same(GroupLevels::One(l)) => self.texel_group(v, l, u, vc),
            Levels16::Same(GroupLevels::Pair(l)) => {
                let w = group::weight_units(v, v.sub(capped, v.splat(l as f32)));
                self.texel_group(v, l, u, vc).lerp(self.texel_group(v, l + 1, u, vc), w)
            }
            Levels16::Straddle { first: l, upper, level } => {
                let w = group::weight_units(v, v.sub(capped, v.to_float(level)));
                let (a, b, c) = (self.texel_group(v, l, u, vc), self.texel_group(v, l + 1, u, vc), self.texel_group(v, l + 2, u, vc));
                let lower = FixedGroup::from_parts(v, v.select_pixels(a.parts(), b.parts(), upper));
                let higher = FixedGroup::from_parts(v, v.select_pixels(b.parts(), c.parts(), upper));
                lower.lerp(higher, w)
            }
        };
        Some(texels.to_rgba8())
    }
}

/// What a sixteen-pixel group reads (see [`group_levels16`]).
#[derive(Clone, Copy)]
enum Levels16 {
    /// The same level (pair) for every pixel, as `group_levels` says.
    Same(GroupLevels),
    /// A linear mip filter's minified pixels straddling a level: pixel
    /// `j` reads the pair `(level[j], level[j] + 1)`, which is
    /// `(first + 1, first + 2)` where bit `j` of `upper` is set, else
    /// `(first, first + 1)`; `first + 2` is at most the last level.
    Straddle { first: usize, upper: u16, level: __m512i },
}

/// [`group_levels`] of sixteen clamped LODs in mask form: the same rule
/// and the same answer (lambda8's LODs are finite, so the scalar form's
/// comparisons and truncations are these lane by lane). Where that says
/// the pixels differ, a linear mip group that straddles one level is
/// [`Levels16::Straddle`].
///
/// The `V16` token proves AVX-512 F and BW for the intrinsics.
#[inline(always)]
fn group_levels16<const LINEAR_MIP: bool>(_: V16, lam: __m512, last: usize) -> Option<Levels16> {
    // SAFETY: value operations of AVX-512 F and BW (the token above).
    unsafe { group_levels16_in::<LINEAR_MIP>(lam, last) }
}

/// [`group_levels16`]'s body.
///
/// # Safety
/// The CPU must have AVX-512 F and BW.
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
unsafe fn group_levels16_in<const LINEAR_MIP: bool>(lam: __m512, last: usize) -> Option<Levels16> {
    let zero = _mm512_setzero_ps();
    if _mm512_cmp_ps_mask::<_CMP_LE_OQ>(lam, zero) == 0xffff {
        return Some(Levels16::Same(GroupLevels::One(0)));
    }
    if _mm512_cmp_ps_mask::<_CMP_GT_OQ>(lam, zero) != 0xffff {
        return None;
    }
    let capped = _mm512_min_ps(lam, _mm512_set1_ps(last as f32));
    // lam > 0, so truncation is `as usize`; nearest_level is
    // ceil_positive(x + 0.5) - 1 (at least 0).
    let level = if LINEAR_MIP {
        _mm512_cvttps_epi32(capped)
    } else {
        let x = _mm512_add_ps(capped, _mm512_set1_ps(0.5));
        let t = _mm512_cvttps_epi32(x);
        let up = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(_mm512_cvtepi32_ps(t), x);
        let ceil = _mm512_mask_add_epi32(t, up, t, _mm512_set1_epi32(1));
        _mm512_max_epi32(_mm512_sub_epi32(ceil, _mm512_set1_epi32(1)), _mm512_setzero_si512())
    };
    let first = _mm512_permutexvar_epi32(_mm512_setzero_si512(), level);
    if _mm512_cmpeq_epi32_mask(level, first) != 0xffff {
        if !LINEAR_MIP {
            return None;
        }
        // lam > 0 everywhere (checked above), so every level is >= 0.
        let l = _mm512_reduce_min_epi32(level);
        let lower = _mm512_cmpeq_epi32_mask(level, _mm512_set1_epi32(l));
        let upper = _mm512_cmpeq_epi32_mask(level, _mm512_set1_epi32(l + 1));
        let first = l as usize;
        return ((lower | upper) == 0xffff && first + 2 <= last).then_some(Levels16::Straddle { first, upper, level });
    }
    let lvl = _mm_cvtsi128_si32(_mm512_castsi512_si128(level)) as usize;
    Some(Levels16::Same(if LINEAR_MIP && lvl < last {
        GroupLevels::Pair(lvl)
    } else if LINEAR_MIP {
        GroupLevels::One(last)
    } else {
        GroupLevels::One(lvl)
    }))
}
