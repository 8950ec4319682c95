//! Texel access for the fast paths: wrapped fetches and the two texel
//! filters (nearest, bilinear) on one level, compiled once per wrap pair,
//! encoding and arithmetic ([`FloatArith`] or [`FixedArith`]).

use super::fixed::{Accum, TexelPair, Weights, weight_units};
use super::wrap::{INDEX_LIMIT, WrapAxis, floor_index};
use crate::simd::{PairMath, Portable};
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
        let level = self.level(l);
        let i = floor_index(uv.x * level.width() as f32);
        let j = floor_index(uv.y * level.height() as f32);
        let [ax, ay] = level.axes();
        level.texel_at(self.wrap_v.wrap(j, ay) * level.width() + self.wrap_u.wrap(i, ax))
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

    /// GL LINEAR on level `l`: `i0 = floor(u * W - 0.5)`, weight
    /// `fract(u * W - 0.5)`, three lerps (two along u, one along v).
    #[inline(always)]
    pub fn bilinear(&self, l: usize, uv: Vec2) -> Vec4 {
        self.bilinear_in::<FloatArith>(l, uv)
    }

    /// GL LINEAR on level `l` in arithmetic `A`.
    #[inline(always)]
    pub fn bilinear_in<A: Arith>(&self, l: usize, uv: Vec2) -> A::Value {
        let level = self.level(l);
        // Weights from the coordinate clamped as floor_index clamps it, so an
        // infinite (or beyond +-2^30) coordinate has weight 0 at index
        // +-2^30, as the reference documents (unclamped, inf - 2^30 gave
        // weight 1). max/min (not clamp) so NaN yields weight 0, not a NaN colour.
        let ([i0, j0], [wx, wy]) = Self::bilinear_cell(level, uv);
        // Four wraps (not eight) and two row offsets for the 2x2 footprint.
        let [ax, ay] = level.axes();
        let (x0, x1) = (self.wrap_u.wrap(i0, ax), self.wrap_u.wrap(i0 + 1, ax));
        let w = level.width();
        let (r0, r1) = (self.wrap_v.wrap(j0, ay) * w, self.wrap_v.wrap(j0 + 1, ay) * w);
        let t = [level.texel_at(r0 + x0), level.texel_at(r0 + x1), level.texel_at(r1 + x0), level.texel_at(r1 + x1)];
        A::bilinear(&self.decode, t, wx, wy)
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

    /// Nearest texels in the two levels around `lambda`, lerped.
    #[inline(always)]
    fn mip_linear(&self, lambda: f32, uv: Vec2) -> Self::Value {
        let d = lambda as usize;
        if d >= self.last_level() {
            return self.nearest(self.last_level(), uv);
        }
        Self::lerp(self.nearest(d, uv), self.nearest(d + 1, uv), lambda - d as f32)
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

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> LevelField for Slopes<'_, '_, WU, WV, D> {
    type Value = Vec2;
    #[inline(always)]
    fn last_level(&self) -> usize {
        self.texels.last_level()
    }
    #[inline(always)]
    fn nearest(&self, l: usize, uv: Vec2) -> Vec2 {
        let level = self.texels.level(l);
        let i = floor_index(uv.x * level.width() as f32);
        let j = floor_index(uv.y * level.height() as f32);
        self.at_texel(level, i, j)
    }
    #[inline(always)]
    fn bilinear(&self, l: usize, uv: Vec2) -> Vec2 {
        let level = self.texels.level(l);
        let ([i0, j0], [wx, wy]) = Texels::<WU, WV, D>::bilinear_cell(level, uv);
        // The 4x4 block around the cell less its corners: rows j0, j0 + 1
        // at columns i0 - 1 ..= i0 + 2 (x), columns i0, i0 + 1 at rows
        // j0 - 1 ..= j0 + 2 (y); eight wraps, twelve texels (the two shared
        // ones read twice).
        let [ax, ay] = level.axes();
        let w = level.width();
        // (Written out: array::map's closures were left as calls.)
        let (wu, wv) = (&self.texels.wrap_u, &self.texels.wrap_v);
        let col = [wu.wrap(i0 - 1, ax), wu.wrap(i0, ax), wu.wrap(i0 + 1, ax), wu.wrap(i0 + 2, ax)];
        let row = [wv.wrap(j0 - 1, ay) * w, wv.wrap(j0, ay) * w, wv.wrap(j0 + 1, ay) * w, wv.wrap(j0 + 2, ay) * w];
        macro_rules! t {
            ($r:literal, $c:literal) => {
                self.stored(level, row[$r] + col[$c])
            };
        }
        let x0 = [t!(1, 0), t!(1, 1), t!(1, 2), t!(1, 3)];
        let x1 = [t!(2, 0), t!(2, 1), t!(2, 2), t!(2, 3)];
        let y0 = [t!(0, 1), t!(1, 1), t!(2, 1), t!(3, 1)];
        let y1 = [t!(0, 2), t!(1, 2), t!(2, 2), t!(3, 2)];
        let (gx0, gx1) = (lerped_difference(x0, wx), lerped_difference(x1, wx));
        let (gy0, gy1) = (lerped_difference(y0, wy), lerped_difference(y1, wy));
        let g = Vec2::new(gx0 + (gx1 - gx0) * wy, gy0 + (gy1 - gy0) * wx);
        g * self.to_level0(level)
    }
    #[inline(always)]
    fn lerp(a: Vec2, b: Vec2, w: f32) -> Vec2 {
        a + (b - a) * w
    }
}
