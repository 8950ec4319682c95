//! Height and du/dv maps: textures of 16-bit values with the decode
//! docs/scene-format.md pins for them.

use crate::error::{Error, Result};
use crate::texture::{ColorEncoding, LinearImage, Texture};
use glam::Vec4;
use image::{DynamicImage, ImageReader, Limits};
use std::path::Path;
use std::time::Duration;

/// A height map: h in [0, 1], the first channel of the image (gray: its
/// value; RGB: red), kept at 16 bits.
#[derive(Debug, Clone)]
pub struct HeightMap {
    texture: Texture,
}

impl HeightMap {
    /// Heights as UNORM16 values (`width * height`, row 0 first).
    pub fn from_unorm16(width: u32, height: u32, h: &[u16]) -> Result<Self> {
        let pairs: Vec<[u16; 2]> = h.iter().map(|&x| [x, 0]).collect();
        Ok(Self { texture: Texture::from_pair16(width, height, &pairs)? })
    }

    /// Heights as UNORM8 values (exactly `q / 255`).
    pub fn from_unorm8(width: u32, height: u32, h: &[u8]) -> Result<Self> {
        let wide: Vec<u16> = h.iter().map(|&x| x as u16 * 257).collect();
        Self::from_unorm16(width, height, &wide)
    }

    /// The texture (h in its first channel).
    pub fn texture(&self) -> &Texture {
        &self.texture
    }

    /// Builds the mip chain; returns the time it took.
    pub fn build_mips(&mut self) -> Duration {
        self.texture.build_mips()
    }
}

/// A du/dv map: signed du and dv from the first two channels, `d = (q -
/// 2^(b-1)) / (2^(b-1) - 1)` for a stored integer `q` of `b` bits with `q
/// = 0` read as 1, and L (UNORM) from the third. The stored values are
/// UNORM of q (8-bit maps as UNORM8, 16-bit maps as UNORM16), so filtering
/// the stored values and then mapping them is filtering the signed values
/// (the map is affine and the filters' weights sum to one), and the mip
/// chain is the box average of the signed values (rounded to the map's
/// bits, as a GPU's chain of the same texture is).
#[derive(Debug, Clone)]
pub struct DudvMap {
    signed: Texture,
    luminance: LuminanceStore,
    bits: u32,
}

/// Where a [`DudvMap`] keeps its luminance.
#[derive(Debug, Clone)]
enum LuminanceStore {
    None,
    /// The third channel of the du/dv texture.
    Third,
    /// A texture of its own (L in its first channel).
    Own(Texture),
}

/// Where a [`DudvMap`] keeps L ([`DudvMap::luminance`]).
#[derive(Debug, Clone, Copy)]
pub enum Luminance<'a> {
    /// The third channel of [`DudvMap::texture`]: 8-bit maps hold du, dv
    /// and L in one RGBA8 texel, so one lookup filters all three.
    Third,
    /// A texture of its own, L in its first channel: 16-bit maps, whose
    /// three 16-bit channels do not fit one texel.
    Own(&'a Texture),
}

impl DudvMap {
    /// A map from `(q_du, q_dv, q_l)` integers of `bits` (8 or 16) bits per
    /// texel; `with_luminance` keeps the third channel (sampled only when
    /// the material scales by it).
    pub fn from_channels(width: u32, height: u32, bits: u32, texels: &[[u16; 3]], with_luminance: bool) -> Result<Self> {
        let max = match bits {
            8 | 16 => (1u32 << bits) - 1,
            _ => return Err(Error::InvalidTexture(format!("du/dv maps have 8 or 16 bits, not {bits}"))),
        };
        if let Some(q) = texels.iter().flatten().find(|&&q| q as u32 > max) {
            return Err(Error::InvalidTexture(format!("du/dv value {q} does not fit {bits} bits")));
        }
        if bits == 8 {
            let l = |t: &[u16; 3]| if with_luminance { t[2] as u8 } else { 0 };
            let bytes: Vec<u8> = texels.iter().flat_map(|t| [t[0].max(1) as u8, t[1].max(1) as u8, l(t), 255]).collect();
            let signed = Texture::from_rgba8(width, height, &bytes, ColorEncoding::Linear)?;
            let luminance = if with_luminance { LuminanceStore::Third } else { LuminanceStore::None };
            return Ok(Self { signed, luminance, bits });
        }
        let pairs: Vec<[u16; 2]> = texels.iter().map(|t| [t[0].max(1), t[1].max(1)]).collect();
        let signed = Texture::from_pair16(width, height, &pairs)?;
        let luminance = if with_luminance {
            let l: Vec<[u16; 2]> = texels.iter().map(|t| [t[2], 0]).collect();
            LuminanceStore::Own(Texture::from_pair16(width, height, &l)?)
        } else {
            LuminanceStore::None
        };
        Ok(Self { signed, luminance, bits })
    }

