//! Validated texture and level sizes.

use crate::error::{Error, Result};

/// The largest texture side accepted (GL's MAX_TEXTURE_SIZE on current GPUs).
pub const MAX_TEXTURE_SIDE: u32 = 16384;

/// A texture size with both sides in `1..=MAX_TEXTURE_SIDE`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TextureSize {
    width: u32,
    height: u32,
}

impl TextureSize {
    /// Validates a size; zero or larger than [`MAX_TEXTURE_SIDE`] is an error.
    pub fn new(width: u32, height: u32) -> Result<Self> {
        for (name, side) in [("width", width), ("height", height)] {
            if side == 0 || side > MAX_TEXTURE_SIDE {
                return Err(Error::InvalidTexture(format!(
                    "{name} {side} is outside 1..={MAX_TEXTURE_SIDE}"
                )));
            }
        }
        Ok(Self { width, height })
    }

    /// Width in texels.
    pub fn width(self) -> u32 {
        self.width
    }

    /// Height in texels.
    pub fn height(self) -> u32 {
        self.height
    }

    /// Number of texels.
    pub fn texel_count(self) -> usize {
        self.width as usize * self.height as usize
    }

    /// The size of mip level `level`: `max(1, floor(side / 2^level))` per
    /// side (GL 4.6 section 8.14.3, equation 8.11).
    pub fn level_size(self, level: u32) -> Self {
        let shrink = |side: u32| (side.checked_shr(level).unwrap_or(0)).max(1);
        Self { width: shrink(self.width), height: shrink(self.height) }
    }

    /// Levels in the full chain down to 1x1: `floor(log2(max side)) + 1`.
    pub fn level_count(self) -> u32 {
        32 - self.width.max(self.height).leading_zeros()
    }

    /// True when both sides are powers of two.
    pub fn is_power_of_two(self) -> bool {
        self.width.is_power_of_two() && self.height.is_power_of_two()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_zero_and_oversized_sides() {
        assert!(TextureSize::new(0, 4).is_err());
        assert!(TextureSize::new(4, MAX_TEXTURE_SIDE + 1).is_err());
        assert!(TextureSize::new(MAX_TEXTURE_SIDE, 1).is_ok());
    }

    #[test]
    fn npot_levels_floor_and_stop_at_one() {
        let s = TextureSize::new(300, 200).unwrap();
        assert_eq!(s.level_count(), 9);
        let l3 = s.level_size(3);
        assert_eq!((l3.width(), l3.height()), (37, 25));
        let last = s.level_size(8);
        assert_eq!((last.width(), last.height()), (1, 1));
        assert_eq!(s.level_size(40).width(), 1);
    }
}
