//! The probes of a group of pixels at once, one lane per pixel, written
//! once over the lane width (`simd::Vector`): where consecutive pixels
//! read the same levels and have about as many probes each (a grazing
//! surface: sixteen probes almost everywhere), lane `j` is pixel `j`, step
//! `i` puts every pixel's probe `i` in its lane, and the sums are plain
//! lane-wise additions, so the per-pixel work (plan, line setup, mean)
//! happens once per group instead of once per pixel.
//!
//! Pixels of more than one probe are fixed-point lines (`fixed_line`:
//! 16.16 coordinates stepped with integer adds, integer weights, texels
//! times weights summed with `pmaddwd`); the others (one probe, or a line
//! out of the fixed-point range) take the float probes, each lane doing
//! the operations of `probe_at`, the probe and `Accum::mean_to_rgba8` in
//! the same order. Either way every pixel is bit-identical to the scalar
//! fixed path (tests/fast_path.rs).
//!
//! A level's line sums are four vectors: entry `q`'s block `b` holds the
//! RGBA i32 sums of lane `4b + q` (the order the texel-pair gathers
//! deliver the lanes in, `Vector::gather_pairs`).

use super::super::group::{self, FixedGroup};
use super::super::texels::Texels;
use super::super::wrap::WrapAxis;
use super::AnisoKernel;
use super::fixed_line::{COORD_BITS, COORD_LIMIT, FRACTION_BITS, FRACTION_ONE, Line, ROUNDING, STEP_LIMIT};
use super::plans::Plans8;
use crate::simd::Vector;
use crate::texture::{Level, TexelDecode};

/// What the lanes' probes read, one pixel per lane, from the plans of
/// eight pixels at once (`Plans8`'s arrays).
pub(super) struct LanePlans<V: Vector> {
    pub(super) u: V::F,
    pub(super) v: V::F,
    pub(super) span_u: V::F,
    pub(super) span_v: V::F,
    /// `1 / (N - 1)`, 0 for one probe.
    pub(super) step: V::F,
    /// `N - 1`.
    pub(super) last_probe: V::I,
    /// The level lerp weight (0 for one level).
    pub(super) weight: V::F,
    /// `1 / (N * 128)`.
    scale: V::F,
    /// The levels every lane reads (`Plans8::level`).
    pub(super) level: i32,
}

impl<V: Vector> LanePlans<V> {
    /// Pixels `at..at + N` (at most eight) of `p`, which all read
    /// `p.level[0]` (see [`line_steps`]).
    #[inline(always)]
    pub(super) fn of(v: V, p: &Plans8, at: usize) -> Self {
        Self {
            u: v.load(&p.u, at),
            v: v.load(&p.v, at),
            span_u: v.load(&p.span_u, at),
            span_v: v.load(&p.span_v, at),
            step: v.load(&p.step, at),
            last_probe: v.to_int(v.load(&p.last_probe, at)),
            weight: v.load(&p.weight, at),
            scale: v.load(&p.scale, at),
            level: p.level[0],
        }
    }

    /// Sixteen lanes: the eight pixels of `p`, then the eight of `q`, all
    /// reading `p.level[0]` (see [`line_steps`]).
    #[inline(always)]
    pub(super) fn of_pair(v: V, p: &Plans8, q: &Plans8) -> Self {
        Self {
            u: joined(v, &p.u, &q.u),
            v: joined(v, &p.v, &q.v),
            span_u: joined(v, &p.span_u, &q.span_u),
            span_v: joined(v, &p.span_v, &q.span_v),
            step: joined(v, &p.step, &q.step),
            last_probe: v.to_int(joined(v, &p.last_probe, &q.last_probe)),
            weight: joined(v, &p.weight, &q.weight),
            scale: joined(v, &p.scale, &q.scale),
            level: p.level[0],
        }
    }
}

impl<V: Vector> LanePlans<V> {
    /// Slots of `width` lanes (a power of two): lane `l` holds pixel
    /// `j + l / width` of `p` (`j < 8`, so every pixel is in the padded
    /// arrays), all reading `p.level[j]` (the slot layout, `super::slots`).
    #[inline(always)]
    pub(super) fn of_slots(v: V, p: &Plans8, j: usize, width: usize) -> Self {
        let shift = width.trailing_zeros();
        Self {
            u: slotted(v, &p.u, j, shift),
            v: slotted(v, &p.v, j, shift),
            span_u: slotted(v, &p.span_u, j, shift),
            span_v: slotted(v, &p.span_v, j, shift),
            step: slotted(v, &p.step, j, shift),
            last_probe: v.to_int(slotted(v, &p.last_probe, j, shift)),
            weight: slotted(v, &p.weight, j, shift),
            scale: slotted(v, &p.scale, j, shift),
            level: p.level[j],
        }
    }
}

