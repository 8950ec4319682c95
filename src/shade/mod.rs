//! Shading: the one place the sampler is called. For each piece binned to
//! a tile, walk its exact row spans, cut each span into spans of visible
//! pixels (depth test), compute their uv (and derivatives when the filter
//! needs a LOD) into a run's small arrays, packing short spans of any
//! rows and pieces into one run (`pack`), and hand the whole run to the
//! kernel's `SampleKernel::shade_run`, which writes RGBA8 into the tile
//! row (a run of one span) or a buffer copied out span by span. Runs keep
//! the per-pixel loops free of branches on the depth buffer and let the
//! kernel use its fixed-point path.

mod depth;
mod pack;

use crate::framebuffer::TileBuffers;
use crate::raster::{Interpolation, LodGranularity, Piece, Plane, TriangleSetup, to_uv_derivatives};
use crate::sampler::{RUN_LEN, Run, SampleKernel, UvDerivatives};
use crate::simd::{Lanes, Simd, WithSimd};
use glam::{DVec2, Vec2};
use pack::SpanPacker;
pub(crate) use pack::span_coords;

/// Interpolation settings of a draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadeParams {
    /// Perspective-correct or affine.
    pub interp: Interpolation,
    /// Where derivatives come from.
    pub granularity: LodGranularity,
    /// The grid whose units the derivatives are in.
    pub grid: ShadingGrid,
}

impl ShadeParams {
    /// One sample per pixel.
    pub fn new(interp: Interpolation, granularity: LodGranularity) -> Self {
        Self { interp, granularity, grid: ShadingGrid::PIXELS }
    }
}

/// The grid a draw shades, whose spacing is the unit of the texture
/// derivatives (docs/scene-format.md: x 1/2 for a 2x2 supersampling grid):
/// pixels, or an F x F grid of samples in each pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadingGrid {
    /// The derivatives' factor: 1 / F for an F x F grid, 1 for pixels.
    pub scale: f32,
    /// For an F x F grid, the pass's sample `[a, b]` and F: quad
    /// granularity then forms its 2x2 blocks on the grid's samples
    /// (virtual pixels `F i + a`), not on pixels.
    pub virtual_quads: Option<(u32, [u32; 2])>,
}

impl ShadingGrid {
    /// Pixels.
    pub const PIXELS: Self = Self { scale: 1.0, virtual_quads: None };

    /// Sample `[a, b]` of an `f x f` ordered grid.
    pub fn ordered(f: u32, sample: [u32; 2]) -> Self {
        Self { scale: 1.0 / f as f32, virtual_quads: Some((f, sample)) }
    }
}

// Spans are cut to at most a run, whatever the tile's width.
const _: () = assert!(RUN_LEN <= 64);

/// Shades every piece of `bin` into `tile`. `DERIVS` is false for filters
/// without a LOD, which then skip the derivative arithmetic entirely. The
/// whole tile loop is compiled once per instruction set and runs on
/// `lanes` (the draw's resolved set); the image is the same on every set.
pub(crate) fn shade_tile<K: SampleKernel, const DERIVS: bool>(
    lanes: Lanes,
    kernel: &K,
    pieces: &[Piece],
    bin: &[u32],
    params: ShadeParams,
    tile: &mut TileBuffers,
) {
    lanes.dispatch(TileOp::<K, DERIVS> { kernel, pieces, bin, params, tile });
}

/// [`shade_tile_body`] as an operation for [`Lanes::dispatch`].
struct TileOp<'a, K, const DERIVS: bool> {
    kernel: &'a K,
    pieces: &'a [Piece],
    bin: &'a [u32],
    params: ShadeParams,
    tile: &'a mut TileBuffers,
}

impl<K: SampleKernel, const DERIVS: bool> WithSimd for TileOp<'_, K, DERIVS> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        shade_tile_body::<K, DERIVS, S>(simd, self.kernel, self.pieces, self.bin, self.params, self.tile);
    }
}