    /// The stored du, dv texture (UNORM of q in its first two channels;
    /// see [`Self::to_signed`]).
    pub fn texture(&self) -> &Texture {
        &self.signed
    }

    /// Where L is kept, when kept.
    pub fn luminance(&self) -> Option<Luminance<'_>> {
        match &self.luminance {
            LuminanceStore::None => None,
            LuminanceStore::Third => Some(Luminance::Third),
            LuminanceStore::Own(t) => Some(Luminance::Own(t)),
        }
    }

    /// L at level 0 as a linear image (L in channel x), when kept.
    pub fn luminance_image(&self) -> Option<LinearImage> {
        match &self.luminance {
            LuminanceStore::None => None,
            LuminanceStore::Own(t) => Some(t.reference_image()),
            LuminanceStore::Third => {
                let img = self.signed.reference_image();
                let l = img.texels().iter().map(|t| Vec4::new(t.z, 0.0, 0.0, 1.0)).collect();
                Some(LinearImage::from_texels(img.size(), l))
            }
        }
    }

    /// Every texture the map samples (the du/dv one, and L's own).
    pub fn textures(&self) -> impl Iterator<Item = &Texture> {
        let own = match &self.luminance {
            LuminanceStore::Own(t) => Some(t),
            _ => None,
        };
        std::iter::once(&self.signed).chain(own)
    }

    /// The source's bits per channel.
    pub fn bits(&self) -> u32 {
        self.bits
    }

    /// `(a, c)` with signed `d = f a + c` for a filtered stored value `f`
    /// in [0, 1]: `d = (f (2^b - 1) - 2^(b-1)) / (2^(b-1) - 1)`.
    pub fn signed_map(&self) -> (f64, f64) {
        let half = (1u64 << (self.bits - 1)) as f64;
        let max = ((1u64 << self.bits) - 1) as f64;
        (max / (half - 1.0), -half / (half - 1.0))
    }

    /// The signed value of a filtered stored value `f`, clamped to [-1, 1].
    pub fn to_signed(&self, f: f64) -> f64 {
        let (a, c) = self.signed_map();
        (f * a + c).clamp(-1.0, 1.0)
    }

    /// Builds the mip chains; returns the time it took.
    pub fn build_mips(&mut self) -> Duration {
        let own = match &mut self.luminance {
            LuminanceStore::Own(l) => l.build_mips(),
            _ => Duration::ZERO,
        };
        self.signed.build_mips() + own
    }
}

