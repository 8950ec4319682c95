//! The lane vectors the group kernels are written over: one trait,
//! implemented once per instruction set (`sse41.rs`, `avx2.rs`,
//! `avx512.rs`), so nearest, bilinear, wrap, LOD and log2 exist once
//! (`sampler::group`) and are instantiated per set.
//!
//! A vector holds `N` f32 or i32 lanes, one per pixel of a group, in
//! 128-bit blocks of four; the same bits read as 16-bit lanes hold
//! fixed-point channels, and the byte shuffles act within each block (as
//! `pshufb` does on every width), so the two-pixels-per-block layouts of
//! the fixed-point values are one layout over the width.
//!
//! Every method is a value operation marked `#[inline(always)]` and has no
//! `#[target_feature]` of its own: a vector is only made from the token of
//! a set the CPU has (the proof the intrinsics need), and the kernels run
//! inside that set's `#[target_feature]` functions, where the intrinsics
//! inline. Gathers read memory and are `unsafe`: the caller proves every
//! index in bounds.
// Only x86_64 implements the trait so far (the portable path is scalar).
#![cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]

use glam::{Vec2, Vec4};

/// The fixed-point format of the 16-bit channel lanes: a byte `b` is
/// `b << BYTE_SHIFT` (15 bits, so `pmulhrsw` lerps stay in range).
pub(crate) const BYTE_SHIFT: i32 = 7;

/// `pshufb` masks, per block, pairing i32 lanes (0, 1) or (2, 3) as
/// (low texel, high texel) of the 16-bit channel lanes: a group's
/// per-pixel weights spread to the channels of [`Vector::expand`]'s
/// halves.
pub(crate) const PAIR: [[i8; 16]; 2] = {
    let mut m = [[0i8; 16]; 2];
    let mut p = 0;
    while p < 2 {
        let mut b = 0;
        while b < 16 {
            let lane = 2 * p + b / 8;
            m[p][b] = (4 * lane + b % 2) as i8;
            b += 1;
        }
        p += 1;
    }
    m
};