/// The tile loop, compiled into the root of `S`.
#[inline(always)]
fn shade_tile_body<K: SampleKernel, const DERIVS: bool, S: Simd>(
    simd: S,
    kernel: &K,
    pieces: &[Piece],
    bin: &[u32],
    params: ShadeParams,
    tile: &mut TileBuffers,
) {
    let rect = tile.rect;
    let stride = rect.width() as usize;
    let mut packer = SpanPacker::default();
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
        let mut walk = s.span_walk(y0, x_lo, x_hi);
        for j in y0..y1 {
            let (r0, r1) = walk.next_row();
            let y = j as f64 + 0.5;
            let row = (j - rect.y0) as usize * stride;
            let x0 = rect.x0;
            // A row of a tile wider than a run is cut into runs.
            let mut i0 = r0;
            while i0 < r1 {
                let i1 = r1.min(i0 + RUN_LEN as u32);
                let mut shade = |a: u32, b: u32, color: &mut [u32]| {
                    let dst = row + (a - x0) as usize;
                    packer.push::<K, DERIVS, S>(simd, kernel, piece, params, (a, b, j), dst, color);
                };
                // Depth LESS against the tile's buffer (or the far plane when
                // there is none), written for visible pixels; contiguous
                // visible pixels form one span.
                let z0 = s.depth.at(i0 as f64 + 0.5, y);
                let z_at = |i: u32| (z0 + (i - i0) as f64 * s.depth.dx) as f32;
                // Without a buffer the test is "z < 1"; z(i) is monotone in i
                // (each rounding step is), so both ends passing means all do.
                if tile.depth.is_none() && (always_in_front || (z_at(i0) < 1.0 && z_at(i1 - 1) < 1.0)) {
                    shade(i0, i1, &mut tile.color);
                    i0 = i1;
                    continue;
                }
                // One bit per pixel of the span (at most a run, 64 pixels);
                // the test and the depth write are branch-free.
                let n = (i1 - i0) as usize;
                let base = row + (i0 - x0) as usize;
                let mut visible = match &mut tile.depth {
                    Some(d) => depth::test_span(simd, &mut d[base..base + n], z0, s.depth.dx),
                    None => (0..n).fold(0u64, |v, k| v | (u64::from(z_at(i0 + k as u32) < 1.0) << k)),
                };
                // Each run of set bits is one span of visible pixels.
                while visible != 0 {
                    let a = visible.trailing_zeros();
                    let len = (!(visible >> a)).trailing_zeros();
                    shade(i0 + a, i0 + a + len, &mut tile.color);
                    visible &= !(((1u128 << (a + len)) - 1) as u64);
                }
                i0 = i1;
            }
        }
    }
    packer.flush::<K, DERIVS, S>(simd, kernel, &mut tile.color);
}

/// [`run_coords`] compiled with AVX2 (a closure does not take its
/// enclosing function's target features, so the tile loop's shading
/// closure calls this explicitly): four f64 lanes per instruction.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn run_coords_avx2<const DERIVS: bool>(piece: &Piece, params: ShadeParams, at: SpanLanes, run: &mut Run, env: Option<&mut Run>) {
    run_coords::<DERIVS>(piece, params, at, run, env);
}

/// [`run_coords`] compiled with AVX-512 F: its f64 loops eight lanes per
/// instruction (the same operations, so the same bits).
///
/// # Safety
/// The CPU must have AVX2 and AVX-512 F.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2,avx512f")]
unsafe fn run_coords_avx512<const DERIVS: bool>(piece: &Piece, params: ShadeParams, at: SpanLanes, run: &mut Run, env: Option<&mut Run>) {
    run_coords::<DERIVS>(piece, params, at, run, env);
}

/// Pixels `a..b` of row `j`, for lanes `lane..lane + b - a` of a run.
#[derive(Debug, Clone, Copy)]
struct SpanLanes {
    a: u32,
    b: u32,
    j: u32,
    lane: usize,
}

