//! What a render needs, decided once from the scene and the options, so a
//! render does only the work its scene asks for: no mip chain for level-0
//! filters, no derivatives where no LOD is computed, and a depth buffer
//! only in tiles where two input triangles can overlap.

use crate::framebuffer::TileGrid;
use crate::raster::Piece;
use crate::render::RenderOptions;

/// The stages and buffers one render uses.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RenderPlan {
    /// The filter reads levels beyond 0: the mip chain must exist.
    pub needs_mips: bool,
    /// The filter computes a LOD: the rasterizer computes derivatives.
    pub needs_derivatives: bool,
    /// Per tile: true when pieces of two different input triangles touch
    /// it, so visibility depends on depth. A tile with one triangle's
    /// pieces only (they never overlap: a clipped polygon is convex and the
    /// fill rule counts each sample once) tests depth against the clear
    /// value 1.0 without a buffer.
    pub depth_tiles: Vec<bool>,
}

impl RenderPlan {
    /// What the filter mode needs, before any geometry is known.
    pub fn for_options(opts: &RenderOptions) -> Self {
        Self {
            needs_mips: opts.mode.uses_mips(),
            needs_derivatives: opts.mode.uses_derivatives(),
            depth_tiles: Vec::new(),
        }
    }

    /// The full plan once the pieces are binned.
    pub fn new(opts: &RenderOptions, pieces: &[Piece], bins: &[Vec<u32>], grid: &TileGrid) -> Self {
        debug_assert_eq!(bins.len(), grid.count());
        let depth_tiles = bins
            .iter()
            .map(|bin| {
                let mut sources = bin.iter().map(|&k| pieces[k as usize].setup.source);
                match sources.next() {
                    Some(first) => sources.any(|s| s != first),
                    None => false,
                }
            })
            .collect();
        Self { depth_tiles, ..Self::for_options(opts) }
    }

    /// Number of tiles that carry a depth buffer.
    pub fn depth_tile_count(&self) -> usize {
        self.depth_tiles.iter().filter(|&&d| d).count()
    }
}
