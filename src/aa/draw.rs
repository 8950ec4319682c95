//! What every anti-aliasing method needs to draw a tile: the draw's
//! kernel, pieces and settings, the one-sample tile loop, and a batch of
//! fragments shaded at positions of their own (a sample, a fragment's
//! point) and written back with a weight.

use super::resolve::{ColorSum, Resolve, add_weighted};
use crate::framebuffer::TileBuffers;
use crate::raster::{LodGranularity, Piece, to_uv_derivatives};
use crate::sampler::{RUN_LEN, Run, SampleKernel, UvDerivatives, shade_run};
use crate::shade::{ShadeParams, shade_tile, span_coords};
use crate::simd::Lanes;
use glam::Vec2;

/// A draw's constants, shared by its tiles.
pub(crate) struct TileDraw<'a, K> {
    /// The instruction set the draw runs on.
    pub lanes: Lanes,
    /// The kernel (linear colours; the resolve encodes).
    pub kernel: &'a K,
    /// All pieces of the draw.
    pub pieces: &'a [Piece],
    /// Interpolation and LOD settings.
    pub params: ShadeParams,
    /// Whether the filter takes a LOD.
    pub derivs: bool,
    /// The clear colour, packed linear RGBA8.
    pub clear: u32,
    /// The size of the target the pieces are set up on.
    pub target: [u32; 2],
    /// How pixels are rounded and encoded.
    pub resolve: Resolve,
}

impl<K: SampleKernel> TileDraw<'_, K> {
    /// The one-sample tile loop over `bin` of `pieces` into `tile`.
    pub(crate) fn shade(&self, pieces: &[Piece], bin: &[u32], params: ShadeParams, tile: &mut TileBuffers) {
        if self.derivs {
            shade_tile::<K, true>(self.lanes, self.kernel, pieces, bin, params, tile);
        } else {
            shade_tile::<K, false>(self.lanes, self.kernel, pieces, bin, params, tile);
        }
    }

    /// uv and derivatives of piece `k` at pixel position `(x, y)` inside
    /// pixel `(i, j)` (quad granularity takes the pixel's quad).
    fn coords_at(&self, piece: &Piece, (x, y): (f64, f64), (i, j): (u32, u32)) -> (Vec2, UvDerivatives) {
        let s = &piece.setup;
        let interp = self.params.interp;
        let (uv, d) = match (self.derivs, self.params.granularity) {
            (false, _) => (s.uv_at(interp, x, y), UvDerivatives::default()),
            (true, LodGranularity::Pixel) => {
                let p = s.uv_and_derivatives(interp, x, y);
                (p.uv, to_uv_derivatives(p.duv_dx, p.duv_dy))
            }
            (true, LodGranularity::Quad) => {
                let (dx, dy) = s.quad_derivatives(interp, i, j);
                (s.uv_at(interp, x, y), to_uv_derivatives(dx, dy))
            }
            (true, LodGranularity::Triangle) => {
                let (dx, dy) = piece.triangle_derivatives.unwrap_or_default();
                (s.uv_at(interp, x, y), to_uv_derivatives(dx, dy))
            }
        };
        (Vec2::new(uv.x as f32, uv.y as f32), d)
    }
}

/// Where a shaded fragment's colour goes.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Target {
    /// Into the samples of `mask` of pixel `pixel` (sample-major storage of
    /// `samples` per pixel).
    Samples { pixel: u32, mask: u32 },
    /// Added with `weight` to the pixel's sum.
    Weighted { pixel: u32, weight: f32 },
}

/// Fragments waiting to be shaded, in the order they were pushed (so a
/// later fragment's colour lands after an earlier one's): a run of their
/// coordinates (and environment coordinates, for EMBM draws) and where
/// each lane's colour goes.
#[derive(Debug)]
pub(crate) struct FragmentBatch {
    run: Run,
    env: Run,
    targets: [Target; RUN_LEN],
    colors: [u32; RUN_LEN],
}

