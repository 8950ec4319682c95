//! Anisotropic filtering: N trilinear probes along the major axis.
//!
//! Vulkan's real-valued `eta` and `lambda` (Vulkan 1.3 section 16.6.5,
//! "Texel Anisotropic Filtering") with a continuous probe placement of our
//! own (SCENES.md):
//! `eta = clamp(min(rho_max / rho_min, max_aniso), 1, max(1, rho_max))`,
//! `N = ceil(eta - 1e-3)`, `lambda = log2(rho_max / eta) + bias`, probe `i`
//! at `(i / (N - 1) - 0.5) * (1 - 1 / eta)` times the major-axis vector,
//! equal weights. At an integer `eta` the probes are the midpoints of `N`
//! equal parts of the major axis; between integers they slide continuously,
//! so nothing jumps as `eta` crosses an integer. An isotropic footprint is
//! plain trilinear. Up to 16 probes = 32 bilinear lookups = 128 texels.
//!
//! The RGBA8 path (UNORM textures) sums the probes of more than one as a
//! fixed-point line per level ([`fixed_line`]: 16.16 coordinates stepped
//! by integer adds, 7-bit sub-texel weights, one integer sum per level);
//! the f32 path and lines out of the fixed-point range use the
//! float-addressed probes of `filter_planned`.

use super::LodParams;
use super::SampleKernel;
use super::lod::UvDerivatives;
use super::run::{Run, each_pixel};
use super::texels::{Arith, Colors, FixedArith, FloatArith, LevelField, Slopes, Texels};
use super::trilinear::GroupLevels;
use super::wrap::WrapAxis;
use crate::simd::Simd;
#[cfg(target_arch = "x86_64")]
use super::{fixed::Accum, group};
#[cfg(target_arch = "x86_64")]
use crate::simd::{Sse41, Vector};
use crate::texture::{Level, TexelDecode};
use glam::{Vec2, Vec4};

pub mod fixed_line;
#[cfg(target_arch = "x86_64")]
mod lines;
#[cfg(target_arch = "x86_64")]
mod plans;
#[cfg(target_arch = "x86_64")]
mod slots;

/// How far `eta` may sit above an integer and still count as it (SCENES.md).
pub const PROBE_COUNT_SLACK: f32 = 1e-3;

/// The anisotropic plan of one sample: probe count, level and probe spacing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AnisoPlan {
    /// The anisotropy `eta` in `[1, max_aniso]`.
    pub eta: f32,
    /// The number of probes, `ceil(eta - 1e-3)`.
    pub probes: u32,
    /// `log2(rho_max / eta) + bias`, before min/max LOD clamps.
    pub lambda: f32,
    /// Offset between the first and the last probe in uv units:
    /// `(1 - 1 / eta)` times the major axis.
    pub span: Vec2,
}

/// The plan for footprint radii `rho_max >= rho_min` (texels), the major
/// axis in level-0 texels, and a texture of `size` texels.
#[inline(always)]
pub fn plan(rho_max: f32, rho_min: f32, major: Vec2, max_aniso: f32, bias: f32, size: Vec2) -> AnisoPlan {
    let ratio = if rho_min > 0.0 { rho_max / rho_min } else { f32::INFINITY };
    // f32::min/max drop a NaN operand, so 0/0 falls back to max_aniso and
    // then to 1 through the upper bound max(1, rho_max).
    let eta = ratio.min(max_aniso).max(1.0).min(rho_max.max(1.0));
    let probes = super::wrap::ceil_positive(eta - PROBE_COUNT_SLACK).clamp(1, 16);
    let lambda = super::lod::fast_log2(rho_max / eta) + bias;
    let span = if probes > 1 { major * (1.0 - 1.0 / eta) / size } else { Vec2::ZERO };
    AnisoPlan { eta, probes, lambda, span }
}

/// A level and the probe line on it.
type LevelLine<'a> = (&'a Level, fixed_line::Line);

