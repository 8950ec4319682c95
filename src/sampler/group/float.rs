//! The f32 filters of a group of pixels on one level, written once over
//! the lane width: the decoded values of GL NEAREST and LINEAR (lane for
//! lane [`FloatArith`], the values the bump maps and environment lookups
//! read) and the emboss height slopes (lane for lane `Slopes`). A value
//! comes out as one vector per channel, lane `k` holding pixel `k`.
//!
//! Bit-identical to the scalar forms: the same f32 operations in the same
//! order (no fused multiply-add, `floor` as `roundps`, NaN through
//! `maxps`/`minps` as the scalar `max`/`min` chain handles it: see the
//! parent module); bump/stage.rs checks it on every set the CPU has. Like
//! the parent module, no closures: each function inlines into the root of
//! the set that calls it.
//!
//! [`FloatArith`]: crate::sampler::texels::FloatArith

use super::{axis, floor_index, footprint_indices, nearest as nearest_texels, wrap};
use crate::sampler::texels::Texels;
use crate::sampler::wrap::{AxisSize, WrapAxis};
use crate::simd::Vector;
use crate::texture::{Level, TexelDecode, TexelLayout, srgb_table};
use glam::Vec2;

/// Four channel vectors (RGBA), lane `k` of each holding pixel `k`.
pub(crate) type Channels<V> = [<V as Vector>::F; 4];

const BYTE: f32 = 1.0 / 255.0;
const SHORT: f32 = 1.0 / 65535.0;

/// `x as f32 * scale` per lane.
#[inline(always)]
fn unorm<V: Vector>(v: V, x: V::I, scale: f32) -> V::F {
    v.mul(v.to_float(x), v.splat(scale))
}

/// Byte `c` (0 = low) of each lane.
#[inline(always)]
fn byte<V: Vector>(v: V, t: V::I, c: u32) -> V::I {
    v.and_i(v.shr_i(t, 8 * c), v.splat_i(0xff))
}

/// The linear values of stored texels `t` (i32 lanes), as `D::decode`
/// gives them one at a time.
#[inline(always)]
pub(crate) fn decode<V: Vector, D: TexelDecode>(v: V, d: &D, t: V::I) -> Channels<V> {
    match D::LAYOUT {
        TexelLayout::Unorm8 => {
            [unorm(v, byte(v, t, 0), BYTE), unorm(v, byte(v, t, 1), BYTE), unorm(v, byte(v, t, 2), BYTE), unorm(v, byte(v, t, 3), BYTE)]
        }
        TexelLayout::Srgb8 => {
            let lut = srgb_table();
            // SAFETY: every index is a byte, inside the 256-entry table.
            unsafe {
                [v.gather_f(lut, byte(v, t, 0)), v.gather_f(lut, byte(v, t, 1)), v.gather_f(lut, byte(v, t, 2)), unorm(v, byte(v, t, 3), BYTE)]
            }
        }
        TexelLayout::Unorm16Pair => {
            let mask = v.splat_i(0xffff);
            [unorm(v, v.and_i(t, mask), SHORT), unorm(v, v.and_i(v.shr_i(t, 16), mask), SHORT), v.splat(0.0), v.splat(1.0)]
        }
        TexelLayout::Other => {
            let lanes = v.to_ia(t);
            let mut c = [V::Fa::default(); 4];
            for (k, &x) in lanes.as_ref().iter().enumerate() {
                let x = d.decode(x as u32).to_array();
                for (ch, x) in c.iter_mut().zip(x) {
                    ch.as_mut()[k] = x;
                }
            }
            [v.set_f(c[0]), v.set_f(c[1]), v.set_f(c[2]), v.set_f(c[3])]
        }
    }
}

/// The decoded texels at indices `i` of `level`.
///
/// # Safety
/// Every lane of `i` is inside the level.
#[inline(always)]
unsafe fn fetch<V: Vector, D: TexelDecode>(v: V, d: &D, level: &Level, i: V::I) -> Channels<V> {
    // SAFETY: the caller's promise.
    decode(v, d, unsafe { v.gather_i(level.texels(), i) })
}

/// The heights (first channel) at row offsets `row` plus columns `col`,
/// both wrapped on `level`.
#[inline(always)]
fn height<V: Vector, D: TexelDecode>(v: V, d: &D, level: &Level, row: V::I, col: V::I) -> V::F {
    // SAFETY: a wrapped row times the width plus a wrapped column is inside.
    unsafe { fetch(v, d, level, v.add_i(row, col))[0] }
}

/// glam's `lerp`, `a (1 - w) + b w`, of one channel.
#[inline(always)]
fn mix<V: Vector>(v: V, a: V::F, b: V::F, rest: V::F, w: V::F) -> V::F {
    v.add(v.mul(a, rest), v.mul(b, w))
}

/// glam's `lerp` per channel ([`FloatArith`]'s lerp).
///
/// [`FloatArith`]: crate::sampler::texels::FloatArith
#[inline(always)]
pub(crate) fn lerp<V: Vector>(v: V, a: Channels<V>, b: Channels<V>, w: V::F) -> Channels<V> {
    let rest = v.sub(v.splat(1.0), w);
    [mix(v, a[0], b[0], rest, w), mix(v, a[1], b[1], rest, w), mix(v, a[2], b[2], rest, w), mix(v, a[3], b[3], rest, w)]
}

/// GL NEAREST on `level`, decoded.
#[inline(always)]
pub(crate) fn nearest<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: V::F,
    vc: V::F,
) -> Channels<V> {
    decode(v, &t.decode, nearest_texels(v, t, level, u, vc))
}

