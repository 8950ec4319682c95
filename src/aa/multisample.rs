//! Multisampling (`msaa4`, `msaa8`, `msaa16`) and the lecture's coverage
//! mask (`mask16`), tile by tile.
//!
//! Per sample: coverage (the one-sample rasterizer's exact spans of the
//! triangle moved so the sample sits at the centre, so the top-left rule
//! holds at every sample) and, for `msaa*` where the plan asks, depth.
//! Per pixel and triangle: one shade, at the centre when the triangle
//! covers it, else at its first covered sample in table order, written to
//! the samples that passed. `mask16` keeps no depth: triangles come front
//! to back and a sample once covered stays.
//!
//! A tile that no edge crosses (every piece covers all of it and one is in
//! front everywhere, [`front_covering`]) keeps no samples: it is shaded
//! once per pixel, as MSAA's compression does.

use super::TileDraw;
use super::draw::{FragmentBatch, Sinks, Target};
use super::resolve::{ColorSum, bytes_of};
use crate::framebuffer::{TileBuffers, TileRect};
use crate::raster::{Piece, SUBPIXEL, TriangleSetup};
use crate::sampler::SampleKernel;

/// Depth margin for the tile-wide "in front everywhere" decision: far
/// above f32's step at 1 (6e-8), so the per-sample f32 test would agree.
const DEPTH_MARGIN: f64 = 1e-6;

/// The visibility rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Visibility {
    /// Depth per sample (`msaa*`), or only "z < 1" where the plan found
    /// no two triangles meeting in the tile.
    Depth { buffer: bool },
    /// `mask16`: the bin is in front-to-back order; a covered sample stays.
    FrontToBack,
}

/// Whether piece `s` covers the whole closed rectangle `[x0, x1] x [y0, y1]`
/// of pixel squares (every edge non-negative, without the fill rule's
/// bias, at the corner where it is least). Then it covers every sample
/// strictly inside, on either side of any fill rule.
pub(crate) fn covers_rect(s: &TriangleSetup, r: TileRect) -> bool {
    let (xs, ys) = ([r.x0 as i64 * SUBPIXEL, r.x1 as i64 * SUBPIXEL], [r.y0 as i64 * SUBPIXEL, r.y1 as i64 * SUBPIXEL]);
    s.edges.iter().all(|e| e.eval_closed(xs[usize::from(e.a < 0)], ys[usize::from(e.b < 0)]) >= 0)
}

/// Whether piece `s` can cover a point strictly inside the rectangle of
/// pixel squares: every edge positive at the corner where it is greatest.
pub(crate) fn reaches_inside(s: &TriangleSetup, r: TileRect) -> bool {
    let (xs, ys) = ([r.x0 as i64 * SUBPIXEL, r.x1 as i64 * SUBPIXEL], [r.y0 as i64 * SUBPIXEL, r.y1 as i64 * SUBPIXEL]);
    s.edges.iter().all(|e| e.eval_closed(xs[usize::from(e.a > 0)], ys[usize::from(e.b > 0)]) > 0)
}

/// The piece that alone decides every sample of `rect`, when there is one:
/// every piece of `bin` covers the whole rectangle, and the first piece
/// (`FrontToBack`) or the nearest at each corner by a margin (`Depth`) is
/// in front of 1.0 and of every other piece there. Then every method that
/// shades once per pixel shows that piece's centre colour in every pixel.
///
/// `Some(None)` when no piece reaches inside the rectangle at all.
pub(crate) fn front_covering(pieces: &[Piece], bin: &[u32], rect: TileRect, rule: Visibility) -> Option<Option<u32>> {
    let setup = |k: u32| &pieces[k as usize].setup;
    // Pieces that only touch the rectangle's border reach no sample (all
    // lie strictly inside pixels) and are left out of the decision.
    let mut reaching = bin.iter().copied().filter(|&k| reaches_inside(setup(k), rect));
    if !reaching.clone().all(|k| covers_rect(setup(k), rect)) {
        return None;
    }
    let bin: Vec<u32> = reaching.by_ref().collect();
    let bin = &bin[..];
    if bin.is_empty() {
        return Some(None);
    }
    let corners = [(rect.x0, rect.y0), (rect.x1, rect.y0), (rect.x0, rect.y1), (rect.x1, rect.y1)];
    let z = |k: u32, (x, y): (u32, u32)| setup(k).depth.at(x as f64, y as f64);
    let winner = match rule {
        Visibility::FrontToBack => *bin.first()?,
        Visibility::Depth { .. } => {
            let c = corners[0];
            *bin.iter().min_by(|&&a, &&b| z(a, c).total_cmp(&z(b, c)))?
        }
    };
    let front = corners.iter().all(|&c| {
        let zw = z(winner, c);
        zw < 1.0 - DEPTH_MARGIN && (rule == Visibility::FrontToBack || bin.iter().all(|&k| k == winner || zw + DEPTH_MARGIN < z(k, c)))
    });
    front.then_some(Some(winner))
}

