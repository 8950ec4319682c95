//! Level-0 filters without mips: point (GL NEAREST) and bilinear (GL LINEAR).

use super::SampleKernel;
use crate::simd::{PairMath, Portable, Simd};
#[cfg(target_arch = "x86_64")]
use crate::simd::Sse41;
use super::lod::UvDerivatives;
use super::run::{Run, by_groups_from, each_pixel};
use super::texels::{Arith, FixedArith, Texels};
use super::wrap::WrapAxis;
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
    fn shade_run_scalar(&self, run: &Run, out: &mut [u32]) {
        if D::BYTES_ARE_LINEAR {
            each_pixel(run, out, |uv, _| self.fixed(uv));
        } else {
            super::shade_run_f32(self, run, out);
        }
    }

    #[inline(always)]
    fn shade_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [u32]) {
        if !D::BYTES_ARE_LINEAR {
            return super::shade_run_f32(self, run, out);
        }
        let start = level0_wide::<false, _, _, _, _>(simd, &self.0, run, out);
        self.fixed_from(simd, run, out, start);
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> PointKernel<'_, WU, WV, D> {
    /// One pixel on a UNORM texture: a byte decodes to k/255 and quantises
    /// back to k, so the output is the stored texel itself.
    #[inline(always)]
    fn fixed(&self, uv: Vec2) -> u32 {
        self.0.nearest_texel(0, uv)
    }

    /// Pixels `start..` of the run on a UNORM texture, four at a time
    /// where `simd` has SSE4.1.
    #[inline(always)]
    fn fixed_from<S: Simd>(&self, simd: S, run: &Run, out: &mut [u32], start: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Some(sse) = simd.sse41() {
            // SAFETY: the Sse41 token proves the CPU has SSE4.1.
            return unsafe { self.fixed_from_sse41(sse, run, out, start) };
        }
        let _ = simd;
        let one = |k: usize| self.fixed(run.uv(k));
        let four = |k: usize| std::array::from_fn(|i| one(k + i));
        by_groups_from(run, out, start, four, one);
    }

    /// [`Self::fixed_from`] four at a time, compiled with SSE4.1.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "sse4.1")]
    fn fixed_from_sse41(&self, sse: Sse41, run: &Run, out: &mut [u32], start: usize) {
        let one = |k: usize| self.fixed(run.uv(k));
        let four = |k| super::wide::nearest4(sse, &self.0, self.0.level(0), Run::four(&run.u, k), Run::four(&run.v, k));
        by_groups_from(run, out, start, four, one);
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
    fn shade_run_scalar(&self, run: &Run, out: &mut [u32]) {
        if D::BYTES_ARE_LINEAR {
            each_pixel(run, out, |uv, _| self.fixed::<Portable>(uv));
        } else {
            super::shade_run_f32(self, run, out);
        }
    }

    #[inline(always)]
    fn shade_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [u32]) {
        if !D::BYTES_ARE_LINEAR {
            return super::shade_run_f32(self, run, out);
        }
        let start = level0_wide::<true, _, _, _, _>(simd, &self.0, run, out);
        self.fixed_from(simd, run, out, start);
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> BilinearKernel<'_, WU, WV, D> {
    /// One pixel on a UNORM texture, in fixed point with `M`'s lerps.
    #[inline(always)]
    fn fixed<M: PairMath>(&self, uv: Vec2) -> u32 {
        FixedArith::<M>::finish(self.0.bilinear_in::<FixedArith<M>>(0, uv))
    }

    /// Pixels `start..` of the run on a UNORM texture, four at a time
    /// where `simd` has SSE4.1.
    #[inline(always)]
    fn fixed_from<S: Simd>(&self, simd: S, run: &Run, out: &mut [u32], start: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Some(sse) = simd.sse41() {
            // SAFETY: the Sse41 token proves the CPU has SSE4.1.
            return unsafe { self.fixed_from_sse41(sse, run, out, start) };
        }
        let _ = simd;
        let one = |k: usize| self.fixed::<Portable>(run.uv(k));
        let four = |k: usize| std::array::from_fn(|i| one(k + i));
        by_groups_from(run, out, start, four, one);
    }

    /// [`Self::fixed_from`] four at a time, compiled with SSE4.1.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "sse4.1")]
    fn fixed_from_sse41(&self, sse: Sse41, run: &Run, out: &mut [u32], start: usize) {
        let one = |k: usize| self.fixed::<Sse41>(run.uv(k));
        let four = |k| {
            super::wide::bilinear4(sse, &self.0, self.0.level(0), Run::four(&run.u, k), Run::four(&run.v, k)).to_rgba8()
        };
        by_groups_from(run, out, start, four, one);
    }
}

/// The first pixels of a level-0 run in groups of eight where `simd` has
/// AVX2 (nearest, or bilinear with `BILINEAR`); answers where the groups
/// stopped (0 without AVX2).
#[inline(always)]
fn level0_wide<const BILINEAR: bool, S: Simd, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    simd: S,
    t: &Texels<'_, WU, WV, D>,
    run: &Run,
    out: &mut [u32],
) -> usize {
    #[cfg(target_arch = "x86_64")]
    if simd.avx2().is_some() {
        // SAFETY: the Avx2 token proves the CPU has AVX2.
        return unsafe { super::wide8::level0_run::<BILINEAR, _, _, _>(t, run, out) };
    }
    let _ = (simd, t, run, out);
    0
}