/// [`TriangleSetup::quad_derivatives`] of the first `n` pixels of `at`
/// into their lanes: each quad the span touches evaluated once, in a loop
/// over the quads, then copied to its one or two pixels.
#[inline(always)]
fn quad_lanes(s: &TriangleSetup, interp: Interpolation, at: SpanLanes, n: usize, run: &mut Run) {
    const QUADS: usize = RUN_LEN / 2 + 1;
    let SpanLanes { a, j, lane, .. } = at;
    let first = a & !1;
    let quads = ((a as usize + n - first as usize).div_ceil(2)).min(QUADS);
    // One array per component, and one loop per interpolation (the match
    // outside it): 9% off the quad-LOD frames of the grazing plane and the
    // floor against one array of UvDerivatives and the match per quad.
    let mut d = [[0f32; QUADS]; 4];
    #[inline(always)]
    fn each_quad<const Q: usize>(d: &mut [[f32; Q]; 4], quads: usize, diffs: impl Fn(usize) -> (DVec2, DVec2)) {
        let [dudx, dvdx, dudy, dvdy] = d;
        for q in 0..quads.min(Q) {
            let (dx, dy) = diffs(q);
            let d = to_uv_derivatives(dx, dy);
            (dudx[q], dvdx[q], dudy[q], dvdy[q]) = (d.duv_dx.x, d.duv_dx.y, d.duv_dy.x, d.duv_dy.y);
        }
    }
    let quad = |q: usize| first + 2 * q as u32;
    match interp {
        Interpolation::Perspective => {
            each_quad(&mut d, quads, |q| s.quad_derivatives(Interpolation::Perspective, quad(q), j));
        }
        Interpolation::Affine => {
            each_quad(&mut d, quads, |q| s.quad_derivatives(Interpolation::Affine, quad(q), j));
        }
    }
    for k in 0..n {
        let q = (a + k as u32 - first) as usize / 2;
        let (duv_dx, duv_dy) = (Vec2::new(d[0][q], d[1][q]), Vec2::new(d[2][q], d[3][q]));
        run.set_derivatives(lane + k, UvDerivatives { duv_dx, duv_dy });
    }
}

/// uv (f32) and, when `DERIVS`, derivatives of the pixels `a..b` of row
/// `j` into lanes `lane..lane + b - a` of `run` (`at`), which then ends there
/// (`lane + b - a <= RUN_LEN`). Plane values are evaluated at each pixel
/// from the span start (`f0 + k * dx` in f64: no drift from repeated
/// additions); loops write one component array each, so they vectorise.
///
/// `env` receives the piece's (s, t) the same way when it has them
/// (EMBM), and is left untouched otherwise, so callers pass their env run
/// for every piece; perspective-correct pixels take one reciprocal of
/// 1 / w for both pairs.
#[inline(always)]
fn run_coords<const DERIVS: bool>(piece: &Piece, params: ShadeParams, at: SpanLanes, run: &mut Run, env: Option<&mut Run>) {
    if params.interp == Interpolation::Perspective && !(DERIVS && params.granularity != LodGranularity::Pixel) {
        perspective_coords::<DERIVS>(&piece.setup, params.grid.scale, at, run, env);
        return;
    }
    pair_coords::<DERIVS>(piece, params, at, run);
    if let (Some(env), Some(view)) = (env, piece.env_view()) {
        pair_coords::<DERIVS>(&view, params, at, env);
    }
}

