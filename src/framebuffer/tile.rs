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

/// A tile column's or row's pixels `[start, end)`.
pub type PixelRange = (u32, u32);

/// The grid of tiles over a target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TileGrid {
    width: u32,
    height: u32,
    tile: u32,
    cols: u32,
    rows: u32,
}

impl TileGrid {
    /// The grid of [`TILE_SIZE`] tiles over a `width x height` target.
    pub fn new(width: u32, height: u32) -> Self {
        Self::with_tile_size(width, height, TILE_SIZE)
    }

    /// The grid of `tile x tile` tiles (`tile >= 1`) over a target.
    pub fn with_tile_size(width: u32, height: u32, tile: u32) -> Self {
        let tile = tile.max(1);
        Self { width, height, tile, cols: width.div_ceil(tile), rows: height.div_ceil(tile) }
    }

    /// The tiles' side in pixels.
    pub fn tile_size(&self) -> u32 {
        self.tile
    }

    /// The target's height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Each tile column's `[x0, x1)` and each tile row's `[y0, y1)`.
    pub fn ranges(&self) -> (Vec<PixelRange>, Vec<PixelRange>) {
        let axis = |n: u32, len: u32| (0..n).map(|k| (k * self.tile, ((k + 1) * self.tile).min(len))).collect();
        (axis(self.cols, self.width), axis(self.rows, self.height))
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
        let (x0, y0) = (c * self.tile, r * self.tile);
        TileRect { x0, y0, x1: (x0 + self.tile).min(self.width), y1: (y0 + self.tile).min(self.height) }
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
        let (cols, rows) = self.ranges();
        bin_ranges(pieces, &cols, &rows, |s, part| s.may_cover(part))
    }

    /// [`Self::bin`] for pieces that may cover a sample anywhere in a
    /// pixel (anti-aliasing): tested against the tile's pixel squares, not
    /// only their centres ([`TriangleSetup::may_touch`]).
    ///
    /// [`TriangleSetup::may_touch`]: crate::raster::TriangleSetup::may_touch
    pub fn bin_touching(&self, pieces: &[Piece]) -> Vec<Vec<u32>> {
        let (cols, rows) = self.ranges();
        bin_ranges(pieces, &cols, &rows, |s, part| s.may_touch(part))
    }
}

/// Bins of the tiles whose pixel ranges (in the pieces' coordinates) are
/// `cols[c]` x `rows[r]`, each sorted and non-decreasing (they may
/// overlap, as the virtual tiles of a fractional supersampling do): for
/// tile `r * cols.len() + c`, the pieces whose box meets its rectangle and
/// for which `covers(setup, part)` of the box's part in it, in drawing
/// order.
pub fn bin_ranges(
    pieces: &[Piece],
    cols: &[(u32, u32)],
    rows: &[(u32, u32)],
    covers: impl Fn(&crate::raster::TriangleSetup, [u32; 4]) -> bool,
) -> Vec<Vec<u32>> {
    let mut bins = vec![Vec::new(); cols.len() * rows.len()];
    for (k, p) in pieces.iter().enumerate() {
        let [x0, y0, x1, y1] = p.setup.bbox;
        let c0 = cols.partition_point(|r| r.1 <= x0);
        let r0 = rows.partition_point(|r| r.1 <= y0);
        for (r, &(ty0, ty1)) in rows.iter().enumerate().skip(r0).take_while(|(_, r)| r.0 < y1) {
            for (c, &(tx0, tx1)) in cols.iter().enumerate().skip(c0).take_while(|(_, c)| c.0 < x1) {
                let part = [x0.max(tx0), y0.max(ty0), x1.min(tx1), y1.min(ty1)];
                if part[0] < part[2] && part[1] < part[3] && covers(&p.setup, part) {
                    bins[r * cols.len() + c].push(k as u32);
                }
            }
        }
    }
    bins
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
