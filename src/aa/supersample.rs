//! Supersampling, tile by tile: every sample shaded.
//!
//! A sample pattern renders as passes of the one-sample tile loop: for
//! sample `p` the tile's pieces are moved by `centre - p` (exactly, in the
//! rasterizer's fixed point: `TriangleSetup::translated`), so each pixel's
//! centre test and plane values are the original triangle's at `p`; the
//! pass's colours are summed into an f32 accumulator the size of the tile,
//! which is all the sample storage there is (one pass's colour and depth
//! plus the sums). `ssaa` grids, `rgss4` and `accum:N` are all this; only
//! their positions and derivative units differ.
//!
//! A fractional `ssaa:F` renders the scene at its virtual size instead:
//! each output tile shades the virtual pixels its pixels overlap (tiles
//! share the virtual pixels on their borders, each shading them itself,
//! so the image does not depend on the tiling) and resolves each output
//! pixel as the area-weighted mean of them.

use super::TileDraw;
use super::resolve::{add_weighted, bytes_of, spread};
use crate::framebuffer::{TileBuffers, TileRect};
use crate::raster::Piece;
use crate::sampler::SampleKernel;
use crate::shade::ShadingGrid;

/// One pass of a sample pattern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pass {
    /// The fixed-point translation putting the sample at the centre.
    pub shift: [i64; 2],
    /// The derivatives' grid for this sample.
    pub grid: ShadingGrid,
}

/// A worker's storage for supersampling one tile at a time.
#[derive(Debug, Default)]
pub(crate) struct PassScratch {
    pieces: Vec<Piece>,
    bin: Vec<u32>,
    /// One pass's (or the virtual tile's) colour and depth.
    pub(crate) pass: TileBuffers,
    /// Per pixel, the passes' colours summed in 16-bit lanes.
    sums: Vec<u64>,
}

impl PassScratch {
    /// Bytes of sample storage held.
    pub(crate) fn sample_bytes(&self) -> usize {
        bytes_of(&self.pass.color) + self.pass.depth.as_ref().map_or(0, bytes_of) + bytes_of(&self.sums)
    }
}

/// Renders `passes` over the output tile `rect` (pieces of `bin`, set up
/// to touch, on a target of the output's size) and writes the mean of the
/// passes into `out` (the tile's colours, row-major).
pub(crate) fn render_passes<K: SampleKernel>(
    draw: &TileDraw<'_, K>,
    rect: TileRect,
    bin: &[u32],
    depth: bool,
    passes: &[Pass],
    scratch: &mut PassScratch,
    out: &mut [u32],
) {
    let n = (rect.width() * rect.height()) as usize;
    scratch.sums.clear();
    scratch.sums.resize(n, 0);
    let [w, h] = draw.target;
    for pass in passes {
        scratch.pieces.clear();
        for &k in bin {
            let p = &draw.pieces[k as usize];
            if let Some(setup) = p.setup.translated(pass.shift[0], pass.shift[1], w, h) {
                scratch.pieces.push(Piece { setup, ..*p });
            }
        }
        scratch.bin.clear();
        scratch.bin.extend(0..scratch.pieces.len() as u32);
        scratch.pass.reset(rect, draw.clear, depth);
        let params = crate::shade::ShadeParams { grid: pass.grid, ..draw.params };
        draw.shade(&scratch.pieces, &scratch.bin, params, &mut scratch.pass);
        for (s, &c) in scratch.sums.iter_mut().zip(&scratch.pass.color) {
            *s += spread(c);
        }
    }
    let count = passes.len() as u32;
    for (o, &s) in out.iter_mut().zip(&scratch.sums) {
        *o = draw.resolve.mean_of_sum(s, count);
    }
}

/// The virtual pixels `[v0, v1)` of a fractional supersampling that the
/// output pixels `[x0, x1)` overlap, on an axis of `n` output and `nv`
/// virtual pixels.
pub(crate) fn virtual_range((x0, x1): (u32, u32), n: u32, nv: u32) -> (u32, u32) {
    let (n, nv) = (u64::from(n), u64::from(nv));
    let v0 = u64::from(x0) * nv / n;
    let v1 = (u64::from(x1) * nv).div_ceil(n);
    (v0 as u32, v1.min(nv) as u32)
}

/// Per output pixel of `[x0, x1)` on one axis, its overlap with each
/// virtual pixel of its range, as (first virtual pixel, weights); the
/// weights are lengths in virtual pixels (they sum to nv / n).
pub(crate) fn axis_weights((x0, x1): (u32, u32), n: u32, nv: u32, out: &mut Vec<(u32, Vec<f32>)>) {
    out.clear();
    let scale = f64::from(nv) / f64::from(n);
    for i in x0..x1 {
        let (a, b) = (f64::from(i) * scale, f64::from(i + 1) * scale);
        let (v0, v1) = virtual_range((i, i + 1), n, nv);
        let w = (v0..v1).map(|v| (b.min(f64::from(v + 1)) - a.max(f64::from(v))).max(0.0) as f32).collect();
        out.push((v0, w));
    }
}

/// Shades the virtual tile `vrect` (pieces of `bin` on the virtual target)
/// and resolves the output tile `rect` from it by area weights.
#[allow(clippy::too_many_arguments)]
pub(crate) fn render_virtual<K: SampleKernel>(
    draw: &TileDraw<'_, K>,
    rect: TileRect,
    vrect: TileRect,
    bin: &[u32],
    depth: bool,
    output_size: [u32; 2],
    scratch: &mut PassScratch,
    out: &mut [u32],
) {
    scratch.pass.reset(vrect, draw.clear, depth);
    draw.shade(draw.pieces, bin, draw.params, &mut scratch.pass);
    let [nw, nh] = output_size;
    let [vw, vh] = draw.target;
    let (mut wx, mut wy) = (Vec::new(), Vec::new());
    axis_weights((rect.x0, rect.x1), nw, vw, &mut wx);
    axis_weights((rect.y0, rect.y1), nh, vh, &mut wy);
    let area = (f64::from(vw) / f64::from(nw) * f64::from(vh) / f64::from(nh)) as f32;
    let stride = vrect.width() as usize;
    let width = rect.width() as usize;
    for (j, (y0, ys)) in wy.iter().enumerate() {
        for (i, (x0, xs)) in wx.iter().enumerate() {
            let mut sum = [0.0; 4];
            for (dy, &fy) in ys.iter().enumerate() {
                let row = (y0 + dy as u32 - vrect.y0) as usize * stride;
                for (dx, &fx) in xs.iter().enumerate() {
                    let c = scratch.pass.color[row + (x0 + dx as u32 - vrect.x0) as usize];
                    add_weighted(&mut sum, c, fx * fy);
                }
            }
            out[j * width + i] = draw.resolve.mean(sum, area);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn virtual_ranges_cover_each_output_pixel_and_weights_sum_to_its_area() {
        for (n, nv) in [(10, 15), (7, 25), (64, 96), (3, 4)] {
            let mut w = Vec::new();
            axis_weights((0, n), n, nv, &mut w);
            for (i, (v0, ws)) in w.iter().enumerate() {
                let total: f32 = ws.iter().sum();
                assert!((total - nv as f32 / n as f32).abs() < 1e-5, "{n}/{nv} pixel {i}: {total}");
                let (a, b) = virtual_range((i as u32, i as u32 + 1), n, nv);
                assert_eq!((*v0, b - a), (a, ws.len() as u32));
                assert!(ws.iter().all(|&x| x > 0.0), "{n}/{nv} pixel {i}: {ws:?}");
            }
            assert_eq!(virtual_range((0, n), n, nv), (0, nv));
        }
    }
}