/// `N` lanes of one instruction set (see the module docs).
pub(crate) trait Vector: Copy + Send + Sync + 'static {
    /// Lanes (pixels) per vector.
    const N: usize;
    /// The lane mask with every lane's bit set (`N` low bits).
    const ALL: u32;
    /// `N` f32 lanes.
    type F: Copy;
    /// `N` i32 lanes (or `2N` i16, `4N` u8 lanes).
    type I: Copy;
    /// `N` f32 values.
    type Fa: Copy + Default + AsRef<[f32]> + AsMut<[f32]>;
    /// `N` i32 values.
    type Ia: Copy + Default + AsRef<[i32]> + AsMut<[i32]>;
    /// `N` packed RGBA8 values.
    type Ua: Copy + Default + AsRef<[u32]> + AsMut<[u32]>;

    // f32 lanes.
    fn splat(self, x: f32) -> Self::F;
    /// `c[k..k + N]`, or zeros where that is out of range.
    fn load(self, c: &[f32], k: usize) -> Self::F;
    fn set_f(self, a: Self::Fa) -> Self::F;
    fn to_fa(self, x: Self::F) -> Self::Fa;
    fn add(self, a: Self::F, b: Self::F) -> Self::F;
    fn sub(self, a: Self::F, b: Self::F) -> Self::F;
    fn mul(self, a: Self::F, b: Self::F) -> Self::F;
    /// `maxps`: `b` where either is NaN, as the scalar `max` chain.
    fn max(self, a: Self::F, b: Self::F) -> Self::F;
    /// `minps`: `b` where either is NaN.
    fn min(self, a: Self::F, b: Self::F) -> Self::F;
    fn floor(self, a: Self::F) -> Self::F;
    fn abs(self, a: Self::F) -> Self::F;
    /// IEEE division, as the scalar `/`.
    fn div(self, a: Self::F, b: Self::F) -> Self::F;
    /// IEEE square root, as `f32::sqrt`.
    fn sqrt(self, a: Self::F) -> Self::F;
    /// The lanes where `a < b` (ordered: false for NaN), as bits.
    fn lt_bits(self, a: Self::F, b: Self::F) -> u32;
    /// All bits set in the lanes where `a < b` (ordered), else zero;
    /// `a > b` is `lt_mask(b, a)`.
    fn lt_mask(self, a: Self::F, b: Self::F) -> Self::F;
    /// All bits set where `a <= b` (ordered), else zero.
    fn le_mask(self, a: Self::F, b: Self::F) -> Self::F;
    /// `a` in the lanes `mask` (a comparison's result) sets, else `b`.
    fn select(self, mask: Self::F, a: Self::F, b: Self::F) -> Self::F;
    /// Truncating conversion to i32.
    fn to_int(self, a: Self::F) -> Self::I;
    fn to_float(self, a: Self::I) -> Self::F;
    /// Lane `j`: `(z0 + (k + j) as f64 * dz) as f32`, the product and the
    /// sum in f64, rounded once to f32 (the depth of pixel `k + j` of a
    /// span, as the scalar depth test computes it).
    fn depths(self, z0: f64, dz: f64, k: usize) -> Self::F;
    /// The f32 lanes' bits as i32 lanes.
    fn bits(self, a: Self::F) -> Self::I;
    /// i32 lanes' bits as f32 lanes.
    fn bits_f(self, a: Self::I) -> Self::F;

    // i32 lanes.
    fn splat_i(self, x: i32) -> Self::I;
    fn set_i(self, a: Self::Ia) -> Self::I;
    fn to_ia(self, x: Self::I) -> Self::Ia;
    fn add_i(self, a: Self::I, b: Self::I) -> Self::I;
    fn sub_i(self, a: Self::I, b: Self::I) -> Self::I;
    /// The low 32 bits of the products.
    fn mul_i(self, a: Self::I, b: Self::I) -> Self::I;
    fn and_i(self, a: Self::I, b: Self::I) -> Self::I;
    fn min_i(self, a: Self::I, b: Self::I) -> Self::I;
    fn max_i(self, a: Self::I, b: Self::I) -> Self::I;
    /// Logical right shift by `k` (a constant after inlining, so an
    /// immediate shift).
    fn shr_i(self, a: Self::I, k: u32) -> Self::I;
    /// Left shift by `k`.
    fn shl_i(self, a: Self::I, k: u32) -> Self::I;
    /// The lanes where `a > b`, as bits.
    fn gt_bits_i(self, a: Self::I, b: Self::I) -> u32;
    /// The lanes where `a == b`, as bits.
    fn eq_bits_i(self, a: Self::I, b: Self::I) -> u32;
    /// `x`, with 0 where `x == y`.
    fn zero_where_eq(self, x: Self::I, y: Self::I) -> Self::I;
    /// `x - d` where `x > t`, else `x`.
    fn sub_where_gt(self, x: Self::I, t: Self::I, d: Self::I) -> Self::I;
    /// `x - floor(x * inv) * d` of each lane, through f64 (`inv` about
    /// `1 / d`; the caller corrects the one-off results).
    fn rem_f64(self, x: Self::I, d: i32, inv: f64) -> Self::I;

    /// `table[idx[k]]` per lane.
    ///
    /// # Safety
    /// Every lane of `idx` is a valid index of `table`.
    unsafe fn gather_f(self, table: &[f32], idx: Self::I) -> Self::F;
    /// `texels[idx[k]]` per lane.
    ///
    /// # Safety
    /// Every lane of `idx` is a valid index of `texels`.
    unsafe fn gather_i(self, texels: &[u32], idx: Self::I) -> Self::I;
    /// The texel pairs `texels[i], texels[i + 1]` of each lane `i` of
    /// `idx` as u64 lanes (`texels[i]` low): entry `h` holds, in block
    /// `b`, the pairs of lanes `4b + 2h` and `4b + 2h + 1`.
    ///
    /// # Safety
    /// `i + 1` is a valid index of `texels` for every lane `i` of `idx`.
    unsafe fn gather_pairs(self, texels: &[u32], idx: Self::I) -> [Self::I; 2];
    /// Per block, `[a0 b0 a1 b1]` and `[a2 b2 a3 b3]` of the i32 lanes.
    fn interleave_i(self, a: Self::I, b: Self::I) -> [Self::I; 2];
    /// Per block, i32 lanes `[x0 x1 x2 x3]` -> `[x0 x2 x1 x3]`.
    fn swap_middle(self, x: Self::I) -> Self::I;

    // 16-bit channel lanes (15-bit fixed point, `fixed::BYTE_SHIFT`).
    /// The bytes as 15-bit lanes, per block `[t0 t1 t2 t3]` ->
    /// `([t0 | t1], [t2 | t3])`.
    fn expand(self, t: Self::I) -> (Self::I, Self::I);
    /// `a + mulhrs(b - a, w)` per i16 lane (`TexelPair::lerp`'s lanes).
    fn lerp16(self, a: Self::I, b: Self::I, w: Self::I) -> Self::I;
    /// The bytes of `x` shuffled within each block by `mask` (`pshufb`).
    fn shuffle_bytes(self, x: Self::I, mask: &[i8; 16]) -> Self::I;
    /// Per block, `a`'s two and `b`'s two 15-bit pixels rounded to RGBA8
    /// and packed in that order.
    fn pack_rgba8(self, a: Self::I, b: Self::I) -> Self::Ua;
    /// The RGBA sums of the first `used` pixels of the fixed-point values
    /// `(a, b)` (in [`expand`](Self::expand)'s layout). Lanes are
    /// non-negative, widened to i32 before any sum, so the order of the
    /// additions does not matter.
    fn pixel_sums(self, a: Self::I, b: Self::I, used: u32) -> [i32; 4];

    // Integer operations of the fixed-point probe lines and their sums.
    /// Conversion rounding to nearest, ties to even (the MXCSR default).
    fn round_to_int(self, a: Self::F) -> Self::I;
    /// Arithmetic right shift by `k`.
    fn sra_i(self, a: Self::I, k: u32) -> Self::I;
    fn or_i(self, a: Self::I, b: Self::I) -> Self::I;
    /// The low 16 bits of the products of the i16 lanes.
    fn mul16(self, a: Self::I, b: Self::I) -> Self::I;
    /// `acc` plus the pairwise products of the i16 lanes summed into i32
    /// lanes (`pmaddwd`; no pair can overflow for the line weights).
    fn dot_add(self, acc: Self::I, x: Self::I, w: Self::I) -> Self::I;
    /// `x` where the lane's bit of `keep` is set, else 0.
    fn keep_lanes(self, x: Self::I, keep: u32) -> Self::I;
    /// `acc + x` where the lane's bit of `keep` is set, else `acc`.
    fn add_where(self, acc: Self::I, x: Self::I, keep: u32) -> Self::I;
    /// `x[idx[k]]` per i32 lane, across blocks (`idx` in `0..N`).
    fn permute_i(self, x: Self::I, idx: Self::I) -> Self::I;
    /// Per block, the i16 lanes widened to i32: `(low four, high four)`.
    fn widen16(self, x: Self::I) -> (Self::I, Self::I);
    /// Per block, the i32 lanes of `a` then `b` saturated to i16.
    fn packs_i32(self, a: Self::I, b: Self::I) -> Self::I;
    /// Per block, the i16 lanes of `a` then `b` saturated to u8.
    fn packus_i16(self, a: Self::I, b: Self::I) -> Self::I;

    /// The i32 lanes as packed RGBA8 values (stored texels).
    fn to_ua(self, x: Self::I) -> Self::Ua;
    /// The first `out.len()` (at most `N`) of `rgba` into `out`, one
    /// masked store where the set has it.
    fn store(self, out: &mut [u32], rgba: &Self::Ua);

    /// Lane `j` holds `j`: a group's lane indices.
    #[inline(always)]
    fn lane_indices(self) -> Self::I {
        let mut idx = Self::Ia::default();
        for (j, i) in idx.as_mut().iter_mut().enumerate() {
            *i = j as i32;
        }
        self.set_i(idx)
    }

    /// Pixels from channel lanes (a 4 x N transpose): `out[k]` is lane `k`
    /// of `c[0]`, `c[1]`, `c[2]`, `c[3]`, for `k < N` (`out` holds at
    /// least `N`). Sets with in-lane shuffles override this lane-by-lane
    /// form.
    #[inline(always)]
    fn store_pixels(self, c: [Self::F; 4], out: &mut [Vec4]) {
        let (r, g, b, a) = (self.to_fa(c[0]), self.to_fa(c[1]), self.to_fa(c[2]), self.to_fa(c[3]));
        for (k, o) in out[..Self::N].iter_mut().enumerate() {
            *o = Vec4::new(r.as_ref()[k], g.as_ref()[k], b.as_ref()[k], a.as_ref()[k]);
        }
    }
    /// Pairs from two channels' lanes: `out[k]` is lane `k` of `c[0]`,
    /// `c[1]`, for `k < N` (`out` holds at least `N`).
    #[inline(always)]
    fn store_pairs(self, c: [Self::F; 2], out: &mut [Vec2]) {
        let (x, y) = (self.to_fa(c[0]), self.to_fa(c[1]));
        for (k, o) in out[..Self::N].iter_mut().enumerate() {
            *o = Vec2::new(x.as_ref()[k], y.as_ref()[k]);
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::simd::{InstructionSet, Simd, WithSimd};

    /// Lane `k` of channel `c` is `10 k + c`.
    fn channel<V: Vector>(v: V, c: usize) -> V::F {
        let mut a = V::Fa::default();
        for (k, x) in a.as_mut().iter_mut().enumerate() {
            *x = (10 * k + c) as f32;
        }
        v.set_f(a)
    }

    fn check<V: Vector>(v: V) {
        let mut px = [Vec4::NAN; 17];
        v.store_pixels([channel(v, 0), channel(v, 1), channel(v, 2), channel(v, 3)], &mut px);
        let mut pairs = [Vec2::NAN; 17];
        v.store_pairs([channel(v, 0), channel(v, 1)], &mut pairs);
        for k in 0..V::N {
            let x = (10 * k) as f32;
            assert_eq!(px[k], Vec4::new(x, x + 1.0, x + 2.0, x + 3.0), "{} lanes, pixel {k}", V::N);
            assert_eq!(pairs[k], Vec2::new(x, x + 1.0), "{} lanes, pair {k}", V::N);
        }
        assert!(px[V::N].is_nan() && pairs[V::N].is_nan(), "nothing past N is written");
    }

    struct Transposes;

    impl WithSimd for Transposes {
        type Output = usize;
        fn with_simd<S: Simd>(self, s: S) -> usize {
            let mut checked = 0;
            if let Some(x) = s.sse41() {
                check(x.v4());
                checked += 1;
            }
            if let Some(x) = s.avx2() {
                check(x.v8());
                checked += 1;
            }
            if let Some(x) = s.avx512() {
                check(x.v16());
                checked += 1;
            }
            checked
        }
    }

    #[test]
    fn pixels_and_pairs_are_the_channel_lanes_transposed_on_every_set() {
        // The widest set's token proves every narrower one.
        let widest = InstructionSet::detect().resolve().unwrap();
        let sets = [InstructionSet::Sse41, InstructionSet::Avx2, InstructionSet::Avx512];
        assert_eq!(widest.dispatch(Transposes), sets.iter().filter(|s| s.is_available()).count());
    }
}
