//! The anisotropic filter's probe line in fixed point: the definition
//! that every fast path of the RGBA8 renderer reproduces bit for bit.
//!
//! The probes of one pixel lie on a line: probe `i` sits at
//! `uv + span * (i / (N - 1) - 0.5)`. In texel coordinates of one level
//! that is `first + i * delta`, so instead of computing, flooring and
//! wrapping a float coordinate per probe (per level), each level's line is
//! set up once per pixel as a 16.16 fixed-point start and step, and probe
//! `i` is `start + i * step`: the integer part is the texel index, the top
//! [`FRACTION_BITS`] of the fraction the bilinear weights. Weights are
//! products `(128 - fx) * (128 - fy)` etc., which sum to `2^14` exactly,
//! and each level keeps an integer sum over all probes; the level lerp
//! and the mean happen once per pixel, in f32.
//!
//! The fraction has 7 bits (1/128 texel; D3D asks 8, Vulkan's
//! `subTexelPrecisionBits` at least 4) so that every weight product fits
//! a signed 16-bit lane and the vector paths can sum texels times weights
//! with one multiply-add per texel pair. The start carries half a step of
//! the fraction ([`ROUNDING`]), so the fraction is rounded, not
//! truncated: a probe is off by at most 1/256 texel per axis.
//!
//! The line is only used while its coordinates fit the 16.16 range
//! comfortably ([`COORD_LIMIT`], [`STEP_LIMIT`]: then no probe's coordinate
//! overflows i32); otherwise, and for a single probe (plain trilinear), the
//! filter is the float-addressed probe sum of `AnisoKernel::filter_planned`.

use super::super::texels::Texels;
use super::super::wrap::WrapAxis;
use crate::texture::{Level, TexelDecode};
use glam::Vec2;

/// Fraction bits of the line's texel coordinates.
pub const COORD_BITS: u32 = 16;
/// Bits of the sub-texel fraction the bilinear weights use.
pub const FRACTION_BITS: u32 = 7;
/// The weight of a whole texel along one axis.
pub const FRACTION_ONE: i32 = 1 << FRACTION_BITS;
/// Half a fraction step, added to the start so that taking the top
/// [`FRACTION_BITS`] rounds to nearest.
pub const ROUNDING: i32 = 1 << (COORD_BITS - FRACTION_BITS - 1);
/// The largest first-probe texel coordinate (magnitude) the line takes.
pub const COORD_LIMIT: f32 = 16384.0;
/// The largest step between probes (texels, magnitude) the line takes.
/// With [`COORD_LIMIT`], sixteen probes stay below 2^15 texels, inside i32.
pub const STEP_LIMIT: f32 = 1024.0;
/// The sum of the four bilinear weights of one probe.
pub const WEIGHT_SUM: i32 = FRACTION_ONE * FRACTION_ONE;

/// One level's probe line: 16.16 texel coordinates of probe 0 (with
/// [`ROUNDING`] added) and the step per probe, `[u, v]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Line {
    pub start: [i32; 2],
    pub step: [i32; 2],
}

/// `x` in 16.16, rounded to nearest even (the vector paths' conversion).
#[inline(always)]
fn to_fixed(x: f32) -> i32 {
    (x * (1 << COORD_BITS) as f32).round_ties_even() as i32
}

/// `first` less a whole number of `period`s (texels), near `[0, period)`:
/// `first - floor(first * (1 / period)) * period` in f32, the vector
/// paths' operations.
#[inline(always)]
pub fn rebased(first: f32, period: u32) -> f32 {
    let p = period as f32;
    first - (first * (1.0 / p)).floor() * p
}

/// The line of the probes around `uv` with offset `span` between the first
/// and last, `step = 1 / (N - 1)`, on a level of `size` texels, its first
/// probe moved by whole periods of the wrap (`period`: none for clamp) to
/// near the first one; or `None` when it leaves the limits (or is not
/// finite). The f32 operations and their order are the vector paths'.
#[inline(always)]
pub fn line_on(uv: Vec2, span: Vec2, step: f32, size: [u32; 2], period: [Option<u32>; 2]) -> Option<Line> {
    let axis = |c: f32, s: f32, n: u32, period: Option<u32>| {
        let n = n as f32;
        let first = (c + s * -0.5) * n - 0.5;
        let first = period.map_or(first, |p| rebased(first, p));
        let delta = (s * step) * n;
        (first.abs() < COORD_LIMIT && delta.abs() < STEP_LIMIT).then(|| (to_fixed(first) + ROUNDING, to_fixed(delta)))
    };
    let (su, du) = axis(uv.x, span.x, size[0], period[0])?;
    let (sv, dv) = axis(uv.y, span.y, size[1], period[1])?;
    Some(Line { start: [su, sv], step: [du, dv] })
}

/// [`line_on`] on `level` with the wraps of `t`.
#[inline(always)]
pub fn line_in<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    uv: Vec2,
    span: Vec2,
    step: f32,
) -> Option<Line> {
    let size = [level.width(), level.height()];
    line_on(uv, span, step, size, [t.wrap_u.period(size[0]), t.wrap_v.period(size[1])])
}

/// The texel index and the rounded fraction (0..128) of a line coordinate.
#[inline(always)]
pub fn index_and_fraction(c: i32) -> (i32, i32) {
    (c >> COORD_BITS, (c >> (COORD_BITS - FRACTION_BITS)) & (FRACTION_ONE - 1))
}

