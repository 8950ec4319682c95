//! The four GL mip filters: nearest or bilinear texels, in the nearest level
//! or lerped between the two nearest (GL 4.6 section 8.14.3).

use super::SampleKernel;
use super::lod::UvDerivatives;
use super::run::{GroupCoords, GroupOp, RUN_LEN, Run, each_group, each_pixel};
use super::texels::{Arith, Colors, FixedArith, FloatArith, GROUP, Group, LevelField, OnLanes, Slopes, Texels, per_lane};
use super::wrap::WrapAxis;
use super::LodParams;
use crate::simd::Simd;
#[cfg(target_arch = "x86_64")]
use super::group::{self, FixedGroup};
#[cfg(target_arch = "x86_64")]
use crate::simd::{Avx2, Avx512, Sse41, Vector};
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::__m256;
use crate::texture::TexelDecode;
use glam::{Vec2, Vec4};

#[cfg(target_arch = "x86_64")]
mod wide16;

/// A mip filter. `LINEAR_TEXEL`: bilinear texels (else nearest);
/// `LINEAR_MIP`: lerp two levels (else the nearest level). So
/// `<false, false>` is mip_point, `<true, false>` mip_bilinear,
/// `<false, true>` mip_linear and `<true, true>` trilinear.
pub struct MipKernel<'a, WU, WV, D, const LINEAR_TEXEL: bool, const LINEAR_MIP: bool> {
    pub(crate) texels: Texels<'a, WU, WV, D>,
    pub(crate) lod: LodParams,
    pub(crate) size: Vec2,
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode, const LINEAR_TEXEL: bool, const LINEAR_MIP: bool>
    SampleKernel for MipKernel<'_, WU, WV, D, LINEAR_TEXEL, LINEAR_MIP>
{
    const PADDED_TAIL: bool = true;

    #[inline(always)]
    fn sample(&self, uv: Vec2, d: &UvDerivatives) -> Vec4 {
        self.filter::<FloatArith>(uv, d)
    }

    #[inline(always)]
    fn slope(&self, uv: Vec2, d: &UvDerivatives) -> Vec2 {
        Self::in_levels(&Slopes::new(&self.texels), uv, self.lambda(d))
    }

    #[inline(always)]
    fn values_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec4; RUN_LEN]) {
        // FloatArith's output is its value (`finish` is the identity).
        each_group(run, out, InLevels { kernel: self, field: OnLanes(Colors::<_, _, _, FloatArith>::new(&self.texels), simd) });
    }

    #[inline(always)]
    fn slopes_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec2; RUN_LEN]) {
        each_group(run, out, InLevels { kernel: self, field: OnLanes(Slopes::new(&self.texels), simd) });
    }

    #[inline(always)]
    fn shade_run_scalar(&self, run: &Run, out: &mut [u32]) {
        if D::BYTES_ARE_LINEAR {
            each_pixel(run, out, |uv, d| self.filter::<FixedArith>(uv, d));
        } else {
            super::shade_run_f32(self, run, out);
        }
    }

    #[inline(always)]
    fn shade_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [u32]) {
        #[cfg(target_arch = "x86_64")]
        if let (true, Some(sse)) = (D::BYTES_ARE_LINEAR, simd.sse41()) {
            if let Some(avx2) = simd.avx2() {
                // SAFETY: the Avx2 token proves the CPU has AVX2.
                return unsafe { self.run_wide8(sse, avx2, simd.avx512(), run, out) };
            }
            // SAFETY: the Sse41 token proves the CPU has SSE4.1.
            return unsafe { self.run_wide(sse, run, out) };
        }
        let _ = simd;
        self.shade_run_scalar(run, out);
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode, const LINEAR_TEXEL: bool, const LINEAR_MIP: bool>
    MipKernel<'_, WU, WV, D, LINEAR_TEXEL, LINEAR_MIP>
{
    /// The filter over a run in groups of four pixels: when the four are
    /// all magnified, or all use the same level (pair), their texels go
    /// through [`group`]'s filters together; otherwise, and for the last
    /// `n % 4` pixels, the scalar fixed-point filter. Both give the same
    /// bits.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "sse4.1")]
    fn run_wide(&self, sse: Sse41, run: &Run, out: &mut [u32]) {
        let n = run.len().min(out.len());
        let groups = n / 4 * 4;
        for (g, o) in out[..groups].chunks_exact_mut(4).enumerate() {
            self.group4(sse, run, 4 * g, None, o);
        }
        for (k, o) in out.iter_mut().enumerate().take(n).skip(groups) {
            *o = self.filter::<FixedArith<Sse41>>(run.uv(k), &run.derivatives(k));
        }
    }

    /// Pixels `k..k + 4` into `o`, with their clamped LODs when already
    /// known (else computed here).
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "sse4.1")]
    fn group4(&self, sse: Sse41, run: &Run, k: usize, lam: Option<[f32; 4]>, o: &mut [u32]) {
        let v = sse.v4();
        let lam = match lam.or_else(|| group::lambda(v, &self.lod, self.size, run, k).map(|l| v.to_fa(l))) {
            Some(l) => l,
            None => std::array::from_fn(|i| self.lod.lambda_texels(run.derivatives(k + i).to_texels(self.size))),
        };
        let (u, vc) = group::uv(v, run, k);
        match self.uniform(v, v.set_f(lam), u, vc) {
            Some(vals) => o.copy_from_slice(&vals.to_rgba8()),
            None => {
                for (i, o) in o.iter_mut().enumerate() {
                    *o = self.filter_at::<FixedArith<Sse41>>(run.uv(k + i), lam[i]);
                }
            }
        }
    }

    /// [`Self::run_wide`] eight pixels at a time: a group whose eight
    /// pixels are all magnified or share a level (pair) goes through the
    /// eight-lane filters; any other as two groups of four with the LODs
    /// already computed. With AVX-512 they go sixteen pixels at a time
    /// instead ([`Self::run_wide16`]). The same bits as the four-lane form.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn run_wide8(&self, sse: Sse41, avx2: Avx2, avx512: Option<Avx512>, run: &Run, out: &mut [u32]) {
        if let Some(avx512) = avx512 {
            // SAFETY: the Avx512 token proves AVX-512 F and BW.
            return unsafe { self.run_wide16(sse, avx2, avx512, run, out) };
        }
        // SAFETY: this function runs with AVX2.
        unsafe { self.run_wide8_groups(sse, avx2, run, out) };
    }

    /// [`Self::run_wide8`]'s groups of eight, the last one over the run's
    /// padding ([`Run::pad_tail`]).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn run_wide8_groups(&self, sse: Sse41, avx2: Avx2, run: &Run, out: &mut [u32]) {
        let n = run.len().min(out.len());
        let v = avx2.v8();
        for k in (0..n.min(run.padded_len())).step_by(8) {
            let mut rgba = [0; 8];
            // SAFETY: this function runs with AVX2.
            unsafe { self.group8(sse, avx2, run, k, group::lambda(v, &self.lod, self.size, run, k), &mut rgba) };
            v.store(&mut out[k..n], &rgba);
        }
    }

    /// Pixels `k..k + 8` into `o` with their clamped LODs `lam8` (`None`
    /// when a lane needs a special case): eight lanes at once when they all
    /// read the same levels, else as two groups of four.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn group8(&self, sse: Sse41, avx2: Avx2, run: &Run, k: usize, lam8: Option<__m256>, o: &mut [u32]) {
        let v = avx2.v8();
        if let Some(l8) = lam8 {
            let (u, vc) = group::uv(v, run, k);
            if let Some(vals) = self.uniform(v, l8, u, vc) {
                o.copy_from_slice(&vals.to_rgba8());
                return;
            }
        }
        let lam = lam8.map(|l| v.to_fa(l));
        let (lo, hi) = o.split_at_mut(4);
        self.group4(sse, run, k, lam.map(|l| [l[0], l[1], l[2], l[3]]), lo);
        self.group4(sse, run, k + 4, lam.map(|l| [l[4], l[5], l[6], l[7]]), hi);
    }

    /// A group with clamped LODs `lam` when all its pixels are magnified or
    /// share the level (pair) the filter reads; else `None`.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn uniform<V: Vector>(&self, v: V, lam: V::F, u: V::F, vc: V::F) -> Option<FixedGroup<V>> {
        let last = self.texels.last_level();
        Some(match group_levels::<LINEAR_MIP>(v.to_fa(lam).as_ref(), last)? {
            GroupLevels::One(l) => self.texel_group(v, l, u, vc),
            GroupLevels::Pair(l) => {
                let w = group::weight_units(v, v.sub(v.min(lam, v.splat(last as f32)), v.splat(l as f32)));
                self.texel_group(v, l, u, vc).lerp(self.texel_group(v, l + 1, u, vc), w)
            }
        })
    }

    /// The texel filter of level `l` for a group.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn texel_group<V: Vector>(&self, v: V, l: usize, u: V::F, vc: V::F) -> FixedGroup<V> {
        let t = &self.texels;
        if LINEAR_TEXEL {
            group::bilinear(v, t, t.level(l), u, vc)
        } else {
            FixedGroup::from_texels(v, group::nearest(v, t, t.level(l), u, vc))
        }
    }

    /// The filter in arithmetic `A` (GL 4.6 section 8.14.3 with the
    /// magnification switch at lambda = 0).
    #[inline(always)]
    fn filter<A: Arith>(&self, uv: Vec2, d: &UvDerivatives) -> A::Out {
        self.filter_at::<A>(uv, self.lod.lambda_texels(d.to_texels(self.size)))
    }

    /// The filter at a clamped LOD `lambda` (from [`LodParams::lambda_texels`]).
    /// The clamped LOD of a pixel with derivatives `d`.
    #[inline(always)]
    fn lambda(&self, d: &UvDerivatives) -> f32 {
        self.lod.lambda_texels(d.to_texels(self.size))
    }

    #[inline(always)]
    fn filter_at<A: Arith>(&self, uv: Vec2, lambda: f32) -> A::Out {
        A::finish(Self::in_levels(&Colors::<_, _, _, A>::new(&self.texels), uv, lambda))
    }

    /// [`Self::in_levels`] of a group of pixels: lanes that read the same
    /// levels go through them together ([`LevelField::bilinear_group`]);
    /// a group spanning more than two levels goes pixel by pixel.
    #[inline(always)]
    fn in_levels_group<F: LevelField>(f: &F, u: &Group<f32>, v: &Group<f32>, lambda: &Group<f32>) -> Group<F::Value> {
        let last = f.last_level();
        let plan: Group<(usize, Option<f32>)> = per_lane!(GROUP, k => Self::level_plan(lambda[k], last));
        let lo = plan.iter().map(|p| p.0).min().unwrap_or(0);
        let hi = plan.iter().map(|p| p.0 + p.1.is_some() as usize).max().unwrap_or(0);
        let at = |l: usize| if LINEAR_TEXEL { f.bilinear_group(l, u, v) } else { f.nearest_group(l, u, v) };
        match hi - lo {
            0 => at(lo),
            1 => {
                let (a, b) = (at(lo), at(hi));
                per_lane!(GROUP, k => match plan[k] {
                    (l, None) => if l == lo { a[k] } else { b[k] },
                    (_, Some(w)) => F::lerp(a[k], b[k], w),
                })
            }
            _ => per_lane!(GROUP, k => Self::in_levels(f, Vec2::new(u[k], v[k]), lambda[k])),
        }
    }

    /// The level a pixel with clamped LOD `lambda` reads and, for a lerp,
    /// the next level's weight: level 0 when magnified (the texel filter
    /// on level 0), the nearest level for nearest-level filters, else
    /// `trunc` of the LOD clamped to the chain and the next level by its
    /// fraction (the last level alone at or past the chain's end, as
    /// `LevelField::trilinear` reads).
    #[inline(always)]
    fn level_plan(lambda: f32, last: usize) -> (usize, Option<f32>) {
        if lambda <= 0.0 {
            return (0, None);
        }
        let lambda = lambda.min(last as f32);
        if !LINEAR_MIP {
            return (nearest_level(lambda), None);
        }
        let d = lambda as usize;
        if d >= last { (last, None) } else { (d, Some(lambda - d as f32)) }
    }

    /// The filter's level rule over any field (colours, height slopes) at
    /// a clamped LOD `lambda`.
    #[inline(always)]
    fn in_levels<F: LevelField>(f: &F, uv: Vec2, lambda: f32) -> F::Value {
        let at = |l: usize| if LINEAR_TEXEL { f.bilinear(l, uv) } else { f.nearest(l, uv) };
        match Self::level_plan(lambda, f.last_level()) {
            (l, None) => at(l),
            (l, Some(w)) => F::lerp(at(l), at(l + 1), w),
        }
    }
}

