//! A draw's anti-aliasing method, decided once: where its samples are,
//! what target its pieces are set up on, how its tiles are binned, and
//! how one tile is rendered and resolved.

use super::edge::{EdgeScratch, render_edge};
use super::multisample::{SampleScratch, Visibility, front_covering, render_compressed, render_samples};
use super::pattern::{STANDARD4, STANDARD8, accum_position, centre_shift, ordered_grid};
use super::resolve::SampleMemory;
use super::supersample::{Pass, PassScratch, render_passes, render_virtual, virtual_range};
use super::{AaMode, TileDraw};
use crate::framebuffer::{TileBuffers, TileGrid, TileRect, bin_ranges};
use crate::raster::{Piece, Target};
use crate::sampler::SampleKernel;
use crate::shade::ShadingGrid;
use std::sync::atomic::{AtomicUsize, Ordering};

/// How a draw anti-aliases.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Method {
    /// Every sample shaded: one pass per sample position.
    Passes(Vec<Pass>),
    /// Fractional `ssaa:F`: the virtual target's size and, per output tile
    /// column and row, the virtual pixels it reads.
    Virtual { size: [u32; 2], cols: Vec<(u32, u32)>, rows: Vec<(u32, u32)> },
    /// One shade per pixel per triangle at these sample positions.
    Samples { positions: Vec<[f64; 2]>, front_to_back: bool },
    /// The exact visible area.
    Edge,
}

impl Method {
    /// The method of `aa` on a `width x height` output tiled by `grid`;
    /// `None` for `none`.
    pub(crate) fn new(aa: AaMode, grid: &TileGrid) -> Option<Self> {
        let passes = |positions: Vec<[f64; 2]>, grid_of: &dyn Fn(usize) -> ShadingGrid| {
            let p = positions.iter().enumerate().map(|(k, &p)| Pass { shift: centre_shift(p), grid: grid_of(k) });
            Self::Passes(p.collect())
        };
        let ordered = |f: u32| {
            passes(ordered_grid(f), &|k| ShadingGrid::ordered(f, [k as u32 % f, k as u32 / f]))
        };
        Some(match aa {
            AaMode::None => return None,
            AaMode::Ssaa2x2 => ordered(2),
            AaMode::Ssaa4x4 => ordered(4),
            AaMode::Rgss4 => passes(STANDARD4.to_vec(), &|_| ShadingGrid { scale: 0.5, virtual_quads: None }),
            AaMode::Ssaa(f) => match AaMode::integer_factor(f) {
                Some(f) => ordered(f),
                None => {
                    let (w, h) = (grid.width(), grid.height());
                    let size = [virtual_size(f, w), virtual_size(f, h)];
                    let (cols, rows) = grid.ranges();
                    let map = |r: Vec<(u32, u32)>, n: u32, nv: u32| r.into_iter().map(|x| virtual_range(x, n, nv)).collect();
                    Self::Virtual { cols: map(cols, w, size[0]), rows: map(rows, h, size[1]), size }
                }
            },
            AaMode::Accum(n) => passes((0..n).map(accum_position).collect(), &|_| ShadingGrid::PIXELS),
            AaMode::Msaa4 => Self::Samples { positions: STANDARD4.to_vec(), front_to_back: false },
            AaMode::Msaa8 => Self::Samples { positions: STANDARD8.to_vec(), front_to_back: false },
            AaMode::Msaa16 => Self::Samples { positions: ordered_grid(4), front_to_back: false },
            AaMode::Mask16 => Self::Samples { positions: ordered_grid(4), front_to_back: true },
            AaMode::Edge => Self::Edge,
        })
    }

    /// The target the draw's pieces are set up on.
    pub(crate) fn target(&self, width: u32, height: u32) -> Target {
        match self {
            Self::Virtual { size, .. } => Target { width: size[0], height: size[1], touching: false },
            _ => Target { width, height, touching: true },
        }
    }

