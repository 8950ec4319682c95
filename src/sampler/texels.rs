//! Texel access for the fast paths: wrapped fetches and the two texel
//! filters (nearest, bilinear) on one level, compiled once per wrap pair,
//! encoding and arithmetic ([`FloatArith`] or [`FixedArith`]).

use super::fixed::{Accum, TexelPair, Weights, weight_units};
use super::wrap::{INDEX_LIMIT, WrapAxis, floor_index};
#[cfg(target_arch = "x86_64")]
use super::group::float;
#[cfg(target_arch = "x86_64")]
use crate::simd::Vector;
use crate::simd::{PairMath, Portable, Simd};
use crate::texture::{Level, TexelDecode};
use std::marker::PhantomData;
use glam::{Vec2, Vec4};

/// The arithmetic a filter runs in. [`FloatArith`] (linear f32, the
/// reference for the fast path) or [`FixedArith`] (15-bit fixed point on
/// UNORM bytes, straight to RGBA8). The filters are written once, generic
/// over this trait, so both paths share every addressing and LOD rule.
pub trait Arith: Copy {
    /// A filtered texel.
    type Value: Copy;
    /// A running sum of texels (anisotropic probes).
    type Sum: Copy;
    /// What a kernel returns.
    type Out;
    /// One stored texel.
    fn texel<D: TexelDecode>(decode: &D, t: u32) -> Self::Value;
    /// `a + (b - a) * w`, `w` in `[0, 1)`.
    fn lerp(a: Self::Value, b: Self::Value, w: f32) -> Self::Value;
    /// The bilinear blend of texels `[t00, t10, t01, t11]` (row 0 first).
    #[inline(always)]
    fn bilinear<D: TexelDecode>(decode: &D, t: [u32; 4], wx: f32, wy: f32) -> Self::Value {
        let top = Self::lerp(Self::texel(decode, t[0]), Self::texel(decode, t[1]), wx);
        let bottom = Self::lerp(Self::texel(decode, t[2]), Self::texel(decode, t[3]), wx);
        Self::lerp(top, bottom, wy)
    }
    /// A value as the kernel's output.
    fn finish(v: Self::Value) -> Self::Out;
    /// The empty sum.
    fn zero() -> Self::Sum;
    /// `s + v`.
    fn add(s: Self::Sum, v: Self::Value) -> Self::Sum;
    /// The mean of `n >= 1` summed values as output.
    fn mean(s: Self::Sum, n: u32) -> Self::Out;
}

/// Linear f32 RGBA: the kernels' [`super::SampleKernel::sample`].
#[derive(Debug, Clone, Copy)]
pub struct FloatArith;

impl Arith for FloatArith {
    type Value = Vec4;
    type Sum = Vec4;
    type Out = Vec4;
    #[inline(always)]
    fn texel<D: TexelDecode>(decode: &D, t: u32) -> Vec4 {
        decode.decode(t)
    }
    #[inline(always)]
    fn lerp(a: Vec4, b: Vec4, w: f32) -> Vec4 {
        a.lerp(b, w)
    }
    #[inline(always)]
    fn finish(v: Vec4) -> Vec4 {
        v
    }
    #[inline(always)]
    fn zero() -> Vec4 {
        Vec4::ZERO
    }
    #[inline(always)]
    fn add(s: Vec4, v: Vec4) -> Vec4 {
        s + v
    }
    #[inline(always)]
    fn mean(s: Vec4, n: u32) -> Vec4 {
        s * (1.0 / n as f32)
    }
}

/// 15-bit fixed point on the stored bytes (see [`super::fixed`]), for
/// encodings whose bytes are linear ([`TexelDecode::BYTES_ARE_LINEAR`]);
/// outputs packed RGBA8. The value's low texel is the result.
/// `M` is the token whose `pmulhrsw` the lerps use (`S::Pair` in a vector
/// root; [`Portable`], the SSE2 form, in the scalar reference): the same
/// bits either way.
#[derive(Debug, Clone, Copy)]
pub struct FixedArith<M = Portable>(PhantomData<M>);