/// N trilinear probes at one LOD along the major axis.
pub struct AnisoKernel<'a, WU, WV, D> {
    pub(crate) texels: Texels<'a, WU, WV, D>,
    pub(crate) lod: LodParams,
    pub(crate) max_aniso: f32,
    pub(crate) size: Vec2,
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> SampleKernel for AnisoKernel<'_, WU, WV, D> {
    const PADDED_TAIL: bool = true;

    #[inline(always)]
    fn sample(&self, uv: Vec2, d: &UvDerivatives) -> Vec4 {
        self.filter::<FloatArith>(uv, d)
    }

    /// Each probe's slopes by the trilinear level rule, averaged.
    #[inline(always)]
    fn slope(&self, uv: Vec2, d: &UvDerivatives) -> Vec2 {
        let (p, lambda) = self.plan_for(d);
        let f = Slopes::new(&self.texels);
        if p.probes == 1 {
            return Self::probe_in(&f, uv, lambda);
        }
        let sum: Vec2 = (0..p.probes).map(|i| Self::probe_in(&f, Self::probe_at(&p, uv, i), lambda)).sum();
        sum / p.probes as f32
    }

    #[inline(always)]
    fn shade_run_scalar(&self, run: &Run, out: &mut [u32]) {
        if D::BYTES_ARE_LINEAR {
            each_pixel(run, out, |uv, d| self.filter_fixed(uv, d));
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
                return unsafe { self.run_avx2(simd, sse, avx2, run, out) };
            }
            // SAFETY: the Sse41 token proves the CPU has SSE4.1.
            return unsafe { self.run_sse41(sse, run, out) };
        }
        let _ = simd;
        self.shade_run_scalar(run, out);
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> AnisoKernel<'_, WU, WV, D> {
    /// The plan of a pixel and its clamped LOD.
    #[inline(always)]
    fn plan_for(&self, d: &UvDerivatives) -> (AnisoPlan, f32) {
        let f = d.to_texels(self.size).footprint(self.lod.model);
        let p = plan(f.rho_max, f.rho_min, f.major, self.max_aniso, self.lod.bias, self.size);
        (p, self.lod.clamp(p.lambda))
    }

    /// Probe `i` of `p` around `uv`.
    #[inline(always)]
    fn probe_at(p: &AnisoPlan, uv: Vec2, i: u32) -> Vec2 {
        let step = 1.0 / (p.probes - 1) as f32;
        uv + p.span * (i as f32 * step - 0.5)
    }

    /// The filter in arithmetic `A`: the plan, then the mean of its probes.
    #[inline(always)]
    fn filter<A: Arith>(&self, uv: Vec2, d: &UvDerivatives) -> A::Out {
        let (p, lambda) = self.plan_for(d);
        self.filter_planned::<A>(uv, &p, lambda)
    }

    /// The RGBA8 filter on UNORM bytes: the fixed-point probe line where
    /// it applies ([`fixed_line`]), else the float-addressed probes.
    #[inline(always)]
    fn filter_fixed(&self, uv: Vec2, d: &UvDerivatives) -> u32 {
        let (p, lambda) = self.plan_for(d);
        self.fixed_line(uv, &p, lambda).unwrap_or_else(|| self.filter_planned::<FixedArith>(uv, &p, lambda))
    }

    /// Plan `p` at clamped LOD `lambda` as a fixed-point probe line
    /// ([`fixed_line`]), or `None` for one probe or a line out of range.
    #[inline(always)]
    fn fixed_line(&self, uv: Vec2, p: &AnisoPlan, lambda: f32) -> Option<u32> {
        use fixed_line::{line_mean, line_sums};
        let t = &self.texels;
        let ((la, a), second) = self.fixed_lines(uv, p, lambda)?;
        let sb = second.map(|((lb, b), w)| (line_sums(t, lb, &b, p.probes), w));
        Some(line_mean(line_sums(t, la, &a, p.probes), sb, p.probes))
    }

    /// The lines of plan `p` at clamped LOD `lambda` on the levels it
    /// reads (the second with its lerp weight), or `None` for one probe
    /// or a line out of the fixed-point range: what [`Self::fixed_line`]
    /// and its lane form sum.
    #[inline(always)]
    fn fixed_lines(&self, uv: Vec2, p: &AnisoPlan, lambda: f32) -> Option<(LevelLine<'_>, Option<(LevelLine<'_>, f32)>)> {
        use fixed_line::line_in;
        if p.probes < 2 {
            return None;
        }
        let t = &self.texels;
        let step = 1.0 / (p.probes - 1) as f32;
        let (first, second) = match GroupLevels::linear_mip(lambda, t.last_level()) {
            (GroupLevels::One(l), _) => (l, None),
            (GroupLevels::Pair(l), w) => (l, Some((l + 1, w))),
        };
        // No closure for the lines: closures do not take the target features
        // of the vector function this is inlined into (floor and round
        // would be libm calls).
        let a = (t.level(first), line_in(t, t.level(first), uv, p.span, step)?);
        let b = match second {
            Some((l, w)) => Some(((t.level(l), line_in(t, t.level(l), uv, p.span, step)?), w)),
            None => None,
        };
        Some((a, b))
    }

    /// The mean of the probes of plan `p` at clamped LOD `lambda`.
    #[inline(always)]
    fn filter_planned<A: Arith>(&self, uv: Vec2, p: &AnisoPlan, lambda: f32) -> A::Out {
        if p.probes == 1 {
            return A::finish(self.probe::<A>(uv, lambda));
        }
        let mut sum = A::zero();
        for i in 0..p.probes {
            sum = A::add(sum, self.probe::<A>(Self::probe_at(p, uv, i), lambda));
        }
        A::mean(sum, p.probes)
    }

    /// One probe at clamped LOD `lambda`: trilinear, or bilinear at level 0
    /// when magnified. (A method, not a closure: closures do not take the
    /// target features of the function they are inlined into.)
    #[inline(always)]
    fn probe<A: Arith>(&self, at: Vec2, lambda: f32) -> A::Value {
        Self::probe_in(&Colors::<_, _, _, A>::new(&self.texels), at, lambda)
    }

    /// [`Self::probe`] over any field (colours, height slopes).
    #[inline(always)]
    fn probe_in<F: LevelField>(f: &F, at: Vec2, lambda: f32) -> F::Value {
        if lambda <= 0.0 { f.bilinear(0, at) } else { f.trilinear(lambda.min(f.last_level() as f32), at) }
    }

    /// The run on four lanes: [`Self::run_planned`] with SSE4.1.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "sse4.1")]
    fn run_sse41(&self, sse: Sse41, run: &Run, out: &mut [u32]) {
        self.run_planned(sse, sse, sse.v4(), None, run, out);
    }

    /// The float-addressed probes of plan `p` (the fallback of the
    /// fixed-point line) four at a time.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "sse4.1")]
    fn float_probes4(&self, sse: Sse41, uv: Vec2, p: &AnisoPlan, lambda: f32) -> u32 {
        if p.probes < 3 {
            return self.filter_planned::<FixedArith<Sse41>>(uv, p, lambda);
        }
        self.float_probes(sse.v4(), uv, p, lambda)
    }

    /// The float-addressed probes of plan `p` (at least two) `N` at a
    /// time: positions as [`Self::probe_at`] computes them, lane by lane,
    /// the group bilinear and level lerp, and the unused lanes of a short
    /// group masked out of the sum. Same bits as the scalar fixed path.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn float_probes<V: Vector>(&self, v: V, uv: Vec2, p: &AnisoPlan, lambda: f32) -> u32 {
        let t = &self.texels;
        let levels = GroupLevels::linear_mip(lambda, t.last_level());
        // probe_at: uv + span * (i * step - 0.5), per component, same
        // order; lane j of group g is probe min(g + j, last probe).
        let step = v.splat(1.0 / (p.probes - 1) as f32);
        let (su, sv) = (v.splat(p.span.x), v.splat(p.span.y));
        let (bu, bv) = (v.splat(uv.x), v.splat(uv.y));
        let (iota, last_probe) = (v.lane_indices(), v.splat_i(p.probes as i32 - 1));
        let mut sum = Accum::zero();
        for g in (0..p.probes).step_by(V::N) {
            let i = v.min_i(v.add_i(iota, v.splat_i(g as i32)), last_probe);
            let s = v.sub(v.mul(v.to_float(i), step), v.splat(0.5));
            let (u, vc) = (v.add(bu, v.mul(su, s)), v.add(bv, v.mul(sv, s)));
            let probes = match levels {
                (GroupLevels::One(l), _) => group::bilinear(v, t, t.level(l), u, vc),
                (GroupLevels::Pair(l), w) => group::bilinear(v, t, t.level(l), u, vc)
                    .lerp(group::bilinear(v, t, t.level(l + 1), u, vc), group::weight_units(v, v.splat(w))),
            };
            sum = probes.add_to(sum, p.probes - g);
        }
        sum.mean_to_rgba8(p.probes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isotropic_footprint_plans_one_probe() {
        let p = plan(4.0, 4.0, Vec2::new(4.0, 0.0), 16.0, 0.0, Vec2::splat(256.0));
        assert_eq!((p.eta, p.probes, p.lambda), (1.0, 1, 2.0));
    }

    #[test]
    fn ratio_is_capped_by_max_aniso_and_by_rho_max() {
        let p = plan(64.0, 1.0, Vec2::new(64.0, 0.0), 8.0, 0.0, Vec2::splat(256.0));
        assert_eq!((p.eta, p.probes), (8.0, 8));
        assert!((p.lambda - 3.0).abs() < 1e-6);
        // Magnified along the minor axis: eta stops at rho_max.
        let p = plan(2.5, 0.1, Vec2::new(2.5, 0.0), 16.0, 0.0, Vec2::splat(256.0));
        assert_eq!((p.eta, p.probes), (2.5, 3));
        assert!(p.lambda.abs() < 1e-6);
    }

    #[test]
    fn probe_count_tolerates_eta_just_above_an_integer() {
        let p = plan(4.0005, 1.0, Vec2::X, 16.0, 0.0, Vec2::ONE);
        assert_eq!(p.probes, 4);
        let p = plan(4.01, 1.0, Vec2::X, 16.0, 0.0, Vec2::ONE);
        assert_eq!(p.probes, 5);
    }

    #[test]
    fn zero_footprint_is_one_probe_at_minus_infinity() {
        let p = plan(0.0, 0.0, Vec2::ZERO, 16.0, 0.0, Vec2::ONE);
        assert_eq!(p.probes, 1);
        assert_eq!(p.lambda, f32::NEG_INFINITY);
    }
}
