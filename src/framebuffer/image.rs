//! The output image: RGBA8, row 0 at the top, linear values.

use crate::error::{Error, Result};
use std::path::Path;

/// An RGBA8 image, row-major, row 0 at the top.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Image {
    /// An image filled with one RGBA8 colour.
    pub fn filled(width: u32, height: u32, rgba: [u8; 4]) -> Self {
        let data = rgba.iter().copied().cycle().take(width as usize * height as usize * 4).collect();
        Self { width, height, data }
    }

    /// An image of zero bytes (cheap: the allocator hands out zeroed pages).
    pub fn zeroed(width: u32, height: u32) -> Self {
        Self { width, height, data: vec![0; width as usize * height as usize * 4] }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The bytes, RGBA row-major.
    pub fn as_bytes(&self) -> &[u8] {
        &self.data
    }

    /// Mutable bytes, RGBA row-major.
    pub fn as_bytes_mut(&mut self) -> &mut [u8] {
        &mut self.data
    }

    /// The pixel at `(x, y)` (clamped into the image).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y.min(self.height - 1) as usize * self.width as usize + x.min(self.width - 1) as usize) * 4;
        [self.data[i], self.data[i + 1], self.data[i + 2], self.data[i + 3]]
    }

    /// Writes a PNG atomically: into a temporary file beside `path` (same
    /// directory, so the rename is atomic), renamed over `path` only once
    /// the PNG is complete. On any failure the temporary file is removed
    /// and whatever was at `path` is left exactly as it was.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        save_rgba8_png(path.as_ref(), self.width, self.height, &self.data)
    }
}

/// Writes RGBA8 bytes as a PNG atomically (see [`Image::save_png`]).
pub fn save_rgba8_png(path: &Path, width: u32, height: u32, data: &[u8]) -> Result<()> {
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    let file_name = path.file_name().ok_or_else(|| {
        Error::Io { path: path.to_path_buf(), source: std::io::Error::other("not a file path") }
    })?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(file_name);
    // Process id and a counter: concurrent saves never share a temporary.
    static SAVES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = SAVES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    tmp_name.push(format!(".tmp{}-{n}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = image::save_buffer_with_format(&tmp, data, width, height, image::ColorType::Rgba8, image::ImageFormat::Png)
        .map_err(|source| Error::Image { path: path.to_path_buf(), source })
        .and_then(|()| std::fs::rename(&tmp, path).map_err(io));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