    /// Each tile's pieces.
    pub(crate) fn bins(&self, pieces: &[Piece], grid: &TileGrid) -> Vec<Vec<u32>> {
        match self {
            Self::Virtual { cols, rows, .. } => bin_ranges(pieces, cols, rows, |s, part| s.may_cover(part)),
            _ => grid.bin_touching(pieces),
        }
    }

    /// The number of passes over each tile (1 for the methods that shade
    /// once per pixel).
    pub(crate) fn passes(&self) -> usize {
        match self {
            Self::Passes(p) => p.len(),
            _ => 1,
        }
    }

    /// The virtual tile of output tile `t`.
    fn virtual_rect(&self, grid: &TileGrid, t: usize) -> Option<TileRect> {
        let Self::Virtual { cols, rows, .. } = self else { return None };
        let (c, r) = (t % grid.columns(), t / grid.columns());
        Some(TileRect { x0: cols[c].0, x1: cols[c].1, y0: rows[r].0, y1: rows[r].1 })
    }
}

/// `ssaa:F`'s virtual size of an axis of `n` pixels: the smallest integer
/// at least F n - 1e-6.
pub(crate) fn virtual_size(f: f64, n: u32) -> u32 {
    (f * f64::from(n) - 1e-6).ceil().max(1.0) as u32
}

/// `mask16`'s front-to-back key of each input triangle: the nearest
/// window depth of its clipped polygon (all its pieces).
pub(crate) fn front_to_back_keys(pieces: &[Piece]) -> Vec<f64> {
    let n = pieces.iter().map(|p| p.setup.source as usize + 1).max().unwrap_or(0);
    let mut keys = vec![f64::INFINITY; n];
    for p in pieces {
        let k = &mut keys[p.setup.source as usize];
        *k = k.min(p.setup.min_depth);
    }
    keys
}

/// What the tiles of a draw did, counted across workers.
#[derive(Debug, Default)]
pub(crate) struct TileCounts {
    /// Tiles that kept samples (or fragments).
    pub sample_tiles: AtomicUsize,
    /// Tiles resolved with one sample per pixel.
    pub compressed_tiles: AtomicUsize,
    /// `edge` pixels that fell back to `msaa16`.
    pub fallback_pixels: AtomicUsize,
    /// Sample storage.
    pub memory: SampleMemory,
}

/// The buffers a worker renders anti-aliased tiles in; kept by the
/// renderer between jobs and frames ([`BufferPool`]), so tiles do not
/// allocate or fault in fresh pages.
#[derive(Debug, Default)]
pub(crate) struct AaBuffers {
    pass: PassScratch,
    samples: SampleScratch,
    edge: EdgeScratch,
    tile: TileBuffers,
    order: Vec<u32>,
    /// The tile's resolved colours.
    pub out: Vec<u32>,
}

impl AaBuffers {
    fn sample_bytes(&self) -> usize {
        self.pass.sample_bytes() + self.samples.sample_bytes() + self.edge.sample_bytes()
    }
}

/// Idle [`AaBuffers`], taken by a worker job and given back when it ends.
pub(crate) type BufferPool = std::sync::Mutex<Vec<AaBuffers>>;

/// A worker's buffers for anti-aliased tiles while a job holds them,
/// reporting their size to the draw's [`SampleMemory`] as they grow, and
/// returning them to the pool when the job ends.
pub(crate) struct AaScratch<'a> {
    buffers: AaBuffers,
    counts: &'a TileCounts,
    pool: &'a BufferPool,
    held: usize,
}

impl<'a> AaScratch<'a> {
    /// Buffers from `pool` (or new ones) reporting to `counts`.
    pub(crate) fn new(counts: &'a TileCounts, pool: &'a BufferPool) -> Self {
        let buffers = pool.lock().ok().and_then(|mut p| p.pop()).unwrap_or_default();
        let mut s = Self { buffers, counts, pool, held: 0 };
        s.account();
        s
    }

