//! `edge`: each pixel the sum of its visible fragments' colours weighted
//! by their exact areas ([`super::visible`]), plus the uncovered area's
//! clear colour; shaded once per fragment, where `msaa4` would.
//!
//! A pixel wholly inside one triangle and touched by no other is shaded
//! at its centre without clipping. A pixel touched by more than
//! [`MAX_EXACT`] triangles falls back to `msaa16` (coverage and depth on
//! the 4x4 grid), which bounds the cost of a pixel where thousands of
//! slivers meet; `--explain` reports how many did.

use super::TileDraw;
use super::draw::{FragmentBatch, Sinks, Target};
use super::multisample::covers_rect;
use super::pattern::{ordered_grid, to_fixed};
use super::resolve::{ColorSum, bytes_of, unpack};
use super::visible::{Candidate, Fragment, Scratch, visible_fragments};
use crate::framebuffer::TileRect;
use crate::raster::SUBPIXEL;
use crate::sampler::SampleKernel;

/// The most triangles per pixel clipped exactly.
pub(crate) const MAX_EXACT: usize = 16;

/// A worker's storage for one `edge` tile.
#[derive(Debug, Default)]
pub(crate) struct EdgeScratch {
    /// (pixel, piece) for every piece touching a pixel, in drawing order.
    touches: Vec<(u32, u32)>,
    starts: Vec<u32>,
    by_pixel: Vec<u32>,
    sums: Vec<ColorSum>,
    covered: Vec<f32>,
    candidates: Vec<Candidate>,
    fragments: Vec<Fragment>,
    clip: Scratch,
    batch: FragmentBatch,
}

impl EdgeScratch {
    /// Bytes of fragment and sum storage held.
    pub(crate) fn sample_bytes(&self) -> usize {
        bytes_of(&self.touches) + bytes_of(&self.starts) + bytes_of(&self.by_pixel) + bytes_of(&self.sums) + bytes_of(&self.covered)
    }
}

/// Renders the `edge` tile `rect` of the pieces of `bin` into `out`;
/// returns the number of pixels that fell back to `msaa16`.
pub(crate) fn render_edge<K: SampleKernel>(
    draw: &TileDraw<'_, K>,
    rect: TileRect,
    bin: &[u32],
    scratch: &mut EdgeScratch,
    out: &mut [u32],
) -> usize {
    let w = rect.width() as usize;
    let n = w * rect.height() as usize;
    let EdgeScratch { touches, starts, by_pixel, sums, covered, candidates, fragments, clip, batch } = scratch;
    sums.clear();
    sums.resize(n, [0.0; 4]);
    covered.clear();
    covered.resize(n, 0.0);
    let mut no_samples: [u32; 0] = [];
    let mut fallbacks = 0;
    let grid16: Vec<[i64; 2]> = ordered_grid(4).into_iter().map(to_fixed).collect();
    let mut sinks = Sinks { sample_colors: &mut no_samples, samples: 0, sums };
    // Row by row, so the lists hold one row's touches (their storage is
    // bounded by the tile's width, not its area).
    for j in rect.y0..rect.y1 {
        touches.clear();
        for &k in bin {
            let s = &draw.pieces[k as usize].setup;
            let [x0, y0, x1, y1] = s.bbox;
            if !(y0..y1).contains(&j) {
                continue;
            }
            for i in x0.max(rect.x0)..x1.min(rect.x1) {
                if s.may_touch([i, j, i + 1, j + 1]) {
                    touches.push((i - rect.x0, k));
                }
            }
        }
        // Counting sort by pixel, stable: each pixel's pieces in drawing order.
        starts.clear();
        starts.resize(w + 1, 0);
        for &(p, _) in touches.iter() {
            starts[p as usize + 1] += 1;
        }
        for p in 0..w {
            starts[p + 1] += starts[p];
        }
        by_pixel.clear();
        by_pixel.resize(touches.len(), 0);
        for &(p, k) in touches.iter() {
            by_pixel[starts[p as usize] as usize] = k;
            starts[p as usize] += 1;
        }
        // starts[p] is now the end of pixel p's list (the start of p + 1's).
        for x in 0..w {
            let begin = if x == 0 { 0 } else { starts[x - 1] as usize };
            let list = &by_pixel[begin..starts[x] as usize];
            if list.is_empty() {
                continue;
            }
            let p = (j - rect.y0) as usize * w + x;
            let i = rect.x0 + x as u32;
            let centre = (i as f64 + 0.5, j as f64 + 0.5);
            let mut push = |k: u32, at: (f64, f64), weight: f64, sinks: &mut Sinks<'_>| {
                covered[p] += weight as f32;
                batch.push(draw, k, at, (i, j), Target::Weighted { pixel: p as u32, weight: weight as f32 }, sinks);
            };
            let pixel = TileRect { x0: i, y0: j, x1: i + 1, y1: j + 1 };
            let s0 = &draw.pieces[list[0] as usize].setup;
            if list.len() == 1 && covers_rect(s0, pixel) && below_one_at_corners(s0, pixel) {
                push(list[0], centre, 1.0, &mut sinks);
            } else if list.len() > MAX_EXACT {
                fallbacks += 1;
                for (k, count, at) in msaa16_fragments(draw, list, (i, j), &grid16) {
                    push(k, at, f64::from(count) / 16.0, &mut sinks);
                }
            } else {
                candidates.clear();
                candidates.extend(list.iter().map(|&k| {
                    let s = &draw.pieces[k as usize].setup;
                    Candidate { vertices: s.vertices.map(|v| v.map(|c| c as f64 / SUBPIXEL as f64)), depth: s.depth }
                }));
                visible_fragments(i as f64, j as f64, candidates, fragments, clip);
                for f in fragments.iter() {
                    push(list[f.index], (f.shade_at[0], f.shade_at[1]), f.area, &mut sinks);
                }
            }
        }
    }
    batch.flush(draw, &mut sinks);
    let clear = unpack(draw.clear);
    for ((o, s), &c) in out.iter_mut().zip(sums.iter()).zip(covered.iter()) {
        let rest = (1.0 - c).max(0.0);
        *o = draw.resolve.pack([0, 1, 2, 3].map(|k| s[k] + rest * clear[k]));
    }
    fallbacks
}