/// The sums over probes `0..probes` of `line` on `level` of each channel
/// times its bilinear weight (each probe's weights sum to [`WEIGHT_SUM`]).
#[inline(always)]
pub fn line_sums<WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    line: &Line,
    probes: u32,
) -> [i32; 4] {
    let [ax, ay] = level.axes();
    let width = level.width();
    let mut sum = [0i32; 4];
    for i in 0..probes as i32 {
        // In range by the limits: |start| <= 2^30 + 2^8, |i * step| < 15 * 2^26.
        let (i0, fx) = index_and_fraction(line.start[0] + i * line.step[0]);
        let (j0, fy) = index_and_fraction(line.start[1] + i * line.step[1]);
        let (x0, x1) = (t.wrap_u.wrap(i0, ax), t.wrap_u.wrap(i0 + 1, ax));
        let (r0, r1) = (t.wrap_v.wrap(j0, ay) * width, t.wrap_v.wrap(j0 + 1, ay) * width);
        let (gx, gy) = (FRACTION_ONE - fx, FRACTION_ONE - fy);
        let corners = [(r0 + x0, gx * gy), (r0 + x1, fx * gy), (r1 + x0, gx * fy), (r1 + x1, fx * fy)];
        for (at, weight) in corners {
            let texel = level.texel_at(at);
            for (c, s) in sum.iter_mut().enumerate() {
                *s += ((texel >> (8 * c)) & 0xff) as i32 * weight;
            }
        }
    }
    sum
}

/// The pixel from the sums of its first level and, when it reads two,
/// the second's and the lerp weight: per channel
/// `trunc((a + (b - a) * w) / (N * 2^14) + 0.5)` in f32, saturated to a byte.
#[inline(always)]
pub fn line_mean(first: [i32; 4], second: Option<([i32; 4], f32)>, probes: u32) -> u32 {
    let scale = 1.0 / (probes as f32 * WEIGHT_SUM as f32);
    let mut rgba = 0;
    for c in 0..4 {
        let a = first[c] as f32;
        let mix = match second {
            Some((b, w)) => a + (b[c] as f32 - a) * w,
            None => a,
        };
        rgba |= ((mix * scale + 0.5) as u32).min(255) << (8 * c);
    }
    rgba
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fraction_is_rounded_to_the_nearest_128th() {
        // 0.3 texel: 0.3 * 128 = 38.4 -> 38; 0.3 + 1/256 rounds up to 39.
        let c = to_fixed(0.3) + ROUNDING;
        assert_eq!(index_and_fraction(c), (0, 38));
        let c = to_fixed(0.3 + 1.0 / 256.0 + 1e-4) + ROUNDING;
        assert_eq!(index_and_fraction(c), (0, 39));
        // Just below a texel centre rounds up into the next texel.
        let c = to_fixed(2.999) + ROUNDING;
        assert_eq!(index_and_fraction(c), (3, 0));
        // Negative coordinates floor.
        let c = to_fixed(-0.25) + ROUNDING;
        assert_eq!(index_and_fraction(c), (-1, 96));
    }

    #[test]
    fn line_steps_through_the_probe_positions() {
        // 16 texels wide, probes from u = 0.25 to 0.75 in 4 steps.
        let l = line_on(Vec2::new(0.5, 0.5), Vec2::new(0.5, 0.0), 1.0 / 3.0, [16, 16], [None, None]).unwrap();
        let at = |i: i32| (l.start[0] + i * l.step[0] - ROUNDING) as f64 / 65536.0;
        for i in 0..4 {
            let exact = (0.25 + 0.5 * i as f64 / 3.0) * 16.0 - 0.5;
            assert!((at(i) - exact).abs() < 1e-4, "probe {i}: {} vs {exact}", at(i));
        }
        assert_eq!(l.step[1], 0);
    }

    #[test]
    fn lines_beyond_the_limits_or_not_finite_are_refused() {
        let clamp = [None, None];
        assert!(line_on(Vec2::new(2000.0, 0.5), Vec2::ZERO, 1.0, [16, 16], clamp).is_none());
        assert!(line_on(Vec2::new(0.5, f32::NAN), Vec2::ZERO, 1.0, [16, 16], [Some(16); 2]).is_none());
        assert!(line_on(Vec2::new(0.5, 0.5), Vec2::new(0.0, 200.0), 1.0, [16, 16], clamp).is_none());
        assert!(line_on(Vec2::new(0.5, 0.5), Vec2::new(0.0, 20.0), 1.0, [16, 16], clamp).is_some());
    }

    #[test]
    fn periodic_axes_move_the_line_by_whole_periods() {
        // 2000 periods of 16 texels on repeat: the same line as near 0.
        let far = line_on(Vec2::new(2000.25, 0.5), Vec2::new(0.5, 0.0), 0.5, [16, 16], [Some(16); 2]).unwrap();
        let near = line_on(Vec2::new(0.25, 0.5), Vec2::new(0.5, 0.0), 0.5, [16, 16], [Some(16); 2]).unwrap();
        assert_eq!(far, near);
        // Mirror's period is two axis lengths: -3 periods of 32 texels.
        assert_eq!(rebased(-96.0 + 5.5, 32), 5.5);
    }

    #[test]
    fn mean_of_full_weights_returns_the_texel() {
        let s = [200 * WEIGHT_SUM * 3, 7 * WEIGHT_SUM * 3, 0, 255 * WEIGHT_SUM * 3];
        assert_eq!(line_mean(s, None, 3), 200 | 7 << 8 | 255 << 24);
        let t = [100 * WEIGHT_SUM * 3, 7 * WEIGHT_SUM * 3, 0, 255 * WEIGHT_SUM * 3];
        assert_eq!(line_mean(s, Some((t, 0.5)), 3), 150 | 7 << 8 | 255 << 24);
    }
}
