//! The anisotropic filter over a run in groups of eight pixels planned at
//! once, written once over the lane width (`simd::Vector`: four lanes with
//! SSE4.1, eight with AVX2 and AVX-512).
//!
//! Planning a pixel alone is a chain of dependent square roots, divisions
//! and a logarithm about as long as its probes; done for eight pixels
//! before any probe, the chains overlap and cost a lane width's share of
//! the instructions. Every lane does the operations of
//! [`plan`](super::plan) and [`AnisoKernel::plan_for`] in the same order,
//! so the plans, and the pixels, are bit-identical to the scalar path's
//! (tests/fast_path.rs). A planned group then takes its probes one lane
//! per pixel ([`super::lines`]) where they suit it, else in slots of
//! lanes per pixel ([`super::slots`]); with AVX-512, two planned groups
//! sixteen lanes at a time.

use super::super::fixed::BYTE_SHIFT;
use super::super::mode::LodModel;
use super::super::run::{RUN_LEN, Run};
use super::super::group;
use crate::simd::{Avx2, Avx512, Avx512Vnni, Simd, Sse41, Vector};
use super::super::wrap::WrapAxis;
use super::lines::{LanePlans, line_steps, pixel_line_sums};
use super::slots::slot_cost;
use super::{AnisoKernel, AnisoPlan, PROBE_COUNT_SLACK};
use crate::texture::TexelDecode;
use glam::Vec2;