/// Lane `l` holds `c[j + (l >> shift)]`.
#[inline(always)]
fn slotted<V: Vector>(v: V, c: &[f32; 12], j: usize, shift: u32) -> V::F {
    let mut lanes = V::Fa::default();
    for (l, x) in lanes.as_mut().iter_mut().enumerate() {
        *x = c[(j + (l >> shift)).min(c.len() - 1)];
    }
    v.set_f(lanes)
}

/// Lanes `0..8` from `a`, the rest from `b`.
#[inline(always)]
fn joined<V: Vector>(v: V, a: &[f32; 12], b: &[f32; 12]) -> V::F {
    let mut lanes = V::Fa::default();
    for (j, x) in lanes.as_mut().iter_mut().enumerate() {
        *x = if j < 8 { a[j] } else { b[j - 8] };
    }
    v.set_f(lanes)
}

/// The steps of the pixels of `plans` one lane per pixel (their largest
/// probe count), or `None` where they go another way: when they read
/// different levels, or the steps would cost more lanes than `lanes_of`
/// the pixels' probe counts (what the other way spends on each).
pub(super) fn line_steps(plans: &[&Plans8], lanes_of: fn(u32) -> u32) -> Option<u32> {
    let level = plans.first()?.level[0];
    // One pass without early exits, so it vectorises.
    let (mut same, mut steps, mut other) = (true, 1, 0);
    for p in plans {
        for (&l, &n) in p.level.iter().zip(&p.probes) {
            same &= l == level;
            steps = steps.max(n);
            other += lanes_of(n);
        }
    }
    (same && steps * 8 * plans.len() as u32 <= other).then_some(steps)
}

/// One level's lines of the lanes (`fixed_line::Line` per lane) and the
/// lanes whose lines are inside the limits.
#[derive(Clone, Copy)]
pub(super) struct Lines<V: Vector> {
    start: [V::I; 2],
    step: [V::I; 2],
    pub(super) inside: u32,
}

impl<V: Vector> Lines<V> {
    /// The coordinates of each lane's probe `i` (per lane).
    #[inline(always)]
    pub(super) fn advanced(&self, v: V, i: V::I) -> [V::I; 2] {
        [v.add_i(self.start[0], v.mul_i(i, self.step[0])), v.add_i(self.start[1], v.mul_i(i, self.step[1]))]
    }

    /// The step of `k` probes (per lane).
    #[inline(always)]
    pub(super) fn scaled_step(&self, v: V, k: V::I) -> [V::I; 2] {
        [v.mul_i(self.step[0], k), v.mul_i(self.step[1], k)]
    }
}

/// One axis of `fixed_line::line_on`, lane by lane: the 16.16 start (with
/// the rounding) and step, and the lanes inside the limits.
#[inline(always)]
fn line_axis<V: Vector>(v: V, c: V::F, s: V::F, step: V::F, n: u32, period: Option<u32>) -> (V::I, V::I, u32) {
    let n = v.splat(n as f32);
    let first = v.sub(v.mul(v.add(c, v.mul(s, v.splat(-0.5))), n), v.splat(0.5));
    // rebased: first - floor(first * (1 / p)) * p.
    let first = match period {
        Some(p) => v.sub(first, v.mul(v.floor(v.mul(first, v.splat(1.0 / p as f32))), v.splat(p as f32))),
        None => first,
    };
    let delta = v.mul(v.mul(s, step), n);
    let inside = v.lt_bits(v.abs(first), v.splat(COORD_LIMIT)) & v.lt_bits(v.abs(delta), v.splat(STEP_LIMIT));
    let fixed = v.splat((1 << COORD_BITS) as f32);
    let start = v.add_i(v.round_to_int(v.mul(first, fixed)), v.splat_i(ROUNDING));
    (start, v.round_to_int(v.mul(delta, fixed)), inside)
}

/// `fixed_line::line_in` lane by lane on `level`.
#[inline(always)]
pub(super) fn lines_on<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    p: &LanePlans<V>,
) -> Lines<V> {
    let (w, h) = (level.width(), level.height());
    let (su, du, iu) = line_axis(v, p.u, p.span_u, p.step, w, t.wrap_u.period(w));
    let (sv, dv, iv) = line_axis(v, p.v, p.span_v, p.step, h, t.wrap_v.period(h));
    Lines { start: [su, sv], step: [du, dv], inside: iu & iv }
}

