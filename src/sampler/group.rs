//! The fixed-point filters of a group of pixels, written once over the
//! lane width ([`Vector`]: four lanes on SSE4.1, eight on AVX2, sixteen
//! on AVX-512): the clamped LOD ([`lambda`]), the nearest texels
//! ([`nearest`]) and bilinear footprints ([`bilinear`]) on one level, the
//! vector wraps, and [`FixedGroup`], the group's 15-bit values for the
//! remaining lerps.
//!
//! Every step is the lane-wise form of the scalar fixed-point path
//! ([`Texels::bilinear_in::<FixedArith>`](super::Texels::bilinear_in) and
//! friends: the same f32 operations in the same order, `floor` as
//! `roundps`, NaN handled by `maxps`/`minps` exactly as the scalar
//! `max`/`min` chain handles it), so a group's result is bit-identical to
//! `N` scalar calls on every set; tests/fast_path.rs checks that over every
//! mode, wrap pair, LOD model and extreme input with each set forced. What
//! the lanes buy is the arithmetic and, from AVX2 on, the gathers, as
//! llvmpipe's lp_bld_sample_aos.c does it eight at a time.
//!
//! The functions are `#[inline(always)]` and free of closures, so each is
//! compiled into the `#[target_feature]` function of the set that calls it.
//! Their f32 forms (the values of [`FloatArith`](super::texels::FloatArith)
//! and the emboss slopes) are in [`float`].

use super::LodParams;
use super::fixed::{Accum, WEIGHT_ONE};
use super::lod::{LOG2_TABLE, LOG2_TABLE_BITS};
use super::mode::{LodModel, WrapMode};
use super::run::Run;
use super::texels::Texels;
use super::wrap::{AxisSize, INDEX_LIMIT, WrapAxis};
use crate::simd::{PAIR, Vector};
use crate::texture::{Level, TexelDecode};
use glam::Vec2;

/// A group's fixed-point values: in each 128-bit block `b`, `a` holds
/// pixels `4b` and `4b + 1` and `b` pixels `4b + 2` and `4b + 3`, each as
/// RGBA in four i16 lanes (a `TexelPair`'s low and high texel). Two pixels
/// per register halve the vertical and mip-level lerps against the
/// one-pixel form, and the in-block shuffles are the same on every width.
#[derive(Clone, Copy)]
pub(crate) struct FixedGroup<V: Vector> {
    v: V,
    a: V::I,
    b: V::I,
}

impl<V: Vector> FixedGroup<V> {
    /// Stored texels (i32 lanes in pixel order) as the pixels' values
    /// (nearest filtering).
    #[inline(always)]
    pub(crate) fn from_texels(v: V, t: V::I) -> Self {
        let (a, b) = v.expand(t);
        Self { v, a, b }
    }

    /// The two registers `[a, b]` (module layout).
    #[inline(always)]
    pub(crate) fn parts(self) -> [V::I; 2] {
        [self.a, self.b]
    }

    /// Pixel `k`: `self + (other - self) * w[k]`, weights in 1/32768 units
    /// in the i32 lanes of `w`.
    #[inline(always)]
    pub(crate) fn lerp(self, other: Self, w: V::I) -> Self {
        let v = self.v;
        Self {
            v,
            a: v.lerp16(self.a, other.a, v.shuffle_bytes(w, &PAIR[0])),
            b: v.lerp16(self.b, other.b, v.shuffle_bytes(w, &PAIR[1])),
        }
    }

    /// `other`'s pixels in the lanes `upper` (a comparison's lane mask)
    /// sets, else this group's.
    #[inline(always)]
    pub(crate) fn select(self, upper: V::F, other: Self) -> Self {
        // Pixel j of a block is i32 lanes 2j and 2j + 1 of `a` (j < 2) or
        // of `b`: its mask lane twice.
        let v = self.v;
        let m = v.bits(upper);
        let [ma, mb] = v.interleave_i(m, m);
        Self { v, a: select_i(v, ma, other.a, self.a), b: select_i(v, mb, other.b, self.b) }
    }