/// [`run_coords`] of the piece's (u, v) alone, for the interpolations
/// and granularities other than per-pixel perspective.
#[inline(always)]
fn pair_coords<const DERIVS: bool>(piece: &Piece, params: ShadeParams, at: SpanLanes, run: &mut Run) {
    let SpanLanes { a, b, j, lane } = at;
    let s = &piece.setup;
    let lane = lane.min(RUN_LEN);
    let n = ((b - a) as usize).min(RUN_LEN - lane);
    run.set_len(lane + n);
    let (x0, y) = (a as f64 + 0.5, j as f64 + 0.5);
    if DERIVS && params.granularity != LodGranularity::Pixel {
        // Derivatives not from the pixel's own planes: the uv comes from
        // the planes, the derivatives from the quad or the triangle. Each
        // loop is one formula over the span's lanes, so it vectorises.
        let Run { u, v, .. } = run;
        for (k, (u, v)) in u[lane..lane + n].iter_mut().zip(&mut v[lane..lane + n]).enumerate() {
            let uv = s.uv_at(params.interp, (a + k as u32) as f64 + 0.5, y);
            (*u, *v) = (uv.x as f32, uv.y as f32);
        }
        match (params.granularity, params.grid.virtual_quads) {
            (LodGranularity::Quad, None) => {
                quad_lanes(s, params.interp, at, n, run);
                let scale = params.grid.scale;
                if scale != 1.0 {
                    for k in lane..lane + n {
                        let d = scaled(run.derivatives(k), scale);
                        run.set_derivatives(k, d);
                    }
                }
            }
            (LodGranularity::Quad, Some((f, [sa, sb]))) => {
                // The block of virtual pixels (F i + a, F j + b) aligned to
                // even virtual indices; in the pass's coordinates the
                // pixel's sample sits at its centre, one virtual pixel is
                // 1 / F, and the block's first sample is (I & 1) / F back.
                let step = 1.0 / f as f64;
                let back_y = ((f * j + sb) & 1) as f64 * step;
                for k in 0..n {
                    let i = a + k as u32;
                    let back_x = ((f * i + sa) & 1) as f64 * step;
                    let (x0, y0) = (i as f64 + 0.5 - back_x, y - back_y);
                    let (dx, dy) = s.quad_derivatives_at(params.interp, x0, y0, step);
                    run.set_derivatives(lane + k, to_uv_derivatives(dx, dy));
                }
            }
            _ => {
                let d = piece.triangle_derivatives.unwrap_or_default();
                let d = to_uv_derivatives(d.0, d.1);
                let d = scaled(d, params.grid.scale);
                for k in lane..lane + n {
                    run.set_derivatives(k, d);
                }
            }
        }
        return;
    }
    let scale = params.grid.scale;
    match params.interp {
        Interpolation::Perspective => {
            // Reached without derivatives or at per-pixel granularity,
            // which run_coords sends to perspective_coords.
            perspective_coords::<DERIVS>(s, scale, at, run, None);
        }
        Interpolation::Affine => {
            let Run { u, v, .. } = run;
            let (u, v) = (&mut u[lane..lane + n], &mut v[lane..lane + n]);
            let (u0, v0) = (s.u.at(x0, y), s.v.at(x0, y));
            for k in 0..n {
                let kf = k as f64;
                u[k] = (u0 + kf * s.u.dx) as f32;
                v[k] = (v0 + kf * s.v.dx) as f32;
            }
            if DERIVS {
                let d = to_uv_derivatives(DVec2::new(s.u.dx, s.v.dx), DVec2::new(s.u.dy, s.v.dy));
                let d = scaled(d, scale);
                for k in lane..lane + n {
                    run.set_derivatives(k, d);
                }
            }
        }
    }
}

/// Perspective-correct uv and, when `DERIVS`, derivatives (per pixel) of
/// the span `at` into `run`, and the same of (s, t) into `env` when the
/// setup has them: `1 / (1 / w)` once per pixel for both pairs.
#[inline(always)]
fn perspective_coords<const DERIVS: bool>(s: &TriangleSetup, scale: f32, at: SpanLanes, run: &mut Run, env: Option<&mut Run>) {
    let SpanLanes { a, b, j, lane } = at;
    let lane = lane.min(RUN_LEN);
    let n = ((b - a) as usize).min(RUN_LEN - lane);
    let first = (a as f64 + 0.5, j as f64 + 0.5);
    let mut w = [0f64; RUN_LEN];
    let w = &mut w[..n];
    perspective_pair::<DERIVS, true>(s, [&s.u_w, &s.v_w], first, w, scale, lane, run);
    if let (Some(env), Some(e)) = (env, &s.env) {
        perspective_pair::<DERIVS, false>(s, [&e.s_w, &e.t_w], first, w, scale, lane, env);
    }
}

