//! Shading: the one place the sampler is called. For each piece binned to
//! a tile, walk its exact row spans, test depth, interpolate uv (and
//! derivatives when the filter needs a LOD), sample, and store RGBA8.

use crate::framebuffer::{TILE_SIZE, TileBuffers, pack_unorm8};
use crate::raster::{Interpolation, LodGranularity, Piece, to_uv_derivatives};
use crate::sampler::{SampleKernel, UvDerivatives};
use glam::{DVec2, Vec2};

/// Interpolation settings of a draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShadeParams {
    /// Perspective-correct or affine.
    pub interp: Interpolation,
    /// Where derivatives come from.
    pub granularity: LodGranularity,
}

/// Shades every piece of `bin` into `tile`. `DERIVS` is false for filters
/// without a LOD, which then skip the derivative arithmetic entirely.
pub fn shade_tile<K: SampleKernel, const DERIVS: bool>(
    kernel: &K,
    pieces: &[Piece],
    bin: &[u32],
    params: ShadeParams,
    tile: &mut TileBuffers,
) {
    let rect = tile.rect;
    let stride = TILE_SIZE.min(rect.width()) as usize;
    for &k in bin {
        let piece = &pieces[k as usize];
        let s = &piece.setup;
        let y0 = s.bbox[1].max(rect.y0);
        let y1 = s.bbox[3].min(rect.y1);
        let x_lo = s.bbox[0].max(rect.x0);
        let x_hi = s.bbox[2].min(rect.x1);
        // Pixel depth is a convex combination of vertex depths (error
        // ~1e-15): below this margin "z < 1" holds for every pixel.
        let always_in_front = (s.max_depth + 1e-9) < 1.0;
        for j in y0..y1 {
            let (i0, i1) = s.span(j, x_lo, x_hi);
            if i0 >= i1 {
                continue;
            }
            let y = j as f64 + 0.5;
            let row = (j - rect.y0) as usize * stride;
            // Planes at the span start, then stepped by their x slopes
            // (f64: 64 additions drift by ~1e-14 relative).
            let x0 = i0 as f64 + 0.5;
            let (mut q, mut uw, mut vw) = (s.inv_w.at(x0, y), s.u_w.at(x0, y), s.v_w.at(x0, y));
            let (mut ua, mut va, mut z) = (s.u.at(x0, y), s.v.at(x0, y), s.depth.at(x0, y));
            for i in i0..i1 {
                let at = row + (i - rect.x0) as usize;
                let zf = z as f32;
                let visible = match &tile.depth {
                    Some(d) => zf < d[at],
                    None => always_in_front || zf < 1.0,
                };
                if visible {
                    let x = i as f64 + 0.5;
                    let (uv, d) = if DERIVS {
                        match params.granularity {
                            LodGranularity::Pixel => match params.interp {
                                Interpolation::Perspective => {
                                    let p = s.perspective_from_planes(q, uw, vw);
                                    (p.uv, to_uv_derivatives(p.duv_dx, p.duv_dy))
                                }
                                Interpolation::Affine => (
                                    DVec2::new(ua, va),
                                    to_uv_derivatives(DVec2::new(s.u.dx, s.v.dx), DVec2::new(s.u.dy, s.v.dy)),
                                ),
                            },
                            LodGranularity::Quad => {
                                let (dx, dy) = s.quad_derivatives(params.interp, i, j);
                                (s.uv_at(params.interp, x, y), to_uv_derivatives(dx, dy))
                            }
                            LodGranularity::Triangle => {
                                let (dx, dy) = piece.triangle_derivatives.unwrap_or_default();
                                (s.uv_at(params.interp, x, y), to_uv_derivatives(dx, dy))
                            }
                        }
                    } else {
                        let uv = match params.interp {
                            Interpolation::Perspective => {
                                let r = 1.0 / q;
                                DVec2::new(uw * r, vw * r)
                            }
                            Interpolation::Affine => DVec2::new(ua, va),
                        };
                        (uv, UvDerivatives::default())
                    };
                    let c = kernel.sample(Vec2::new(uv.x as f32, uv.y as f32), &d);
                    tile.color[at] = pack_unorm8(c);
                    if let Some(d) = &mut tile.depth {
                        d[at] = zf;
                    }
                }
                q += s.inv_w.dx;
                uw += s.u_w.dx;
                vw += s.v_w.dx;
                ua += s.u.dx;
                va += s.v.dx;
                z += s.depth.dx;
            }
        }
    }
}