    /// The pixels rounded to RGBA8, in pixel order
    /// (`TexelPair::low_to_rgba8` per pixel).
    #[inline(always)]
    pub(crate) fn to_rgba8(self) -> V::Ua {
        self.v.pack_rgba8(self.a, self.b)
    }

    /// `acc` plus the first `used` pixels (anisotropic probes).
    #[inline(always)]
    pub(crate) fn add_to(self, acc: Accum, used: u32) -> Accum {
        acc.add_sums(self.v.pixel_sums(self.a, self.b, used))
    }
}

/// `a` in the i32 lanes whose `mask` lane is all ones, else `b`.
#[inline(always)]
fn select_i<V: Vector>(v: V, mask: V::I, a: V::I, b: V::I) -> V::I {
    v.bits(v.select(v.bits_f(mask), v.bits_f(a), v.bits_f(b)))
}

/// The run's `u` and `v` of pixels `k..k + N`.
#[inline(always)]
pub(crate) fn uv<V: Vector>(v: V, run: &Run, k: usize) -> (V::F, V::F) {
    (v.load(&run.u, k), v.load(&run.v, k))
}

/// [`weight_units`](super::fixed::weight_units) of each lane.
#[inline(always)]
pub(crate) fn weight_units<V: Vector>(v: V, w: V::F) -> V::I {
    let w = v.mul(w, v.splat(WEIGHT_ONE));
    v.to_int(v.min(v.max(w, v.splat(0.0)), v.splat(32767.0)))
}

/// `floor_index(c * n)` of each lane: floor, max/min against the limits
/// (NaN becomes -limit), convert.
#[inline(always)]
fn floor_index<V: Vector>(v: V, tc: V::F) -> V::I {
    let limit = INDEX_LIMIT;
    v.to_int(v.min(v.max(v.floor(tc), v.splat(-limit)), v.splat(limit)))
}

/// The stored texels GL NEAREST picks on `level` at the coordinates
/// (the lane-wise [`Texels::nearest_texel`]), as i32 lanes.
#[inline(always)]
pub(crate) fn nearest<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: V::F,
    vc: V::F,
) -> V::I {
    let [ax, ay] = level.axes();
    let x = wrap(v, &t.wrap_u, floor_index(v, v.mul(u, v.splat(level.width() as f32))), ax);
    let y = wrap(v, &t.wrap_v, floor_index(v, v.mul(vc, v.splat(level.height() as f32))), ay);
    let i = v.add_i(v.mul_i(y, v.splat_i(level.width() as i32)), x);
    // SAFETY: every lane is a wrapped y * width + wrapped x, inside the level.
    unsafe { v.gather_i(level.texels(), i) }
}

/// One axis of the bilinear footprint at texel coordinate `tc`: the first
/// index and the f32 weight of the second, with every clamp of the scalar
/// path (`Texels::bilinear_cell`).
#[inline(always)]
fn axis<V: Vector>(v: V, tc: V::F) -> (V::I, V::F) {
    let (limit, neg_limit) = (v.splat(INDEX_LIMIT), v.splat(-INDEX_LIMIT));
    let i0 = floor_index(v, tc);
    // The weight from the clamped coordinate; a NaN coordinate clamps to
    // -limit here and gives weight 0, as in the scalar path.
    let cl = v.min(v.max(tc, neg_limit), limit);
    (i0, v.min(v.max(v.sub(cl, v.to_float(i0)), v.splat(0.0)), v.splat(1.0)))
}

/// [`axis`] with the weight in fixed-point units.
#[inline(always)]
fn clamped_axis<V: Vector>(v: V, tc: V::F) -> (V::I, V::I) {
    let (i0, w) = axis(v, tc);
    (i0, weight_units(v, w))
}

