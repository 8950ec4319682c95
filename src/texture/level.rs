//! One mip level: packed RGBA8 texels in row-major order, row 0 = file row 0.

use super::size::TextureSize;
use crate::sampler::AxisSize;

/// One level of a texture: `width * height` packed RGBA8 texels (R in the
/// low byte), row-major, row 0 the first row of the image file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Level {
    size: TextureSize,
    texels: Vec<u32>,
    axes: [AxisSize; 2],
}

impl Level {
    /// A level from packed texels; `texels.len()` must equal the size's count.
    pub(crate) fn new(size: TextureSize, texels: Vec<u32>) -> Self {
        debug_assert_eq!(texels.len(), size.texel_count());
        let axes = [AxisSize::new(size.width()), AxisSize::new(size.height())];
        Self { size, texels, axes }
    }

    /// Wrapping data for the columns (x) and rows (y).
    #[inline(always)]
    pub fn axes(&self) -> &[AxisSize; 2] {
        &self.axes
    }

    /// The level's size.
    pub fn size(&self) -> TextureSize {
        self.size
    }

    /// Width in texels.
    #[inline(always)]
    pub fn width(&self) -> u32 {
        self.size.width()
    }

    /// Height in texels.
    #[inline(always)]
    pub fn height(&self) -> u32 {
        self.size.height()
    }

    /// The packed texels, row-major.
    pub fn texels(&self) -> &[u32] {
        &self.texels
    }

    /// The packed texel at row-major index `i = y * width + x`, for indices
    /// produced by wrapping (always in range: the wrap traits are sealed and
    /// each returns `x < width`, `y < height`).
    #[inline(always)]
    pub(crate) fn texel_at(&self, i: u32) -> u32 {
        debug_assert!((i as usize) < self.texels.len());
        // SAFETY: every caller builds `i` from `WrapAxis::wrap` results,
        // which are `< width` and `< height` for every input (sealed trait,
        // proven in wrap.rs tests), so `i < width * height = len`.
        unsafe { *self.texels.get_unchecked(i as usize) }
    }

    /// The packed texel at column `x`, row `y`. Callers pass wrapped indices;
    /// an index outside the level is clamped rather than panicking.
    #[inline(always)]
    pub fn texel(&self, x: u32, y: u32) -> u32 {
        let i = y as usize * self.width() as usize + x as usize;
        // Wrapped indices are always in range; the fallback keeps the
        // sampler total if a caller breaks that promise.
        match self.texels.get(i) {
            Some(&t) => t,
            None => self.texels.last().copied().unwrap_or(0),
        }
    }
}
