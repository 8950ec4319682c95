//! Level-0 filters without mips: point (GL NEAREST) and bilinear (GL LINEAR).

use super::SampleKernel;
use super::lod::UvDerivatives;
use super::run::{RUN_LEN, Run, by_groups_from, each_group, each_pixel};
use super::texels::{Arith, Colors, FixedArith, FloatArith, Level0, LevelField, OnLanes, Slopes, Texels};
use super::wrap::WrapAxis;
#[cfg(target_arch = "x86_64")]
use super::group;
#[cfg(target_arch = "x86_64")]
use crate::simd::{Avx2, Sse41, Vector};
use crate::simd::{PairMath, Portable, Simd};
use crate::texture::TexelDecode;
use glam::{Vec2, Vec4};

/// Nearest texel of level 0, whatever the footprint (pixelizes when
/// magnified, aliases when minified).
pub struct PointKernel<'a, WU, WV, D>(pub(crate) Texels<'a, WU, WV, D>);

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> SampleKernel for PointKernel<'_, WU, WV, D> {
    #[inline(always)]
    fn sample(&self, uv: Vec2, _: &UvDerivatives) -> Vec4 {
        self.0.nearest(0, uv)
    }

    #[inline(always)]
    fn slope(&self, uv: Vec2, _: &UvDerivatives) -> Vec2 {
        Slopes::new(&self.0).nearest(0, uv)
    }

    #[inline(always)]
    fn slopes_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec2; RUN_LEN]) {
        each_group(run, out, Level0::<_, false>(OnLanes(Slopes::new(&self.0), simd)));
    }

    #[inline(always)]
    fn values_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec4; RUN_LEN]) {
        each_group(run, out, Level0::<_, false>(OnLanes(Colors::<_, _, _, FloatArith>::new(&self.0), simd)));
    }

    #[inline(always)]
    fn shade_run_scalar(&self, run: &Run, out: &mut [u32]) {
        level0_scalar::<false, _, _, _, _>(self, &self.0, run, out);
    }

    #[inline(always)]
    fn shade_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [u32]) {
        level0_run::<false, _, _, _, _, _>(self, simd, &self.0, run, out);
    }
}

/// Bilinear of level 0, whatever the footprint (blurs when magnified,
/// aliases when minified).
pub struct BilinearKernel<'a, WU, WV, D>(pub(crate) Texels<'a, WU, WV, D>);

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> SampleKernel for BilinearKernel<'_, WU, WV, D> {
    #[inline(always)]
    fn sample(&self, uv: Vec2, _: &UvDerivatives) -> Vec4 {
        self.0.bilinear(0, uv)
    }

    #[inline(always)]
    fn slope(&self, uv: Vec2, _: &UvDerivatives) -> Vec2 {
        Slopes::new(&self.0).bilinear(0, uv)
    }

    #[inline(always)]
    fn slopes_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec2; RUN_LEN]) {
        each_group(run, out, Level0::<_, true>(OnLanes(Slopes::new(&self.0), simd)));
    }

    #[inline(always)]
    fn values_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec4; RUN_LEN]) {
        each_group(run, out, Level0::<_, true>(OnLanes(Colors::<_, _, _, FloatArith>::new(&self.0), simd)));
    }

    #[inline(always)]
    fn shade_run_scalar(&self, run: &Run, out: &mut [u32]) {
        level0_scalar::<true, _, _, _, _>(self, &self.0, run, out);
    }

    #[inline(always)]
    fn shade_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [u32]) {
        level0_run::<true, _, _, _, _, _>(self, simd, &self.0, run, out);
    }
}

/// One pixel of level 0 on a UNORM texture, nearest or (`BILINEAR`) in
/// fixed point with `M`'s lerps. A nearest byte decodes to k/255 and
/// quantises back to k, so the output is the stored texel itself.
#[inline(always)]
fn level0_texel<const BILINEAR: bool, M: PairMath, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    uv: Vec2,
) -> u32 {
    if BILINEAR { FixedArith::<M>::finish(t.bilinear_in::<FixedArith<M>>(0, uv)) } else { t.nearest_texel(0, uv) }
}

