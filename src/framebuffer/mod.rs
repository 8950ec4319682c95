//! The framebuffer: tiles while rendering, one RGBA8 image after resolve.

mod image;
mod tile;

pub use image::{Image, save_rgba8_png};
pub use tile::{TILE_SIZE, TileBuffers, TileGrid, TileRect};

use glam::Vec4;

/// Packs linear RGBA to RGBA8 with SCENES.md's rule
/// `q = floor(clamp(x, 0, 1) * 255 + 0.5)`; NaN becomes 0.
#[inline(always)]
pub fn pack_unorm8(c: Vec4) -> u32 {
    // Vec4::max keeps the second operand when the first is NaN (maxps).
    let s = c.max(Vec4::ZERO).min(Vec4::ONE) * 255.0 + Vec4::splat(0.5);
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of the x86_64 baseline; value ops only.
        unsafe {
            let i = _mm_cvttps_epi32(s.into());
            let p16 = _mm_packs_epi32(i, i);
            _mm_cvtsi128_si32(_mm_packus_epi16(p16, p16)) as u32
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        u32::from_le_bytes([s.x as u8, s.y as u8, s.z as u8, s.w as u8])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::quantize_unorm8;

    #[test]
    fn pack_matches_the_scalar_output_rule() {
        for k in 0..=1020 {
            let x = k as f32 / 1020.0 * 1.2 - 0.1;
            let p = pack_unorm8(Vec4::new(x, 1.0 - x, 0.5, f32::NAN)).to_le_bytes();
            assert_eq!(p, [quantize_unorm8(x), quantize_unorm8(1.0 - x), 128, 0]);
        }
    }
}