/// What the probes of eight planned pixels read, one array per quantity
/// (padded with zeros so the slots of any of the eight read inside).
#[derive(Default)]
pub(super) struct Plans8 {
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
    /// The run on eight lanes: [`Self::run_planned`] with AVX2, and the
    /// sixteen-lane probes where the token proves AVX-512.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn run_avx2<S: Simd>(&self, simd: S, sse: Sse41, avx2: Avx2, run: &Run, out: &mut [u32]) {
        self.run_planned(simd, sse, avx2.v8(), simd.avx512(), run, out);
    }

    /// The run: each group of eight pixels planned at once (the last one
    /// over the run's padding, [`Run::pad_tail`]), then their probes
    /// ([`Self::planned_probes`]); a group with a lane that needs a special
    /// case planned pixel by pixel. With `wide16` (AVX-512, VNNI where
    /// `simd` has it) two planned groups go sixteen lanes at a time instead
    /// ([`Self::pair16`]).
    #[inline(always)]
    pub(super) fn run_planned<S: Simd, V: Vector>(&self, simd: S, sse: Sse41, v: V, wide16: Option<Avx512>, run: &Run, out: &mut [u32]) {
        let (mut p, mut q) = (Plans8::default(), Plans8::default());
        let n = run.len().min(out.len());
        let end = n.min(run.padded_len());
        let mut k = 0;
        while k < end {
            let planned = self.plans(v, run, k, &mut p);
            if let (Some(avx512), true) = (wide16, planned && k + 8 < end && self.plans(v, run, k + 8, &mut q)) {
                // SAFETY (both): the Avx512 token proves the CPU has
                // AVX-512 F and BW, and AVX2; the Avx512Vnni one VNNI too.
                let rgba = match simd.vnni() {
                    Some(vnni) => unsafe { self.pair16_vnni(vnni, &p, &q) },
                    None => unsafe { self.pair16(avx512, &p, &q) },
                };
                avx512.v16().store(&mut out[k..n], &rgba);
                k += 16;
                continue;
            }
            let mut rgba = [0; 8];
            if planned {
                self.planned_probes(v, &p, &mut rgba);
            } else {
                for (j, o) in rgba.iter_mut().enumerate().take(n - k) {
                    let (plan, lambda) = self.plan_for(&run.derivatives(k + j));
                    *o = self.probes_lanes(sse, v, run.uv(k + j), &plan, lambda);
                }
            }
            let m = (n - k).min(8);
            out[k..k + m].copy_from_slice(&rgba[..m]);
            k += 8;
        }
    }

    /// Writes what the probes of pixels `k..k + 8` read, planned as
    /// [`Self::plan_for`] plans them, into `out`, `N` at a time, or
    /// returns false when a lane is not the common case: the Exact model
    /// (an SVD per pixel), a NaN or infinite entry or column length, or a
    /// `rho_max / eta` whose logarithm leaves the table (zero, subnormal).
    #[inline(always)]
    fn plans<V: Vector>(&self, v: V, run: &Run, k: usize, out: &mut Plans8) -> bool {
        const { assert!(8 % V::N == 0, "a group of eight is whole vectors") };
        if self.lod.model == LodModel::Exact || k + 8 > RUN_LEN {
            return false;
        }
        for c in (0..8).step_by(V::N) {
            if !self.plan_lanes(v, run, k + c, c, out) {
                return false;
            }
        }
        true
    }

    /// [`Self::plans`] of pixels `at..at + N` into entries `c..c + N`.
    #[inline(always)]
    fn plan_lanes<V: Vector>(&self, v: V, run: &Run, at: usize, c: usize, out: &mut Plans8) -> bool {
        let (size_u, size_v) = (v.splat(self.size.x), v.splat(self.size.y));
        // to_texels: the Jacobian in level-0 texels.
        let dudx = v.mul(v.load(&run.dudx, at), size_u);
        let dvdx = v.mul(v.load(&run.dvdx, at), size_v);
        let dudy = v.mul(v.load(&run.dudy, at), size_u);
        let dvdy = v.mul(v.load(&run.dvdy, at), size_v);
        // footprint: the column lengths (glam's dot order); finite lengths
        // mean finite entries, so `sanitized` would change nothing.
        let lx = v.sqrt(v.add(v.mul(dudx, dudx), v.mul(dvdx, dvdx)));
        let ly = v.sqrt(v.add(v.mul(dudy, dudy), v.mul(dvdy, dvdy)));
        let infinity = v.splat(f32::INFINITY);
        if v.lt_bits(lx, infinity) & v.lt_bits(ly, infinity) != V::ALL {
            return false;
        }
        // lx >= ly picks column x as the major axis.
        let x_major = v.le_mask(ly, lx);
        let (rho_max, rho_min) = (v.select(x_major, lx, ly), v.select(x_major, ly, lx));
        let (major_u, major_v) = (v.select(x_major, dudx, dudy), v.select(x_major, dvdx, dvdy));
        // plan: no operand below is NaN (finite lengths, rho_min > 0 for
        // the division), so min/max are IEEE's and the lanes equal f32's.
        let (zero, one) = (v.splat(0.0), v.splat(1.0));
        let ratio = v.select(v.lt_mask(zero, rho_min), v.div(rho_max, rho_min), infinity);
        let eta = v.min(v.max(v.min(ratio, v.splat(self.max_aniso)), one), v.max(rho_max, one));
        // ceil_positive(eta - slack).clamp(1, 16); eta is in [1, 16].
        let x = v.sub(eta, v.splat(PROBE_COUNT_SLACK));
        let t = v.to_int(x);
        // A true comparison is -1 as an integer: one up where t < x.
        let probes = v.sub_i(t, v.bits(v.lt_mask(v.to_float(t), x)));
        let probes = v.min_i(v.max_i(probes, v.splat_i(1)), v.splat_i(16));
        let Some(log) = group::log2(v, v.div(rho_max, eta)) else {
            return false;
        };
        let lambda = v.add(log, v.splat(self.lod.bias));
        // span = major * (1 - 1 / eta) / size when there are probes to
        // spread, else zero.
        let keep = v.sub(one, v.div(one, eta));
        let n = v.to_float(probes);
        let several = v.lt_mask(one, n);
        let span_u = v.select(several, v.div(v.mul(major_u, keep), size_u), zero);
        let span_v = v.select(several, v.div(v.mul(major_v, keep), size_v), zero);
        // LodParams::clamp, the operands in the order the scalar code
        // compiles to (a tie returns lambda).
        let clamped = v.min(v.splat(self.lod.max_lod), v.max(v.splat(self.lod.min_lod), lambda));
        let probes = v.to_ia(probes);
        for (o, &p) in out.probes[c..c + V::N].iter_mut().zip(probes.as_ref()) {
            *o = p as u32;
        }
        // What the probe groups read: probe_at's terms and the levels of
        // GroupLevels::linear_mip, lane by lane.
        put(v, &mut out.u, c, v.load(&run.u, at));
        put(v, &mut out.v, c, v.load(&run.v, at));
        put(v, &mut out.span_u, c, span_u);
        put(v, &mut out.span_v, c, span_v);
        put(v, &mut out.step, c, v.select(several, v.div(one, v.sub(n, one)), zero));
        put(v, &mut out.last_probe, c, v.sub(n, one));
        put(v, &mut out.scale, c, v.div(one, v.mul(n, v.splat((1 << BYTE_SHIFT) as f32))));
        let lam = v.min(clamped, v.splat(self.texels.last_level() as f32));
        let level = v.to_int(lam);
        let magnified = v.le_mask(clamped, zero);
        // At the last level lam - l is 0 already; magnified lanes read one
        // level and their weight is unused, but kept 0 like the others.
        put(v, &mut out.weight, c, v.select(magnified, zero, v.sub(lam, v.to_float(level))));
        // Magnified lanes become -1 (all bits set).
        let level = v.to_ia(v.or_i(level, v.bits(magnified)));
        out.level[c..c + V::N].copy_from_slice(level.as_ref());
        true
    }

    /// The eight pixels planned in `p` one lane each where
    /// [`line_steps`] gives them steps, else in slots.
    #[inline(always)]
    fn planned_probes<V: Vector>(&self, v: V, p: &Plans8, rgba: &mut [u32; 8]) {
        match line_steps(&[p], slot_cost::<V>) {
            Some(steps) => {
                for at in (0..8).step_by(V::N) {
                    let lanes = self.probe_lines(v, &LanePlans::of(v, p, at), steps);
                    rgba[at..at + V::N].copy_from_slice(lanes.as_ref());
                }
            }
            None => self.run_slots(v, p, rgba),
        }
    }

    /// The sixteen pixels planned in `p` and `q` (`v` of sixteen lanes),
    /// in pixel order: one lane each where [`line_steps`] gives them
    /// steps, else each eight in slots.
    #[inline(always)]
    fn pair_probes<V: Vector>(&self, v: V, p: &Plans8, q: &Plans8) -> [u32; 16] {
        const { assert!(V::N == 16, "a pair of eight is sixteen lanes") };
        if let Some(steps) = line_steps(&[p, q], slot_cost::<V>) {
            let lanes = self.probe_lines(v, &LanePlans::of_pair(v, p, q), steps);
            let mut rgba = [0; 16];
            rgba.copy_from_slice(lanes.as_ref());
            return rgba;
        }
        let mut rgba = [0; 16];
        self.run_slots(v, p, &mut rgba[..8]);
        self.run_slots(v, q, &mut rgba[8..]);
        rgba
    }

    /// [`Self::pair_probes`] with AVX-512.
    ///
    /// # Safety
    /// The CPU must have AVX2 (the token proves AVX-512 F and BW).
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw")]
    unsafe fn pair16(&self, avx512: Avx512, p: &Plans8, q: &Plans8) -> [u32; 16] {
        self.pair_probes(avx512.v16(), p, q)
    }

    /// [`Self::pair16`] with the VNNI dot product in the lines' sums.
    ///
    /// # Safety
    /// The CPU must have AVX2 (the token proves AVX-512 F, BW and VNNI).
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw,avx512vnni")]
    unsafe fn pair16_vnni(&self, vnni: Avx512Vnni, p: &Plans8, q: &Plans8) -> [u32; 16] {
        self.pair_probes(vnni.v16_vnni(), p, q)
    }

    /// The probes of plan `p` at clamped LOD `lambda`: the fixed-point
    /// line `N` probes at a time where it applies, else the float probes
    /// (more than four of them `N` at a time).
    #[inline(always)]
    pub(super) fn probes_lanes<V: Vector>(&self, sse: Sse41, v: V, uv: Vec2, p: &AnisoPlan, lambda: f32) -> u32 {
        use super::fixed_line::line_mean;
        if let Some((a, second)) = self.fixed_lines(uv, p, lambda) {
            let (sa, sb) = pixel_line_sums(v, &self.texels, a, second.map(|(b, _)| b), p.probes);
            return line_mean(sa, second.map(|(_, w)| (sb, w)), p.probes);
        }
        if p.probes <= 4 || V::N == 4 {
            // SAFETY: the Sse41 token proves the CPU has SSE4.1.
            return unsafe { self.float_probes4(sse, uv, p, lambda) };
        }
        self.float_probes(v, uv, p, lambda)
    }
}

/// `x`'s lanes into `to[c..c + N]`.
#[inline(always)]
fn put<V: Vector>(v: V, to: &mut [f32], c: usize, x: V::F) {
    to[c..c + V::N].copy_from_slice(v.to_fa(x).as_ref());
}
