//! Wrapping integer texel indices (GL 4.6 section 8.14.2, table 8.20).
//!
//! Wrapping acts on the integer index, after `floor`, so it is exact for
//! every index: no float `fract` that rounds at large magnitudes. Each mode
//! is a type so the texel loop is compiled once per mode; a pair of
//! different modes goes through [`MixedWrap`], which branches per axis on a
//! value that is constant for the whole draw.

use super::mode::WrapMode;

/// The largest index magnitude kept before wrapping. Float coordinates are
/// clamped to it before conversion so `as i32` never saturates unevenly; it
/// is a multiple of every mirror period `2n` for power-of-two `n <= 2^14`,
/// and wraps exactly (in i64) for the others.
pub const INDEX_LIMIT: f32 = (1u32 << 30) as f32;

/// Converts a continuous texel coordinate to the integer index `floor(x)`,
/// clamped to +-[`INDEX_LIMIT`]; NaN maps to `-INDEX_LIMIT`.
///
/// The comparisons are written so they compile to `maxss`/`minss` (which
/// pass the bound through for NaN), after which the value is a finite
/// float in range and converts with a single `cvttss2si`.
#[inline(always)]
pub fn floor_index(x: f32) -> i32 {
    let f = x.floor();
    #[allow(clippy::manual_clamp)]
    let c = if f > -INDEX_LIMIT { f } else { -INDEX_LIMIT };
    let c = if c < INDEX_LIMIT { c } else { INDEX_LIMIT };
    // SAFETY: c is not NaN (NaN fails `f > -INDEX_LIMIT`) and lies in
    // [-2^30, 2^30], which i32 represents exactly.
    unsafe { c.to_int_unchecked::<i32>() }
}

/// `ceil(x)` for `x` in `[0, 2^31)` without a libm call; NaN maps to 0.
#[inline(always)]
pub fn ceil_positive(x: f32) -> u32 {
    let t = x as u32;
    t.saturating_add(((t as f32) < x) as u32)
}

/// `floor(x)` in i64 for finite `x` within +-2^62, without a libm call.
#[inline(always)]
pub fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    t.saturating_sub(((t as f64) > x) as i64)
}

/// One axis of a level with what wrapping needs precomputed: Lemire's direct remainder (Lemire, Kaser,
/// Kurz 2019, "Faster Remainder by Direct Computation") for `n` and `2n`,
/// so no texel fetch pays for an integer division.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AxisSize {
    n: u32,
    magic: u64,
    magic2: u64,
    offset: u32,
    offset2: u32,
    /// The bits of `1 / n` and `1 / (2 n)` in f64, for the vector
    /// remainders (bits, so the struct stays `Eq`).
    inv: u64,
    inv2: u64,
}

/// Indices reaching the wrap lie within +-(2^30 + 2) (see [`INDEX_LIMIT`]:
/// the emboss slopes' 4x4 blocks reach two texels past a clamped index);
/// adding a multiple of the period at least this large makes them
/// non-negative and below 2^32.
const INDEX_SPAN: u64 = (1 << 30) + 2;

impl AxisSize {
    /// Precomputes wrapping for an axis of `n >= 1` texels.
    pub fn new(n: u32) -> Self {
        let n = n.max(1);
        // For d = 1 the magic wraps to 0, and 0 is then every remainder.
        let magic = |d: u64| (u64::MAX / d).wrapping_add(1);
        let offset = |d: u64| (INDEX_SPAN.div_ceil(d) * d) as u32;
        Self {
            n,
            magic: magic(n as u64),
            magic2: magic(2 * n as u64),
            offset: offset(n as u64),
            offset2: offset(2 * n as u64),
            inv: (1.0 / f64::from(n)).to_bits(),
            inv2: (1.0 / f64::from(2 * n)).to_bits(),
        }
    }

    /// `1 / n` in f64 (`1 / (2 n)` when `double`): vector code takes
    /// `i mod n` as `i - n floor(i / n)` in f64, where every term is an
    /// integer below 2^53 and so exact, and the floor of `i * (1 / n)` is
    /// `floor(i / n)` or one less (the product's error is below 2^-22, the
    /// fraction's distance from 1 at least 1/n >= 2^-15), which one
    /// correction step fixes.
    #[inline(always)]
    pub fn inverse(&self, double: bool) -> f64 {
        f64::from_bits(if double { self.inv2 } else { self.inv })
    }

    /// The number of texels.
    #[inline(always)]
    pub fn len(&self) -> u32 {
        self.n
    }