    /// The last tile's resolved colours.
    pub(crate) fn out(&self) -> &[u32] {
        &self.buffers.out
    }

    fn account(&mut self) {
        let now = self.buffers.sample_bytes();
        self.counts.memory.resize(self.held, now);
        self.held = now;
    }
}

impl Drop for AaScratch<'_> {
    fn drop(&mut self) {
        self.counts.memory.resize(self.held, 0);
        if let Ok(mut p) = self.pool.lock() {
            p.push(std::mem::take(&mut self.buffers));
        }
    }
}

/// Everything a tile of an anti-aliased draw reads.
pub(crate) struct AaTiles<'a> {
    pub method: &'a Method,
    pub grid: TileGrid,
    pub bins: &'a [Vec<u32>],
    pub depth_tiles: &'a [bool],
    /// `mask16`'s keys per input triangle.
    pub keys: &'a [f64],
    pub output_size: [u32; 2],
}

impl AaTiles<'_> {
    /// Renders tile `t` into `scratch.out` (its resolved RGBA8 colours).
    pub(crate) fn render<K: SampleKernel>(&self, draw: &TileDraw<'_, K>, t: usize, scratch: &mut AaScratch<'_>) {
        let rect = self.grid.rect(t);
        let bin = &self.bins[t][..];
        let depth = self.depth_tiles[t];
        let n = (rect.width() * rect.height()) as usize;
        let b = &mut scratch.buffers;
        let mut out = std::mem::take(&mut b.out);
        out.clear();
        out.resize(n, 0);
        let counts = scratch.counts;
        let mut kept_samples = true;
        match self.method {
            Method::Passes(passes) => render_passes(draw, rect, bin, depth, passes, &mut b.pass, &mut out),
            Method::Virtual { .. } => {
                let vrect = self.method.virtual_rect(&self.grid, t).unwrap_or(rect);
                render_virtual(draw, rect, vrect, bin, depth, self.output_size, &mut b.pass, &mut out);
            }
            Method::Samples { positions, front_to_back } => {
                let rule = if *front_to_back { Visibility::FrontToBack } else { Visibility::Depth { buffer: depth } };
                let bin = self.ordered(draw.pieces, bin, *front_to_back, &mut b.order);
                match front_covering(draw.pieces, bin, rect, rule) {
                    Some(winner) => {
                        kept_samples = false;
                        render_compressed(draw, rect, winner, &mut b.tile, &mut out);
                    }
                    None => render_samples(draw, rect, bin, positions, rule, &mut b.samples, &mut out),
                }
            }
            Method::Edge => match front_covering(draw.pieces, bin, rect, Visibility::Depth { buffer: true }) {
                Some(winner) => {
                    kept_samples = false;
                    render_compressed(draw, rect, winner, &mut b.tile, &mut out);
                }
                None => {
                    let fallback = render_edge(draw, rect, bin, &mut b.edge, &mut out);
                    counts.fallback_pixels.fetch_add(fallback, Ordering::Relaxed);
                }
            },
        }
        let counter = if kept_samples { &counts.sample_tiles } else { &counts.compressed_tiles };
        counter.fetch_add(1, Ordering::Relaxed);
        b.out = out;
        scratch.account();
    }

    /// `bin` in drawing order, or front to back by `keys` (ties in
    /// drawing order) for `mask16`.
    fn ordered<'b>(&self, pieces: &[Piece], bin: &'b [u32], front_to_back: bool, order: &'b mut Vec<u32>) -> &'b [u32] {
        if !front_to_back {
            return bin;
        }
        order.clear();
        order.extend_from_slice(bin);
        order.sort_by(|&a, &b| {
            let key = |k: u32| self.keys.get(pieces[k as usize].setup.source as usize).copied().unwrap_or(f64::INFINITY);
            key(a).total_cmp(&key(b)).then(a.cmp(&b))
        });
        order
    }
}