impl<M: PairMath> Arith for FixedArith<M> {
    type Value = TexelPair<M>;
    type Sum = Accum;
    type Out = u32;
    #[inline(always)]
    fn texel<D: TexelDecode>(_: &D, t: u32) -> TexelPair<M> {
        debug_assert!(D::BYTES_ARE_LINEAR);
        TexelPair::from_texels(t, t)
    }
    #[inline(always)]
    fn lerp(a: TexelPair<M>, b: TexelPair<M>, w: f32) -> TexelPair<M> {
        a.lerp(b, Weights::splat(weight_units(w)))
    }
    /// Both rows in one value: `[t00 | t01]` and `[t10 | t11]` lerped by
    /// `wx` give `[top | bottom]`; one more lerp against the swapped value.
    #[inline(always)]
    fn bilinear<D: TexelDecode>(_: &D, t: [u32; 4], wx: f32, wy: f32) -> TexelPair<M> {
        debug_assert!(D::BYTES_ARE_LINEAR);
        let rows = TexelPair::from_texels(t[0], t[2]).lerp(TexelPair::from_texels(t[1], t[3]), Weights::splat(weight_units(wx)));
        rows.lerp(rows.swap_halves(), Weights::splat(weight_units(wy)))
    }
    #[inline(always)]
    fn finish(v: TexelPair<M>) -> u32 {
        v.low_to_rgba8()
    }
    #[inline(always)]
    fn zero() -> Accum {
        Accum::zero()
    }
    #[inline(always)]
    fn add(s: Accum, v: TexelPair<M>) -> Accum {
        s.add_low(v)
    }
    #[inline(always)]
    fn mean(s: Accum, n: u32) -> u32 {
        s.mean_to_rgba8(n)
    }
}

/// A texture's levels with the wrap modes and texel decode of one draw.
#[derive(Clone, Copy)]
pub struct Texels<'a, WU, WV, D> {
    pub(crate) levels: &'a [Level],
    pub(crate) wrap_u: WU,
    pub(crate) wrap_v: WV,
    pub(crate) decode: D,
}

impl<'a, WU: WrapAxis, WV: WrapAxis, D: TexelDecode> Texels<'a, WU, WV, D> {
    /// The index of the last level present.
    #[inline(always)]
    pub fn last_level(&self) -> usize {
        self.levels.len() - 1
    }

