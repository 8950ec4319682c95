//! Textures: a compact RGBA8 store with its mip chain (the fast path) and a
//! linear f32 image (the reference), loaded from any PNG.

mod encoding;
mod io;
mod level;
mod linear;
mod mip;
mod size;

pub use encoding::{
    ColorEncoding, Pair16Decode, SrgbDecode, TexelDecode, TexelLayout, UnormDecode, decode_channel_f64, linear_to_srgb,
    pack_pair16, pack_rgba8, quantize_unorm8, srgb_to_linear,
};
pub(crate) use encoding::srgb_table;
pub use io::{load_png, load_png_with_reference};
pub use level::Level;
pub use linear::LinearImage;
pub use size::{MAX_TEXTURE_SIDE, TextureSize};

use crate::error::{Error, Result};
use glam::Vec4;
use std::time::{Duration, Instant};

/// A texture as the fast path samples it: packed RGBA8 levels (level 0
/// always, the full chain once [`Texture::build_mips`] ran) and the encoding
/// of the stored bytes.
#[derive(Debug, Clone)]
pub struct Texture {
    encoding: ColorEncoding,
    levels: Vec<Level>,
    /// Level 0 at 16 bits per channel when the source had them; the mip
    /// chain is built from it so 16-bit sources lose nothing before
    /// the final 8-bit rounding of each level.
    level0_wide: Option<Vec<[u16; 4]>>,
}

impl Texture {
    /// A texture from RGBA8 bytes (`width * height * 4`, row 0 first).
    pub fn from_rgba8(width: u32, height: u32, bytes: &[u8], encoding: ColorEncoding) -> Result<Self> {
        let size = TextureSize::new(width, height)?;
        if bytes.len() != size.texel_count() * 4 {
            return Err(Error::InvalidTexture(format!(
                "{} bytes given for {width}x{height} RGBA8, expected {}",
                bytes.len(),
                size.texel_count() * 4
            )));
        }
        let texels = bytes
            .chunks_exact(4)
            .map(|c| pack_rgba8([c[0], c[1], c[2], c[3]]))
            .collect();
        Ok(Self { encoding, levels: vec![Level::new(size, texels)], level0_wide: None })
    }

    /// A texture from RGBA16 values (`width * height * 4`, row 0 first); the
    /// fast store rounds them to 8 bits, the reference keeps 16.
    pub fn from_rgba16(width: u32, height: u32, data: &[u16], encoding: ColorEncoding) -> Result<Self> {
        let size = TextureSize::new(width, height)?;
        if data.len() != size.texel_count() * 4 {
            return Err(Error::InvalidTexture(format!(
                "{} values given for {width}x{height} RGBA16, expected {}",
                data.len(),
                size.texel_count() * 4
            )));
        }
        let wide: Vec<[u16; 4]> = data.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
        let texels = wide
            .iter()
            .map(|c| pack_rgba8(c.map(|x| ((x as u32 * 255 + 32767) / 65535) as u8)))
            .collect();
        Ok(Self { encoding, levels: vec![Level::new(size, texels)], level0_wide: Some(wide) })
    }

    /// A [`ColorEncoding::Pair16`] texture from two UNORM16 channels per
    /// texel (`width * height` pairs, row 0 first): heights and du/dv maps,
    /// whose differences and signed values need more than 8 bits. Its mip
    /// chain is the same box filter, rounded to 16 bits per level.
    pub fn from_pair16(width: u32, height: u32, data: &[[u16; 2]]) -> Result<Self> {
        let size = TextureSize::new(width, height)?;
        if data.len() != size.texel_count() {
            return Err(Error::InvalidTexture(format!(
                "{} texels given for {width}x{height}, expected {}",
                data.len(),
                size.texel_count()
            )));
        }
        let texels = data.iter().map(|&c| pack_pair16(c)).collect();
        Ok(Self { encoding: ColorEncoding::Pair16, levels: vec![Level::new(size, texels)], level0_wide: None })
    }

