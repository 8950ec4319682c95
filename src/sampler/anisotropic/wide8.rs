//! The anisotropic filter eight lanes at a time with AVX2 (run-time
//! chosen, see [`super::super::wide8`]).
//!
//! Two kinds of eight: the plans of eight pixels at once ([`plans8`]),
//! and each pixel's probes eight at a time. Planning a pixel alone is a
//! chain of dependent square roots, divisions and a logarithm about as
//! long as its probes; done for eight pixels before any probe, the chains
//! overlap and cost an eighth of the instructions. Every lane does the
//! operations of [`plan`](super::plan) and [`AnisoKernel::plan_for`] in
//! the same order, so the plans, and the pixels, are bit-identical to the
//! scalar path's (tests/fast_path.rs).

use super::super::fixed::BYTE_SHIFT;
use super::super::lod::UvDerivatives;
use super::super::mode::LodModel;
use super::super::run::{RUN_LEN, Run};
use super::super::group;
use crate::simd::{Avx2, Simd, Sse41, Vector};
use super::super::wrap::WrapAxis;
use super::lines::{LanePlans, line_steps};
use super::wide16::slot_lanes;
use super::{AnisoKernel, AnisoPlan, PROBE_COUNT_SLACK};
use crate::texture::TexelDecode;
use glam::Vec2;
use std::arch::x86_64::*;

/// The lanes a pixel of `probes` probes takes in [`AnisoKernel::probes_wide8`]:
/// whole rounds of eight.
fn eight_lane_rounds(probes: u32) -> u32 {
    probes.div_ceil(8) * 8
}