fn open_image(path: &Path) -> Result<DynamicImage> {
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    let mut reader = ImageReader::open(path).map_err(io)?.with_guessed_format().map_err(io)?;
    let mut limits = Limits::default();
    limits.max_alloc = Some(4 << 30);
    limits.max_image_width = Some(crate::texture::MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(crate::texture::MAX_TEXTURE_SIDE);
    reader.limits(limits);
    reader.decode().map_err(|source| Error::Image { path: path.to_path_buf(), source })
}

fn is_wide(image: &DynamicImage) -> bool {
    matches!(
        image,
        DynamicImage::ImageLuma16(_)
            | DynamicImage::ImageLumaA16(_)
            | DynamicImage::ImageRgb16(_)
            | DynamicImage::ImageRgba16(_)
    )
}

fn name_path<T>(path: &Path, r: Result<T>) -> Result<T> {
    r.map_err(|e| match e {
        Error::InvalidTexture(m) => Error::InvalidTexture(format!("{}: {m}", path.display())),
        other => other,
    })
}

/// Loads a height map from any PNG (gray or colour, 8 or 16 bit): h is
/// the first channel after expansion to RGBA.
pub fn load_height(path: impl AsRef<Path>) -> Result<HeightMap> {
    let path = path.as_ref();
    let image = open_image(path)?;
    let (w, h) = (image.width(), image.height());
    let map = if is_wide(&image) {
        let r: Vec<u16> = image.to_rgba16().pixels().map(|p| p.0[0]).collect();
        HeightMap::from_unorm16(w, h, &r)
    } else {
        let r: Vec<u8> = image.to_rgba8().pixels().map(|p| p.0[0]).collect();
        HeightMap::from_unorm8(w, h, &r)
    };
    name_path(path, map)
}

/// Loads a du/dv map from an RGB or RGBA PNG of 8 or 16 bits (any other
/// layout is an error naming it); `with_luminance` keeps the third channel.
pub fn load_dudv(path: impl AsRef<Path>, with_luminance: bool) -> Result<DudvMap> {
    let path = path.as_ref();
    let image = open_image(path)?;
    let (w, h) = (image.width(), image.height());
    let bits = match image {
        DynamicImage::ImageRgb8(_) | DynamicImage::ImageRgba8(_) => 8,
        DynamicImage::ImageRgb16(_) | DynamicImage::ImageRgba16(_) => 16,
        ref other => {
            return Err(Error::InvalidTexture(format!(
                "{}: a du/dv map must be RGB or RGBA (8 or 16 bit), not {:?}",
                path.display(),
                other.color()
            )));
        }
    };
    let texels: Vec<[u16; 3]> = if bits == 16 {
        image.to_rgba16().pixels().map(|p| [p.0[0], p.0[1], p.0[2]]).collect()
    } else {
        image.to_rgba8().pixels().map(|p| [p.0[0] as u16, p.0[1] as u16, p.0[2] as u16]).collect()
    };
    name_path(path, DudvMap::from_channels(w, h, bits, &texels, with_luminance))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eight_bit_heights_are_exact_at_sixteen_bits() {
        let m = HeightMap::from_unorm8(2, 1, &[0, 51]).unwrap();
        let r = m.texture().reference_image();
        assert_eq!(r.texel(1, 0).x, 51.0 / 255.0);
    }

    #[test]
    fn dudv_decode_follows_the_pinned_encoding() {
        let m = DudvMap::from_channels(3, 1, 8, &[[0, 128, 255], [1, 255, 0], [128, 128, 7]], true).unwrap();
        let r = m.texture().reference_image();
        // q = 0 reads as 1: -1; 128: 0; 255: +1 (to the f32 of q / 255).
        assert!((m.to_signed(r.texel(0, 0).x as f64) + 1.0).abs() < 1e-6);
        assert!(m.to_signed(r.texel(0, 0).y as f64).abs() < 1e-6);
        assert_eq!(m.to_signed(r.texel(1, 0).y as f64), 1.0);
        assert!(matches!(m.luminance(), Some(Luminance::Third)), "8-bit L shares the du/dv texel");
        assert_eq!(m.luminance_image().unwrap().texel(0, 0).x, 1.0);
        assert_eq!(m.luminance_image().unwrap().texel(2, 0).x, 7.0 / 255.0);
        let m16 = DudvMap::from_channels(1, 1, 16, &[[32768, 65535, 0]], false).unwrap();
        let r = m16.texture().reference_image();
        assert!(m16.to_signed(r.texel(0, 0).x as f64).abs() < 1e-6);
        assert!((m16.to_signed(r.texel(0, 0).y as f64) - 1.0).abs() < 1e-6);
        assert!(m16.luminance().is_none() && m16.luminance_image().is_none());
        let l16 = DudvMap::from_channels(1, 1, 16, &[[1, 2, 65535]], true).unwrap();
        assert!(matches!(l16.luminance(), Some(Luminance::Own(_))));
        assert_eq!(l16.luminance_image().unwrap().texel(0, 0).x, 1.0);
        assert_eq!(l16.textures().count(), 2);
        assert!(DudvMap::from_channels(1, 1, 8, &[[256, 0, 0]], false).is_err());
        assert!(DudvMap::from_channels(1, 1, 12, &[[0, 0, 0]], false).is_err());
    }
}
