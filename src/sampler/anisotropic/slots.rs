//! The probes of a planned group's pixels packed in slots, written once
//! over the lane width (`simd::Vector`), for the groups that
//! [`super::lines`] does not suit (pixels reading different levels, or
//! probe counts far apart).
//!
//! A pixel's probes fill a slot of 4, 8 or 16 lanes (the smallest that
//! holds them, at most the width), and consecutive pixels whose probes
//! read the same levels share one group: with sixteen lanes four pixels
//! of up to four probes, two of up to eight, or one of up to sixteen;
//! with eight, two of up to four or one of up to eight. So the near,
//! nearly isotropic part of a surface costs a fraction of a group per
//! pixel. Lane `l` is probe `l % width` of slot `l / width`; a pixel of
//! more probes than the width (one to a group) takes them in rounds.
//! Pixels of more than one probe are fixed-point lines; one-probe pixels,
//! and lines out of the fixed-point range, take the float probes. Each
//! slot's sums are integers and its mean is the scalar path's own
//! (`line_mean`, `Accum::mean_to_rgba8`), so every pixel is bit-identical
//! to the scalar fixed path (tests/fast_path.rs).

use super::super::fixed::Accum;
use super::super::group;
use super::super::wrap::WrapAxis;
use super::AnisoKernel;
use super::fixed_line::line_mean;
use super::lines::{LanePlans, ProbeSums, levels_of, line_probe, lines_on, probe_levels};
use super::plans::Plans8;
use crate::simd::Vector;
use crate::texture::TexelDecode;

/// The lanes of a pixel's slot in groups of `N` lanes: the smallest of 4,
/// 8 and 16 that holds its `probes`, at most `N`.
#[inline(always)]
fn slot_width<V: Vector>(probes: u32) -> usize {
    let lanes = if probes <= 4 {
        4
    } else if probes <= 8 {
        8
    } else {
        16
    };
    lanes.min(V::N)
}

/// The lanes a pixel of `probes` probes costs in slots: whole rounds of
/// its slot (what [`super::lines::line_steps`] weighs against).
pub(super) fn slot_cost<V: Vector>(probes: u32) -> u32 {
    let width = slot_width::<V>(probes) as u32;
    probes.div_ceil(width) * width
}

/// Where a group of slots sits: pixels `j..j + count` of the plans,
/// `width` lanes each, in `rounds` rounds.
#[derive(Clone, Copy)]
struct SlotGroup {
    j: usize,
    count: usize,
    width: usize,
    rounds: u32,
}

impl SlotGroup {
    /// The lanes of the group's slots.
    #[inline(always)]
    fn lanes(self) -> u32 {
        ((1u64 << (self.count * self.width)) - 1) as u32
    }

    /// Per slot, the RGBA totals of its lanes' `sums` (entry `q`'s block
    /// `b` holding lane `4b + q`; a slot is whole blocks).
    #[inline(always)]
    fn totals<V: Vector>(self, v: V, [s0, s1, s2, s3]: [V::I; 4]) -> [[i32; 4]; 4] {
        let blocks = v.to_ia(v.add_i(v.add_i(s0, s1), v.add_i(s2, s3)));
        let mut total = [[0; 4]; 4];
        for (k, x) in blocks.as_ref().iter().enumerate().take(self.count * self.width) {
            total[k / self.width][k % 4] += x;
        }
        total
    }
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> AnisoKernel<'_, WU, WV, D> {
    /// The eight pixels planned in `p` into `out` (their places in the
    /// run), in slot groups (module docs).
    #[inline(always)]
    pub(super) fn run_slots<V: Vector>(&self, v: V, p: &Plans8, out: &mut [u32]) {
        let n = out.len().min(8);
        let mut j = 0;
        while j < n {
            let width = slot_width::<V>(p.probes[j]);
            let mut count = 1;
            while count < V::N / width
                && j + count < n
                && p.probes[j + count] as usize <= width
                && p.level[j + count] == p.level[j]
                && (p.probes[j + count] > 1) == (p.probes[j] > 1)
            {
                count += 1;
            }
            // More rounds only for a pixel alone in a slot of the full width.
            let rounds = p.probes[j].div_ceil(width as u32);
            let g = SlotGroup { j, count, width, rounds };
            // A slot of one probe is plain trilinear, of more a fixed-point
            // line: the groups do not mix the two.
            let rgba = if p.probes[j] > 1 { self.slot_lines(v, p, g) } else { self.slot_probes(v, p, g) };
            // Four at once where they fit (the places past `count` are the
            // next pixels', rewritten by the next groups); a copy of a
            // variable length would be a memmove call.
            match out.get_mut(j..j + 4) {
                Some(four) => four.copy_from_slice(&rgba),
                None => {
                    for (o, c) in out[j..].iter_mut().zip(&rgba[..count]) {
                        *o = *c;
                    }
                }
            }
            j += count;
        }
    }