/// Lanes `(i & !3) + q`: entry `q` of each block spread over the block.
#[inline(always)]
fn block_entry<V: Vector>(v: V, q: i32) -> V::I {
    let mut idx = V::Ia::default();
    for (k, i) in idx.as_mut().iter_mut().enumerate() {
        *i = (k as i32 & !3) + q;
    }
    v.set_i(idx)
}

/// One probe of every lane at line coordinates `(cu, cv)` on `level`,
/// added into `sums` for the lanes in `keep`: `fixed_line::line_sums`'
/// body per lane.
#[inline(always)]
pub(super) fn line_probe<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: &Level,
    [cu, cv]: [V::I; 2],
    keep: u32,
    sums: &mut [V::I; 4],
) {
    let mask = v.splat_i(FRACTION_ONE - 1);
    let (fx, fy) =
        (v.and_i(v.shr_i(cu, COORD_BITS - FRACTION_BITS), mask), v.and_i(v.shr_i(cv, COORD_BITS - FRACTION_BITS), mask));
    let (i0, j0) = (v.sra_i(cu, COORD_BITS), v.sra_i(cv, COORD_BITS));
    let one = v.splat_i(FRACTION_ONE);
    let (gx, gy) = (v.sub_i(one, fx), v.sub_i(one, fy));
    // The left and right texel's weights of each row as an i16 pair:
    // (gx | fx << 16) times gy (top row) or fy (bottom row), each product
    // at most 2^14.
    let pair = v.or_i(gx, v.shl_i(fx, 16));
    let top_w = v.keep_lanes(v.mul16(pair, v.or_i(gy, v.shl_i(gy, 16))), keep);
    let bottom_w = v.keep_lanes(v.mul16(pair, v.or_i(fy, v.shl_i(fy, 16))), keep);
    let (top, bottom) = group::footprint_rows(v, t, level, i0, j0);
    // A lane's texel pair as i16 (left, right) per channel, times its
    // weight pair spread over the four channels: EVEN takes the first u64
    // of each block (lane 4b + 2h), ODD the second (4b + 2h + 1).
    const Z: i8 = -128;
    const EVEN: [i8; 16] = [0, Z, 4, Z, 1, Z, 5, Z, 2, Z, 6, Z, 3, Z, 7, Z];
    const ODD: [i8; 16] = [8, Z, 12, Z, 9, Z, 13, Z, 10, Z, 14, Z, 11, Z, 15, Z];
    for (q, sum) in sums.iter_mut().enumerate() {
        let (h, m) = (q / 2, if q % 2 == 0 { &EVEN } else { &ODD });
        let of_lane = block_entry(v, q as i32);
        let s = v.dot_add(*sum, v.shuffle_bytes(top[h], m), v.permute_i(top_w, of_lane));
        *sum = v.dot_add(s, v.shuffle_bytes(bottom[h], m), v.permute_i(bottom_w, of_lane));
    }
}

/// `fixed_line::line_sums` of one pixel's line on the first level and on
/// the second if any (zero sums for none), its probes `N` at a time: lane
/// `j` of round `g` is probe `g + j`, at `start + (g + j) * step`. Both
/// levels in one loop, so their gathers overlap. The sums are integers,
/// so they equal the scalar ones exactly.
#[inline(always)]
pub(super) fn pixel_line_sums<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    (la, a): (&Level, Line),
    second: Option<(&Level, Line)>,
    probes: u32,
) -> ([i32; 4], [i32; 4]) {
    let zero = v.splat_i(0);
    let (mut sa, mut sb) = ([zero; 4], [zero; 4]);
    let iota = v.lane_indices();
    for g in (0..probes as i32).step_by(V::N) {
        let i = v.add_i(iota, v.splat_i(g));
        let keep = v.gt_bits_i(v.splat_i(probes as i32), i);
        line_probe(v, t, la, probe_of(v, &a, i), keep, &mut sa);
        if let Some((lb, b)) = &second {
            line_probe(v, t, lb, probe_of(v, b, i), keep, &mut sb);
        }
    }
    (channel_totals(v, sa), channel_totals(v, sb))
}

/// The 16.16 coordinates of probe `i` (per lane) of `line`.
#[inline(always)]
fn probe_of<V: Vector>(v: V, line: &Line, i: V::I) -> [V::I; 2] {
    [
        v.add_i(v.splat_i(line.start[0]), v.mul_i(i, v.splat_i(line.step[0]))),
        v.add_i(v.splat_i(line.start[1]), v.mul_i(i, v.splat_i(line.step[1]))),
    ]
}