    /// Level `l`, clamped to the last one.
    #[inline(always)]
    pub fn level(&self, l: usize) -> &'a Level {
        &self.levels[l.min(self.levels.len() - 1)]
    }

    /// The decoded texel at integer index `(i, j)` of `level`, wrapped.
    #[inline(always)]
    pub fn fetch(&self, level: &Level, i: i32, j: i32) -> Vec4 {
        let [ax, ay] = level.axes();
        let x = self.wrap_u.wrap(i, ax);
        let y = self.wrap_v.wrap(j, ay);
        self.decode.decode(level.texel_at(y * level.width() + x))
    }

    /// The stored texel GL NEAREST picks on level `l`:
    /// `wrap(floor(u * W)), wrap(floor(v * H))`.
    #[inline(always)]
    pub fn nearest_texel(&self, l: usize, uv: Vec2) -> u32 {
        self.nearest_texels(l, &[uv.x], &[uv.y])[0]
    }

    /// [`Self::nearest_texel`] of `N` pixels, lane for lane.
    #[inline(always)]
    fn nearest_texels<const N: usize>(&self, l: usize, u: &[f32; N], v: &[f32; N]) -> [u32; N] {
        let level = self.level(l);
        let (lw, lh) = (level.width() as f32, level.height() as f32);
        let [ax, ay] = level.axes();
        let x: [u32; N] = per_lane!(N, k => self.wrap_u.wrap(floor_index(u[k] * lw), ax));
        let y: [u32; N] = per_lane!(N, k => self.wrap_v.wrap(floor_index(v[k] * lh), ay) * level.width());
        per_lane!(N, k => level.texel_at(y[k] + x[k]))
    }

    /// GL NEAREST on level `l`, decoded.
    #[inline(always)]
    pub fn nearest(&self, l: usize, uv: Vec2) -> Vec4 {
        self.nearest_in::<FloatArith>(l, uv)
    }

    /// GL NEAREST on level `l` in arithmetic `A`.
    #[inline(always)]
    pub fn nearest_in<A: Arith>(&self, l: usize, uv: Vec2) -> A::Value {
        A::texel(&self.decode, self.nearest_texel(l, uv))
    }

    /// [`Self::nearest_in`] of `N` pixels, lane for lane.
    #[inline(always)]
    pub(crate) fn nearest_lanes_in<A: Arith, const N: usize>(&self, l: usize, u: &[f32; N], v: &[f32; N]) -> [A::Value; N] {
        self.nearest_texels(l, u, v).map(|t| A::texel(&self.decode, t))
    }

    /// GL LINEAR on level `l`: `i0 = floor(u * W - 0.5)`, weight
    /// `fract(u * W - 0.5)`, three lerps (two along u, one along v).
    #[inline(always)]
    pub fn bilinear(&self, l: usize, uv: Vec2) -> Vec4 {
        self.bilinear_in::<FloatArith>(l, uv)
    }

    /// GL LINEAR on level `l` in arithmetic `A`.
    #[inline(always)]
    pub fn bilinear_in<A: Arith>(&self, l: usize, uv: Vec2) -> A::Value {
        self.bilinear_lanes_in::<A, 1>(l, &[uv.x], &[uv.y])[0]
    }

    /// [`Self::bilinear_in`] of `N` pixels: each step a loop over the
    /// lanes (vectorized in a set's root), the one-pixel filter `N = 1`.
    #[inline(always)]
    pub(crate) fn bilinear_lanes_in<A: Arith, const N: usize>(&self, l: usize, u: &[f32; N], v: &[f32; N]) -> [A::Value; N] {
        let level = self.level(l);
        // Weights from the coordinate clamped as floor_index clamps it, so an
        // infinite (or beyond +-2^30) coordinate has weight 0 at index
        // +-2^30, as the reference documents (unclamped, inf - 2^30 gave
        // weight 1). max/min (not clamp) so NaN yields weight 0, not a NaN colour.
        let cells: [([i32; 2], [f32; 2]); N] = per_lane!(N, k => Self::bilinear_cell(level, Vec2::new(u[k], v[k])));
        // Four wraps (not eight) and two row offsets for the 2x2 footprint.
        let [ax, ay] = level.axes();
        let w = level.width();
        let (x0, x1): ([u32; N], [u32; N]) =
            (per_lane!(N, k => self.wrap_u.wrap(cells[k].0[0], ax)), per_lane!(N, k => self.wrap_u.wrap(cells[k].0[0] + 1, ax)));
        let (r0, r1): ([u32; N], [u32; N]) = (
            per_lane!(N, k => self.wrap_v.wrap(cells[k].0[1], ay) * w),
            per_lane!(N, k => self.wrap_v.wrap(cells[k].0[1] + 1, ay) * w),
        );
        let t: [[u32; 4]; N] = per_lane!(N, k => [
            level.texel_at(r0[k] + x0[k]),
            level.texel_at(r0[k] + x1[k]),
            level.texel_at(r1[k] + x0[k]),
            level.texel_at(r1[k] + x1[k]),
        ]);
        per_lane!(N, k => A::bilinear(&self.decode, t[k], cells[k].1[0], cells[k].1[1]))
    }

    /// The index of the texel below-left of `uv` on `level` and the
    /// bilinear weights: GL LINEAR's `i0 = floor(u W - 0.5)` and `fract`.
    #[inline(always)]
    fn bilinear_cell(level: &Level, uv: Vec2) -> ([i32; 2], [f32; 2]) {
        let tx = uv.x * level.width() as f32 - 0.5;
        let ty = uv.y * level.height() as f32 - 0.5;
        let (i0, j0) = (floor_index(tx), floor_index(ty));
        #[allow(clippy::manual_clamp)]
        let wx = (tx.clamp(-INDEX_LIMIT, INDEX_LIMIT) - i0 as f32).max(0.0).min(1.0);
        #[allow(clippy::manual_clamp)]
        let wy = (ty.clamp(-INDEX_LIMIT, INDEX_LIMIT) - j0 as f32).max(0.0).min(1.0);
        ([i0, j0], [wx, wy])
    }
}

