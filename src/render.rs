//! The renderer: scene + texture + options -> RGBA8 image, tiles in
//! parallel, bit-identical for any thread count.

use crate::aa::AaMode;
use crate::error::{Error, Result};
use crate::framebuffer::{Image, OutputEncoding, TILE_SIZE, TileBuffers, TileGrid, pack_unorm8};
use crate::aa::TileDraw;
use crate::aa::method::{AaScratch, AaTiles, BufferPool, Method, TileCounts, front_to_back_keys};
use crate::aa::resolve::Resolve;
use crate::plan::{AaPlan, RenderPlan};
use crate::raster::{Interpolation, LodGranularity, Piece, Target, prepare_range_on};
use crate::raster::prepare::prepare_range_into;
use std::sync::atomic::Ordering;
use crate::sampler::{FilterMode, KernelVisitor, LodModel, SampleKernel, Sampler, SamplerDesc};
use crate::scene::Scene;
use crate::shade::{ShadeParams, shade_tile};
use crate::simd::{InstructionSet, Lanes};
use crate::bump::stage::{BumpStage, Bumped, with_stage};
use crate::bump::{BumpMethod, Material};
pub use crate::workers::WorkerPlacement;
use glam::Vec4;

/// Triangles per setup task: small enough to spread a few thousand
/// triangles over the workers, large enough that a task outweighs its
/// scheduling.
const PREPARE_CHUNK: usize = 256;

/// How to render: filter, LOD, anti-aliasing and interpolation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// The texture filter.
    pub mode: FilterMode,
    /// The LOD model.
    pub lod_model: LodModel,
    /// LOD bias.
    pub lod_bias: f32,
    /// Anti-aliasing.
    pub aa: AaMode,
    /// Where derivatives come from.
    pub granularity: LodGranularity,
    /// Perspective-correct or affine uv.
    pub interp: Interpolation,
    /// The instruction set the fast paths run on (`Auto`: the widest the
    /// CPU has; a forced set the CPU lacks makes the render an error).
    pub isa: InstructionSet,
    /// How the output image stores colour: linear (the default, as the
    /// scene format requires) or sRGB-encoded for display (encoded once per
    /// pixel after resolve; see [`OutputEncoding`]).
    pub output: OutputEncoding,
    /// The side of the square tiles the image is rendered in, in output
    /// pixels (1..=16384; default [`TILE_SIZE`]). Sample storage exists
    /// only for the tiles being rendered, so it grows with this, not with
    /// the image; the image does not depend on it.
    pub tile_size: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            mode: FilterMode::Trilinear,
            lod_model: LodModel::Blur,
            lod_bias: 0.0,
            aa: AaMode::None,
            granularity: LodGranularity::Pixel,
            interp: Interpolation::Perspective,
            isa: InstructionSet::Auto,
            output: OutputEncoding::Linear,
            tile_size: TILE_SIZE,
        }
    }
}

impl RenderOptions {
    /// Default options with filter `mode`.
    pub fn with_mode(mode: FilterMode) -> Self {
        Self { mode, ..Self::default() }
    }
}

/// A renderer with its worker pool (built once, reused for every frame).
pub struct Renderer {
    threads: usize,
    #[cfg(feature = "parallel")]
    pool: Option<rayon::ThreadPool>,
    /// Whether the workers are held to CPUs of their own.
    spread: bool,
    /// The last frame's pieces buffer, reused by the next: the tunnel's
    /// pieces are about 2 MB, which the allocator maps fresh for every
    /// frame, and page faults on the copy into it were 2-3% of the frame.
    /// Renders at the same time on one renderer take turns with it or
    /// (when it is busy) a buffer of their own.
    pieces: std::sync::Mutex<Vec<Piece>>,
    /// Anti-aliasing's tile buffers, reused by the next job and frame.
    aa_buffers: BufferPool,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer").field("threads", &self.threads).field("spread", &self.spread).finish()
    }
}

/// The largest [`RenderOptions::tile_size`].
pub const MAX_TILE_SIZE: u32 = 16384;

/// The most worker threads accepted.
pub const MAX_THREADS: usize = 256;

impl Renderer {
    /// A renderer with `threads` workers; 0 means one per available core
    /// (as `render --threads 0`), at most 256, placed as
    /// [`WorkerPlacement::Spread`] places them.
    /// Without the `parallel` feature every render is serial.
    pub fn new(threads: usize) -> Result<Self> {
        Self::with_placement(threads, WorkerPlacement::Spread)
    }

