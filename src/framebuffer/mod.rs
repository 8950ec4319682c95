//! The framebuffer: tiles while rendering, one RGBA8 image after resolve.

mod image;
mod tile;

pub use image::{Image, save_rgba8_png};
pub use tile::{TILE_SIZE, TileBuffers, TileGrid, TileRect, bin_ranges};

use glam::Vec4;

/// How the renderer stores the resolved colour in the output image.
///
/// The default, [`OutputEncoding::Linear`], is what the scene format
/// requires (docs/scene-format.md: output stays linear, for comparison with
/// the truth and other renderers), whatever the texture's
/// [`ColorEncoding`](crate::ColorEncoding). With `ColorEncoding::Srgb`
/// textures that picture looks darker than the texture on a screen;
/// [`OutputEncoding::Srgb`] encodes it for display, as GL_FRAMEBUFFER_SRGB
/// does on resolve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum OutputEncoding {
    /// Linear values, `q = floor(clamp(x, 0, 1) * 255 + 0.5)` (the default).
    #[default]
    Linear,
    /// sRGB-encoded values (IEC 61966-2-1) in R, G and B; alpha stays
    /// linear. Each pixel's filtered linear colour (the f32 filter, before
    /// any rounding) is encoded and then rounded once,
    /// `floor(linear_to_srgb(x) * 255 + 0.5)`, so an sRGB texel decoded
    /// (`ColorEncoding::Srgb`) and shown at one texel per pixel comes back
    /// within one step, dark ones included (rounding to 8-bit linear first
    /// would leave 8 levels below sRGB 48). This takes the f32 filters,
    /// not the fixed-point fast path: an opt-in for pictures, not for the
    /// judged linear output.
    Srgb,
}

/// The exact table of [`OutputEncoding::Srgb`]: byte q (linear q / 255) to
/// its sRGB-encoded byte.
pub fn linear_to_srgb8_table() -> [u8; 256] {
    std::array::from_fn(|q| crate::texture::quantize_unorm8(crate::texture::linear_to_srgb(q as f64 / 255.0) as f32))
}

/// Encodes an image's R, G and B bytes from linear to sRGB in place (alpha
/// unchanged), as [`OutputEncoding::Srgb`] says.
pub fn encode_srgb_in_place(image: &mut Image) {
    let table = linear_to_srgb8_table();
    for px in image.as_bytes_mut().chunks_exact_mut(4) {
        for c in &mut px[..3] {
            *c = table[usize::from(*c)];
        }
    }
}

/// Packs linear RGBA to RGBA8 with docs/scene-format.md's rule
/// `q = floor(clamp(x, 0, 1) * 255 + 0.5)`; NaN becomes 0.
#[inline(always)]
pub fn pack_unorm8(c: Vec4) -> u32 {
    // Vec4::max keeps the second operand when the first is NaN (maxps).
    let s = c.max(Vec4::ZERO).min(Vec4::ONE) * 255.0 + Vec4::splat(0.5);
    #[cfg(target_arch = "x86_64")]
    {
        crate::simd::sse2::truncate_to_rgba8(s.into())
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
    fn srgb_output_table_is_the_exact_encoding_and_keeps_alpha() {
        let t = linear_to_srgb8_table();
        assert_eq!((t[0], t[255]), (0, 255));
        // 0.5 linear is 0.7354 sRGB: 187.5 -> q 128 (0.50196) encodes to 188.
        assert_eq!(t[128], 188);
        assert!(t.windows(2).all(|w| w[0] <= w[1]), "monotonic");
        let mut img = Image::filled(2, 1, [128, 0, 255, 128]);
        encode_srgb_in_place(&mut img);
        assert_eq!(img.pixel(1, 0), [188, 0, 255, 128]);
    }

    #[test]
    fn pack_matches_the_scalar_output_rule() {
        for k in 0..=1020 {
            let x = k as f32 / 1020.0 * 1.2 - 0.1;
            let p = pack_unorm8(Vec4::new(x, 1.0 - x, 0.5, f32::NAN)).to_le_bytes();
            assert_eq!(p, [quantize_unorm8(x), quantize_unorm8(1.0 - x), 128, 0]);
        }
    }
}
