//! How 8-bit texels map to linear values: UNORM (k / 255) or sRGB.
//!
//! Texels are stored as the file's bytes; decoding happens per fetch through
//! a type chosen once per draw ([`TexelDecode`]), as GPUs decode sRGB in the
//! texture unit before filtering (GL 4.6 section 8.24).

use glam::Vec4;
use std::sync::LazyLock;

/// The colour encoding of a texture's stored bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ColorEncoding {
    /// Bytes are linear UNORM values, `k / 255`.
    #[default]
    Linear,
    /// Bytes are sRGB-encoded; RGB are decoded to linear before filtering,
    /// alpha stays linear.
    Srgb,
    /// Two UNORM16 channels per texel (R in the low half, G in the high
    /// half; B 0 and A 1 when decoded): height and du/dv maps at the 16 bits
    /// their files may have (`Texture::from_pair16`).
    Pair16,
}

/// sRGB EOTF (IEC 61966-2-1), in f64 for the reference path.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Inverse sRGB EOTF (IEC 61966-2-1).
pub fn linear_to_srgb(l: f64) -> f64 {
    if l <= 0.0031308 { l * 12.92 } else { 1.055 * l.powf(1.0 / 2.4) - 0.055 }
}

/// Quantises a value in [0, 1] to 8 bits: `floor(clamp(x, 0, 1) * 255 + 0.5)`
/// (docs/scene-format.md output rule; NaN maps to 0).
pub fn quantize_unorm8(x: f32) -> u8 {
    let c = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    (c * 255.0 + 0.5) as u8
}

static SRGB_LUT: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|k| srgb_to_linear(k as f64 / 255.0) as f32));

/// Packs RGBA bytes into one texel word (R in the low byte).
#[inline(always)]
pub fn pack_rgba8(c: [u8; 4]) -> u32 {
    u32::from_le_bytes(c)
}

/// Decodes a packed RGBA8 texel to linear RGBA. Implementations are chosen
/// once per draw so the texel loop has no branch on the encoding.
pub trait TexelDecode: Copy + Send + Sync {
    /// True when the stored bytes are already the linear values (UNORM), so
    /// the fixed-point fast path may filter them without decoding.
    const BYTES_ARE_LINEAR: bool = false;
    /// Which of the built-in decodes [`Self::decode`] is, so the vector
    /// paths decode many texels at once; [`TexelLayout::Other`] (the
    /// default) decodes one texel at a time through [`Self::decode`].
    const LAYOUT: TexelLayout = TexelLayout::Other;
    /// The linear value of one packed texel.
    fn decode(&self, texel: u32) -> Vec4;
}

/// The bits-to-value rule of a [`TexelDecode`], as its vector form needs it.
/// A layout other than `Other` is a promise that `decode` computes exactly
/// that rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TexelLayout {
    /// Four UNORM8 channels, R in the low byte: `byte as f32 * (1 / 255)`.
    Unorm8,
    /// sRGB bytes through the 256-entry table for RGB, UNORM8 alpha.
    Srgb8,
    /// Two UNORM16 channels: `(lo * (1 / 65535), hi * (1 / 65535), 0, 1)`.
    Unorm16Pair,
    /// Anything else: one texel at a time.
    Other,
}

/// The table [`SrgbDecode`] reads.
pub(crate) fn srgb_table() -> &'static [f32; 256] {
    &SRGB_LUT
}

/// UNORM decode: `k / 255` per channel.
#[derive(Debug, Clone, Copy, Default)]
pub struct UnormDecode;

impl TexelDecode for UnormDecode {
    const BYTES_ARE_LINEAR: bool = true;
    const LAYOUT: TexelLayout = TexelLayout::Unorm8;
    #[inline(always)]
    fn decode(&self, texel: u32) -> Vec4 {
        unorm_bytes_to_vec4(texel) * (1.0 / 255.0)
    }
}

/// sRGB decode through a 256-entry table for RGB; alpha is UNORM.
#[derive(Debug, Clone, Copy)]
pub struct SrgbDecode {
    lut: &'static [f32; 256],
}