    /// Always false: an axis has at least one texel.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// `i mod n` in `0..n` for `|i| <= 2^30 + 1`.
    #[inline(always)]
    fn rem(&self, i: i32) -> u32 {
        // Powers of two (most textures) take a mask; the branch is the same
        // way for a whole draw, so it predicts perfectly and skips two
        // multiplies (measured: trilinear frame 84 -> ? ms).
        if self.n.is_power_of_two() {
            return i as u32 & (self.n - 1);
        }
        fastmod((i as i64 + self.offset as i64) as u32, self.magic, self.n)
    }

    /// `i mod 2n` in `0..2n` for `|i| <= 2^30 + 1`.
    #[inline(always)]
    fn rem2(&self, i: i32) -> u32 {
        if self.n.is_power_of_two() {
            return i as u32 & (2 * self.n - 1);
        }
        fastmod((i as i64 + self.offset2 as i64) as u32, self.magic2, 2 * self.n)
    }
}

/// `a mod d` from the precomputed `magic = floor((2^64 - 1) / d) + 1`;
/// exact for every 32-bit `a` and `d` (Lemire et al. 2019, theorem 1).
#[inline(always)]
fn fastmod(a: u32, magic: u64, d: u32) -> u32 {
    let low = magic.wrapping_mul(a as u64);
    ((low as u128 * d as u128) >> 64) as u32
}

mod sealed {
    /// Only this module's wrap modes exist: the texel fetch relies on
    /// their results being in range.
    pub trait Sealed {}
    impl Sealed for super::RepeatWrap {}
    impl Sealed for super::ClampWrap {}
    impl Sealed for super::MirrorWrap {}
    impl Sealed for super::MixedWrap {}
}

/// One wrap mode along one axis (sealed: the fetch relies on `wrap`
/// returning an index below the axis length for every input).
pub trait WrapAxis: Copy + Send + Sync + sealed::Sealed {
    /// The wrapped index in `0..n` for an integer index with
    /// `|i| <= 2^30 + 1` (what [`floor_index`] and its `+ 1` produce).
    fn wrap(&self, i: i32, axis: &AxisSize) -> u32;

    /// The mode when the type alone fixes it (`None` for [`MixedWrap`]),
    /// so vector code can pick its form at compile time.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))] // the x86 vector paths
    const MODE: Option<WrapMode>;

    /// The mode (known at draw time for every type).
    fn mode(&self) -> WrapMode;

    /// The period of the wrapped texel pattern along an axis of `n`
    /// texels: `n` for repeat, `2n` for mirror, none for clamp.
    #[inline(always)]
    fn period(&self, n: u32) -> Option<u32> {
        match self.mode() {
            WrapMode::Repeat => Some(n),
            WrapMode::Mirror => Some(2 * n),
            WrapMode::Clamp => None,
        }
    }

    /// [`Self::wrap`] on four indices (written so the compiler can keep
    /// them in one vector register where the mode allows).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))] // the x86 vector paths
    #[inline(always)]
    fn wrap4(&self, i: [i32; 4], axis: &AxisSize) -> [u32; 4] {
        i.map(|i| self.wrap(i, axis))
    }
}

/// GL REPEAT.
#[derive(Debug, Clone, Copy, Default)]
pub struct RepeatWrap;
/// GL CLAMP_TO_EDGE.
#[derive(Debug, Clone, Copy, Default)]
pub struct ClampWrap;
/// GL MIRRORED_REPEAT.
#[derive(Debug, Clone, Copy, Default)]
pub struct MirrorWrap;
/// A mode known only at draw time (used for pairs of different modes).
#[derive(Debug, Clone, Copy)]
pub struct MixedWrap(pub WrapMode);

#[inline(always)]
fn repeat(i: i32, a: &AxisSize) -> u32 {
    a.rem(i)
}

#[inline(always)]
fn clamp(i: i32, a: &AxisSize) -> u32 {
    i.clamp(0, a.n as i32 - 1) as u32
}

#[inline(always)]
fn mirror(i: i32, a: &AxisSize) -> u32 {
    // GL: mirror(a) = a if a >= 0 else -(1 + a); then
    // (size - 1) - mirror((i mod 2 size) - size).
    let m = a.rem2(i);
    if m < a.n { m } else { 2 * a.n - 1 - m }
}

impl WrapAxis for RepeatWrap {
    const MODE: Option<WrapMode> = Some(WrapMode::Repeat);
    #[inline(always)]
    fn mode(&self) -> WrapMode {
        WrapMode::Repeat
    }
    #[inline(always)]
    fn wrap(&self, i: i32, a: &AxisSize) -> u32 {
        repeat(i, a)
    }
}