/// A mip kernel's level rule over `field` for each group of pixels.
struct InLevels<'k, 'a, WU, WV, D, F, const LINEAR_TEXEL: bool, const LINEAR_MIP: bool> {
    kernel: &'k MipKernel<'a, WU, WV, D, LINEAR_TEXEL, LINEAR_MIP>,
    field: F,
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode, F: LevelField, const LINEAR_TEXEL: bool, const LINEAR_MIP: bool> GroupOp
    for InLevels<'_, '_, WU, WV, D, F, LINEAR_TEXEL, LINEAR_MIP>
{
    type Out = F::Value;
    #[inline(always)]
    fn group(&self, g: &GroupCoords) -> Group<F::Value> {
        let k = self.kernel;
        let lambda = match self.field.group_lambda(&k.lod, k.size, g) {
            Some(l) => l,
            None => per_lane!(GROUP, i => k.lambda(&g.derivatives(i))),
        };
        MipKernel::<WU, WV, D, LINEAR_TEXEL, LINEAR_MIP>::in_levels_group(&self.field, &g.u, &g.v, &lambda)
    }
}

/// The level(s) a group of pixels reads together.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum GroupLevels {
    /// One level for every pixel (magnified: level 0; beyond the chain:
    /// the last level; nearest-level filters: the shared nearest level).
    One(usize),
    /// Levels `l` and `l + 1`, lerped by each pixel's LOD fraction.
    Pair(usize),
}

