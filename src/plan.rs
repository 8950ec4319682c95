//! What a render needs, decided once from the scene and the options, so a
//! render does only the work its scene asks for: no mip chain for level-0
//! filters, no derivatives where no LOD is computed, and a depth buffer
//! only in tiles where two input triangles can overlap.

use crate::framebuffer::TileGrid;
use crate::raster::Piece;
use crate::render::RenderOptions;

/// The largest bin tested pair by pair for overlapping pieces (at most
/// 2016 pairs, each a box test and, when the boxes meet, six edge lines).
pub const MAX_PAIRWISE: usize = 64;

/// The stages and buffers one render uses.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RenderPlan {
    /// The filter reads levels beyond 0: the mip chain must exist.
    pub needs_mips: bool,
    /// The filter computes a LOD: the rasterizer computes derivatives.
    pub needs_derivatives: bool,
    /// Per tile: true when pieces of two different input triangles that
    /// can cover a common pixel centre touch it, so visibility depends on
    /// depth. A tile whose pieces are pairwise apart (pieces of one triangle
    /// always are: a clipped polygon is convex and the fill rule counts each
    /// sample once; others by [`TriangleSetup::apart_from`]) covers each
    /// centre at most once and tests depth against the clear value 1.0
    /// without a buffer.
    ///
    /// [`TriangleSetup::apart_from`]: crate::raster::TriangleSetup::apart_from
    pub depth_tiles: Vec<bool>,
    /// The options' anti-aliasing method, by name.
    pub aa: String,
    /// The tiles' side in pixels.
    pub tile_size: u32,
    /// What the anti-aliasing did, once the frame is rendered (`None`
    /// for `none`).
    pub aa_tiles: Option<AaPlan>,
}

/// What an anti-aliased frame's tiles did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AaPlan {
    /// Passes over each tile (supersampling: one per sample).
    pub passes: usize,
    /// Tiles that kept sample (or fragment) storage.
    pub sample_tiles: usize,
    /// Tiles that no edge crosses, resolved with one sample per pixel.
    pub compressed_tiles: usize,
    /// `edge` pixels that fell back to `msaa16` (more triangles than the
    /// exact clipping takes).
    pub fallback_pixels: usize,
    /// A fractional supersampling's virtual size.
    pub virtual_size: Option<[u32; 2]>,
}

impl RenderPlan {
    /// What the filter mode needs, before any geometry is known.
    pub fn for_options(opts: &RenderOptions) -> Self {
        Self {
            needs_mips: opts.mode.uses_mips(),
            needs_derivatives: opts.mode.uses_derivatives(),
            depth_tiles: Vec::new(),
            aa: opts.aa.to_string(),
            tile_size: opts.tile_size,
            aa_tiles: None,
        }
    }

    /// The full plan once the pieces are binned.
    pub fn new(opts: &RenderOptions, pieces: &[Piece], bins: &[Vec<u32>], grid: &TileGrid) -> Self {
        debug_assert_eq!(bins.len(), grid.count());
        let depth_tiles = bins.iter().map(|bin| Self::may_overlap(pieces, bin)).collect();
        Self::with_depth_tiles(opts, depth_tiles)
    }

    /// The plan with `depth_tiles[t]` = [`Self::may_overlap`] of bin `t`
    /// (computed by the caller, for example in parallel).
    pub fn with_depth_tiles(opts: &RenderOptions, depth_tiles: Vec<bool>) -> Self {
        Self { depth_tiles, ..Self::for_options(opts) }
    }

    /// Whether two pieces of `bin` from different input triangles can cover
    /// one pixel centre. Bins of more than [`MAX_PAIRWISE`] pieces from
    /// more than one triangle are assumed to (the pairwise test grows as
    /// the square of the bin).
    pub fn may_overlap(pieces: &[Piece], bin: &[u32]) -> bool {
        let setup = |k: &u32| &pieces[*k as usize].setup;
        let Some(first) = bin.first().map(|k| setup(k).source) else { return false };
        if bin.iter().all(|k| setup(k).source == first) {
            return false;
        }
        if bin.len() > MAX_PAIRWISE {
            return true;
        }
        bin.iter().enumerate().any(|(i, a)| {
            bin[i + 1..].iter().any(|b| {
                let (a, b) = (setup(a), setup(b));
                a.source != b.source && !a.apart_from(b)
            })
        })
    }

