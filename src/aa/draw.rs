//! What every anti-aliasing method needs to draw a tile: the draw's
//! kernel, pieces and settings, the one-sample tile loop, and a batch of
//! fragments shaded at positions of their own (a sample, a fragment's
//! point) and written back with a weight.

use super::resolve::{ColorSum, Resolve, add_weighted};
use crate::framebuffer::TileBuffers;
use crate::raster::{LodGranularity, Piece, to_uv_derivatives};
use crate::sampler::{RUN_LEN, SampleKernel, UvDerivatives, shade_points};
use crate::shade::{ShadeParams, shade_tile};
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
/// later fragment's colour lands after an earlier one's).
#[derive(Debug)]
pub(crate) struct FragmentBatch {
    uvs: Vec<Vec2>,
    derivs: Vec<UvDerivatives>,
    /// Environment coordinates and derivatives (EMBM draws only).
    env_uvs: Vec<Vec2>,
    env_derivs: Vec<UvDerivatives>,
    targets: Vec<Target>,
    colors: Vec<u32>,
}

impl Default for FragmentBatch {
    fn default() -> Self {
        Self {
            uvs: Vec::with_capacity(RUN_LEN),
            derivs: Vec::with_capacity(RUN_LEN),
            env_uvs: Vec::new(),
            env_derivs: Vec::new(),
            targets: Vec::with_capacity(RUN_LEN),
            colors: vec![0; RUN_LEN],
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
        if self.uvs.len() == RUN_LEN {
            self.flush(draw, sinks);
        }
        let piece = &draw.pieces[k as usize];
        let (uv, d) = draw.coords_at(piece, at, pixel);
        self.uvs.push(uv);
        self.derivs.push(d);
        if let Some(env) = piece.env_view() {
            let (st, e) = draw.coords_at(&env, at, pixel);
            self.env_uvs.push(st);
            self.env_derivs.push(e);
        }
        self.targets.push(target);
    }

    /// Shades the waiting fragments and writes them, in order.
    pub(crate) fn flush<K: SampleKernel>(&mut self, draw: &TileDraw<'_, K>, sinks: &mut Sinks<'_>) {
        let n = self.uvs.len();
        if n == 0 {
            return;
        }
        let env = (self.env_uvs.len() == n).then_some((&self.env_uvs[..], &self.env_derivs[..]));
        shade_points(draw.lanes, draw.kernel, &self.uvs, &self.derivs, env, &mut self.colors[..n]);
        for (t, &c) in self.targets.iter().zip(&self.colors) {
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
        self.uvs.clear();
        self.derivs.clear();
        self.env_uvs.clear();
        self.env_derivs.clear();
        self.targets.clear();
    }
}