    /// A texture whose texel `(x, y)` is `f(x, y)` (RGBA8).
    pub fn from_fn(
        width: u32,
        height: u32,
        encoding: ColorEncoding,
        f: impl Fn(u32, u32) -> [u8; 4],
    ) -> Result<Self> {
        let size = TextureSize::new(width, height)?;
        let texels = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| pack_rgba8(f(x, y)))
            .collect();
        Ok(Self { encoding, levels: vec![Level::new(size, texels)], level0_wide: None })
    }

    /// Level 0's size.
    pub fn size(&self) -> TextureSize {
        self.levels[0].size()
    }

    /// The encoding of the stored bytes.
    pub fn encoding(&self) -> ColorEncoding {
        self.encoding
    }

    /// Reinterprets the stored bytes under another encoding (drops mips);
    /// RGBA8 and [`ColorEncoding::Pair16`] stores keep their own layout.
    pub fn with_encoding(mut self, encoding: ColorEncoding) -> Self {
        if (self.encoding == ColorEncoding::Pair16) != (encoding == ColorEncoding::Pair16) {
            return self;
        }
        self.encoding = encoding;
        self.levels.truncate(1);
        self
    }

    /// The levels present: level 0, plus the chain after `build_mips`.
    pub fn levels(&self) -> &[Level] {
        &self.levels
    }

    /// True once the full chain down to 1x1 exists.
    pub fn has_mips(&self) -> bool {
        self.levels.len() as u32 == self.size().level_count()
    }

    /// Builds the full mip chain (see [`mip`](self) docs for the filter);
    /// does nothing if it exists. Returns the time it took.
    pub fn build_mips(&mut self) -> Duration {
        let start = Instant::now();
        if self.has_mips() {
            return start.elapsed();
        }
        self.levels.truncate(1);
        let size = self.size();
        let mut prev: Vec<Vec4> = Vec::new();
        let mut prev_size = size;
        for l in 1..size.level_count() {
            let next_size = size.level_size(l);
            let w = prev_size.width() as usize;
            let src = &prev;
            let this = &*self;
            // Level 1 reads level 0's rows decoded on the fly, so a 16384^2
            // texture never holds a 4 GiB f32 copy of level 0.
            let next = mip::box_resample(
                (prev_size.width(), prev_size.height()),
                (next_size.width(), next_size.height()),
                |y, row| {
                    if l == 1 {
                        this.linear_row0(y, row)
                    } else {
                        row.copy_from_slice(&src[y as usize * w..(y as usize + 1) * w])
                    }
                },
            );
            let texels = next.iter().map(|&v| self.encode(v)).collect();
            self.levels.push(Level::new(next_size, texels));
            prev = next;
            prev_size = next_size;
        }
        start.elapsed()
    }

    /// Level 0 as linear RGBA f32, from the widest data available.
    fn linear_level0(&self) -> Vec<Vec4> {
        let w = self.size().width() as usize;
        let mut out = vec![Vec4::ZERO; self.size().texel_count()];
        for (y, row) in out.chunks_exact_mut(w).enumerate() {
            self.linear_row0(y as u32, row);
        }
        out
    }

    /// Row `y` of level 0 as linear RGBA f32, from the widest data available.
    fn linear_row0(&self, y: u32, row: &mut [Vec4]) {
        let decode = |c: usize, x: f64| match self.encoding {
            ColorEncoding::Srgb if c < 3 => srgb_to_linear(x),
            _ => x,
        };
        let w = self.size().width() as usize;
        let range = y as usize * w..(y as usize + 1) * w;
        match &self.level0_wide {
            Some(wide) => {
                for (o, t) in row.iter_mut().zip(&wide[range]) {
                    *o = Vec4::from_array(std::array::from_fn(|c| decode(c, t[c] as f64 / 65535.0) as f32));
                }
            }
            None if self.encoding == ColorEncoding::Pair16 => {
                for (o, &t) in row.iter_mut().zip(&self.levels[0].texels()[range]) {
                    *o = Pair16Decode.decode(t);
                }
            }
            None => {
                for (o, t) in row.iter_mut().zip(&self.levels[0].texels()[range]) {
                    let b = t.to_le_bytes();
                    *o = Vec4::from_array(std::array::from_fn(|c| decode(c, b[c] as f64 / 255.0) as f32));
                }
            }
        }
    }

    /// Encodes a linear value to a stored texel under this texture's encoding.
    fn encode(&self, v: Vec4) -> u32 {
        if self.encoding == ColorEncoding::Pair16 {
            let q = |x: f32| (x.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16;
            return pack_pair16([q(v.x), q(v.y)]);
        }
        let a = v.to_array();
        pack_rgba8(std::array::from_fn(|c| match self.encoding {
            ColorEncoding::Srgb if c < 3 => quantize_unorm8(linear_to_srgb(a[c] as f64) as f32),
            _ => quantize_unorm8(a[c]),
        }))
    }

    /// The linear f32 image of level 0: the reference texel store.
    pub fn reference_image(&self) -> LinearImage {
        LinearImage::from_texels(self.size(), self.linear_level0())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(w: u32, h: u32) -> Texture {
        Texture::from_fn(w, h, ColorEncoding::Linear, |x, y| {
            [(x * 37 % 256) as u8, (y * 11 % 256) as u8, ((x ^ y) & 255) as u8, 255]
        })
        .unwrap()
    }

    #[test]
    fn power_of_two_level_is_the_two_by_two_mean_of_the_previous() {
        let mut t = ramp(16, 8);
        t.build_mips();
        assert_eq!(t.levels().len(), 5);
        let (l0, l1) = (&t.levels()[0], &t.levels()[1]);
        for y in 0..l1.height() {
            for x in 0..l1.width() {
                for c in 0..4 {
                    let px = |xx, yy| l0.texel(xx, yy).to_le_bytes()[c] as f32;
                    let mean = (px(2 * x, 2 * y) + px(2 * x + 1, 2 * y) + px(2 * x, 2 * y + 1)
                        + px(2 * x + 1, 2 * y + 1))
                        / 4.0;
                    let got = l1.texel(x, y).to_le_bytes()[c] as f32;
                    assert!((got - mean).abs() <= 0.5, "({x},{y}) c{c}: {got} vs {mean}");
                }
            }
        }
    }

    #[test]
    fn constant_npot_texture_stays_constant_down_the_chain() {
        let mut t = Texture::from_fn(300, 7, ColorEncoding::Srgb, |_, _| [200, 10, 99, 77]).unwrap();
        t.build_mips();
        assert_eq!(t.levels().len(), 9);
        for l in t.levels() {
            assert!(l.texels().iter().all(|&x| x == pack_rgba8([200, 10, 99, 77])));
        }
        let last = t.levels().last().unwrap();
        assert_eq!((last.width(), last.height()), (1, 1));
    }

    #[test]
    fn sixteen_bit_texture_rounds_to_nearest_byte() {
        let t = Texture::from_rgba16(1, 1, &[0, 65535, 32896, 257], ColorEncoding::Linear).unwrap();
        assert_eq!(t.levels()[0].texel(0, 0).to_le_bytes(), [0, 255, 128, 1]);
        let r = t.reference_image();
        assert!((r.texel(0, 0).z - 32896.0 / 65535.0).abs() < 1e-7);
    }

    #[test]
    fn pair16_chain_is_the_box_mean_at_sixteen_bits() {
        let data: Vec<[u16; 2]> = (0..16u32).map(|k| [(k * 4000) as u16, (65535 - k * 1000) as u16]).collect();
        let mut t = Texture::from_pair16(4, 4, &data).unwrap();
        t.build_mips();
        assert_eq!(t.levels().len(), 3);
        let l1 = &t.levels()[1];
        let mean = |c: usize, x: u32, y: u32| {
            let at = |xx: u32, yy: u32| data[(yy * 4 + xx) as usize][c] as f64;
            (at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1)) / 4.0
        };
        for (x, y) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let t = l1.texel(x, y);
            assert!(((t & 0xffff) as f64 - mean(0, x, y)).abs() <= 0.5);
            assert!(((t >> 16) as f64 - mean(1, x, y)).abs() <= 0.5);
        }
        let r = t.reference_image();
        assert_eq!(r.texel(1, 0).x, 4000.0 / 65535.0);
        assert!(Texture::from_pair16(2, 2, &data).is_err());
    }

    #[test]
    fn wrong_byte_count_is_an_error() {
        assert!(Texture::from_rgba8(2, 2, &[0; 15], ColorEncoding::Linear).is_err());
    }

    #[test]
    fn rgba8_store_matches_the_linear_reference_store() {
        let t = ramp(9, 5).with_encoding(ColorEncoding::Srgb);
        let r = t.reference_image();
        let d = SrgbDecode::default();
        for y in 0..5 {
            for x in 0..9 {
                let diff = (d.decode(t.levels()[0].texel(x, y)) - r.texel(x, y)).abs().max_element();
                assert!(diff < 1e-6);
            }
        }
    }
}