/// [`clamped_axis`] where `|tc| < 2^30`: every clamp there is the
/// identity (floor(tc) is an integer in [-2^30, tc], so its conversion
/// back is exact; tc - floor(tc) is exact and in [0, 1), and its weight,
/// below 32768, truncates as the clamped one does), so they are skipped.
#[inline(always)]
fn inside_axis<V: Vector>(v: V, tc: V::F) -> (V::I, V::I) {
    let fl = v.floor(tc);
    (v.to_int(fl), v.to_int(v.mul(v.sub(tc, fl), v.splat(WEIGHT_ONE))))
}

/// The fixed-point bilinear filter of `level` at the coordinates, lane by
/// lane [`Texels::bilinear_in::<FixedArith>`](super::Texels::bilinear_in).
#[inline(always)]
pub(crate) fn bilinear<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: V::F,
    vc: V::F,
) -> FixedGroup<V> {
    let half = v.splat(0.5);
    let tu = v.sub(v.mul(u, v.splat(level.width() as f32)), half);
    let tv = v.sub(v.mul(vc, v.splat(level.height() as f32)), half);
    let limit = v.splat(INDEX_LIMIT);
    let inside = v.lt_bits(v.abs(tu), limit) & v.lt_bits(v.abs(tv), limit) == V::ALL;
    let ((i0, wx), (j0, wy)) =
        if inside { (inside_axis(v, tu), inside_axis(v, tv)) } else { (clamped_axis(v, tu), clamped_axis(v, tv)) };
    let (top, bottom) = footprint_rows(v, t, level, i0, j0);
    FixedGroup { v, a: footprint(v, top[0], bottom[0], wx, wy, 0), b: footprint(v, top[1], bottom[1], wx, wy, 1) }
}

/// The rows of each lane's bilinear footprint on `level` with texel
/// `(i0, j0)` at its top left (unwrapped), as u64 texel pairs (left |
/// right << 32), `(top, bottom)`, entry `h` holding lanes `4b + 2h` and
/// `4b + 2h + 1` in block `b` (as [`Vector::gather_pairs`]).
#[inline(always)]
pub(crate) fn footprint_rows<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    i0: V::I,
    j0: V::I,
) -> ([V::I; 2], [V::I; 2]) {
    let [x0, x1, r0, r1] = footprint_indices(v, t, level, i0, j0);
    let texels = level.texels();
    let (i00, i01) = (v.add_i(r0, x0), v.add_i(r1, x0));
    if v.eq_bits_i(x1, v.add_i(x0, v.splat_i(1))) == V::ALL {
        // Both texels of each row are adjacent (the common case): one
        // 64-bit load per row, as llvmpipe fetches them.
        // SAFETY: every index is y * width + x0 with wrapped y and x0 + 1 =
        // x1 < width (checked just above), so both texels are inside.
        unsafe { (v.gather_pairs(texels, i00), v.gather_pairs(texels, i01)) }
    } else {
        // A row wraps between its texels: one texel per lane, interleaved.
        // SAFETY: every index is a wrapped y * width + wrapped x.
        unsafe {
            let (i10, i11) = (v.add_i(r0, x1), v.add_i(r1, x1));
            (
                v.interleave_i(v.gather_i(texels, i00), v.gather_i(texels, i10)),
                v.interleave_i(v.gather_i(texels, i01), v.gather_i(texels, i11)),
            )
        }
    }
}

/// The wrapped columns `x0`, `x1` and row offsets `r0`, `r1` (wrapped row
/// times the width) of each lane's bilinear footprint on `level` with
/// texel `(i0, j0)` at its top left (unwrapped).
#[inline(always)]
fn footprint_indices<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    i0: V::I,
    j0: V::I,
) -> [V::I; 4] {
    let [ax, ay] = level.axes();
    let x0 = wrap(v, &t.wrap_u, i0, ax);
    let x1 = wrap_next(v, &t.wrap_u, x0, i0, ax);
    let width = v.splat_i(level.width() as i32);
    let y0 = wrap(v, &t.wrap_v, j0, ay);
    let r1 = v.mul_i(wrap_next(v, &t.wrap_v, y0, j0, ay), width);
    [x0, x1, v.mul_i(y0, width), r1]
}