/// A worker's storage for one multisampled tile.
#[derive(Debug, Default)]
pub(crate) struct SampleScratch {
    colors: Vec<u32>,
    depth: Vec<f32>,
    /// Per pixel: the samples written (`mask16`'s mask).
    written: Vec<u32>,
    /// Per tile row pixel: the samples a piece covers.
    row: Vec<u32>,
    moved: Vec<Option<TriangleSetup>>,
    walks: Vec<Option<crate::raster::setup::SpanWalk>>,
    dz: Vec<f64>,
    /// The sample masks of a row's run of centre-shaded pixels.
    centres: Vec<u32>,
    batch: FragmentBatch,
    no_sums: Vec<ColorSum>,
}

impl SampleScratch {
    /// Bytes of sample storage held.
    pub(crate) fn sample_bytes(&self) -> usize {
        bytes_of(&self.colors) + bytes_of(&self.depth) + bytes_of(&self.written) + bytes_of(&self.row)
    }
}

/// One multisampled tile: the pieces of `bin` (in the order the rule
/// wants) at `samples` (offsets in pixels; at most 32), resolved as the
/// mean into `out`.
pub(crate) fn render_samples<K: SampleKernel>(
    draw: &TileDraw<'_, K>,
    rect: TileRect,
    bin: &[u32],
    samples: &[[f64; 2]],
    rule: Visibility,
    scratch: &mut SampleScratch,
    out: &mut [u32],
) {
    let ns = samples.len();
    debug_assert!(ns <= 32);
    let (w, h) = (rect.width() as usize, rect.height() as usize);
    let fixed: Vec<[i64; 2]> = samples.iter().map(|&p| super::pattern::to_fixed(p)).collect();
    let offsets: Vec<[f64; 2]> = fixed.iter().map(|f| f.map(|c| c as f64 / SUBPIXEL as f64)).collect();
    let SampleScratch { colors, depth, written, row, moved, walks, dz, centres, batch, no_sums } = scratch;
    colors.clear();
    colors.resize(w * h * ns, draw.clear);
    written.clear();
    written.resize(w * h, 0);
    let depth_buffer = matches!(rule, Visibility::Depth { buffer: true });
    depth.clear();
    if depth_buffer {
        depth.resize(w * h * ns, 1.0);
    }
    row.clear();
    row.resize(w, 0);
    let [tw, th] = draw.target;
    let mut sinks = Sinks { sample_colors: colors, samples: ns, sums: no_sums };
    for &k in bin {
        let s = &draw.pieces[k as usize].setup;
        moved.clear();
        moved.extend(fixed.iter().map(|f| s.translated(SUBPIXEL / 2 - f[0], SUBPIXEL / 2 - f[1], tw, th)));
        let (mut y0, mut y1) = (u32::MAX, 0);
        for m in moved.iter().flatten() {
            y0 = y0.min(m.bbox[1]);
            y1 = y1.max(m.bbox[3]);
        }
        let (y0, y1) = (y0.max(rect.y0), y1.min(rect.y1));
        if y0 >= y1 {
            continue;
        }
        walks.clear();
        walks.extend(moved.iter().map(|m| m.as_ref().map(|m| m.span_walk(y0, rect.x0, rect.x1))));
        // Depth at sample b of pixel (i, j) = the plane at the pixel's
        // corner plus the sample's step; a piece wholly before the far
        // plane needs no test where the tile keeps no depth.
        dz.clear();
        dz.extend(offsets.iter().map(|o| s.depth.dx * o[0] + s.depth.dy * o[1]));
        let always_visible = rule == (Visibility::Depth { buffer: false }) && s.max_depth + 1e-9 < 1.0;
        let mut centre = s.span_walk(y0, rect.x0, rect.x1);
        for j in y0..y1 {
            let (mut lo, mut hi) = (rect.x1, rect.x0);
            for (bit, walk) in walks.iter_mut().enumerate() {
                let Some(walk) = walk else { continue };
                let (a, b) = walk.next_row();
                if a < b {
                    lo = lo.min(a);
                    hi = hi.max(b);
                    for r in &mut row[(a - rect.x0) as usize..(b - rect.x0) as usize] {
                        *r |= 1 << bit;
                    }
                }
            }
            let (c0, c1) = centre.next_row();
            // Consecutive pixels shaded at their centres go in as one span
            // (`centres` their sample masks, from pixel `first`), so their
            // coordinates come from the tile loop's stepped formula.
            let mut first = lo;
            centres.clear();
            for i in lo..hi {
                let cov = std::mem::take(&mut row[(i - rect.x0) as usize]);
                if cov == 0 {
                    end_span(draw, batch, (k, rect), (first, j), centres, &mut sinks);
                    continue;
                }
                let pixel = (j - rect.y0) as usize * w + (i - rect.x0) as usize;
                let mut pass = if always_visible { cov } else { 0 };
                let mut m = if always_visible { 0 } else { cov };
                let corner = s.depth.at(i as f64, j as f64);
                while m != 0 {
                    let b = m.trailing_zeros() as usize;
                    m &= m - 1;
                    let z = (corner + dz[b]) as f32;
                    let visible = match rule {
                        Visibility::Depth { buffer: true } => {
                            let d = &mut depth[pixel * ns + b];
                            let v = z < *d;
                            if v {
                                *d = z;
                            }
                            v
                        }
                        Visibility::Depth { buffer: false } => z < 1.0,
                        Visibility::FrontToBack => z < 1.0 && written[pixel] & (1 << b) == 0,
                    };
                    pass |= u32::from(visible) << b;
                }
                if pass == 0 {
                    end_span(draw, batch, (k, rect), (first, j), centres, &mut sinks);
                    continue;
                }
                written[pixel] |= pass;
                if (c0..c1).contains(&i) {
                    if centres.is_empty() {
                        first = i;
                    }
                    centres.push(pass);
                } else {
                    end_span(draw, batch, (k, rect), (first, j), centres, &mut sinks);
                    let s = cov.trailing_zeros() as usize;
                    let at = (i as f64 + offsets[s][0], j as f64 + offsets[s][1]);
                    batch.push(draw, k, at, (i, j), Target::Samples { pixel: pixel as u32, mask: pass }, &mut sinks);
                }
            }
            end_span(draw, batch, (k, rect), (first, j), centres, &mut sinks);
        }
    }
    batch.flush(draw, &mut sinks);
    draw.resolve.means_of_pixels(colors, ns, out);
}

