//! Four pixels at a time: the fixed-point bilinear footprint of four
//! pixels on one level with SSE4.1 (x86-64-v2, set in .cargo/config.toml).
//!
//! Every step is the lane-wise form of the scalar
//! [`Texels::bilinear_in::<FixedArith>`](super::Texels::bilinear_in) (the
//! same f32 operations in the same order, `floor` as `roundps`, NaN handled
//! by `maxps`/`minps` exactly as the scalar `max`/`min` chain handles it),
//! so a group's result is bit-identical to four scalar calls; the tests
//! check that over every wrap mode and extreme coordinates. What SIMD buys
//! is the address arithmetic: scaling, floors, clamps, weights and row
//! offsets for four pixels in one instruction each, as llvmpipe's
//! lp_bld_sample_aos.c does eight at a time. The texel loads stay scalar
//! (SSE has no gather).

use super::LodParams;
use super::fixed::{TexelPair, Weights};
use super::lod::{LOG2_TABLE, LOG2_TABLE_BITS, UvDerivatives};
use super::mode::LodModel;
use super::texels::Texels;
use super::wrap::{INDEX_LIMIT, WrapAxis};
use crate::texture::{Level, TexelDecode};
use glam::Vec2;
use std::arch::x86_64::*;

/// Four f32 lanes.
pub type Lanes = [f32; 4];

/// The fixed-point bilinear filter of level `level` at the four
/// coordinates `(u[k], v[k])`: `out[k]`'s low texel is pixel `k`'s result.
#[inline(always)]
pub fn bilinear4<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: Lanes,
    v: Lanes,
) -> [TexelPair; 4] {
    // SAFETY: SSE4.1 is enabled at compile time (this module is compiled
    // only then); the intrinsics are value operations, and the texel
    // indices come from the sealed wrap traits (always in range).
    unsafe {
        let limit = _mm_set1_ps(INDEX_LIMIT);
        let neg_limit = _mm_set1_ps(-INDEX_LIMIT);
        let half = _mm_set1_ps(0.5);
        let axis = |c: __m128, n: u32| {
            let tc = _mm_sub_ps(_mm_mul_ps(c, _mm_set1_ps(n as f32)), half);
            // floor_index: floor, then max/min against the limits (NaN
            // becomes -limit), then an exact conversion.
            let fl = _mm_min_ps(_mm_max_ps(_mm_floor_ps(tc), neg_limit), limit);
            let i0 = _mm_cvttps_epi32(fl);
            // The weight from the clamped coordinate; a NaN coordinate
            // clamps to -limit here and gives weight 0, as in the scalar path.
            let cl = _mm_min_ps(_mm_max_ps(tc, neg_limit), limit);
            let w = _mm_min_ps(_mm_max_ps(_mm_sub_ps(cl, _mm_cvtepi32_ps(i0)), _mm_setzero_ps()), _mm_set1_ps(1.0));
            // weight_units: 1/32768 steps, truncated, within 0..=32767.
            let wu = _mm_cvttps_epi32(_mm_min_ps(
                _mm_max_ps(_mm_mul_ps(w, _mm_set1_ps(super::fixed::WEIGHT_ONE)), _mm_setzero_ps()),
                _mm_set1_ps(32767.0),
            ));
            (to_i32(i0), to_i32(wu))
        };
        let (i0, wx) = axis(_mm_loadu_ps(u.as_ptr()), level.width());
        let (j0, wy) = axis(_mm_loadu_ps(v.as_ptr()), level.height());
        let [ax, ay] = level.axes();
        let x0 = t.wrap_u.wrap4(i0, ax);
        let x1 = t.wrap_u.wrap4(i0.map(|i| i + 1), ax);
        let w = level.width();
        let r0 = t.wrap_v.wrap4(j0, ay).map(|y| y * w);
        let r1 = t.wrap_v.wrap4(j0.map(|j| j + 1), ay).map(|y| y * w);
        std::array::from_fn(|k| {
            // [t00 | t01] and [t10 | t11], as FixedArith::bilinear pairs them.
            let left = TexelPair::from_texels(level.texel_at(r0[k] + x0[k]), level.texel_at(r1[k] + x0[k]));
            let right = TexelPair::from_texels(level.texel_at(r0[k] + x1[k]), level.texel_at(r1[k] + x1[k]));
            let rows = left.lerp(right, Weights::splat(wx[k] as i16));
            rows.lerp(rows.swap_halves(), Weights::splat(wy[k] as i16))
        })
    }
}

#[inline(always)]
fn to_i32(v: __m128i) -> [i32; 4] {
    // SAFETY: __m128i and [i32; 4] have the same size; every bit pattern is valid.
    unsafe { std::mem::transmute::<__m128i, [i32; 4]>(v) }
}