/// One attribute pair of [`perspective_coords`]: `planes` are its values
/// over w, `(x0, y)` the first pixel's centre, `w` the pixels' w, which
/// the first pair (`FIRST`) computes and stores and the second reads.
/// The division stays in the loop that uses it, so its latency overlaps
/// the rest of the pixel's work.
#[inline(always)]
fn perspective_pair<const DERIVS: bool, const FIRST: bool>(
    s: &TriangleSetup,
    planes: [&Plane; 2],
    (x0, y): (f64, f64),
    w: &mut [f64],
    scale: f32,
    lane: usize,
    run: &mut Run,
) {
    let n = w.len();
    run.set_len(lane + n);
    let Run { u, v, dudx, dvdx, dudy, dvdy, .. } = run;
    let span = lane..lane + n;
    let (u, v) = (&mut u[span.clone()], &mut v[span.clone()]);
    let (q0, uw0, vw0) = (s.inv_w.at(x0, y), planes[0].at(x0, y), planes[1].at(x0, y));
    let (dq, duw, dvw) = (s.inv_w.dx, planes[0].dx, planes[1].dx);
    let (dqy, duwy, dvwy) = (s.inv_w.dy, planes[0].dy, planes[1].dy);
    let (dudx, dvdx) = (&mut dudx[span.clone()], &mut dvdx[span.clone()]);
    let (dudy, dvdy) = (&mut dudy[span.clone()], &mut dvdy[span]);
    for k in 0..n {
        // n <= RUN_LEN: the i32 conversion vectorizes, usize's does not.
        let kf = k as i32 as f64;
        let r = if FIRST {
            w[k] = 1.0 / (q0 + kf * dq);
            w[k]
        } else {
            w[k]
        };
        let (uw, vw) = (uw0 + kf * duw, vw0 + kf * dvw);
        let (uk, vk) = (uw * r, vw * r);
        u[k] = uk as f32;
        v[k] = vk as f32;
        if DERIVS {
            // The quotient rule, as TriangleSetup::perspective_from_planes.
            dudx[k] = ((duw - uk * dq) * r) as f32;
            dvdx[k] = ((dvw - vk * dq) * r) as f32;
            dudy[k] = ((duwy - uk * dqy) * r) as f32;
            dvdy[k] = ((dvwy - vk * dqy) * r) as f32;
        }
    }
    if DERIVS && scale != 1.0 {
        // A finer shading grid (supersampling): its derivatives, after the
        // loop so the one-sample loop is unchanged.
        let Run { dudx, dvdx, dudy, dvdy, .. } = run;
        for d in [dudx, dvdx, dudy, dvdy] {
            for x in &mut d[lane..lane + n] {
                *x *= scale;
            }
        }
    }
}