/// The RGBA totals of every lane's sums.
#[inline(always)]
fn channel_totals<V: Vector>(v: V, [s0, s1, s2, s3]: [V::I; 4]) -> [i32; 4] {
    let lanes = v.to_ia(v.add_i(v.add_i(s0, s1), v.add_i(s2, s3)));
    let mut total = [0; 4];
    for (k, x) in lanes.as_ref().iter().enumerate() {
        total[k % 4] += x;
    }
    total
}

/// Per lane, `fixed_line::line_mean` of the first level's sums `a` and the
/// second's `b` (zero for one level, with weight 0) with the lane's
/// lerp weight and factor `1 / (N * 2^14)`, as RGBA8 in lane order.
#[inline(always)]
fn lane_means<V: Vector>(v: V, a: &[V::I; 4], b: &[V::I; 4], weight: V::F, scale: V::F) -> V::Ua {
    let m = [
        lane_mean(v, a[0], b[0], weight, scale, 0),
        lane_mean(v, a[1], b[1], weight, scale, 1),
        lane_mean(v, a[2], b[2], weight, scale, 2),
        lane_mean(v, a[3], b[3], weight, scale, 3),
    ];
    pixels_in_order(v, m)
}

/// [`lane_means`]' channel operations for the lanes of entry `q`.
#[inline(always)]
fn lane_mean<V: Vector>(v: V, a: V::I, b: V::I, weight: V::F, scale: V::F, q: i32) -> V::I {
    let (fa, fb) = (v.to_float(a), v.to_float(b));
    let mix = v.add(fa, v.mul(v.sub(fb, fa), spread(v, weight, q)));
    v.to_int(v.add(v.mul(mix, spread(v, scale, q)), v.splat(0.5)))
}

/// Lane `4b + q` of `x` in every lane of block `b`.
#[inline(always)]
fn spread<V: Vector>(v: V, x: V::F, q: i32) -> V::F {
    v.bits_f(v.permute_i(v.bits(x), block_entry(v, q)))
}

/// Entry `q`'s block `b` holding lane `4b + q`'s RGBA i32 channels (each
/// in 0..=255), as the lanes' RGBA8 in lane order.
#[inline(always)]
fn pixels_in_order<V: Vector>(v: V, [m0, m1, m2, m3]: [V::I; 4]) -> V::Ua {
    v.to_ua(v.packus_i16(v.packs_i32(m0, m1), v.packs_i32(m2, m3)))
}

/// Per-lane RGBA sums of float probes, entry `r`'s block `b` holding
/// lane `4b + r` (as `Vector::widen16` gives a `FixedGroup`'s pixels).
pub(super) struct ProbeSums<V: Vector>(pub(super) [V::I; 4]);

impl<V: Vector> ProbeSums<V> {
    /// Zero sums.
    #[inline(always)]
    pub(super) fn new(v: V) -> Self {
        Self([v.splat_i(0); 4])
    }

    /// Adds the pixels of `g` whose bit in `keep` is set.
    #[inline(always)]
    pub(super) fn add(&mut self, v: V, g: FixedGroup<V>, keep: u32) {
        let [a, b] = g.parts();
        let ((p0, p1), (p2, p3)) = (v.widen16(a), v.widen16(b));
        for (r, (s, x)) in self.0.iter_mut().zip([p0, p1, p2, p3]).enumerate() {
            // Lane 4b + c (channel c of block b) counts where pixel 4b + r is kept.
            let channels = ((keep >> r) & 0x1111 & V::ALL).wrapping_mul(0xF);
            *s = v.add_where(*s, x, channels);
        }
    }

    /// `Accum::mean_to_rgba8` of each lane with its factor `1 / (N * 128)`
    /// in `scale`: the same operations per channel.
    #[inline(always)]
    fn mean_to_rgba8(self, v: V, scale: V::F) -> V::Ua {
        let mut m = self.0;
        for (r, m) in m.iter_mut().enumerate() {
            *m = v.to_int(v.add(v.mul(v.to_float(*m), spread(v, scale, r as i32)), v.splat(0.5)));
        }
        pixels_in_order(v, m)
    }
}