    /// Records what the anti-aliased tiles did.
    pub fn record_aa(&mut self, aa: AaPlan) {
        self.aa_tiles = Some(aa);
    }

    /// The plan as lines for a reader (`render --explain`): each decision
    /// and why.
    pub fn explain(&self) -> Vec<String> {
        let tiles = self.depth_tiles.len();
        let mut lines = vec![
            if self.needs_mips {
                "mips: built (the filter reads levels beyond 0)".to_string()
            } else {
                "mips: left out (the filter reads level 0 only)".to_string()
            },
            if self.needs_derivatives {
                "derivatives: computed (the filter takes a LOD)".to_string()
            } else {
                "derivatives: left out (the filter takes no LOD)".to_string()
            },
            format!(
                "depth: {} of {tiles} tiles of {}x{} keep a depth buffer (only where two triangles can cover a common point)",
                self.depth_tile_count(),
                self.tile_size,
                self.tile_size
            ),
        ];
        match &self.aa_tiles {
            None => lines.push(format!("aa: {} (one sample per pixel, no sample storage)", self.aa)),
            Some(a) => {
                lines.push(format!("aa: {}, {} pass(es) per tile", self.aa, a.passes));
                if let Some([w, h]) = a.virtual_size {
                    lines.push(format!("aa: virtual target {w}x{h}, each output pixel the area-weighted mean of the virtual pixels it overlaps"));
                }
                lines.push(format!(
                    "samples: {} tiles kept samples, {} tiles had no edge and resolved with one sample per pixel",
                    a.sample_tiles, a.compressed_tiles
                ));
                if a.fallback_pixels > 0 {
                    lines.push(format!("edge: {} pixels touched by more than 16 triangles fell back to msaa16", a.fallback_pixels));
                }
            }
        }
        lines
    }

    /// Number of tiles that carry a depth buffer.
    pub fn depth_tile_count(&self) -> usize {
        self.depth_tiles.iter().filter(|&&d| d).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scene, Triangle, Vertex};
    use crate::{FilterMode, Wrap, WrapMode};

    fn plan_of(triangles: Vec<Triangle>) -> RenderPlan {
        let scene = Scene::new("t", 128, 128, Wrap::both(WrapMode::Repeat), [0.0; 4], triangles).unwrap();
        let opts = RenderOptions::with_mode(FilterMode::Point);
        let grid = TileGrid::new(128, 128);
        let pieces = crate::raster::prepare(&scene, opts.interp, opts.granularity);
        let bins = grid.bin(&pieces);
        RenderPlan::new(&opts, &pieces, &bins, &grid)
    }

    fn tri(p: [[f64; 2]; 3], z: f64) -> Triangle {
        p.map(|[x, y]| Vertex { clip: [x, y, z, 1.0], uv: [x, y] })
    }

    #[test]
    fn a_quad_of_two_triangles_needs_no_depth_buffer() {
        let (a, b, c, d) = ([-0.9, -0.9], [0.9, -0.9], [0.9, 0.9], [-0.9, 0.9]);
        let plan = plan_of(vec![tri([a, b, c], 0.0), tri([a, c, d], 0.0)]);
        assert_eq!(plan.depth_tile_count(), 0);
    }

    #[test]
    fn overlapping_triangles_get_a_depth_buffer_where_they_overlap() {
        let (a, b, c) = ([-0.9, -0.9], [0.9, -0.9], [-0.9, 0.9]);
        let plan = plan_of(vec![tri([a, b, c], 0.0), tri([a, b, c], 0.5)]);
        // Each of the 2x2 tiles the triangle reaches holds both copies.
        assert!(plan.depth_tile_count() >= 3, "{plan:?}");
        let apart = plan_of(vec![tri([a, b, c], 0.0), tri([[0.91, 0.91], [0.95, 0.91], [0.95, 0.95]], 0.5)]);
        assert_eq!(apart.depth_tile_count(), 0);
    }
}