    /// The colours of group `g`'s slots (the first `count`) as fixed-point
    /// lines (`fixed_line`); a slot whose line leaves the limits takes the
    /// float probes of [`Self::slot_probes`] instead, as the scalar path
    /// does.
    #[inline(always)]
    fn slot_lines<V: Vector>(&self, v: V, p: &Plans8, g: SlotGroup) -> [u32; 4] {
        let t = &self.texels;
        let plans = LanePlans::of_slots(v, p, g.j, g.width);
        let (first, second) = levels_of(t, plans.level);
        let within = v.and_i(v.lane_indices(), v.splat_i(g.width as i32 - 1));
        let stride = v.splat_i(g.width as i32);
        let zero = v.splat_i(0);
        let la = lines_on(v, t, first, &plans);
        let lb = match second {
            Some(level) => Some((level, lines_on(v, t, level, &plans))),
            None => None,
        };
        let inside = la.inside & lb.map_or(V::ALL, |(_, l)| l.inside);
        let lanes = g.lanes() & inside;
        let (mut a, mut b) = ([zero; 4], [zero; 4]);
        if lanes != 0 {
            // Lane l starts at its probe `within` and steps `width` probes.
            let (mut at_a, step_a) = (la.advanced(v, within), la.scaled_step(v, stride));
            let (mut at_b, step_b) = match &lb {
                Some((_, l)) => (l.advanced(v, within), l.scaled_step(v, stride)),
                None => ([zero; 2], [zero; 2]),
            };
            let mut probe = within;
            for _ in 0..g.rounds {
                // A lane keeps its probe while it is at most the last.
                let keep = lanes & v.gt_bits_i(v.add_i(plans.last_probe, v.splat_i(1)), probe);
                line_probe(v, t, first, at_a, keep, &mut a);
                at_a = [v.add_i(at_a[0], step_a[0]), v.add_i(at_a[1], step_a[1])];
                if let Some((level, _)) = &lb {
                    line_probe(v, t, level, at_b, keep, &mut b);
                    at_b = [v.add_i(at_b[0], step_b[0]), v.add_i(at_b[1], step_b[1])];
                }
                probe = v.add_i(probe, stride);
            }
        }
        let (ta, tb) = (g.totals(v, a), g.totals(v, b));
        // A slot's lanes share its pixel's line: lane s * width says
        // whether it is inside.
        let outside = (0..g.count).any(|s| inside & (1 << (s * g.width)) == 0);
        let float = if outside { Some(self.slot_probes(v, p, g)) } else { None };
        let mut rgba = [0; 4];
        for (s, o) in rgba.iter_mut().enumerate().take(g.count) {
            let pixel = g.j + s;
            *o = match float {
                Some(f) if inside & (1 << (s * g.width)) == 0 => f[s],
                _ => line_mean(ta[s], second.map(|_| (tb[s], p.weight[pixel])), p.probes[pixel]),
            };
        }
        rgba
    }

    /// The colours of group `g`'s slots (the first `count`) from the float
    /// probes: each lane does the operations of `probe_at` and the probe,
    /// and each slot's sum goes through `Accum::mean_to_rgba8`. The lanes
    /// of the other slots sample other pixels' or zero positions, which
    /// the wraps keep inside the level, and are not summed.
    #[inline(always)]
    fn slot_probes<V: Vector>(&self, v: V, p: &Plans8, g: SlotGroup) -> [u32; 4] {
        let t = &self.texels;
        let plans = LanePlans::of_slots(v, p, g.j, g.width);
        let w = group::weight_units(v, plans.weight);
        let stride = v.splat_i(g.width as i32);
        let mut probe = v.and_i(v.lane_indices(), v.splat_i(g.width as i32 - 1));
        let mut sums = ProbeSums::new(v);
        for _ in 0..g.rounds {
            // probe_at: uv + span * (i * step - 0.5), the index capped at
            // the lane's last probe.
            let i = v.min_i(probe, plans.last_probe);
            let s = v.sub(v.mul(v.to_float(i), plans.step), v.splat(0.5));
            let (u, vc) = (v.add(plans.u, v.mul(plans.span_u, s)), v.add(plans.v, v.mul(plans.span_v, s)));
            let keep = g.lanes() & v.gt_bits_i(v.add_i(plans.last_probe, v.splat_i(1)), probe);
            sums.add(v, probe_levels(v, t, plans.level, w, u, vc), keep);
            probe = v.add_i(probe, stride);
        }
        let totals = g.totals(v, sums.0);
        let mut rgba = [0; 4];
        for (s, o) in rgba.iter_mut().enumerate().take(g.count) {
            *o = Accum::zero().add_sums(totals[s]).mean_to_rgba8(p.probes[g.j + s]);
        }
        rgba
    }
}