/// The probes at `(u, v)` reading the levels `level` names (as
/// [`Plans8::level`]: -1 for level 0 (magnified), else the first level
/// `l`, read alone when it is the last, else with `l + 1` and lerped by
/// `w`, 1/32768 units per lane, as `GroupLevels::linear_mip` gives them).
#[inline(always)]
pub(super) fn probe_levels<V: Vector, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    v: V,
    t: &Texels<'_, WU, WV, D>,
    level: i32,
    w: V::I,
    u: V::F,
    vc: V::F,
) -> FixedGroup<V> {
    match levels_of(t, level) {
        (a, None) => group::bilinear(v, t, a, u, vc),
        (a, Some(b)) => group::bilinear(v, t, a, u, vc).lerp(group::bilinear(v, t, b, u, vc), w),
    }
}

/// The levels that `level` names (as [`Plans8::level`]): level 0 for -1,
/// else `level` alone when it is the last, else it and the next.
#[inline(always)]
pub(super) fn levels_of<'a, WU: WrapAxis, WV: WrapAxis, D: TexelDecode>(
    t: &Texels<'a, WU, WV, D>,
    level: i32,
) -> (&'a Level, Option<&'a Level>) {
    if level < 0 {
        (t.level(0), None)
    } else if level as usize >= t.last_level() {
        (t.level(level as usize), None)
    } else {
        (t.level(level as usize), Some(t.level(level as usize + 1)))
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> AnisoKernel<'_, WU, WV, D> {
    /// The colours of the lanes' pixels planned in `p`, in lane order, in
    /// the `steps` that [`line_steps`] gave them (module docs).
    #[inline(always)]
    pub(super) fn probe_lines<V: Vector>(&self, v: V, p: &LanePlans<V>, steps: u32) -> V::Ua {
        let t = &self.texels;
        let w = group::weight_units(v, p.weight);
        if steps == 1 {
            // One probe each, at uv (a zero span): its mean, trunc(x / 128
            // + 0.5) of a 15-bit channel x, is exactly the rounding
            // (x + 64) >> 7 of to_rgba8.
            return probe_levels(v, t, p.level, w, p.u, p.v).to_rgba8();
        }
        // Pixels of more than one probe are fixed-point lines, unless a
        // line leaves the limits; the others take the float probes below,
        // as the scalar path does.
        let zero = v.splat_i(0);
        let several = v.gt_bits_i(p.last_probe, zero);
        let (first, second) = levels_of(t, p.level);
        let first_lines = lines_on(v, t, first, p);
        let second_lines = match second {
            Some(level) => Some((level, lines_on(v, t, level, p))),
            None => None,
        };
        let lines = several & first_lines.inside & second_lines.map_or(V::ALL, |(_, l)| l.inside);
        let mut fixed = V::Ua::default();
        if lines != 0 {
            let (mut a, mut b) = ([zero; 4], [zero; 4]);
            let (mut at_a, mut at_b) = (first_lines.start, second_lines.map_or([zero; 2], |(_, l)| l.start));
            for i in 0..steps as i32 {
                // Lane j keeps probe i when i <= its last probe.
                let keep = lines & v.gt_bits_i(p.last_probe, v.splat_i(i - 1));
                line_probe(v, t, first, at_a, keep, &mut a);
                at_a = [v.add_i(at_a[0], first_lines.step[0]), v.add_i(at_a[1], first_lines.step[1])];
                if let Some((level, l)) = &second_lines {
                    line_probe(v, t, level, at_b, keep, &mut b);
                    at_b = [v.add_i(at_b[0], l.step[0]), v.add_i(at_b[1], l.step[1])];
                }
            }
            // line_mean's factor 1 / (N * 2^14): the plan's 1 / (N * 128)
            // times 2^-7, exactly.
            fixed = lane_means(v, &a, &b, p.weight, v.mul(p.scale, v.splat(1.0 / 128.0)));
            if lines == V::ALL {
                return fixed;
            }
        }
        let mut sums = ProbeSums::new(v);
        for i in 0..steps as i32 {
            // probe_at: uv + span * (i * step - 0.5), the index capped at
            // each lane's last probe.
            let index = v.min_i(v.splat_i(i), p.last_probe);
            let s = v.sub(v.mul(v.to_float(index), p.step), v.splat(0.5));
            let (u, vc) = (v.add(p.u, v.mul(p.span_u, s)), v.add(p.v, v.mul(p.span_v, s)));
            sums.add(v, probe_levels(v, t, p.level, w, u, vc), v.gt_bits_i(p.last_probe, v.splat_i(i - 1)));
        }
        let float = sums.mean_to_rgba8(v, p.scale);
        let mut out = V::Ua::default();
        for (k, o) in out.as_mut().iter_mut().enumerate() {
            *o = if lines & (1 << k) != 0 { fixed.as_ref()[k] } else { float.as_ref()[k] };
        }
        out
    }
}