/// Two pixels' bilinear values per block from their rows' texel pairs
/// `[p.t0 p.t1 q.t0 q.t1]`: split into (left, right) halves, lerped across
/// by `wx` and down by `wy` (pair `h` of the weights).
#[inline(always)]
fn footprint<V: Vector>(v: V, top: V::I, bottom: V::I, wx: V::I, wy: V::I, h: usize) -> V::I {
    let (tl, tr) = v.expand(v.swap_middle(top));
    let (bl, br) = v.expand(v.swap_middle(bottom));
    let (wxp, wyp) = (v.shuffle_bytes(wx, &PAIR[h]), v.shuffle_bytes(wy, &PAIR[h]));
    v.lerp16(v.lerp16(tl, tr, wxp), v.lerp16(bl, br, wxp), wyp)
}

/// [`WrapAxis::wrap`] on the lanes: repeat and mirror on power-of-two
/// axes are masks (mirror as `min(m, 2n - 1 - m)` of `m = i mod 2n`, which
/// equals GL's fold), clamp is a max/min, the rest an exact f64 remainder;
/// a wrap without a vector form goes four lanes at a time.
#[inline(always)]
pub(crate) fn wrap<V: Vector, W: WrapAxis>(v: V, w: &W, i: V::I, a: &AxisSize) -> V::I {
    let n = a.len() as i32;
    let pot = a.len().is_power_of_two();
    match W::MODE {
        Some(WrapMode::Repeat) if pot => v.and_i(i, v.splat_i(n - 1)),
        Some(WrapMode::Mirror) if pot => mirror(v, v.and_i(i, v.splat_i(2 * n - 1)), n),
        Some(WrapMode::Clamp) => v.min_i(v.max_i(i, v.splat_i(0)), v.splat_i(n - 1)),
        Some(WrapMode::Repeat) => rem(v, i, n, a.inverse(false)),
        Some(WrapMode::Mirror) => mirror(v, rem(v, i, 2 * n, a.inverse(true)), n),
        None => {
            let lanes = v.to_ia(i);
            let mut out = V::Ia::default();
            for (o, l) in out.as_mut().chunks_exact_mut(4).zip(lanes.as_ref().chunks_exact(4)) {
                let r = w.wrap4([l[0], l[1], l[2], l[3]], a);
                for (o, r) in o.iter_mut().zip(r) {
                    *o = r as i32;
                }
            }
            v.set_i(out)
        }
    }
}

/// GL's mirror fold of `m = i mod 2n`.
#[inline(always)]
fn mirror<V: Vector>(v: V, m: V::I, n: i32) -> V::I {
    v.min_i(m, v.sub_i(v.splat_i(2 * n - 1), m))
}

/// The wrapped `i + 1` given the wrapped `i` (`x = wrap(i)`): on a
/// non-power-of-two repeat axis that is `x + 1`, or 0 past the last texel,
/// which saves a second remainder; otherwise the plain wrap of `i + 1`.
#[inline(always)]
pub(crate) fn wrap_next<V: Vector, W: WrapAxis>(v: V, w: &W, x: V::I, i: V::I, a: &AxisSize) -> V::I {
    let one = v.splat_i(1);
    if W::MODE == Some(WrapMode::Repeat) && !a.len().is_power_of_two() {
        return v.zero_where_eq(v.add_i(x, one), v.splat_i(a.len() as i32));
    }
    wrap(v, w, v.add_i(i, one), a)
}