    /// [`Self::new`] with the workers placed as `placement` asks.
    pub fn with_placement(threads: usize, placement: WorkerPlacement) -> Result<Self> {
        if threads > MAX_THREADS {
            return Err(Error::InvalidTarget(format!("{threads} threads is more than {MAX_THREADS}")));
        }
        let threads = if threads == 0 {
            std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
        } else {
            threads
        };
        #[cfg(feature = "parallel")]
        {
            let (pool, spread) = match threads {
                1 => (None, false),
                _ => {
                    let (pool, spread) = crate::workers::pool(threads, placement)?;
                    (Some(pool), spread)
                }
            };
            Ok(Self { threads, pool, spread, pieces: Default::default(), aa_buffers: Default::default() })
        }
        #[cfg(not(feature = "parallel"))]
        {
            // Serial build: the requested count is validated but unused.
            let _ = (threads, placement);
            Ok(Self { threads: 1, spread: false, pieces: Default::default(), aa_buffers: Default::default() })
        }
    }

    /// Whether each worker is held to a CPU of its own
    /// ([`WorkerPlacement::Spread`] where it applies).
    pub fn workers_spread(&self) -> bool {
        self.spread
    }

    /// The number of threads renders use.
    pub fn threads(&self) -> usize {
        #[cfg(feature = "parallel")]
        if self.pool.is_some() {
            return self.threads;
        }
        1
    }