/// Pixels per group of the f32 field filters ([`LevelField::bilinear_group`]):
/// eight f32 lanes, one AVX2 register or two SSE ones, which the compiler
/// vectorizes from array code in each instruction set's root.
pub(crate) const GROUP: usize = 8;

/// One value per pixel of a group.
pub(crate) type Group<T> = [T; GROUP];

/// `[expr for k in 0..N]` as a plain loop over the lanes. Not
/// `std::array::from_fn`: it calls the closure through a shared helper
/// that is not inlined, so the lane code would be compiled without the
/// features of the instruction set's root it runs in (libm `floorf`, no
/// vectors).
macro_rules! per_lane {
    ($n:expr, $k:ident => $e:expr) => {{
        let mut lanes = [{
            let $k = 0;
            $e
        }; $n];
        for $k in 1..$n {
            lanes[$k] = $e;
        }
        lanes
    }};
}
pub(crate) use per_lane;

/// A quantity filtered over a texture's levels with the texel filters of
/// one level (nearest, bilinear): the texture's colours ([`Colors`]) or
/// the emboss height slopes ([`Slopes`]). The level rules of the mip
/// modes (which levels, the lerp between two) are written once over it.
pub(crate) trait LevelField {
    /// The filtered value.
    type Value: Copy;
    /// The index of the last level present.
    fn last_level(&self) -> usize;
    /// GL NEAREST on level `l`.
    fn nearest(&self, l: usize, uv: Vec2) -> Self::Value;
    /// GL LINEAR on level `l`.
    fn bilinear(&self, l: usize, uv: Vec2) -> Self::Value;
    /// `a + (b - a) w`.
    fn lerp(a: Self::Value, b: Self::Value, w: f32) -> Self::Value;
    /// [`Self::nearest`] of a group of pixels (fields with lane code
    /// override it; the results are the same bits).
    #[inline(always)]
    fn nearest_group(&self, l: usize, u: &Group<f32>, v: &Group<f32>) -> Group<Self::Value> {
        per_lane!(GROUP, k => self.nearest(l, Vec2::new(u[k], v[k])))
    }
    /// [`Self::bilinear`] of a group of pixels.
    #[inline(always)]
    fn bilinear_group(&self, l: usize, u: &Group<f32>, v: &Group<f32>) -> Group<Self::Value> {
        per_lane!(GROUP, k => self.bilinear(l, Vec2::new(u[k], v[k])))
    }

    /// The clamped LODs of a group's pixels on the field's lanes, where it
    /// has lanes and no pixel needs the scalar special cases (the same
    /// bits as [`LodParams::lambda_texels`](super::LodParams::lambda_texels)
    /// of each); `None` otherwise.
    #[inline(always)]
    fn group_lambda(&self, lod: &super::LodParams, size: Vec2, g: &super::run::GroupCoords) -> Option<Group<f32>> {
        let _ = (lod, size, g);
        None
    }

    /// Bilinear in the two levels around `lambda` (clamped to `[0, last
    /// level]`), lerped by its fraction.
    #[inline(always)]
    fn trilinear(&self, lambda: f32, uv: Vec2) -> Self::Value {
        let d = lambda as usize;
        if d >= self.last_level() {
            return self.bilinear(self.last_level(), uv);
        }
        Self::lerp(self.bilinear(d, uv), self.bilinear(d + 1, uv), lambda - d as f32)
    }
}

/// A texture's colours in arithmetic `A`, as a [`LevelField`].
pub(crate) struct Colors<'t, 'a, WU, WV, D, A> {
    texels: &'t Texels<'a, WU, WV, D>,
    arith: PhantomData<A>,
}

