//! The four GL mip filters: nearest or bilinear texels, in the nearest level
//! or lerped between the two nearest (GL 4.6 section 8.14.3).

use super::SampleKernel;
use super::lod::UvDerivatives;
use super::texels::Texels;
use super::wrap::WrapAxis;
use super::LodParams;
use crate::texture::TexelDecode;
use glam::{Vec2, Vec4};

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
    #[inline(always)]
    fn sample(&self, uv: Vec2, d: &UvDerivatives) -> Vec4 {
        let t = &self.texels;
        let lambda = self.lod.lambda_texels(d.to_texels(self.size));
        if lambda <= 0.0 {
            // Magnification filter: same texel filter, level 0.
            return if LINEAR_TEXEL { t.bilinear(0, uv) } else { t.nearest(0, uv) };
        }
        let last = t.last_level() as f32;
        let lambda = lambda.min(last);
        if LINEAR_MIP {
            if LINEAR_TEXEL { t.trilinear_clamped(lambda, uv) } else { t.mip_linear_clamped(lambda, uv) }
        } else {
            let level = nearest_level(lambda);
            if LINEAR_TEXEL { t.bilinear(level, uv) } else { t.nearest(level, uv) }
        }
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