/// Derivatives in units of a grid `scale` times the pixel.
#[inline(always)]
fn scaled(d: UvDerivatives, scale: f32) -> UvDerivatives {
    UvDerivatives { duv_dx: d.duv_dx * scale, duv_dy: d.duv_dy * scale }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::prepare;
    use crate::scenes::grazing_plane;
    use glam::Vec2;
    use crate::{Wrap, WrapMode};

    /// A piece with environment coordinates fills (s, t) in the same call
    /// as uv (per-pixel perspective sharing the pixel's reciprocal), bit
    /// for bit as its env view alone fills them, whatever the
    /// interpolation, granularity and shading grid.
    #[test]
    fn env_coords_filled_with_uv_equal_the_env_views_own() {
        let plane = grazing_plane(96, 64, 15.0, 2.0, Wrap::both(WrapMode::Repeat)).unwrap();
        let n = plane.triangles().len();
        let env: Vec<[[f64; 2]; 3]> = (0..n).map(|t| [[0.3 + t as f64, -2.0], [5.5, 0.25 * t as f64], [-1.75, 3.0]]).collect();
        let plane = plane.with_env_coords(env).unwrap();
        for interp in [Interpolation::Perspective, Interpolation::Affine] {
            for granularity in [LodGranularity::Pixel, LodGranularity::Quad, LodGranularity::Triangle] {
                for scale in [1.0, 0.5] {
                    let mut params = ShadeParams::new(interp, granularity);
                    params.grid.scale = scale;
                    for piece in prepare(&plane, interp, granularity) {
                        let view = piece.env_view().unwrap();
                        for (a, b, j, lane) in [(0, 64, 40, 0), (3, 40, 41, 5), (17, 18, 50, 63), (30, 93, 63, 1)] {
                            let at = SpanLanes { a, b, j, lane };
                            let (mut run, mut env, mut alone, mut uv_alone) = (Run::default(), Run::default(), Run::default(), Run::default());
                            run_coords::<true>(&piece, params, at, &mut run, Some(&mut env));
                            run_coords::<true>(&view, params, at, &mut alone, None);
                            run_coords::<true>(&piece, params, at, &mut uv_alone, None);
                            assert_eq!(env.len(), run.len());
                            for k in lane..run.len() {
                                let bits = |r: &Run| {
                                    let d = r.derivatives(k);
                                    [r.uv(k).x, r.uv(k).y, d.duv_dx.x, d.duv_dx.y, d.duv_dy.x, d.duv_dy.y].map(f32::to_bits)
                                };
                                assert_eq!(bits(&env), bits(&alone), "{interp} {granularity} x{scale} lane {k}");
                                assert_eq!(bits(&run), bits(&uv_alone), "{interp} {granularity} x{scale} lane {k}");
                                assert_ne!(env.uv(k), run.uv(k));
                            }
                        }
                    }
                }
            }
        }
    }

    /// Quad and triangle granularity: each lane's uv is its own pixel's
    /// (`uv_at`), and its derivatives are its aligned quad's differences
    /// (`TriangleSetup::quad_derivatives`) or the triangle's, whatever
    /// parity the span starts at and at whichever lane.
    #[test]
    fn coarse_derivatives_are_each_quads_differences_and_uv_the_pixels_own() {
        let plane = grazing_plane(96, 64, 15.0, 2.0, Wrap::both(WrapMode::Repeat)).unwrap();
        for interp in [Interpolation::Perspective, Interpolation::Affine] {
            for granularity in [LodGranularity::Quad, LodGranularity::Triangle] {
                let params = ShadeParams::new(interp, granularity);
                for piece in prepare(&plane, interp, granularity) {
                    let s = &piece.setup;
                    for (a, b, j, lane) in [(0, 64, 40, 0), (3, 40, 41, 5), (17, 18, 50, 63), (30, 93, 63, 1)] {
                        let mut run = Run::default();
                        run_coords::<true>(&piece, params, SpanLanes { a, b, j, lane }, &mut run, None);
                        let n = run.len() - lane;
                        assert_eq!(n, ((b - a) as usize).min(RUN_LEN - lane));
                        for k in 0..n {
                            let i = a + k as u32;
                            let uv = s.uv_at(interp, i as f64 + 0.5, j as f64 + 0.5);
                            assert_eq!(run.uv(lane + k), Vec2::new(uv.x as f32, uv.y as f32), "{interp} pixel ({i}, {j})");
                            let (dx, dy) = match granularity {
                                LodGranularity::Quad => s.quad_derivatives(interp, i, j),
                                _ => piece.triangle_derivatives.unwrap(),
                            };
                            let want = to_uv_derivatives(dx, dy);
                            let got = run.derivatives(lane + k);
                            assert_eq!((got.duv_dx, got.duv_dy), (want.duv_dx, want.duv_dy), "{interp} {granularity} ({i}, {j})");
                        }
                    }
                }
            }
        }
    }
}
