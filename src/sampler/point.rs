//! Level-0 filters without mips: point (GL NEAREST) and bilinear (GL LINEAR).

use super::SampleKernel;
use super::lod::UvDerivatives;
use super::texels::{Arith, FixedArith, Texels};
use crate::framebuffer::pack_unorm8;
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
    fn shade_run(&self, uv: &[Vec2], _: &[UvDerivatives], out: &mut [u32]) {
        if D::BYTES_ARE_LINEAR {
            // A UNORM byte decodes to k/255 and quantises back to k: the
            // output is the stored texel itself.
            for (o, uv) in out.iter_mut().zip(uv) {
                *o = self.0.nearest_texel(0, *uv);
            }
        } else {
            for (o, uv) in out.iter_mut().zip(uv) {
                *o = pack_unorm8(self.0.nearest(0, *uv));
            }
        }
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
    fn shade_run(&self, uv: &[Vec2], _: &[UvDerivatives], out: &mut [u32]) {
        if D::BYTES_ARE_LINEAR {
            for (o, uv) in out.iter_mut().zip(uv) {
                *o = FixedArith::finish(self.0.bilinear_in::<FixedArith>(0, *uv));
            }
        } else {
            for (o, uv) in out.iter_mut().zip(uv) {
                *o = pack_unorm8(self.0.bilinear(0, *uv));
            }
        }
    }
}