    /// Renders `scene` with `texture` (whose mip chain must exist if the
    /// mode uses mips) into a new image.
    pub fn render<'m>(&self, scene: &Scene, material: impl Into<Material<'m>>, opts: &RenderOptions) -> Result<Image> {
        let mut image = Image::zeroed(scene.width(), scene.height());
        self.render_into(scene, material, opts, &mut image)?;
        Ok(image)
    }

    /// [`Self::render`] into an existing image, as a GPU draws into its
    /// framebuffer: every pixel is cleared and written, and a frame loop
    /// that reuses one image pays no allocation or page faults per frame.
    /// `image` is resized to the scene when it differs; on error nothing
    /// has been drawn into it (errors come before the first tile).
    pub fn render_into<'m>(&self, scene: &Scene, material: impl Into<Material<'m>>, opts: &RenderOptions, image: &mut Image) -> Result<()> {
        self.render_frame(scene, material, opts, image).map(|_| ())
    }

    /// [`Self::render_into`], returning what the frame did: its plan (what
    /// it built and what it left out) and its peak sample storage.
    pub fn render_frame<'m>(&self, scene: &Scene, material: impl Into<Material<'m>>, opts: &RenderOptions, image: &mut Image) -> Result<FrameReport> {
        // The generic shim stays this small: the draw below is compiled once,
        // in this crate, not again in every caller's crate per argument type.
        let material = material.into();
        // The whole frame runs on the pool, entered once: each entry from
        // outside it wakes the workers, which cost small frames more than
        // their parallel steps (setup, depth plan, tiles) gained.
        #[cfg(feature = "parallel")]
        if let Some(pool) = &self.pool {
            return pool.install(|| self.render_material(scene, material, opts, image));
        }
        self.render_material(scene, material, opts, image)
    }

    fn render_material(&self, scene: &Scene, material: Material<'_>, opts: &RenderOptions, image: &mut Image) -> Result<FrameReport> {
        material.validate()?;
        if material.bump.is_some() && opts.output == OutputEncoding::Srgb {
            return Err(Error::InvalidTarget("sRGB output is not supported with bump mapping".into()));
        }
        if material.method() == BumpMethod::Embm && scene.env_coords().is_none() {
            return Err(Error::InvalidScene(
                "an EMBM material needs environment coordinates (s, t) on every vertex (Scene::with_env_coords)".into(),
            ));
        }
        let texture = material.base;
        if !(1..=MAX_TILE_SIZE).contains(&opts.tile_size) {
            return Err(Error::InvalidTarget(format!("tile size {} is outside 1..={MAX_TILE_SIZE}", opts.tile_size)));
        }
        let sampler = Sampler::new(SamplerDesc {
            mode: opts.mode,
            wrap: scene.wrap(),
            lod_model: opts.lod_model,
            lod_bias: opts.lod_bias,
            isa: opts.isa,
            ..SamplerDesc::default()
        })?;
        let lanes = opts.isa.resolve()?;
        let grid = TileGrid::with_tile_size(scene.width(), scene.height(), opts.tile_size);
        let method = Method::new(opts.aa, &grid);
        let target = match &method {
            Some(m) => m.target(scene.width(), scene.height()),
            None => Target { width: scene.width(), height: scene.height(), touching: false },
        };
        // Setup and the depth plan run on the workers too (in order-keeping
        // chunks, so the pieces and the plan are the serial ones): on a
        // scene of thousands of small triangles they were the serial part
        // that kept two threads from halving the frame.
        let n = scene.triangles().len();
        let mut reused = self.pieces.try_lock().ok();
        let mut own = Vec::new();
        let pieces = reused.as_deref_mut().unwrap_or(&mut own);
        pieces.clear();
        if self.is_serial() {
            prepare_range_into(scene, 0..n, opts.interp, opts.granularity, target, pieces);
        } else {
            let chunks: Vec<_> = (0..n.div_ceil(PREPARE_CHUNK)).map(|c| c * PREPARE_CHUNK..n.min((c + 1) * PREPARE_CHUNK)).collect();
            for part in self.map(&chunks, |r| prepare_range_on(scene, r.clone(), opts.interp, opts.granularity, target)) {
                pieces.extend_from_slice(&part);
            }
        }
        let pieces = &*pieces;
        let bins = match &method {
            Some(m) => m.bins(pieces, &grid),
            None => grid.bin(pieces),
        };
        let mut plan = RenderPlan::with_depth_tiles(opts, self.map(&bins, |bin| RenderPlan::may_overlap(pieces, bin)));
        let srgb_output = opts.output == OutputEncoding::Srgb;
        let clear = Vec4::from_array(scene.clear());
        // The one-sample path encodes as it packs; a resolve encodes the
        // mean of linear samples.
        let clear = pack_unorm8(if srgb_output && method.is_none() { encode_srgb(clear) } else { clear });
        let params = ShadeParams::new(opts.interp, opts.granularity);
        if (image.width(), image.height()) != (scene.width(), scene.height()) {
            *image = Image::zeroed(scene.width(), scene.height());
        }
        let keys = match &method {
            Some(Method::Samples { front_to_back: true, .. }) => front_to_back_keys(pieces),
            _ => Vec::new(),
        };
        let counts = TileCounts::default();
        let aa = method.as_ref().map(|method| AaTiles {
            method,
            grid,
            bins: &bins,
            depth_tiles: &plan.depth_tiles,
            keys: &keys,
            output_size: [scene.width(), scene.height()],
        });
        with_stage(&sampler, &material, |bump| {
          sampler.dispatch_color(
            texture,
            DrawTiles {
                bump,
                lanes,
                renderer: self,
                pieces,
                bins: &bins,
                grid,
                plan: &plan,
                clear,
                params,
                image: image.as_bytes_mut(),
                srgb_output,
                aa: aa.as_ref().map(|aa| (aa, &counts, target)),
            },
          )
        })?;
        if let Some(m) = &method {
            plan.record_aa(AaPlan {
                passes: m.passes(),
                sample_tiles: counts.sample_tiles.load(Ordering::Relaxed),
                compressed_tiles: counts.compressed_tiles.load(Ordering::Relaxed),
                fallback_pixels: counts.fallback_pixels.load(Ordering::Relaxed),
                virtual_size: match m {
                    Method::Virtual { size, .. } => Some(*size),
                    _ => None,
                },
            });
        }
        Ok(FrameReport { plan, sample_bytes: counts.memory.peak() })
    }

    /// Whether the render runs on the calling thread alone (no pool).
    #[cfg(feature = "parallel")]
    fn is_serial(&self) -> bool {
        self.pool.is_none()
    }
    #[cfg(not(feature = "parallel"))]
    fn is_serial(&self) -> bool {
        true
    }

    /// `f` of every item, in order, computed on the pool (or serially).
    fn map<T: Sync, R: Send>(&self, items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
        #[cfg(feature = "parallel")]
        if let Some(pool) = &self.pool {
            use rayon::prelude::*;
            return pool.install(|| items.par_iter().map(f).collect());
        }
        items.iter().map(f).collect()
    }

    /// Runs `f` over `items` on the pool (or serially) with scratch state
    /// from `init` (one per worker job, reused across its items); the work
    /// per item is independent of the scratch's history, so the result does
    /// not depend on the thread count.
    fn for_each_init<T: Send, S>(
        &self,
        items: &mut [T],
        init: impl Fn() -> S + Sync + Send,
        f: impl Fn(&mut S, &mut T) + Sync + Send,
    ) {
        #[cfg(feature = "parallel")]
        if let Some(pool) = &self.pool {
            use rayon::prelude::*;
            pool.install(|| items.par_iter_mut().for_each_init(&init, |s, item| f(s, item)));
            return;
        }
        let mut s = init();
        for item in items {
            f(&mut s, item);
        }
    }
}