impl WrapAxis for ClampWrap {
    const MODE: Option<WrapMode> = Some(WrapMode::Clamp);
    #[inline(always)]
    fn mode(&self) -> WrapMode {
        WrapMode::Clamp
    }
    #[inline(always)]
    fn wrap(&self, i: i32, a: &AxisSize) -> u32 {
        clamp(i, a)
    }
}

impl WrapAxis for MirrorWrap {
    const MODE: Option<WrapMode> = Some(WrapMode::Mirror);
    #[inline(always)]
    fn mode(&self) -> WrapMode {
        WrapMode::Mirror
    }
    #[inline(always)]
    fn wrap(&self, i: i32, a: &AxisSize) -> u32 {
        mirror(i, a)
    }
}

impl WrapAxis for MixedWrap {
    const MODE: Option<WrapMode> = None;
    #[inline(always)]
    fn mode(&self) -> WrapMode {
        self.0
    }
    #[inline(always)]
    fn wrap(&self, i: i32, a: &AxisSize) -> u32 {
        match self.0 {
            WrapMode::Repeat => repeat(i, a),
            WrapMode::Clamp => clamp(i, a),
            WrapMode::Mirror => mirror(i, a),
        }
    }
}

/// The wrapped index of integer index `i` (i64) for the reference path.
pub fn wrap_index_i64(mode: WrapMode, i: i64, n: u32) -> u32 {
    let n = n as i64;
    (match mode {
        WrapMode::Repeat => i.rem_euclid(n),
        WrapMode::Clamp => i.clamp(0, n - 1),
        WrapMode::Mirror => {
            let m = i.rem_euclid(2 * n);
            if m < n { m } else { 2 * n - 1 - m }
        }
    }) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_mode_matches_the_gl_table_around_the_edges() {
        let n = &AxisSize::new(3);
        let idx = [-4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6];
        let rep: Vec<u32> = idx.iter().map(|&i| RepeatWrap.wrap(i, n)).collect();
        let cla: Vec<u32> = idx.iter().map(|&i| ClampWrap.wrap(i, n)).collect();
        let mir: Vec<u32> = idx.iter().map(|&i| MirrorWrap.wrap(i, n)).collect();
        assert_eq!(rep, [2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0]);
        assert_eq!(cla, [0, 0, 0, 0, 0, 1, 2, 2, 2, 2, 2]);
        assert_eq!(mir, [2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0]);
    }

    #[test]
    fn fast_paths_agree_with_the_i64_reference_at_extreme_indices() {
        for n in [1u32, 2, 3, 7, 300, 16383, 16384] {
            let a = &AxisSize::new(n);
            let edge = (1 << 30) + 1;
            for i in [-edge, -(1 << 30), -12345, -1, 0, 5, 99999, 1 << 30, edge] {
                for (mode, got) in [
                    (WrapMode::Repeat, RepeatWrap.wrap(i, a)),
                    (WrapMode::Clamp, ClampWrap.wrap(i, a)),
                    (WrapMode::Mirror, MirrorWrap.wrap(i, a)),
                    (WrapMode::Mirror, MixedWrap(WrapMode::Mirror).wrap(i, a)),
                    (WrapMode::Repeat, MixedWrap(WrapMode::Repeat).wrap(i, a)),
                ] {
                    assert_eq!(got, wrap_index_i64(mode, i as i64, n), "{mode} {i} {n}");
                }
            }
        }
    }

    #[test]
    fn direct_remainder_is_exact_over_a_sweep_of_sizes_and_indices() {
        for n in (1u32..=70).chain([255, 299, 300, 1000, 12345, 16384]) {
            let a = &AxisSize::new(n);
            for i in (-3000..3000).chain([(1 << 30) + 1, -(1 << 30) - 1, 777_777_777]) {
                assert_eq!(RepeatWrap.wrap(i, a), wrap_index_i64(WrapMode::Repeat, i as i64, n), "{i} {n}");
                assert_eq!(MirrorWrap.wrap(i, a), wrap_index_i64(WrapMode::Mirror, i as i64, n), "{i} {n}");
            }
        }
    }

    #[test]
    fn floor_index_clamps_and_maps_nan_to_the_lower_limit() {
        assert_eq!(floor_index(-0.5), -1);
        assert_eq!(floor_index(f32::NAN), -(1 << 30));
        assert_eq!(floor_index(f32::INFINITY), 1 << 30);
        assert_eq!(floor_index(-1e20), -(1 << 30));
    }
}