impl Default for FragmentBatch {
    fn default() -> Self {
        Self {
            run: Run::default(),
            env: Run::default(),
            targets: [Target::Weighted { pixel: 0, weight: 0.0 }; RUN_LEN],
            colors: [0; RUN_LEN],
        }
    }
}

/// Where a batch writes: per-sample colours (`samples` per pixel) or
/// per-pixel sums.
pub(crate) struct Sinks<'a> {
    /// Sample colours, `samples` per pixel.
    pub sample_colors: &'a mut [u32],
    /// Samples per pixel.
    pub samples: usize,
    /// Weighted sums per pixel.
    pub sums: &'a mut [ColorSum],
}

impl FragmentBatch {
    /// Adds a fragment of piece `k` shaded at `(x, y)` in pixel `(i, j)`,
    /// flushing first when the batch is full.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn push<K: SampleKernel>(
        &mut self,
        draw: &TileDraw<'_, K>,
        k: u32,
        at: (f64, f64),
        pixel: (u32, u32),
        target: Target,
        sinks: &mut Sinks<'_>,
    ) {
        if self.run.len() == RUN_LEN {
            self.flush(draw, sinks);
        }
        let lane = self.run.len();
        let piece = &draw.pieces[k as usize];
        let (uv, d) = draw.coords_at(piece, at, pixel);
        self.run.set_uv(lane, uv);
        self.run.set_derivatives(lane, d);
        self.run.set_len(lane + 1);
        if let Some(env) = piece.env_view() {
            let (st, e) = draw.coords_at(&env, at, pixel);
            self.env.set_uv(lane, st);
            self.env.set_derivatives(lane, e);
            self.env.set_len(lane + 1);
        }
        self.targets[lane] = target;
    }

    /// Adds the fragments of piece `k` shaded at the centres of pixels
    /// `a..b` of row `j`, written to the samples `masks[i - a]` of tile
    /// pixel `pixel + i - a`: their coordinates in one stepped span (the
    /// tile loop's formula), flushing whenever the batch fills.
    pub(crate) fn push_centres<K: SampleKernel>(
        &mut self,
        draw: &TileDraw<'_, K>,
        (k, pixel): (u32, u32),
        (a, b, j): (u32, u32, u32),
        masks: &[u32],
        sinks: &mut Sinks<'_>,
    ) {
        let piece = &draw.pieces[k as usize];
        let mut i = a;
        while i < b {
            if self.run.len() == RUN_LEN {
                self.flush(draw, sinks);
            }
            let lane = self.run.len();
            let end = b.min(i + (RUN_LEN - lane) as u32);
            let span = (i, end, j);
            span_coords(draw.lanes, draw.derivs, piece, draw.params, span, lane, &mut self.run, Some(&mut self.env));
            for (t, x) in self.targets[lane..].iter_mut().zip(i..end) {
                let at = x - a;
                *t = Target::Samples { pixel: pixel + at, mask: masks[at as usize] };
            }
            i = end;
        }
    }

    /// Shades the waiting fragments and writes them, in order.
    pub(crate) fn flush<K: SampleKernel>(&mut self, draw: &TileDraw<'_, K>, sinks: &mut Sinks<'_>) {
        let n = self.run.len();
        if n == 0 {
            return;
        }
        if K::PADDED_TAIL {
            self.run.pad_tail_of(draw.derivs);
            if self.env.len() == n {
                self.env.pad_tail_of(draw.derivs);
            }
        }
        let env = (self.env.len() == n).then_some(&self.env);
        shade_run(draw.lanes, draw.kernel, &self.run, env, &mut self.colors[..n]);
        for (t, &c) in self.targets[..n].iter().zip(&self.colors) {
            match *t {
                Target::Samples { pixel, mask } => {
                    let base = pixel as usize * sinks.samples;
                    let mut m = mask;
                    while m != 0 {
                        let s = m.trailing_zeros() as usize;
                        sinks.sample_colors[base + s] = c;
                        m &= m - 1;
                    }
                }
                Target::Weighted { pixel, weight } => add_weighted(&mut sinks.sums[pixel as usize], c, weight),
            }
        }
        self.run.set_len(0);
        self.env.set_len(0);
    }
}