/// `i mod d` in `0..d` with `|i| <= 2^30 + 2`, `d <= 2^15`, `inv = 1 / d`
/// (see [`AxisSize::inverse`]): exact, the same integers as the scalar
/// remainder. The f64 floor is one short only where the result came out
/// as `d` or more.
#[inline(always)]
fn rem<V: Vector>(v: V, i: V::I, d: i32, inv: f64) -> V::I {
    v.sub_where_gt(v.rem_f64(i, d, inv), v.splat_i(d - 1), v.splat_i(d))
}

/// The clamped LOD ([`LodParams::lambda_texels`]) of pixels `k..k + N`,
/// lane by lane the same operations as the scalar path, or `None` when a
/// lane needs one of its special cases (a NaN or infinite derivative, a
/// square that under- or overflows, the `Exact` model with its f64 SVD, a
/// group past the run's end): the caller then takes the scalar path.
#[inline(always)]
pub(crate) fn lambda<V: Vector>(v: V, lod: &LodParams, size: Vec2, run: &Run, k: usize) -> Option<V::F> {
    if k + V::N > run.dudx.len() {
        return None;
    }
    lambda_of(v, lod, size, [v.load(&run.dudx, k), v.load(&run.dvdx, k), v.load(&run.dudy, k), v.load(&run.dvdy, k)])
}

/// [`lambda`] of the lanes' derivatives `[dudx, dvdx, dudy, dvdy]`.
#[inline(always)]
pub(crate) fn lambda_of<V: Vector>(v: V, lod: &LodParams, size: Vec2, d: [V::F; 4]) -> Option<V::F> {
    let (sx, sy) = (v.splat(size.x), v.splat(size.y));
    let (dudx, dvdx, dudy, dvdy) = (v.mul(d[0], sx), v.mul(d[1], sy), v.mul(d[2], sx), v.mul(d[3], sy));
    // Jacobian::lod's guard: the sum is finite iff no entry is NaN/inf.
    let total = v.add(v.add(v.add(dudx, dudy), dvdx), dvdy);
    if v.lt_bits(v.abs(total), v.splat(f32::INFINITY)) != V::ALL {
        return None;
    }
    let rho2 = match lod.model {
        LodModel::Blur => v.max(square_sum(v, dudx, dvdx), square_sum(v, dudy, dvdy)),
        LodModel::Sharp => v.min(square_sum(v, dudx, dvdx), square_sum(v, dudy, dvdy)),
        LodModel::Lockheed => v.max(square_sum(v, dudx, dudy), square_sum(v, dvdx, dvdy)),
        // The f64 SVD stays scalar.
        LodModel::Exact => return None,
    };
    let lambda = v.add(v.mul(v.splat(0.5), log2(v, rho2)?), v.splat(lod.bias));
    Some(v.min(v.max(lambda, v.splat(lod.min_lod)), v.splat(lod.max_lod)))
}

/// `x * x + y * y` per lane (no fused multiply-add, as the scalar path).
#[inline(always)]
fn square_sum<V: Vector>(v: V, x: V::F, y: V::F) -> V::F {
    v.add(v.mul(x, x), v.mul(y, y))
}

/// [`fast_log2`](super::fast_log2) per lane (two table gathers), or `None`
/// if a lane is zero, subnormal, infinite, NaN or negative.
#[inline(always)]
pub(crate) fn log2<V: Vector>(v: V, x: V::F) -> Option<V::F> {
    let bits = v.bits(x);
    let exp = v.shr_i(bits, 23);
    // exp in 1..=254 (a set sign bit gives exp >= 256).
    if v.gt_bits_i(exp, v.splat_i(0)) & v.gt_bits_i(v.splat_i(255), exp) != V::ALL {
        return None;
    }
    let mant = v.and_i(bits, v.splat_i(0x007f_ffff));
    let k = v.shr_i(mant, 23 - LOG2_TABLE_BITS);
    let frac_bits = v.and_i(mant, v.splat_i((1 << (23 - LOG2_TABLE_BITS)) - 1));
    let frac = v.mul(v.to_float(frac_bits), v.splat(1.0 / (1u32 << (23 - LOG2_TABLE_BITS)) as f32));
    let e = v.to_float(v.sub_i(exp, v.splat_i(127)));
    // Entry k is [base, step] at float offset 2k.
    let table = LOG2_TABLE.as_flattened();
    let k2 = v.shl_i(k, 1);
    // SAFETY: k has LOG2_TABLE_BITS bits, so 2k + 1 is inside the table.
    let (base, step) = unsafe { (v.gather_f(table, k2), v.gather_f(&table[1..], k2)) };
    Some(v.add(v.add(e, base), v.mul(step, frac)))
}