impl<'t, 'a, WU, WV, D, A> Colors<'t, 'a, WU, WV, D, A> {
    #[inline(always)]
    pub(crate) fn new(texels: &'t Texels<'a, WU, WV, D>) -> Self {
        Self { texels, arith: PhantomData }
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode, A: Arith> LevelField for Colors<'_, '_, WU, WV, D, A> {
    type Value = A::Value;
    #[inline(always)]
    fn last_level(&self) -> usize {
        self.texels.last_level()
    }
    #[inline(always)]
    fn nearest(&self, l: usize, uv: Vec2) -> A::Value {
        self.texels.nearest_in::<A>(l, uv)
    }
    #[inline(always)]
    fn bilinear(&self, l: usize, uv: Vec2) -> A::Value {
        self.texels.bilinear_in::<A>(l, uv)
    }
    #[inline(always)]
    fn nearest_group(&self, l: usize, u: &Group<f32>, v: &Group<f32>) -> Group<A::Value> {
        self.texels.nearest_lanes_in::<A, GROUP>(l, u, v)
    }
    #[inline(always)]
    fn bilinear_group(&self, l: usize, u: &Group<f32>, v: &Group<f32>) -> Group<A::Value> {
        self.texels.bilinear_lanes_in::<A, GROUP>(l, u, v)
    }
    #[inline(always)]
    fn lerp(a: A::Value, b: A::Value, w: f32) -> A::Value {
        A::lerp(a, b, w)
    }
}

/// The emboss height slopes of a height map (h in the first channel):
/// `(h(u - 1/W_l, v) - h(u + 1/W_l, v), h(u, v - 1/H_l) - h(u, v + 1/H_l))`
/// with the texel filter of level `l`, scaled to level-0 texels by `(W_l /
/// W_0, H_l / H_0)` (docs/scene-format.md). One texel's step moves the
/// filter's footprint by one index, so the four lookups are one read of
/// the neighbourhood (for bilinear, a 4x4 block less its corners), each
/// index wrapped as the shifted lookup wraps it.
pub(crate) struct Slopes<'t, 'a, WU, WV, D> {
    texels: &'t Texels<'a, WU, WV, D>,
}

impl<'t, 'a, WU: WrapAxis, WV: WrapAxis, D: TexelDecode> Slopes<'t, 'a, WU, WV, D> {
    #[inline(always)]
    pub(crate) fn new(texels: &'t Texels<'a, WU, WV, D>) -> Self {
        Self { texels }
    }

    /// `(W_l / W_0, H_l / H_0)`.
    #[inline(always)]
    fn to_level0(&self, level: &Level) -> Vec2 {
        let l0 = self.texels.level(0);
        Vec2::new(level.width() as f32 / l0.width() as f32, level.height() as f32 / l0.height() as f32)
    }

    /// The height of the texel at index `i` of `level`.
    #[inline(always)]
    fn stored(&self, level: &Level, i: u32) -> f32 {
        self.texels.decode.decode(level.texel_at(i)).x
    }

    /// The height of texel `(i, j)` of `level`, wrapped.
    #[inline(always)]
    fn h(&self, level: &Level, i: i32, j: i32) -> f32 {
        self.texels.fetch(level, i, j).x
    }

    /// The central differences at texel `(i, j)` of level `l`, scaled to
    /// level-0 texels: what EWA weights per texel.
    #[inline(always)]
    pub(crate) fn at_texel(&self, level: &Level, i: i32, j: i32) -> Vec2 {
        let d = Vec2::new(self.h(level, i - 1, j) - self.h(level, i + 1, j), self.h(level, i, j - 1) - self.h(level, i, j + 1));
        d * self.to_level0(level)
    }
}

/// `lerp(t0, t1, w) - lerp(t2, t3, w)`: the difference of the lookups one
/// texel before and one after along a line of four texels.
#[inline(always)]
fn lerped_difference(t: [f32; 4], w: f32) -> f32 {
    (t[0] + (t[1] - t[0]) * w) - (t[2] + (t[3] - t[2]) * w)
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> Slopes<'_, '_, WU, WV, D> {
    /// [`LevelField::nearest`] of `N` pixels on level `l`. The one-pixel
    /// filter is `N = 1`: each step is a loop over the lanes, so the
    /// compiler vectorizes it in an instruction set's root and every lane
    /// does exactly the one-pixel operations.
    #[inline(always)]
    pub(crate) fn nearest_lanes<const N: usize>(&self, l: usize, u: &[f32; N], v: &[f32; N]) -> [Vec2; N] {
        let level = self.texels.level(l);
        let (lw, lh) = (level.width() as f32, level.height() as f32);
        let i: [i32; N] = per_lane!(N, k => floor_index(u[k] * lw));
        let j: [i32; N] = per_lane!(N, k => floor_index(v[k] * lh));
        let [ax, ay] = level.axes();
        let w = level.width();
        let (wu, wv) = (&self.texels.wrap_u, &self.texels.wrap_v);
        // Texels (i -+ 1, j) and (i, j -+ 1).
        let (left, right): ([u32; N], [u32; N]) = (per_lane!(N, k => wu.wrap(i[k] - 1, ax)), per_lane!(N, k => wu.wrap(i[k] + 1, ax)));
        let (up, down): ([u32; N], [u32; N]) = (per_lane!(N, k => wv.wrap(j[k] - 1, ay) * w), per_lane!(N, k => wv.wrap(j[k] + 1, ay) * w));
        let (col, row): ([u32; N], [u32; N]) = (per_lane!(N, k => wu.wrap(i[k], ax)), per_lane!(N, k => wv.wrap(j[k], ay) * w));
        let gx: [f32; N] = per_lane!(N, k => self.stored(level, row[k] + left[k]) - self.stored(level, row[k] + right[k]));
        let gy: [f32; N] = per_lane!(N, k => self.stored(level, up[k] + col[k]) - self.stored(level, down[k] + col[k]));
        let s = self.to_level0(level);
        per_lane!(N, k => Vec2::new(gx[k], gy[k]) * s)
    }

    /// [`LevelField::bilinear`] of `N` pixels on level `l`, as
    /// [`Self::nearest_lanes`] is written.
    #[inline(always)]
    pub(crate) fn bilinear_lanes<const N: usize>(&self, l: usize, u: &[f32; N], v: &[f32; N]) -> [Vec2; N] {
        let level = self.texels.level(l);
        let cells: [([i32; 2], [f32; 2]); N] = per_lane!(N, k => Texels::<WU, WV, D>::bilinear_cell(level, Vec2::new(u[k], v[k])));
        // The 4x4 block around the cell less its corners: rows j0, j0 + 1
        // at columns i0 - 1 ..= i0 + 2 (x), columns i0, i0 + 1 at rows
        // j0 - 1 ..= j0 + 2 (y); eight wraps, twelve texels (the two shared
        // ones read twice).
        let [ax, ay] = level.axes();
        let w = level.width();
        let (wu, wv) = (&self.texels.wrap_u, &self.texels.wrap_v);
        let mut col = [[0u32; N]; 4];
        let mut row = [[0u32; N]; 4];
        for c in 0..4 {
            col[c] = per_lane!(N, k => wu.wrap(cells[k].0[0] + c as i32 - 1, ax));
            row[c] = per_lane!(N, k => wv.wrap(cells[k].0[1] + c as i32 - 1, ay) * w);
        }
        // h[r][c]: the height at row r, column c of the block.
        let mut h = [[[0f32; N]; 4]; 4];
        for (r, c) in [(1, 0), (1, 1), (1, 2), (1, 3), (2, 0), (2, 1), (2, 2), (2, 3), (0, 1), (3, 1), (0, 2), (3, 2)] {
            h[r][c] = per_lane!(N, k => self.stored(level, row[r][k] + col[c][k]));
        }
        let s = self.to_level0(level);
        per_lane!(N, k => {
            let t = |r: usize, c: usize| h[r][c][k];
            let [wx, wy] = cells[k].1;
            let (gx0, gx1) = (lerped_difference([t(1, 0), t(1, 1), t(1, 2), t(1, 3)], wx), lerped_difference([t(2, 0), t(2, 1), t(2, 2), t(2, 3)], wx));
            let (gy0, gy1) = (lerped_difference([t(0, 1), t(1, 1), t(2, 1), t(3, 1)], wy), lerped_difference([t(0, 2), t(1, 2), t(2, 2), t(3, 2)], wy));
            Vec2::new(gx0 + (gx1 - gx0) * wy, gy0 + (gy1 - gy0) * wx) * s
        })
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> LevelField for Slopes<'_, '_, WU, WV, D> {
    type Value = Vec2;
    #[inline(always)]
    fn last_level(&self) -> usize {
        self.texels.last_level()
    }
    #[inline(always)]
    fn nearest(&self, l: usize, uv: Vec2) -> Vec2 {
        self.nearest_lanes(l, &[uv.x], &[uv.y])[0]
    }
    #[inline(always)]
    fn bilinear(&self, l: usize, uv: Vec2) -> Vec2 {
        self.bilinear_lanes(l, &[uv.x], &[uv.y])[0]
    }
    #[inline(always)]
    fn nearest_group(&self, l: usize, u: &Group<f32>, v: &Group<f32>) -> Group<Vec2> {
        self.nearest_lanes(l, u, v)
    }
    #[inline(always)]
    fn bilinear_group(&self, l: usize, u: &Group<f32>, v: &Group<f32>) -> Group<Vec2> {
        self.bilinear_lanes(l, u, v)
    }
    #[inline(always)]
    fn lerp(a: Vec2, b: Vec2, w: f32) -> Vec2 {
        a + (b - a) * w
    }
}

/// A field whose texel filters also have a form over vector lanes
/// ([`group::float`](super::group::float)): the f32 colours and the emboss
/// slopes. [`OnLanes`] runs its groups on them.
pub(crate) trait LaneField: LevelField<Value: Default> {
    /// Whether four lanes (SSE4.1) beat the one-pixel code, for the
    /// nearest and the bilinear filter: they pay for the slopes' bilinear
    /// arithmetic on one height per pixel, not for nearest's few
    /// operations around lane-by-lane loads, nor for colours, whose
    /// one-pixel code already holds a pixel's four channels in one
    /// register (as measured on SSE4.1).
    const FOUR_LANES_PAY: [bool; 2];
    /// The texel filter (`LINEAR`: bilinear, else nearest) on level `l` of
    /// the pixels whose coordinates are the lanes of `u` and `v`, into
    /// `out[..V::N]`; the same bits as [`LevelField::nearest`] or
    /// [`LevelField::bilinear`] of each.
    #[cfg(target_arch = "x86_64")]
    fn filter_lanes<V: Vector, const LINEAR: bool>(&self, v: V, l: usize, u: V::F, vc: V::F, out: &mut [Self::Value]);
}

#[cfg(target_arch = "x86_64")]
impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> LaneField for Colors<'_, '_, WU, WV, D, FloatArith> {
    const FOUR_LANES_PAY: [bool; 2] = [false, false];
    #[inline(always)]
    fn filter_lanes<V: Vector, const LINEAR: bool>(&self, v: V, l: usize, u: V::F, vc: V::F, out: &mut [Vec4]) {
        let level = self.texels.level(l);
        let c = if LINEAR { float::bilinear(v, self.texels, level, u, vc) } else { float::nearest(v, self.texels, level, u, vc) };
        v.store_pixels(c, out);
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> LaneField for Colors<'_, '_, WU, WV, D, FloatArith> {
    const FOUR_LANES_PAY: [bool; 2] = [false, false];
}

#[cfg(target_arch = "x86_64")]
impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> LaneField for Slopes<'_, '_, WU, WV, D> {
    const FOUR_LANES_PAY: [bool; 2] = [false, true];
    #[inline(always)]
    fn filter_lanes<V: Vector, const LINEAR: bool>(&self, v: V, l: usize, u: V::F, vc: V::F, out: &mut [Vec2]) {
        let level = self.texels.level(l);
        let s = self.to_level0(level);
        let (gx, gy) =
            if LINEAR { float::bilinear_slopes(v, self.texels, level, u, vc, s) } else { float::nearest_slopes(v, self.texels, level, u, vc, s) };
        v.store_pairs([gx, gy], out);
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> LaneField for Slopes<'_, '_, WU, WV, D> {
    const FOUR_LANES_PAY: [bool; 2] = [false, true];
}

/// A field whose groups run on the widest f32 lanes the token `S` proves:
/// eight from AVX2 on (a group is eight pixels), four with SSE4.1 where
/// they pay ([`LaneField::FOUR_LANES_PAY`]), and one pixel at a time
/// otherwise. Every width gives the same bits.
pub(crate) struct OnLanes<F, S>(pub(crate) F, pub(crate) S);

impl<F: LaneField, S: Simd> OnLanes<F, S> {
    #[inline(always)]
    fn group<const LINEAR: bool>(&self, l: usize, u: &Group<f32>, v: &Group<f32>) -> Group<F::Value> {
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(avx2) = self.1.avx2() {
                return lanes_group::<F, _, LINEAR>(&self.0, avx2.v8(), l, u, v);
            }
            if let (true, Some(sse)) = (F::FOUR_LANES_PAY[LINEAR as usize], self.1.sse41()) {
                return lanes_group::<F, _, LINEAR>(&self.0, sse.v4(), l, u, v);
            }
        }
        if LINEAR { self.0.bilinear_group(l, u, v) } else { self.0.nearest_group(l, u, v) }
    }
}

/// A group's texel filter on `f`, `V::N` pixels at a time.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lanes_group<F: LaneField, V: Vector, const LINEAR: bool>(f: &F, v: V, l: usize, u: &Group<f32>, vc: &Group<f32>) -> Group<F::Value> {
    let mut out = [F::Value::default(); GROUP];
    for k in (0..GROUP).step_by(V::N) {
        f.filter_lanes::<V, LINEAR>(v, l, v.load(u, k), v.load(vc, k), &mut out[k..]);
    }
    out
}

impl<F: LaneField, S: Simd> LevelField for OnLanes<F, S> {
    type Value = F::Value;
    #[inline(always)]
    fn last_level(&self) -> usize {
        self.0.last_level()
    }
    #[inline(always)]
    fn nearest(&self, l: usize, uv: Vec2) -> F::Value {
        self.0.nearest(l, uv)
    }
    #[inline(always)]
    fn bilinear(&self, l: usize, uv: Vec2) -> F::Value {
        self.0.bilinear(l, uv)
    }
    #[inline(always)]
    fn nearest_group(&self, l: usize, u: &Group<f32>, v: &Group<f32>) -> Group<F::Value> {
        self.group::<false>(l, u, v)
    }
    #[inline(always)]
    fn bilinear_group(&self, l: usize, u: &Group<f32>, v: &Group<f32>) -> Group<F::Value> {
        self.group::<true>(l, u, v)
    }
    #[inline(always)]
    fn lerp(a: F::Value, b: F::Value, w: f32) -> F::Value {
        F::lerp(a, b, w)
    }
    #[inline(always)]
    fn group_lambda(&self, lod: &super::LodParams, size: Vec2, g: &super::run::GroupCoords) -> Option<Group<f32>> {
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(avx2) = self.1.avx2() {
                return lanes_lambda(avx2.v8(), lod, size, g);
            }
            if let Some(sse) = self.1.sse41() {
                return lanes_lambda(sse.v4(), lod, size, g);
            }
        }
        let _ = (lod, size, g);
        None
    }
}

/// [`LevelField::group_lambda`] `V::N` pixels at a time.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lanes_lambda<V: Vector>(v: V, lod: &super::LodParams, size: Vec2, g: &super::run::GroupCoords) -> Option<Group<f32>> {
    let mut out = [0.0; GROUP];
    for k in (0..GROUP).step_by(V::N) {
        let d = [v.load(&g.d[0], k), v.load(&g.d[1], k), v.load(&g.d[2], k), v.load(&g.d[3], k)];
        let l = v.to_fa(super::group::lambda_of(v, lod, size, d)?);
        out[k..k + V::N].copy_from_slice(l.as_ref());
    }
    Some(out)
}

/// A field's texel filter on level 0 for each group of pixels (point and
/// bilinear kernels): [`LevelField::bilinear_group`] if `LINEAR`, else
/// [`LevelField::nearest_group`].
pub(crate) struct Level0<F, const LINEAR: bool>(pub(crate) F);

impl<F: LevelField, const LINEAR: bool> super::run::GroupOp for Level0<F, LINEAR> {
    type Out = F::Value;
    #[inline(always)]
    fn group(&self, g: &super::run::GroupCoords) -> Group<F::Value> {
        if LINEAR { self.0.bilinear_group(0, &g.u, &g.v) } else { self.0.nearest_group(0, &g.u, &g.v) }
    }
}
