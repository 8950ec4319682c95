//! Level-0 filters without mips: point (GL NEAREST) and bilinear (GL LINEAR).

use super::SampleKernel;
use super::lod::UvDerivatives;
use super::run::{RUN_LEN, Run, by_groups_from, each_group, each_pixel};
use super::texels::{Arith, Colors, FixedArith, FloatArith, Level0, LevelField, Slopes, Texels};
use super::wrap::WrapAxis;
#[cfg(target_arch = "x86_64")]
use crate::simd::Sse41;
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
    fn slopes_run<S: Simd>(&self, _: S, run: &Run, out: &mut [Vec2; RUN_LEN]) {
        each_group(run, out, Level0::<_, false>(Slopes::new(&self.0)));
    }

    #[inline(always)]
    fn values_run<S: Simd>(&self, _: S, run: &Run, out: &mut [Vec4; RUN_LEN]) {
        each_group(run, out, Level0::<_, false>(Colors::<_, _, _, FloatArith>::new(&self.0)));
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
    fn slopes_run<S: Simd>(&self, _: S, run: &Run, out: &mut [Vec2; RUN_LEN]) {
        each_group(run, out, Level0::<_, true>(Slopes::new(&self.0)));
    }

    #[inline(always)]
    fn values_run<S: Simd>(&self, _: S, run: &Run, out: &mut [Vec4; RUN_LEN]) {
        each_group(run, out, Level0::<_, true>(Colors::<_, _, _, FloatArith>::new(&self.0)));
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
        let start = if simd.avx2().is_some() {
            // SAFETY: the Avx2 token proves the CPU has AVX2.
            unsafe { super::wide8::level0_run::<BILINEAR, _, _, _>(t, run, out) }
        } else {
            0
        };
        // SAFETY: the Sse41 token proves the CPU has SSE4.1.
        return unsafe { level0_from_sse41::<BILINEAR, _, _, _>(sse, t, run, out, start) };
    }
    let _ = simd;
    let one = |k: usize| level0_texel::<BILINEAR, Portable, _, _, _>(t, run.uv(k));
    let four = |k: usize| std::array::from_fn(|i| one(k + i));
    by_groups_from(run, out, 0, four, one);
}

/// Pixels `start..` of a level-0 run four at a time, compiled with SSE4.1
/// (so are its closures).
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
    use super::wide::{bilinear4, nearest4};
    let one = |k: usize| level0_texel::<BILINEAR, Sse41, _, _, _>(t, run.uv(k));
    let four = |k| {
        let (u, v) = (Run::four(&run.u, k), Run::four(&run.v, k));
        if BILINEAR { bilinear4(sse, t, t.level(0), u, v).to_rgba8() } else { nearest4(sse, t, t.level(0), u, v) }
    };
    by_groups_from(run, out, start, four, one);
}