/// The scalar reference of a level-0 kernel `k` (the f32 path for
/// encodings whose bytes are not linear).
#[inline(always)]
fn level0_scalar<const BILINEAR: bool, K: SampleKernel, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    k: &K,
    t: &Texels<'_, WU, WV, D>,
    run: &Run,
    out: &mut [u32],
) {
    if D::BYTES_ARE_LINEAR {
        each_pixel(run, out, |uv, _| level0_texel::<BILINEAR, Portable, _, _, _>(t, uv));
    } else {
        super::shade_run_f32(k, run, out);
    }
}

/// A level-0 run on `simd`: groups of eight with AVX2, then four with
/// SSE4.1, then single pixels (the f32 path for non-linear encodings).
#[inline(always)]
fn level0_run<const BILINEAR: bool, K: SampleKernel, S: Simd, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    k: &K,
    simd: S,
    t: &Texels<'_, WU, WV, D>,
    run: &Run,
    out: &mut [u32],
) {
    if !D::BYTES_ARE_LINEAR {
        return super::shade_run_f32(k, run, out);
    }
    #[cfg(target_arch = "x86_64")]
    if let Some(sse) = simd.sse41() {
        let start = match simd.avx2() {
            // SAFETY: the Avx2 token proves the CPU has AVX2.
            Some(avx2) => unsafe { level0_avx2::<BILINEAR, _, _, _>(avx2, t, run, out) },
            None => 0,
        };
        // SAFETY: the Sse41 token proves the CPU has SSE4.1.
        return unsafe { level0_from_sse41::<BILINEAR, _, _, _>(sse, t, run, out, start) };
    }
    let _ = simd;
    let one = |k: usize| level0_texel::<BILINEAR, Portable, _, _, _>(t, run.uv(k));
    let four = |k: usize| std::array::from_fn(|i| one(k + i));
    by_groups_from(run, out, 0, four, one);
}

/// Level 0 of the run's whole groups of `N` pixels from pixel `start`
/// into `out`, bilinear when `BILINEAR` (else the nearest texels
/// themselves); returns where the groups end. Whole groups only: for
/// these cheap filters a last partial group over the padding costs more
/// than the narrower tail it replaces.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn level0_groups<const BILINEAR: bool, V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    run: &Run,
    out: &mut [u32],
    start: usize,
) -> usize {
    let n = run.len().min(out.len());
    let start = start.min(n);
    let end = start + (n - start) / V::N * V::N;
    for (g, o) in out[start..end].chunks_exact_mut(V::N).enumerate() {
        let (u, vc) = group::uv(v, run, start + V::N * g);
        let rgba = if BILINEAR {
            group::bilinear(v, t, t.level(0), u, vc).to_rgba8()
        } else {
            v.to_ua(group::nearest(v, t, t.level(0), u, vc))
        };
        o.copy_from_slice(rgba.as_ref());
    }
    end
}

/// [`level0_groups`] of eight, compiled with AVX2.
///
/// # Safety
/// The CPU must have AVX2 (the token proves it).
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn level0_avx2<const BILINEAR: bool, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    avx2: Avx2,
    t: &Texels<'_, WU, WV, D>,
    run: &Run,
    out: &mut [u32],
) -> usize {
    level0_groups::<BILINEAR, _, _, _, _>(avx2.v8(), t, run, out, 0)
}

/// Pixels `start..` of a level-0 run four at a time, compiled with SSE4.1.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "sse4.1")]
fn level0_from_sse41<const BILINEAR: bool, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    sse: Sse41,
    t: &Texels<'_, WU, WV, D>,
    run: &Run,
    out: &mut [u32],
    start: usize,
) {
    let end = level0_groups::<BILINEAR, _, _, _, _>(sse.v4(), t, run, out, start);
    for (k, o) in out.iter_mut().enumerate().take(run.len()).skip(end) {
        *o = level0_texel::<BILINEAR, Sse41, _, _, _>(t, run.uv(k));
    }
}
