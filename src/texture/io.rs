//! Loading textures from PNG files.

use super::{ColorEncoding, LinearImage, Texture};
use crate::error::{Error, Result};
use image::{DynamicImage, ImageReader, Limits};
use std::path::Path;

/// Loads any PNG the `image` crate reads (gray, gray-alpha, RGB, RGBA; 8 or
/// 16 bit) as a texture whose bytes carry `encoding`. Sixteen-bit files keep
/// their precision for the mip chain and the reference.
pub fn load_png(path: impl AsRef<Path>, encoding: ColorEncoding) -> Result<Texture> {
    let path = path.as_ref();
    let image_err = |source| Error::Image { path: path.to_path_buf(), source };
    let mut reader = ImageReader::open(path)
        .map_err(|source| Error::Io { path: path.to_path_buf(), source })?
        .with_guessed_format()
        .map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    // 16384 x 16384 RGBA16 needs 2 GiB; the default limit is 512 MiB.
    let mut limits = Limits::default();
    limits.max_alloc = Some(4 << 30);
    limits.max_image_width = Some(super::MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(super::MAX_TEXTURE_SIDE);
    reader.limits(limits);
    let image = reader.decode().map_err(image_err)?;
    let (w, h) = (image.width(), image.height());
    let wide = matches!(
        image,
        DynamicImage::ImageLuma16(_)
            | DynamicImage::ImageLumaA16(_)
            | DynamicImage::ImageRgb16(_)
            | DynamicImage::ImageRgba16(_)
    );
    let texture = if wide {
        Texture::from_rgba16(w, h, image.to_rgba16().as_raw(), encoding)
    } else {
        Texture::from_rgba8(w, h, image.to_rgba8().as_raw(), encoding)
    };
    texture.map_err(|e| match e {
        Error::InvalidTexture(m) => Error::InvalidTexture(format!("{}: {m}", path.display())),
        other => other,
    })
}

/// Loads a PNG as [`load_png`] does and also returns its linear f32 image.
pub fn load_png_with_reference(
    path: impl AsRef<Path>,
    encoding: ColorEncoding,
) -> Result<(Texture, LinearImage)> {
    let t = load_png(path, encoding)?;
    let r = t.reference_image();
    Ok((t, r))
}
