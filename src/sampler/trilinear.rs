//! The four GL mip filters: nearest or bilinear texels, in the nearest level
//! or lerped between the two nearest (GL 4.6 section 8.14.3).

use super::SampleKernel;
use super::lod::UvDerivatives;
use super::texels::{Arith, FixedArith, FloatArith, Texels};
use crate::framebuffer::pack_unorm8;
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
        self.filter::<FloatArith>(uv, d)
    }

    #[inline(always)]
    fn shade_run(&self, uv: &[Vec2], d: &[UvDerivatives], out: &mut [u32]) {
        if D::BYTES_ARE_LINEAR {
            #[cfg(all(target_arch = "x86_64", target_feature = "sse4.1"))]
            if LINEAR_TEXEL && LINEAR_MIP {
                return self.trilinear_run_wide(uv, d, out);
            }
            for ((o, uv), d) in out.iter_mut().zip(uv).zip(d) {
                *o = self.filter::<FixedArith>(*uv, d);
            }
        } else {
            for ((o, uv), d) in out.iter_mut().zip(uv).zip(d) {
                *o = pack_unorm8(self.filter::<FloatArith>(*uv, d));
            }
        }
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode, const LINEAR_TEXEL: bool, const LINEAR_MIP: bool>
    MipKernel<'_, WU, WV, D, LINEAR_TEXEL, LINEAR_MIP>
{
    /// Trilinear over a run in groups of four pixels: when the four share
    /// their level pair (or are all magnified, or all at the last level)
    /// the footprints go through [`wide::bilinear4`]; otherwise, and for
    /// the last `n % 4` pixels, the scalar fixed-point filter. Both give
    /// the same bits.
    #[cfg(all(target_arch = "x86_64", target_feature = "sse4.1"))]
    #[inline(always)]
    fn trilinear_run_wide(&self, uv: &[Vec2], d: &[UvDerivatives], out: &mut [u32]) {
        use super::wide::{bilinear4, lambda4};
        let t = &self.texels;
        let last = t.last_level();
        let mut out_groups = out.chunks_exact_mut(4);
        let mut uv_groups = uv.chunks_exact(4);
        let mut d_groups = d.chunks_exact(4);
        for ((o, uv), d) in (&mut out_groups).zip(&mut uv_groups).zip(&mut d_groups) {
            let lam = match lambda4(&self.lod, self.size, d) {
                Some(l) => l,
                None => std::array::from_fn(|i| self.lod.lambda_texels(d[i].to_texels(self.size))),
            };
            let u = std::array::from_fn(|i| uv[i].x);
            let v = std::array::from_fn(|i| uv[i].y);
            if lam.iter().all(|&l| l <= 0.0) {
                let b = bilinear4(t, t.level(0), u, v);
                for (o, b) in o.iter_mut().zip(b) {
                    *o = FixedArith::finish(b);
                }
                continue;
            }
            let lam = lam.map(|l| l.min(last as f32));
            // lam > 0 here, so the conversion is exact truncation.
            let lvl = lam[0] as usize;
            if lam.iter().all(|&l| l > 0.0 && l as usize == lvl) {
                let b0 = bilinear4(t, t.level(lvl), u, v);
                if lvl >= last {
                    for (o, b) in o.iter_mut().zip(b0) {
                        *o = FixedArith::finish(b);
                    }
                } else {
                    let b1 = bilinear4(t, t.level(lvl + 1), u, v);
                    for i in 0..4 {
                        o[i] = FixedArith::finish(FixedArith::lerp(b0[i], b1[i], lam[i] - lvl as f32));
                    }
                }
                continue;
            }
            for i in 0..4 {
                o[i] = self.filter::<FixedArith>(uv[i], &d[i]);
            }
        }
        let rest = out_groups.into_remainder().iter_mut().zip(uv_groups.remainder()).zip(d_groups.remainder());
        for ((o, uv), d) in rest {
            *o = self.filter::<FixedArith>(*uv, d);
        }
    }

    /// The filter in arithmetic `A` (GL 4.6 section 8.14.3 with the
    /// magnification switch at lambda = 0).
    #[inline(always)]
    fn filter<A: Arith>(&self, uv: Vec2, d: &UvDerivatives) -> A::Out {
        let t = &self.texels;
        let lambda = self.lod.lambda_texels(d.to_texels(self.size));
        if lambda <= 0.0 {
            // Magnification filter: same texel filter, level 0.
            return A::finish(if LINEAR_TEXEL { t.bilinear_in::<A>(0, uv) } else { t.nearest_in::<A>(0, uv) });
        }
        let last = t.last_level() as f32;
        let lambda = lambda.min(last);
        A::finish(if LINEAR_MIP {
            if LINEAR_TEXEL { t.trilinear_in::<A>(lambda, uv) } else { t.mip_linear_in::<A>(lambda, uv) }
        } else {
            let level = nearest_level(lambda);
            if LINEAR_TEXEL { t.bilinear_in::<A>(level, uv) } else { t.nearest_in::<A>(level, uv) }
        })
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