struct DrawTiles<'a> {
    /// The material's bump stage, if any.
    bump: Option<&'a dyn BumpStage>,
    lanes: Lanes,
    renderer: &'a Renderer,
    pieces: &'a [Piece],
    bins: &'a [Vec<u32>],
    grid: TileGrid,
    plan: &'a RenderPlan,
    clear: u32,
    params: ShadeParams,
    /// The target's RGBA8 rows (`grid.width()` pixels each).
    image: &'a mut [u8],
    /// Colours encoded to sRGB before their rounding ([`SrgbEncoded`]).
    srgb_output: bool,
    /// The anti-aliasing method's tiles, counters and target, if any.
    aa: Option<(&'a AaTiles<'a>, &'a TileCounts, Target)>,
}

/// A kernel whose colours are encoded to sRGB before their one rounding
/// ([`OutputEncoding::Srgb`], as GL_FRAMEBUFFER_SRGB encodes on write): the
/// inner kernel's f32 filter, R, G and B encoded, then packed.
struct SrgbEncoded<'a, K>(&'a K);

impl<K: SampleKernel> SampleKernel for SrgbEncoded<'_, K> {
    #[inline(always)]
    fn sample(&self, uv: glam::Vec2, d: &crate::sampler::UvDerivatives) -> Vec4 {
        encode_srgb(self.0.sample(uv, d))
    }

    #[inline(always)]
    fn slope(&self, uv: glam::Vec2, d: &crate::sampler::UvDerivatives) -> glam::Vec2 {
        self.0.slope(uv, d)
    }
}

/// R, G and B of a linear colour encoded to sRGB (clamped to [0, 1] first;
/// NaN stays NaN, which packs to 0); alpha unchanged.
fn encode_srgb(c: Vec4) -> Vec4 {
    let e = |x: f32| crate::texture::linear_to_srgb(f64::from(x.clamp(0.0, 1.0))) as f32;
    Vec4::new(e(c.x), e(c.y), e(c.z), c.w)
}

impl KernelVisitor for DrawTiles<'_> {
    type Output = ();
    /// Draws with the kernel, or with its sRGB-encoding wrapper.
    fn visit<K: SampleKernel>(self, kernel: &K) {
        let bumped = Bumped { base: kernel, stage: self.bump };
        if let Some(aa) = self.aa {
            // Samples stay linear; the resolve encodes.
            self.draw_aa(&bumped, aa);
        } else if self.srgb_output {
            // (sRGB output with a bump stage is refused before the draw.)
            self.draw(&SrgbEncoded(kernel));
        } else {
            self.draw(&bumped);
        }
    }
}

