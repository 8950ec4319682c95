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
                return unsafe { self.run_avx2(sse, avx2, simd.avx512(), run, out) };
            }
            // SAFETY: the Sse41 token proves the CPU has SSE4.1.
            return unsafe { self.run_sse41(sse, run, out) };
        }
        let _ = simd;
        self.shade_run_scalar(run, out);
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode, const LINEAR_TEXEL: bool, const LINEAR_MIP: bool>
    MipKernel<'_, WU, WV, D, LINEAR_TEXEL, LINEAR_MIP>
{
    /// The run in groups of four pixels with SSE4.1 ([`Self::run_groups`]).
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "sse4.1")]
    fn run_sse41(&self, sse: Sse41, run: &Run, out: &mut [u32]) {
        self.run_groups(sse, sse.v4(), run, out);
    }

    /// The run in groups of eight pixels with AVX2, or sixteen where the
    /// token proves AVX-512 ([`Self::run_groups`]).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2(&self, sse: Sse41, avx2: Avx2, avx512: Option<Avx512>, run: &Run, out: &mut [u32]) {
        match avx512 {
            // SAFETY: the Avx512 token proves AVX-512 F and BW.
            Some(avx512) => unsafe { self.run_avx512(sse, avx512, run, out) },
            None => self.run_groups(sse, avx2.v8(), run, out),
        }
    }

    /// [`Self::run_groups`] sixteen pixels at a time.
    ///
    /// # Safety
    /// The CPU must have AVX2 (the token proves AVX-512 F and BW).
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    unsafe fn run_avx512(&self, sse: Sse41, avx512: Avx512, run: &Run, out: &mut [u32]) {
        self.run_groups(sse, avx512.v16(), run, out);
    }

    /// The filter over a run in groups of `N` pixels, the last one over
    /// the run's padding ([`Run::pad_tail`]; with four lanes the last
    /// `n % 4` pixels one by one instead): a group whose pixels read
    /// the same levels, or straddle one level ([`GroupRead`]), goes
    /// through [`group`]'s filters together; any other as groups of four,
    /// and a group of four that is not one pixel by pixel in the scalar
    /// fixed-point filter. Every form gives the scalar path's bits.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn run_groups<V: Vector>(&self, sse: Sse41, v: V, run: &Run, out: &mut [u32]) {
        let n = run.len().min(out.len());
        // Four lanes gather texel by texel, so a last group of one to three
        // pixels costs more than those pixels alone (thin triangles' spans).
        let groups = if V::N == 4 { n / 4 * 4 } else { n.min(run.padded_len()) };
        self.pixels(run, groups, None, &mut out[groups..n]);
        for k in (0..groups).step_by(V::N) {
            let lam = group::lambda(v, &self.lod, self.size, run, k);
            let (u, vc) = group::uv(v, run, k);
            let lam = match lam {
                Some(l) => match self.uniform(v, l, u, vc) {
                    Some(vals) => {
                        v.store(&mut out[k..n], &vals.to_rgba8());
                        continue;
                    }
                    None => Some(v.to_fa(l)),
                },
                None => None,
            };
            let mut rgba = V::Ua::default();
            for (q, o) in rgba.as_mut().chunks_exact_mut(4).enumerate() {
                let quad = lam.as_ref().map(|l| quad_of(l.as_ref(), q));
                if V::N == 4 {
                    self.pixels(run, k, quad, o);
                } else {
                    self.group4(sse, run, k + 4 * q, quad, o);
                }
            }
            v.store(&mut out[k..n], &rgba);
        }
    }

    /// Pixels `k..k + 4` into `o` four lanes at once, with their clamped
    /// LODs when already known (else computed here), or pixel by pixel
    /// when they do not go together.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn group4(&self, sse: Sse41, run: &Run, k: usize, lam: Option<[f32; 4]>, o: &mut [u32]) {
        let v = sse.v4();
        let lam = match lam {
            Some(l) => Some(l),
            None => group::lambda(v, &self.lod, self.size, run, k).map(|l| v.to_fa(l)),
        };
        let (u, vc) = group::uv(v, run, k);
        let vals = match lam {
            Some(l) => self.uniform(v, v.set_f(l), u, vc),
            None => None,
        };
        match vals {
            Some(vals) => o.copy_from_slice(&vals.to_rgba8()),
            None => self.pixels(run, k, lam, o),
        }
    }

    /// Pixels `k..k + o.len()` (at most four) into `o` one at a time in
    /// the scalar fixed-point filter, with their clamped LODs when already
    /// known.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn pixels(&self, run: &Run, k: usize, lam: Option<[f32; 4]>, o: &mut [u32]) {
        for (i, o) in o.iter_mut().enumerate() {
            let lambda = match lam {
                Some(l) => l[i],
                None => self.lambda(&run.derivatives(k + i)),
            };
            *o = self.filter_at::<FixedArith<Sse41>>(run.uv(k + i), lambda);
        }
    }

    /// A group with clamped LODs `lam` when its pixels read the same
    /// levels or straddle one level ([`group_read`]); else `None`.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn uniform<V: Vector>(&self, v: V, lam: V::F, u: V::F, vc: V::F) -> Option<FixedGroup<V>> {
        let last = self.texels.last_level();
        // A lerped pixel's weight: min(lam, last) minus its first level.
        let capped = v.min(lam, v.splat(last as f32));
        Some(match group_read::<V, LINEAR_MIP>(v, lam, last)? {
            GroupRead::Same(GroupLevels::One(l)) => self.texel_group(v, l, u, vc),
            GroupRead::Same(GroupLevels::Pair(l)) => {
                let w = group::weight_units(v, v.sub(capped, v.splat(l as f32)));
                self.texel_group(v, l, u, vc).lerp(self.texel_group(v, l + 1, u, vc), w)
            }
            GroupRead::Straddle { first: l, upper, level } => {
                let (a, b) = (self.texel_group(v, l, u, vc), self.texel_group(v, l + 1, u, vc));
                let c = self.texel_group(v, l + 2, u, vc);
                let w = group::weight_units(v, v.sub(capped, level));
                a.select(upper, b).lerp(b.select(upper, c), w)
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

/// What a group of pixels reads together (see [`group_read`]).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
enum GroupRead<F> {
    /// The same level (pair) for every pixel.
    Same(GroupLevels),
    /// A linear mip filter's pixels straddling a level: pixel `j` reads
    /// the pair from `level[j]`, which is `first + 1` where lane `j` of
    /// `upper` is set, else `first`; `first + 2` is at most the last level.
    Straddle { first: usize, upper: F, level: F },
}

/// What a group with clamped LODs `lam` (from `LodParams`: finite) reads
/// under GL 4.6 section 8.14.3 (the magnification switch at 0, `lam`
/// capped at the last level): the same levels for every pixel, or (linear
/// mip filters) pairs that straddle one level, unless each group of four
/// reads one pair, which as groups of four is fewer texel filters than the
/// straddle's three at the full width (with nearest-level filters, as
/// pixels or groups of four, the straddle's two were slower too); else
/// `None`, and the group goes as groups of four. The one rule for the
/// groups of every width, each lane the scalar [`MipKernel::level_plan`]'s
/// comparisons and truncations.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn group_read<V: Vector, const LINEAR_MIP: bool>(v: V, lam: V::F, last: usize) -> Option<GroupRead<V::F>> {
    let minified = v.lt_bits(v.splat(0.0), lam);
    if minified == 0 {
        return Some(GroupRead::Same(GroupLevels::One(0)));
    }
    if minified != V::ALL {
        return None;
    }
    let capped = v.min(lam, v.splat(last as f32));
    // lam > 0, so truncation is `as usize`; nearest_level is
    // ceil_positive(x + 0.5) - 1, at least 0 (a true comparison is -1).
    let level = if LINEAR_MIP {
        v.to_int(capped)
    } else {
        let x = v.add(capped, v.splat(0.5));
        let t = v.to_int(x);
        let ceil = v.sub_i(t, v.bits(v.lt_mask(v.to_float(t), x)));
        v.max_i(v.sub_i(ceil, v.splat_i(1)), v.splat_i(0))
    };
    let levels = v.to_ia(level);
    let (lo, hi) = levels.as_ref().iter().fold((i32::MAX, i32::MIN), |(lo, hi), &l| (lo.min(l), hi.max(l)));
    let (lo, hi) = (lo as usize, hi as usize);
    if lo == hi {
        return Some(GroupRead::Same(if !LINEAR_MIP {
            GroupLevels::One(lo)
        } else if lo < last {
            GroupLevels::Pair(lo)
        } else {
            GroupLevels::One(last)
        }));
    }
    if !LINEAR_MIP || hi > lo + 1 || lo + 2 > last {
        return None;
    }
    if V::N > 4 && levels.as_ref().chunks_exact(4).all(|q| q.iter().all(|&l| l == q[0])) {
        return None;
    }
    let level = v.to_float(level);
    Some(GroupRead::Straddle { first: lo, upper: v.lt_mask(v.splat(lo as f32), level), level })
}

/// Lanes `4q..4q + 4` of a group's values.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn quad_of(l: &[f32], q: usize) -> [f32; 4] {
    [l[4 * q], l[4 * q + 1], l[4 * q + 2], l[4 * q + 3]]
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