pub(crate) mod float;

#[cfg(test)]
mod tests {
    use super::super::wrap::{MirrorWrap, RepeatWrap};
    use super::*;
    use crate::simd::{InstructionSet, Lanes, Simd, WithSimd};

    /// Indices across every size class and the whole index range, both
    /// ends and the multiples of `n`.
    fn indices(n: u32) -> Vec<i32> {
        // Up to 2^30 + 2: the slopes' 4x4 blocks reach two texels past a
        // clamped index.
        let edge = (1i32 << 30) + 2;
        let mut idx: Vec<i32> = vec![-edge, edge, 0, -1, 1, edge - 1, -edge + 1];
        for k in -3i32..=3 {
            let m = k * n as i32;
            idx.extend([m - 1, m, m + 1]);
            let big = (edge / n as i32) * n as i32 * k.signum();
            idx.extend([big - 1, big, big + 1]);
        }
        let mut x = 0x9e37_79b9u32;
        for _ in 0..400 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            idx.push((x as i64 % (2 * edge as i64 + 1) - edge as i64) as i32);
        }
        idx.retain(|i| i.abs() <= edge);
        idx
    }

    /// The vector wraps of every lane width this CPU has, against the scalar wrap.
    struct Wraps;
    impl WithSimd for Wraps {
        type Output = usize;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> usize {
            let mut checked = 0;
            if let Some(sse) = simd.sse41() {
                checked += check(sse.v4());
            }
            if let Some(avx2) = simd.avx2() {
                checked += check(avx2.v8());
            }
            if let Some(avx512) = simd.avx512() {
                checked += check(avx512.v16());
            }
            checked
        }
    }

    fn check<V: Vector>(v: V) -> usize {
        let mut sizes: Vec<u32> = (1..=70).collect();
        sizes.extend([200, 300, 1023, 1025, 4097, 12345, 16383, 16384]);
        for n in sizes {
            let a = AxisSize::new(n);
            for c in indices(n).chunks(V::N) {
                let mut l = V::Ia::default();
                l.as_mut()[..c.len()].copy_from_slice(c);
                let i = v.set_i(l);
                let (rep, mir) = (v.to_ia(wrap(v, &RepeatWrap, i, &a)), v.to_ia(wrap(v, &MirrorWrap, i, &a)));
                for (k, &i) in l.as_ref().iter().enumerate() {
                    assert_eq!(rep.as_ref()[k] as u32, RepeatWrap.wrap(i, &a), "{} lanes: repeat n {n} i {i}", V::N);
                    assert_eq!(mir.as_ref()[k] as u32, MirrorWrap.wrap(i, &a), "{} lanes: mirror n {n} i {i}", V::N);
                }
            }
        }
        1
    }

    #[test]
    fn vector_remainder_equals_the_scalar_wrap_on_every_lane_width() {
        let lanes: Lanes = InstructionSet::Auto.resolve().unwrap();
        let widths = lanes.dispatch(Wraps);
        // SSE4.1 on every x86_64 test machine, and every wider set it has.
        let expected = 1 + usize::from(crate::simd::Avx2::new().is_some()) + usize::from(crate::simd::Avx512::new().is_some());
        assert_eq!(widths, expected);
    }
}