impl DrawTiles<'_> {
    /// One task per tile, each handed the tile's own row segments of the
    /// image (disjoint `&mut` slices cut from its rows): the tile is shaded
    /// into a worker's reused tile buffers and copied into them at once, so
    /// the resolve runs in parallel with no per-tile allocation, and the
    /// small tasks balance the load across workers.
    fn draw<K: SampleKernel>(self, kernel: &K) {
        let grid = self.grid;
        let mut tiles = tile_rows(self.image, &grid);
        let derivs = self.plan.needs_derivatives;
        self.renderer.for_each_init(&mut tiles, TileBuffers::default, |buf, (t, rows)| {
            buf.reset(grid.rect(*t), self.clear, self.plan.depth_tiles[*t]);
            let bin = &self.bins[*t];
            if derivs {
                shade_tile::<K, true>(self.lanes, kernel, self.pieces, bin, self.params, buf);
            } else {
                shade_tile::<K, false>(self.lanes, kernel, self.pieces, bin, self.params, buf);
            }
            buf.copy_to_rows(rows);
        });
    }

    /// [`Self::draw`] with an anti-aliasing method: each tile rendered and
    /// resolved by the method in a worker's sample storage.
    fn draw_aa<K: SampleKernel>(self, kernel: &K, (aa, counts, target): (&AaTiles<'_>, &TileCounts, Target)) {
        let grid = self.grid;
        let draw = TileDraw {
            lanes: self.lanes,
            kernel,
            pieces: self.pieces,
            params: self.params,
            derivs: self.plan.needs_derivatives,
            clear: self.clear,
            target: [target.width, target.height],
            resolve: Resolve { srgb: self.srgb_output },
        };
        let mut tiles = tile_rows(self.image, &grid);
        let pool = &self.renderer.aa_buffers;
        self.renderer.for_each_init(&mut tiles, || AaScratch::new(counts, pool), |scratch, (t, rows)| {
            aa.render(&draw, *t, scratch);
            let w = grid.rect(*t).width() as usize;
            for (dst, src) in rows.iter_mut().zip(scratch.out().chunks_exact(w.max(1))) {
                for (d, &c) in dst.chunks_exact_mut(4).zip(src) {
                    d.copy_from_slice(&c.to_le_bytes());
                }
            }
        });
    }
}

/// The image's rows cut into each tile's row segments (disjoint `&mut`
/// slices), one task per tile.
fn tile_rows<'a>(image: &'a mut [u8], grid: &TileGrid) -> Vec<(usize, Vec<&'a mut [u8]>)> {
    let (width, tile) = (grid.width() as usize, grid.tile_size() as usize);
    let cols = grid.columns();
    let mut tiles: Vec<(usize, Vec<&mut [u8]>)> = (0..grid.count()).map(|t| (t, Vec::with_capacity(tile))).collect();
    for (y, row) in image.chunks_exact_mut(width * 4).enumerate() {
        let first = y / tile * cols;
        let mut rest = row;
        for (t, segment) in tiles[first..first + cols].iter_mut() {
            let (seg, tail) = std::mem::take(&mut rest).split_at_mut(grid.rect(*t).width() as usize * 4);
            segment.push(seg);
            rest = tail;
        }
    }
    tiles
}

/// What a frame did ([`Renderer::render_frame`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameReport {
    /// What the render built and left out, and why.
    pub plan: RenderPlan,
    /// The most sample storage (colour, depth, masks, fragments,
    /// accumulators) that existed at one time, all workers together; 0
    /// without anti-aliasing.
    pub sample_bytes: usize,
}

