//! Texel access for the fast path: wrapped fetches and the two texel
//! filters (nearest, bilinear) on one level, compiled once per wrap pair and
//! encoding.

use super::wrap::{INDEX_LIMIT, WrapAxis, floor_index};
use crate::texture::{Level, TexelDecode};
use glam::{Vec2, Vec4};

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

    /// GL NEAREST on level `l`: texel `wrap(floor(u * W)), wrap(floor(v * H))`.
    #[inline(always)]
    pub fn nearest(&self, l: usize, uv: Vec2) -> Vec4 {
        let level = self.level(l);
        let i = floor_index(uv.x * level.width() as f32);
        let j = floor_index(uv.y * level.height() as f32);
        self.fetch(level, i, j)
    }

    /// GL LINEAR on level `l`: `i0 = floor(u * W - 0.5)`, weight
    /// `fract(u * W - 0.5)`, three lerps (two along u, one along v).
    #[inline(always)]
    pub fn bilinear(&self, l: usize, uv: Vec2) -> Vec4 {
        let level = self.level(l);
        let tx = uv.x * level.width() as f32 - 0.5;
        let ty = uv.y * level.height() as f32 - 0.5;
        let (i0, j0) = (floor_index(tx), floor_index(ty));
        // Weights from the coordinate clamped as floor_index clamps it, so an
        // infinite (or beyond +-2^30) coordinate has weight 0 at index
        // +-2^30, as the reference documents (unclamped, inf - 2^30 gave
        // weight 1). max/min (not clamp) so NaN yields weight 0, not a NaN colour.
        #[allow(clippy::manual_clamp)]
        let wx = (tx.clamp(-INDEX_LIMIT, INDEX_LIMIT) - i0 as f32).max(0.0).min(1.0);
        #[allow(clippy::manual_clamp)]
        let wy = (ty.clamp(-INDEX_LIMIT, INDEX_LIMIT) - j0 as f32).max(0.0).min(1.0);
        // Four wraps (not eight) and two row offsets for the 2x2 footprint.
        let [ax, ay] = level.axes();
        let (x0, x1) = (self.wrap_u.wrap(i0, ax), self.wrap_u.wrap(i0 + 1, ax));
        let w = level.width();
        let (r0, r1) = (self.wrap_v.wrap(j0, ay) * w, self.wrap_v.wrap(j0 + 1, ay) * w);
        let d = &self.decode;
        let t00 = d.decode(level.texel_at(r0 + x0));
        let t10 = d.decode(level.texel_at(r0 + x1));
        let t01 = d.decode(level.texel_at(r1 + x0));
        let t11 = d.decode(level.texel_at(r1 + x1));
        let top = t00.lerp(t10, wx);
        let bottom = t01.lerp(t11, wx);
        top.lerp(bottom, wy)
    }

    /// Bilinear in the two levels around `lambda`, lerped by its fraction;
    /// `lambda` is already clamped to `[0, last level]`.
    #[inline(always)]
    pub fn trilinear_clamped(&self, lambda: f32, uv: Vec2) -> Vec4 {
        let d = lambda as usize;
        if d >= self.last_level() {
            return self.bilinear(self.last_level(), uv);
        }
        let f = lambda - d as f32;
        self.bilinear(d, uv).lerp(self.bilinear(d + 1, uv), f)
    }

    /// Nearest texel in the two levels around `lambda`, lerped by its fraction.
    #[inline(always)]
    pub fn mip_linear_clamped(&self, lambda: f32, uv: Vec2) -> Vec4 {
        let d = lambda as usize;
        if d >= self.last_level() {
            return self.nearest(self.last_level(), uv);
        }
        let f = lambda - d as f32;
        self.nearest(d, uv).lerp(self.nearest(d + 1, uv), f)
    }
}