/// Pushes the pending centre-shaded pixels of piece `k` (`centres` their
/// sample masks, from pixel `first` of row `j` of `rect`) as one span and
/// empties them.
#[inline(always)]
fn end_span<K: SampleKernel>(
    draw: &TileDraw<'_, K>,
    batch: &mut FragmentBatch,
    (k, rect): (u32, TileRect),
    (first, j): (u32, u32),
    centres: &mut Vec<u32>,
    sinks: &mut Sinks<'_>,
) {
    if !centres.is_empty() {
        let pixel = (j - rect.y0) * rect.width() + (first - rect.x0);
        batch.push_centres(draw, (k, pixel), (first, first + centres.len() as u32, j), centres, sinks);
        centres.clear();
    }
}

/// A tile decided by one piece ([`front_covering`]) or by none (an empty
/// bin): shaded once per pixel, no samples kept.
pub(crate) fn render_compressed<K: SampleKernel>(
    draw: &TileDraw<'_, K>,
    rect: TileRect,
    winner: Option<u32>,
    tile: &mut TileBuffers,
    out: &mut [u32],
) {
    tile.reset(rect, draw.clear, false);
    if let Some(k) = winner {
        draw.shade(draw.pieces, &[k], draw.params, tile);
    }
    for (o, &c) in out.iter_mut().zip(&tile.color) {
        *o = if draw.resolve.srgb { draw.resolve.pack(super::resolve::unpack(c)) } else { c };
    }
}
