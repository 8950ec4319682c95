//! The four mip filters sixteen pixels at a time with AVX-512 (run-time
//! chosen, see [`super::super::wide16`]).
//!
//! A group of sixteen pixels that all read the same levels (the rule of
//! `group_levels`, here in mask form) is one [`bilinear16`] (or
//! [`nearest16`]) per level and one lerp; any
//! other group is two groups of eight, as the AVX2 path takes them. The
//! LODs are [`lambda16`]'s, the eight-lane [`lambda8`]'s operations on
//! sixteen lanes, so every lane does the scalar fixed path's operations in
//! the same order (tests/fast_path.rs).

use crate::simd::Sse41;
use super::super::run::{RUN_LEN, Run};
use super::super::wide8::{lambda8, store8};
use super::super::wide16::{Hex, bilinear16, halves, lambda16, nearest16, store16, weight_units16};
use super::super::wrap::WrapAxis;
use super::{GroupLevels, MipKernel};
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
    pub(super) unsafe fn run_wide16(&self, sse: Sse41, run: &Run, out: &mut [u32]) {
        let n = run.len().min(out.len());
        for k in (0..n.min(run.padded_len())).step_by(16) {
            // SAFETY (every block): this function runs with AVX2 and AVX-512.
            if n - k <= 8 {
                let lo = unsafe { lambda8(&self.lod, self.size, run, k) };
                // A last group of at most eight pixels: eight lanes do.
                let mut rgba = [0; 8];
                unsafe {
                    self.group8(sse, run, k, lo, &mut rgba);
                    store8(&mut out[k..n], &rgba);
                }
                continue;
            }
            // All sixteen LODs at once; when a lane is a special case,
            // the halves as lambda8 gives them (one of them None).
            let (lo, hi) = match unsafe { lambda16(&self.lod, self.size, run, k) } {
                Some(lam) => {
                    if let Some(rgba) = unsafe { self.uniform16(run, k, lam) } {
                        unsafe { store16(&mut out[k..n], &rgba) };
                        continue;
                    }
                    let (lo, hi) = halves(lam);
                    (Some(lo), Some(hi))
                }
                None => unsafe { (lambda8(&self.lod, self.size, run, k), lambda8(&self.lod, self.size, run, k + 8)) },
            };
            let mut rgba = [0; 16];
            let (first, second) = rgba.split_at_mut(8);
            unsafe {
                self.group8(sse, run, k, lo, first);
                self.group8(sse, run, k + 8, hi, second);
            }
            unsafe { store16(&mut out[k..n], &rgba) };
        }
    }

    /// Pixels `k..k + 16` with clamped LODs `lam` when all read the same
    /// levels, or (linear mip filters) straddle one level: every pixel
    /// minified and reading the pair `(l, l + 1)` or `(l + 1, l + 2)`. A
    /// straddling group is three texel filters (levels `l`, `l + 1`,
    /// `l + 2`) instead of the eight- and four-lane groups; each pixel picks
    /// its two and lerps them by its own weight, so it gets the scalar
    /// path's operations. Else `None`.
    ///
    /// # Safety
    /// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    unsafe fn uniform16(&self, run: &Run, k: usize, lam: __m512) -> Option<[u32; 16]> {
        let last = self.texels.last_level();
        // SAFETY: this function runs with AVX-512 F and BW.
        let levels = unsafe { group_levels16::<LINEAR_MIP>(lam, last) }?;
        let sixteen = |c: &[f32; RUN_LEN]| c.get(k..k + 16).map(|s| unsafe { _mm512_loadu_ps(s.as_ptr()) });
        let (u, v) = (sixteen(&run.u)?, sixteen(&run.v)?);
        // A pixel's lerp weight: min(lam, last) - its first level.
        let weight = |level: __m512| unsafe {
            weight_units16(_mm512_sub_ps(_mm512_min_ps(lam, _mm512_set1_ps(last as f32)), level))
        };
        // SAFETY (every block): this function runs with AVX-512 F and BW.
        let texels = match levels {
            Levels16::Same(GroupLevels::One(l)) => unsafe { self.texel16(l, u, v) },
            Levels16::Same(GroupLevels::Pair(l)) => unsafe {
                self.texel16(l, u, v).lerp(self.texel16(l + 1, u, v), weight(_mm512_set1_ps(l as f32)))
            },
            Levels16::Straddle { first: l, upper, level } => unsafe {
                let (a, b, c) = (self.texel16(l, u, v), self.texel16(l + 1, u, v), self.texel16(l + 2, u, v));
                a.select(b, upper).lerp(b.select(c, upper), weight(_mm512_cvtepi32_ps(level)))
            },
        };
        Some(unsafe { texels.to_rgba8() })
    }

    /// The texel filter of level `l` for sixteen pixels.
    ///
    /// # Safety
    /// The CPU must have AVX2, AVX-512 F and AVX-512 BW.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    unsafe fn texel16(&self, l: usize, u: __m512, v: __m512) -> Hex {
        let t = &self.texels;
        // SAFETY: this function runs with AVX2 and AVX-512 F and BW.
        unsafe {
            if LINEAR_TEXEL { bilinear16(t, t.level(l), u, v) } else { Hex::from_texels(nearest16(t, t.level(l), u, v)) }
        }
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
    Straddle { first: usize, upper: __mmask16, level: __m512i },
}

/// [`group_levels`] of sixteen clamped LODs in mask form: the same rule
/// and the same answer (lambda8's LODs are finite, so the scalar form's
/// comparisons and truncations are these lane by lane). Where that says
/// the pixels differ, a linear mip group that straddles one level is
/// [`Levels16::Straddle`].
///
/// # Safety
/// The CPU must have AVX-512 F and BW.
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
unsafe fn group_levels16<const LINEAR_MIP: bool>(lam: __m512, last: usize) -> Option<Levels16> {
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