impl GroupLevels {
    /// What one pixel with clamped LOD `lambda` reads under a linear mip
    /// filter (a trilinear probe), and the lerp weight of a pair: level 0
    /// when magnified, the last level at or beyond the chain's end, else
    /// `l = trunc(min(lambda, last))` and `l + 1` by `min(lambda, last) - l`.
    #[inline(always)]
    pub(super) fn linear_mip(lambda: f32, last: usize) -> (Self, f32) {
        if lambda <= 0.0 {
            return (Self::One(0), 0.0);
        }
        let lam = lambda.min(last as f32);
        let lvl = lam as usize;
        if lvl >= last { (Self::One(lvl), 0.0) } else { (Self::Pair(lvl), lam - lvl as f32) }
    }
}

/// What a group with clamped LODs `lam` (from `LodParams`) reads, when all
/// its pixels read the same levels (GL 4.6 section 8.14.3 with the
/// magnification switch at 0, `lam` capped at the last level); `None` when
/// they differ and the group takes the per-pixel filter. The one rule for
/// the four- and eight-lane groups.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn group_levels<const LINEAR_MIP: bool>(lam: &[f32], last: usize) -> Option<GroupLevels> {
    if lam.iter().all(|&l| l <= 0.0) {
        return Some(GroupLevels::One(0));
    }
    if !lam.iter().all(|&l| l > 0.0) {
        return None;
    }
    let capped = |l: f32| l.min(last as f32);
    if LINEAR_MIP {
        // lam > 0, so the conversion is exact truncation.
        let lvl = capped(lam[0]) as usize;
        if !lam.iter().all(|&l| capped(l) as usize == lvl) {
            return None;
        }
        Some(if lvl >= last { GroupLevels::One(last) } else { GroupLevels::Pair(lvl) })
    } else {
        let lvl = nearest_level(capped(lam[0]));
        lam.iter().all(|&l| nearest_level(capped(l)) == lvl).then_some(GroupLevels::One(lvl))
    }
}

/// GL's nearest level for `lambda > 0`: `d = ceil(lambda + 0.5) - 1`
/// (level 0 up to lambda = 0.5).
#[inline(always)]
pub fn nearest_level(lambda: f32) -> usize {
    (super::wrap::ceil_positive(lambda + 0.5) as usize).saturating_sub(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_level_switches_at_half_integers() {
        assert_eq!(nearest_level(0.5), 0);
        assert_eq!(nearest_level(0.5001), 1);
        assert_eq!(nearest_level(1.5), 1);
        assert_eq!(nearest_level(1.5001), 2);
        assert_eq!(nearest_level(0.01), 0);
    }
}
