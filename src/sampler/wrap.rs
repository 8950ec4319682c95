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
/// clamped to +-[`INDEX_LIMIT`] first; NaN maps to 0.
///
/// Truncate-and-adjust instead of `f32::floor`: without SSE4.1 (not in the
/// x86_64 baseline) `floor` is a libm call, which cost a third of a
/// point-sampled frame.
#[inline(always)]
pub fn floor_index(x: f32) -> i32 {
    // clamp keeps NaN, and `NaN as i32` is 0; the comparison is then false.
    let c = x.clamp(-INDEX_LIMIT, INDEX_LIMIT);
    let t = c as i32;
    t - ((t as f32) > c) as i32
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

/// One wrap mode along one axis of `n` texels.
pub trait WrapAxis: Copy + Send + Sync {
    /// The wrapped index in `0..n` for any integer index.
    fn wrap(&self, i: i32, n: u32) -> u32;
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
fn repeat(i: i32, n: u32) -> u32 {
    // Indices are nearly always already in range after per-triangle
    // rebasing; the remainder is the rare path.
    if (i as u32) < n { i as u32 } else { (i as i64).rem_euclid(n as i64) as u32 }
}

#[inline(always)]
fn clamp(i: i32, n: u32) -> u32 {
    i.clamp(0, n as i32 - 1) as u32
}

#[inline(always)]
fn mirror(i: i32, n: u32) -> u32 {
    if (i as u32) < n {
        return i as u32;
    }
    // GL: mirror(a) = a if a >= 0 else -(1 + a); then
    // (size - 1) - mirror((i mod 2 size) - size).
    let m = (i as i64).rem_euclid(2 * n as i64);
    (if m < n as i64 { m } else { 2 * n as i64 - 1 - m }) as u32
}

impl WrapAxis for RepeatWrap {
    #[inline(always)]
    fn wrap(&self, i: i32, n: u32) -> u32 {
        repeat(i, n)
    }
}

impl WrapAxis for ClampWrap {
    #[inline(always)]
    fn wrap(&self, i: i32, n: u32) -> u32 {
        clamp(i, n)
    }
}

impl WrapAxis for MirrorWrap {
    #[inline(always)]
    fn wrap(&self, i: i32, n: u32) -> u32 {
        mirror(i, n)
    }
}

impl WrapAxis for MixedWrap {
    #[inline(always)]
    fn wrap(&self, i: i32, n: u32) -> u32 {
        match self.0 {
            WrapMode::Repeat => repeat(i, n),
            WrapMode::Clamp => clamp(i, n),
            WrapMode::Mirror => mirror(i, n),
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
        let n = 3;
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
        for n in [1u32, 2, 3, 7, 300, 16384] {
            for i in [i32::MIN, -(1 << 30), -12345, -1, 0, 5, 99999, 1 << 30, i32::MAX] {
                for (mode, got) in [
                    (WrapMode::Repeat, RepeatWrap.wrap(i, n)),
                    (WrapMode::Clamp, ClampWrap.wrap(i, n)),
                    (WrapMode::Mirror, MirrorWrap.wrap(i, n)),
                    (WrapMode::Mirror, MixedWrap(WrapMode::Mirror).wrap(i, n)),
                ] {
                    assert_eq!(got, wrap_index_i64(mode, i as i64, n), "{mode} {i} {n}");
                }
            }
        }
    }

    #[test]
    fn floor_index_clamps_and_maps_nan_to_zero() {
        assert_eq!(floor_index(-0.5), -1);
        assert_eq!(floor_index(f32::NAN), 0);
        assert_eq!(floor_index(f32::INFINITY), 1 << 30);
        assert_eq!(floor_index(-1e20), -(1 << 30));
    }
}
