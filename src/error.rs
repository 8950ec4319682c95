//! One error type for the crate, by fault.

use std::path::PathBuf;

/// Everything that can go wrong at the API, grouped by whose input was at
/// fault. Messages name the offending value so a command can print them as-is.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A scene (triangles, vertices, clear colour, scene file) is malformed.
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    /// A texture's size or data cannot be used.
    #[error("invalid texture: {0}")]
    InvalidTexture(String),
    /// A sampler setting (mode, LOD bias, anisotropy, ...) is out of range.
    #[error("invalid sampler: {0}")]
    InvalidSampler(String),
    /// The render target (size, sample count, thread count) is unusable.
    #[error("invalid target: {0}")]
    InvalidTarget(String),
    /// A feature that the option names exists in the format but not yet here.
    #[error("not supported yet: {0}")]
    Unsupported(String),
    /// An image could not be decoded or encoded.
    #[error("image {path}: {source}")]
    Image {
        /// The file being read or written.
        path: PathBuf,
        /// What the image crate said.
        #[source]
        source: image::ImageError,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file being read or written.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Rejects NaN and infinity with an error naming `what`.
pub(crate) fn check_finite(what: &str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::InvalidScene(format!("{what} is {x}, must be finite")))
    }
}