/// Renders with a one-off renderer of `threads` workers (0 = all cores).
pub fn render<'m>(scene: &Scene, material: impl Into<Material<'m>>, opts: &RenderOptions, threads: usize) -> Result<Image> {
    Renderer::new(threads)?.render(scene, material, opts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes::{checker, grazing_plane, tunnel};
    use crate::{FilterMode, Wrap, WrapMode};

    #[test]
    fn render_into_redraws_a_used_image_to_the_same_bytes_as_a_fresh_render() {
        let mut tex = checker(64, 64, 8).unwrap();
        tex.build_mips();
        let plane = grazing_plane(96, 64, 15.0, 2.0, Wrap::both(WrapMode::Repeat)).unwrap();
        let tube = tunnel(80, 40, 12, 4, 10.0).unwrap();
        let opts = RenderOptions::with_mode(FilterMode::Trilinear);
        for threads in [1, 2] {
            let r = Renderer::new(threads).unwrap();
            let fresh_plane = r.render(&plane, &tex, &opts).unwrap();
            let fresh_tube = r.render(&tube, &tex, &opts).unwrap();
            // A used image of another size, then of the same size.
            let mut image = fresh_tube.clone();
            r.render_into(&plane, &tex, &opts, &mut image).unwrap();
            assert_eq!((image.width(), image.height()), (96, 64));
            assert_eq!(image.as_bytes(), fresh_plane.as_bytes());
            r.render_into(&tube, &tex, &opts, &mut image).unwrap();
            assert_eq!(image.as_bytes(), fresh_tube.as_bytes());
            // Same size, other contents (every pixel must be redrawn).
            let mut used = r.render(&plane, &tex, &RenderOptions::with_mode(FilterMode::Point)).unwrap();
            assert_ne!(used.as_bytes(), fresh_plane.as_bytes());
            r.render_into(&plane, &tex, &opts, &mut used).unwrap();
            assert_eq!(used.as_bytes(), fresh_plane.as_bytes());
        }
    }

    /// Small quads in one tile: their spans (eight pixels) share runs
    /// across rows and triangles, and each pixel still shows the nearest
    /// quad covering it, the first drawn on a tie, as drawn alone.
    #[test]
    fn packed_small_spans_keep_the_depth_order_of_drawing() {
        use crate::scene::{Scene, Triangle, Vertex};
        use crate::texture::{ColorEncoding, Texture};
        // 4x1 clamp: u = 0.125 reads red, u = 0.875 green.
        let mut tex = Texture::from_fn(4, 1, ColorEncoding::Linear, |x, _| {
            if x < 2 { [255, 0, 0, 255] } else { [0, 255, 0, 255] }
        })
        .unwrap();
        tex.build_mips();
        let quad = |x0: f64, y0: f64, z: f64, u: f64| -> Vec<Triangle> {
            // An 8x8-pixel quad of the 64x64 image at pixel (x0, y0).
            let (x1, y1) = (x0 + 8.0, y0 + 8.0);
            let p = |x: f64, y: f64| Vertex::from_array([x / 32.0 - 1.0, 1.0 - y / 32.0, z, 1.0, u, 0.5]);
            vec![[p(x0, y0), p(x1, y0), p(x1, y1)], [p(x0, y0), p(x1, y1), p(x0, y1)]]
        };
        // Red quads on a grid; green ones shifted by (3, 5), in front of
        // the even cells and behind the odd ones, drawn after or before.
        let cells: Vec<(f64, f64, bool)> =
            (0..6).flat_map(|i| (0..6).map(move |j| (4.0 + 9.0 * i as f64, 2.0 + 9.0 * j as f64, (i + j) % 2 == 0))).collect();
        let red_z = |_: bool| 0.5;
        let green_z = |even: bool| if even { 0.2 } else { 0.8 };
        let red = |&(x, y, even): &(f64, f64, bool)| quad(x, y, red_z(even), 0.125);
        let green = |&(x, y, even): &(f64, f64, bool)| quad(x + 3.0, y + 5.0, green_z(even), 0.875);
        // Each cell's two quads one after the other, so their spans share
        // runs: red then green, or green then red.
        let pairs = |green_first: bool| -> Vec<Triangle> {
            cells.iter().flat_map(|c| if green_first { [green(c), red(c)] } else { [red(c), green(c)] }.concat()).collect()
        };
        let wrap = Wrap::both(WrapMode::Clamp);
        let scene = |tris: Vec<Triangle>| Scene::new("packed", 64, 64, wrap, [0.0, 0.0, 1.0, 1.0], tris).unwrap();
        let r = Renderer::new(1).unwrap();
        for mode in [FilterMode::Point, FilterMode::Trilinear, "aniso16".parse().unwrap()] {
            let opts = RenderOptions::with_mode(mode);
            let alone_red = r.render(&scene(cells.iter().flat_map(red).collect()), &tex, &opts).unwrap();
            let alone_green = r.render(&scene(cells.iter().flat_map(green).collect()), &tex, &opts).unwrap();
            let blue = [0, 0, 255, 255];
            for tris in [pairs(false), pairs(true)] {
                let both = r.render(&scene(tris), &tex, &opts).unwrap();
                for (y, x) in (0..64).flat_map(|y| (0..64).map(move |x| (y, x))) {
                    let (pr, pg) = (alone_red.pixel(x, y), alone_green.pixel(x, y));
                    // Green is in front exactly where its cell is even.
                    let cell = cells.iter().find(|&&(cx, cy, _)| {
                        let (gx, gy) = (cx + 3.0, cy + 5.0);
                        (x as f64) >= gx && (x as f64) < gx + 8.0 && (y as f64) >= gy && (y as f64) < gy + 8.0
                    });
                    let green_in_front = cell.is_some_and(|c| c.2);
                    let want = match (pr != blue, pg != blue) {
                        (true, true) => if green_in_front { pg } else { pr },
                        (true, false) => pr,
                        (false, true) => pg,
                        (false, false) => blue,
                    };
                    assert_eq!(both.pixel(x, y), want, "{mode} pixel ({x}, {y})");
                }
            }
        }
    }
}
