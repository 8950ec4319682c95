//! The tiled framebuffer: 64x64 tiles, each with its own colour (and, when
//! the plan asks, depth) store, rendered independently and in any order.

use crate::raster::Piece;

/// Tile side in pixels (llvmpipe's TILE_SIZE is 64 too): a tile's colour
/// and depth (32 KiB) stay in L2 while it is shaded.
pub const TILE_SIZE: u32 = 64;

/// A tile's pixel rectangle `[x0, x1) x [y0, y1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TileRect {
    /// Left column.
    pub x0: u32,
    /// Top row.
    pub y0: u32,
    /// One past the right column.
    pub x1: u32,
    /// One past the bottom row.
    pub y1: u32,
}

impl TileRect {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }
}

/// The grid of tiles over a target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TileGrid {
    width: u32,
    height: u32,
    cols: u32,
    rows: u32,
}

impl TileGrid {
    /// The grid over a `width x height` target.
    pub fn new(width: u32, height: u32) -> Self {
        Self { width, height, cols: width.div_ceil(TILE_SIZE), rows: height.div_ceil(TILE_SIZE) }
    }

    /// Number of tile columns.
    pub fn columns(&self) -> usize {
        self.cols as usize
    }

    /// The target's width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Number of tiles.
    pub fn count(&self) -> usize {
        self.cols as usize * self.rows as usize
    }

    /// The rectangle of tile `t` (row-major order).
    pub fn rect(&self, t: usize) -> TileRect {
        let (c, r) = ((t % self.cols as usize) as u32, (t / self.cols as usize) as u32);
        let (x0, y0) = (c * TILE_SIZE, r * TILE_SIZE);
        TileRect { x0, y0, x1: (x0 + TILE_SIZE).min(self.width), y1: (y0 + TILE_SIZE).min(self.height) }
    }

    /// For each tile, the pieces whose bounding box overlaps it and that
    /// may cover one of its pixels ([`TriangleSetup::may_cover`] of the
    /// box's part in the tile), in drawing order (so every tile applies
    /// the depth test in the same order). A long sliver's box spans many
    /// tiles it never enters (the peers' floor walked ten rows per row it
    /// drew); those are left out.
    ///
    /// [`TriangleSetup::may_cover`]: crate::raster::TriangleSetup::may_cover
    pub fn bin(&self, pieces: &[Piece]) -> Vec<Vec<u32>> {
        let mut bins = vec![Vec::new(); self.count()];
        for (k, p) in pieces.iter().enumerate() {
            let [x0, y0, x1, y1] = p.setup.bbox;
            for r in y0 / TILE_SIZE..=(y1 - 1) / TILE_SIZE {
                for c in x0 / TILE_SIZE..=(x1 - 1) / TILE_SIZE {
                    let (tx, ty) = (c * TILE_SIZE, r * TILE_SIZE);
                    let part = [x0.max(tx), y0.max(ty), x1.min(tx + TILE_SIZE), y1.min(ty + TILE_SIZE)];
                    if p.setup.may_cover(part) {
                        bins[(r * self.cols + c) as usize].push(k as u32);
                    }
                }
            }
        }
        bins
    }
}

/// The colour and optional depth store of one tile, row-major within it.
#[derive(Debug, Clone, Default)]
pub struct TileBuffers {
    /// The rectangle.
    pub rect: TileRect,
    /// Packed RGBA8 colours.
    pub color: Vec<u32>,
    /// Window depths, present only when the plan needs a depth test here.
    pub depth: Option<Vec<f32>>,
}

impl TileBuffers {
    /// Clears the buffers for `rect` to `clear` (and depth 1.0 when
    /// `with_depth`), keeping their allocations: a worker reuses one set
    /// for every tile it shades.
    pub fn reset(&mut self, rect: TileRect, clear: u32, with_depth: bool) {
        let n = (rect.width() * rect.height()) as usize;
        self.rect = rect;
        self.color.clear();
        self.color.resize(n, clear);
        if with_depth {
            let d = self.depth.get_or_insert_with(Vec::new);
            d.clear();
            d.resize(n, 1.0);
        } else {
            self.depth = None;
        }
    }

    /// Copies the colours into the tile's rows of the image (RGBA8, one
    /// slice per tile row, each exactly the tile's width).
    pub fn copy_to_rows(&self, rows: &mut [&mut [u8]]) {
        let w = self.rect.width() as usize;
        for (dst, src) in rows.iter_mut().zip(self.color.chunks_exact(w.max(1))) {
            for (d, &c) in dst.chunks_exact_mut(4).zip(src) {
                d.copy_from_slice(&c.to_le_bytes());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_covers_the_target_with_clipped_edge_tiles() {
        let g = TileGrid::new(130, 64);
        assert_eq!(g.count(), 3);
        assert_eq!(g.rect(2), TileRect { x0: 128, y0: 0, x1: 130, y1: 64 });
    }
}