/// The piece's depth is below 1 at the pixel's four corners (so nowhere in
/// it does the far plane cut it away).
fn below_one_at_corners(s: &crate::raster::TriangleSetup, r: TileRect) -> bool {
    [(r.x0, r.y0), (r.x1, r.y0), (r.x0, r.y1), (r.x1, r.y1)].iter().all(|&(x, y)| s.depth.at(x as f64, y as f64) < 1.0 - 1e-6)
}

/// `msaa16` in one pixel: per piece of `list` (drawing order) that wins a
/// sample of the 4x4 grid by depth (LESS), its sample count and where it
/// is shaded (centre if inside, else its first covered sample).
fn msaa16_fragments<K: SampleKernel>(
    draw: &TileDraw<'_, K>,
    list: &[u32],
    (i, j): (u32, u32),
    grid: &[[i64; 2]],
) -> Vec<(u32, u32, (f64, f64))> {
    let (px, py) = (i as i64 * SUBPIXEL, j as i64 * SUBPIXEL);
    let inside = |k: u32, f: [i64; 2]| draw.pieces[k as usize].setup.edges.iter().all(|e| e.eval(px + f[0], py + f[1]) >= 0);
    let mut winner = [None::<(u32, f32)>; 16];
    for &k in list {
        let s = &draw.pieces[k as usize].setup;
        for (b, f) in grid.iter().enumerate() {
            if !inside(k, *f) {
                continue;
            }
            let z = s.depth.at(i as f64 + f[0] as f64 / 256.0, j as f64 + f[1] as f64 / 256.0) as f32;
            if z < winner[b].map_or(1.0, |w| w.1) {
                winner[b] = Some((k, z));
            }
        }
    }
    let mut out: Vec<(u32, u32, (f64, f64))> = Vec::new();
    for &k in list {
        let count = winner.iter().filter(|w| w.is_some_and(|w| w.0 == k)).count() as u32;
        if count == 0 || out.iter().any(|o| o.0 == k) {
            continue;
        }
        let at = if inside(k, [SUBPIXEL / 2, SUBPIXEL / 2]) {
            (i as f64 + 0.5, j as f64 + 0.5)
        } else {
            let f = grid.iter().find(|f| inside(k, **f)).copied().unwrap_or([SUBPIXEL / 2; 2]);
            (i as f64 + f[0] as f64 / 256.0, j as f64 + f[1] as f64 / 256.0)
        };
        out.push((k, count, at));
    }
    out
}
