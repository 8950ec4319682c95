//! The reference texel store: linear RGBA in f32.

use super::mip::box_resample;
use super::size::TextureSize;
use glam::Vec4;

/// A linear RGBA f32 image, row-major, row 0 first: the texel store of the
/// f64 reference path (values are widened to f64 when filtered).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearImage {
    size: TextureSize,
    texels: Vec<Vec4>,
}

impl LinearImage {
    /// An image from its texels (`size.texel_count()` of them).
    pub(crate) fn from_texels(size: TextureSize, texels: Vec<Vec4>) -> Self {
        debug_assert_eq!(texels.len(), size.texel_count());
        Self { size, texels }
    }

    /// The image size.
    pub fn size(&self) -> TextureSize {
        self.size
    }

    /// The texel at column `x`, row `y` (indices clamped into the image).
    pub fn texel(&self, x: u32, y: u32) -> Vec4 {
        let x = x.min(self.size.width() - 1) as usize;
        let y = y.min(self.size.height() - 1) as usize;
        self.texels[y * self.size.width() as usize + x]
    }

    /// All texels, row-major.
    pub fn texels(&self) -> &[Vec4] {
        &self.texels
    }

    /// The unquantised mip chain of this image (level 0 first), with the
    /// same box filter as [`super::Texture::build_mips`].
    pub fn mip_chain(&self) -> Vec<LinearImage> {
        let mut chain = vec![self.clone()];
        for l in 1..self.size.level_count() {
            let prev = &chain[chain.len() - 1];
            let next_size = self.size.level_size(l);
            let w = prev.size.width() as usize;
            let next = box_resample(
                (prev.size.width(), prev.size.height()),
                (next_size.width(), next_size.height()),
                |y, row| row.copy_from_slice(&prev.texels[y as usize * w..(y as usize + 1) * w]),
            );
            chain.push(LinearImage::from_texels(next_size, next));
        }
        chain
    }
}