/// The plans of eight pixels and their clamped LODs, and what the
/// sixteen-lane probe groups read per pixel, one array per quantity
/// (padded with zeros so four pixels from any of the eight load at once).
#[derive(Default)]
pub(super) struct Plans8 {
    /// The whole plans and clamped LODs, for the eight-lane probes; only
    /// filled when [`AnisoKernel::plans8`] is asked for them (the
    /// sixteen-lane groups read the arrays below).
    pub(super) plan: [AnisoPlan; 8],
    pub(super) lambda: [f32; 8],
    /// Each pixel's probe count N.
    pub(super) probes: [u32; 8],
    /// The levels the probes read: -1 for level 0 (magnified), else the
    /// first level `l` (one level when `l` is the last, else `l, l + 1`).
    pub(super) level: [i32; 8],
    pub(super) u: [f32; 12],
    pub(super) v: [f32; 12],
    pub(super) span_u: [f32; 12],
    pub(super) span_v: [f32; 12],
    /// `1 / (N - 1)`, 0 for one probe (which then sits at uv itself).
    pub(super) step: [f32; 12],
    /// The last probe's index, `N - 1`.
    pub(super) last_probe: [f32; 12],
    /// The level lerp weight `min(lambda, last) - l` (0 for one level).
    pub(super) weight: [f32; 12],
    /// The mean's factor `1 / (N * 128)`, as `Accum::mean_to_rgba8`'s.
    pub(super) scale: [f32; 12],
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> AnisoKernel<'_, WU, WV, D> {
    /// The run: each group of eight pixels planned at once (the last one
    /// over the run's padding, [`Run::pad_tail`]), then each pixel's
    /// probes; a group with a lane that needs a special case planned pixel
    /// by pixel. With AVX-512 the probes of the planned groups go sixteen
    /// lanes at a time instead: two planned groups one lane per pixel
    /// where [`lines16::line_steps`] gives them steps
    /// ([`Self::probe_lines16`]), else in slots ([`Self::run_avx512`]).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn run_avx2<S: Simd>(&self, simd: S, sse: Sse41, avx2: Avx2, run: &Run, out: &mut [u32]) {
        let wide16 = simd.avx512();
        let v8 = avx2.v8();
        let (mut p, mut q) = (Plans8::default(), Plans8::default());
        let n = run.len().min(out.len());
        let end = n.min(run.padded_len());
        let mut k = 0;
        while k < end {
            // SAFETY (every block): this function runs with AVX2, and
            // with AVX-512 F and BW when wide16 is true.
            let planned = unsafe { self.plans8(avx2, run, k, &mut p, wide16.is_none()) };
            if let (Some(avx512), true) = (wide16, planned && k + 8 < end && unsafe { self.plans8(avx2, run, k + 8, &mut q, false) }) {
                // Sixteen planned pixels: one lane each where they suit
                // it, else each eight in slots.
                let rgba = if let Some(steps) = line_steps(&[&p, &q], slot_lanes) {
                    unsafe { self.probe_lines16(simd, avx512, &p, &q, steps) }
                } else {
                    let mut rgba = [0; 16];
                    unsafe { self.run_avx512(simd, avx512, &p, &mut rgba[..8]) };
                    unsafe { self.run_avx512(simd, avx512, &q, &mut rgba[8..]) };
                    rgba
                };
                avx512.v16().store(&mut out[k..n], &rgba);
                k += 16;
                continue;
            }
            let mut rgba = [0; 8];
            match (planned, wide16) {
                (true, Some(avx512)) => unsafe { self.run_avx512(simd, avx512, &p, &mut rgba) },
                (true, None) => match line_steps(&[&p], eight_lane_rounds) {
                    // Eight pixels one lane each.
                    Some(steps) => rgba = self.probe_lines(v8, &LanePlans::of(v8, &p), steps),
                    None => {
                        for (j, o) in rgba.iter_mut().enumerate().take(n - k) {
                            *o = unsafe { self.probes_wide8(sse, avx2, run.uv(k + j), &p.plan[j], p.lambda[j]) };
                        }
                    }
                },
                (false, _) => {
                    for (j, o) in rgba.iter_mut().enumerate().take(n - k) {
                        *o = unsafe { self.filter_fixed_wide8(sse, avx2, run.uv(k + j), &run.derivatives(k + j)) };
                    }
                }
            }
            v8.store(&mut out[k..n], &rgba);
            k += 8;
        }
    }

    /// Writes the plans of pixels `k..k + 8` as [`Self::plan_for`] makes
    /// them into `out` (the whole [`AnisoPlan`]s and clamped LODs only when
    /// `whole`), or returns false when a lane is not the common
    /// case: the Exact model (an SVD per pixel), a NaN or infinite entry or
    /// column length, or a `rho_max / eta` whose logarithm leaves the table
    /// (zero, subnormal).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn plans8(&self, avx2: Avx2, run: &Run, k: usize, out: &mut Plans8, whole: bool) -> bool {
        if self.lod.model == LodModel::Exact || k + 8 > RUN_LEN {
            return false;
        }
        let load = |c: &[f32; RUN_LEN]| unsafe { _mm256_loadu_ps(c[k..k + 8].as_ptr()) };
        let splat = |x: f32| _mm256_set1_ps(x);
        // to_texels: the Jacobian in level-0 texels.
        let dudx = _mm256_mul_ps(load(&run.dudx), splat(self.size.x));
        let dvdx = _mm256_mul_ps(load(&run.dvdx), splat(self.size.y));
        let dudy = _mm256_mul_ps(load(&run.dudy), splat(self.size.x));
        let dvdy = _mm256_mul_ps(load(&run.dvdy), splat(self.size.y));
        // footprint: the column lengths (glam's dot order); finite lengths
        // mean finite entries, so `sanitized` would change nothing.
        let length = |x: __m256, y: __m256| _mm256_sqrt_ps(_mm256_add_ps(_mm256_mul_ps(x, x), _mm256_mul_ps(y, y)));
        let (lx, ly) = (length(dudx, dvdx), length(dudy, dvdy));
        let finite = |x: __m256| _mm256_cmp_ps::<_CMP_LT_OQ>(x, splat(f32::INFINITY));
        if _mm256_movemask_ps(_mm256_and_ps(finite(lx), finite(ly))) != 0xff {
            return false;
        }
        // lx >= ly picks column x as the major axis.
        let x_major = _mm256_cmp_ps::<_CMP_GE_OQ>(lx, ly);
        let pick = |a: __m256, b: __m256| _mm256_blendv_ps(b, a, x_major);
        let (rho_max, rho_min) = (pick(lx, ly), pick(ly, lx));
        let (major_u, major_v) = (pick(dudx, dudy), pick(dvdx, dvdy));
        // plan: no operand below is NaN (finite lengths, rho_min > 0 for
        // the division), so min/max are IEEE's and the lanes equal f32's.
        let positive = _mm256_cmp_ps::<_CMP_GT_OQ>(rho_min, _mm256_setzero_ps());
        let ratio = _mm256_blendv_ps(splat(f32::INFINITY), _mm256_div_ps(rho_max, rho_min), positive);
        let one = splat(1.0);
        let eta = _mm256_min_ps(
            _mm256_max_ps(_mm256_min_ps(ratio, splat(self.max_aniso)), one),
            _mm256_max_ps(rho_max, one),
        );
        // ceil_positive(eta - slack).clamp(1, 16); eta is in [1, 16].
        let x = _mm256_sub_ps(eta, splat(PROBE_COUNT_SLACK));
        let t = _mm256_cvttps_epi32(x);
        let up = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LT_OQ>(_mm256_cvtepi32_ps(t), x));
        let probes = _mm256_sub_epi32(t, up);
        let probes = _mm256_min_epi32(_mm256_max_epi32(probes, _mm256_set1_epi32(1)), _mm256_set1_epi32(16));
        let Some(log) = group::log2(avx2.v8(), _mm256_div_ps(rho_max, eta)) else {
            return false;
        };
        let lambda = _mm256_add_ps(log, splat(self.lod.bias));
        // span = major * (1 - 1 / eta) / size when there are probes to
        // spread, else zero.
        let keep = _mm256_sub_ps(one, _mm256_div_ps(one, eta));
        let several = _mm256_castsi256_ps(_mm256_cmpgt_epi32(probes, _mm256_set1_epi32(1)));
        let span = |m: __m256, s: f32| _mm256_and_ps(_mm256_div_ps(_mm256_mul_ps(m, keep), splat(s)), several);
        let (span_u, span_v) = (span(major_u, self.size.x), span(major_v, self.size.y));
        // LodParams::clamp, the operands in the order the scalar code
        // compiles to (a tie returns lambda).
        let clamped =
            _mm256_min_ps(splat(self.lod.max_lod), _mm256_max_ps(splat(self.lod.min_lod), lambda));
        let probes_l: [u32; 8] = unsafe { std::mem::transmute::<__m256i, [u32; 8]>(probes) };
        out.probes = probes_l;
        if whole {
            let lanes = |x: __m256| avx2.v8().to_fa(x);
            let (eta_l, lambda_l, span_ul, span_vl) = (lanes(eta), lanes(lambda), lanes(span_u), lanes(span_v));
            for (j, plan) in out.plan.iter_mut().enumerate() {
                let span = Vec2::new(span_ul[j], span_vl[j]);
                *plan = AnisoPlan { eta: eta_l[j], probes: probes_l[j], lambda: lambda_l[j], span };
            }
            out.lambda = lanes(clamped);
        }
        // What the probe groups read: probe_at's terms and the levels of
        // GroupLevels::linear_mip, lane by lane.
        let store = |to: &mut [f32; 12], x: __m256| unsafe { _mm256_storeu_ps(to.as_mut_ptr(), x) };
        store(&mut out.u, load(&run.u));
        store(&mut out.v, load(&run.v));
        store(&mut out.span_u, span_u);
        store(&mut out.span_v, span_v);
        let n = _mm256_cvtepi32_ps(probes);
        let several = _mm256_cmp_ps::<_CMP_GT_OQ>(n, one);
        store(&mut out.step, _mm256_and_ps(_mm256_div_ps(one, _mm256_sub_ps(n, one)), several));
        store(&mut out.last_probe, _mm256_sub_ps(n, one));
        store(&mut out.scale, _mm256_div_ps(one, _mm256_mul_ps(n, splat((1 << BYTE_SHIFT) as f32))));
        let last = self.texels.last_level() as i32;
        let lam = _mm256_min_ps(clamped, splat(last as f32));
        let lvl = _mm256_cvttps_epi32(lam);
        let magnified = _mm256_cmp_ps::<_CMP_LE_OQ>(clamped, _mm256_setzero_ps());
        // At the last level lam - l is 0 already; magnified lanes read one
        // level and their weight is unused, but kept 0 like the others.
        store(&mut out.weight, _mm256_andnot_ps(magnified, _mm256_sub_ps(lam, _mm256_cvtepi32_ps(lvl))));
        // Magnified lanes become -1 (all bits set).
        let level = _mm256_or_si256(lvl, _mm256_castps_si256(magnified));
        unsafe { _mm256_storeu_si256(out.level.as_mut_ptr().cast(), level) };
        true
    }

    /// [`Self::filter_fixed_wide`] with the probes eight at a time.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn filter_fixed_wide8(&self, sse: Sse41, avx2: Avx2, uv: Vec2, d: &UvDerivatives) -> u32 {
        let (p, lambda) = self.plan_for(d);
        // SAFETY: this function runs with AVX2.
        unsafe { self.probes_wide8(sse, avx2, uv, &p, lambda) }
    }

    /// The probes of plan `p` at clamped LOD `lambda`: the fixed-point
    /// line eight probes at a time where it applies, else the float probes
    /// (more than four of them eight at a time).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn probes_wide8(&self, sse: Sse41, avx2: Avx2, uv: Vec2, p: &AnisoPlan, lambda: f32) -> u32 {
        // SAFETY: this function runs with AVX2.
        let line_sums8 = |a: super::LevelLine<'_>, b: Option<super::LevelLine<'_>>, n: u32| unsafe {
            super::fixed_line8::line_sums8(avx2, &self.texels, a, b, n)
        };
        if let Some(rgba) = self.fixed_line_with(uv, p, lambda, line_sums8) {
            return rgba;
        }
        if p.probes <= 4 {
            return self.float_probes4(sse, uv, p, lambda);
        }
        self.float_probes(avx2.v8(), uv, p, lambda)
    }
}