/// The clamped LOD ([`LodParams::lambda_texels`]) of four pixels, lane by
/// lane the same operations as the scalar path, or `None` when a lane needs
/// one of its special cases (a NaN or infinite derivative, a square that
/// under- or overflows, or the `Exact` model with its f64 SVD): the caller
/// then takes the scalar path for the group.
#[inline(always)]
pub fn lambda4(lod: &LodParams, size: Vec2, d: &[UvDerivatives]) -> Option<Lanes> {
    if lod.model == LodModel::Exact {
        return None;
    }
    // SAFETY: as in bilinear4; `d` has at least four elements (checked by
    // the slice pattern).
    unsafe {
        let [d0, d1, d2, d3] = d else { return None };
        let row = |d: &UvDerivatives| _mm_set_ps(d.duv_dy.y, d.duv_dy.x, d.duv_dx.y, d.duv_dx.x);
        let (mut a, mut b, mut c, mut e) = (row(d0), row(d1), row(d2), row(d3));
        // Rows [du/dx, dv/dx, du/dy, dv/dy] -> one register per component.
        _MM_TRANSPOSE4_PS(&mut a, &mut b, &mut c, &mut e);
        let dudx = _mm_mul_ps(a, _mm_set1_ps(size.x));
        let dvdx = _mm_mul_ps(b, _mm_set1_ps(size.y));
        let dudy = _mm_mul_ps(c, _mm_set1_ps(size.x));
        let dvdy = _mm_mul_ps(e, _mm_set1_ps(size.y));
        // Jacobian::lod's guard: the sum is finite iff no entry is NaN/inf.
        let total = _mm_add_ps(_mm_add_ps(_mm_add_ps(dudx, dudy), dvdx), dvdy);
        let finite = _mm_cmplt_ps(_mm_andnot_ps(_mm_set1_ps(-0.0), total), _mm_set1_ps(f32::INFINITY));
        if _mm_movemask_ps(finite) != 0b1111 {
            return None;
        }
        let sq = |x: __m128, y: __m128| _mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y));
        let rho2 = match lod.model {
            LodModel::Blur => _mm_max_ps(sq(dudx, dvdx), sq(dudy, dvdy)),
            LodModel::Sharp => _mm_min_ps(sq(dudx, dvdx), sq(dudy, dvdy)),
            _ => _mm_max_ps(sq(dudx, dudy), sq(dvdx, dvdy)),
        };
        let log = log2_4(rho2)?;
        let lambda = _mm_add_ps(_mm_mul_ps(_mm_set1_ps(0.5), log), _mm_set1_ps(lod.bias));
        let lambda = _mm_min_ps(_mm_max_ps(lambda, _mm_set1_ps(lod.min_lod)), _mm_set1_ps(lod.max_lod));
        Some(std::mem::transmute::<__m128, Lanes>(lambda))
    }
}

/// [`fast_log2`](super::fast_log2) on four lanes (table lookups per lane),
/// or `None` if a lane is zero, subnormal, infinite, NaN or negative.
#[inline(always)]
fn log2_4(x: __m128) -> Option<__m128> {
    // SAFETY: value operations; table indices are < 256 by construction.
    unsafe {
        let bits = _mm_castps_si128(x);
        let exp = _mm_srli_epi32(bits, 23);
        // exp in 1..=254 (a set sign bit gives exp >= 256).
        let ok = _mm_and_si128(_mm_cmpgt_epi32(exp, _mm_setzero_si128()), _mm_cmplt_epi32(exp, _mm_set1_epi32(255)));
        if _mm_movemask_ps(_mm_castsi128_ps(ok)) != 0b1111 {
            return None;
        }
        let mant = _mm_and_si128(bits, _mm_set1_epi32(0x007f_ffff));
        let k = to_i32(_mm_srli_epi32(mant, 23 - LOG2_TABLE_BITS as i32));
        let frac = _mm_mul_ps(
            _mm_cvtepi32_ps(_mm_and_si128(mant, _mm_set1_epi32((1 << (23 - LOG2_TABLE_BITS)) - 1))),
            _mm_set1_ps(1.0 / (1u32 << (23 - LOG2_TABLE_BITS)) as f32),
        );
        let e = _mm_cvtepi32_ps(_mm_sub_epi32(exp, _mm_set1_epi32(127)));
        let entry = |i: usize| LOG2_TABLE[k[i] as usize];
        let (t0, t1, t2, t3) = (entry(0), entry(1), entry(2), entry(3));
        let base = _mm_set_ps(t3[0], t2[0], t1[0], t0[0]);
        let step = _mm_set_ps(t3[1], t2[1], t1[1], t0[1]);
        Some(_mm_add_ps(_mm_add_ps(e, base), _mm_mul_ps(step, frac)))
    }
}