impl Default for SrgbDecode {
    fn default() -> Self {
        Self { lut: &SRGB_LUT }
    }
}

impl TexelDecode for SrgbDecode {
    const LAYOUT: TexelLayout = TexelLayout::Srgb8;
    #[inline(always)]
    fn decode(&self, texel: u32) -> Vec4 {
        let [r, g, b, a] = texel.to_le_bytes();
        Vec4::new(
            self.lut[r as usize],
            self.lut[g as usize],
            self.lut[b as usize],
            a as f32 * (1.0 / 255.0),
        )
    }
}

/// Decode of [`ColorEncoding::Pair16`]: `(lo / 65535, hi / 65535, 0, 1)`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Pair16Decode;

impl TexelDecode for Pair16Decode {
    const LAYOUT: TexelLayout = TexelLayout::Unorm16Pair;
    #[inline(always)]
    fn decode(&self, texel: u32) -> Vec4 {
        Vec4::new((texel & 0xffff) as f32 * (1.0 / 65535.0), (texel >> 16) as f32 * (1.0 / 65535.0), 0.0, 1.0)
    }
}

/// Packs two UNORM16 channels into a [`ColorEncoding::Pair16`] texel.
#[inline(always)]
pub fn pack_pair16(c: [u16; 2]) -> u32 {
    c[0] as u32 | (c[1] as u32) << 16
}

/// The four bytes of a packed texel as floats 0..=255.
#[inline(always)]
fn unorm_bytes_to_vec4(texel: u32) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    {
        Vec4::from(crate::simd::sse2::bytes_to_f32(texel))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let [r, g, b, a] = texel.to_le_bytes();
        Vec4::new(r as f32, g as f32, b as f32, a as f32)
    }
}

/// Linear value of one channel byte under `encoding` (f64 reference path).
pub fn decode_channel_f64(encoding: ColorEncoding, channel: usize, byte: u8) -> f64 {
    let x = byte as f64 / 255.0;
    match encoding {
        ColorEncoding::Srgb if channel < 3 => srgb_to_linear(x),
        _ => x,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unorm_decode_maps_bytes_to_k_over_255() {
        let v = UnormDecode.decode(pack_rgba8([0, 51, 255, 128]));
        let want = Vec4::new(0.0, 0.2, 1.0, 128.0 / 255.0);
        assert!((v - want).abs().max_element() < 1e-7, "{v}");
        // Every byte survives decode + output quantisation unchanged.
        for k in 0..=255u8 {
            let x = UnormDecode.decode(pack_rgba8([k, k, k, k])).x;
            assert_eq!(quantize_unorm8(x), k);
        }
    }

    #[test]
    fn srgb_roundtrips_every_byte_and_keeps_alpha_linear() {
        for k in 0..=255u8 {
            let l = srgb_to_linear(k as f64 / 255.0);
            assert_eq!((linear_to_srgb(l) * 255.0).round() as u8, k);
        }
        let v = SrgbDecode::default().decode(pack_rgba8([255, 0, 188, 128]));
        assert!((v.z - 0.5029).abs() < 1e-3 && v.w == 128.0 / 255.0 && v.x == 1.0);
    }

    #[test]
    fn pair16_decode_reads_both_halves_at_sixteen_bits() {
        let v = Pair16Decode.decode(pack_pair16([65535, 257]));
        assert!((v - Vec4::new(1.0, 257.0 / 65535.0, 0.0, 1.0)).abs().max_element() < 1e-9, "{v}");
        assert!((Pair16Decode.decode(pack_pair16([1, 0])).x - 1.0 / 65535.0).abs() < 1e-12);
    }

    #[test]
    fn quantize_follows_the_output_rule() {
        assert_eq!(quantize_unorm8(0.5), 128);
        assert_eq!(quantize_unorm8(-1.0), 0);
        assert_eq!(quantize_unorm8(2.0), 255);
        assert_eq!(quantize_unorm8(f32::NAN), 0);
        assert_eq!(quantize_unorm8(127.49 / 255.0), 127);
    }
}