/// One axis of the lanes' bilinear cells: the first index and the
/// second's weight at coordinate `c` on an axis of `n` texels.
#[inline(always)]
fn cell<V: Vector>(v: V, c: V::F, n: u32) -> (V::I, V::F) {
    axis(v, v.sub(v.mul(c, v.splat(n as f32)), v.splat(0.5)))
}

/// GL LINEAR on `level`, decoded: three lerps, two along u and one along v.
#[inline(always)]
pub(crate) fn bilinear<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: V::F,
    vc: V::F,
) -> Channels<V> {
    let ((i0, wx), (j0, wy)) = (cell(v, u, level.width()), cell(v, vc, level.height()));
    let [x0, x1, r0, r1] = footprint_indices(v, t, level, i0, j0);
    let d = &t.decode;
    // SAFETY: every index is a wrapped row offset plus a wrapped column.
    let (t00, t10, t01, t11) = unsafe {
        (
            fetch(v, d, level, v.add_i(r0, x0)),
            fetch(v, d, level, v.add_i(r0, x1)),
            fetch(v, d, level, v.add_i(r1, x0)),
            fetch(v, d, level, v.add_i(r1, x1)),
        )
    };
    lerp(v, lerp(v, t00, t10, wx), lerp(v, t01, t11, wx), wy)
}

/// `wrap(i + k)` on the lanes.
#[inline(always)]
fn wrap_at<V: Vector, W: WrapAxis>(v: V, w: &W, i: V::I, k: i32, a: &AxisSize) -> V::I {
    wrap(v, w, v.add_i(i, v.splat_i(k)), a)
}

/// The emboss slopes of GL NEAREST on `level` (`Slopes::nearest_lanes`):
/// the heights one texel left and right, up and down, differenced and
/// scaled by `s` to level-0 texels.
#[inline(always)]
pub(crate) fn nearest_slopes<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: V::F,
    vc: V::F,
    s: Vec2,
) -> (V::F, V::F) {
    let i = floor_index(v, v.mul(u, v.splat(level.width() as f32)));
    let j = floor_index(v, v.mul(vc, v.splat(level.height() as f32)));
    let [ax, ay] = level.axes();
    let width = v.splat_i(level.width() as i32);
    let (wu, wv, d) = (&t.wrap_u, &t.wrap_v, &t.decode);
    let (left, right) = (wrap_at(v, wu, i, -1, ax), wrap_at(v, wu, i, 1, ax));
    let (up, down) = (v.mul_i(wrap_at(v, wv, j, -1, ay), width), v.mul_i(wrap_at(v, wv, j, 1, ay), width));
    let (col, row) = (wrap(v, wu, i, ax), v.mul_i(wrap(v, wv, j, ay), width));
    let gx = v.sub(height(v, d, level, row, left), height(v, d, level, row, right));
    let gy = v.sub(height(v, d, level, up, col), height(v, d, level, down, col));
    (v.mul(gx, v.splat(s.x)), v.mul(gy, v.splat(s.y)))
}

/// `lerp(t0, t1, w) - lerp(t2, t3, w)` (the scalar `lerped_difference`).
#[inline(always)]
fn lerped_difference<V: Vector>(v: V, t: [V::F; 4], w: V::F) -> V::F {
    v.sub(v.add(t[0], v.mul(v.sub(t[1], t[0]), w)), v.add(t[2], v.mul(v.sub(t[3], t[2]), w)))
}

/// The emboss slopes of GL LINEAR on `level` (`Slopes::bilinear_lanes`):
/// the 4x4 block around each cell less its corners, read once.
#[inline(always)]
pub(crate) fn bilinear_slopes<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    u: V::F,
    vc: V::F,
    s: Vec2,
) -> (V::F, V::F) {
    let ((i0, wx), (j0, wy)) = (cell(v, u, level.width()), cell(v, vc, level.height()));
    let [ax, ay] = level.axes();
    let width = v.splat_i(level.width() as i32);
    let (wu, wv, d) = (&t.wrap_u, &t.wrap_v, &t.decode);
    let c = [wrap_at(v, wu, i0, -1, ax), wrap(v, wu, i0, ax), wrap_at(v, wu, i0, 1, ax), wrap_at(v, wu, i0, 2, ax)];
    let r = [
        v.mul_i(wrap_at(v, wv, j0, -1, ay), width),
        v.mul_i(wrap(v, wv, j0, ay), width),
        v.mul_i(wrap_at(v, wv, j0, 1, ay), width),
        v.mul_i(wrap_at(v, wv, j0, 2, ay), width),
    ];
    // The texels of rows 1, 2 and columns 1, 2 serve both axes; read once.
    let (h11, h12) = (height(v, d, level, r[1], c[1]), height(v, d, level, r[1], c[2]));
    let (h21, h22) = (height(v, d, level, r[2], c[1]), height(v, d, level, r[2], c[2]));
    let gx0 = lerped_difference(v, [height(v, d, level, r[1], c[0]), h11, h12, height(v, d, level, r[1], c[3])], wx);
    let gx1 = lerped_difference(v, [height(v, d, level, r[2], c[0]), h21, h22, height(v, d, level, r[2], c[3])], wx);
    let gy0 = lerped_difference(v, [height(v, d, level, r[0], c[1]), h11, h21, height(v, d, level, r[3], c[1])], wy);
    let gy1 = lerped_difference(v, [height(v, d, level, r[0], c[2]), h12, h22, height(v, d, level, r[3], c[2])], wy);
    let gx = v.add(gx0, v.mul(v.sub(gx1, gx0), wy));
    let gy = v.add(gy0, v.mul(v.sub(gy1, gy0), wx));
    (v.mul(gx, v.splat(s.x)), v.mul(gy, v.splat(s.y)))
}
